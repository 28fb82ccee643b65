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
    pd.set_option("display.max_colwidth", None)     # tables show whole values, never "..."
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
# numbered figures with captions and alt text (every figure of the reports goes through here)
# ------------------------------------------------------------------------------------------
#: caption -> figure number, per kernel: a notebook numbers its figures 1, 2, ... in order,
#: and re-running a cell (JupyterLab) keeps its figure's number
_FIGURE_NUMBERS: dict[str, int] = {}
#: an axes with more panels than this is described as a grid (rows, columns) in the alt text
_ALT_MAX_PANELS = 6


def _axis_text(ax) -> str:
    parts = []
    title = ax.get_title() or ax.get_title(loc="left")
    if title:
        parts.append(f"'{title}'")
    for name, label, lim in (("x", ax.get_xlabel(), ax.get_xlim()),
                             ("y", ax.get_ylabel(), ax.get_ylim())):
        if label:
            parts.append(f"{name} axis '{label}' from {lim[0]:.3g} to {lim[1]:.3g}")
    leg = ax.get_legend()
    labels = [t.get_text() for t in leg.get_texts()] if leg is not None else []
    if labels:
        parts.append("legend: " + "; ".join(labels))
    return ", ".join(parts)


def describe_figure(fig) -> str:
    """A plain-text description of a matplotlib figure for its alt text: its title, each
    panel's title, axis labels with their ranges and legend entries (a grid of many panels is
    described by its row and column titles). Read from the figure itself, so it is true of what
    is drawn."""
    axes = [a for a in fig.get_axes() if a.get_visible() and a.axison]
    sup = fig._suptitle.get_text() if getattr(fig, "_suptitle", None) is not None else ""
    legends = [t.get_text() for lg in getattr(fig, "legends", []) for t in lg.get_texts()]
    out = [f"Chart: {sup}." if sup else "Chart."]
    if not axes:
        texts = [t.get_text() for a in fig.get_axes() for t in a.texts if t.get_text()]
        return " ".join(out + texts)
    if len(axes) > _ALT_MAX_PANELS:
        rows = list(dict.fromkeys(a.get_ylabel().replace("\n", " ") for a in axes
                                  if a.get_ylabel()))
        cols = list(dict.fromkeys(a.get_title() for a in axes if a.get_title()))
        y0 = axes[0].get_ylim()
        out.append(f"A grid of {len(axes)} panels; rows: {', '.join(rows) or '-'}; columns: "
                   f"{', '.join(cols) or '-'}; y from {y0[0]:.3g} to {y0[1]:.3g}.")
    else:
        out.append(f"{len(axes)} panel{'s' if len(axes) > 1 else ''}.")
        for i, ax in enumerate(axes, 1):
            txt = _axis_text(ax)
            if txt:
                out.append(f"Panel {i}: {txt}." if len(axes) > 1 else f"{txt[0].upper()}{txt[1:]}.")
    if legends:
        out.append("Legend: " + "; ".join(legends) + ".")
    return " ".join(out)


def figure_html(fig, caption: str, number: int, alt: str | None = None) -> str:
    """``fig`` as a self-contained HTML ``<figure>``: the PNG embedded as base64 (no external
    URL), ``alt`` text (``alt``, else the caption and :func:`describe_figure`) and the caption
    line "Figure N. caption"."""
    import base64
    import html as _html
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIG_DPI, bbox_inches="tight")
    b64 = base64.b64encode(buf.getvalue()).decode("ascii")
    alt_text = alt if alt else f"Figure {number}. {caption} {describe_figure(fig)}"
    alt_attr = _html.escape(alt_text, quote=False).replace('"', "&quot;")
    return (f'<figure class="intent-figure" id="figure-{number}" style="margin:0.5em 0 1em 0">'
            f'<img src="data:image/png;base64,{b64}" alt="{alt_attr}"'
            f' style="max-width:100%">'
            f'<figcaption><b>Figure {number}.</b> {_html.escape(caption)}</figcaption></figure>')


