"""Pick an operating point: the decision threshold and the distance bins, explored on the
cached out-of-fold predictions (notebooks/12-explore.py, JupyterLab only).

The logic is :func:`explore` (no widgets: testable, and callable from any script); the
sliders of :func:`explorer` only call it and redraw :func:`explore_figure`::

    data = study.load_data("coffee")
    table, preds = run.ablation(data, ["lc", "mlp", "lstm"], ["f1", "f5"], n_folds=5,
                                n_boot=0, return_predictions=True)     # cache hits after 02
    res = explore(preds, data.labelled.sequences, config=("lstm", "f5"), threshold=0.86,
                  edges_m=(0.75, 1.0, 1.25, 2.0, 2.5, 3.0))
    res.at["precision"], res.at["recall"], res.at["advance_time_s"], res.grid

Units: distances in metres, times in seconds, the threshold a probability in [0, 1].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import evaluate as ev
from .paper import PAPER_BIN_EDGES_M


#: how :func:`bin_edges` places the bins
BIN_MODES = ("paper", "equal counts", "equal width")


def bins_from_edges(edges_m) -> tuple[tuple[float, float], ...]:
    """Inner edges (metres, strictly increasing, > 0) -> [lo, hi) bins from 0 to infinity,
    e.g. ``(1, 2)`` -> ``((0, 1), (1, 2), (2, inf))``."""
    e = [float(x) for x in edges_m]
    if not e:
        raise ValueError("edges_m is empty: give at least one inner bin edge in metres")
    bad = [x for x in e if not math.isfinite(x) or x <= 0]
    if bad:
        raise ValueError(f"bin edges must be finite and > 0 m; got {bad}")
    if any(b <= a for a, b in zip(e, e[1:])):
        raise ValueError(f"bin edges must increase strictly; got {e}")
    lo = [0.0] + e
    hi = e + [math.inf]
    return tuple(zip(lo, hi))


def bin_edges(d_m, mode: str = "paper", n_bins: int = 7, max_m: float = 3.0) -> tuple:
    """Inner bin edges (metres) for ``mode``: ``paper`` (the paper's seven bins, ``n_bins``
    and ``max_m`` ignored), ``equal counts`` (``n_bins`` bins holding as many samples of
    ``d_m`` each, as the paper chose its bins) or ``equal width`` (``n_bins - 1`` bins of
    equal width up to ``max_m``, and one bin beyond it)."""
    if mode not in BIN_MODES:
        raise ValueError(f"mode={mode!r}; valid: {', '.join(BIN_MODES)}")
    if mode == "paper":
        return tuple(PAPER_BIN_EDGES_M)
    n_bins = int(n_bins)
    if n_bins < 2:
        raise ValueError(f"n_bins={n_bins}: at least 2 bins")
    if mode == "equal counts":
        d = np.asarray(d_m, float)
        d = d[np.isfinite(d)]
        if len(d) == 0:
            raise ValueError("no finite distance to place equal-count bins on")
        q = np.quantile(d, np.arange(1, n_bins) / n_bins)
        return tuple(float(x) for x in np.unique(np.round(q, 3)) if x > 0)
    if not (max_m > 0):
        raise ValueError(f"max_m={max_m}: must be > 0 m")
    return tuple(float(x) for x in np.round(np.linspace(0, max_m, n_bins)[1:], 3))


@dataclass
class Exploration:
    """Result of :func:`explore`.

    ``at``: the sequence-level decision at ``threshold`` for ``config`` (``tp, fp, tn, fn,
    precision, recall, advance_time_s, advance_distance_m, advance_before_entry_s``);
    ``curve``: the same over the threshold grid (:class:`intent.evaluate.SequenceMetrics`);
    ``bins``: the [lo, hi) bins (metres); ``per_bin``: one row per model, feature set and bin
    with ``n_samples, n_pos, n_neg, n_sequences, auroc`` (:func:`intent.evaluate.per_bin_auroc`,
    last bin ``mean``); ``grid``: its AUROCs, rows (model, feature set), columns the bins and
    ``mean``; ``view``: ``"paper"`` (the paper's protocol) or ``"anticipation"`` (only the
    samples at least ``lead_s`` s before each person's arrival within 1 m,
    :func:`intent.evaluate.anticipation_view`; ``counts``: its positives and negatives kept
    and left out). ``at`` also holds, in arrival terms on the whole track,
    ``share_decided_before_arrival`` and ``median_distance_at_decision_m``
    (:func:`intent.evaluate.arrival_decisions`)."""

    config: tuple
    threshold: float
    bins: tuple
    at: dict
    curve: pd.DataFrame
    per_bin: pd.DataFrame
    grid: pd.DataFrame
    view: str = "paper"
    lead_s: float = 0.0
    counts: dict | None = None


#: the views of the explorer: the paper's protocol, and decisions before arrival within 1 m
VIEWS = ("paper", "anticipation")


def explore(preds: dict, sequences: pd.DataFrame, *, config=("lstm", "f5"),
            threshold: float = 0.5, edges_m=PAPER_BIN_EDGES_M, curve=None, view: str = "paper",
            lead_s: float = 0.0) -> Exploration:
    """Precision, recall and advance time of ``config``'s irreversible decision at
    ``threshold``, and the per-bin AUROC of every prediction in ``preds`` for the bins with
    inner edges ``edges_m`` (metres), on the paper's protocol (``view="paper"``) or on the
    anticipation view: decisions at least ``lead_s`` seconds before arrival within 1 m
    (``view="anticipation"``; the bins below 1 m are then empty).

    ``preds``: ``{(model, feature_set): predictions frame}`` (:meth:`intent.study.Run.ablation`
    with ``return_predictions=True``, or :func:`intent.evaluate.ablation_predictions`);
    ``sequences``: the labelled data's sequence table. ``curve``: the config's
    :func:`intent.evaluate.sequence_metrics` curve when already computed (it does not depend
    on the threshold or the bins; it does depend on the view and the lead)."""
    config = tuple(config)
    if view not in VIEWS:
        raise ValueError(f"view={view!r}; valid: {', '.join(VIEWS)}")
    if not (np.isfinite(lead_s) and lead_s >= 0):
        raise ValueError(f"lead_s={lead_s!r}: seconds before arrival, >= 0")
    if config not in preds:
        raise KeyError(f"config {config} not among the predictions; available: "
                       f"{', '.join(f'{m}/{f}' for m, f in preds)}")
    threshold = float(threshold)
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold={threshold}: a probability in [0, 1]")
    bins = bins_from_edges(edges_m)
    whole = preds[config]
    counts = None
    if view == "anticipation":
        counts = ev.anticipation_view(whole, sequences, lead_s=lead_s)[1]
        preds = ev.anticipation_predictions(preds, sequences, lead_s=lead_s)
    pred = preds[config]
    at = ev.sequence_metrics(pred, sequences, [threshold]).curve.iloc[0].to_dict()
    arr = ev.arrival_decisions(whole, sequences, threshold)
    at.update({k: arr[k] for k in ("share_decided_before_arrival",
                                   "median_distance_at_decision_m")})
    if curve is None:
        curve = ev.sequence_metrics(pred, sequences).curve
    rows = []
    for (m, fs), p in preds.items():
        pb = ev.per_bin_auroc(p, bins)
        rows.append(pb.assign(model=m, feature_set=fs))
    per_bin = pd.concat(rows, ignore_index=True)[
        ["model", "feature_set", "bin", "lo_m", "hi_m", "n_samples", "n_pos", "n_neg",
         "n_sequences", "auroc"]]
    order = list(dict.fromkeys(per_bin["bin"]))
    grid = per_bin.pivot_table(index=["model", "feature_set"], columns="bin", values="auroc",
                               aggfunc="first", dropna=False)
    grid = grid.reindex(columns=order).reindex(list(preds))
    grid.columns.name = "bin (m)"
    return Exploration(config, threshold, bins, at, curve, per_bin, grid, view, float(lead_s),
                       counts)


def explore_figure(res: Exploration):
    """Left: precision, recall and advance time against the threshold, the chosen threshold
    marked; right: the per-bin AUROC grid (colour 0.5 to 1, each cell annotated)."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.4), gridspec_kw={"width_ratios": [1, 1.3]})
    c = res.curve
    a1.plot(c["threshold"], c["tpr"], label="recall (sequences)")
    a1.plot(c["threshold"], c["precision"], label="precision (sequences)")
    a1.set_xlabel("decision threshold on P(interacts)")
    a1.set_ylabel("recall, precision")
    a1.set_xlim(0, 1)
    a1.set_ylim(0, 1.02)
    a1.axvline(res.threshold, color="k", lw=1)
    ax = a1.twinx()
    ax.plot(c["threshold"], c["advance_time_s"], color="C2", ls="--", label="mean advance (s)")
    ax.set_ylabel("mean advance time (s)")
    ax.set_ylim(0, max(1.0, float(np.nanmax(c["advance_time_s"].to_numpy(float)))
                       if c["advance_time_s"].notna().any() else 1.0) * 1.05)
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = ax.get_legend_handles_labels()
    a1.legend(h1 + h2, l1 + l2, loc="lower left", fontsize=8)
    at = res.at
    where = "" if res.view == "paper" else f"; {res.lead_s:g} s before arrival"
    a1.set_title(f"{res.config[0].upper()} {res.config[1]} at {res.threshold:.3f}{where}: "
                 f"recall {at['tpr']:.2f}, precision {at['precision']:.2f}, advance "
                 f"{at['advance_time_s']:.1f} s", fontsize=9)
    g = res.grid
    im = a2.imshow(g.to_numpy(float), vmin=0.5, vmax=1.0, cmap="viridis", aspect="auto")
    a2.set_xticks(range(g.shape[1]), [str(b) for b in g.columns], fontsize=8)
    a2.set_yticks(range(g.shape[0]), [f"{m.upper()} {f}" for m, f in g.index], fontsize=8)
    a2.set_xlabel("distance bin (m)")
    for i in range(g.shape[0]):
        for j in range(g.shape[1]):
            v = g.iat[i, j]
            a2.text(j, i, "-" if not np.isfinite(v) else f"{v:.2f}", ha="center", va="center",
                    fontsize=7, color="w" if np.isfinite(v) and v < 0.75 else "k")
    fig.colorbar(im, ax=a2, label="AUROC within the bin")
    a2.set_title("per-bin AUROC (samples of each bin only)", fontsize=9)
    fig.tight_layout()
    return fig


