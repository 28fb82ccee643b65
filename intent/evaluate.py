"""The paper's evaluation protocol (sec. 4), as functions on :class:`intent.LabelledData`.

Sample level (sec. 4.1.1)
    :func:`cross_val_predict_sequences` -- out-of-fold probability of every sample, 5 evenly
    sized, non-overlapping groups of *sequences*; :func:`pooled_auroc` (Table 2),
    :data:`PAPER_BINS` and :func:`per_bin_auroc` (Fig. 3), :func:`average_precision`.
Sequence level (sec. 4.1.2)
    :func:`sequence_metrics` -- irreversible decision at the first threshold crossing: TPR,
    FPR, precision, advance time (s) and distance (m), sequence ROC/AUROC.
Self-supervised learning (sec. 4.1.3)
    :func:`ssl_days` -- 10 contiguous "days", model for day k trained on days < k, 20 runs.
Robot validation (sec. 4.2)
    :func:`waiter_days` (4.2.1) and :func:`transfer` (4.2.2).
Beyond the paper
    :func:`bootstrap_ci` (95% percentile intervals resampling *sequences*),
    :func:`paired_bootstrap_test`, and :func:`run_feature_ablation`, the whole 4.1.1 grid as a
    tidy, cached DataFrame.

A *predictions frame* is a DataFrame with one row per sample: ``sequence_id, t`` (s), ``d``
(m, distance to the robot), ``interacts`` (0/1 label), ``proba`` (P(interacts)) and, for
cross-validated predictions, ``fold``. Metric functions take it.

Fitted results are cached on disk (joblib.Memory under ``intent.config.CACHE_DIR``), keyed by
the feature matrix, labels, sequence ids, the training/test rows, the estimator's parameters
and the source of ``intent/models.py``, so re-rendering a report does not retrain.
"""
from __future__ import annotations

import functools
import logging
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import joblib
import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.metrics import roc_auc_score, roc_curve

from . import models as _models
from .features import feature_matrix, get_feature_set
from .config import CACHE_DIR

log = logging.getLogger("intent")

__all__ = [
    "PAPER_BINS", "BIN_LABELS", "DEFAULT_THRESHOLDS", "default_n_jobs", "dask_scheduler",
    "fold_assignment",
    "cross_val_predict_sequences", "predictions_frame", "auroc", "pooled_auroc",
    "average_precision", "per_bin_auroc", "mean_bin_auroc", "sequence_table",
    "SequenceMetrics", "sequence_metrics", "day_groups", "ssl_days", "ssl_summary",
    "waiter_days", "TransferResult", "transfer", "bootstrap_ci", "bootstrap_bins", "paired_bootstrap_test",
    "ablation_predictions", "run_feature_ablation", "ablation_table", "best_configuration",
    "CONTROLS", "CONTROL_SET", "FOLD_GROUPINGS", "resolve_grouping", "resampling_units",
    "fit_predict", "clear_cache", "cache_stats",
]

#: The paper's seven distance bins (sec. 4.1.1), metres, as [lo, hi) intervals.
PAPER_BINS: tuple[tuple[float, float], ...] = (
    (0.0, 0.75), (0.75, 1.0), (1.0, 1.25), (1.25, 2.0), (2.0, 2.5), (2.5, 3.0), (3.0, math.inf))
#: Labels of :data:`PAPER_BINS`, metres.
BIN_LABELS: tuple[str, ...] = ("<0.75", "0.75-1", "1-1.25", "1.25-2", "2-2.5", "2.5-3", ">=3")
#: Threshold grid of the sequence-level curves: 0 to 1 in steps of 0.005.
DEFAULT_THRESHOLDS = np.round(np.linspace(0.0, 1.0, 201), 3)

_PRED_COLUMNS = ("sequence_id", "t", "d", "interacts")


# =============================================================================================
# infrastructure: jobs, cache
# =============================================================================================

def default_n_jobs() -> int:
    """Parallel fits: ``$INTENT_N_JOBS`` if set, else min(2, cores). Every fit runs torch and
    the BLAS on one thread (the LSTM's ``n_threads=1``; joblib's worker processes limit
    BLAS/OpenMP to cores // n_jobs), so n_jobs workers use n_jobs cores."""
    env = os.environ.get("INTENT_N_JOBS")
    if env:
        return max(1, int(env))
    return max(1, min(2, os.cpu_count() or 1))


#: environment variable naming a Dask scheduler (``host:port``); when set, the fit grid runs
#: on that cluster through joblib's ``dask`` backend instead of local worker processes
ENV_DASK_SCHEDULER = "DASK_SCHEDULER"
_DASK_CLIENTS: dict = {}


def dask_scheduler() -> str | None:
    """The Dask scheduler address of ``$DASK_SCHEDULER`` (``host:port`` or
    ``tcp://host:port``), or None: fits run locally."""
    addr = (os.environ.get(ENV_DASK_SCHEDULER) or "").strip()
    return addr or None


def _dask_client(address: str):
    """A ``distributed.Client`` connected to ``address`` (one per address and process)."""
    if address not in _DASK_CLIENTS or _DASK_CLIENTS[address].status != "running":
        try:
            from distributed import Client
        except ImportError as e:  # pragma: no cover - pinned in requirements.txt
            raise RuntimeError(f"{ENV_DASK_SCHEDULER}={address} is set but the 'distributed' "
                               "package is missing: pip install -r "
                               "environment/requirements.txt") from e
        try:
            _DASK_CLIENTS[address] = Client(address, timeout="20s", set_as_default=False)
        except OSError as e:
            raise RuntimeError(f"cannot reach the Dask scheduler {address} named by "
                               f"${ENV_DASK_SCHEDULER}: {e}; start one (dask scheduler) or "
                               "unset the variable to run locally") from e
    return _DASK_CLIENTS[address]


@functools.lru_cache(maxsize=1)
def _models_source_hash() -> str:
    """Hash of the sources of the intent/models/ package as imported, every file in name order
    (:func:`intent.models.source_hash`; part of every cache key: a change to the models
    retrains)."""
    return _models.source_hash()


def _memory(cache) -> joblib.Memory | None:
    if cache is False or cache is None:
        return None
    location = Path(CACHE_DIR if cache is True else cache) / "evaluate"
    return joblib.Memory(location, verbose=0)


def clear_cache(cache=True) -> None:
    """Delete the cached fits (``CACHE_DIR/evaluate``, or the directory ``cache``)."""
    mem = _memory(cache)
    if mem is not None:
        mem.clear(warn=False)


def _resolve_model(model, seed: int):
    if isinstance(model, str):
        return _models.make_model(model, seed=seed)
    return clone(model)


def _model_name(model) -> str:
    if isinstance(model, str):
        return model.lower()
    return type(model).__name__


def _fit_predict_task(key: str, estimator, X, y, g, w, train_rows, test_rows):
    """Fit a clone of ``estimator`` on ``train_rows`` (weights ``w``: 0 = history, out of the
    loss) and return (P(interacts) on ``test_rows``, info). ``key`` identifies the inputs for
    the cache. ``info`` holds the timings, sizes and the training record of
    :func:`intent.models.fit_history` (``history, epochs, best_epoch, stopped_epoch,
    epoch_limit, hit_cap``)."""
    t0, c0 = time.perf_counter(), time.process_time()
    m = clone(estimator)
    Xtr, ytr, gtr, wtr = X[train_rows], y[train_rows], g[train_rows], w[train_rows]
    if len(np.unique(ytr[wtr > 0])) < 2:
        # Training days with one class only (a tiny data set): no model can be learned, so
        # the robot has none yet -- the constant score of day 0 (AUROC 0.5), counted in info.
        log.warning("training data hold one class only (%d samples): constant score 0.5",
                    len(ytr))
        p = np.full(len(test_rows), 0.5, dtype=np.float32)
        info = dict(fit_seconds=0.0, predict_seconds=0.0, cpu_seconds=0.0,
                    n_train=int(len(train_rows)), n_test=int(len(test_rows)),
                    n_train_steps=0, one_class=True, **_models.fit_history(m))
        return p, info
    _fit_weighted(m, Xtr, ytr, gtr, wtr)
    t1 = time.perf_counter()
    p = m.predict_proba(X[test_rows], groups=g[test_rows])[:, 1]
    t2, c2 = time.perf_counter(), time.process_time()
    info = dict(fit_seconds=t1 - t0, predict_seconds=t2 - t1, cpu_seconds=c2 - c0,
                n_train=int(len(train_rows)),
                n_test=int(len(test_rows)),
                n_train_steps=int(getattr(m, "n_train_samples_", len(train_rows))),
                # per-epoch (epoch, train_loss, val_loss), epochs run, stopping epoch and
                # whether the epoch bound ended the fit (models.fit_history)
                **_models.fit_history(m))
    # float32 halves the cache on disk; probabilities need no more than 7 digits
    return np.asarray(p, dtype=np.float32), info


