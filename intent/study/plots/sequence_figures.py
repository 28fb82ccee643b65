"""Figures and tables of the sequence level (notebook 04; the robot transfer of 06 reuses them):
the thresholded sequence metrics, the operating points and the calibration."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ...models.calibration import brier_score, fit_calibration, reliability_table
from .figures import C_CHANCE, C_NEG, C_PAPER, C_POS, OKABE_ITO, load_pyplot

# ------------------------------------------------------------------------------------------
# 04 / 06: sequence level
# ------------------------------------------------------------------------------------------
#: line styles of the controls on the sequence ROC
_CONTROL_STYLE = {"random": ("#777777", ":"), "time_since_start": ("#ccbb44", "-."),
                  "elapsed": ("#ccbb44", "-."), "closest_approach": ("#66ccee", "--"),
                  "dwell_so_far": ("#ee6677", "--"), "still_near": ("#aa3377", (0, (3, 1, 1, 1)))}


def paper_transfer_point() -> dict:
    """The paper's transfer operating point (sec. 4.2.2): threshold 0.86, recall 1, precision
    about 0.90, mean advance more than 3 s; for :func:`sequence_level`'s ``paper_point``."""
    return {"threshold": paper.TRANSFER_THRESHOLD, "recall": paper.TRANSFER_RECALL,
            "precision": paper.TRANSFER_PRECISION, "advance_min_s": paper.TRANSFER_MIN_ADVANCE_S}


def _roc_panel(a0, sm, controls, paper_auroc, paper_point) -> None:
    """The left panel of :func:`sequence_level`: the sequence ROC of the model and its
    controls, with the paper's AUROC and operating point."""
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
    plt = load_pyplot()
    fig, (a0, a1, a3) = plt.subplots(1, 3, figsize=(14, 3.9),
                                     gridspec_kw={"width_ratios": [1, 1.3, 0.9]})
    _roc_panel(a0, sm, controls, paper_auroc, paper_point)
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



def cross_fitted_calibration(pred: pd.DataFrame, method: str = "isotonic") -> pd.DataFrame:
    """``pred`` with ``proba`` calibrated fold by fold: each fold's probabilities mapped by a
    calibration (`intent.models.calibration.fit_calibration`) fitted on the other folds' predictions, so
    no sample is calibrated on itself. Needs a ``fold`` column (out-of-fold predictions)."""
    out = pred.copy()
    for f in np.unique(pred["fold"]):
        m = (pred["fold"] == f).to_numpy()
        out.loc[m, "proba"] = fit_calibration(pred[~m], method)(pred.loc[m, "proba"])
    return out


def reliability(preds: dict, *, n_bins: int = 10, title: str = ""):
    """Reliability diagram: observed interaction rate against mean predicted probability in
    ``n_bins`` bins of scored samples, one line per entry of ``preds`` (name -> predictions
    frame), with its Brier score in the legend; bar heights below: samples per bin."""
    plt = load_pyplot()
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




def lead_time(records: list[dict], *, title: str = "", scenario: str | None = None):
    """The lead-time curve (:func:`intent.evaluate.lead_time_curve`): sequence AUROC (left)
    and recall at each configuration's operating threshold (right) when the decision must come
    at least h s before the person's arrival within 1 m, one line per configuration; hollow
    markers: fewer than 10 positives (no verdict). Presence controls (zero before arrival by
    construction) are left out and named in the legend title. ``scenario`` keeps the records
    of one scenario (06)."""
    plt = load_pyplot()
    recs = [r for r in records if scenario is None or r.get("scenario") == scenario]
    shown = [r for r in recs if not r.get("zero_by_construction")]
    zero = sorted({r["config"] for r in recs if r.get("zero_by_construction")})
    configs = list(dict.fromkeys(r["config"] for r in shown))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    # "<config> (arrival)" (intent.study.anchoring): the colour of its config, dashed
    bases = list(dict.fromkeys(n.split(" (")[0] for n in configs))
    for name in configs:
        rs = sorted((r for r in shown if r["config"] == name), key=lambda r: r["lead_s"])
        base = name.split(" (")[0]
        col, ls = _CONTROL_STYLE.get(name, _CONTROL_STYLE.get(base, (
            OKABE_ITO[bases.index(base) % len(OKABE_ITO)], "-")))
        ls = "--" if name.endswith("(arrival)") else ls
        lw = 1.3 if base in _CONTROL_STYLE else 2.2
        for ax, key in zip(axes, ("auroc", "recall")):
            xs = [r["lead_s"] for r in rs if r[key] is not None]
            ys = [r[key] for r in rs if r[key] is not None]
            ax.plot(xs, ys, color=col, ls=ls, lw=lw,
                    label=f"{name.replace('_', ' ')}" if key == "auroc" else None)
            for r in rs:
                if r[key] is not None:
                    ax.plot([r["lead_s"]], [r[key]], "o", ms=5, color=col,
                            mfc=col if r["enough"] else "white")
    leads = sorted({r["lead_s"] for r in recs})
    for ax, lab in zip(axes, ("sequence AUROC before arrival - h", "recall at the operating "
                                                                    "threshold")):
        ax.set_xlabel("h: the decision at least h s before arrival within 1 m")
        ax.set_ylabel(lab)
        ax.set_xticks(leads)
        ax.set_ylim(-0.02, 1.02)
    axes[0].axhline(0.5, color=C_CHANCE, ls=":", lw=1)
    counts = {r["lead_s"]: r["n_positive"] for r in recs if r["config"] == configs[0]} \
        if configs else {}
    axes[1].set_title("positives per h: " + ", ".join(f"{h:g} s: {n}"
                                                     for h, n in sorted(counts.items())),
                      fontsize=8)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, max(1, len(labels))), fontsize=7,
               title=("not drawn, zero before arrival by construction: "
                      + ", ".join(z.replace("_", " ") for z in zero)) if zero else None,
               title_fontsize=7, frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.07 + 0.035 * ((len(labels) + 3) // 4), 1, 1))
    return fig
