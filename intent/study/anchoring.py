"""Beyond the paper: labels that teach anticipation.

The paper's positive window is the 10 s before the interaction, which for the coffee heuristic
is the end of the 5 s stay within 1 m: half of it is the person already standing at the robot.
:func:`intent.label.anchor_window` moves the window so that it **ends at arrival** (the first
sample within 1 m); the event is still the self-labeller's, so the labels stay free, and the
samples after arrival train nothing.

:func:`anchoring_comparison` trains the same configurations under both anchorings (same folds,
same cache) and scores both on the *same* evaluation labels, the paper's: on the paper's protocol
(mean per-bin AUROC, sequence AUROC) and on the anticipation view (sequence AUROC and recall
when the decision must come at least h s before arrival), with the operating threshold chosen
on the paper's protocol as in report 04 and, there, the share of interactions decided before
arrival and the distance at the decision (:func:`intent.evaluate.arrival_decisions`).
Controls that learn nothing (random, ``elapsed``, the presence cues) score the same under both
anchorings; ``closest_approach`` and the model on distance alone learn, so they are retrained
under each; the others are run once (anchoring "either"). Units: seconds, metres.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..label import anchor_window
from .claims import OPERATING_RECALL

#: the two places the positive window can end (:data:`intent.label.WINDOW_ANCHORS`)
ANCHORINGS = ("interaction", "arrival")
#: the lead times (s before arrival) the comparison table shows
TABLE_LEADS_S = (0.0, 3.0)


def _paper_labelled(pred: pd.DataFrame, data) -> pd.DataFrame:
    """``pred`` (predictions on re-anchored ``data``'s samples, same rows) with the paper's
    ``interacts`` and ``scored`` back, so both anchorings are scored against one truth."""
    s = data.samples
    if len(pred) != len(s) or not np.array_equal(pred["sequence_id"].to_numpy(),
                                                 s["sequence_id"].to_numpy()):
        raise ValueError("anchoring: the predictions' rows are not the data's samples "
                         f"({len(pred)} rows against {len(s)} samples)")
    out = pred.copy()
    out["interacts"] = s["interacts"].to_numpy()
    out["scored"] = s["scored"].to_numpy()
    return out


def learns_nothing(model) -> bool:
    """True for a control whose scores do not depend on the labels (random scores, a fixed cue):
    it scores the same under both anchorings and is run once."""
    return model == "random" or isinstance(model, ev.CueScore)


def _predict(model, feature_set: str, train, evaluation, *, n_folds: int, seed: int, test):
    if test is None:       # cross-validated on the training data itself
        p = ev.cross_val_predict_sequences(model, train, feature_set, n_folds=n_folds,
                                           seed=seed)
        return _paper_labelled(p, evaluation)
    return ev.fit_predict(model, train, test, feature_set, seed=seed)


def _row(name: str, anchor: str, pred: pd.DataFrame, sequences: pd.DataFrame) -> dict:
    sm = ev.sequence_metrics(pred, sequences)
    op = sm.at_recall(OPERATING_RECALL) or {}
    thr = op.get("threshold")
    arr = ev.arrival_decisions(pred, sequences, thr) if thr is not None else {}
    view, counts = ev.anticipation_view(pred, sequences)
    return {"config": name, "anchoring": anchor,
            "mean_bin_auroc": ev.mean_bin_auroc(pred), "sequence_auroc": sm.auroc,
            "operating_threshold": thr, "recall": op.get("tpr"),
            "precision": op.get("precision"),
            "share_decided_before_arrival": arr.get("share_decided_before_arrival"),
            "median_distance_at_decision_m": arr.get("median_distance_at_decision_m"),
            "median_advance_before_arrival_s": arr.get("median_advance_before_arrival_s"),
            "view_pooled_auroc": ev.pooled_auroc(view) if len(view) else None}


def anchoring_configs(model, feature_set: str, *, name: str) -> dict:
    """The configurations the anchorings are compared on: ``model`` (called ``name``) on
    ``feature_set`` and on distance alone (f1), and the sequence-level controls
    (:data:`intent.evaluate.SEQUENCE_CONTROLS`)."""
    return {f"{name}_{feature_set}": (model, feature_set), f"{name}_f1": (model, "f1"),
            **{n: ev.CONTROLS[n] for n in ev.SEQUENCE_CONTROLS}}


def anchoring_comparison(data, configs: dict, *, n_folds: int, seed: int,
                         test=None) -> dict:
    """Each configuration of ``configs`` (name -> ``(model, feature set)``) trained with the
    paper's window (``"interaction"``) and with the window ending at arrival (``"arrival"``),
    cross-validated on ``data`` (a `LabelledData`, paper's labels) or, with ``test``, trained
    on all of ``data`` and applied to ``test`` (the transfer). Returns ``rows`` (per
    configuration and anchoring: the paper's mean per-bin and sequence AUROC, the operating
    threshold (sequence recall >= 0.95 on the paper's protocol), its recall and precision, the
    share of interactions decided before arrival, the median distance at the decision (m) and
    the time from decision to arrival (s), the pooled AUROC before arrival), ``lead_time``
    (:func:`intent.evaluate.lead_time_curve` records, configs named ``<name> (<anchoring>)``),
    ``labels`` (the re-anchored labeller's counts) and ``rule``."""
    arrival = anchor_window(data, "arrival")
    evaluation = data if test is None else test
    seqs = evaluation.sequences
    rows, preds, thresholds = [], {}, {}
    for anchor, train in zip(ANCHORINGS, (data, arrival)):
        for name, (model, fs) in configs.items():
            if anchor != ANCHORINGS[0] and learns_nothing(model):
                continue
            p = _predict(model, fs, train, data, n_folds=n_folds, seed=seed, test=test)
            r = _row(name, "either (learns nothing)" if learns_nothing(model) else anchor,
                     p, seqs)
            rows.append(r)
            key = name if learns_nothing(model) else f"{name} ({anchor})"
            preds[key], thresholds[key] = p, r["operating_threshold"]
    lead = ev.lead_time_curve(preds, seqs, thresholds=thresholds)
    for r in lead:
        r["zero_by_construction"] = r["config"] in ev.PRESENCE_CONTROLS
    keep = ("window_anchor", "samples_after_arrival_kept_unscored",
            "positive_sequences_arriving_at_start", "positive_samples", "scored_samples")
    return {"rows": rows, "lead_time": lead,
            "labels": {k: arrival.report.get(k) for k in keep},
            "labels_paper": {k: data.report.get(k) for k in keep[3:]},
            "rule": ("both anchorings scored against the paper's labels; operating threshold "
                     f"= the highest with sequence recall >= {OPERATING_RECALL} on the paper's "
                     "protocol; decided before arrival = the first crossing comes before the "
                     "first sample within 1 m (share of all interactions)")}


def anchoring_table(result: dict, leads=TABLE_LEADS_S) -> pd.DataFrame:
    """:func:`anchoring_comparison` as a table: one row per configuration and anchoring, the
    paper's protocol, the robot's decision in arrival terms, and the view at each lead (s)."""
    recs = {(r["config"], r["lead_s"]): r for r in result["lead_time"]}
    out = {}
    for r in result["rows"]:
        key = r["config"] if r["anchoring"] not in ANCHORINGS else \
            f"{r['config']} ({r['anchoring']})"
        row = {"paper: mean per-bin AUROC": r["mean_bin_auroc"],
               "paper: sequence AUROC": r["sequence_auroc"],
               "operating threshold": r["operating_threshold"], "recall": r["recall"],
               "precision": r["precision"],
               "share decided before arrival": r["share_decided_before_arrival"],
               "median distance at decision (m)": r["median_distance_at_decision_m"],
               "median decision to arrival (s)": r["median_advance_before_arrival_s"],
               "before arrival: pooled AUROC": r["view_pooled_auroc"]}
        for lead in leads:
            v = recs.get((key, float(lead)))
            if v is None:
                continue
            tag = f"{lead:g} s before arrival"
            row[f"{tag}: sequence AUROC"] = v["auroc"]
            row[f"{tag}: recall"] = v["recall"]
            row[f"{tag}: positives"] = f"{v['n_positive']}" + ("" if v["enough"] else
                                                                 " (too few)")
        out[key.replace("_", " ")] = row
    return pd.DataFrame(out).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


__all__ = ["ANCHORINGS", "anchoring_configs", "anchoring_comparison", "anchoring_table", "learns_nothing"]
