"""Figures and tables of the data and its labels (notebooks 00-data and 01-labeling)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import paper
from ... import pedestrians
from ...config import INTERACTION_RADIUS_M, STAY_S, STOP_SPEED_M_S, WINDOW_S
from ...features import add_velocity
from ..paper import WALKING_SPEED_M_S
from .figures import (C_CHANCE, C_NEG, C_PAPER, C_POS, LABEL_NAMES, note_figure,
                      load_pyplot, _rng)

# ------------------------------------------------------------------------------------------
# 00-data
# ------------------------------------------------------------------------------------------
def walking_comparison(data, *, real=None):
    """Simulated people beside real pedestrians (UCY zara, ETH hotel; see
    :mod:`intent.pedestrians`): a table of walking speed, path straightness and stop
    durations (median [10 %, 90 %]) with the simulator parameter that sets each, and a figure
    of the three distributions. Returns (table, parameters, figure); a note instead where the
    real data (``../shared/data``) or the simulated tracks are absent."""
    real = pedestrians.load_real() if real is None else real
    if not real:
        return pd.DataFrame({"note": ["real pedestrian data (../shared/data/ucy_zara, "
                                      "eth_hotel) not found: comparison skipped"]}), None, None
    if data.tracks is None:
        return pd.DataFrame({"note": ["no track table: comparison skipped"]}), None, None
    table = pedestrians.compare(data.tracks, real)
    params = pd.DataFrame({"simulator parameter": pd.Series(pedestrians.SIM_PARAMETERS)})
    stats = {"simulated": pedestrians.walking_stats(data.tracks),
             **{k: pedestrians.walking_stats(v) for k, v in real.items()}}
    plt = load_pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2))
    for ax, key, label, bins in ((axes[0], "speed_mps", "walking speed (m/s)",
                                  np.linspace(0.5, 2.5, 41)),
                                 (axes[1], "straightness", "path straightness",
                                  np.linspace(0, 1, 41)),
                                 (axes[2], "stop_s", "stop duration (s)",
                                  np.logspace(-0.2, 2.6, 30))):
        for name, st in stats.items():
            if len(st[key]):
                ax.hist(st[key], bins=bins, density=True, histtype="step", lw=1.5,
                        label=f"{name} (n={len(st[key])})")
        ax.set_xlabel(label)
        if key == "stop_s":
            ax.set_xscale("log")
    axes[0].set_ylabel("density")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return table, params, fig


def data_summary(data) -> pd.DataFrame:
    """Counts, class balance and durations of a :class:`intent.study.StudyData`."""
    lab = data.labelled
    seqs, samples = lab.sequences, lab.samples
    dur = (seqs["t_end"] - seqs["t_start"]).to_numpy(float)
    rows = {
        "sequences": len(seqs),
        "interacting sequences": int(seqs["label"].sum()),
        "non-interacting sequences": int((seqs["label"] == 0).sum()),
        "fraction interacting": float(seqs["label"].mean()) if len(seqs) else math.nan,
        "samples": len(samples),
        "fraction of positive samples": float(samples["interacts"].mean()) if len(samples)
        else math.nan,
        "sample rate (Hz)": lab.rate_hz,
        "median sequence duration (s)": float(np.median(dur)) if len(dur) else math.nan,
        "duration 10-90 % (s)": (f"{np.percentile(dur, 10):.1f} - {np.percentile(dur, 90):.1f}"
                                 if len(dur) else ""),
        "total tracked time (h)": float(dur.sum() / 3600.0),
    }
    for col in ("day", "participant"):
        if col in seqs.columns:
            rows[f"distinct {col}s"] = int(seqs[col].nunique())
    rows["head yaw available"] = "yes" if data.has_head_yaw else "no"
    rows["torso yaw available"] = "yes" if data.has_torso_yaw else "no"
    rows["simulator ground truth"] = "yes" if data.has_truth else "no (recording)"
    rows = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in rows.items()}
    out = pd.DataFrame({"value": pd.Series(rows, dtype=object)})
    out.index.name = data.spec if data.simulated else "recording"
    return out


def compare_sizes(data) -> pd.DataFrame:
    """Sequence counts of these data next to the paper's data set of the same scenario."""

    ref = {"coffee": (paper.COFFEE_SEQUENCES, None), "waiter": (paper.WAITER_SEQUENCES,
                                                                paper.WAITER_SEQUENCES // 2),
           "info": (paper.INFO_SEQUENCES, paper.INFO_SEQUENCES // 2)}
    seqs = data.labelled.sequences
    n_ref, pos_ref = ref.get(data.spec, (None, None))
    missing = "not reported" if data.spec in ref else "- (a recording)"
    return pd.DataFrame({"this run": [len(seqs), int(seqs["label"].sum())],
                         "paper": [missing if n_ref is None else n_ref,
                                   missing if pos_ref is None else pos_ref]},
                        index=["sequences", "interacting sequences"], dtype=object)


def per_day_table(data) -> pd.DataFrame | None:
    """Sequences and class balance per day (when the data have a ``day`` column)."""
    seqs = data.labelled.sequences
    if "day" not in seqs.columns:
        return None
    g = seqs.groupby("day")["label"]
    return pd.DataFrame({"sequences": g.size(), "interacting": g.sum(),
                         "fraction interacting": g.mean().round(3)})


def _speed(samples: pd.DataFrame) -> np.ndarray:
    s = add_velocity(samples[["sequence_id", "t", "x", "y"]])
    return np.hypot(s["vx"].to_numpy(), s["vy"].to_numpy())


def _bearing_to_robot(samples: pd.DataFrame) -> np.ndarray:
    return np.arctan2(-samples["y"].to_numpy(float), -samples["x"].to_numpy(float))


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _unwrapped_deg(a) -> np.ndarray:
    """Angles (radians) as a continuous trace in degrees: no jump at +-180 deg (unwrapped),
    shifted by whole turns so that the trace's median lies in [-180, 180)."""
    a = np.unwrap(np.asarray(a, float))
    if len(a) and np.isfinite(a).any():
        a = a - 2 * np.pi * np.round(np.nanmedian(a) / (2 * np.pi))
    return np.degrees(a)


def trajectory_map(data, *, max_sequences: int = 300, seed: int = 0):
    """Trajectories around the robot (at the origin), coloured by label; the 1 m labelling
    radius and the 4 m social space drawn."""
    plt = load_pyplot()
    lab = data.labelled
    seqs = lab.sequences
    rng = _rng(seed)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.8), sharex=True, sharey=True)
    for ax, label in zip(axes, (0, 1)):
        ids = seqs.loc[seqs["label"] == label, "sequence_id"].to_numpy()
        if len(ids) > max_sequences:
            ids = rng.choice(ids, max_sequences, replace=False)
        sub = lab.samples[lab.samples["sequence_id"].isin(ids)]
        color = C_POS if label else C_NEG
        for _, g in sub.groupby("sequence_id", sort=False):
            ax.plot(g["x"].to_numpy(), g["y"].to_numpy(), color=color, lw=0.6, alpha=0.35)
        for r, ls in ((1.0, "-"), (4.0, "--")):
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(r * np.cos(th), r * np.sin(th), color="k", lw=0.8, ls=ls)
        ax.plot([0], [0], marker="s", color="k", ms=8)
        ax.set_aspect("equal")
        ax.set_title(f"{LABEL_NAMES[label]} ({len(ids)} of {int((seqs['label'] == label).sum())}"
                     f" shown)")
        ax.set_xlabel("x (m, robot forward)")
    axes[0].set_ylabel("y (m, robot left)")
    lim = 4.6
    axes[0].set_xlim(-lim, lim)
    axes[0].set_ylim(-lim, lim)
    fig.suptitle("Trajectories in the robot frame (square: robot; solid: 1 m; dashed: 4 m)")
    fig.tight_layout()
    return fig


def distributions(data):
    """Walking speed and head yaw relative to the direction of the robot, by label."""
    plt = load_pyplot()
    s = data.labelled.samples
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    speed = _speed(s)
    lab = s["interacts"].to_numpy()
    moving = speed > STOP_SPEED_M_S
    top = 2.5                                     # faster samples go to the last bin
    bins = np.linspace(0, top, 51)
    for label, color in ((0, C_NEG), (1, C_POS)):
        axes[0].hist(np.clip(speed[lab == label], 0, top - 1e-9), bins=bins, density=True,
                     histtype="step", lw=1.6, color=color,
                     label=f"{LABEL_NAMES[label]} ({int((lab == label).sum())} samples)")
    axes[0].axvline(WALKING_SPEED_M_S, color=C_PAPER, ls=":", label="mean walking speed cited "
                    "by the paper")
    axes[0].axvline(STOP_SPEED_M_S, color=C_CHANCE, ls="--", lw=1,
                    label=f"standing below {STOP_SPEED_M_S:g} m/s")
    axes[0].set_xlim(0, top)
    axes[0].set_xlabel(f"speed per sample (m/s; >= {top:g} in the last bin)")
    axes[0].set_ylabel("density of samples")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"Walking speed ({100 * (~moving).mean():.0f}% of samples standing)")
    if data.has_head_yaw:
        rel = np.degrees(np.abs(_wrap(s["head_yaw"].to_numpy(float) - _bearing_to_robot(s))))
        b = np.linspace(0, 180, 37)
        for label, color in ((0, C_NEG), (1, C_POS)):
            axes[1].hist(rel[lab == label], bins=b, density=True, histtype="step", lw=1.6,
                         color=color, label=LABEL_NAMES[label])
        axes[1].set_xlabel("|head yaw - bearing to the robot| (deg; 0 = looking at it)")
        axes[1].set_title("Head orientation relative to the robot")
    else:
        axes[1].axis("off")
        axes[1].text(0.5, 0.5, "no head yaw in these data", ha="center", va="center")
    fig.tight_layout()
    return fig


