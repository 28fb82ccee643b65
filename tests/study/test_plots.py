"""The report figures' helpers: numbered figures with alt text and no external URL, the p value
formatter, the per-bin bootstrap, the per-bin counts, and the paper-vs-ours figure."""
from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from intent import evaluate  # noqa: E402
from intent.study import claims, paper, plots  # noqa: E402
from intent.study.claims.base import _p  # noqa: E402
from intent.study.plots import data_figures as plots_data, figures  # noqa: E402


def _fig():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 2], label="recall")
    ax.set_xlabel("threshold")
    ax.set_ylabel("share")
    ax.set_title("A title")
    ax.legend()
    return fig


def test_figure_html_embeds_png_with_alt_and_caption():
    html = plots.figure_html(_fig(), "Recall & precision <against> the threshold.", 3)
    assert html.startswith('<figure class="intent-figure" id="figure-3"')
    assert "data:image/png;base64," in html and "http" not in html
    alt = re.search(r'alt="([^"]*)"', html).group(1)
    # the alt text names the figure, the caption and what is drawn, escaped
    assert alt.startswith("Figure 3. Recall &amp; precision &lt;against&gt;")
    assert "x axis 'threshold' from" in alt and "legend: recall" in alt
    assert "<figcaption><b>Figure 3.</b> Recall &amp; precision &lt;against&gt; the threshold." \
        in html
    explicit = plots.figure_html(_fig(), "c", 1, alt="two lines")
    assert 'alt="two lines"' in explicit


def test_figure_numbers_count_up_and_repeat_for_the_same_caption(monkeypatch):
    shown = []
    plt.close("all")
    monkeypatch.setattr(figures, "_FIGURE_NUMBERS", {})
    import IPython.display as ipd

    monkeypatch.setattr(ipd, "display", lambda obj, raw=False: shown.append(obj))
    assert plots.figure(_fig(), "first") is None
    plots.figure(_fig(), "second")
    plots.figure(_fig(), "first")            # a re-run cell keeps its number
    plots.figure(None, "absent")             # nothing shown, no number used
    assert [s["text/plain"] for s in shown] == ["Figure 1. first", "Figure 2. second",
                                                "Figure 1. first"]
    assert all("<figure" in s["text/html"] for s in shown)
    assert plt.get_fignums() == []           # closed: the inline backend shows nothing twice


def test_describe_figure_of_a_grid_and_a_note():
    fig, axes = plt.subplots(2, 4)
    for i, ax in enumerate(axes.flat):
        ax.set_title(f"bin {i % 4}")
        ax.set_ylabel("LC\nAUROC" if i < 4 else "RF\nAUROC")
    d = plots.describe_figure(fig)
    assert "A grid of 8 panels" in d and "rows: LC AUROC, RF AUROC" in d and "bin 3" in d
    assert "no data" in plots.describe_figure(figures.note_figure("no data"))


@pytest.mark.parametrize("p, n_boot, text", [(0.0, None, "< 0.001"), (0.0004, 1000, "< 0.001"),
                                             (0.0, 200, "< 0.005"), (0.004, 200, "< 0.005"),
                                             (0.01, 200, "0.010"), (0.5, None, "0.500"),
                                             (None, None, "n/a"), (float("nan"), 10, "n/a")])
def test_format_p(p, n_boot, text):
    assert claims.format_p(p, n_boot) == text


def test_claims_and_tables_share_the_p_formatter():
    assert _p(0.0, 200) == claims.format_p(0.0, 200) == "< 0.005"
    vt = {"lstm": dict(estimate_a=0.7, estimate_b=0.69, difference=0.01, low=-0.01, high=0.03,
                       p_value=0.0, n_boot=1000)}
    assert plots.velocity_table(vt).iloc[0]["bootstrap p"] == "< 0.001"


def _pred(seed=1, n=3000, n_seq=120):
    rng = np.random.default_rng(seed)
    sid = rng.integers(0, n_seq, n)
    y = (rng.random(n) < 0.3).astype(int)
    return pd.DataFrame(dict(sequence_id=sid, interacts=y, proba=np.clip(y * 0.2 + rng.random(n),
                                                                        0, 1),
                             d=rng.random(n) * 4, scored=True, t=np.arange(n) * 0.1))