def _fit_weighted(m, X, y, g, w):
    """``m.fit`` with history rows (weight 0) out of the loss: passed as ``sample_weight`` to
    estimators that take it; dropped for per-sample estimators that do not."""
    import inspect

    if np.all(w > 0):
        return m.fit(X, y, groups=g)
    if "sample_weight" in inspect.signature(m.fit).parameters:
        return m.fit(X, y, groups=g, sample_weight=w)
    if getattr(m, "is_sequence_model", False):
        raise TypeError(f"{type(m).__name__}.fit takes no sample_weight, so it cannot leave the "
                        "history samples out of its loss; add the argument, or label with "
                        "early_positive='drop'")
    keep = w > 0
    return m.fit(X[keep], y[keep], groups=g[keep])


_CACHED = {}
#: fits of this process found in the cache / run (looked up before running; see cache_stats)
_CACHE_STATS = {"fits_cached": 0, "fits_run": 0}


def cache_stats() -> dict:
    """``{"fits_cached": n, "fits_run": m}``: the cross-validation fits this process took
    from the on-disk cache and those it ran, since it started (a report re-rendered from a
    warm cache shows ``fits_run == 0``)."""
    return dict(_CACHE_STATS)


def _task_fn(cache):
    mem = _memory(cache)
    if mem is None:
        return _fit_predict_task
    loc = str(mem.location)
    if loc not in _CACHED:
        _CACHED[loc] = mem.cache(_fit_predict_task,
                                 ignore=["estimator", "X", "y", "g", "w", "train_rows",
                                         "test_rows"])
    return _CACHED[loc]


def _hash(*objs) -> str:
    return joblib.hash(objs)


@dataclass
class _Design:
    """Feature matrix, labels, sequence ids and loss weights (1 = scored, 0 = history) of a
    data set for one feature set."""

    X: np.ndarray
    y: np.ndarray
    g: np.ndarray
    w: np.ndarray
    key: str

    @classmethod
    def of(cls, data, feature_set: str):
        s = data.samples
        X = feature_matrix(s, feature_set)
        y = s["interacts"].to_numpy(dtype=np.int64)
        g = s["sequence_id"].to_numpy()
        w = _scored(s).astype(np.float64)
        return cls(X, y, g, w, _hash(X, y, g, w))

    def rows(self, sequence_ids) -> np.ndarray:
        return np.flatnonzero(np.isin(self.g, np.asarray(sequence_ids)))


def _run_tasks(tasks: list[tuple], cache, n_jobs: int | None, what: str = "fits"):
    """Run (estimator, design, train_rows, test_rows) tasks, cached and in parallel."""
    fn = _task_fn(cache)
    src = _models_source_hash()
    calls = []
    for est, des, tr, te in tasks:
        key = _hash(src, type(est).__name__, est.get_params(deep=True), des.key, tr, te)
        calls.append((key, est, des.X, des.y, des.g, des.w, tr, te))
    hits = sum(bool(fn.check_call_in_cache(*c)) for c in calls) if fn is not _fit_predict_task \
        else 0
    _CACHE_STATS["fits_cached"] += hits
    _CACHE_STATS["fits_run"] += len(calls) - hits
    n_jobs = default_n_jobs() if n_jobs is None else int(n_jobs)
    scheduler = dask_scheduler()
    t0 = time.perf_counter()
    from .progress import bar

    # a bar over the fits only for a person at a terminal (never in a notebook kernel, whose
    # stderr is no terminal, nor in CI or redirected output: intent.progress)
    if scheduler is None and (n_jobs <= 1 or len(calls) <= 1):
        out = [fn(*c) for c in bar(calls, total=len(calls), desc=what, unit="fit",
                                   enabled=len(calls) > 1)]
    else:
        # sequence models first, largest training sets first: the long tasks go first so
        # the workers finish together
        order = sorted(range(len(calls)),
                       key=lambda i: (not getattr(calls[i][1], "is_sequence_model", False),
                                      -len(calls[i][6])))
        jobs = (joblib.delayed(fn)(*calls[i]) for i in order)
        if scheduler is not None:
            # every fit is a task on the cluster (the large arrays are scattered once); each
            # fit is seeded and single-threaded, so the numbers equal a local run's. The
            # cache is the workers' (same CACHE_DIR path: shared with a local cluster).
            client = _dask_client(scheduler)
            with joblib.parallel_config(backend="dask", client=client):
                res = joblib.Parallel(n_jobs=-1)(jobs)
        else:
            res = list(bar(joblib.Parallel(n_jobs=n_jobs, max_nbytes="1M",
                                           return_as="generator")(jobs),
                           total=len(calls), desc=what, unit="fit"))
        out = [None] * len(calls)
        for i, r in zip(order, res):
            out[i] = r
    log.debug("%d %s in %.1f s%s", len(calls), what, time.perf_counter() - t0,
              f" on {scheduler}" if scheduler else "")
    return out


def fit_predict(model, train, test, feature_set: str, *, seed: int = 0, cache=True):
    """Fit ``model`` on LabelledData ``train`` and return the predictions frame on ``test``.

    Parameters
    ----------
    model : a name for :func:`intent.make_model` or an unfitted estimator.
    train, test : :class:`intent.LabelledData`.
    feature_set : ``f1`` ... ``f6``.
    """
    est = _resolve_model(model, seed)
    dtr, dte = _Design.of(train, feature_set), _Design.of(test, feature_set)
    both = _Design(np.vstack([dtr.X, dte.X]), np.r_[dtr.y, dte.y],
                   np.r_[_tag(dtr.g, "a"), _tag(dte.g, "b")], np.r_[dtr.w, dte.w],
                   _hash(dtr.key, dte.key))
    tr = np.arange(len(dtr.y))
    te = np.arange(len(dtr.y), len(both.y))
    (p, info), = _run_tasks([(est, both, tr, te)], cache, 1)
    pred = predictions_frame(test, p)
    pred.attrs.update(model=_model_name(model), feature_set=feature_set, fit=info)
    return pred


def _tag(g, prefix):
    """Distinct group ids for two data sets stacked together (their sequence ids may
    coincide): integer ids of the second set ("b") are shifted to negatives."""
    g = np.asarray(g)
    if np.issubdtype(g.dtype, np.integer):
        return g.astype(np.int64) if prefix == "a" else -1 - g.astype(np.int64)
    return np.array([f"{prefix}{v}" for v in g], dtype=object)


# =============================================================================================
# folds and cross-validated predictions
# =============================================================================================

#: how folds are formed: ``sequence`` (the paper's protocol), ``person`` (no person in two
#: folds; needs a ``person`` column), ``auto`` (person when the data know who is who and hold at
#: least as many persons as folds, else sequence)
FOLD_GROUPINGS = ("auto", "person", "sequence")


def resolve_grouping(data, n_folds: int = 5, by: str = "auto") -> str:
    """``person`` or ``sequence``: what :func:`fold_assignment` groups by for ``by``."""
    if by not in FOLD_GROUPINGS:
        raise ValueError(f"by={by!r}; valid: {', '.join(FOLD_GROUPINGS)}")
    seqs = getattr(data, "sequences", data)
    has = "person" in seqs.columns and seqs["person"].notna().all()
    if by == "person" and not has:
        raise ValueError("folds by person need a 'person' column in the sequences (the "
                         "simulator's person_id, or a 'person' column in the recording); use "
                         "by='sequence' for the paper's folds")
    if by == "auto":
        return "person" if has and seqs["person"].nunique() >= n_folds else "sequence"
    return by


