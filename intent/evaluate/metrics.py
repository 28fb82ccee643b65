"""Sample- and sequence-level metrics of a predictions frame (paper, sec. 4.1.1 and 4.1.2).

A *predictions frame* (:func:`predictions_frame`) is a DataFrame with one row per sample:
``sequence_id, t`` (s), ``d`` (m, distance to the robot), ``interacts`` (0/1 label),
``scored`` (False for history samples, out of every sample-level metric), ``proba``
(P(interacts)) and, for cross-validated predictions, ``fold``.

Sample level: :func:`auroc`, :func:`pooled_auroc` (Table 2), :func:`average_precision`,
:data:`PAPER_BINS` and :func:`per_bin_auroc` / :func:`mean_bin_auroc` (Fig. 3).
Sequence level: :func:`sequence_table` and :func:`sequence_metrics` -- the irreversible
decision at the first threshold crossing: TPR, FPR, precision, advance time (s) and distance
(m), time before the first entry within a radius (s), sequence ROC/AUROC.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.metrics import average_precision_score

from ..config import INTERACTION_RADIUS_M, within
from .roc import roc_auc, roc_curve

#: The paper's seven distance bins (sec. 4.1.1), metres, as [lo, hi) intervals.
PAPER_BINS: tuple[tuple[float, float], ...] = (
    (0.0, 0.75), (0.75, 1.0), (1.0, 1.25), (1.25, 2.0), (2.0, 2.5), (2.5, 3.0), (3.0, math.inf))
#: Labels of :data:`PAPER_BINS`, metres.
BIN_LABELS: tuple[str, ...] = ("<0.75", "0.75-1", "1-1.25", "1.25-2", "2-2.5", "2.5-3", ">=3")
#: Threshold grid of the sequence-level curves: 0 to 1 in steps of 0.005.
DEFAULT_THRESHOLDS = np.round(np.linspace(0.0, 1.0, 201), 3)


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
        "scored": scored_mask(s),
        "proba": proba,
    })
    if "person" in s.columns:
        out["person"] = s["person"].to_numpy()
    if fold is not None:
        out["fold"] = np.asarray(fold)
    return out


def scored_mask(df: pd.DataFrame) -> np.ndarray:
    """Boolean mask of the samples that count in the metrics (all when no ``scored`` column)."""
    if "scored" in df.columns:
        return df["scored"].to_numpy(bool)
    return np.ones(len(df), dtype=bool)


# =============================================================================================
# sample-level metrics
# =============================================================================================

def auroc(y_true, y_score, sample_weight=None) -> float:
    """ROC AUC (scikit-learn's, bit for bit: :mod:`intent.evaluate.roc`); NaN (not an
    exception) when ``y_true`` holds one class only."""
    y_true = np.asarray(y_true)
    classes = np.unique(y_true)
    if len(classes) < 2:
        return float("nan")
    return roc_auc(y_true, y_score, sample_weight=sample_weight, classes=classes)


def _yp(pred_or_y, y_score=None, score: str = "proba"):
    if y_score is None:
        m = scored_mask(pred_or_y)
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
    y, p = _yp(pred_or_y, y_score, score)
    if len(y) == 0 or y.sum() == 0:
        return float("nan")
    return float(average_precision_score(y, p))


def bin_index(d, bins) -> np.ndarray:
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
    pred = pred[scored_mask(pred)]
    d = pred["d"].to_numpy(float) if "d" in pred else np.hypot(pred["x"], pred["y"])
    y = pred["interacts"].to_numpy()
    p = pred[score].to_numpy(float)
    sid = pred["sequence_id"].to_numpy()
    idx = bin_index(d, bins)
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
    # numpy over the samples sorted by sequence (a stable sort): this runs for every
    # configuration, view and bootstrap of a report, and pandas' groupby costs 10x more here
    sid = pred["sequence_id"].to_numpy()
    keep = ~pd.isna(sid)                        # as groupby: no group for a missing id
    order = np.flatnonzero(keep)[np.argsort(sid[keep], kind="stable")]
    ids, start = np.unique(sid[order], return_index=True)

    def top(col):                               # per sequence, NaN skipped (as groupby's max)
        v = pred[col].to_numpy()[order]
        return np.fmax.reduceat(v, start) if len(v) else v

    label, t_last = top("interacts").astype(int), top("t").astype(float)
    t_int = np.full(len(ids), np.nan)
    if sequences is not None:
        at = pd.Index(sequences["sequence_id"]).get_indexer(ids)     # -1: not in sequences
        found = at >= 0

        def given(col):                         # the sequences' value, NaN where absent
            v = sequences[col].to_numpy(float)
            return v[np.where(found, at, 0)] if len(v) else np.full(len(ids), np.nan)

        lab = np.where(found, given("label"), np.nan)
        label = np.where(~np.isnan(lab), lab, label).astype(int)
        if "t_interaction" in sequences:
            t_int = np.where(found, given("t_interaction"), np.nan)
    fill = np.isnan(t_int) & (label == 1)
    t_int[fill] = t_last[fill]
    t_int[label == 0] = np.nan
    return pd.DataFrame({"sequence_id": ids, "label": label, "max_proba": top(score),
                         "t_interaction": t_int})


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


def entry_times(pred: pd.DataFrame, radius_m: float) -> pd.Series:
    """Sequence -> time (s) of its first sample within ``radius_m`` of the robot (NaN: never)."""
    d = pred["d"].to_numpy(float) if "d" in pred else np.hypot(pred["x"], pred["y"]).to_numpy()
    inside = pred.loc[within(d, radius_m)]
    return inside.groupby("sequence_id")["t"].min()


def sequence_metrics(pred: pd.DataFrame, sequences: pd.DataFrame | None = None,
                     thresholds=None, *, score: str = "proba",
                     entry_radius_m: float = INTERACTION_RADIUS_M) -> SequenceMetrics:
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
    t_entry = entry_times(pred, entry_radius_m).reindex(rs).to_numpy()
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
