"""Figures and tables of the study's notebooks (one function per figure; no computation that
the evaluation functions do not already provide).

Every figure function returns the :class:`matplotlib.figure.Figure` (shown inline by the
notebook) and accepts ``None`` where a recording lacks what it needs, drawing a short note
instead of failing.  PNG at modest dpi keeps each HTML report well under 5 MB.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: colours of the two classes (non-interacting, interacting) and of the paper's values
C_NEG, C_POS, C_PAPER, C_CHANCE = "#4477aa", "#ee6677", "#222222", "#888888"
LABEL_NAMES = {0: "does not interact", 1: "interacts"}
FIG_DPI = 80
#: a sample is "moving" above this speed (m/s); below it the person stands (or tracker noise)
MOVING_SPEED_M_S = 0.3


def setup() -> None:
    """Plot style for the reports: PNG output, modest dpi, readable fonts."""
    import matplotlib as mpl

    mpl.rcParams.update({"figure.dpi": FIG_DPI, "savefig.dpi": FIG_DPI,
                         "figure.figsize": (8.0, 4.0), "axes.grid": True, "grid.alpha": 0.3,
                         "axes.spines.top": False, "axes.spines.right": False,
                         "font.size": 10, "legend.frameon": False})
    try:
        from matplotlib_inline.backend_inline import set_matplotlib_formats

        set_matplotlib_formats("png")
    except Exception:  # pragma: no cover - outside IPython
        pass


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _note_figure(text: str, size=(8.0, 1.2)):
    plt = _plt()
    fig, ax = plt.subplots(figsize=size)
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, fontsize=11)
    return fig


def _rng(seed=0):
    return np.random.default_rng(seed)


# ------------------------------------------------------------------------------------------
# 00-data
# ------------------------------------------------------------------------------------------
def walking_comparison(data, *, real=None):
    """Simulated people beside real pedestrians (UCY zara, ETH hotel; see
    :mod:`intent.pedestrians`): a table of walking speed, path straightness and stop
    durations (median [10 %, 90 %]) with the simulator parameter that sets each, and a figure
    of the three distributions. Returns (table, parameters, figure); a note instead where the
    real data (``../shared/data``) or the simulated tracks are absent."""
    from . import pedestrians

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
    plt = _plt()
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
    """Counts, class balance and durations of a :class:`intent.report.StudyData`."""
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
    from . import paper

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
    from .features import add_velocity

    s = add_velocity(samples[["sequence_id", "t", "x", "y"]])
    return np.hypot(s["vx"].to_numpy(), s["vy"].to_numpy())


def _bearing_to_robot(samples: pd.DataFrame) -> np.ndarray:
    return np.arctan2(-samples["y"].to_numpy(float), -samples["x"].to_numpy(float))


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def trajectory_map(data, *, max_sequences: int = 300, seed: int = 0):
    """Trajectories around the robot (at the origin), coloured by label; the 1 m labelling
    radius and the 4 m social space drawn."""
    plt = _plt()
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
    plt = _plt()
    s = data.labelled.samples
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    from .paper import WALKING_SPEED_M_S

    speed = _speed(s)
    lab = s["interacts"].to_numpy()
    moving = speed > MOVING_SPEED_M_S
    per_seq = (pd.DataFrame({"sid": s["sequence_id"].to_numpy()[moving], "v": speed[moving],
                             "y": lab[moving]}).groupby("sid").agg(v=("v", "median"),
                                                                   y=("y", "max")))
    bins = np.linspace(0, 2.2, 45)
    for label, color in ((0, C_NEG), (1, C_POS)):
        axes[0].hist(per_seq.loc[per_seq["y"] == label, "v"], bins=bins, density=True,
                     histtype="step", lw=1.6, color=color, label=LABEL_NAMES[label])
    axes[0].axvline(WALKING_SPEED_M_S, color=C_PAPER, ls=":", label="mean walking speed cited "
                    "by the paper")
    axes[0].set_xlabel(f"median speed while moving (> {MOVING_SPEED_M_S:g} m/s), per sequence")
    axes[0].set_ylabel("density of sequences")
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
    plt = _plt()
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
        return _note_figure("no sequences")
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
                axes[1, j].plot(t, np.degrees(_wrap(g[col].to_numpy(float) - brg)), color=color,
                                ls=ls, label=col.replace("_", " "))
        axes[1, j].set_xlabel("time in sequence (s)")
    axes[0, 0].set_ylabel("distance (m)")
    axes[1, 0].set_ylabel("yaw - bearing to robot (deg)")
    axes[1, 0].legend(fontsize=8)
    fig.suptitle("Example sequences (positive ones end at the interaction)")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------------------
# 01-labeling
# ------------------------------------------------------------------------------------------
def labeling_timeline(untruncated: pd.DataFrame, labelled, *, radius_m=1.0, dwell_s=5.0,
                      window_s=10.0, n: int = 3, seed: int = 0):
    """Distance to the machine over time for ``n`` positive sequences of the *untruncated*
    segmented data (``intent.segment`` output), with the 1 m radius, the 5 s dwell that fires
    the label and the 10 s window of positive samples marked."""
    plt = _plt()
    seqs = labelled.sequences
    pos = seqs[seqs["label"] == 1]
    if not len(pos):
        return _note_figure("no interacting sequence to show")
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
        ax.set_title(f"sequence {int(row['sequence_id'])}", fontsize=9)
        ax.set_xlabel("time since first seen (s)")
    axes[0, 0].set_ylabel("distance to the machine (m)")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle("The distance heuristic at work (samples after the interaction are cut)")
    fig.tight_layout()
    return fig


def label_report(data) -> pd.DataFrame:
    """What the self-labelling kept and dropped (``LabelledData.report``), as a table."""
    rep = dict(data.labelled.report or {})
    return pd.DataFrame({"value": pd.Series({k: v for k, v in rep.items()}, dtype=object)})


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


# ------------------------------------------------------------------------------------------
# 02 / 03: the feature ablation
# ------------------------------------------------------------------------------------------
MODEL_ORDER = ("lc", "rf", "mlp", "lstm", "engagement")


def _label(m):
    from .paper import MODEL_LABELS

    return MODEL_LABELS.get(m, m)


def auroc_table(table: pd.DataFrame, metric: str = "pooled_auroc", *, with_paper: bool = True):
    """Models x feature sets of ``metric`` with the 95% bootstrap interval, next to the
    paper's Table 2 (for the pooled AUROC)."""
    from . import paper

    t = table[table["metric"] == metric]
    piv = {}
    for r in t.itertuples():
        ci = (f" [{r.ci_low:.2f}, {r.ci_high:.2f}]" if np.isfinite(r.ci_low) else "")
        piv.setdefault(_label(r.model), {})[r.feature_set] = (
            f"{r.value:.3f}{ci}" if np.isfinite(r.value) else "n/a")
    meas = pd.DataFrame(piv).T
    meas = meas.loc[[_label(m) for m in MODEL_ORDER if _label(m) in meas.index]]
    meas = meas[[f for f in paper.PAPER_FEATURE_SETS if f in meas.columns]].fillna("-")
    if not (with_paper and metric == "pooled_auroc"):
        return meas
    ref = paper.table2().rename(index=_label).reindex(index=meas.index, columns=meas.columns)
    ref = ref.map(lambda v: "-" if pd.isna(v) else f"{v:.3f}")
    return pd.concat({"this run [95% CI over sequences]": meas,
                      "paper, Table 2": ref}, axis=1)


