"""Figures of anticipation as a robot meets people (:mod:`intent.study.meeting`): the AMOC
curves of every predictor and control, the lead distribution at 10 % false alarms, the matched
AUROC against the horizon."""
from __future__ import annotations

import numpy as np

from .figures import C_CHANCE, OKABE_ITO, load_pyplot

#: colours and line styles of the anticipation controls
CONTROL_STYLE = {"random": ("#777777", ":"), "elapsed": ("#ccbb44", "-."),
                 "closest_fixed": ("#66ccee", "--"), "cv_min_distance": ("#228833", "--"),
                 "heading": ("#aa3377", "-."), "entry_position": ("#bbbbbb", (0, (3, 1, 1, 1)))}


def _style(name: str, models: list) -> tuple:
    if name in CONTROL_STYLE:
        return (*CONTROL_STYLE[name], 1.3)
    return OKABE_ITO[models.index(name) % len(OKABE_ITO)], "-", 2.2


def _pick(m: dict, models) -> tuple[list, list]:
    names = list(m["curves"])
    ctl = [n for n in names if n in CONTROL_STYLE]
    mods = [n for n in names if n not in CONTROL_STYLE]
    return (mods if models is None else [n for n in models if n in m["curves"]]), ctl


def amoc_curves(m: dict | None, *, horizons=(0.0, 2.0, 3.0), models=None, title: str = ""):
    """One panel per horizon: the share of interacting people detected at least h s before
    arrival against the share of passers-by with a false alarm, as the threshold sweeps, for
    ``models`` (default every trained predictor of ``m``) and every control; the 10 % budget
    dotted. ``m``: a measurement (:func:`intent.study.meeting.measure`) or None (a note)."""
    plt = load_pyplot()
    fig, axes = plt.subplots(1, len(horizons), figsize=(4.2 * len(horizons), 3.9), squeeze=False)
    axes = axes[0]
    if m is None:
        axes[0].text(0.5, 0.5, "no measurement", ha="center", transform=axes[0].transAxes)
        return fig
    mods, ctl = _pick(m, models)
    n = {(r["predictor"], r["horizon_s"]): r for r in m["records"]}
    for ax, h in zip(axes, horizons):
        for name in ctl + mods:
            c = m["curves"][name].get(float(h))
            if c is None or c["detected"].isna().all():
                continue
            col, ls, lw = _style(name, mods)
            r = n.get((name, float(h)), {})
            d = r.get("detected_at_fa10")
            ax.step(c["false_alarm_share"], c["detected"], where="post", color=col, ls=ls, lw=lw,
                    label=f"{name.replace('_', ' ')} ({'-' if d is None else f'{d:.2f}'})")
        ax.axvline(0.10, color=C_CHANCE, ls=":", lw=1)
        r0 = n.get((ctl[0] if ctl else mods[0], float(h)), {})
        ax.set_title(f"h = {h:g} s ({r0.get('n_detectable', '?')} interacting people)",
                     fontsize=9)
        ax.set_xlabel("passers-by with a false alarm")
        ax.set_xlim(-0.01, 1.01)
        ax.set_ylim(-0.02, 1.02)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6.5, loc="lower right", title="detected at 10% FA",
                      title_fontsize=6.5)
    axes[0].set_ylabel("interacting people detected >= h s ahead")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def lead_distribution(m: dict | None, *, models=None, title: str = ""):
    """The leads (s, arrival minus alarm) of the interacting people detected at least 2 s
    ahead at each predictor's 10 % false-alarm threshold, one strip per predictor."""
    plt = load_pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.6))
    if m is None or not m.get("leads"):
        ax.text(0.5, 0.5, "no measurement", ha="center", transform=ax.transAxes)
        return fig
    mods, ctl = _pick(m, models)
    names = [n for n in ctl + mods if n in m["leads"]]
    rng = np.random.default_rng(0)
    for i, name in enumerate(names):
        v = np.asarray(m["leads"][name], float)
        col, _, _ = _style(name, mods)
        ax.plot(i + 0.25 * (rng.random(len(v)) - 0.5), v, "o", ms=3, alpha=0.6, color=col)
        if len(v):
            ax.plot([i - 0.3, i + 0.3], [np.median(v)] * 2, color="black", lw=1.5)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels([f"{n.replace('_', ' ')}\n({len(m['leads'][n])})" for n in names],
                       fontsize=7, rotation=30, ha="right")
    ax.set_yscale("symlog", linthresh=5.0)
    ax.set_ylabel("lead (s), symlog")
    ax.set_title(title or "leads of the people detected >= 2 s ahead at 10 % false alarms "
                 "(bar: median; in brackets: how many)", fontsize=9)
    fig.tight_layout()
    return fig