def example_sequences(data, *, n_per_class: int = 2, seed: int = 0):
    """A few sequences over time: distance, and torso / head yaw relative to the robot."""
    plt = load_pyplot()
    lab = data.labelled
    rng = _rng(seed)
    picks = []
    for label in (1, 0):
        ids = lab.sequences.loc[lab.sequences["label"] == label, "sequence_id"].to_numpy()
        # prefer sequences long enough to show something
        n = lab.sequences.set_index("sequence_id").loc[ids, "n_samples"].to_numpy()
        ids = ids[n >= np.median(n)] if len(ids) else ids
        picks += [(label, i) for i in rng.choice(ids, min(n_per_class, len(ids)), replace=False)]
    if not picks:
        return note_figure("no sequences")
    fig, axes = plt.subplots(2, len(picks), figsize=(3.2 * len(picks), 4.6), sharey="row",
                             squeeze=False)
    for j, (label, sid) in enumerate(picks):
        g = lab.samples[lab.samples["sequence_id"] == sid]
        t = g["t"].to_numpy() - g["t"].to_numpy()[0]
        color = C_POS if label else C_NEG
        axes[0, j].plot(t, np.hypot(g["x"], g["y"]), color=color)
        axes[0, j].axhline(1.0, color="k", lw=0.7, ls=":")
        axes[0, j].set_title(f"seq {sid}: {LABEL_NAMES[label]}", fontsize=9)
        brg = _bearing_to_robot(g)
        for col, ls in (("torso_yaw", "-"), ("head_yaw", "--")):
            if col in g.columns:
                axes[1, j].plot(t, _unwrapped_deg(g[col].to_numpy(float) - brg), color=color,
                                ls=ls, label=col.replace("_", " "))
        axes[1, j].set_xlabel("time in sequence (s)")
    axes[0, 0].set_ylabel("distance (m)")
    axes[1, 0].set_ylabel("yaw - bearing to robot (deg,\nunwrapped; 0 = facing it)")
    axes[1, 0].legend(fontsize=8)
    fig.suptitle("Example sequences (positive ones end at the interaction)")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------------------
