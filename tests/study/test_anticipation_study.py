"""The anticipation view as the notebooks compute it: every configuration of report 04 gets its
lead-time records, the presence controls are marked zero by construction, the refused
learnt-sign time control is not drawn, and the table and figure render."""
from __future__ import annotations

import pytest

from intent import evaluate as ev
from intent import study
from intent.study import plots

from evaluate.synthetic import labelled_data


@pytest.fixture(scope="module")
def seq():
    data = labelled_data(n_seq=60, seed=2, kind="approach")
    f1 = ev.cross_val_predict_sequences("lc", data, "f1", n_folds=3, seed=0, cache=False)
    return study.sequence_study(data, "lc", "f5", n_folds=3, seed=0, n_boot=0, label="lc_f5",
                                extra={"lc_f1": f1})[2]


def test_every_configuration_has_a_lead_time_curve(seq):
    configs = {r["config"] for r in seq["lead_time"]}
    assert configs == {"lc_f5", "lc_f1", *ev.SEQUENCE_CONTROLS}
    assert "time_since_start" not in configs                  # refused at sequence level
    leads = sorted({r["lead_s"] for r in seq["lead_time"]})
    assert leads == list(ev.LEAD_TIMES_S)
    for r in seq["lead_time"]:
        assert set(r) >= {"config", "lead_s", "auroc", "recall", "n_positive",
                          "n_positive_left_out", "enough", "zero_by_construction"}
        assert r["zero_by_construction"] == (r["config"] in study.PRESENCE_CONTROLS)
        if r["zero_by_construction"] and r["auroc"] is not None:
            assert r["auroc"] == 0.5 and r["recall"] in (0.0, None)
    # fewer positives the earlier the decision must come
    n = {r["lead_s"]: r["n_positive"] for r in seq["lead_time"] if r["config"] == "lc_f5"}
    assert all(n[a] >= n[b] for a, b in zip(sorted(n), sorted(n)[1:]))
    assert seq["anticipation"]["lc_f5"]["lead_s"] == 0.0 and "arrival" in seq["anticipation_rule"]
    assert seq["extra"]["lc_f1"]["operating"]["threshold"] == \
        [r for r in seq["lead_time"] if r["config"] == "lc_f1"][0]["threshold"]


def test_the_table_and_the_figure_render(seq):
    tab = study.anticipation_table(seq)
    assert {"lc f5", "lc f1", "dwell so far", "elapsed"} <= set(tab.index)
    assert "0 s before arrival: sequence AUROC" in tab.columns
    assert "zero by construction" in tab.loc["dwell so far", "0 s before arrival: positives (left out)"]
    fig = plots.lead_time(seq["lead_time"], title="t")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "lc f5" in labels and "dwell so far" not in labels
    assert "dwell so far" in fig.legends[0].get_title().get_text()


def test_the_headline_on_the_view_is_shaped_like_the_headline(seq):
    v = seq["anticipation_view"]
    assert v["view"] == "anticipation" and v["model_label"] == "lc_f5"
    for key in ("sequence_auroc", "operating", "thresholds", "mean_advance_s", "controls",
                "n_positive", "n_positive_left_out"):
        assert key in v, key
    assert set(v["controls"]) == {"lc_f1", "random", "elapsed", "closest_approach"}
    assert v["zero_by_construction"] == ["dwell_so_far", "still_near"]
    # the view's AUROC is the lead-0 reading of the lead-time curve
    r0 = next(r for r in seq["lead_time"] if r["config"] == "lc_f5" and r["lead_s"] == 0)
    assert v["sequence_auroc"] == pytest.approx(r0["auroc"])
    assert v["n_positive"] == r0["n_positive"]


def test_the_ablation_before_arrival_has_no_samples_below_1_m():
    data = labelled_data(n_seq=60, seed=2, kind="approach")
    preds = ev.ablation_predictions(data, ["lc"], ["f1", "f3"], n_folds=3, seed=0,
                                    controls=True, cache=False)
    t = study.anticipation_ablation(preds, data, n_boot=0, seed=0)
    assert set(t["model"]) == {"lc", "random", "time_since_start", "elapsed",
                               "closest_approach"}             # presence controls left out
    bins = t[(t.metric == "bin_auroc") & (t.model == "lc") & (t.feature_set == "f1")]
    assert (bins.loc[bins["bin"].isin(["<0.75", "0.75-1"]), "n_samples"] == 0).all()
    assert (bins.loc[~bins["bin"].isin(["<0.75", "0.75-1"]), "n_samples"] > 0).any()
    # fewer scored samples than the paper's protocol: those at and after arrival are gone
    full = ev.experiments.metrics_rows("lc", "f1", preds[("lc", "f1")], data.sequences, 0, 0,
                                       ev.PAPER_BINS)
    pooled = t[(t.metric == "pooled_auroc") & (t.model == "lc") & (t.feature_set == "f1")]
    assert int(pooled["n_samples"].iloc[0]) < full[0]["n_samples"]