def pooled_bars(table: pd.DataFrame, metric: str = "pooled_auroc"):
    """Grouped bars of ``metric`` (models x feature sets) with 95% intervals; the paper's
    Table 2 values as black ticks."""
    from . import paper

    plt = _plt()
    t = table[table["metric"] == metric]
    models = [m for m in MODEL_ORDER if m in set(t["model"])]
    fsets = [f for f in paper.PAPER_FEATURE_SETS if f in set(t["feature_set"])]
    fig, ax = plt.subplots(figsize=(10, 3.8))
    w = 0.8 / max(1, len(fsets))
    cmap = plt.get_cmap("viridis")
    for j, fs in enumerate(fsets):
        xs, vs, lo, hi = [], [], [], []
        for i, m in enumerate(models):
            r = t[(t["model"] == m) & (t["feature_set"] == fs)]
            if not len(r):
                continue
            r = r.iloc[0]
            xs.append(i + (j - (len(fsets) - 1) / 2) * w)
            vs.append(r["value"])
            lo.append(r["value"] - r["ci_low"] if np.isfinite(r["ci_low"]) else 0)
            hi.append(r["ci_high"] - r["value"] if np.isfinite(r["ci_high"]) else 0)
            ref = paper.TABLE2_POOLED_AUROC.get(m, {}).get(fs) if metric == "pooled_auroc" else None
            if ref is not None:
                ax.plot([xs[-1] - w / 2, xs[-1] + w / 2], [ref, ref], color=C_PAPER, lw=2)
        ax.bar(xs, vs, width=w * 0.95, color=cmap(j / max(1, len(fsets) - 1)), label=fs,
               yerr=[lo, hi], capsize=2, error_kw={"lw": 0.8})
    ax.axhline(0.5, color=C_CHANCE, ls=":", lw=1)
    ax.set_xticks(range(len(models)), [_label(m) for m in models])
    ax.set_ylim(0.3, 1.0)
    ax.set_ylabel(metric.replace("_", " "))
    ax.plot([], [], color=C_PAPER, lw=2, label="paper (Table 2)")
    ax.legend(ncol=len(fsets) + 1, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1))
    ax.set_title("Sample-level AUROC, all samples pooled (bars: this run, 95% CI over sequences)")
    fig.tight_layout()
    return fig