# 01-labeling
# ------------------------------------------------------------------------------------------
def true_intents(data) -> dict | None:
    """track_id -> the simulated person's true intent (``Simulation.truth``); None for a
    recording (no ground truth)."""
    sim = getattr(data, "simulation", None)
    truth = getattr(sim, "truth", None)
    if truth is None or "true_intent" not in truth:
        return None
    return dict(zip(truth["track_id"], truth["true_intent"]))


def labeling_timeline(untruncated: pd.DataFrame, labelled, *, radius_m=INTERACTION_RADIUS_M,
                      dwell_s=STAY_S, window_s=WINDOW_S, n: int = 3, seed: int = 0, intents: dict | None = None):
    """Distance to the machine over time for ``n`` positive sequences of the *untruncated*
    segmented data (``intent.segment`` output), with the 1 m radius, the 5 s dwell that fires
    the label and the 10 s window of positive samples marked. With ``intents``
    (:func:`true_intents`) each panel names its person's true intent, so a self-label that
    the simulator's truth contradicts is visible."""
    plt = load_pyplot()
    seqs = labelled.sequences
    pos = seqs[seqs["label"] == 1]
    if not len(pos):
        return note_figure("no interacting sequence to show")
    rng = _rng(seed)
    pick = pos.iloc[rng.choice(len(pos), min(n, len(pos)), replace=False)]
    fig, axes = plt.subplots(1, len(pick), figsize=(3.6 * len(pick), 3.4), sharey=True,
                             squeeze=False)
    for ax, (_, row) in zip(axes[0], pick.iterrows()):
        g = untruncated[untruncated["sequence_id"] == row["sequence_id"]]
        if not len(g) or g["track_id"].iloc[0] != row["track_id"]:  # ids not shared: by track
            g = untruncated[(untruncated["track_id"] == row["track_id"])
                            & (untruncated["t"] <= row["t_interaction"] + 1e-6)
                            & (untruncated["t"] >= row["t_start"] - 60.0)]
        t0 = float(g["t"].min()) if len(g) else row["t_start"]
        ti = row["t_interaction"] - t0
        ax.plot(g["t"] - t0, np.hypot(g["x"], g["y"]), color=C_POS, lw=1.4)
        ax.axhline(radius_m, color="k", lw=0.8, ls=":")
        ax.axvspan(ti - window_s, ti, color=C_POS, alpha=0.12, label=f"{window_s:g} s positive window")
        ax.axvspan(ti - dwell_s, ti, color="k", alpha=0.10, label=f"{dwell_s:g} s dwell within {radius_m:g} m")
        ax.axvline(ti, color="k", lw=1.2, label="interaction (label time)")
        truth = (intents or {}).get(row["track_id"])
        ax.set_title(f"sequence {int(row['sequence_id'])}: self-label interacts"
                     + (f"\ntrue intent: {str(truth).replace('_', ' ')}" if truth is not None
                        else "\n(no ground truth)"), fontsize=9,
                     color="k" if truth is None or str(truth).startswith("interact") else C_POS)
        ax.set_xlabel("time since first seen (s)")
    axes[0, 0].set_ylabel("distance to the machine (m)")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle("The distance heuristic at work (samples after the interaction are cut)")
    fig.tight_layout()
    return fig


