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