def matched_auroc_by_horizon(m: dict | None, *, models=None, title: str = ""):
    """The matched AUROC (chance 0.5 by construction) against the horizon h, every predictor
    and control; hollow markers: fewer than 10 interacting people in the windows."""
    plt = load_pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.8))
    if m is None:
        ax.text(0.5, 0.5, "no measurement", ha="center", transform=ax.transAxes)
        return fig
    mods, ctl = _pick(m, models)
    for name in ctl + mods:
        rs = sorted((r for r in m["records"] if r["predictor"] == name
                     and r["auroc_matched"] is not None), key=lambda r: r["horizon_s"])
        if not rs:
            continue
        col, ls, lw = _style(name, mods)
        ax.plot([r["horizon_s"] for r in rs], [r["auroc_matched"] for r in rs], color=col,
                ls=ls, lw=lw, label=name.replace("_", " "))
        for r in rs:
            ax.plot([r["horizon_s"]], [r["auroc_matched"]], "o", ms=4, color=col,
                    mfc=col if r["enough"] else "white")
    ax.axhline(0.5, color=C_CHANCE, ls=":", lw=1)
    ax.set_xlabel("h: window ending h s before arrival (s)")
    ax.set_ylabel("matched AUROC")
    ax.set_ylim(-0.02, 1.02)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6.5, ncol=2)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def alarm_timelines(pred, sequences, threshold: float, *, n_each: int = 4, seed: int = 0,
                    title: str = ""):
    """What the robot sees person by person: the score of ``n_each`` interacting people (top,
    time relative to arrival within 1 m, dashed at 0) and ``n_each`` passers-by (bottom, time
    relative to first sight), drawn at random with ``seed``; each person's alarm (first sample
    above ``threshold``, dotted line) marked with a dot."""
    import pandas as pd

    from ...evaluate.amoc import People

    plt = load_pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.4), sharey=True)
    people = People(pred, sequences)
    s = people.scores(pred, "proba")
    rng = np.random.default_rng(seed)
    for ax, lab, ref in ((axes[0], 1, "arrival"), (axes[1], 0, "first sight")):
        idx = np.flatnonzero(people.label == lab)
        idx = rng.choice(idx, size=min(n_each, len(idx)), replace=False) if len(idx) else idx
        for k, i in enumerate(sorted(idx)):
            a, b = people.start[i], people.stop[i]
            t0 = people.t_arrival[i] if lab == 1 else people.t_first[i]
            t = people.t[a:b] - t0
            col = OKABE_ITO[k % len(OKABE_ITO)]
            ax.plot(t, s[a:b], color=col, lw=1.4, label=f"sequence {people.ids[i]}")
            over = np.flatnonzero(s[a:b] > threshold)
            if len(over):
                ax.plot([t[over[0]]], [s[a + over[0]]], "o", color=col, ms=7)
        ax.axhline(threshold, color=C_CHANCE, ls=":", lw=1)
        if lab == 1:
            ax.axvline(0.0, color="black", ls="--", lw=1)
        ax.set_xlabel(f"time relative to {ref} (s)")
        ax.set_ylabel("P(interacts)")
        ax.set_title(("interacting people: alarm (dot) before arrival (dashed)" if lab == 1
                      else "passers-by: any alarm (dot) is a false alarm"), fontsize=9)
        if len(idx):
            ax.legend(fontsize=7, ncol=2)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


__all__ = ["alarm_timelines", "CONTROL_STYLE", "amoc_curves", "lead_distribution", "matched_auroc_by_horizon"]
