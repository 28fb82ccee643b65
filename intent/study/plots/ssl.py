"""Figures and tables of the self-supervised days (05) and of the robot scenarios (06)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ...evaluate import day_groups, ssl_summary
from ..claims import format_p
from .figures import C_CHANCE, C_NEG, C_PAPER, C_POS, METRIC_LABELS, load_pyplot, model_label

# ------------------------------------------------------------------------------------------
# 05: self-supervised days; 06: the waiter
# ------------------------------------------------------------------------------------------
def ssl_boxplots(tab: pd.DataFrame, metric: str = "mean_bin_auroc", *,
                 paper_steep: bool = True):
    """The paper's Fig. 5: AUROC of the model of each day over the shuffled runs. With
    ``paper_steep`` the day by which the paper's median "steeply increases" (day 4, about 1500
    sequences; the paper gives Fig. 5 only as a graphic) is marked."""
    plt = load_pyplot()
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


def ssl_controls_table(tab: pd.DataFrame, controls: dict, *,
                       view: str = "paper") -> pd.DataFrame:
    """Median AUROC per day of the model's SSL runs beside those of the controls
    (:func:`intent.study.ssl_controls`), on the paper's protocol or (``view="anticipation"``)
    as the robot meets people (the matched AUROC 2 s before arrival, chance 0.5)."""
    from ..before_arrival import VIEW_METRIC

    before = view == "anticipation"
    s = ssl_summary(tab, VIEW_METRIC) if before else ssl_summary(tab)
    out = pd.DataFrame({"training sequences (median)": s["n_train_sequences"].astype(int),
                        f"{tab.attrs.get('model', 'model')} {tab.attrs.get('feature_set', '')}":
                            s["median"]})
    for name, c in controls.items():
        out[f"control: {name.replace('_', ' ')}"] = \
            c["median_by_day_anticipation" if before else "median_by_day"]
    return out.round(3)


def velocity_table(tests: dict) -> pd.DataFrame:
    """Paired bootstraps of f6 - f5 (:func:`intent.study.velocity_tests`) as a table; p as
    :func:`format_p` writes it ("< 0.001", or below the replicates' resolution)."""
    rows = {}
    for m, t in tests.items():
        rows[f"{model_label(m)} f6 - f5" + (" (positive control)" if m == "mlp" else "")] = {
            "f6": round(t["estimate_a"], 3), "f5": round(t["estimate_b"], 3),
            "difference": round(t["difference"], 3),
            "95% CI": f"[{t['low']:+.3f}, {t['high']:+.3f}]",
            "bootstrap p": format_p(t["p_value"], t["n_boot"]), "replicates": t["n_boot"]}
        eq = t.get("equivalence")
        if eq:
            rows[next(reversed(rows))].update({
                f"{eq['level']:.0%} CI": f"[{eq['low']:+.3f}, {eq['high']:+.3f}]",
                f"equivalent within +/-{eq['margin']:g} (TOST p)":
                    f"{'yes' if eq['equivalent'] else 'no'} ({format_p(eq['p'], t['n_boot'])})"})
    return pd.DataFrame(rows).T if rows else pd.DataFrame({"note": ["f5 and f6 not both run"]})


def waiter_curve(wt: pd.DataFrame):
    """Waiter-robot AUROC per day (this run) and the paper's four values."""

    plt = load_pyplot()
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

    out = wt.set_index("day")[["n_sequences", "n_folds", "pooled_auroc", "mean_bin_auroc",
                               "average_precision"]].copy()
    out["paper AUROC"] = pd.Series(paper.WAITER_DAY_AUROC)
    return out.round(3)