def controls_table(table: pd.DataFrame) -> pd.DataFrame:
    """The controls of :data:`intent.evaluate.CONTROLS` beside the best model of the run, on the
    same samples and folds: pooled, mean per-bin and sequence AUROC (with the 95% intervals
    where computed). A result that a control also reaches could have come by accident."""
    from . import evaluate

    t = table[table["feature_set"] == evaluate.CONTROL_SET]
    best = evaluate.best_configuration(table, "mean_bin_auroc")
    t = pd.concat([t, table[(table["model"] == best[0]) & (table["feature_set"] == best[1])]])
    rows = {}
    for r in t.itertuples():
        if r.metric not in ("pooled_auroc", "mean_bin_auroc", "sequence_auroc"):
            continue
        name = (r.model.replace("_", " ") if r.feature_set == evaluate.CONTROL_SET
                else f"best model: {_label(r.model)} {r.feature_set}")
        ci = f" [{r.ci_low:.3f}, {r.ci_high:.3f}]" if np.isfinite(r.ci_low) else ""
        rows.setdefault(name, {})[r.metric.replace("_", " ")] = f"{r.value:.3f}{ci}"
    return pd.DataFrame(rows).T


def per_bin_grid(table: pd.DataFrame):
    """The paper's Fig. 3: AUROC per distance bin (columns, plus the mean over bins) for each
    model (rows), one bar per feature set; dotted line: chance (0.5)."""
    from . import evaluate, paper

    plt = _plt()
    t = table[table["metric"].isin(["bin_auroc", "mean_bin_auroc"])]
    models = [m for m in MODEL_ORDER if m in set(t["model"])]
    fsets = [f for f in paper.PAPER_FEATURE_SETS if f in set(t["feature_set"])]
    # the table's own bins, in order (the paper's seven unless the ablation used others)
    cols = list(dict.fromkeys(t.loc[t["metric"] == "bin_auroc", "bin"])) or \
        list(evaluate.BIN_LABELS)
    cols.append("mean")
    fig, axes = plt.subplots(len(models), len(cols), figsize=(13, 1.7 * len(models) + 0.8),
                             sharey=True, squeeze=False)
    cmap = plt.get_cmap("viridis")
    for i, m in enumerate(models):
        for j, col in enumerate(cols):
            ax = axes[i, j]
            if col == "mean":
                r = t[(t["model"] == m) & (t["metric"] == "mean_bin_auroc")]
            else:
                r = t[(t["model"] == m) & (t["metric"] == "bin_auroc") & (t["bin"] == col)]
            r = r.set_index("feature_set")
            vals = [r["value"].get(f, np.nan) for f in fsets]
            ax.bar(range(len(fsets)), vals, color=[cmap(k / max(1, len(fsets) - 1))
                                                   for k in range(len(fsets))])
            if col == "mean" and "ci_low" in r:
                lo = [r["ci_low"].get(f, np.nan) for f in fsets]
                hi = [r["ci_high"].get(f, np.nan) for f in fsets]
                ax.vlines(range(len(fsets)), lo, hi, color="k", lw=0.8)
            ax.axhline(0.5, color=C_CHANCE, ls=":", lw=1)
            ax.set_ylim(0.0, 1.0)
            ax.set_xticks([])
            ax.grid(False)
            if i == 0:
                ax.set_title(f"{col} m" if col != "mean" else "mean over bins", fontsize=9)
            if j == 0:
                ax.set_ylabel(_label(m))
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(k / max(1, len(fsets) - 1)))
               for k in range(len(fsets))]
    fig.legend(handles, fsets, ncol=len(fsets), loc="lower center", fontsize=9)
    fig.suptitle("AUROC within distance bins (like the paper's Fig. 3); dotted: chance")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def best_vs_paper_choice(table: pd.DataFrame, preds: dict, *, n_boot: int = 200,
                         seed: int = 0) -> pd.DataFrame:
    """Paired bootstrap (over sequences) of the mean per-bin AUROC of the best configuration of
    this run against the paper's choice (LSTM on f5), from
    :func:`intent.evaluate.run_feature_ablation` with ``return_predictions=True``."""
    from . import evaluate, paper

    best = evaluate.best_configuration(table, "mean_bin_auroc")
    choice = tuple(paper.PAPER_CHOICE)
    if choice not in preds:
        return pd.DataFrame({"note": [f"the paper's choice {choice} was not evaluated here"]})
    t = evaluate.paired_bootstrap_test(preds[best], preds[choice], "mean_bin_auroc",
                                       n_boot=n_boot, seed=seed)
    row = {"best of this run": f"{_label(best[0])} {best[1]}",
           "its mean per-bin AUROC": t["estimate_a"],
           "paper's choice": f"{_label(choice[0])} {choice[1]}",
           "paper's choice, this run": t["estimate_b"], "difference": t["difference"],
           "95% CI of the difference": f"[{t['low']:.3f}, {t['high']:.3f}]",
           "bootstrap p (no difference)": t["p_value"], "replicates": t["n_boot"]}
    return pd.DataFrame({"value": pd.Series(row, dtype=object)}).map(
        lambda v: round(v, 3) if isinstance(v, float) else v)