def explorer(preds: dict, sequences: pd.DataFrame, *, config=("lstm", "f5")):
    """The ipywidgets front end of :func:`explore` (JupyterLab): a threshold slider, the bin
    mode, the number of bins and the last edge; every change redraws :func:`explore_figure`
    and the table of the decision. Returns the widget box."""
    import ipywidgets as w
    import matplotlib.pyplot as plt
    from IPython.display import display

    pred = preds[tuple(config)]
    d = pred.loc[ev.metrics.scored_mask(pred), "d"].to_numpy(float)
    curves: dict = {}          # (view, lead s) -> the config's curve
    thr = w.FloatSlider(value=0.5, min=0.0, max=1.0, step=0.005, readout_format=".3f",
                        description="threshold", continuous_update=False)
    mode = w.ToggleButtons(options=BIN_MODES, value="paper", description="bins")
    n_bins = w.IntSlider(value=7, min=2, max=12, description="number", continuous_update=False)
    max_m = w.FloatSlider(value=3.0, min=0.5, max=8.0, step=0.25, description="last edge (m)",
                          continuous_update=False)
    view = w.ToggleButtons(options=VIEWS, value="paper", description="view")
    lead = w.FloatSlider(value=0.0, min=0.0, max=5.0, step=0.5, description="lead (s)",
                         continuous_update=False,
                         tooltip="anticipation view: decide at least this long before arrival")
    out = w.Output()

    def redraw(*_):
        with out:
            out.clear_output(wait=True)
            edges = bin_edges(d, mode.value, n_bins.value, max_m.value)
            key = (view.value, lead.value if view.value == "anticipation" else 0.0)
            res = explore(preds, sequences, config=config, threshold=thr.value, edges_m=edges,
                          curve=curves.get(key), view=key[0], lead_s=key[1])
            curves[key] = res.curve
            if res.counts is not None:
                print(f"before arrival - {res.lead_s:g} s: {res.counts['n_positive']} positives "
                      f"({res.counts['n_positive_left_out']} left out, no sample that early), "
                      f"{res.counts['n_negative']} negatives")
            display(explore_figure(res))
            plt.close("all")
            display(pd.DataFrame([res.at]).round(3))

    for s in (thr, mode, n_bins, max_m, view, lead):
        s.observe(redraw, names="value")
    redraw()
    return w.VBox([w.HBox([thr, lead]), view, mode, w.HBox([n_bins, max_m]), out])


def decision_table(*results: Exploration) -> pd.DataFrame:
    """The decision of each :func:`explore` result side by side: view and lead (s), recall,
    precision, advance (s), the share of interactions decided before arrival, the median
    distance at the decision (m) and the view's positives (kept, left out)."""
    rows = {}
    for r in results:
        name = "paper's protocol" if r.view == "paper" else f"{r.lead_s:g} s before arrival"
        c = r.counts or {}
        rows[name] = {"threshold": r.threshold, "recall": r.at["tpr"],
                      "precision": r.at["precision"], "advance (s)": r.at["advance_time_s"],
                      "share decided before arrival": r.at["share_decided_before_arrival"],
                      "median distance at decision (m)": r.at["median_distance_at_decision_m"],
                      "positives (left out)": (f"{c['n_positive']} ({c['n_positive_left_out']})"
                                               if c else "all")}
    return pd.DataFrame(rows).T.map(lambda v: round(v, 3) if isinstance(v, float) else v)


__all__ = ["BIN_MODES", "decision_table", "VIEWS", "bins_from_edges", "bin_edges", "Exploration", "explore",
           "explore_figure", "explorer"]
