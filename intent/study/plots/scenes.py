"""Report 07's figures (deployment): the replayed scene as a floor-plan filmstrip and as a
timeline, and the spread of the online SSL loop over runs.

* :func:`plot_filmstrip` -- floor plan of a replay: people coloured by probability, the
  engaged one ringed (axes in metres, robot frame).
* :func:`plot_timeline` -- who is attended, when and why (paper Fig. 6).
* :func:`plot_ssl_spread` -- the SSL loop's AUROC per day over runs (`intent.study.deployment.ssl_spread`).

Colours are Okabe-Ito and cividis (colour-blind safe).
"""
from __future__ import annotations

from typing import Iterable

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ...config import DEFAULT_SOCIAL_RADIUS_M
from .figures import OKABE_ITO

__all__ = ["plot_filmstrip", "plot_timeline", "plot_ssl_spread"]


_LABEL_OFFSETS_PT = ((8, 8), (8, -8), (-8, 8), (-8, -8), (0, 12), (0, -12), (12, 0),
                     (-12, 0), (16, 16), (-16, -16), (16, -16), (-16, 16))


def _free_offset(ax, x: float, y: float, placed: list, n_chars: int):
    """An offset (points) from the data point ``(x, y)`` where a label of ``n_chars`` digits
    overlaps no box in ``placed`` (boxes in points; the chosen one is appended); None when
    every candidate of ``_LABEL_OFFSETS_PT`` overlaps."""
    fig = ax.figure
    px, py = ax.transData.transform((x, y)) * 72.0 / fig.dpi
    w, h = 4.5 * n_chars + 2, 9.0
    for dx, dy in _LABEL_OFFSETS_PT:
        cx, cy = px + dx, py + dy
        box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
        if all(box[2] <= b[0] or box[0] >= b[2] or box[3] <= b[1] or box[1] >= b[3]
               for b in placed):
            placed.append(box)
            return (dx, dy)
    return None


def _filmstrip_panel(ax, t: float, t_first: float, frames, tracks, ev, inter: set,
                     radius_m: float, tail_s: float, cmap) -> None:
    """One panel of `plot_filmstrip`: the floor plan (m) at frame time ``t`` (s), titled
    with the time since ``t_first`` (s) and the engaged person."""
    ax.add_patch(plt.Circle((0, 0), radius_m, fill=False, ls=":", color="0.5"))
    ax.add_patch(plt.Circle((0, 0), 1.0, fill=False, ls="--", color="0.7"))
    ax.plot(0, 0, marker="s", color="k", ms=7)
    past = tracks[(tracks["t"] <= t) & (tracks["t"] > t - tail_s)]
    for _, g in past.groupby("track_id"):
        ax.plot(g["x"], g["y"], color="0.7", lw=0.8)
    now = frames[frames["t"] == t]
    last = tracks[tracks["t"] <= t].groupby("track_id").tail(1).set_index("track_id")
    engaged = None
    if len(ev):
        before = ev[ev["t"] <= t]
        if len(before) and before.iloc[-1]["kind"] == "engage":
            engaged = before.iloc[-1]["track_id"]
    lim = radius_m + 0.4
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    placed: list = []            # label boxes placed in this panel (points, figure space)
    key = []
    k = 0
    for r in now.sort_values("distance_m").itertuples(index=False):
        if r.track_id not in last.index:
            continue
        px, py = last.loc[r.track_id, ["x", "y"]]
        star = str(r.track_id) in inter
        ax.scatter(px, py, c=[cmap(r.probability)], s=140 if star else 80,
                   marker="*" if star else "o", edgecolors="k", zorder=3)
        if "head_yaw" in last.columns:
            hy = last.loc[r.track_id, "head_yaw"]
            ax.plot([px, px + 0.4 * np.cos(hy)], [py, py + 0.4 * np.sin(hy)], color="k",
                    lw=1)
        if engaged is not None and str(r.track_id) == str(engaged):
            ax.scatter(px, py, s=380, facecolors="none", edgecolors="#D55E00", lw=2.2,
                       zorder=4)
        if r.distance_m > radius_m:
            continue                  # outside the social space: no label
        k += 1
        key.append(f"{k}: {r.track_id} {r.probability:.2f}")
        off = _free_offset(ax, px, py, placed, len(str(k)))
        if off is None:
            continue                  # no free place: the key still lists it
        ax.annotate(str(k), (px, py), xytext=off, textcoords="offset points",
                    fontsize=7, fontweight="bold", ha="center", va="center", zorder=5)
    if key:
        lines = ["  ".join(key[i:i + 3]) for i in range(0, len(key), 3)]
        ax.text(0.0, -0.24, "\n".join(lines), transform=ax.transAxes, fontsize=6,
                va="top", ha="left", family="monospace")
    ax.set_title(f"t = {t - t_first:.1f} s" + (f", engaged: {engaged}" if engaged is not None
                                             else ""), fontsize=8)
    ax.set_xticks(np.arange(-4, 5, 2))
    ax.set_yticks(np.arange(-4, 5, 2))
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("y (m)", fontsize=7)