# ------------------------------------------------------------------------------------------
# 04 / 06: sequence level
# ------------------------------------------------------------------------------------------
#: line styles of the controls on the sequence ROC
_CONTROL_STYLE = {"random": ("#777777", ":"), "time_since_start": ("#ccbb44", "-."),
                  "closest_approach": ("#66ccee", "--")}


def sequence_level(sm, *, title: str = "", mark_threshold: float | None = None,
                   paper_auroc: float | None = None, controls: dict | None = None,
                   distance_labels: bool = True):
    """The paper's Fig. 4 / Fig. 8: sequence ROC with the controls beside the model (left);
    precision, recall, the mean advance time to the interaction and the mean advance before
    the person first enters 1 m, against the threshold (middle; the 5 s stay and the 10 s
    window marked); mean distance to the robot at the decision (right; 1 m marked)."""
    plt = _plt()
    fig, (a0, a1, a3) = plt.subplots(1, 3, figsize=(14, 3.9),
                                     gridspec_kw={"width_ratios": [1, 1.3, 0.9]})
    for name, csm in (controls or {}).items():
        col, ls = _CONTROL_STYLE.get(name, ("#999999", ":"))
        a0.plot(csm.roc["fpr"], csm.roc["tpr"], color=col, ls=ls, lw=1.3,
                label=f"control: {name.replace('_', ' ')}, AUROC {csm.auroc:.3f}")
    a0.plot(sm.roc["fpr"], sm.roc["tpr"], color=C_POS, lw=1.8,
            label=f"this run, AUROC {sm.auroc:.3f}")
    a0.plot([0, 1], [0, 1], color=C_CHANCE, ls=":")
    if paper_auroc is not None:
        a0.plot([], [], " ", label=f"paper: AUROC about {paper_auroc}")
    a0.set_xlabel("false positive rate (sequences)")
    a0.set_ylabel("true positive rate = recall")
    a0.set_title(f"Sequence-level ROC ({sm.n_positive} interacting, {sm.n_negative} not)")
    a0.legend(loc="lower right", fontsize=8)
    c = sm.curve
    a1.plot(c["threshold"], c["tpr"], color=C_POS, label="recall")
    a1.plot(c["threshold"], c["precision"], color=C_NEG, label="precision")
    a1.set_xlabel("threshold on P(interacts)")
    a1.set_ylim(0, 1.02)
    a2 = a1.twinx()
    a2.plot(c["threshold"], c["advance_time_s"], color="k", ls="--",
            label="advance to the interaction (s)")
    if "advance_before_entry_s" in c:
        a2.plot(c["threshold"], c["advance_before_entry_s"], color="#aa3377", ls="-.",
                label="advance before entering 1 m (s)")
    if distance_labels:
        for v, txt in ((5.0, "5 s stay"), (10.0, "10 s window")):
            a2.axhline(v, color="#bbbbbb", lw=0.8, ls=":")
            a2.text(0.01, v, txt, fontsize=7, color="#777777", va="bottom")
    a2.set_ylabel("mean over TPs (s)")
    a2.grid(False)
    if mark_threshold is not None:
        a1.axvline(mark_threshold, color="#999933", lw=1.2, label=f"threshold {mark_threshold:g}")
    if np.isfinite(sm.recall1_threshold):
        a1.axvline(sm.recall1_threshold, color="#aa3377", lw=1, ls=":",
                   label=f"last threshold with recall 1 ({sm.recall1_threshold:.2f})")
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    a1.legend(h1 + h2, l1 + l2, fontsize=8, loc="lower left")
    a1.set_title("Irreversible decision at the first crossing")
    a3.plot(c["threshold"], c["advance_distance_m"], color="k")
    a3.axhline(1.0, color="#bbbbbb", lw=0.8, ls=":")
    a3.text(0.01, 1.0, "1 m", fontsize=7, color="#777777", va="bottom")
    a3.set_xlabel("threshold on P(interacts)")
    a3.set_ylabel("mean distance at the decision (m)")
    a3.set_title("How far away the person is when detected")
    if mark_threshold is not None:
        a3.axvline(mark_threshold, color="#999933", lw=1.2)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def operating_points(sm, thresholds) -> pd.DataFrame:
    """Recall, precision, FPR and mean advance time / distance at a few thresholds (grid
    points nearest to them), plus the last threshold where recall is 1."""
    rows = {}
    for name, th in thresholds.items():
        if th is None or not np.isfinite(th):
            continue
        r = sm.at(th)
        rows[name] = r
    if np.isfinite(sm.recall1_threshold):
        rows["last threshold with recall 1"] = sm.recall1
    out = pd.DataFrame(rows).T
    cols = ["threshold", "tp", "fp", "fn", "tn", "tpr", "precision", "fpr", "advance_time_s",
            "advance_distance_m"]
    out = out[[c for c in cols if c in out.columns]].rename(
        columns={"tpr": "recall", "advance_time_s": "advance (s)",
                 "advance_distance_m": "distance at decision (m)"})
    return out.astype(float).round(3)


