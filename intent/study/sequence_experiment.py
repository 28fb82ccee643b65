"""The sequence-level experiment (sec. 4.1.2, report 04; the robots of 06 reuse it): the
model's sequence metrics beside every :data:`intent.evaluate.CONTROLS` on the same folds, each
also on its anticipation view, with the operating point and the table of model and controls.

Results are plain dicts (the notebooks' headline JSON) or DataFrames (their tables).
"""
from __future__ import annotations

import pandas as pd

from .. import evaluate as ev
from .before_arrival import PRESENCE_CONTROLS, anticipation_study
from .claims import OPERATING_RECALL


def operating_point(sm: ev.SequenceMetrics, recall: float = OPERATING_RECALL) -> dict:
    """The curve row at the operating threshold: the highest grid threshold whose sequence
    recall is at least ``recall`` (chosen on these predictions: an in-sample choice, stated
    as such in the reports)."""
    row = sm.at_recall(recall)
    if row:
        row["rule"] = f"highest threshold with sequence recall >= {recall}"
    return row


def sequence_block(pred: pd.DataFrame, sequences: pd.DataFrame, *, n_boot: int, seed: int,
                   threshold: float | None = None) -> tuple[ev.SequenceMetrics, dict]:
    """Sequence metrics of ``pred`` and their headline dict: ``auroc, auroc_ci, operating``,
    the curve at every 0.05 (``thresholds, mean_advance_s, recall, precision``),
    ``recall1`` (the curve at the highest grid threshold with recall 1), ``degenerate`` (why
    the sequence scores cannot rank sequences, or None:
    :func:`intent.evaluate.controls.sequence_score_degeneracy`) and, with ``threshold``,
    ``at_threshold`` (the curve at that exact threshold)."""
    sm = ev.sequence_metrics(pred, sequences)
    ci = ev.bootstrap_ci(pred, "sequence_auroc", n_boot=n_boot, seed=seed) if n_boot else None
    g = sm.grid(0.05)
    out = {"auroc": sm.auroc, "sequence_auroc": sm.auroc,
           "auroc_ci": [ci["low"], ci["high"]] if ci else None,
           "operating": operating_point(sm),
           "thresholds": g["threshold"].tolist(),
           "mean_advance_s": g["advance_time_s"].tolist(),
           "recall": g["tpr"].tolist(), "precision": g["precision"].tolist(),
           "degenerate": ev.controls.sequence_score_degeneracy(pred),
           # the highest grid threshold where recall first reaches 1, and the curve there
           "recall1": ({"threshold": float(sm.recall1_threshold), **sm.recall1}
                       if sm.recall1 else None)}
    out["sequence_auroc_ci"] = out["auroc_ci"]
    if threshold is not None:
        out["at_threshold"] = ev.sequence_metrics(pred, sequences, [threshold]).curve.iloc[0] \
            .to_dict()
    return sm, out


def control_predictions(data, *, n_folds: int, seed: int, by: str = "auto") -> dict:
    """Out-of-fold predictions of every :data:`intent.evaluate.CONTROLS` (cached fits)."""
    return {name: ev.cross_val_predict_sequences(m, data, fs, n_folds=n_folds, seed=seed, by=by)
            for name, (m, fs) in ev.CONTROLS.items()}


def sequence_level_configs(preds: dict) -> dict:
    """``preds`` without the controls refused at sequence level (those not in
    :data:`intent.evaluate.controls.SEQUENCE_CONTROLS`, e.g. the learnt-sign time)."""
    return {n: p for n, p in preds.items() if n not in ev.CONTROLS or n in ev.SEQUENCE_CONTROLS}


def view_blocks(preds: dict, sequences: pd.DataFrame, *, n_boot: int = 0, seed: int = 0,
                lead_s: float = 0.0, threshold: float | None = None) -> dict:
    """:func:`sequence_block` of every predictions frame of ``preds`` (name -> frame) cut to its
    anticipation view at ``lead_s`` (s before arrival): the same fields (AUROC of the view's
    maxima, operating point, the curve; ``advance_before_entry_s`` is the advance to arrival),
    the view's counts, ``n_boot`` replicates for the first name only. The presence controls
    are left out (zero before arrival by construction)."""
    out = {}
    for i, (name, p) in enumerate(preds.items()):
        if name in PRESENCE_CONTROLS:
            continue
        view, counts = ev.anticipation_view(p, sequences, lead_s=lead_s)
        out[name] = {**sequence_block(view, sequences, n_boot=n_boot if i == 0 else 0, seed=seed,
                                      threshold=threshold)[1], **counts}
    return out