def test_bootstrap_bins_mean_equals_bootstrap_ci_and_bins_cover_their_estimates():
    pred = _pred()
    a = evaluate.bootstrap_ci(pred, "mean_bin_auroc", n_boot=300, seed=3)
    b = evaluate.bootstrap_bins(pred, n_boot=300, seed=3)
    assert (b["mean"]["low"], b["mean"]["high"]) == (a["low"], a["high"])
    pb = evaluate.per_bin_auroc(pred)
    assert len(b["bins"]) == len(evaluate.PAPER_BINS)
    for r, ci in zip(pb.iloc[:-1].itertuples(), b["bins"]):
        assert ci["low"] <= r.auroc <= ci["high"] and ci["high"] - ci["low"] < 0.3
    # reproducible with the seed, different without it
    assert evaluate.bootstrap_bins(pred, n_boot=300, seed=3) == b
    assert evaluate.bootstrap_bins(pred, n_boot=300, seed=4)["bins"] != b["bins"]
    # a bin with one class has no interval
    one = pred.copy()
    one.loc[one["d"] < 0.75, "interacts"] = 0
    assert np.isnan(evaluate.bootstrap_bins(one, n_boot=50, seed=0)["bins"][0]["low"])


def _ablation_table():
    pred = _pred()
    rows = []
    for m, fs in (("lc", "f1"), ("lstm", "f1"), ("engagement", "f5"), ("engagement", "f6")):
        rows += evaluate.experiments.metrics_rows(m, fs, pred, None, 100, 0, evaluate.PAPER_BINS)
    return pd.DataFrame(rows), pred


def test_per_bin_counts_and_auroc_table():
    table, pred = _ablation_table()
    counts = plots.per_bin_counts(table)
    pb = evaluate.per_bin_auroc(pred)
    assert list(counts["samples"]) == list(pb["n_samples"].iloc[:-1])
    assert list(counts["positive samples"]) == list(pb["n_pos"].iloc[:-1])
    assert list(counts["sequences"]) == list(pb["n_sequences"].iloc[:-1])
    assert set(counts["same for every model"]) == {"yes"}
    t = plots.per_bin_auroc_table(table)
    # the engagement heuristic once (its f6 rows repeat f5's), every bin with its interval
    assert list(t.index) == [("LC", "f1"), ("LSTM", "f1"), ("Engagement", "f5")]
    assert re.fullmatch(r"0\.\d{3} \[0\.\d\d, 0\.\d\d\]", t.iloc[0]["< 0.75 m"]
                        if "< 0.75 m" in t else t.iloc[0].iloc[0])
    assert t.columns[-1] == "mean over bins"


def test_average_precision_table_gives_its_chance_level():
    table, pred = _ablation_table()
    t = plots.auroc_table(table, "average_precision")
    assert t.loc["chance (share of positive samples)"].iloc[0] == \
        f"{pred['interacts'].mean():.3f}"


def test_operating_points_counts_are_integers():
    pred = _pred()
    sm = evaluate.sequence_metrics(pred)
    op = plots.operating_points(sm, {"paper": 0.86})
    assert str(op["TP"].dtype) == "Int64" and op["TP"].iloc[0] + op["FN"].iloc[0] == sm.n_positive


def test_unwrapped_yaw_has_no_jump():
    a = np.linspace(2.8, 3.6, 50)               # crosses +180 deg
    wrapped = (a + np.pi) % (2 * np.pi) - np.pi
    deg = plots_data._unwrapped_deg(wrapped)
    assert np.max(np.abs(np.diff(deg))) < 2 and -180 <= np.median(deg) < 180


def test_paper_vs_ours_figure_places_every_number():
    heads = {"02-feature-ablation": {
        "pooled_auroc": {m: {f: paper.TABLE2_POOLED_AUROC[m][f] - 0.01
                             for f in paper.PAPER_FEATURE_SETS} for m in paper.PAPER_MODELS},
        "pooled_auroc_ci": {m: {f: [0.5, 0.99] for f in paper.PAPER_FEATURE_SETS}
                            for m in paper.PAPER_MODELS}},
        "06-robot-scenarios": {"waiter_auroc_by_day": {"1": 0.8, "2": 0.85, "3": 0.9},
                               "transfer_auroc": 0.97, "transfer_auroc_ci": [0.9, 1.0],
                               "transfer_at_paper_threshold": {"recall": 1.0,
                                                               "precision": 0.7,
                                                               "advance_s": 2.5}}}
    fig = plots.paper_vs_ours_figure(heads)
    d = plots.describe_figure(fig)
    assert "30 numbers of the paper" in d and "paper inside our CI: 6/6" in d
    assert sum(len(c.lines[0].get_xdata()) for c in fig.axes[0].containers) == 30
    assert fig.axes[1].patches[0].get_height() == 2.5
    assert plots.paper_vs_ours_figure({}) is None