#: colour-blind-safe colours (Okabe-Ito)
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
             "#000000")


def cross_fitted_calibration(pred: pd.DataFrame, method: str = "isotonic") -> pd.DataFrame:
    """``pred`` with ``proba`` calibrated fold by fold: each fold's probabilities mapped by a
    calibration (`intent.operating.fit_calibration`) fitted on the other folds' predictions, so
    no sample is calibrated on itself. Needs a ``fold`` column (out-of-fold predictions)."""
    from .operating import fit_calibration

    out = pred.copy()
    for f in np.unique(pred["fold"]):
        m = (pred["fold"] == f).to_numpy()
        out.loc[m, "proba"] = fit_calibration(pred[~m], method)(pred.loc[m, "proba"])
    return out


def reliability(preds: dict, *, n_bins: int = 10, title: str = ""):
    """Reliability diagram: observed interaction rate against mean predicted probability in
    ``n_bins`` bins of scored samples, one line per entry of ``preds`` (name -> predictions
    frame), with its Brier score in the legend; bar heights below: samples per bin."""
    from .operating import brier_score, reliability_table

    plt = _plt()
    fig, (ax, axn) = plt.subplots(2, 1, figsize=(5.2, 5.2), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    ax.plot([0, 1], [0, 1], color="0.6", ls=":", lw=1, label="perfect calibration")
    width = 1.0 / n_bins / (len(preds) + 1)
    for i, (name, pred) in enumerate(preds.items()):
        rel = reliability_table(pred, n_bins=n_bins)
        sc = pred["scored"].to_numpy(bool) if "scored" in pred else np.ones(len(pred), bool)
        b = brier_score(pred.loc[sc, "interacts"], pred.loc[sc, "proba"])
        ok = rel["n"] > 0
        c = OKABE_ITO[i % len(OKABE_ITO)]
        ax.plot(rel.loc[ok, "mean_predicted"], rel.loc[ok, "observed_rate"], "-", color=c,
                marker="os^D"[i % 4], label=f"{name} (Brier {b:.3f})")
        axn.bar(rel["bin_low"] + (i + 0.5) * width, rel["n"], width=width, color=c)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_ylabel("observed share interacting")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title or "Reliability of the probabilities (scored samples)", fontsize=9)
    axn.set_yscale("log")
    axn.set_ylabel("samples")
    axn.set_xlabel("predicted P(interact), binned")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------------------
