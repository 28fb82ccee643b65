"""The anticipation view: what a score knows before the person arrives at the robot.

The paper's coffee protocol places the interaction at the *end* of a 5 s stay within 1 m, so its
positive window holds the person already standing at the machine: a score that merely
recognises "someone is here" looks as if it anticipated. This view keeps, of every sequence,
only the samples before its **arrival** and judges the decisions made there.

Arrival (s)
    the first sample within ``radius_m`` (1 m) of the robot; for a positive sequence never
    later than its interaction (``t_interaction``: an event without an entry arrives then).
    A negative that never comes that close has no arrival: all its samples count.
The view at lead time ``h`` (s)
    the samples with ``t < arrival - h``. A sequence with no such sample is left out of the
    view and counted (``n_positive_left_out``, ``n_negative_left_out``): on the coffee data
    some positives start within 1 m, and robot sequences start at the 4 m social radius, so
    few have 5 s of track before arrival.
Sequence level
    a positive counts as detected only if the threshold is crossed in the view (before
    arrival - h); a negative is scored over its view (up to its own first entry within 1 m, the
    whole sequence if it never comes that close). The sequence AUROC is that of the view's
    maxima; the recall is read at a given (stored) threshold.

:func:`lead_time_curve` gives, for leads h = 0, 1, 2, 3, 5 s, the sequence AUROC and the recall
at the threshold, with ``n_positive`` per point; points with fewer than ``min_positive``
positives are marked (``enough`` False) and decide no verdict. Units: seconds, metres.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..config import INTERACTION_RADIUS_M
from .metrics import entry_times, auroc, sequence_table

#: the lead times of the lead-time curve, seconds before arrival
LEAD_TIMES_S = (0.0, 1.0, 2.0, 3.0, 5.0)
#: a lead-time point with fewer positives than this is marked and decides no verdict
MIN_POSITIVES = 10
#: arrival = the first sample within this distance of the robot, metres
ARRIVAL_RADIUS_M = INTERACTION_RADIUS_M
#: the figures of :func:`arrival_decisions` an operating point stores beside its threshold
ARRIVAL_FIGURES = ("n_decided_before_arrival", "share_decided_before_arrival",
                   "median_distance_at_decision_m", "distance_at_decision_range_m",
                   "median_advance_before_arrival_s")


def arrival_times(pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                  radius_m: float = ARRIVAL_RADIUS_M) -> pd.Series:
    """Sequence id -> arrival time (s): the first sample within ``radius_m``; for positives
    (``sequences`` with ``label`` and ``t_interaction``) at the latest the interaction; NaN
    for a sequence that never arrives (a negative that never comes that close)."""
    ids = pd.Index(np.unique(pred["sequence_id"]), name="sequence_id")
    t_entry = entry_times(pred, radius_m).reindex(ids)
    if sequences is not None and "label" in sequences:
        s = sequences.set_index("sequence_id").reindex(ids)
        pos = s["label"] == 1
        t_int = (s["t_interaction"] if "t_interaction" in s else pd.Series(np.nan, index=ids))
        # a positive with no interaction time ends at its last sample (sequence_table's rule)
        last = pred.groupby("sequence_id")["t"].max().reindex(ids)
        t_int = t_int.where(pos).where(~pos | t_int.notna(), last)
        t_entry = pd.Series(np.fmin(t_entry.to_numpy(float), t_int.to_numpy(float)), index=ids)
    return t_entry.rename("t_arrival")


def anticipation_view(pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                      lead_s: float = 0.0, radius_m: float = ARRIVAL_RADIUS_M,
                      _known: tuple | None = None) -> tuple[pd.DataFrame, dict]:
    """The samples of ``pred`` before arrival - ``lead_s`` (see the module docstring), and
    the counts: ``n_positive, n_negative`` (in the view), ``n_positive_left_out,
    n_negative_left_out`` (no sample there), ``n_samples``, ``lead_s``, ``radius_m``.
    ``_known``: ``(arrival per sample, labels)`` already computed for ``pred`` (the lead-time
    curve cuts one frame at several leads)."""
    if lead_s < 0:
        raise ValueError(f"lead_s must be >= 0 s; got {lead_s!r}")
    arr_rows, lab = _known if _known is not None else _arrival_and_labels(pred, sequences,
                                                                          radius_m)
    view = pred.loc[_before(pred, arr_rows, lead_s)]
    kept = pd.Index(np.unique(view["sequence_id"]))
    counts = {"lead_s": float(lead_s), "radius_m": float(radius_m),
              "n_positive": int(lab.reindex(kept).eq(1).sum()),
              "n_negative": int(lab.reindex(kept).eq(0).sum()),
              "n_positive_left_out": int((lab == 1).sum() - lab.reindex(kept).eq(1).sum()),
              "n_negative_left_out": int((lab == 0).sum() - lab.reindex(kept).eq(0).sum()),
              "n_samples": int(len(view))}
    return view, counts


def _labels(pred: pd.DataFrame, sequences: pd.DataFrame | None) -> pd.Series:
    tab = sequence_table(pred, sequences)
    return tab.set_index("sequence_id")["label"]


def _before(pred: pd.DataFrame, arrival_per_sample: np.ndarray, lead_s: float) -> np.ndarray:
    """True for the samples of ``pred`` before their sequence's arrival - ``lead_s`` (s); a
    sequence that never arrives (NaN) keeps every sample."""
    return ~(pred["t"].to_numpy(float) >= arrival_per_sample - float(lead_s))


def before_arrival(pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                   lead_s: float = 0.0, radius_m: float = ARRIVAL_RADIUS_M) -> np.ndarray:
    """The boolean mask of :func:`anticipation_view` over the rows of ``pred``: the samples
    before arrival - ``lead_s`` (s)."""
    arr = arrival_times(pred, sequences, radius_m=radius_m)
    return _before(pred, arr.reindex(pred["sequence_id"].to_numpy()).to_numpy(float), lead_s)


def _arrival_and_labels(pred, sequences, radius_m: float) -> tuple[np.ndarray, pd.Series]:
    """Each sample's sequence arrival time (s, NaN: never) and the sequences' labels."""
    arr = arrival_times(pred, sequences, radius_m=radius_m)
    return arr.reindex(pred["sequence_id"].to_numpy()).to_numpy(float), _labels(pred, sequences)


def view_reading(pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                 lead_s: float = 0.0, threshold: float | None = None,
                 radius_m: float = ARRIVAL_RADIUS_M, min_positive: int = MIN_POSITIVES,
                 _known: tuple | None = None) -> dict:
    """One point of the view: ``auroc`` (sequence AUROC of the view's maxima; None without
    both classes), ``recall`` and ``fpr`` at ``threshold`` (a sequence is positive when its
    view's maximum exceeds it; None without a threshold), ``enough`` (at least
    ``min_positive`` positives) and the counts of :func:`anticipation_view`."""
    view, counts = anticipation_view(pred, sequences, lead_s=lead_s, radius_m=radius_m,
                                     _known=_known)
    out = {**counts, "auroc": None, "recall": None, "fpr": None, "threshold": threshold,
           "enough": counts["n_positive"] >= min_positive}
    if not len(view):
        return out
    tab = sequence_table(view, sequences)
    y, mx = tab["label"].to_numpy(int), tab["max_proba"].to_numpy(float)
    if 0 < y.sum() < len(y):
        out["auroc"] = float(auroc(y, mx))
    if threshold is not None:
        if y.sum():
            out["recall"] = float(np.mean(mx[y == 1] > threshold))
        if (y == 0).sum():
            out["fpr"] = float(np.mean(mx[y == 0] > threshold))
    return out


def lead_time_curve(preds: dict, sequences: pd.DataFrame | None = None, *,
                    thresholds: dict | None = None, leads=LEAD_TIMES_S,
                    radius_m: float = ARRIVAL_RADIUS_M,
                    min_positive: int = MIN_POSITIVES) -> list[dict]:
    """Records ``config, lead_s, auroc, recall, fpr, threshold, n_positive, n_negative,
    n_positive_left_out, n_negative_left_out, enough`` for every configuration of ``preds``
    (name -> predictions frame) and lead time (s); ``thresholds`` (name -> the stored
    operating threshold) sets where recall is read."""
    rows = []
    for name, pred in preds.items():
        th = (thresholds or {}).get(name)
        known = _arrival_and_labels(pred, sequences, radius_m)
        for h in leads:
            r = view_reading(pred, sequences, lead_s=float(h), threshold=th, radius_m=radius_m,
                             min_positive=min_positive, _known=known)
            rows.append({"config": name, **r})
    return rows


def arrival_decisions(pred: pd.DataFrame, sequences: pd.DataFrame | None, threshold: float,
                      *, score: str = "proba", radius_m: float = ARRIVAL_RADIUS_M) -> dict:
    """Where the robot's decisions at ``threshold`` fall against each interacting person's
    arrival (the paper's irreversible decision: the first sample with ``score`` >
    ``threshold``), over the interactions (positive sequences) of ``pred``.

    Returns JSON-able values (None where undefined): ``n_interactions``, ``n_decided`` (the
    threshold is crossed at all), ``n_decided_before_arrival`` (crossed at t < arrival),
    ``share_decided_before_arrival`` (of *all* interactions, so a robot that decides late or
    never scores low), ``median_distance_at_decision_m`` and ``distance_at_decision_range_m``
    ([min, max], metres, over the decided interactions) and ``median_advance_before_arrival_s``
    (arrival - decision over the decided, seconds; negative: decided after arriving)."""
    lab = _labels(pred, sequences)
    p = pred[pred["sequence_id"].isin(lab.index[lab == 1])]
    n = int((lab == 1).sum())
    out = {"threshold": float(threshold), "radius_m": float(radius_m), "n_interactions": n,
           "n_decided": 0, "n_decided_before_arrival": 0,
           "share_decided_before_arrival": None, "median_distance_at_decision_m": None,
           "distance_at_decision_range_m": None, "median_advance_before_arrival_s": None}
    if not n:
        return out
    arr = arrival_times(p, sequences, radius_m=radius_m)
    over = p[p[score].to_numpy(float) > threshold].sort_values(["sequence_id", "t"])
    first = over.groupby("sequence_id", sort=True).head(1)
    d = (first["d"] if "d" in first else np.hypot(first["x"], first["y"])).to_numpy(float)
    ahead = arr.reindex(first["sequence_id"].to_numpy()).to_numpy(float) - first["t"].to_numpy()
    before = int(np.sum(ahead > 0))
    out.update(n_decided=int(len(first)), n_decided_before_arrival=before,
               share_decided_before_arrival=before / n)
    if len(first):
        out.update(median_distance_at_decision_m=float(np.median(d)),
                   distance_at_decision_range_m=[float(d.min()), float(d.max())],
                   median_advance_before_arrival_s=float(np.median(ahead)))
    return out


def anticipation_predictions(preds: dict, sequences: pd.DataFrame | None = None, *,
                             lead_s: float = 0.0, radius_m: float = ARRIVAL_RADIUS_M) -> dict:
    """Every predictions frame of ``preds`` (key -> frame) cut to its anticipation view."""
    return {k: anticipation_view(p, sequences, lead_s=lead_s, radius_m=radius_m)[0]
            for k, p in preds.items()}


__all__ = ["LEAD_TIMES_S", "MIN_POSITIVES", "ARRIVAL_RADIUS_M", "arrival_times",
           "anticipation_view", "view_reading", "lead_time_curve", "anticipation_predictions"]