#: readable names of the keys of the segmentation / labelling reports
_REPORT_NAMES = {"rate_hz": "sample rate (Hz)", "labeller": "labeller",
                 "early_positive": "positive samples before the 10 s window"}


def _readable_key(k: str) -> str:
    k = str(k)
    return _REPORT_NAMES.get(k, k.replace("_", " ").replace(" s ", " (s) ").replace(
        " m ", " (m) "))


def _readable_value(v):
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return int(v) if float(v).is_integer() else round(float(v), 3)
    if isinstance(v, dict):
        return "; ".join(f"{_readable_key(a)}: {_readable_value(b)}" for a, b in v.items())
    return v


def label_report(data) -> pd.DataFrame:
    """What the self-labelling kept and dropped (``LabelledData.report``), as a table with
    readable row names and whole values (integers as integers)."""
    rep = dict(data.labelled.report or {})
    out = pd.DataFrame({"value": pd.Series({_readable_key(k): _readable_value(v)
                                            for k, v in rep.items()}, dtype=object)})
    out.index.name = "self-labelling step"
    return out


def _agreement(data) -> dict | None:
    sim = getattr(data, "simulation", None)
    if sim is None or not hasattr(sim, "agreement"):
        return None
    return sim.agreement(data.labelled)


def label_agreement(data) -> pd.DataFrame:
    """Self-labels against the simulator's ground truth (``Simulation.agreement``): one row
    per true intent, its number of sequences and the share the self-labelling marked as
    interacting.  A recording has no ground truth: the table says so."""
    ag = _agreement(data)
    if ag is None:
        return pd.DataFrame({"note": ["no ground truth: a recording cannot be audited; its "
                                      "self-labels are taken as they are"]})
    n = pd.Series(ag.get("sequences_by_true_intent", {}), dtype=float)
    rate = pd.Series(ag.get("label_rate_by_true_intent", {}), dtype=float)
    out = pd.DataFrame({"sequences": n.astype(int),
                        "share self-labelled interacting": rate.reindex(n.index).round(3)})
    out.index.name = "true intent (simulator)"
    return out.sort_values("sequences", ascending=False)


def label_agreement_summary(data) -> pd.DataFrame:
    """Confusion counts of the self-labels against the true interactions, with precision,
    recall and overall agreement."""
    ag = _agreement(data)
    if ag is None:
        return pd.DataFrame({"note": ["no ground truth (recording)"]})
    tp, fp = ag["true_positive"], ag["false_positive"]
    fn, tn = ag["false_negative"], ag["true_negative"]
    rows = {"sequences": ag["sequences"], "true positives": tp, "false positives": fp,
            "false negatives": fn, "true negatives": tn,
            "precision of the self-labels": round(tp / (tp + fp), 3) if tp + fp else math.nan,
            "recall of the self-labels": round(tp / (tp + fn), 3) if tp + fn else math.nan,
            "agreement (both classes)": round(ag["agreement"], 3)}
    return pd.DataFrame({"value": pd.Series(rows, dtype=object)})


