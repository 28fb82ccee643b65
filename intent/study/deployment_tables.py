"""Report 07's tables as a reviewer reads them: named columns, times relative to the window
shown, no Python reprs (the dicts and Series of :mod:`intent.study.deployment` stay what the
headline reads)."""
from __future__ import annotations

import math
from typing import Mapping

import pandas as pd

#: the engagement summary's keys (:func:`intent.online.engagement_summary`), in words
SUMMARY_WORDS = {
    "n_engagements": "engage events",
    "engaged_sequences": "sequences engaged",
    "engaged_interacting": "engaged sequences that end in an interaction",
    "precision": "precision (engaged sequences ending in an interaction)",
    "interactions": "interactions in the window",
    "anticipated": "interactions engaged at or before their start",
    "recall": "recall (interactions engaged at or before their start)",
    "late": "interactions engaged only after they started",
    "mean_advance_s": "mean advance time of the anticipated (s)",
    "unmatched_engagements": "engage events outside every labelled sequence",
    "engaged_after_interaction": "... of them after the person's interaction",
}


def _shown(v, nd: int = 3):
    """A value for a table cell: floats rounded to ``nd`` digits, NaN / None as "n/a"."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    if isinstance(v, float):
        return round(v, nd)
    return v


def settings_table(cfg: Mapping, ds) -> pd.DataFrame:
    """What report 07 runs on: the data (``ds``, a :class:`intent.Dataset`) and its sizes
    (``cfg``, :func:`intent.study.deployment.settings`; None: the paper's size)."""
    seqs = ds.data.sequences
    rows = [("data", ds.description),
            ("sequences (positive)", f"{len(seqs)} ({int(seqs['label'].sum())})"),
            ("samples", f"{len(ds.data.samples)} at {ds.data.rate_hz:g} Hz")]
    words = {"n_sequences": "coffee sequences", "max_epochs": "LSTM epoch bound",
             "n_ssl_runs": "SSL runs (model seeds)", "n_ssl_days": "SSL days",
             "waiter_sequences": "waiter walks"}
    rows += [(words.get(k, k), "the paper's size" if v is None else v) for k, v in cfg.items()]
    return pd.DataFrame(rows, columns=["setting", "value"]).set_index("setting")


def scene_summary_table(sc: Mapping, extra: Mapping | None = None) -> pd.DataFrame:
    """A replayed scene (:func:`intent.study.deployment.scene` or ``crowded_scene``) in one
    column: the policy, the window (s), the people in it, every count and rate of its
    engagement summary in words, ``extra`` rows, and the note when there is one."""
    rows = [("policy", sc["policy"].describe()),
            ("window", f"{sc['t1'] - sc['t0']:.0f} s"),
            ("people in the window", int(sc["window"]["track_id"].nunique()))]
    rows += list((extra or {}).items())
    rows += [(SUMMARY_WORDS.get(k, k), _shown(v)) for k, v in sc["summary"].items()
             if k in SUMMARY_WORDS]
    if sc.get("note"):
        rows.append(("note", sc["note"]))
    return pd.DataFrame(rows, columns=["", "value"]).set_index("")


def attention_view(attention: pd.DataFrame, t0: float) -> pd.DataFrame:
    """An :func:`intent.study.deployment.attention_table` with its clock times as seconds
    from the window's start ``t0`` and its numbers rounded."""
    out = attention.copy()
    out.insert(0, "t from window start (s)", (out.pop("t") - t0).round(2))
    return out.round({"probability": 3, "distance_m": 2}).rename(
        columns={"distance_m": "distance (m)", "n_tracked": "people tracked",
                 "others_above": "others at or above the threshold"})


def auroc_table(auc: pd.Series) -> pd.DataFrame:
    """A Series of AUROCs (the ROS4HRI comparison) as a table with named columns."""
    return pd.DataFrame({"ranking": auc.index, "AUROC": auc.round(3).to_numpy()}).set_index(
        "ranking").rename(columns={"AUROC": auc.name or "AUROC"})



def operating_point_table(bundle) -> pd.DataFrame:
    """The operating point stored in ``bundle`` at training time (threshold, rule and the
    validation precision, recall, false-positive rate, advance time) as a one-column table."""
    op = {}
    for k, v in (bundle.operating_point or {}).items():
        if isinstance(v, dict):      # the deployment figures: one row each
            op.update({f"{k}: {kk}": vv for kk, vv in v.items()})
        else:
            op[k] = v
    return pd.Series(op, dtype=object).to_frame("operating point (validation sequences)")


__all__ = ["operating_point_table", "settings_table", "scene_summary_table", "attention_view",
           "auroc_table", "SUMMARY_WORDS"]
