"""The study: what the notebooks call, one call per figure or table.

``run``          :func:`start` / :class:`Run`: a notebook's parameters, data, protocol sizes, models,
                 tables and headline JSON
``data``         :class:`StudyData` (an :class:`intent.dataset.Dataset` with its spec, truth and
                 events) and :func:`load_data` (cached on disk)
``headlines``    results -> the plain dict a notebook's last cell writes
``before_arrival``       the anticipation view of every configuration (02-06)
``sequence_experiment``  the sequence level beside its controls, on both views (04, 06)
``ablation_checks``      best configuration, folds by person, velocity tests, length cue (02-03)
``ssl_checks``           the self-supervised days on the controls (05)
``label_checks``         the self-labels against the truth, label-noise sensitivity (01)
``robots``               the waiter and information robots (06)
``claims``       the paper's claims checked on the headlines (and on controls)
``paper``        every number the paper reports
``plots``        figures and tables by topic
``realdata``     the position-only study on real pedestrian recordings (report 08)
``anchoring``    the positive window ending at arrival against the paper's (both views)
``worlds``       the simulator's assumptions as ranges with sources (report 00)
``family``       every claim over a family of simulated worlds, the training-seed spread (10)
``explore``      the operating-point explorer (notebook 09, JupyterLab)

In a notebook::

    from intent import study
    run = study.start("02-feature-ablation", globals())
    data = run.load(DATA)
"""
from __future__ import annotations

from .data import (StudyData, load_data, describe_data, resolve_n_sequences, cache_stats)
from .before_arrival import (VIEW_METRIC, PRESENCE_CONTROLS, anticipation_study, anticipation_table,
                             anticipation_ablation)
from .sequence_experiment import (operating_point, sequence_block, control_predictions,
                                  sequence_study, controls_sequence_table, view_blocks)
from .ablation_checks import best_of, grouping_comparison, velocity_tests, length_cue
from .ssl_checks import ssl_controls
from .label_checks import (label_quality, label_quality_table, NEAR_MACHINE_WORLD,
                           CLOSE_SWITCH_RATE_HZ, label_noise_sensitivity)
from .robots import robot_study, robot_controls_table, static_predictions
from .anchoring import anchoring_comparison, anchoring_configs, anchoring_table
from .worlds import assumptions_table, recording_statistics
from .family import (FamilyProtocol, FAMILY_PROTOCOL, NOT_IN_FAMILY, FAMILY_FIGURES,
                     family_protocol, family_protocol_table, family_study, family_cost_table,
                     claims_over_worlds,
                     readings_table, world_table, over_worlds_table, main_run_claims,
                     headline_worlds)
from .family_claims import decided_by_false_hits, false_hits_table
from .worlds import attach_worlds, worlds_text
from .seeds import (SPREAD_CONFIGS, training_seed_spread, spread_summary, seed_spread_study,
                    spread_reference)
from .headlines import (headline_data, headline_labeling, headline_ablation, headline_per_bin,
                        headline_sequence, headline_sequence_level, headline_ssl, headline_robot)
from ..config import protocol_sizes
from . import meeting
from .run import (Run, start, ENV_OUT, ENV_RUN_ID, ENV_HEADLESS)

__all__ = ["StudyData", "load_data", "describe_data", "resolve_n_sequences", "cache_stats", "Run",
           "start", "ENV_OUT", "ENV_RUN_ID", "ENV_HEADLESS", "headline_data", "headline_labeling",
           "headline_ablation", "headline_per_bin", "headline_sequence", "headline_sequence_level",
           "headline_ssl", "headline_robot", "operating_point", "sequence_block",
           "control_predictions", "sequence_study", "controls_sequence_table",
           "grouping_comparison", "velocity_tests", "ssl_controls", "label_quality",
           "label_quality_table", "length_cue", "NEAR_MACHINE_WORLD", "CLOSE_SWITCH_RATE_HZ",
           "label_noise_sensitivity", "robot_study", "robot_controls_table", "static_predictions", "protocol_sizes",
           "anticipation_study", "anticipation_table", "best_of", "PRESENCE_CONTROLS",
           "anticipation_ablation", "view_blocks", "anchoring_comparison", "anchoring_configs",
           "anchoring_table", "assumptions_table", "recording_statistics", "FamilyProtocol",
           "FAMILY_PROTOCOL", "NOT_IN_FAMILY", "FAMILY_FIGURES", "family_protocol",
           "family_protocol_table", "family_study", "family_cost_table", "claims_over_worlds",
           "readings_table",
           "world_table", "over_worlds_table", "main_run_claims", "seed_spread_study",
           "training_seed_spread", "spread_summary", "spread_reference", "headline_worlds", "SPREAD_CONFIGS",
           "attach_worlds", "worlds_text", "meeting", "decided_by_false_hits",
           "false_hits_table"]

from .._lazy import moved_modules  # noqa: E402

__getattr__ = moved_modules(__name__, {"experiments": ("before_arrival", "sequence_experiment",
                                                        "ablation_checks", "ssl_checks",
                                                        "label_checks")})