def fold_assignment(data, n_folds: int = 5, seed: int = 0, by: str = "auto") -> pd.Series:
    """Sequence -> fold (0..n_folds-1).

    ``by="sequence"`` (the paper): evenly sized, non-overlapping groups of sequences -- the
    sequences are shuffled (seeded) within each class and dealt round-robin, so the folds differ
    in size by at most one sequence and hold the same share of positive sequences.
    ``by="person"``: every person's sequences fall in one fold (scikit-learn's
    ``StratifiedGroupKFold``, shuffled with ``seed``, balancing the share of positive
    sequences). ``by="auto"`` (default): :func:`resolve_grouping`.

    Parameters
    ----------
    data : LabelledData (or its ``sequences`` table with ``sequence_id``, ``label`` and, for
        person folds, ``person``).
    """
    seqs = getattr(data, "sequences", data)
    if n_folds < 2:
        raise ValueError("n_folds must be >= 2")
    if len(seqs) < n_folds:
        raise ValueError(f"{len(seqs)} sequences cannot fill {n_folds} folds")
    if resolve_grouping(seqs, n_folds, by) == "person":
        if seqs["person"].nunique() < n_folds:
            raise ValueError(f"{seqs['person'].nunique()} persons cannot fill {n_folds} folds")
        from sklearn.model_selection import StratifiedGroupKFold

        ids = seqs["sequence_id"].to_numpy()
        cv = StratifiedGroupKFold(n_splits=n_folds, shuffle=True, random_state=seed)
        fold = np.empty(len(ids), dtype=int)
        for k, (_, te) in enumerate(cv.split(ids, seqs["label"].to_numpy(),
                                             seqs["person"].astype(str).to_numpy())):
            fold[te] = k
        return pd.Series(fold, index=pd.Index(ids, name="sequence_id"),
                         name="fold").sort_index()
    rng = np.random.default_rng(seed)
    ids = seqs["sequence_id"].to_numpy()
    lab = seqs["label"].to_numpy()
    order = np.concatenate([rng.permutation(ids[lab == c]) for c in (1, 0)])
    fold = np.empty(len(order), dtype=int)
    fold[:] = np.arange(len(order)) % n_folds
    # randomise which fold gets the extra sequence of each class
    fold = rng.permutation(n_folds)[fold]
    return pd.Series(fold, index=pd.Index(order, name="sequence_id"), name="fold").sort_index()


def predictions_frame(data, proba, fold=None) -> pd.DataFrame:
    """The predictions frame of ``data`` with scores ``proba`` (one per sample, row order of
    ``data.samples``): ``sequence_id, t, d, interacts, scored, proba[, person][, fold]``.
    ``scored`` is False for history samples (out of every sample-level metric)."""
    s = data.samples
    proba = np.asarray(proba, dtype=np.float64)
    if len(proba) != len(s):
        raise ValueError(f"{len(proba)} probabilities for {len(s)} samples")
    out = pd.DataFrame({
        "sequence_id": s["sequence_id"].to_numpy(),
        "t": s["t"].to_numpy(float),
        "d": np.hypot(s["x"].to_numpy(float), s["y"].to_numpy(float)),
        "interacts": s["interacts"].to_numpy(int),
        "scored": _scored(s),
        "proba": proba,
    })
    if "person" in s.columns:
        out["person"] = s["person"].to_numpy()
    if fold is not None:
        out["fold"] = np.asarray(fold)
    return out


def _scored(df: pd.DataFrame) -> np.ndarray:
    """Boolean mask of the samples that count in the metrics (all when no ``scored`` column)."""
    if "scored" in df.columns:
        return df["scored"].to_numpy(bool)
    return np.ones(len(df), dtype=bool)


def _cv_tasks(model, data, feature_set, n_folds, seed, design=None, by="auto"):
    est = _resolve_model(model, seed)
    des = design or _Design.of(data, feature_set)
    folds = fold_assignment(data, n_folds, seed, by)
    row_fold = folds.reindex(des.g).to_numpy()
    tasks = []
    for k in range(n_folds):
        te = np.flatnonzero(row_fold == k)
        tr = np.flatnonzero(row_fold != k)
        tasks.append((est, des, tr, te))
    return tasks, row_fold


def _assemble(tasks, results, n):
    p = np.full(n, np.nan)
    infos = []
    for (_, _, _, te), (pk, info) in zip(tasks, results):
        p[te] = pk
        infos.append(info)
    return p, infos


def cross_val_predict_sequences(model, data, feature_set: str, *, n_folds: int = 5,
                                seed: int = 0, n_jobs: int | None = None,
                                cache=True, by: str = "auto") -> pd.DataFrame:
    """Out-of-fold P(interacts) of every sample (paper, sec. 4.1.1).

    The sequences are split into ``n_folds`` evenly sized, non-overlapping groups
    (:func:`fold_assignment`); the samples of each group are scored by a model trained on the
    sequences of the other groups. Works for static and sequence models alike.

    Parameters
    ----------
    model : a name for :func:`intent.make_model` (seeded with ``seed``) or an unfitted
        estimator.
    data : :class:`intent.LabelledData`.
    feature_set : ``f1`` ... ``f6`` (:func:`intent.feature_matrix`).
    n_jobs : parallel fits (default :func:`default_n_jobs`).
    cache : True (``CACHE_DIR``), False, or a directory.
    by : fold grouping, ``auto`` / ``person`` / ``sequence`` (:func:`fold_assignment`).

    Returns the predictions frame (row order of ``data.samples``) with a ``fold`` column;
    ``attrs`` hold ``model``, ``feature_set``, ``grouping`` and per-fold fit ``infos``.
    """
    tasks, row_fold = _cv_tasks(model, data, feature_set, n_folds, seed, by=by)
    res = _run_tasks(tasks, cache, n_jobs)
    p, infos = _assemble(tasks, res, len(row_fold))
    pred = predictions_frame(data, p, row_fold)
    pred.attrs.update(model=_model_name(model), feature_set=feature_set, infos=infos,
                      grouping=resolve_grouping(data, n_folds, by))
    return pred


# =============================================================================================
# sample-level metrics
# =============================================================================================

def auroc(y_true, y_score, sample_weight=None) -> float:
    """ROC AUC; NaN (not an exception) when ``y_true`` holds one class only."""
    y_true = np.asarray(y_true)
    if len(y_true) == 0 or len(np.unique(y_true)) < 2:
        return float("nan")
    return float(roc_auc_score(y_true, y_score, sample_weight=sample_weight))


def _yp(pred_or_y, y_score=None, score: str = "proba"):
    if y_score is None:
        m = _scored(pred_or_y)
        return pred_or_y["interacts"].to_numpy()[m], pred_or_y[score].to_numpy(float)[m]
    return np.asarray(pred_or_y), np.asarray(y_score, dtype=float)


def pooled_auroc(pred_or_y, y_score=None, *, score: str = "proba") -> float:
    """AUROC over all samples pooled (the paper's Table 2).

    Call with a predictions frame, or with ``(y_true, y_score)`` arrays.
    """
    y, p = _yp(pred_or_y, y_score, score)
    return auroc(y, p)


def average_precision(pred_or_y, y_score=None, *, score: str = "proba") -> float:
    """Average precision (area under the precision-recall curve, step-wise) over all samples;
    NaN without positives."""
    from sklearn.metrics import average_precision_score
    y, p = _yp(pred_or_y, y_score, score)
    if len(y) == 0 or y.sum() == 0:
        return float("nan")
    return float(average_precision_score(y, p))


def _bin_index(d, bins) -> np.ndarray:
    d = np.asarray(d, dtype=float)
    idx = np.full(len(d), -1)
    for i, (lo, hi) in enumerate(bins):
        idx[(d >= lo) & (d < hi)] = i
    return idx


def _bin_labels(bins):
    if tuple(bins) == PAPER_BINS:
        return BIN_LABELS
    return tuple(f"{lo:g}-{hi:g}" if np.isfinite(hi) else f">={lo:g}" for lo, hi in bins)


def per_bin_auroc(pred: pd.DataFrame, bins=PAPER_BINS, *, score: str = "proba"
                  ) -> pd.DataFrame:
    """AUROC within each distance bin (paper, Fig. 3) and their mean.

    Parameters
    ----------
    pred : predictions frame (needs ``d`` in metres, or ``x`` and ``y``).
    bins : [lo, hi) intervals in metres (default :data:`PAPER_BINS`).

    Returns one row per bin -- ``bin, lo_m, hi_m, n_samples, n_pos, n_neg, n_sequences,
    auroc`` -- plus a last row ``bin == "mean"`` whose ``auroc`` is the mean over the bins
    with both classes (``n_samples`` etc. are totals). A bin with one class has NaN AUROC and
    its counts. Only scored samples count (history samples are left out).
    """
    pred = pred[_scored(pred)]
    d = pred["d"].to_numpy(float) if "d" in pred else np.hypot(pred["x"], pred["y"])
    y = pred["interacts"].to_numpy()
    p = pred[score].to_numpy(float)
    sid = pred["sequence_id"].to_numpy()
    idx = _bin_index(d, bins)
    rows = []
    for i, ((lo, hi), lab) in enumerate(zip(bins, _bin_labels(bins))):
        m = idx == i
        rows.append(dict(bin=lab, lo_m=lo, hi_m=hi, n_samples=int(m.sum()),
                         n_pos=int(y[m].sum()), n_neg=int((1 - y[m]).sum()),
                         n_sequences=int(len(pd.unique(sid[m]))), auroc=auroc(y[m], p[m])))
    vals = [r["auroc"] for r in rows if np.isfinite(r["auroc"])]
    rows.append(dict(bin="mean", lo_m=np.nan, hi_m=np.nan,
                     n_samples=int(sum(r["n_samples"] for r in rows)),
                     n_pos=int(sum(r["n_pos"] for r in rows)),
                     n_neg=int(sum(r["n_neg"] for r in rows)),
                     n_sequences=int(len(pd.unique(sid[idx >= 0]))),
                     auroc=float(np.mean(vals)) if vals else float("nan")))
    return pd.DataFrame(rows)