def figure(fig, caption: str, alt: str | None = None) -> None:
    """Show ``fig`` in the notebook as a numbered figure: the PNG with real alt text (``alt``,
    else the caption plus a description read from the figure) and the line
    "Figure N. caption" under it; numbers count up per notebook (kernel) in the order the
    captions first appear. The figure is closed so the inline backend does not show it a second
    time. ``fig=None`` (a section without its data) shows nothing. Returns None."""
    if fig is None:
        return None
    n = _FIGURE_NUMBERS.setdefault(caption, len(_FIGURE_NUMBERS) + 1)
    html_ = figure_html(fig, caption, n, alt)
    _plt().close(fig)
    try:
        from IPython.display import display

        display({"text/html": html_, "text/plain": f"Figure {n}. {caption}"}, raw=True)
    except ImportError:  # pragma: no cover - outside IPython
        print(f"Figure {n}. {caption}")
    return None


def format_p(p, n_boot: int | None = None) -> str:
    """A p value as text: "n/a" when unknown, "< 0.001" below 0.001, three decimals otherwise.
    With ``n_boot`` (bootstrap replicates) the floor is at least 1 / ``n_boot``: a bootstrap
    whose replicates never crossed 0 says "p < 0.005" for 200 replicates, not "p 0.0"."""
    if p is None or not np.isfinite(float(p)):
        return "n/a"
    floor = max(0.001, 1.0 / n_boot) if n_boot else 0.001
    return f"< {floor:.3g}" if float(p) < floor else f"{float(p):.3f}"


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
    top = 2.5                                     # faster samples go to the last bin
    bins = np.linspace(0, top, 51)
    for label, color in ((0, C_NEG), (1, C_POS)):
        axes[0].hist(np.clip(speed[lab == label], 0, top - 1e-9), bins=bins, density=True,
                     histtype="step", lw=1.6, color=color,
                     label=f"{LABEL_NAMES[label]} ({int((lab == label).sum())} samples)")
    axes[0].axvline(WALKING_SPEED_M_S, color=C_PAPER, ls=":", label="mean walking speed cited "
                    "by the paper")
    axes[0].axvline(MOVING_SPEED_M_S, color=C_CHANCE, ls="--", lw=1,
                    label=f"standing below {MOVING_SPEED_M_S:g} m/s")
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


def labeling_timeline(untruncated: pd.DataFrame, labelled, *, radius_m=1.0, dwell_s=5.0,
                      window_s=10.0, n: int = 3, seed: int = 0, intents: dict | None = None):
    """Distance to the machine over time for ``n`` positive sequences of the *untruncated*
    segmented data (``intent.segment`` output), with the 1 m radius, the 5 s dwell that fires
    the label and the 10 s window of positive samples marked. With ``intents``
    (:func:`true_intents`) each panel names its person's true intent, so a self-label that
    the simulator's truth contradicts is visible."""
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


# ------------------------------------------------------------------------------------------
# 02 / 03: the feature ablation
# ------------------------------------------------------------------------------------------
MODEL_ORDER = ("lc", "rf", "mlp", "lstm", "engagement")
#: readable axis labels of the metrics
METRIC_LABELS = {"pooled_auroc": "AUROC, all samples pooled",
                 "average_precision": "average precision",
                 "mean_bin_auroc": "mean AUROC within the distance bins",
                 "bin_auroc": "AUROC within the bin", "sequence_auroc": "sequence AUROC"}


def _label(m):
    from .paper import MODEL_LABELS

    return MODEL_LABELS.get(m, m)


#: the training-free engagement heuristic scores f5's pose; it is shown once, under this set
ENGAGEMENT_SET = "f5"


