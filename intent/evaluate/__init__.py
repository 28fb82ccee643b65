"""The paper's evaluation protocol (sec. 4), as functions on :class:`intent.LabelledData`.

``runner``
    folds (:func:`fold_assignment`: 5 evenly sized, non-overlapping groups of *sequences*, or
    of persons where the data know them), :func:`cross_val_predict_sequences` (out-of-fold
    probability of every sample), :func:`fit_predict`, the on-disk cache of the fits and the
    parallel (local or Dask) fit pool.
``census``
    every fit a process asked for, its cache counters and its workers' CPU seconds
    (:func:`fit_census`, :func:`snapshot` / :func:`since`: what a report's own run cost).
``metrics``
    the predictions frame (:func:`predictions_frame`); sample level (sec. 4.1.1):
    :func:`pooled_auroc` (Table 2), :data:`PAPER_BINS` and :func:`per_bin_auroc` (Fig. 3),
    :func:`average_precision`; sequence level (sec. 4.1.2): :func:`sequence_metrics` --
    irreversible decision at the first threshold crossing: TPR, FPR, precision, advance time
    (s) and distance (m), sequence ROC/AUROC.
``bootstrap``
    :func:`bootstrap_ci` (95% percentile intervals resampling persons, or sequences),
    :func:`bootstrap_bins`, :func:`paired_bootstrap_test`.
``controls``
    :data:`CONTROLS`, the scores that could produce a result by accident (random, time since
    start, elapsed, closest approach, time within 1 m so far, time standing still within 1 m
    so far), which of them each level of claim uses, :class:`CueScore` (a fixed-sign cue) and
    :func:`sequence_score_degeneracy` (a control that cannot rank sequences is refused).
``anticipation``
    the anticipation view: only the samples before the person's arrival within 1 m
    (:func:`anticipation_view`), the decisions made there (:func:`view_reading`) and the
    lead-time curve (:func:`lead_time_curve`: sequence AUROC and recall when decisions must
    come at least h = 0, 1, 2, 3, 5 s before arrival).
``experiments``
    :func:`run_feature_ablation` (the whole 4.1.1 grid and the :data:`CONTROLS` as a tidy,
    cached DataFrame), :func:`ssl_days` (sec. 4.1.3: 10 contiguous "days", model for day k
    trained on days < k, 20 runs), :func:`waiter_days` (4.2.1) and :func:`transfer` (4.2.2).

A *predictions frame* is a DataFrame with one row per sample: ``sequence_id, t`` (s), ``d``
(m, distance to the robot), ``interacts`` (0/1 label), ``scored``, ``proba`` (P(interacts))
and, for cross-validated predictions, ``fold``. Metric functions take it.

The names below are imported from their module on first use, so that a caller needing only
the metrics (the online runtime: ``from intent.evaluate.metrics import pooled_auroc``) does
not load the fit machinery (joblib, the models).
"""
from __future__ import annotations

#: public name -> the module of this package that defines it
_PUBLIC: dict[str, str] = {
    **dict.fromkeys(("PAPER_BINS", "BIN_LABELS", "DEFAULT_THRESHOLDS", "predictions_frame",
                     "auroc", "pooled_auroc", "average_precision", "per_bin_auroc",
                     "mean_bin_auroc", "sequence_table", "SequenceMetrics",
                     "sequence_metrics"), "metrics"),
    **dict.fromkeys(("default_n_jobs", "dask_scheduler", "ENV_DASK_SCHEDULER",
                     "fold_assignment", "FOLD_GROUPINGS", "resolve_grouping",
                     "cross_val_predict_sequences", "fit_predict", "clear_cache"), "runner"),
    **dict.fromkeys(("cache_stats", "fit_census", "fit_records", "merge_fit_records",
                     "add_worker_cpu", "worker_cpu_seconds", "snapshot", "since",
                     "records_since", "prefix_steps_since"), "census"),
    **dict.fromkeys(("bootstrap_ci", "bootstrap_bins", "paired_bootstrap_test",
                     "resampling_units"), "bootstrap"),
    **dict.fromkeys(("day_groups", "ssl_days", "ssl_summary", "SSL_HORIZON_S", "waiter_days",
                     "TransferResult", "transfer", "ablation_predictions",
                     "run_feature_ablation", "ablation_table", "best_configuration",
                     "anticipation_metrics"),
                   "experiments"),
    **dict.fromkeys(("CONTROLS", "CONTROL_SET", "SAMPLE_CONTROLS", "SEQUENCE_CONTROLS",
                     "DISTANCE_ONLY_CONTROLS", "PRESENCE_CONTROLS", "CueScore", "sequence_score_degeneracy"),
                    "controls"),
    **dict.fromkeys(("arrival_times", "anticipation_view", "view_reading", "lead_time_curve",
                     "LEAD_TIMES_S", "anticipation_predictions",
                     "arrival_decisions", "before_arrival", "ARRIVAL_FIGURES"),
                    "anticipation"),
}
_MODULES = ("runner", "census", "metrics", "bootstrap", "experiments", "operating", "controls",
            "anticipation")

__all__ = list(_PUBLIC)


from .._lazy import lazy_attributes  # noqa: E402

__getattr__, __dir__ = lazy_attributes(__name__, globals(), _PUBLIC,
                                       {m: m for m in _MODULES})