def plot_filmstrip(frames: pd.DataFrame, tracks: pd.DataFrame, events: pd.DataFrame, *,
                   n_panels: int = 6, radius_m: float = DEFAULT_SOCIAL_RADIUS_M,
                   tail_s: float = 2.0, interacting: Iterable = ()):
    """Floor-plan filmstrip of a replay: people coloured by probability, engaged one ringed.

    ``frames`` and ``events`` come from `replay`; ``tracks`` is the replayed track table;
    ``interacting``: track ids that truly interact (drawn as stars). Panels are spread over
    the replay with one at each engagement when there are few. Axes in metres (robot frame, x
    forward); colour scale cividis (colour-blind safe); labels offset in turn to stay apart.
    People inside ``radius_m`` carry a number (closest first) placed where it overlaps no
    other number (`_free_offset`); the key under each panel gives number, track id and
    P(interact). Returns the matplotlib figure.
    """
    ts = np.unique(frames["t"].to_numpy())
    picks = ts[np.linspace(0, len(ts) - 1, n_panels).round().astype(int)]
    eng_t = events.loc[events["kind"] == "engage", "t"].to_numpy(float) if len(events) else []
    if len(eng_t):       # show the engagements: replace the panels nearest to them
        for te in eng_t[: n_panels // 2]:
            i = int(np.argmin(np.abs(picks - te)))
            picks[i] = ts[min(np.searchsorted(ts, te), len(ts) - 1)]
        picks = np.unique(picks)
    inter = {str(i) for i in interacting}
    ncol = min(len(picks), 3)
    nrow = int(np.ceil(len(picks) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol, 4.2 * nrow), squeeze=False)
    cmap = plt.get_cmap("cividis")
    ev = events.sort_values("t") if len(events) else events
    for ax, t in zip(axes.ravel(), picks):
        _filmstrip_panel(ax, t, ts[0], frames, tracks, ev, inter, radius_m, tail_s, cmap)
    for ax in axes.ravel()[len(picks):]:
        ax.axis("off")
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1))
    fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.6, label="P(interact)")
    return fig


def plot_timeline(sc: dict, *, title: str = "", max_people: int = 8):
    """Who is attended, when and why: probability over time of the people of a `scene` (the
    ``max_people`` with the highest peak), the threshold, the engaged spans (thick bar at the
    top, coloured as the person) and each true interaction (triangle)."""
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


def plot_ssl_spread(spread: pd.DataFrame):
    """The online loop's median mean per-bin AUROC per day with the min-max band over runs
    (`ssl_spread`). Returns ``(figure, sentence)``: the sentence gives the widest spread over
    runs on a day (a day-to-day change smaller than it is not evidence of learning)."""
    if not len(spread):
        fig, ax = plt.subplots(figsize=(5, 1.2))
        ax.axis("off")
        why = spread.attrs.get("skipped") or "no day was run"
        ax.text(0.5, 0.5, why, ha="center", va="center", wrap=True, fontsize=8)
        return fig, why
    n = int(spread["runs"].max())
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.fill_between(spread["day"], spread["min"], spread["max"], color=OKABE_ITO[5],
                    alpha=0.4, label=f"min-max over {n} runs")
    ax.plot(spread["day"], spread["median"], "o-", color=OKABE_ITO[0],
            label="median mean per-bin AUROC")
    ax.axhline(0.5, color="0.6", ls=":")
    ax.set_xlabel("day (model version deployed = all earlier days)")
    ax.set_ylabel("AUROC on that day")
    ax.legend(fontsize=8)
    fig.tight_layout()
    width = (float((spread["max"] - spread["min"]).iloc[1:].max()) if len(spread) > 1
             else float("nan"))
    return fig, (f"widest spread over {n} runs on a day: {width:.3f} AUROC; a day-to-day "
                 "change smaller than this is not evidence of learning or forgetting")
