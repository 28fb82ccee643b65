"""Every number of the paper beside this run's (the landing page's figure), and two tables
side by side."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import claims as _claims
from .. import paper
from .figures import C_CHANCE, C_PAPER, C_POS, OKABE_ITO, load_pyplot

# ------------------------------------------------------------------------------------------
# index: every number of the paper beside this run's
# ------------------------------------------------------------------------------------------
def paper_vs_ours_figure(source):
    """This run's value against the paper's for every number the paper reports: the 24
    Table 2 cells, the waiter days and the transfer AUROC (:func:`intent.study.claims.paper_numbers`,
    with their 95% intervals as error bars), plus the transfer's recall and precision at the
    paper's threshold 0.86 (left panel, identity line: agreement) and the mean advance time
    there against the paper's "more than 3 s" (right panel).

    ``source``: the headlines (notebook name -> headline dict, as the index reads them), or a
    ``claims.json`` dict / its ``paper_numbers`` list (then only those rows). Returns the
    figure, or None when nothing was measured."""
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
    plt = load_pyplot()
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