def sequence_study(data, model, feature_set: str, *, n_folds: int, seed: int, n_boot: int,
                   label: str | None = None, extra: dict | None = None):
    """The sequence-level experiment (sec. 4.1.2) for ``model`` on ``feature_set`` and for the
    controls, on the same folds, and the anticipation view of each (``label``: the model's
    name there, default ``<model>_<feature set>``; ``extra``: name -> more predictions frames
    shown beside it, e.g. the best configuration and the model on distance alone). Returns
    ``(pred, sm, headline, control_metrics)``:
    ``headline['controls']`` holds the sequence blocks of every
    :data:`intent.evaluate.CONTROLS` and ``control_metrics`` their :class:`intent.evaluate.SequenceMetrics`
    (for the ROC plot: the sequence-level controls,
    :data:`intent.evaluate.controls.SEQUENCE_CONTROLS`)."""
    pred = ev.cross_val_predict_sequences(model, data, feature_set, n_folds=n_folds, seed=seed)
    sm, h = sequence_block(pred, data.sequences, n_boot=n_boot, seed=seed)
    cpreds = control_predictions(data, n_folds=n_folds, seed=seed)
    blocks = {name: sequence_block(p, data.sequences, n_boot=n_boot, seed=seed)
              for name, p in cpreds.items()}
    h["controls"] = {name: b[1] for name, b in blocks.items()}
    h["grouping"] = pred.attrs.get("grouping")
    label = label or f"{pred.attrs.get('model', 'model')}_{feature_set}"
    views = {label: pred, **(extra or {}),
             **{n: cpreds[n] for n in ev.SEQUENCE_CONTROLS if n in cpreds}}
    ops = {label: h["operating"], **{n: b[1]["operating"] for n, b in blocks.items()}}
    for name, p in (extra or {}).items():
        h.setdefault("extra", {})[name] = sequence_block(p, data.sequences, n_boot=0,
                                                         seed=seed)[1]
        ops[name] = h["extra"][name]["operating"]
    thresholds = {n: (o or {}).get("threshold") for n, o in ops.items()}
    h.update(anticipation_study(views, data.sequences, thresholds), model_label=label)
    # the same headline on the anticipation view (the claims judge each claim on both)
    vb = view_blocks(views, data.sequences, n_boot=n_boot, seed=seed)
    mv = vb.pop(label)
    h["anticipation_view"] = {
        **mv, "controls": {n: b for n, b in vb.items() if n not in (extra or {}) or
                           n.endswith("_f1")},
        "model_label": label, "zero_by_construction": list(PRESENCE_CONTROLS),
        "view": "anticipation"}
    return pred, sm, h, {name: blocks[name][0] for name in ev.SEQUENCE_CONTROLS if name in blocks}


def controls_sequence_table(headline: dict) -> pd.DataFrame:
    """The model and its controls side by side at sequence level: AUROC with its interval,
    and recall / precision / advance at the operating threshold."""
    rows = {"model": headline, **(headline.get("controls") or {})}
    out = {}
    for name, h in rows.items():
        op = h.get("operating") or {}
        ci = h.get("auroc_ci")
        out[name] = {"sequence AUROC": h.get("auroc"),
                     "95% CI": f"{ci[0]:.3f}-{ci[1]:.3f}" if ci else "-",
                     "operating threshold": op.get("threshold"), "recall": op.get("tpr"),
                     "precision": op.get("precision"), "advance (s)": op.get("advance_time_s"),
                     "advance before entering 1 m (s)": op.get("advance_before_entry_s"),
                     "share decided before entering 1 m": op.get("share_before_entry"),
                     "distance at the decision (m)": op.get("advance_distance_m"),
                     "refused at sequence level": h.get("degenerate") or ""}
    return pd.DataFrame(out).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


__all__ = ["operating_point", "sequence_block", "control_predictions", "sequence_level_configs", "view_blocks", "sequence_study", "controls_sequence_table"]