# 05: self-supervised days; 06: the waiter
# ------------------------------------------------------------------------------------------
def ssl_boxplots(tab: pd.DataFrame, metric: str = "mean_bin_auroc"):
    """The paper's Fig. 5: AUROC of the model of each day over the shuffled runs."""
    plt = _plt()
    days = sorted(tab["day"].unique())
    data = [tab.loc[tab["day"] == d, metric].dropna().to_numpy() for d in days]
    fig, ax = plt.subplots(figsize=(9, 3.8))
    ax.boxplot(data, positions=days, widths=0.6, medianprops={"color": C_POS, "lw": 2})
    ax.axhline(0.5, color=C_CHANCE, ls=":")
    ntr = tab.groupby("day")["n_train_sequences"].median()
    ax.set_xticks(days, [f"{d}\n({int(ntr[d])})" for d in days])
    ax.set_xlabel("day (median number of training sequences)")
    ax.set_ylabel(metric.replace("_", " "))
    ax.set_title(f"Self-supervised learning over days: {tab['run'].nunique()} runs with shuffled "
                 f"day order ({tab.attrs.get('model', '')} on {tab.attrs.get('feature_set', '')})")
    fig.tight_layout()
    return fig


def ssl_table(tab: pd.DataFrame) -> pd.DataFrame:
    """Per-day median, quartiles and range of the SSL runs (:func:`intent.evaluate.ssl_summary`)."""
    from .evaluate import ssl_summary

    return ssl_summary(tab).round(3)