def mean_bin_auroc(pred: pd.DataFrame, bins=PAPER_BINS, *, score: str = "proba") -> float:
    """Mean of the per-bin AUROCs over the bins holding both classes (the paper's
    distance-independent metric)."""
    return float(per_bin_auroc(pred, bins, score=score)["auroc"].iloc[-1])


# =============================================================================================
# sequence-level metrics (sec. 4.1.2)
# =============================================================================================

def sequence_table(pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                   score: str = "proba") -> pd.DataFrame:
    """One row per sequence: ``sequence_id, label, max_proba, t_interaction`` (s).

    ``label`` and ``t_interaction`` come from ``sequences`` when given (NaN times of positive
    sequences fall back to the last sample time; positive sequences end at the interaction),
    otherwise from the samples (label = any positive sample; time = last sample).
    """
    g = pred.groupby("sequence_id", sort=True)
    tab = pd.DataFrame({"label": g["interacts"].max().astype(int), "max_proba": g[score].max(),
                        "t_last": g["t"].max()})
    if sequences is not None:
        s = sequences.set_index("sequence_id")
        tab["label"] = s["label"].reindex(tab.index).fillna(tab["label"]).astype(int)
        ti = s["t_interaction"].reindex(tab.index) if "t_interaction" in s else np.nan
        tab["t_interaction"] = ti
    else:
        tab["t_interaction"] = np.nan
    fill = tab["t_interaction"].isna() & (tab["label"] == 1)
    tab.loc[fill, "t_interaction"] = tab.loc[fill, "t_last"]
    tab.loc[tab["label"] == 0, "t_interaction"] = np.nan
    return tab.drop(columns="t_last").reset_index()


@dataclass
class SequenceMetrics:
    """Result of :func:`sequence_metrics`.

    Attributes
    ----------
    curve : one row per threshold: ``threshold, tp, fp, tn, fn, tpr`` (= recall), ``fpr,
        precision`` (NaN when nothing is predicted positive), ``advance_time_s`` and
        ``advance_distance_m`` (means over true positives of the time from the first crossing
        to the interaction, seconds, and of the distance to the robot at the first crossing,
        metres; NaN without true positives), ``advance_before_entry_s`` (mean over true
        positives of the time from the crossing to the person's first entry within
        ``entry_radius_m``, s; negative when decided after entering; a sequence that never
        enters counts its interaction time) and ``share_before_entry`` (share of true positives
        decided before that entry). With the distance heuristic the interaction is the end of a
        5 s stay within 1 m, so ``advance_time_s`` includes the stay; the entry numbers do not.
    roc : sequence-level ROC (``fpr, tpr, threshold``) of the score max_t p(t), which is the
        irreversible decision's ROC.
    auroc, average_precision : sequence-level AUROC and AP.
    recall1_threshold : highest grid threshold with recall 1 (scanning from high thresholds,
        where recall first reaches 1); NaN if never.
    recall1 : the ``curve`` row there (precision, FPR, advance) as a dict.
    per_sequence : :func:`sequence_table`.
    """

    curve: pd.DataFrame
    roc: pd.DataFrame
    auroc: float
    average_precision: float
    recall1_threshold: float
    recall1: dict
    per_sequence: pd.DataFrame
    n_positive: int
    n_negative: int

    def at(self, threshold: float) -> dict:
        """The curve row at the grid threshold nearest to ``threshold``."""
        i = int(np.argmin(np.abs(self.curve["threshold"].to_numpy() - threshold)))
        return self.curve.iloc[i].to_dict()

    def at_recall(self, recall: float) -> dict:
        """The curve row at the highest grid threshold whose sequence recall is at least
        ``recall`` (``{}`` when none: no positive sequence)."""
        ok = np.flatnonzero(self.curve["tpr"].to_numpy(float) >= recall - 1e-12)
        return self.curve.iloc[int(ok.max())].to_dict() if len(ok) else {}

    def grid(self, step: float = 0.05) -> pd.DataFrame:
        """The curve at the thresholds that are multiples of ``step`` (headline points)."""
        t = self.curve["threshold"]
        keep = np.isclose((t / step) - np.round(t / step), 0, atol=1e-6)
        return self.curve[keep]


def _crossing_records(pred: pd.DataFrame, score: str):
    """Rows where a sequence's running maximum of the score strictly increases.

    For a threshold h, the first sample with p > h is the first record whose value exceeds h;
    record j of a sequence is that first crossing for h in [v_{j-1}, v_j).
    """
    sid = pred["sequence_id"].to_numpy()
    p = pred[score].to_numpy(float)
    if len(sid) > 1 and np.any(sid[1:] < sid[:-1]):
        order = np.lexsort((pred["t"].to_numpy(), sid))
        pred = pred.iloc[order]
        sid, p = sid[order], p[order]
    cm = pd.Series(p).groupby(sid).cummax().to_numpy()
    first = np.r_[True, sid[1:] != sid[:-1]]
    prev = np.where(first, -np.inf, np.r_[-np.inf, cm[:-1]])
    rec = first | (p > prev)
    return (sid[rec], p[rec], prev[rec], pred["t"].to_numpy(float)[rec],
            pred["d"].to_numpy(float)[rec] if "d" in pred
            else np.hypot(pred["x"], pred["y"]).to_numpy()[rec])


def _entry_times(pred: pd.DataFrame, radius_m: float) -> pd.Series:
    """Sequence -> time (s) of its first sample within ``radius_m`` of the robot (NaN: never)."""
    d = pred["d"].to_numpy(float) if "d" in pred else np.hypot(pred["x"], pred["y"]).to_numpy()
    inside = pred.loc[d <= radius_m]
    return inside.groupby("sequence_id")["t"].min()


