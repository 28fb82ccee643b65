"""10-worlds: every claim over a family of simulated worlds (how often it holds, on both views,
and what decides it) and the training-seed spread of the main configurations."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .figures import OKABE_ITO, note_figure, load_pyplot, model_label

#: colour of each verdict (Okabe-Ito: green, orange, vermillion, grey)
VERDICT_COLOURS = {"holds": OKABE_ITO[2], "not informative": OKABE_ITO[4],
                   "fails": OKABE_ITO[1], "not available": "#bbbbbb"}


def claims_over_worlds(summary: dict, group: str, main: dict | None = None):
    """Stacked bars, one per claim of ``group`` (see :data:`intent.study.family.CLAIM_GROUPS`):
    in how many of the N worlds it holds, is not informative, fails or is not available, on the
    paper's protocol (left) and before arrival (right); the verdict of the main run (``main``:
    claim id -> claims.json row) written beside each bar where known."""
    ids = [c for c, e in summary.items() if e.get("group") == group]
    if not ids:
        return note_figure(f"no claim in the group {group!r}")
    plt = load_pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 0.45 * len(ids) + 1.4), sharey=True)
    from matplotlib.ticker import MaxNLocator

    seen = set()
    n_max = max([1] + [((e if v == "paper" else e.get("anticipation")) or {}).get(
        "worlds", {}).get("n", 0) for e in summary.values() for v in ("paper", "anticipation")])
    for ax, view in zip(axes, ("paper", "anticipation")):
        for i, cid in enumerate(ids):
            block = summary[cid] if view == "paper" else summary[cid].get("anticipation")
            w = (block or {}).get("worlds")
            if not w:
                ax.text(0.05, i, "no reading on this view", va="center", fontsize=8,
                        color="#666666")
                continue
            left = 0
            for verdict, colour in VERDICT_COLOURS.items():
                k = w.get(verdict, 0)
                if k:
                    ax.barh(i, k, left=left, color=colour, edgecolor="white", height=0.7,
                            label=None if verdict in seen else verdict)
                    seen.add(verdict)
                left += k
            m = (main or {}).get(cid) or {}
            mv = m.get("verdict") if view == "paper" else (m.get("anticipation") or {}).get(
                "verdict")
            if mv:
                ax.text(w["n"] + 0.15, i, f"main: {mv}", va="center", fontsize=8)
        ax.set_xlim(0, n_max * 1.45)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("worlds")
        ax.set_title("paper's protocol" if view == "paper" else "before arrival within 1 m")
    axes[0].set_yticks(range(len(ids)))
    axes[0].set_yticklabels([f"{c}: {summary[c]['claim'][:38]}" for c in ids], fontsize=8)
    axes[0].invert_yaxis()
    handles = [h for ax in axes for h in ax.get_legend_handles_labels()[0]]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def decided_by(readings: pd.DataFrame, design: pd.DataFrame, summary: dict, *,
               max_panels: int = 8):
    """For each claim and view whose statistic one assumption decides
    (:func:`intent.study.worlds.decided_by`): the statistic in each world against that
    assumption's value, coloured by the world's verdict. A note when none does."""
    panels = []
    for cid, e in summary.items():
        for view, block in (("paper", e), ("anticipation", e.get("anticipation"))):
            d = ((block or {}).get("worlds") or {}).get("decided_by", "none")
            if d != "none":
                panels.append((cid, view, d))
    if not panels:
        n = len(design)
        return note_figure("No claim's statistic is decided by one assumption: for every claim "
                            "and view whose verdict turns across the worlds, the largest rank "
                            "correlation with an assumption its scenarios read is within what "
                            "permuting the worlds gives (Benjamini-Hochberg q >= 0.05)"
                            + (f"; with {n} worlds none can be (at least 4 are needed)."
                               if n < 4 else "."), size=(9.0, 1.2))
    panels = panels[:max_panels]
    plt = load_pyplot()
    nc = min(4, len(panels))
    nr = int(np.ceil(len(panels) / nc))
    fig, axes = plt.subplots(nr, nc, figsize=(2.7 * nc + 0.6, 2.6 * nr + 0.4), squeeze=False)
    for ax, (cid, view, d) in zip(axes.flat, panels):
        name, rho, p = d[:3]
        q = f", q {d[3]:.3f}" if len(d) > 3 else ""
        r = readings[(readings["id"] == cid) & (readings["view"] == view)
                     & (readings["world"] > 0)].set_index("world")
        x = design.loc[r.index, name]
        for verdict, colour in VERDICT_COLOURS.items():
            sel = r["verdict"] == verdict
            if sel.any():
                ax.scatter(x[sel], r.loc[sel, "statistic"], color=colour, s=28, label=verdict)
        ax.set_title(f"claim {cid} ({'before arrival' if view != 'paper' else 'paper'})\n"
                     f"rho {rho:+.2f}, p {p:.3f}{q}", fontsize=9)
        ax.set_xlabel(name, fontsize=8)
        ax.set_ylabel("claim's statistic", fontsize=8)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    return fig


def seed_spread(spread: pd.DataFrame, main: dict | None = None):
    """The main configurations' mean per-bin AUROC and sequence AUROC for each training seed
    (dots; one row per configuration), the main run's value (``main``: "model_fs" -> value of
    the mean per-bin AUROC) as a cross where known."""
    if spread is None or not len(spread):
        return note_figure((spread.attrs.get("skipped") if spread is not None else None)
                            or "no training-seed spread was computed")
    plt = load_pyplot()
    configs = list(dict.fromkeys(zip(spread["model"], spread["feature_set"])))
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 0.5 * len(configs) + 1.5), sharey=True)
    for ax, metric, label in ((axes[0], "mean_bin_auroc", "mean AUROC within the bins"),
                              (axes[1], "sequence_auroc", "sequence AUROC")):
        for i, (m, fs) in enumerate(configs):
            g = spread[(spread["model"] == m) & (spread["feature_set"] == fs)]
            ax.scatter(g[metric], np.full(len(g), i), color=OKABE_ITO[0], s=30,
                       label="a training seed" if i == 0 else None)
            v = (main or {}).get(f"{m}_{fs}") if metric == "mean_bin_auroc" else None
            if v is not None:
                ax.scatter([v], [i], marker="x", color="black", s=40,
                           label="main run (report 03)" if i == 0 else None)
        ax.set_xlabel(label)
    axes[0].set_yticks(range(len(configs)))
    axes[0].set_yticklabels([f"{model_label(m)} {fs}" for m, fs in configs])
    axes[0].invert_yaxis()
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


__all__ = ["VERDICT_COLOURS", "claims_over_worlds", "decided_by", "seed_spread"]