def ssl_controls_table(tab: pd.DataFrame, controls: dict) -> pd.DataFrame:
    """Median AUROC per day of the model's SSL runs beside those of the controls
    (:func:`intent.study.ssl_controls`)."""
    from .evaluate import ssl_summary

    s = ssl_summary(tab)
    out = pd.DataFrame({"training sequences (median)": s["n_train_sequences"].astype(int),
                        f"{tab.attrs.get('model', 'model')} {tab.attrs.get('feature_set', '')}":
                            s["median"]})
    for name, c in controls.items():
        out[f"control: {name.replace('_', ' ')}"] = c["median_by_day"]
    return out.round(3)


def velocity_table(tests: dict) -> pd.DataFrame:
    """Paired bootstraps of f6 - f5 (:func:`intent.study.velocity_tests`) as a table; p below
    0.001 is printed as "< 0.001"."""
    rows = {}
    for m, t in tests.items():
        p = t["p_value"]
        rows[f"{_label(m)} f6 - f5" + (" (positive control)" if m == "mlp" else "")] = {
            "f6": round(t["estimate_a"], 3), "f5": round(t["estimate_b"], 3),
            "difference": round(t["difference"], 3),
            "95% CI": f"[{t['low']:+.3f}, {t['high']:+.3f}]",
            "bootstrap p": "< 0.001" if p < 0.001 else f"{p:.3f}", "replicates": t["n_boot"]}
    return pd.DataFrame(rows).T if rows else pd.DataFrame({"note": ["f5 and f6 not both run"]})


def waiter_curve(wt: pd.DataFrame):
    """Waiter-robot AUROC per day (this run) and the paper's four values."""
    from . import paper

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(wt["day"], wt["pooled_auroc"], "o-", color=C_POS, label="this run (pooled AUROC)")
    ax.plot(wt["day"], wt["mean_bin_auroc"], "s--", color=C_NEG, ms=4,
            label="this run (mean per-bin AUROC)")
    pd_ = paper.waiter_days()
    ax.plot(pd_["day"], pd_["auroc"], "x:", color=C_PAPER, ms=8, label="paper, sec. 4.2.1")
    ax.set_xticks(wt["day"])
    ax.set_xlabel("day (model trained on the days collected so far)")
    ax.set_ylabel("AUROC")
    ax.set_ylim(0.4, 1.02)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("Waiter robot: self-supervised learning over 3 days")
    fig.tight_layout()
    return fig


def waiter_table(wt: pd.DataFrame) -> pd.DataFrame:
    """The waiter protocol's per-day numbers beside the paper's."""
    from . import paper

    out = wt.set_index("day")[["n_sequences", "n_folds", "pooled_auroc", "mean_bin_auroc",
                               "average_precision"]].copy()
    out["paper AUROC"] = pd.Series(paper.WAITER_DAY_AUROC)
    return out.round(3)


