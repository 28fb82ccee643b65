"""Bootstrap intervals and paired tests over resampled persons (or sequences).

Samples of one person (or one sequence) are not independent, so the replicates resample whole
units (:func:`resampling_units`): :func:`bootstrap_ci` (95% percentile interval of a metric),
:func:`bootstrap_bins` (per distance bin and their mean, from one set of replicates) and
:func:`paired_bootstrap_test` (difference of two configurations on the same units).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import sparse

from .metrics import (PAPER_BINS, bin_index, auroc, average_precision, mean_bin_auroc,
                      pooled_auroc, scored_mask)

def sorted_quantile(s: np.ndarray, q) -> np.ndarray:
    """``np.quantile(s, q)`` (method "linear") of an ascending, NaN-free array ``s``, with
    numpy's own arithmetic (virtual index ``(n - 1) q``, its neighbours, the fraction, the
    two-sided lerp) on the sorted array: the same values bit for bit (a test compares them),
    without numpy's partition around every one of thousands of quantiles (15 ms -> 0.1 ms
    for 4,095 quantiles of 5,000 scores)."""
    n = len(s)
    q = np.asarray(q, dtype=float)
    virtual = (n - 1) * q
    prev = np.floor(virtual)
    nxt = prev + 1
    above, below = virtual >= n - 1, virtual < 0
    prev[above], nxt[above] = -1, -1
    prev[below], nxt[below] = 0, 0
    i, j = prev.astype(np.intp), nxt.astype(np.intp)
    gamma = np.asarray(virtual - i, dtype=virtual.dtype)
    a, b = s[i], s[j]
    diff = b - a
    out = np.add(a, diff * gamma)
    np.subtract(b, diff * (1 - gamma), out=out, where=gamma >= 0.5, casting="unsafe")
    return out


class Ranker:
    """Weighted AUROC / AP of one fixed set of scores under many bootstrap weightings.

    Each bootstrap replicate weights every *sequence* by its multiplicity in the resample. The
    scores are grouped once into ordered levels -- their unique values, or, when there are more
    than ``levels`` of them, ``levels`` quantile bins (samples in one bin count as tied: the
    AUROC moves by at most the share of pairs inside one bin, < 1/levels) -- and the positive
    and negative counts per (sequence, level) are kept as sparse matrices. A batch of
    replicates is then two sparse products, and the metrics are O(levels) per replicate.
    """

    def __init__(self, y, p, codes, n_seq: int, levels: int = 4096):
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
            edges = np.unique(sorted_quantile(np.sort(p), np.linspace(0, 1, levels + 1)[1:-1]))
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
        m = scored_mask(pred)
        if metric in ("pooled_auroc", "average_precision"):
            self.rankers = [Ranker(y[m], p[m], codes[m], n_seq)]
        elif metric == "mean_bin_auroc":
            d = pred["d"].to_numpy(float)
            idx = np.where(m, bin_index(d, bins), -1)
            self.rankers = [Ranker(y[idx == i], p[idx == i], codes[idx == i], n_seq)
                            for i in range(len(bins))]
        else:
            tab = pd.DataFrame({"sid": pred["sequence_id"].to_numpy(), "y": y, "p": p,
                                "c": codes}).groupby("sid", sort=True).agg(
                y=("y", "max"), p=("p", "max"), c=("c", "first"))
            self.rankers = [Ranker(tab["y"].to_numpy(), tab["p"].to_numpy(),
                                    tab["c"].to_numpy(), n_seq)]

    def __call__(self, W) -> np.ndarray:
        """Metric per replicate for a (B, n_sequences) weight matrix (or one weight vector)."""
        if self.metric in ("average_precision", "sequence_ap"):
            return self.rankers[0].ap(W)
        if self.metric == "mean_bin_auroc":
            return _mean_over_bins(self.bin_aurocs(W))
        return self.rankers[0].auc(W)

    def bin_aurocs(self, W) -> np.ndarray:
        """(bins, B) AUROC within each distance bin per replicate (metric ``mean_bin_auroc``)."""
        return np.vstack([r.auc(W) for r in self.rankers])


def _mean_over_bins(v: np.ndarray) -> np.ndarray:
    """Per replicate (column of the (bins, B) AUROCs ``v``), the mean over the bins with a
    finite AUROC; NaN where no bin has one."""
    ok = np.isfinite(v)
    with np.errstate(invalid="ignore"):
        return np.where(ok.any(0), np.nansum(v, 0) / np.maximum(ok.sum(0), 1), np.nan)


def _percentile_bounds(reps: np.ndarray, level: float) -> tuple[float, float]:
    """(low, high) percentile interval of the finite replicates at coverage ``level``; NaN
    bounds when no replicate is finite."""
    reps = reps[np.isfinite(reps)]
    a = (1 - level) / 2
    if not len(reps):
        return np.nan, np.nan
    lo, hi = np.quantile(reps, [a, 1 - a])
    return float(lo), float(hi)


def _interval(estimate, bounds, level, n_boot, n_units, pred, by) -> dict:
    """The interval dict of :func:`bootstrap_ci` (``n_sequences`` = ``n_units``, the old name)."""
    unit = "person" if by != "sequence" and "person" in pred.columns else "sequence"
    return dict(estimate=estimate, low=bounds[0], high=bounds[1], level=level, n_boot=n_boot,
                n_sequences=n_units, n_units=n_units, unit=unit)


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
    the replicates group the scores into <= 4096 quantile levels (see ``Ranker``), which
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
    return _interval(est, _percentile_bounds(reps, level), level, n_boot, n_seq, pred, by)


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
        v = b.bin_aurocs(W)
        mean.append(_mean_over_bins(v))
        per.append(v)
    per = np.hstack(per) if per else np.empty((len(bins), 0))
    mean = np.concatenate(mean) if mean else np.array([])
    est = _exact_metric(pred, "mean_bin_auroc", bins, score)
    return {"mean": _interval(est, _percentile_bounds(mean, level), level, n_boot, n_seq,
                              pred, by),
            "bins": [dict(zip(("low", "high"), _percentile_bounds(per[i], level)))
                     for i in range(len(bins))]}


def paired_bootstrap_test(pred_a: pd.DataFrame, pred_b: pd.DataFrame,
                          metric: str = "mean_bin_auroc", *, n_boot: int = 1000,
                          level: float = 0.95, seed: int = 0, bins=PAPER_BINS,
                          score: str = "proba", by: str = "auto",
                          equivalence_margin: float | None = None) -> dict:
    """Paired bootstrap of metric(a) - metric(b) over the same resampled persons (or
    sequences, see :func:`bootstrap_ci`).

    Both frames must score the same sequences (e.g. two configurations' out-of-fold
    predictions on one data set). Returns ``dict(estimate_a, estimate_b, difference, low,
    high, p_value, n_boot)``; ``p_value`` is the two-sided bootstrap p of "no difference"
    (twice the smaller tail share of the replicate differences beyond 0).

    With ``equivalence_margin`` m (in the metric's units) it also returns ``equivalence``, two
    one-sided tests (TOST) of "the difference lies within (-m, +m)": ``p_lower`` (share of
    replicate differences <= -m), ``p_upper`` (share >= +m), ``p`` (the larger), and the
    ``1 - 2 (1 - level)/2`` = 90% interval (``low``, ``high``) for a 95% level: equivalence at
    level 5% holds iff that interval lies inside (-m, +m), i.e. ``p < 0.05``.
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
    out = dict(estimate_a=ea, estimate_b=eb, difference=ea - eb, low=float(lo),
               high=float(hi), p_value=float(p), level=level, n_boot=n_boot)
    if equivalence_margin is not None:
        m = float(equivalence_margin)
        if not m > 0:
            raise ValueError(f"equivalence_margin must be > 0; got {equivalence_margin!r}")
        a2 = 1 - level                      # each one-sided test at 1 - level
        lo2, hi2 = np.quantile(diffs, [a2, 1 - a2])
        pl, pu = float(np.mean(diffs <= -m)), float(np.mean(diffs >= m))
        out["equivalence"] = dict(margin=m, p_lower=pl, p_upper=pu, p=max(pl, pu),
                                  low=float(lo2), high=float(hi2), level=1 - 2 * a2,
                                  equivalent=bool(max(pl, pu) < a2))
    return out
