"""Figures and tables of the study's notebooks, one function per figure or table (no computation
that the evaluation functions do not already provide), by topic:

``figures``        style, numbered figures with captions and alt text, colours
``data_figures``   00-data and 01-labeling: the data, the self-labels against the truth
``ablation``       02 and 03: the feature ablation, the distance bins, the training curves
``sequence_figures``  04 (and 06's transfer): thresholded sequence metrics, the lead-time
                   curve, calibration
``ssl``            05 and 06: the self-supervised days, the waiter days
``paper_vs_ours``  the landing page's figure: every number of the paper beside this run's
``scenes``         07: the replayed scenes (floor plans, who is attended), the SSL loop's spread
``meeting_figures``  04, 06, 08: anticipation as a robot meets people (AMOC curves, leads)
``world_figures``  10: the claims over a family of simulated worlds, the training-seed spread
                   (``plots.world_figures.claims_over_worlds`` ...)

Every figure function returns the :class:`matplotlib.figure.Figure` (shown inline by the
notebook) and accepts ``None`` where a recording lacks what it needs, drawing a short note
instead of failing. PNG at modest dpi keeps each HTML report well under 5 MB.
"""
from __future__ import annotations

from .figures import (LABEL_NAMES, FIG_DPI, OKABE_ITO, METRIC_LABELS, model_label,
                      setup, describe_figure, figure_html, figure)
from .data_figures import (walking_comparison, data_summary, compare_sizes, per_day_table,
                           trajectory_map, distributions, example_sequences, true_intents,
                           labeling_timeline, label_report, label_agreement,
                           label_agreement_summary)
from .ablation import (MODEL_ORDER, ENGAGEMENT_SET, positive_rate, auroc_table, pooled_bars,
                       controls_table, per_bin_grid, per_bin_counts, per_bin_auroc_table,
                       best_vs_paper_choice, training_curves, stopping_table)
from .sequence_figures import (paper_transfer_point, sequence_level, operating_points,
                               cross_fitted_calibration, reliability, lead_time)
from .ssl import (ssl_boxplots, ssl_table, ssl_day_counts, ssl_controls_table, velocity_table,
                  waiter_curve, waiter_table)
from .paper_vs_ours import (paper_vs_ours_figure, side_by_side)
from .scenes import plot_filmstrip, plot_timeline, plot_ssl_spread
from .meeting_figures import (amoc_curves, lead_distribution, matched_auroc_by_horizon,
                              alarm_timelines)
from . import world_figures

__all__ = ["LABEL_NAMES", "FIG_DPI", "OKABE_ITO", "METRIC_LABELS", "model_label",
           "setup", "describe_figure", "figure_html", "figure",
           "walking_comparison", "data_summary", "compare_sizes", "per_day_table",
           "trajectory_map", "distributions", "example_sequences", "true_intents",
           "labeling_timeline", "label_report", "label_agreement", "label_agreement_summary",
           "MODEL_ORDER", "ENGAGEMENT_SET", "positive_rate", "auroc_table", "pooled_bars",
           "controls_table", "per_bin_grid", "per_bin_counts", "per_bin_auroc_table",
           "best_vs_paper_choice", "training_curves", "stopping_table", "paper_transfer_point",
           "sequence_level", "operating_points", "cross_fitted_calibration", "reliability",
           "lead_time", "ssl_boxplots", "ssl_table", "ssl_day_counts", "ssl_controls_table", "velocity_table",
           "waiter_curve", "waiter_table", "paper_vs_ours_figure", "side_by_side",
           "plot_filmstrip", "plot_timeline", "plot_ssl_spread", "amoc_curves",
           "lead_distribution", "matched_auroc_by_horizon", "alarm_timelines", "world_figures"]

from ..._lazy import moved_modules  # noqa: E402

__getattr__ = moved_modules(__name__, {"data": "data_figures", "sequence": "sequence_figures",
                                        "meeting": "meeting_figures",
                                        "worlds": "world_figures"})