# ------------------------------------------------------------------------------------------
# shared table helpers
# ------------------------------------------------------------------------------------------
# 02-feature-ablation: training (early stopping)
# ------------------------------------------------------------------------------------------
def training_curves(preds: dict, models=("lstm", "mlp"), feature_set: str | None = None):
    """Validation loss per epoch of every fold's fit (one line per fold, one panel per model)
    of the cross-validated predictions ``preds`` (``{(model, feature set): frame}``, fit
    records in ``attrs["infos"]``) on ``feature_set`` (default f5, else the last feature set
    in ``preds``); a dot marks the epoch whose weights were kept, a cross an epoch bound that
    ended a fit. Training loss dashed."""
    plt = _plt()
    if feature_set is None:
        fsets = sorted({fs for _, fs in preds})
        feature_set = "f5" if "f5" in fsets else (fsets[-1] if fsets else "f5")
    have = [m for m in models if (m, feature_set) in preds
            and any(i.get("history") for i in preds[(m, feature_set)].attrs.get("infos", []))]
    if not have:
        return _note_figure(f"no per-epoch training record for {', '.join(models)} on "
                            f"{feature_set} (models trained without epochs, or old cache)")
    fig, axes = plt.subplots(1, len(have), figsize=(5.0 * len(have), 3.4), squeeze=False)
    cmap = plt.get_cmap("tab10")
    for ax, m in zip(axes[0], have):
        for k, info in enumerate(preds[(m, feature_set)].attrs["infos"]):
            h = pd.DataFrame(info.get("history") or [])
            if h.empty:
                continue
            c = cmap(k % 10)
            ax.plot(h["epoch"], h["val_loss"], color=c, lw=1.4, label=f"fold {k}")
            ax.plot(h["epoch"], h["train_loss"], color=c, lw=0.8, ls="--", alpha=0.6)
            best = h[h["epoch"] == info.get("best_epoch")]
            ax.plot(best["epoch"], best["val_loss"], "o", color=c, ms=5)
            if info.get("hit_cap"):
                ax.plot(h["epoch"].iloc[-1], h["val_loss"].iloc[-1], "x", color="k", ms=7)
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss (binary cross-entropy)")
        ax.set_title(f"{_label(m)}, {feature_set}: validation (solid), training (dashed)")
        ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    return fig


def stopping_table(preds: dict) -> pd.DataFrame:
    """Per model and feature set: the epoch each fold's fit stopped at, the epoch kept (best
    validation loss), the epoch bound and how many fits ended at it (not by early stopping).
    Models trained without epochs (lc, rf, engagement) are left out."""
    rows = []
    for (m, fs), p in preds.items():
        infos = [i for i in p.attrs.get("infos", []) if i.get("epochs")]
        if not infos:
            continue
        rows.append({"model": m, "feature set": fs,
                     "stopped at epoch (per fold)": ", ".join(str(i["stopped_epoch"]) for i in infos),
                     "best epoch (per fold)": ", ".join(str(i["best_epoch"]) for i in infos),
                     "epoch bound": max(i["epoch_limit"] for i in infos),
                     "fits at the bound": f"{sum(bool(i['hit_cap']) for i in infos)}/{len(infos)}"})
    if not rows:
        return pd.DataFrame(columns=["model", "feature set"])
    order = {m: i for i, m in enumerate(MODEL_ORDER)}
    return (pd.DataFrame(rows).sort_values(["model", "feature set"],
                                           key=lambda c: c.map(order) if c.name == "model" else c)
            .set_index(["model", "feature set"]))


# ------------------------------------------------------------------------------------------
def side_by_side(measured: pd.DataFrame, reference: pd.DataFrame, *, names=("this run", "paper"),
                 precision: int = 3):
    """Two tables of the same shape side by side (e.g. measured AUROC and the paper's)."""
    both = pd.concat({names[0]: measured, names[1]: reference.reindex_like(measured)}, axis=1)
    return both.style.format(precision=precision, na_rep="-")


__all__ = ["label_report", "label_agreement", "label_agreement_summary", "auroc_table",
           "pooled_bars", "per_bin_grid", "sequence_level", "operating_points", "ssl_boxplots",
           "ssl_table", "best_vs_paper_choice",
           "waiter_curve", "waiter_table",
           "setup", "data_summary", "compare_sizes", "per_day_table", "trajectory_map", "distributions",
           "example_sequences", "labeling_timeline", "side_by_side", "training_curves",
           "stopping_table"]
