"""The experiment protocols of the paper and beyond, on :class:`intent.LabelledData`.

Feature ablation (sec. 4.1.1, Table 2 and Fig. 3)
    :func:`run_feature_ablation` -- the whole grid of models x feature sets (and the
    :data:`CONTROLS`) as a tidy, cached DataFrame with bootstrap intervals.
Self-supervised learning (sec. 4.1.3)
    :func:`ssl_days` -- 10 contiguous "days", model for day k trained on days < k, 20 runs.
Robot validation (sec. 4.2)
    :func:`waiter_days` (4.2.1) and :func:`transfer` (4.2.2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd

from ..features import get_feature_set
from . import amoc
from .anticipation import anticipation_predictions, before_arrival
from .bootstrap import bootstrap_bins, bootstrap_ci
from ..cache import code_key
from .controls import CONTROL_SET, CONTROLS
from .metrics import (PAPER_BINS, SequenceMetrics, average_precision, mean_bin_auroc,
                      per_bin_auroc, pooled_auroc, predictions_frame, scored_mask,
                      sequence_metrics)
from .runner import (Design, assemble_predictions, cv_tasks, content_hash, task_memory, model_name,
                     resolve_model, run_tasks, fit_predict,
                     fold_assignment)

# =============================================================================================
# the feature ablation grid (sec. 4.1.1, Table 2 and Fig. 3)
# =============================================================================================

def _compatible(model, feature_set: str) -> bool:
    if isinstance(model, str) and model.lower() == "engagement":
        return len(get_feature_set(feature_set).columns) >= 6
    return True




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
    pairs = [(m, fs, model_name(m), fs) for fs in feature_sets for m in models
             if _compatible(m, fs)]
    if controls:
        pairs += [(m, fs, name, CONTROL_SET) for name, (m, fs) in CONTROLS.items()]
    for m, fs, name, label in pairs:
        if fs not in designs:
            designs[fs] = Design.of(data, fs)
        tasks, row_fold = cv_tasks(m, data, fs, n_folds, seed, designs[fs], by)
        spans[(name, label)] = (len(all_tasks), len(all_tasks) + len(tasks))
        meta[(name, label)] = row_fold
        all_tasks += tasks
    results = run_tasks(all_tasks, cache, n_jobs, "ablation fits")
    out = {}
    for key, (a, b) in spans.items():
        p, infos = assemble_predictions(all_tasks[a:b], results[a:b], len(meta[key]))
        pred = predictions_frame(data, p, meta[key])
        pred.attrs.update(model=key[0], feature_set=key[1], infos=infos)
        out[key] = pred
    return out


def metrics_rows(model, fs, pred, sequences, n_boot, seed, bins):
    rows = []

    def add(metric, value, bin_="", ci=None, **counts):
        rows.append(dict(model=model, feature_set=fs, metric=metric, bin=bin_, value=value,
                         ci_low=(ci or {}).get("low", np.nan),
                         ci_high=(ci or {}).get("high", np.nan), **counts))

    y = pred["interacts"].to_numpy()[scored_mask(pred)]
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
        rows += metrics_rows(m, fs, pred, sequences, n_boot, seed, bins)
    return pd.DataFrame(rows)


def anticipation_metrics(preds: dict, data, *, n_boot: int, seed: int, bins=None,
                         lead_s: float = 0.0, exclude=(), cache=True) -> pd.DataFrame:
    """The ablation table of :func:`intent.evaluate.run_feature_ablation` (same columns and
    metrics, bootstrap intervals over the same units) on the anticipation view of each
    ``(model, feature set)`` of ``preds``: only the samples before arrival - ``lead_s``. The
    bins below 1 m are empty there (their AUROC NaN, n 0). ``exclude``: model names left out
    (the presence controls, zero before arrival by construction). Cached on disk like the
    ablation's metrics."""

    bins = tuple(PAPER_BINS if bins is None else bins)
    views = anticipation_predictions({k: p for k, p in preds.items() if k[0] not in exclude},
                                     data.sequences, lead_s=lead_s)
    first = next(iter(views.values()))
    key = content_hash(code_key(_ablation_metrics), "anticipation", float(lead_s),
                {k: content_hash(v["proba"].to_numpy(), v["t"].to_numpy()) for k, v in views.items()},
                content_hash(data.sequences[["sequence_id", "label", "t_interaction"]]),
                content_hash(first[["scored"] + (["person"] if "person" in first.columns else [])]),
                n_boot, seed, bins)
    mem = task_memory(cache)
    fn = _ablation_metrics if mem is None else mem.cache(_ablation_metrics,
                                                         ignore=["preds", "sequences"])
    return fn(key, views, data.sequences, n_boot, seed, bins)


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
    mean's, :func:`bootstrap_bins`). The :data:`CONTROLS` (``controls=True``) are rows with
    ``feature_set == "control"``. Folds group by ``by`` (:func:`fold_assignment`); intervals
    resample persons where the data know them. Fits and the metric table are cached on disk. With
    ``return_predictions`` the result is ``(table, predictions dict)``.
    """
    preds = ablation_predictions(data, models, feature_sets, n_folds=n_folds, seed=seed,
                                 n_jobs=n_jobs, cache=cache, by=by, controls=controls)
    mem = task_memory(cache)
    key = content_hash(code_key(_ablation_metrics), {k: content_hash(v["proba"].to_numpy()) for k, v in preds.items()},
                content_hash(data.sequences[["sequence_id", "label", "t_interaction"]]),
                content_hash(next(iter(preds.values()))[["scored"] + (
                    ["person"] if "person" in data.samples.columns else [])]),
                n_boot, seed, tuple(bins))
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


def best_configuration(table: pd.DataFrame, metric: str = "mean_bin_auroc") -> tuple:
    """(model, feature set) with the highest ``metric`` in a :func:`run_feature_ablation`
    table; ``(None, None)`` when no configuration has a value (e.g. no bin with both classes
    on the anticipation view of a small recording)."""
    t = table[(table["metric"] == metric) & (table["feature_set"] != CONTROL_SET)]
    t = t.dropna(subset=["value"])
    if not len(t):
        return None, None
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
    n_test_sequences, mean_bin_auroc, pooled_auroc`` and the same two AUROCs on the
    anticipation view (``mean_bin_auroc_before_arrival, pooled_auroc_before_arrival``: only the
    samples before each person's arrival within 1 m, :func:`intent.evaluate.anticipation_view`;
    the bins below 1 m are empty there) and as the robot meets people, 2 s ahead
    (``auroc_matched, detected_at_fa10``: :func:`_day_scores`).
    """
    groups = day_groups(data, n_days)
    est = resolve_model(model, seed)
    des = Design.of(data, feature_set)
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
    results = run_tasks(tasks, cache, n_jobs, "ssl fits")
    p_all = {}
    for s, (_, _, _, te), (p, _) in zip(keys, tasks, results):
        full = np.full(len(des.y), np.nan)
        full[te] = p
        p_all[s] = full
    base = predictions_frame(data, np.full(len(des.y), 0.5))
    before = before_arrival(base, data.sequences)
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
                    cache_scores[ck] = _day_scores(pred, before[mask], bins, data.sequences)
                train_seq = int(sum(n_seq_group[list(s)]))
            if k == 0:
                mb, pa, mbv, pav, am, dt = _day_scores(pred, before[mask], bins, data.sequences)
            else:
                mb, pa, mbv, pav, am, dt = cache_scores[ck]
            rows.append(dict(run=r, day=k, group=test_group, n_train_sequences=train_seq,
                             n_test_sequences=int(n_seq_group[test_group]),
                             mean_bin_auroc=mb, pooled_auroc=pa,
                             mean_bin_auroc_before_arrival=mbv,
                             pooled_auroc_before_arrival=pav, auroc_matched=am,
                             detected_at_fa10=dt))
    out = pd.DataFrame(rows)
    out.attrs.update(model=model_name(model), feature_set=feature_set, n_fits=len(tasks),
                     infos=[info for _, info in results])
    return out


#: the horizon (s) at which the SSL days are read as the robot meets people
SSL_HORIZON_S = 2.0


def _day_scores(pred: pd.DataFrame, before: np.ndarray, bins, sequences) -> tuple:
    """Mean per-bin and pooled AUROC of a day's predictions, on all of them and before
    arrival, and as the robot meets people at :data:`SSL_HORIZON_S` (the matched AUROC and the
    share detected at 10 % false alarms, :mod:`intent.evaluate.amoc`; NaN where undefined)."""
    view = pred[before]
    people = amoc.People(pred, sequences)
    s = people.scores(pred)
    auc, _ = amoc.matched_auroc(people, s, amoc.matched_windows(people, SSL_HORIZON_S))
    det = amoc.detection_at_budget(people, s, SSL_HORIZON_S)["detected"]
    return (mean_bin_auroc(pred, bins), pooled_auroc(pred), mean_bin_auroc(view, bins),
            pooled_auroc(view), np.nan if auc is None else auc, np.nan if det is None else det)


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
    est = resolve_model(model, seed)
    des = Design.of(data, feature_set)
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
    results = run_tasks(tasks, cache, n_jobs, "waiter fits")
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
    out.attrs.update(model=model_name(model), feature_set=feature_set,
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