def sequence_metrics(pred: pd.DataFrame, sequences: pd.DataFrame | None = None,
                     thresholds=None, *, score: str = "proba",
                     entry_radius_m: float = 1.0) -> SequenceMetrics:
    """The irreversible-decision simulation of sec. 4.1.2, for every threshold.

    A sequence is declared positive at its first sample with probability > threshold
    (irreversibly); it is a TP if the person eventually interacts, else an FP; a sequence
    never crossing is an FN or TN. For TPs the advance time is t_interaction - t_crossing
    (seconds) and the advance distance the distance to the robot at the crossing (metres).

    Parameters
    ----------
    pred : predictions frame (``sequence_id, t, d, interacts, proba``).
    sequences : ``LabelledData.sequences`` (labels and ``t_interaction``); optional.
    thresholds : grid in [0, 1] (default :data:`DEFAULT_THRESHOLDS`, step 0.005).
    """
    thr = np.sort(np.asarray(DEFAULT_THRESHOLDS if thresholds is None else thresholds, float))
    tab = sequence_table(pred, sequences, score=score)
    lab = tab.set_index("sequence_id")["label"]
    t_int = tab.set_index("sequence_id")["t_interaction"]
    n_pos, n_neg = int((lab == 1).sum()), int((lab == 0).sum())
    mx = tab["max_proba"].to_numpy()
    y = tab["label"].to_numpy()
    # counts: a sequence is positive at threshold h iff max p > h
    pos_sorted, neg_sorted = np.sort(mx[y == 1]), np.sort(mx[y == 0])
    tp = n_pos - np.searchsorted(pos_sorted, thr, side="right")
    fp = n_neg - np.searchsorted(neg_sorted, thr, side="right")
    # advance time / distance over TPs from the crossing records
    rs, rv, rprev, rt, rd = _crossing_records(pred, score)
    rlab = lab.reindex(rs).to_numpy()
    keep = rlab == 1
    rs, rv, rprev, rt, rd = rs[keep], rv[keep], rprev[keep], rt[keep], rd[keep]
    adv_t = t_int.reindex(rs).to_numpy() - rt
    t_entry = _entry_times(pred, entry_radius_m).reindex(rs).to_numpy()
    t_entry = np.where(np.isfinite(t_entry), np.fmin(t_entry, t_int.reindex(rs).to_numpy()),
                       t_int.reindex(rs).to_numpy())
    adv_e = t_entry - rt
    lo = np.where(np.isfinite(rprev), np.searchsorted(thr, rprev, side="left"), 0)
    hi = np.searchsorted(thr, rv, side="left")
    n = len(thr)
    cnt, sum_t, sum_d, sum_e, n_before = (np.zeros(n + 1) for _ in range(5))
    for arr, w in ((cnt, np.ones(len(rs))), (sum_t, adv_t), (sum_d, rd), (sum_e, adv_e),
                   (n_before, (adv_e > 0).astype(float))):
        np.add.at(arr, lo, w)
        np.add.at(arr, hi, -w)
    cnt, sum_t, sum_d, sum_e, n_before = (np.cumsum(a)[:n]
                                          for a in (cnt, sum_t, sum_d, sum_e, n_before))
    with np.errstate(invalid="ignore", divide="ignore"):
        curve = pd.DataFrame({
            "threshold": thr, "tp": tp, "fp": fp, "tn": n_neg - fp, "fn": n_pos - tp,
            "tpr": tp / n_pos if n_pos else np.nan,
            "fpr": fp / n_neg if n_neg else np.nan,
            "precision": np.where(tp + fp > 0, tp / np.maximum(tp + fp, 1), np.nan),
            "advance_time_s": np.where(tp > 0, sum_t / np.maximum(cnt, 1), np.nan),
            "advance_distance_m": np.where(tp > 0, sum_d / np.maximum(cnt, 1), np.nan),
            "advance_before_entry_s": np.where(tp > 0, sum_e / np.maximum(cnt, 1), np.nan),
            "share_before_entry": np.where(tp > 0, n_before / np.maximum(cnt, 1), np.nan),
        })
    curve["recall"] = curve["tpr"]
    if n_pos and n_neg:
        f, t, h = roc_curve(y, mx)
        roc = pd.DataFrame({"fpr": f, "tpr": t, "threshold": h})
        auc = auroc(y, mx)
        ap = average_precision(y, mx)
    else:
        roc = pd.DataFrame(columns=["fpr", "tpr", "threshold"])
        auc = ap = float("nan")
    sm = SequenceMetrics(curve, roc, auc, ap, float("nan"), {}, tab, n_pos, n_neg)
    if n_pos:
        sm.recall1 = sm.at_recall(1.0)
        sm.recall1_threshold = float(sm.recall1["threshold"]) if sm.recall1 else float("nan")
    return sm


# =============================================================================================
# bootstrap over sequences
# =============================================================================================

