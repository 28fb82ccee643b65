"""Report 07 (deployment): a robot at work, built from package calls.

* :func:`train_deployment_model` -- train as ``python -m intent train`` does: fit on part of the
  training data, calibrate and choose the threshold on held-out training sequences.
* :func:`scene` -- replay a window chosen to contain interactions (`busy_window`) through the
  predictor and the reaction policy; the events scored against the true interactions.
* :func:`plot_timeline` -- who is attended, when and why: per-person probability over time,
  the threshold, engagement spans and the true interaction times (paper Fig. 6).
* :func:`info_traces` -- probability over time of an interacting and a passing participant
  (paper Fig. 8).
* :func:`ssl_runs` -- the online self-supervised loop repeated over several seeds (spread).

Colours are Okabe-Ito (colour-blind safe); axes in metres and seconds.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from .online import (IntentionPredictor, ReactionPolicy, busy_window, engagement_summary,
                     engagement_table, replay, ssl_over_days)
from .operating import DEFAULT_RULE, calibrate_and_choose, validation_split
from .study.plots import OKABE_ITO

__all__ = ["train_deployment_model", "scene", "plot_timeline", "info_traces", "ssl_runs",
           "ssl_spread"]


def train_deployment_model(data, *, model: str = "lstm", feature_set: str = "f5",
                           seed: int = 0, validation: float = 0.2, rule=DEFAULT_RULE,
                           calibration: str | None = "isotonic", **params):
    """A `ModelBundle` fitted on ``1 - validation`` of ``data`` (by person), calibrated and
    with its threshold chosen on the rest, as ``python -m intent train``."""
    from .features import feature_matrix
    from .modelio import ModelBundle
    from .models import make_model

    fit_ids, val_ids, _ = validation_split(data, validation, seed=seed)
    fit, val = data.subset(fit_ids), data.subset(val_ids)
    est = make_model(model, seed=seed, **params)
    est.fit(feature_matrix(fit.samples, feature_set), fit.samples["interacts"].to_numpy(),
            groups=fit.samples["sequence_id"].to_numpy(),
            sample_weight=fit.samples["scored"].to_numpy(float))
    bundle = ModelBundle(est, feature_set, data.rate_hz, metadata={"model_name": model})
    calibrate_and_choose(bundle, val, rule, calibration)
    return bundle


def scene(bundle, tracks: pd.DataFrame, data, *, length_s: float = 30.0,
          threshold: float | None = None) -> dict:
    """Replay the ``length_s`` window of ``tracks`` that ends at an interaction and holds the
    most people (`busy_window`). Returns ``window, frames, events, policy, table``
    (`engagement_table` of the window's sequences), ``summary`` (`engagement_summary`) and
    ``note`` (why the events are empty, if they are)."""
    t0, t1 = busy_window(tracks, data, length_s=length_s)
    window = tracks[(tracks["t"] >= t0) & (tracks["t"] <= t1)]
    pred = IntentionPredictor(bundle, threshold=threshold)
    policy = ReactionPolicy(model=pred)
    frames, events = replay(window, pred, policy)
    seqs = data.sequences
    inside = seqs[(seqs["t_end"] >= t0) & (seqs["t_start"] <= t1)]
    table = engagement_table(events, inside)
    note = ""
    if not (events["kind"] == "engage").any():
        top = float(frames["probability"].max()) if len(frames) else float("nan")
        note = (f"no engagement: the highest probability in this window is {top:.2f}, below "
                f"the threshold {policy.threshold:.2f} ({policy.threshold_source})")
    return {"window": window, "frames": frames, "events": events, "policy": policy,
            "table": table, "summary": engagement_summary(events, inside), "note": note,
            "t0": t0, "t1": t1}


def plot_timeline(sc: dict, *, title: str = "", max_people: int = 8):
    """Who is attended, when and why: probability over time of the people of a `scene` (the
    ``max_people`` with the highest peak), the threshold, the engaged spans (thick bar at the
    top, coloured as the person) and each true interaction (triangle)."""
    import matplotlib.pyplot as plt

    fr, ev, pol, t0 = sc["frames"], sc["events"], sc["policy"], sc["t0"]
    peak = fr.groupby("track_id")["probability"].max().sort_values(ascending=False)
    ids = list(peak.index[:max_people])
    colour = {tid: OKABE_ITO[i % len(OKABE_ITO)] for i, tid in enumerate(ids)}
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for tid in ids:
        g = fr[fr["track_id"] == tid]
        ax.plot(g["t"] - t0, g["probability"], color=colour[tid], lw=1.4, label=f"person {tid}")
    ax.axhline(pol.threshold, color="k", ls="--", lw=1)
    ax.text(0.0, pol.threshold + 0.01, f"threshold {pol.threshold:.2f}", fontsize=7,
            va="bottom")
    # engaged spans
    start = {}
    t_end = fr["t"].max() if len(fr) else t0
    for e in ev.itertuples(index=False):
        if e.kind == "engage":
            start[e.track_id] = e.t
        elif e.track_id in start:
            a = start.pop(e.track_id)
            ax.plot([a - t0, e.t - t0], [1.04, 1.04], lw=6, solid_capstyle="butt",
                    color=colour.get(e.track_id, "0.4"))
    for tid, a in start.items():
        ax.plot([a - t0, t_end - t0], [1.04, 1.04], lw=6, solid_capstyle="butt",
                color=colour.get(tid, "0.4"))
    tab = sc["table"]
    pos = tab[np.isfinite(tab["t_interaction"])]
    for r in pos.itertuples(index=False):
        if sc["t0"] <= r.t_interaction <= sc["t1"]:
            ax.plot(r.t_interaction - t0, -0.05, marker="^", ms=9,
                    color=colour.get(r.track_id, "0.4"), clip_on=False)
    ax.set_ylim(-0.08, 1.09)
    ax.set_xlim(0, sc["t1"] - t0)
    ax.set_xlabel("time in the window (s)")
    ax.set_ylabel("P(interact)")
    ax.set_title(title or "Who is attended: bar = engaged, triangle = true interaction",
                 fontsize=9)
    ax.legend(fontsize=7, ncol=4, loc="lower left", bbox_to_anchor=(0, 1.08), frameon=False)
    fig.tight_layout()
    return fig


def info_traces(bundle, data, tracks: pd.DataFrame, *, seed: int = 0):
    """Paper Fig. 8: the probability over time of one interacting and one passing sequence of
    ``data`` (drawn with ``seed``), each replayed alone through the online predictor, with the
    distance to the robot (m) and the threshold. Returns ``(figure, table)``."""
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(seed)
    seqs = data.sequences
    picks = {"interacting": rng.choice(seqs.loc[seqs["label"] == 1, "sequence_id"]),
             "passing": rng.choice(seqs.loc[seqs["label"] == 0, "sequence_id"])}
    thr, src = bundle.threshold()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharey=True)
    rows = []
    for ax, (kind, sid) in zip(axes, picks.items()):
        s = seqs.set_index("sequence_id").loc[sid]
        tr = tracks[(tracks["track_id"] == s["track_id"]) & (tracks["t"] >= s["t_start"] - 1)
                    & (tracks["t"] <= s["t_end"] + 1)]
        fr, _ = replay(tr, IntentionPredictor(bundle))
        t = fr["t"] - s["t_start"]
        ax.plot(t, fr["probability"], color=OKABE_ITO[0], label="P(interact)")
        ax.axhline(thr, color="k", ls="--", lw=1, label=f"threshold {thr:.2f}")
        ax2 = ax.twinx()
        ax2.plot(t, fr["distance_m"], color=OKABE_ITO[1], ls=":", label="distance (m)")
        ax2.set_ylim(0, 4.2)
        ax2.set_ylabel("distance to the robot (m)", fontsize=8)
        if np.isfinite(s["t_interaction"]):
            ax.axvline(s["t_interaction"] - s["t_start"], color=OKABE_ITO[2], lw=2,
                       label="interaction")
        cross = fr.loc[fr["probability"] >= thr, "t"]
        rows.append({"kind": kind, "sequence_id": int(sid), "max_probability":
                     float(fr["probability"].max()),
                     "first_above_threshold_s": float(cross.iloc[0] - s["t_start"])
                     if len(cross) else np.nan,
                     "advance_s": float(s["t_interaction"] - cross.iloc[0])
                     if len(cross) and np.isfinite(s["t_interaction"]) else np.nan})
        ax.set_title(f"{kind} participant (sequence {sid})", fontsize=9)
        ax.set_xlabel("time since entering the social space (s)")
        ax.set_ylim(0, 1.02)
        if kind == "interacting":
            ax.legend(fontsize=7, loc="upper left")
            ax2.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel("P(interact)")
    fig.tight_layout()
    return fig, pd.DataFrame(rows)


def ssl_runs(tracks: pd.DataFrame, store_root, *, seeds=(0, 1, 2), **kw) -> pd.DataFrame:
    """`ssl_over_days` once per model seed (each in its own store under ``store_root``); one
    row per (run, day). The spread over runs is what a single curve hides."""
    from pathlib import Path

    out = []
    for s in seeds:
        t = ssl_over_days(tracks, Path(store_root) / f"run{s}", seed=s, **kw)
        out.append(t.assign(run=s))
    return pd.concat(out, ignore_index=True)


def ssl_spread(runs: pd.DataFrame, metric: str = "mean_bin_auroc_on_day") -> pd.DataFrame:
    """Per day: ``median, min, max`` of ``metric`` over the runs of :func:`ssl_runs`."""
    g = runs.groupby("day")[metric]
    return pd.DataFrame({"median": g.median(), "min": g.min(), "max": g.max(),
                         "runs": g.count()}).reset_index()