def _once(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` without the engagement heuristic's repeats: it reads the pose only, so its
    rows under feature sets other than :data:`ENGAGEMENT_SET` repeat the same scores."""
    eng = table["model"] == "engagement"
    if not (eng & (table["feature_set"] == ENGAGEMENT_SET)).any():
        return table
    return table[~eng | (table["feature_set"] == ENGAGEMENT_SET)]


def positive_rate(table: pd.DataFrame, metric: str = "average_precision") -> float:
    """Share of positive samples among the scored samples of ``metric``'s rows (the chance
    level of the average precision); NaN without counts."""
    t = table[(table["metric"] == metric) & (table["feature_set"] != "control")]
    if not len(t) or "n_pos" not in t:
        return math.nan
    r = t.iloc[0]
    return float(r["n_pos"] / r["n_samples"]) if r["n_samples"] else math.nan


def auroc_table(table: pd.DataFrame, metric: str = "pooled_auroc", *, with_paper: bool = True):
    """Models x feature sets of ``metric`` with the 95% bootstrap interval, next to the
    paper's Table 2 (for the pooled AUROC). The engagement heuristic appears once (under
    f5, whose pose it reads). For the average precision a last row gives its chance level,
    the share of positive samples."""
    from . import paper

    t = _once(table[table["metric"] == metric])
    piv = {}
    for r in t.itertuples():
        ci = (f" [{r.ci_low:.2f}, {r.ci_high:.2f}]" if np.isfinite(r.ci_low) else "")
        piv.setdefault(_label(r.model), {})[r.feature_set] = (
            f"{r.value:.3f}{ci}" if np.isfinite(r.value) else "n/a")
    meas = pd.DataFrame(piv).T
    meas = meas.loc[[_label(m) for m in MODEL_ORDER if _label(m) in meas.index]]
    meas = meas[[f for f in paper.PAPER_FEATURE_SETS if f in meas.columns]].fillna("-")
    if metric == "average_precision":
        rate = positive_rate(table, metric)
        meas.loc["chance (share of positive samples)"] = f"{rate:.3f}" if np.isfinite(rate) \
            else "n/a"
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
    t = _once(table[table["metric"] == metric])
    models = [m for m in MODEL_ORDER if m in set(t["model"])]
    fsets = [f for f in paper.PAPER_FEATURE_SETS if f in set(t["feature_set"])]
    fig, ax = plt.subplots(figsize=(10, 4.2))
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
            if ref is not None:  # one diamond per bar: neighbouring values stay apart
                ax.plot([xs[-1]], [ref], marker="D", ms=5, color=C_PAPER, mec="white",
                        mew=0.8, ls="none", zorder=5)
        ax.bar(xs, vs, width=w * 0.95, color=cmap(j / max(1, len(fsets) - 1)), label=fs,
               yerr=[lo, hi], capsize=2, error_kw={"lw": 0.8})
    ax.axhline(0.5, color=C_CHANCE, ls=":", lw=1)
    ax.set_xticks(range(len(models)),
                  [_label(m) + (f"\n(training-free, {ENGAGEMENT_SET} pose)" if m == "engagement"
                                else "") for m in models])
    ax.set_ylim(0.0, 1.0)
    ax.set_ylabel(METRIC_LABELS.get(metric, metric.replace("_", " ")))
    ax.plot([], [], marker="D", ms=5, color=C_PAPER, ls="none", label="paper (Table 2)")
    ax.legend(ncol=len(fsets) + 1, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2))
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
    t = _once(table[table["metric"].isin(["bin_auroc", "mean_bin_auroc"])])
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
            if "ci_low" in r:
                lo = [r["ci_low"].get(f, np.nan) for f in fsets]
                hi = [r["ci_high"].get(f, np.nan) for f in fsets]
                ax.vlines(range(len(fsets)), lo, hi, color="k", lw=0.8)
            ax.axhline(0.5, color=C_CHANCE, ls=":", lw=1)
            ax.set_ylim(0.0, 1.0)
            ax.set_xlim(-0.6, len(fsets) - 0.4)   # the same slots in every row
            ax.set_xticks([])
            ax.grid(False)
            if i == 0:
                ax.set_title(f"{col} m" if col != "mean" else "mean over bins", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{_label(m)}\nAUROC", fontsize=9)
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(k / max(1, len(fsets) - 1)))
               for k in range(len(fsets))]
    fig.legend(handles, fsets, ncol=len(fsets), loc="lower center", fontsize=9)
    fig.suptitle("AUROC within distance bins (like the paper's Fig. 3); dotted: chance; "
                 "black: 95% interval where computed")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def per_bin_counts(table: pd.DataFrame) -> pd.DataFrame:
    """Per distance bin: scored samples, positive and negative samples and sequences with a
    sample in the bin (the paper chose its bins for about equal counts), read from the
    ablation table's ``bin_auroc`` rows. Every model and feature set scores the same samples;
    the last column says whether their counts agree (else the range is shown)."""
    t = table[(table["metric"] == "bin_auroc") & (table["feature_set"] != "control")]
    if not len(t):
        return pd.DataFrame({"note": ["no per-bin rows in the table"]})
    cols = {"n_samples": "samples", "n_pos": "positive samples", "n_neg": "negative samples",
            "n_sequences": "sequences"}
    have = [c for c in cols if c in t.columns]
    order = list(dict.fromkeys(t["bin"]))
    g = t.groupby("bin", sort=False)[have]
    lo, hi = g.min().loc[order], g.max().loc[order]
    out = pd.DataFrame(index=pd.Index([f"{b} m" for b in order], name="distance bin"))
    for c in have:
        out[cols[c]] = [int(a) if a == b else f"{int(a)}-{int(b)}"
                        for a, b in zip(lo[c], hi[c])]
    if "n_samples" in have:
        tot = lo["n_samples"].sum()
        out["share of samples"] = (lo["n_samples"] / tot).round(3).to_numpy() if tot else np.nan
        out["share positive"] = (lo["n_pos"] / lo["n_samples"].where(lo["n_samples"] > 0)
                                 ).round(3).to_numpy()
    out["same for every model"] = ["yes" if (lo.loc[b] == hi.loc[b]).all() else "no"
                                   for b in order]
    return out


def per_bin_auroc_table(table: pd.DataFrame) -> pd.DataFrame:
    """AUROC within each distance bin with its 95% bootstrap interval (persons resampled
    where known), one row per model x feature set and one column per bin plus the mean; the
    engagement heuristic once (f5). Without intervals (quick mode) the table says so in its
    ``attrs["note"]``."""
    t = _once(table[table["metric"].isin(["bin_auroc", "mean_bin_auroc"])
                    & (table["feature_set"] != "control")])
    order = list(dict.fromkeys(t.loc[t["metric"] == "bin_auroc", "bin"]))
    rows = {}
    for r in t.itertuples():
        col = "mean over bins" if r.metric == "mean_bin_auroc" else f"{r.bin} m"
        ci = f" [{r.ci_low:.2f}, {r.ci_high:.2f}]" if np.isfinite(r.ci_low) else ""
        rows.setdefault((_label(r.model), r.feature_set), {})[col] = (
            f"{r.value:.3f}{ci}" if np.isfinite(r.value) else "n/a (one class)")
    out = pd.DataFrame(rows).T
    out = out[[f"{b} m" for b in order] + ["mean over bins"]]
    key = {_label(m): i for i, m in enumerate(MODEL_ORDER)}
    out = out.loc[sorted(out.index, key=lambda k: (key.get(k[0], 99), k[1]))]
    out.index.names = ["model", "feature set"]
    return out.fillna("-")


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
           "bootstrap p (no difference)": format_p(t["p_value"], t["n_boot"]),
           "replicates": t["n_boot"]}
    return pd.DataFrame({"value": pd.Series(row, dtype=object)}).map(
        lambda v: round(v, 3) if isinstance(v, float) else v)


# ------------------------------------------------------------------------------------------
# 04 / 06: sequence level
# ------------------------------------------------------------------------------------------
#: line styles of the controls on the sequence ROC
_CONTROL_STYLE = {"random": ("#777777", ":"), "time_since_start": ("#ccbb44", "-."),
                  "closest_approach": ("#66ccee", "--")}


def paper_transfer_point() -> dict:
    """The paper's transfer operating point (sec. 4.2.2): threshold 0.86, recall 1, precision
    about 0.90, mean advance more than 3 s; for :func:`sequence_level`'s ``paper_point``."""
    from . import paper

    return {"threshold": paper.TRANSFER_THRESHOLD, "recall": paper.TRANSFER_RECALL,
            "precision": paper.TRANSFER_PRECISION, "advance_min_s": paper.TRANSFER_MIN_ADVANCE_S}


def sequence_level(sm, *, title: str = "", mark_threshold: float | None = None,
                   paper_auroc: float | None = None, controls: dict | None = None,
                   distance_labels: bool = True, mark_label: str | None = None,
                   paper_point: dict | None = None):
    """The paper's Fig. 4 / Fig. 8: sequence ROC with the controls beside the model (left);
    precision, recall, the mean advance time to the interaction and the mean advance before
    the person first enters 1 m, against the threshold (middle; the 5 s stay and the 10 s
    window marked); mean distance to the robot at the decision (right; 1 m marked).

    ``mark_threshold`` draws a vertical line (legend ``mark_label``); ``paper_point`` (keys
    ``threshold, recall, precision, advance_min_s``, e.g. :func:`paper_transfer_point`) marks
    the paper's operating point: on the ROC at the false positive rate its recall and
    precision imply for these class counts, and on the threshold plot."""
    plt = _plt()
    fig, (a0, a1, a3) = plt.subplots(1, 3, figsize=(14, 3.9),
                                     gridspec_kw={"width_ratios": [1, 1.3, 0.9]})
    for name, csm in (controls or {}).items():
        col, ls = _CONTROL_STYLE.get(name, ("#999999", ":"))
        a0.plot(csm.roc["fpr"], csm.roc["tpr"], color=col, ls=ls, lw=1.3,
                label=f"control: {name.replace('_', ' ')}, AUROC {csm.auroc:.3f}")
    a0.plot(sm.roc["fpr"], sm.roc["tpr"], color=C_POS, lw=2.4, zorder=4, clip_on=False,
            label=f"this run, AUROC {sm.auroc:.3f}")
    a0.plot([0, 1], [0, 1], color=C_CHANCE, ls=":")
    if paper_auroc is not None:
        a0.plot([], [], " ", label=f"paper: AUROC about {paper_auroc}")
    if paper_point and sm.n_negative and paper_point.get("precision"):
        rec, prec = paper_point["recall"], paper_point["precision"]
        fpr = rec * sm.n_positive * (1 / prec - 1) / sm.n_negative
        a0.plot([fpr], [rec], marker="*", ms=13, color=C_PAPER, mec="white", ls="none",
                zorder=6, clip_on=False, label=f"paper at {paper_point['threshold']:g}: "
                f"recall {rec:g}, precision {prec:.2f}")
    a0.set_xlim(-0.03, 1.03)
    a0.set_ylim(-0.03, 1.05)
    a0.set_xlabel("false positive rate (sequences)")
    a0.set_ylabel("true positive rate = recall")
    a0.set_title(f"Sequence-level ROC ({sm.n_positive} interacting, {sm.n_negative} not)")
    a0.legend(loc="lower right", fontsize=7)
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
            a2.text(0.98, v, txt, fontsize=7, color="#777777", va="bottom", ha="right",
                    transform=a2.get_yaxis_transform())
    a2.set_ylabel("mean advance over true positives (s)")
    a2.set_ylim(bottom=0)
    a2.grid(False)
    if mark_threshold is not None:
        a1.axvline(mark_threshold, color="#999933", lw=1.2,
                   label=mark_label or f"threshold {mark_threshold:g}")
    if paper_point:
        th = paper_point["threshold"]
        a1.plot([th], [paper_point["recall"]], marker="*", ms=11, color=C_POS, mec="k",
                ls="none", zorder=6, clip_on=False, label="paper: recall at its threshold")
        a1.plot([th], [paper_point["precision"]], marker="*", ms=11, color=C_NEG, mec="k",
                ls="none", zorder=6, label="paper: precision at its threshold")
        if paper_point.get("advance_min_s") is not None:
            a2.plot([th], [paper_point["advance_min_s"]], marker="^", ms=8, color="k",
                    ls="none", zorder=6,
                    label=f"paper: advance > {paper_point['advance_min_s']:g} s")
    if np.isfinite(sm.recall1_threshold):
        a1.axvline(sm.recall1_threshold, color="#aa3377", lw=1, ls=":",
                   label=f"last threshold with recall 1 ({sm.recall1_threshold:.2f})")
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    a1.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower left", framealpha=0.8, frameon=True)
    a1.set_title("Irreversible decision at the first crossing")
    a3.plot(c["threshold"], c["advance_distance_m"], color="k")
    a3.axhline(1.0, color="#bbbbbb", lw=0.8, ls=":")
    a3.text(0.98, 1.0, "1 m", fontsize=7, color="#777777", va="bottom", ha="right",
            transform=a3.get_yaxis_transform())
    a3.set_ylim(bottom=0)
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
    out = out[[c for c in cols if c in out.columns]].astype(float).round(3)
    for c in ("tp", "fp", "fn", "tn"):              # counts of sequences: integers
        if c in out:
            out[c] = out[c].round().astype("Int64")
    return out.rename(columns={"tp": "TP", "fp": "FP", "fn": "FN", "tn": "TN", "tpr": "recall",
                               "fpr": "FPR", "advance_time_s": "advance (s)",
                               "advance_distance_m": "distance at decision (m)"})


#: colour-blind-safe colours (Okabe-Ito)
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
             "#000000")


def cross_fitted_calibration(pred: pd.DataFrame, method: str = "isotonic") -> pd.DataFrame:
    """``pred`` with ``proba`` calibrated fold by fold: each fold's probabilities mapped by a
    calibration (`intent.models.operating.fit_calibration`) fitted on the other folds' predictions, so
    no sample is calibrated on itself. Needs a ``fold`` column (out-of-fold predictions)."""
    from .models.operating import fit_calibration

    out = pred.copy()
    for f in np.unique(pred["fold"]):
        m = (pred["fold"] == f).to_numpy()
        out.loc[m, "proba"] = fit_calibration(pred[~m], method)(pred.loc[m, "proba"])
    return out


def reliability(preds: dict, *, n_bins: int = 10, title: str = ""):
    """Reliability diagram: observed interaction rate against mean predicted probability in
    ``n_bins`` bins of scored samples, one line per entry of ``preds`` (name -> predictions
    frame), with its Brier score in the legend; bar heights below: samples per bin."""
    from .models.operating import brier_score, reliability_table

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
def ssl_boxplots(tab: pd.DataFrame, metric: str = "mean_bin_auroc", *,
                 paper_steep: bool = True):
    """The paper's Fig. 5: AUROC of the model of each day over the shuffled runs. With
    ``paper_steep`` the day by which the paper's median "steeply increases" (day 4, about 1500
    sequences; the paper gives Fig. 5 only as a graphic) is marked."""
    from . import paper

    plt = _plt()
    days = sorted(tab["day"].unique())
    data = [tab.loc[tab["day"] == d, metric].dropna().to_numpy() for d in days]
    fig, ax = plt.subplots(figsize=(9, 3.8))
    ax.boxplot(data, positions=days, widths=0.6, medianprops={"color": C_POS, "lw": 2})
    ax.axhline(0.5, color=C_CHANCE, ls=":")
    ntr = tab.groupby("day")["n_train_sequences"].median()
    ax.set_xticks(days, [f"{d}\n({int(ntr[d])})" for d in days])
    ax.set_xlabel("day (median number of training sequences)")
    ax.set_ylabel(METRIC_LABELS.get(metric, metric.replace("_", " ")))
    ax.set_ylim(0.0, 1.0)
    if paper_steep and paper.SSL_STEEP_DAYS in days:
        ax.axvline(paper.SSL_STEEP_DAYS, color=C_PAPER, ls="--", lw=1)
        ax.text(paper.SSL_STEEP_DAYS + 0.1, 0.04, f"paper: steep rise up to day "
                f"{paper.SSL_STEEP_DAYS} (about {paper.SSL_STEEP_SEQUENCES} sequences), "
                "slower after", fontsize=8, color=C_PAPER)
    ax.set_title(f"Self-supervised learning over days: {tab['run'].nunique()} runs with shuffled "
                 f"day order ({tab.attrs.get('model', '')} on {tab.attrs.get('feature_set', '')})")
    fig.tight_layout()
    return fig


def ssl_table(tab: pd.DataFrame) -> pd.DataFrame:
    """Per-day median, quartiles and range of the SSL runs (:func:`intent.evaluate.ssl_summary`)."""
    from .evaluate import ssl_summary

    out = ssl_summary(tab).round(3)
    out["n_train_sequences"] = out["n_train_sequences"].round().astype(int)
    out["test sequences (median)"] = (tab.groupby("day")["n_test_sequences"].median()
                                      .round().astype(int))
    out["runs"] = tab.groupby("day")["run"].nunique()
    return out.rename(columns={"n_train_sequences": "training sequences (median)"})


def ssl_day_counts(data, n_days: int) -> pd.DataFrame:
    """Per day group of the SSL protocol (:func:`intent.evaluate.day_groups`, in time order):
    sequences, interacting sequences, scored samples and positive samples. The runs shuffle
    the order in which the groups are collected."""
    from .evaluate import day_groups

    g = day_groups(data, n_days)
    seqs = data.sequences.set_index("sequence_id")
    grp = g.reindex(seqs.index)
    s = data.samples
    sc = s["scored"].to_numpy(bool) if "scored" in s else np.ones(len(s), bool)
    sg = g.reindex(s["sequence_id"]).to_numpy()
    out = pd.DataFrame({
        "sequences": seqs.groupby(grp).size(),
        "interacting sequences": seqs["label"].groupby(grp).sum().astype(int),
        "scored samples": pd.Series(sc).groupby(sg).sum().astype(int),
        "positive samples": pd.Series(sc & (s["interacts"].to_numpy() == 1)).groupby(sg).sum()
        .astype(int)})
    out.index.name = "day group (time order)"
    return out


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
    """Paired bootstraps of f6 - f5 (:func:`intent.study.velocity_tests`) as a table; p as
    :func:`format_p` writes it ("< 0.001", or below the replicates' resolution)."""
    rows = {}
    for m, t in tests.items():
        rows[f"{_label(m)} f6 - f5" + (" (positive control)" if m == "mlp" else "")] = {
            "f6": round(t["estimate_a"], 3), "f5": round(t["estimate_b"], 3),
            "difference": round(t["difference"], 3),
            "95% CI": f"[{t['low']:+.3f}, {t['high']:+.3f}]",
            "bootstrap p": format_p(t["p_value"], t["n_boot"]), "replicates": t["n_boot"]}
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
# index: every number of the paper beside this run's
# ------------------------------------------------------------------------------------------
def paper_vs_ours_figure(source):
    """This run's value against the paper's for every number the paper reports: the 24
    Table 2 cells, the waiter days and the transfer AUROC (:func:`intent.claims.paper_numbers`,
    with their 95% intervals as error bars), plus the transfer's recall and precision at the
    paper's threshold 0.86 (left panel, identity line: agreement) and the mean advance time
    there against the paper's "more than 3 s" (right panel).

    ``source``: the headlines (notebook name -> headline dict, as the index reads them), or a
    ``claims.json`` dict / its ``paper_numbers`` list (then only those rows). Returns the
    figure, or None when nothing was measured."""
    from . import claims as _claims, paper

    extra = {}
    if isinstance(source, dict) and "paper_numbers" in source:
        rows = source["paper_numbers"]
    elif isinstance(source, list):
        rows = source
    else:
        rows = _claims.paper_numbers(source or {})
        extra = (source or {}).get("06-robot-scenarios", {}).get("transfer_at_paper_threshold") \
            or {}
    rows = [r for r in rows if r.get("measured") is not None]
    fracs = [(f"transfer recall at {paper.TRANSFER_THRESHOLD:g}", paper.TRANSFER_RECALL,
              extra.get("recall")),
             (f"transfer precision at {paper.TRANSFER_THRESHOLD:g}", paper.TRANSFER_PRECISION,
              extra.get("precision"))]
    rows = rows + [{"what": w, "paper": p, "measured": v, "ci": None} for w, p, v in fracs
                   if v is not None]
    if not rows:
        return None
    plt = _plt()
    adv = extra.get("advance_s")
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 5.2), gridspec_kw={"width_ratios": [3, 1]})
    ax = axes[0]

    def group(what):
        if what.startswith("Table 2"):
            return f"Table 2, {what.split()[2]}"
        return "waiter days" if what.startswith("waiter") else "transfer"

    groups = list(dict.fromkeys(group(r["what"]) for r in rows))
    markers = dict(zip(groups, "osD^vP*X"))
    for k, gname in enumerate(groups):
        sub = [r for r in rows if group(r["what"]) == gname]
        x = np.array([r["paper"] for r in sub], float)
        y = np.array([r["measured"] for r in sub], float)
        lo = np.array([y[i] - r["ci"][0] if r.get("ci") else 0 for i, r in enumerate(sub)])
        hi = np.array([r["ci"][1] - y[i] if r.get("ci") else 0 for i, r in enumerate(sub)])
        n_in = sum(bool(r.get("inside")) for r in sub)
        n_ci = sum(r.get("ci") is not None for r in sub)
        ax.errorbar(x, y, yerr=[np.maximum(lo, 0), np.maximum(hi, 0)], fmt=markers[gname], color=OKABE_ITO[k % 8], ms=6,
                    capsize=2, lw=0.8, label=f"{gname} ({len(sub)}" +
                    (f"; paper inside our CI: {n_in}/{n_ci})" if n_ci else ")"))
    lim = (0.45, 1.02)
    ax.plot(lim, lim, color=C_CHANCE, ls="--", lw=1, label="identity (same as the paper)")
    ax.set_xlim(*lim)
    ax.set_ylim(min(lim[0], min(r["measured"] for r in rows) - 0.05), 1.02)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("the paper's value")
    ax.set_ylabel("this run (bars: 95% interval where computed)")
    ax.set_title(f"{len(rows)} numbers of the paper (AUROC, recall, precision)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    a2 = axes[1]
    if adv is not None:
        a2.bar([0], [adv], color=C_POS, width=0.5, label="this run")
        a2.axhline(paper.TRANSFER_MIN_ADVANCE_S, color=C_PAPER, ls="--",
                   label=f"paper: more than {paper.TRANSFER_MIN_ADVANCE_S:g} s")
        a2.set_xticks([0], [f"transfer, at {paper.TRANSFER_THRESHOLD:g}"])
        a2.set_ylim(0, max(adv, paper.TRANSFER_MIN_ADVANCE_S) * 1.4)
        a2.set_ylabel("mean advance time (s)")
        a2.set_title("Advance at the paper's threshold", fontsize=10)
        a2.legend(fontsize=7, loc="upper left")
    else:
        a2.axis("off")
        a2.text(0.5, 0.5, "transfer advance time\nnot measured", ha="center", va="center")
    fig.tight_layout()
    return fig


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
           "stopping_table", "figure", "figure_html", "describe_figure", "format_p",
           "paper_vs_ours_figure", "per_bin_counts", "per_bin_auroc_table", "ssl_day_counts",
           "true_intents", "paper_transfer_point", "positive_rate"]