class _Ranker:
    """Weighted AUROC / AP of one fixed set of scores under many bootstrap weightings.

    Each bootstrap replicate weights every *sequence* by its multiplicity in the resample. The
    scores are grouped once into ordered levels -- their unique values, or, when there are more
    than ``levels`` of them, ``levels`` quantile bins (samples in one bin count as tied: the
    AUROC moves by at most the share of pairs inside one bin, < 1/levels) -- and the positive
    and negative counts per (sequence, level) are kept as sparse matrices. A batch of
    replicates is then two sparse products, and the metrics are O(levels) per replicate.
    """

    def __init__(self, y, p, codes, n_seq: int, levels: int = 4096):
        from scipy import sparse
        y = np.asarray(y, float)
        p = np.asarray(p, float)
        codes = np.asarray(codes)
        self.n = len(p)
        if self.n == 0:
            return
        uniq = np.unique(p)
        if len(uniq) <= levels:
            lev = np.searchsorted(uniq, p)
            G = len(uniq)
        else:
            edges = np.unique(np.quantile(p, np.linspace(0, 1, levels + 1)[1:-1]))
            lev = np.searchsorted(edges, p, side="right")
            G = len(edges) + 1
        shape = (n_seq, G)
        self.Hp = sparse.csr_matrix((y, (codes, lev)), shape=shape)
        self.Hn = sparse.csr_matrix((1.0 - y, (codes, lev)), shape=shape)

    def _groups(self, W):
        W = np.atleast_2d(W)
        return (self.Hp.T @ W.T).T, (self.Hn.T @ W.T).T      # (B, G) each

    def auc(self, W) -> np.ndarray:
        """AUROC per replicate (rows of W: weights per sequence); NaN without both classes."""
        W = np.atleast_2d(W)
        if self.n == 0:
            return np.full(len(W), np.nan)
        pos, neg = self._groups(W)
        P, N = pos.sum(1), neg.sum(1)
        below = np.cumsum(neg, axis=1) - neg
        num = np.sum(pos * (below + 0.5 * neg), axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where((P > 0) & (N > 0), num / (P * N), np.nan)

    def ap(self, W) -> np.ndarray:
        """Average precision per replicate (step-wise, levels as thresholds)."""
        W = np.atleast_2d(W)
        if self.n == 0:
            return np.full(len(W), np.nan)
        pos, neg = self._groups(W)
        pos, neg = pos[:, ::-1], neg[:, ::-1]
        P = pos.sum(1)
        tp, fp = np.cumsum(pos, axis=1), np.cumsum(neg, axis=1)
        prec = np.divide(tp, tp + fp, out=np.zeros_like(tp), where=(tp + fp) > 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(P > 0, np.sum(pos * prec, axis=1) / P, np.nan)


_METRICS = ("pooled_auroc", "average_precision", "mean_bin_auroc", "sequence_auroc",
            "sequence_ap")


def resampling_units(pred: pd.DataFrame, by: str = "auto") -> np.ndarray:
    """The independent unit of every row for the bootstrap: its ``person`` when the frame has
    one (``by`` ``auto`` or ``person``), else its ``sequence_id`` (``by="sequence"``)."""
    if by not in ("auto", "person", "sequence"):
        raise ValueError(f"by={by!r}; valid: auto, person, sequence")
    if by != "sequence" and "person" in pred.columns:
        return pred["person"].astype(str).to_numpy()
    if by == "person":
        raise ValueError("resampling persons needs a 'person' column in the predictions")
    return pred["sequence_id"].to_numpy()


class _Bootstrapper:
    """Pre-grouped scorers for the named metrics of one predictions frame; replicates weight
    every resampling unit (person, or sequence) by its multiplicity in the resample."""

    def __init__(self, pred: pd.DataFrame, metric: str, bins=PAPER_BINS, score="proba",
                 seq_index: pd.Index | None = None, by: str = "auto"):
        if metric not in _METRICS:
            raise ValueError(f"unknown metric {metric!r}; valid: {', '.join(_METRICS)}")
        self.metric = metric
        unit = resampling_units(pred, by)
        self.seq_index = seq_index if seq_index is not None else pd.Index(np.unique(unit))
        n_seq = len(self.seq_index)
        codes = self.seq_index.get_indexer(unit)
        if np.any(codes < 0):
            raise ValueError("predictions hold units outside the resampling index")
        y = pred["interacts"].to_numpy()
        p = pred[score].to_numpy(float)
        m = _scored(pred)
        if metric in ("pooled_auroc", "average_precision"):
            self.rankers = [_Ranker(y[m], p[m], codes[m], n_seq)]
        elif metric == "mean_bin_auroc":
            d = pred["d"].to_numpy(float)
            idx = np.where(m, _bin_index(d, bins), -1)
            self.rankers = [_Ranker(y[idx == i], p[idx == i], codes[idx == i], n_seq)
                            for i in range(len(bins))]
        else:
            tab = pd.DataFrame({"sid": pred["sequence_id"].to_numpy(), "y": y, "p": p,
                                "c": codes}).groupby("sid", sort=True).agg(
                y=("y", "max"), p=("p", "max"), c=("c", "first"))
            self.rankers = [_Ranker(tab["y"].to_numpy(), tab["p"].to_numpy(),
                                    tab["c"].to_numpy(), n_seq)]

    def __call__(self, W) -> np.ndarray:
        """Metric per replicate for a (B, n_sequences) weight matrix (or one weight vector)."""
        if self.metric in ("average_precision", "sequence_ap"):
            return self.rankers[0].ap(W)
        if self.metric == "mean_bin_auroc":
            v = np.vstack([r.auc(W) for r in self.rankers])         # (bins, B)
            ok = np.isfinite(v)
            with np.errstate(invalid="ignore"):
                return np.where(ok.any(0), np.nansum(v, 0) / np.maximum(ok.sum(0), 1), np.nan)
        return self.rankers[0].auc(W)


def _replicate_weights(n_seq: int, n_boot: int, seed: int, chunk: int = 100):
    """Batches (<= chunk rows) of bootstrap weights: multiplicity of each sequence in a
    resample of n_seq sequences drawn with replacement."""
    rng = np.random.default_rng(seed)
    done = 0
    while done < n_boot:
        b = min(chunk, n_boot - done)
        draws = rng.integers(0, n_seq, (b, n_seq))
        W = np.zeros((b, n_seq))
        np.add.at(W, (np.repeat(np.arange(b), n_seq), draws.ravel()), 1.0)
        done += b
        yield W


def _exact_metric(pred, metric, bins=PAPER_BINS, score="proba") -> float:
    """The point estimate of a named metric, computed exactly (no score grouping)."""
    if metric == "pooled_auroc":
        return pooled_auroc(pred, score=score)
    if metric == "average_precision":
        return average_precision(pred, score=score)
    if metric == "mean_bin_auroc":
        return mean_bin_auroc(pred, bins, score=score)
    tab = pred.groupby("sequence_id").agg(y=("interacts", "max"), p=(score, "max"))
    if metric == "sequence_auroc":
        return auroc(tab["y"], tab["p"])
    if metric == "sequence_ap":
        return average_precision(tab["y"].to_numpy(), tab["p"].to_numpy())
    raise ValueError(f"unknown metric {metric!r}; valid: {', '.join(_METRICS)}")


def bootstrap_ci(pred: pd.DataFrame, metric: str = "pooled_auroc", *, n_boot: int = 1000,
                 level: float = 0.95, seed: int = 0, bins=PAPER_BINS,
                 score: str = "proba", by: str = "auto") -> dict:
    """Percentile bootstrap interval of a metric, resampling *persons* (or sequences).

    Samples of one person are not independent, so whole persons are resampled when the frame
    has a ``person`` column (``by="auto"``), else whole sequences (each replicate weights every
    sample by its unit's multiplicity; :func:`resampling_units`). The estimate is exact;
    the replicates group the scores into <= 4096 quantile levels (see ``_Ranker``), which
    moves a replicate's AUROC by less than 1/4096.

    Parameters
    ----------
    metric : ``pooled_auroc``, ``average_precision``, ``mean_bin_auroc``, ``sequence_auroc``
        or ``sequence_ap``.
    n_boot : number of replicates.
    level : coverage of the interval (0.95 -> 2.5th and 97.5th percentiles).

    Returns ``dict(estimate, low, high, level, n_boot, n_sequences, n_units, unit)``
    (``n_sequences`` counts the resampled units, kept under that name for older callers).
    """
    b = _Bootstrapper(pred, metric, bins, score, by=by)
    n_seq = len(b.seq_index)
    est = _exact_metric(pred, metric, bins, score)
    reps = (np.concatenate([b(W) for W in _replicate_weights(n_seq, n_boot, seed)])
            if n_boot else np.array([]))
    a = (1 - level) / 2
    reps = reps[np.isfinite(reps)]
    lo, hi = (np.quantile(reps, [a, 1 - a]) if len(reps) else (np.nan, np.nan))
    unit = "person" if by != "sequence" and "person" in pred.columns else "sequence"
    return dict(estimate=est, low=float(lo), high=float(hi), level=level, n_boot=n_boot,
                n_sequences=n_seq, n_units=n_seq, unit=unit)


def bootstrap_bins(pred: pd.DataFrame, *, n_boot: int = 1000, level: float = 0.95,
                   seed: int = 0, bins=PAPER_BINS, score: str = "proba",
                   by: str = "auto") -> dict:
    """Percentile bootstrap intervals of the AUROC within each distance bin and of their mean,
    from one set of replicates (resampling persons, or sequences; see :func:`bootstrap_ci`,
    whose ``mean_bin_auroc`` interval for the same seed this ``mean`` equals).

    Returns ``dict(mean=<bootstrap_ci-like dict>, bins=[dict(low, high), ...] per bin)``; a bin
    whose replicates never hold both classes has NaN bounds."""
    b = _Bootstrapper(pred, "mean_bin_auroc", bins, score, by=by)
    n_seq = len(b.seq_index)
    per, mean = [], []
    for W in (_replicate_weights(n_seq, n_boot, seed) if n_boot else ()):
        v = np.vstack([r.auc(W) for r in b.rankers])                  # (bins, B)
        ok = np.isfinite(v)
        with np.errstate(invalid="ignore"):
            mean.append(np.where(ok.any(0), np.nansum(v, 0) / np.maximum(ok.sum(0), 1), np.nan))
        per.append(v)
    a = (1 - level) / 2

    def bounds(reps):
        reps = reps[np.isfinite(reps)]
        return (tuple(float(x) for x in np.quantile(reps, [a, 1 - a])) if len(reps)
                else (np.nan, np.nan))

    per = np.hstack(per) if per else np.empty((len(bins), 0))
    lo, hi = bounds(np.concatenate(mean) if mean else np.array([]))
    unit = "person" if by != "sequence" and "person" in pred.columns else "sequence"
    return {"mean": dict(estimate=_exact_metric(pred, "mean_bin_auroc", bins, score), low=lo,
                         high=hi, level=level, n_boot=n_boot, n_sequences=n_seq, n_units=n_seq,
                         unit=unit),
            "bins": [dict(zip(("low", "high"), bounds(per[i]))) for i in range(len(bins))]}


def paired_bootstrap_test(pred_a: pd.DataFrame, pred_b: pd.DataFrame,
                          metric: str = "mean_bin_auroc", *, n_boot: int = 1000,
                          level: float = 0.95, seed: int = 0, bins=PAPER_BINS,
                          score: str = "proba", by: str = "auto") -> dict:
    """Paired bootstrap of metric(a) - metric(b) over the same resampled persons (or
    sequences, see :func:`bootstrap_ci`).

    Both frames must score the same sequences (e.g. two configurations' out-of-fold
    predictions on one data set). Returns ``dict(estimate_a, estimate_b, difference, low,
    high, p_value, n_boot)``; ``p_value`` is the two-sided bootstrap p of "no difference"
    (twice the smaller tail share of the replicate differences beyond 0).
    """
    ids_a, ids_b = np.unique(pred_a["sequence_id"]), np.unique(pred_b["sequence_id"])
    if len(ids_a) != len(ids_b) or np.any(ids_a != ids_b):
        raise ValueError("paired test: both prediction frames must cover the same sequences")
    index = pd.Index(np.unique(resampling_units(pred_a, by)))
    ba = _Bootstrapper(pred_a, metric, bins, score, index, by)
    bb = _Bootstrapper(pred_b, metric, bins, score, index, by)
    ea = _exact_metric(pred_a, metric, bins, score)
    eb = _exact_metric(pred_b, metric, bins, score)
    diffs = np.concatenate([ba(W) - bb(W) for W in _replicate_weights(len(index), n_boot, seed)])
    diffs = diffs[np.isfinite(diffs)]
    a = (1 - level) / 2
    lo, hi = np.quantile(diffs, [a, 1 - a])
    p = min(1.0, 2 * min(np.mean(diffs <= 0), np.mean(diffs >= 0)))
    return dict(estimate_a=ea, estimate_b=eb, difference=ea - eb, low=float(lo),
                high=float(hi), p_value=float(p), level=level, n_boot=n_boot)


# =============================================================================================
# the feature ablation grid (sec. 4.1.1, Table 2 and Fig. 3)
# =============================================================================================

def _compatible(model, feature_set: str) -> bool:
    if isinstance(model, str) and model.lower() == "engagement":
        return len(get_feature_set(feature_set).columns) >= 6
    return True


#: The controls every claim is checked against (name -> (model, feature set)), evaluated by
#: the same protocol as the study's models: uniformly random scores; time since the sequence
#: began, alone (logistic regression, so its sign is learnt out of fold); the closest approach
#: so far (minus the minimum distance so far), alone. The same model family on f1 is the
#: "distance alone" control of each model (in the ablation grid itself).
CONTROLS: dict[str, tuple[str, str]] = {
    "random": ("random", "f1"),
    "time_since_start": ("lc", "c_time"),
    "closest_approach": ("lc", "c_closest"),
}
#: the feature-set label of the controls' rows in the ablation table
CONTROL_SET = "control"


def ablation_predictions(data, models: Sequence = ("lc", "rf", "mlp", "lstm"),
                         feature_sets: Sequence[str] = ("f1", "f2", "f3", "f4", "f5", "f6"),
                         *, n_folds: int = 5, seed: int = 0, n_jobs: int | None = None,
                         cache=True, by: str = "auto", controls: bool = False) -> dict:
    """Out-of-fold predictions of every (model, feature set), all fits in one parallel pool.

    Returns ``{(model, feature_set): predictions frame}`` (:func:`cross_val_predict_sequences`
    for each pair, same folds for all). ``engagement`` is evaluated on f5/f6 only (it needs
    head yaw); other pairs with it are skipped. With ``controls`` the :data:`CONTROLS` are
    added under the keys ``(control name, "control")``. Each fold's fit is cached on disk.
    """
    all_tasks, spans, meta = [], {}, {}
    designs = {}
    pairs = [(m, fs, _model_name(m), fs) for fs in feature_sets for m in models
             if _compatible(m, fs)]
    if controls:
        pairs += [(m, fs, name, CONTROL_SET) for name, (m, fs) in CONTROLS.items()]
    for m, fs, name, label in pairs:
        if fs not in designs:
            designs[fs] = _Design.of(data, fs)
        tasks, row_fold = _cv_tasks(m, data, fs, n_folds, seed, designs[fs], by)
        spans[(name, label)] = (len(all_tasks), len(all_tasks) + len(tasks))
        meta[(name, label)] = row_fold
        all_tasks += tasks
    results = _run_tasks(all_tasks, cache, n_jobs, "ablation fits")
    out = {}
    for key, (a, b) in spans.items():
        p, infos = _assemble(all_tasks[a:b], results[a:b], len(meta[key]))
        pred = predictions_frame(data, p, meta[key])
        pred.attrs.update(model=key[0], feature_set=key[1], infos=infos)
        out[key] = pred
    return out


def _metrics_rows(model, fs, pred, sequences, n_boot, seed, bins):
    rows = []

    def add(metric, value, bin_="", ci=None, **counts):
        rows.append(dict(model=model, feature_set=fs, metric=metric, bin=bin_, value=value,
                         ci_low=(ci or {}).get("low", np.nan),
                         ci_high=(ci or {}).get("high", np.nan), **counts))

    y = pred["interacts"].to_numpy()[_scored(pred)]
    counts = dict(n_samples=len(y), n_pos=int(y.sum()), n_neg=int(len(y) - y.sum()))
    for metric, fn in (("pooled_auroc", pooled_auroc), ("average_precision", average_precision)):
        ci = bootstrap_ci(pred, metric, n_boot=n_boot, seed=seed, bins=bins) if n_boot else None
        add(metric, fn(pred), ci=ci, **counts)
    pb = per_bin_auroc(pred, bins)
    bb = bootstrap_bins(pred, n_boot=n_boot, seed=seed, bins=bins) if n_boot else None
    for i, r in enumerate(pb.iloc[:-1].itertuples()):
        add("bin_auroc", r.auroc, r.bin, ci=bb["bins"][i] if bb else None,
            n_samples=r.n_samples, n_pos=r.n_pos, n_neg=r.n_neg, n_sequences=r.n_sequences)
    add("mean_bin_auroc", float(pb["auroc"].iloc[-1]), ci=bb["mean"] if bb else None,
        **counts, n_sequences=int(pb["n_sequences"].iloc[-1]))
    sm = sequence_metrics(pred, sequences)
    ci = bootstrap_ci(pred, "sequence_auroc", n_boot=n_boot, seed=seed) if n_boot else None
    add("sequence_auroc", sm.auroc, ci=ci, n_samples=sm.n_positive + sm.n_negative,
        n_pos=sm.n_positive, n_neg=sm.n_negative)
    return rows


def _ablation_metrics(key, preds, sequences, n_boot, seed, bins):
    rows = []
    for (m, fs), pred in preds.items():
        rows += _metrics_rows(m, fs, pred, sequences, n_boot, seed, bins)
    return pd.DataFrame(rows)


def run_feature_ablation(data, models: Sequence = ("lc", "rf", "mlp", "lstm", "engagement"),
                         feature_sets: Sequence[str] = ("f1", "f2", "f3", "f4", "f5", "f6"),
                         n_folds: int = 5, seed: int = 0, *, n_boot: int = 200,
                         n_jobs: int | None = None, cache=True, bins=PAPER_BINS,
                         return_predictions: bool = False, by: str = "auto",
                         controls: bool = True):
    """The whole sample-level comparison of sec. 4.1.1 as a tidy DataFrame.

    For every (model, feature set): 5-fold out-of-fold predictions by sequence groups, then
    one row per metric -- ``pooled_auroc`` (Table 2), ``average_precision``, ``bin_auroc``
    (one row per distance bin, Fig. 3), ``mean_bin_auroc`` and ``sequence_auroc`` (AUROC of
    max_t p over sequences) -- with a 95% bootstrap interval over sequences (``n_boot``
    replicates; 0 skips them) for the pooled, AP, per-bin, mean-bin and sequence metrics.

    Columns: ``model, feature_set, metric, bin, value, ci_low, ci_high, n_samples, n_pos,
    n_neg, n_sequences`` (``n_sequences``: sequences with a scored sample in the bin, for
    ``bin_auroc`` and ``mean_bin_auroc``; the bins' intervals come from the replicates of the
    mean's, :func:`bootstrap_bins`). The :data:`CONTROLS` (``controls=True``) are rows with ``feature_set ==
    "control"``. Folds group by ``by`` (:func:`fold_assignment`); intervals resample persons
    where the data know them. Fits and the metric table are cached on disk. With
    ``return_predictions`` the result is ``(table, predictions dict)``.
    """
    preds = ablation_predictions(data, models, feature_sets, n_folds=n_folds, seed=seed,
                                 n_jobs=n_jobs, cache=cache, by=by, controls=controls)
    mem = _memory(cache)
    key = _hash(_models_source_hash(), {k: _hash(v["proba"].to_numpy()) for k, v in preds.items()},
                _hash(data.sequences[["sequence_id", "label", "t_interaction"]]),
                _hash(next(iter(preds.values()))[["scored"] + (
                    ["person"] if "person" in data.samples.columns else [])]),
                n_boot, seed, tuple(bins), "v3")
    fn = _ablation_metrics if mem is None else mem.cache(_ablation_metrics,
                                                         ignore=["preds", "sequences"])
    table = fn(key, preds, data.sequences, n_boot, seed, tuple(bins))
    return (table, preds) if return_predictions else table


def ablation_table(table: pd.DataFrame, metric: str = "pooled_auroc") -> pd.DataFrame:
    """Pivot a :func:`run_feature_ablation` table to models x feature sets for one metric."""
    t = table[(table["metric"] == metric)]
    out = t.pivot_table(index="model", columns="feature_set", values="value", aggfunc="first")
    order = [m for m in ("lc", "rf", "mlp", "lstm", "engagement", *CONTROLS) if m in out.index]
    return out.loc[order + [m for m in out.index if m not in order]]


def best_configuration(table: pd.DataFrame, metric: str = "mean_bin_auroc") -> tuple[str, str]:
    """(model, feature set) with the highest ``metric`` in a :func:`run_feature_ablation`
    table."""
    t = table[(table["metric"] == metric) & (table["feature_set"] != CONTROL_SET)]
    t = t.dropna(subset=["value"])
    r = t.loc[t["value"].idxmax()]
    return str(r["model"]), str(r["feature_set"])


# =============================================================================================
# self-supervised learning over days (sec. 4.1.3)
# =============================================================================================

def day_groups(data, n_days: int) -> pd.Series:
    """Sequence -> day group 0..n_days-1: ``n_days`` temporally contiguous, equally sized
    groups of sequences, in order of (``day`` if present, ``t_start``, ``sequence_id``)."""
    seqs = data.sequences
    if len(seqs) < n_days:
        raise ValueError(f"{len(seqs)} sequences cannot fill {n_days} days")
    keys = [c for c in ("day", "t_start", "sequence_id") if c in seqs.columns]
    ordered = seqs.sort_values(keys, kind="mergesort")["sequence_id"].to_numpy()
    grp = np.empty(len(ordered), dtype=int)
    for k, chunk in enumerate(np.array_split(np.arange(len(ordered)), n_days)):
        grp[chunk] = k
    return pd.Series(grp, index=pd.Index(ordered, name="sequence_id"), name="day").sort_index()


def ssl_days(data, model="lstm", feature_set: str = "f5", *, n_days: int = 10,
             n_runs: int = 20, seed: int = 0, n_jobs: int | None = None, cache=True,
             bins=PAPER_BINS) -> pd.DataFrame:
    """Self-supervised learning over "days" (paper, sec. 4.1.3, Fig. 5).

    The sequences are split into ``n_days`` temporally contiguous, equally sized groups
    (:func:`day_groups`). In each of ``n_runs`` runs the order of the groups is shuffled
    (seeded); on day 0 there is no model (constant score 0.5, AUROC 0.5); the model for day k
    is trained from scratch on the groups of days 0..k-1 and scored on day k's group by the
    mean per-bin AUROC. A model trained on a given set of groups is fitted once and reused by
    every run that needs it (same data, same seed: the same model).

    Returns one row per run and day: ``run, day, group, n_train_sequences,
    n_test_sequences, mean_bin_auroc, pooled_auroc``.
    """
    groups = day_groups(data, n_days)
    est = _resolve_model(model, seed)
    des = _Design.of(data, feature_set)
    row_group = groups.reindex(des.g).to_numpy()
    rng = np.random.default_rng(seed)
    perms = [rng.permutation(n_days) for _ in range(n_runs)]
    need: dict[frozenset, set] = {}
    for perm in perms:
        for k in range(1, n_days):
            need.setdefault(frozenset(perm[:k].tolist()), set()).add(int(perm[k]))
    keys = sorted(need, key=lambda s: (len(s), sorted(s)))
    tasks = []
    for s in keys:
        tr = np.flatnonzero(np.isin(row_group, sorted(s)))
        te = np.flatnonzero(np.isin(row_group, sorted(need[s])))
        tasks.append((est, des, tr, te))
    results = _run_tasks(tasks, cache, n_jobs, "ssl fits")
    p_all = {}
    for s, (_, _, _, te), (p, _) in zip(keys, tasks, results):
        full = np.full(len(des.y), np.nan)
        full[te] = p
        p_all[s] = full
    base = predictions_frame(data, np.full(len(des.y), 0.5))
    n_seq_group = groups.value_counts().sort_index()
    rows = []
    cache_scores: dict[tuple, tuple] = {}
    for r, perm in enumerate(perms):
        for k in range(n_days):
            test_group = int(perm[k])
            mask = row_group == test_group
            if k == 0:
                pred = base[mask]
                train_seq = 0
            else:
                s = frozenset(perm[:k].tolist())
                ck = (s, test_group)
                if ck not in cache_scores:
                    pred = base[mask].copy()
                    pred["proba"] = p_all[s][mask]
                    cache_scores[ck] = (mean_bin_auroc(pred, bins), pooled_auroc(pred))
                train_seq = int(sum(n_seq_group[list(s)]))
            if k == 0:
                mb, pa = mean_bin_auroc(pred, bins), pooled_auroc(pred)
            else:
                mb, pa = cache_scores[ck]
            rows.append(dict(run=r, day=k, group=test_group, n_train_sequences=train_seq,
                             n_test_sequences=int(n_seq_group[test_group]),
                             mean_bin_auroc=mb, pooled_auroc=pa))
    out = pd.DataFrame(rows)
    out.attrs.update(model=_model_name(model), feature_set=feature_set, n_fits=len(tasks),
                     infos=[info for _, info in results])
    return out


def ssl_summary(table: pd.DataFrame, metric: str = "mean_bin_auroc") -> pd.DataFrame:
    """Per-day median, quartiles, min and max of an :func:`ssl_days` table."""
    g = table.groupby("day")[metric]
    return pd.DataFrame({"median": g.median(), "q1": g.quantile(0.25), "q3": g.quantile(0.75),
                         "min": g.min(), "max": g.max(),
                         "n_train_sequences": table.groupby("day")["n_train_sequences"].median()})


# =============================================================================================
# robot validation (sec. 4.2)
# =============================================================================================

def waiter_days(data, model="lstm", feature_set: str = "f5", *, n_days: int = 3,
                seed: int = 0, n_jobs: int | None = None, cache=True,
                bins=PAPER_BINS, return_predictions: bool = False):
    """The waiter-robot protocol of sec. 4.2.1.

    The data are split into ``n_days`` temporally contiguous groups (:func:`day_groups`). Day
    0 has no model (constant score, AUROC 0.5). On day k (1..n_days) the k groups collected so
    far are evaluated by k-fold cross-validation with one fold per day (leave one day out);
    for k = 1 a single day cannot be split by days, so its sequences are split into 2 evenly
    sized folds (:func:`fold_assignment`). The scores are the pooled sample AUROC (the paper's
    figure), the mean per-bin AUROC and the average precision of the out-of-fold predictions.

    Returns one row per day: ``day, n_days_available, n_sequences, n_folds, pooled_auroc,
    mean_bin_auroc, average_precision``; with ``return_predictions``, ``(table, {day:
    out-of-fold predictions frame of that day's data})``.
    """
    groups = day_groups(data, n_days)
    est = _resolve_model(model, seed)
    des = _Design.of(data, feature_set)
    row_group = groups.reindex(des.g).to_numpy()
    tasks, plan = [], []
    for k in range(1, n_days + 1):
        avail = np.flatnonzero(row_group < k)
        if k == 1:
            sub = data.sequences[data.sequences["sequence_id"].isin(
                groups.index[groups.to_numpy() == 0])]
            folds = fold_assignment(sub, 2, seed)
            row_fold = folds.reindex(des.g[avail]).to_numpy()
        else:
            row_fold = row_group[avail]
        nf = int(len(np.unique(row_fold)))
        a = len(tasks)
        for f in np.unique(row_fold):
            tasks.append((est, des, avail[row_fold != f], avail[row_fold == f]))
        plan.append((k, avail, nf, a, len(tasks)))
    results = _run_tasks(tasks, cache, n_jobs, "waiter fits")
    base = predictions_frame(data, np.full(len(des.y), 0.5))
    rows = [dict(day=0, n_days_available=0, n_sequences=0, n_folds=0,
                 pooled_auroc=0.5, mean_bin_auroc=0.5, average_precision=np.nan)]
    preds = {}
    for k, avail, nf, a, b in plan:
        p = np.full(len(des.y), np.nan)
        for (_, _, _, te), (pk, _) in zip(tasks[a:b], results[a:b]):
            p[te] = pk
        pred = base.iloc[avail].copy()
        pred["proba"] = p[avail]
        preds[k] = pred
        rows.append(dict(day=k, n_days_available=k, n_sequences=int(pred["sequence_id"].nunique()),
                         n_folds=nf, pooled_auroc=pooled_auroc(pred),
                         mean_bin_auroc=mean_bin_auroc(pred, bins),
                         average_precision=average_precision(pred)))
    out = pd.DataFrame(rows)
    out.attrs.update(model=_model_name(model), feature_set=feature_set,
                     infos=[info for _, info in results])
    return (out, preds) if return_predictions else out


@dataclass
class TransferResult:
    """Result of :func:`transfer`: predictions on the test data and their metrics."""

    predictions: pd.DataFrame
    sequence: SequenceMetrics
    pooled_auroc: float
    mean_bin_auroc: float
    average_precision: float
    threshold: float
    at_threshold: dict = field(default_factory=dict)


def _exact_at(pred, sequences, threshold: float) -> dict:
    """Sequence metrics at one exact threshold (not a grid point)."""
    sm = sequence_metrics(pred, sequences, [threshold])
    return sm.curve.iloc[0].to_dict()


def transfer(train, test, model="lstm", feature_set: str = "f5", *, seed: int = 0,
             threshold: float = 0.86, thresholds=None, cache=True) -> TransferResult:
    """Train on all of ``train`` (the waiter data) and test on ``test`` (the info-robot data),
    sec. 4.2.2: sequence ROC/AUROC, precision, recall and advance time against the threshold,
    and the metrics at ``threshold`` (the paper's 0.86)."""
    pred = fit_predict(model, train, test, feature_set, seed=seed, cache=cache)
    sm = sequence_metrics(pred, test.sequences, thresholds)
    return TransferResult(pred, sm, pooled_auroc(pred), mean_bin_auroc(pred),
                          average_precision(pred), threshold,
                          _exact_at(pred, test.sequences, threshold))
