"""The anticipation view of the study's configurations: each scored only on the samples before
the person's arrival within 1 m (:mod:`intent.evaluate.anticipation`), the presence controls
marked as zero there by construction; its lead-time records, ablation table and the table
beside the paper's protocol (reports 02-06)."""
from __future__ import annotations

import pandas as pd

from .. import evaluate as ev


#: the SSL days' metric as the robot meets people (a column of intent.evaluate.ssl_days: the
#: matched AUROC 2 s before arrival, chance 0.5)
VIEW_METRIC = "auroc_matched"


#: the controls that know only "already there" (zero before arrival by construction)
PRESENCE_CONTROLS = ev.controls.PRESENCE_CONTROLS


def anticipation_study(preds: dict, sequences: pd.DataFrame, thresholds: dict) -> dict:
    """The anticipation view (:mod:`intent.evaluate.anticipation`) of every configuration of
    ``preds`` (name -> predictions frame): ``anticipation`` (name -> the view's reading at
    lead 0: sequence AUROC, recall at its ``thresholds`` entry, counts) and ``lead_time`` (the
    records of :func:`intent.evaluate.lead_time_curve`). The presence controls carry
    ``zero_by_construction``: before arrival their cue is 0, so they rank nothing there."""
    lead = ev.lead_time_curve(preds, sequences, thresholds=thresholds)
    for r in lead:
        r["zero_by_construction"] = r["config"] in PRESENCE_CONTROLS
    at0 = {r["config"]: r for r in lead if r["lead_s"] == 0}
    return {"anticipation": at0, "lead_time": lead,
            "anticipation_rule": ("arrival = the first sample within 1 m (for a positive at the "
                                  "latest its interaction); a sequence is scored on its samples "
                                  "before arrival - h (a negative that never comes within 1 m on "
                                  "all of them); sequences with no such sample are left out and "
                                  "counted; recall at each configuration's operating threshold")}


def anticipation_ablation(preds: dict, data, *, n_boot: int, seed: int, bins=None):
    """The ablation table (:func:`intent.evaluate.run_feature_ablation`'s columns) on the
    anticipation view: every (model, feature set) of ``preds`` scored only on the samples
    before the person's arrival within 1 m, both classes; the presence controls left out (zero
    there by construction). ``data``: the LabelledData of ``preds``; ``bins`` in metres."""
    return ev.anticipation_metrics(preds, data, n_boot=n_boot, seed=seed, bins=bins,
                                   exclude=PRESENCE_CONTROLS)


def anticipation_table(headline: dict, leads=(0.0, 3.0), *,
                       scenario: str | None = None) -> pd.DataFrame:
    """The anticipation view beside the paper's protocol, one row per configuration: the
    paper's sequence AUROC and recall at the operating threshold, then the view's at each of
    ``leads`` (s before arrival) with its positives; presence controls marked as zero by
    construction. ``headline``: :func:`sequence_study`'s (04), or :func:`robot_study`'s with
    ``scenario`` ``"waiter"`` or ``"transfer"`` (06)."""
    if scenario is None:
        paper_view = {headline.get("model_label", "model"): headline,
                      **(headline.get("extra") or {}), **(headline.get("controls") or {})}
    else:
        paper_view = headline[f"{scenario}_sequence"]
    recs = {(r["config"], r["lead_s"]): r for r in headline.get("lead_time") or []
            if scenario is None or r.get("scenario") == scenario}
    rows = {}
    for name, h in paper_view.items():
        op = h.get("operating") or {}
        row = {"paper's protocol: sequence AUROC": h.get("auroc"),
               "recall at the operating threshold": op.get("tpr"),
               "operating threshold": op.get("threshold")}
        for lead in leads:
            r = recs.get((name, float(lead)))
            if r is None:
                continue
            tag = f"{lead:g} s before arrival"
            note = " (zero by construction)" if r.get("zero_by_construction") else \
                ("" if r["enough"] else f" (only {r['n_positive']} positives)")
            row[f"{tag}: sequence AUROC"] = r["auroc"]
            row[f"{tag}: recall"] = r["recall"]
            row[f"{tag}: positives (left out)"] = \
                f"{r['n_positive']} ({r['n_positive_left_out']}){note}"
        rows[name.replace("_", " ")] = row
    return pd.DataFrame(rows).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


__all__ = ["VIEW_METRIC", "PRESENCE_CONTROLS", "anticipation_study", "anticipation_ablation", "anticipation_table"]
