"""Anticipation as a robot meets people, as the reports compute it: every predictor beside the
six controls in one list of records, the figures render, the visible area of a place."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent import evaluate as ev
from intent.evaluate import amoc
from intent.evaluate.forecasts import ANTICIPATION_CONTROLS
from intent.study import meeting, plots, realmeeting

from evaluate.synthetic import labelled_data


@pytest.fixture(scope="module")
def lab_and_preds():
    data = labelled_data(n_seq=60, seed=2, kind="approach")
    preds = {("lc", f): ev.cross_val_predict_sequences("lc", data, f, n_folds=3, seed=0,
                                                       cache=False) for f in ("f1", "f3")}
    return data, preds


def test_the_records_hold_every_predictor_and_control_at_every_horizon(lab_and_preds):
    data, preds = lab_and_preds
    m = meeting.measure(data, preds, place="synthetic", source="simulated", n_boot=20,
                        n_folds=3, horizons=(0.0, 2.0))
    names = {r["predictor"] for r in m["records"]}
    assert names == set(ANTICIPATION_CONTROLS) | {"lc_f1", "lc_f3"}
    assert len(m["records"]) == 2 * len(names)
    by = {(r["predictor"], r["horizon_s"]): r for r in m["records"]}
    assert by[("lc_f3", 2.0)]["setting"] == "in_place" and by[("heading", 2.0)]["setting"] == \
        "untrained" and by[("entry_position", 0.0)]["setting"] == "in_place"
    # the trained models are also read at the thresholds stored from the other folds
    assert by[("lc_f3", 0.0)]["at_stored"] is not None and by[("elapsed", 0.0)]["at_stored"] is None
    assert by[("random", 0.0)]["n_draws"] == amoc.N_RANDOM_DRAWS
    assert 0.4 <= by[("random", 0.0)]["auroc_matched"] <= 0.6
    t = meeting.records_table(m)
    assert set(t.index.get_level_values(0)) == {0.0, 2.0}
    s = meeting.summary(m["records"], "lc_f3", 0.0)
    assert s["best_control"]["predictor"] in ANTICIPATION_CONTROLS and \
        s["best_control"]["predictor"] != "random"
    for fig in (plots.amoc_curves(m), plots.lead_distribution(m),
                plots.matched_auroc_by_horizon(m),
                plots.alarm_timelines(preds[("lc", "f3")], data.sequences, 0.5)):
        assert fig.axes
    assert plots.amoc_curves(None).axes


def test_predictions_of_other_samples_are_refused(lab_and_preds):
    data, preds = lab_and_preds
    short = {"lc_f1": preds[("lc", "f1")].iloc[:-5]}
    with pytest.raises(ValueError, match="rows for"):
        meeting.measure(data, short, place="x", source="simulated", n_boot=0, n_folds=3)
    shuffled = {"lc_f1": preds[("lc", "f1")].sample(frac=1.0, random_state=0)}
    with pytest.raises(ValueError, match="not in the samples' row order"):
        meeting.measure(data, shuffled, place="x", source="simulated", n_boot=0, n_folds=3)
    other = {"a": preds[("lc", "f1")],
             "b": preds[("lc", "f3")].assign(fold=preds[("lc", "f3")]["fold"].to_numpy()[::-1])}
    with pytest.raises(ValueError, match="other folds"):
        meeting.measure(data, other, place="x", source="simulated", n_boot=0, n_folds=3)


def test_unseen_share_is_the_part_of_the_disc_outside_the_recorded_area():
    g = np.linspace(-10, 10, 41)
    full = pd.DataFrame([(x, y) for x in g for y in g], columns=["x", "y"])
    half = full[full["x"] >= 0]
    assert realmeeting.unseen_share(full, 8.0) == 0.0
    assert realmeeting.unseen_share(half, 8.0) == pytest.approx(0.5, abs=0.02)


def test_reach_counts_show_more_lead_with_a_wider_segmentation():
    near = labelled_data(n_seq=40, seed=3, kind="approach")
    t = realmeeting.reach_counts(near, near, horizons=(0.0, 3.0))
    # the same data twice: the two radii agree, and fewer people remain at 3 s than at 0 s
    assert (t["detectable"]["4 m"] == t["detectable"]["visible"]).all()
    assert t["detectable"]["4 m"].loc[3.0] <= t["detectable"]["4 m"].loc[0.0]


@pytest.mark.slow
def test_cue_importance_counts_folds_and_finds_a_cue_that_matters(lab_and_preds):
    """Shuffling the cue that separates the synthetic walkers costs held-out AUROC (a
    permutation that changed nothing would give 0 everywhere); every fold is counted, and a
    place whose folds hold one class says so instead of a number."""
    from dataclasses import replace
    from types import SimpleNamespace
    data, _ = lab_and_preds

    def table(d):
        return realmeeting.cue_importance({"p": {"data": SimpleNamespace(labelled=d)}},
                                          n_folds=3, n_repeats=3, seed=0)
    t = table(data)
    drop = t.loc["p", "AUROC drop (mean)"]
    assert len(drop) == 6 and (t["folds"] == 3).all()
    assert drop.max() > 0.05
    seqs = data.sequences.assign(label=0, t_interaction=np.nan)
    none = table(replace(data, sequences=seqs))
    assert (none["folds"] == 0).all() and (none["folds left out (one class)"] == 3).all()
    assert none["AUROC drop (mean)"].isna().all()


@pytest.mark.slow
def test_the_cue_null_keeps_each_persons_samples_and_finds_no_cue(lab_and_preds):
    """Under the null (outcomes permuted among persons, every person's samples kept) the
    drops are near 0, far below the cue that separates the synthetic walkers: a cue is above
    the null only where the outcome depends on it."""
    from types import SimpleNamespace
    data, _ = lab_and_preds
    t = realmeeting.cue_importance({"p": {"data": SimpleNamespace(labelled=data)}},
                                   n_folds=3, n_repeats=3, n_null=2, seed=0)
    assert (t["nulls"] == 2).all()
    top = t["AUROC drop (mean)"].idxmax()
    assert t.loc[top, "above null"]
    assert t["null drop (largest)"].max() < t["AUROC drop (mean)"].max()
    assert t["null drop (largest)"].abs().max() < 0.1
    # the null moves outcomes between persons, never samples between them
    s = realmeeting.horizon_target(data, 2.0).samples
    y = realmeeting._person_shuffled(s, s["scored"].to_numpy(bool), np.random.default_rng(0))
    per = pd.Series(y).groupby(s["sequence_id"].to_numpy()).nunique()
    assert (per == 1).all()
    assert sorted(pd.Series(y).groupby(s["sequence_id"].to_numpy()).max()) == \
        sorted(s.groupby("sequence_id")["interacts"].max())


def test_the_maxima_give_the_records_matched_auroc(lab_and_preds):
    data, preds = lab_and_preds
    m = meeting.measure(data, preds, place="synthetic", source="simulated", n_boot=0,
                        n_folds=3, horizons=(2.0,))
    for r in m["records"]:
        if r["predictor"] == "random" or r["auroc_matched"] is None:
            continue
        mx = m["maxima"][r["predictor"]]
        from sklearn.metrics import roc_auc_score
        assert roc_auc_score(mx["label"], mx["max"]) == pytest.approx(r["auroc_matched"],
                                                                      abs=1e-12)


def _measurement(data, preds, place):
    return meeting.measure(data, preds, place=place, source="simulated", n_boot=0,
                           n_folds=3, horizons=(2.0,))


@pytest.mark.slow
def test_the_pooled_rule_pairs_every_place_and_reads_its_controls(monkeypatch):
    """An anticipator whose scores are the outcome itself beats the best control on every
    place with an interval above 0; random scores in its place do not; a control that is the
    best on a place is compared with the best of the others. (On these synthetic walkers the
    forecasts rank perfectly, so the rivals are the two that do not: where a rival is
    perfect, the oracle's difference is 0 and the rule fails, as it must.)"""
    data = labelled_data(n_seq=60, seed=2, kind="approach", min_len=60, max_len=90)
    preds = {("lc", "f3"): ev.cross_val_predict_sequences("lc", data, "f3", n_folds=3, seed=0,
                                                          cache=False)}
    ok = preds[("lc", "f3")].assign(proba=preds[("lc", "f3")]["interacts"].astype(float))
    monkeypatch.setattr(realmeeting, "ANTICIPATORS", (("oracle", "fa"),))
    monkeypatch.setattr(realmeeting, "RIVALS", ("elapsed", "closest_fixed"))
    name = f"{realmeeting.anticipator_name('oracle', 'fa')} from the other places"
    here = realmeeting.anticipator_name("oracle", "fa")
    measured = {p: {"measurement": _measurement(data, {**preds, here: ok}, p)}
                for p in ("a", "b")}
    transferred = {p: _measurement(data, {name: ok}, p) for p in ("a", "b")}
    pooled = realmeeting.pooled_difference(measured, transferred, n_boot=200, seed=0)
    rows = {r["predictor"]: r for r in pooled["rows"]}
    assert pooled["places"] == ["a", "b"] and pooled["level"] == 0.9
    assert rows[name]["holds"] and rows[name]["interval"][0] > 0
    assert set(rows[name]["per_place"]) == {"a", "b"}
    assert all(v["interval"][0] > 0 for v in rows[name]["per_place"].values())
    # the same anticipator trained in place is read by the same rule
    assert rows[here]["kind"] == "anticipator (in place)" and rows[here]["holds"]
    assert rows["random"]["holds"] is False and rows["random"]["interval"][1] < 0.2
    best = realmeeting.best_rival(measured["a"]["measurement"]["records"], "a")
    assert rows[best]["per_place"]["a"]["vs"] != best
    t = realmeeting.pooled_table(pooled)
    assert t.loc[name, "above 0"] and "a (vs " + best + ")" in t.columns


def test_the_pairing_refuses_predictors_scored_on_other_people():
    from intent.evaluate.paired import paired_difference
    a = {"label": np.array([0, 1, 0, 1]), "unit": np.array(["p1", "p2", "p3", "p4"]),
         "max": np.array([0.1, 0.9, 0.2, 0.8])}
    b = {**a, "unit": np.array(["p1", "p2", "p3", "p5"])}
    with pytest.raises(ValueError, match="same people"):
        paired_difference({"x": (a, b)}, n_boot=10)
    # a predictor against itself: difference 0, interval [0, 0]
    d = paired_difference({"x": (a, a)}, n_boot=50, seed=1)
    assert d["difference"] == 0 and d["interval"] == [0.0, 0.0]
    assert d["replicates"] + d["dropped"] == 50
