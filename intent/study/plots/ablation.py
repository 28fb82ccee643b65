"""Figures and tables of the feature ablation and the distance bins (notebooks 02 and 03), and
the training curves of the fits behind them."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import paper
from ... import evaluate
from ..claims import format_p
from .figures import C_CHANCE, C_PAPER, METRIC_LABELS, note_figure, load_pyplot, model_label

# ------------------------------------------------------------------------------------------
# 02 / 03: the feature ablation
# ------------------------------------------------------------------------------------------
MODEL_ORDER = ("lc", "rf", "mlp", "lstm", "engagement")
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
    t = _once(table[table["metric"] == metric])
    piv = {}
    for r in t.itertuples():
        ci = (f" [{r.ci_low:.2f}, {r.ci_high:.2f}]" if np.isfinite(r.ci_low) else "")
        piv.setdefault(model_label(r.model), {})[r.feature_set] = (
            f"{r.value:.3f}{ci}" if np.isfinite(r.value) else "n/a")
    meas = pd.DataFrame(piv).T
    meas = meas.loc[[model_label(m) for m in MODEL_ORDER if model_label(m) in meas.index]]
    meas = meas[[f for f in paper.PAPER_FEATURE_SETS if f in meas.columns]].fillna("-")
    if metric == "average_precision":
        rate = positive_rate(table, metric)
        meas.loc["chance (share of positive samples)"] = f"{rate:.3f}" if np.isfinite(rate) \
            else "n/a"
    if not (with_paper and metric == "pooled_auroc"):
        return meas
    ref = paper.table2().rename(index=model_label).reindex(index=meas.index, columns=meas.columns)
    ref = ref.map(lambda v: "-" if pd.isna(v) else f"{v:.3f}")
    return pd.concat({"this run [95% CI over sequences]": meas,
                      "paper, Table 2": ref}, axis=1)


def pooled_bars(table: pd.DataFrame, metric: str = "pooled_auroc"):
    """Grouped bars of ``metric`` (models x feature sets) with 95% intervals; the paper's
    Table 2 values as black ticks."""
    plt = load_pyplot()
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
                  [model_label(m) + (f"\n(training-free, {ENGAGEMENT_SET} pose)" if m == "engagement"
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
    t = table[table["feature_set"] == evaluate.CONTROL_SET]
    best = evaluate.best_configuration(table, "mean_bin_auroc")
    t = pd.concat([t, table[(table["model"] == best[0]) & (table["feature_set"] == best[1])]])
    rows = {}
    for r in t.itertuples():
        if r.metric not in ("pooled_auroc", "mean_bin_auroc", "sequence_auroc"):
            continue
        name = (r.model.replace("_", " ") if r.feature_set == evaluate.CONTROL_SET
                else f"best model: {model_label(r.model)} {r.feature_set}")
        ci = f" [{r.ci_low:.3f}, {r.ci_high:.3f}]" if np.isfinite(r.ci_low) else ""
        rows.setdefault(name, {})[r.metric.replace("_", " ")] = f"{r.value:.3f}{ci}"
    return pd.DataFrame(rows).T


def per_bin_grid(table: pd.DataFrame):
    """The paper's Fig. 3: AUROC per distance bin (columns, plus the mean over bins) for each
    model (rows), one bar per feature set; dotted line: chance (0.5)."""
    plt = load_pyplot()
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
                ax.set_ylabel(f"{model_label(m)}\nAUROC", fontsize=9)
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
        rows.setdefault((model_label(r.model), r.feature_set), {})[col] = (
            f"{r.value:.3f}{ci}" if np.isfinite(r.value) else "n/a (one class)")
    out = pd.DataFrame(rows).T
    out = out[[f"{b} m" for b in order] + ["mean over bins"]]
    key = {model_label(m): i for i, m in enumerate(MODEL_ORDER)}
    out = out.loc[sorted(out.index, key=lambda k: (key.get(k[0], 99), k[1]))]
    out.index.names = ["model", "feature set"]
    return out.fillna("-")


def best_vs_paper_choice(table: pd.DataFrame, preds: dict, *, n_boot: int = 200,
                         seed: int = 0) -> pd.DataFrame:
    """Paired bootstrap (over sequences) of the mean per-bin AUROC of the best configuration of
    this run against the paper's choice (LSTM on f5), from
    :func:`intent.evaluate.run_feature_ablation` with ``return_predictions=True``."""
    best = evaluate.best_configuration(table, "mean_bin_auroc")
    choice = tuple(paper.PAPER_CHOICE)
    if choice not in preds:
        return pd.DataFrame({"note": [f"the paper's choice {choice} was not evaluated here"]})
    t = evaluate.paired_bootstrap_test(preds[best], preds[choice], "mean_bin_auroc",
                                       n_boot=n_boot, seed=seed)
    row = {"best of this run": f"{model_label(best[0])} {best[1]}",
           "its mean per-bin AUROC": t["estimate_a"],
           "paper's choice": f"{model_label(choice[0])} {choice[1]}",
           "paper's choice, this run": t["estimate_b"], "difference": t["difference"],
           "95% CI of the difference": f"[{t['low']:.3f}, {t['high']:.3f}]",
           "bootstrap p (no difference)": format_p(t["p_value"], t["n_boot"]),
           "replicates": t["n_boot"]}
    return pd.DataFrame({"value": pd.Series(row, dtype=object)}).map(
        lambda v: round(v, 3) if isinstance(v, float) else v)


# ------------------------------------------------------------------------------------------
# 02-feature-ablation: training (early stopping)
# ------------------------------------------------------------------------------------------
def training_curves(preds: dict, models=("lstm", "mlp"), feature_set: str | None = None):
    """Validation loss per epoch of every fold's fit (one line per fold, one panel per model)
    of the cross-validated predictions ``preds`` (``{(model, feature set): frame}``, fit
    records in ``attrs["infos"]``) on ``feature_set`` (default f5, else the last feature set
    in ``preds``); a dot marks the epoch whose weights were kept, a cross an epoch bound that
    ended a fit. Training loss dashed."""
    plt = load_pyplot()
    if feature_set is None:
        fsets = sorted({fs for _, fs in preds})
        feature_set = "f5" if "f5" in fsets else (fsets[-1] if fsets else "f5")
    have = [m for m in models if (m, feature_set) in preds
            and any(i.get("history") for i in preds[(m, feature_set)].attrs.get("infos", []))]
    if not have:
        return note_figure(f"no per-epoch training record for {', '.join(models)} on "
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
        ax.set_title(f"{model_label(m)}, {feature_set}: validation (solid), training (dashed)")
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


