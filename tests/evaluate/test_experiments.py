"""Tests of intent.evaluate.experiments: the ablation grid, SSL days, waiter days, transfer."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import intent
from intent.dataset import label_simulation
from intent.evaluate import (CONTROLS, ablation_table, best_configuration,
                             cross_val_predict_sequences, day_groups, fit_predict,
                             per_bin_auroc, pooled_auroc, run_feature_ablation,
                             sequence_metrics, ssl_days, ssl_summary, transfer, waiter_days)
from intent.models import make_model

from .synthetic import labelled_data


# ------------------------------------------------------------------------- ablation grid

@pytest.mark.slow
def test_run_feature_ablation_tidy_table(tmp_path):
    data = labelled_data(n_seq=60, seed=6)
    table, preds = run_feature_ablation(data, ("lc", "engagement"), ("f1", "f5"), n_folds=3,
                                        n_boot=20, n_jobs=1, cache=tmp_path,
                                        return_predictions=True)
    assert set(preds) == {("lc", "f1"), ("lc", "f5"), ("engagement", "f5"),
                          *((c, "control") for c in CONTROLS)}
    assert {"model", "feature_set", "metric", "bin", "value", "ci_low", "ci_high",
            "n_samples", "n_pos", "n_neg"} <= set(table.columns)
    pivot = ablation_table(table)
    assert np.isnan(pivot.loc["engagement", "f1"]) and pivot.loc["lc", "f5"] > 0.8
    assert (table[table.metric == "bin_auroc"].groupby(["model", "feature_set"]).size() == 7).all()
    assert best_configuration(table, "pooled_auroc") in set(preds)
    again = run_feature_ablation(data, ("lc", "engagement"), ("f1", "f5"), n_folds=3,
                                 n_boot=20, n_jobs=1, cache=tmp_path)
    pd.testing.assert_frame_equal(table, again)


# ------------------------------------------------------------------------------ SSL, robot

def test_day_groups_are_contiguous_and_even():
    data = labelled_data(n_seq=47)
    g = day_groups(data, 10)
    order = data.sequences.sort_values("t_start")["sequence_id"]
    assert np.all(np.diff(g.reindex(order).to_numpy()) >= 0)
    assert g.value_counts().max() - g.value_counts().min() <= 1


def test_ssl_days_one_row_per_run_and_day():
    data = labelled_data(n_seq=60, seed=7)
    t = ssl_days(data, "lc", "f5", n_days=4, n_runs=3, seed=0, n_jobs=1, cache=False)
    assert len(t) == 12 and set(t["day"]) == {0, 1, 2, 3}
    assert (t[t.day == 0]["mean_bin_auroc"] == 0.5).all()
    assert (t.groupby("run")["group"].nunique() == 4).all()      # each day tested once a run
    assert (t.groupby("run")["n_train_sequences"].apply(lambda s: s.is_monotonic_increasing)).all()
    assert t[t.day == 3]["n_train_sequences"].iloc[0] == 45
    assert t.attrs["n_fits"] <= 3 * 3
    s = ssl_summary(t)
    assert list(s.index) == [0, 1, 2, 3] and s.loc[3, "median"] > 0.6
    t2 = ssl_days(data, "lc", "f5", n_days=4, n_runs=3, seed=0, n_jobs=1, cache=False)
    pd.testing.assert_frame_equal(t, t2)


def test_ssl_days_scores_each_day_before_arrival_too():
    """A presence cue (time within 1 m so far) is zero before every arrival: on the view its
    AUROC is chance on every day, whatever it scores on the paper's protocol; the view's
    columns of a model are filled on every day (day 0: no model, chance)."""
    from intent.evaluate import CONTROLS

    data = labelled_data(n_seq=60, seed=7)
    m, fs = CONTROLS["dwell_so_far"]
    t = ssl_days(data, m, fs, n_days=3, n_runs=2, seed=0, n_jobs=1, cache=False)
    assert np.allclose(t["pooled_auroc_before_arrival"], 0.5)
    assert (t.loc[t.day > 0, "pooled_auroc"] > 0.5).all()
    lc = ssl_days(data, "lc", "f5", n_days=3, n_runs=2, seed=0, n_jobs=1, cache=False)
    assert (lc.loc[lc.day == 0, "mean_bin_auroc_before_arrival"] == 0.5).all()
    assert lc["pooled_auroc_before_arrival"].between(0, 1).all()


def test_ssl_days_are_read_as_the_robot_meets_people():
    """Each day is also scored on matched windows 2 s before arrival: day 0 (no model, one
    constant score) ranks at chance and alarms nobody; the random control stays near chance;
    the columns equal the measurement computed on that day's predictions directly."""
    from intent.evaluate import CONTROLS, amoc

    data = labelled_data(n_seq=90, seed=7, kind="approach", min_len=60, max_len=90)
    lc = ssl_days(data, "lc", "f5", n_days=3, n_runs=2, seed=0, n_jobs=1, cache=False)
    assert (lc.loc[lc.day == 0, "auroc_matched"] == 0.5).all()
    assert (lc.loc[lc.day == 0, "detected_at_fa10"] == 0.0).all()
    m, fs = CONTROLS["random"]
    rnd = ssl_days(data, m, fs, n_days=3, n_runs=4, seed=0, n_jobs=1, cache=False)
    assert abs(rnd.loc[rnd.day > 0, "auroc_matched"].mean() - 0.5) < 0.15
    assert lc["auroc_matched"].dropna().between(0, 1).all()


def test_waiter_days_and_transfer():
    waiter = labelled_data(n_seq=45, seed=8)
    info = labelled_data(n_seq=24, seed=9)
    w = waiter_days(waiter, "lc", "f5", n_days=3, n_jobs=1, cache=False)
    assert list(w["day"]) == [0, 1, 2, 3] and w["pooled_auroc"].iloc[0] == 0.5
    assert list(w["n_folds"]) == [0, 2, 2, 3] and w["n_sequences"].iloc[-1] == 45
    assert w["pooled_auroc"].iloc[-1] > 0.8
    tr = transfer(waiter, info, "lc", "f5", threshold=0.86, cache=False)
    assert len(tr.predictions) == len(info.samples)
    assert tr.sequence.auroc > 0.8
    assert {"tpr", "precision", "advance_time_s"} <= set(tr.at_threshold)
    assert tr.at_threshold["threshold"] == 0.86


# ------------------------------------------------------------------ simulator scenarios

@pytest.fixture(scope="module")
def scenarios():
    simulate = pytest.importorskip("intent.simulate").simulate
    return {"coffee": label_simulation(simulate("coffee", seed=0, n_sequences=100)),
            "waiter": label_simulation(simulate("waiter", seed=0, n_sequences=44)),
            "info": label_simulation(simulate("info", seed=0, n_sequences=24))}


@pytest.mark.parametrize("scenario", ["coffee", "waiter", "info"])
@pytest.mark.slow
def test_protocol_runs_on_every_scenario(scenarios, scenario):
    data = scenarios[scenario]
    lstm = make_model("lstm", max_epochs=2, min_updates=0, batch_size=16)
    for model in ("lc", "engagement", lstm):
        pred = cross_val_predict_sequences(model, data, "f5", n_folds=3, n_jobs=1, cache=False)
        assert pred["proba"].between(0, 1).all()
        assert 0.0 <= pooled_auroc(pred) <= 1.0
        pb = per_bin_auroc(pred)
        assert len(pb) == 8
        sm = sequence_metrics(pred, data.sequences)
        assert sm.n_positive == int(data.sequences["label"].sum())
    t = ssl_days(data, "lc", "f5", n_days=3, n_runs=2, n_jobs=1, cache=False)
    assert len(t) == 6
    w = waiter_days(data, "lc", "f6", n_days=3, n_jobs=1, cache=False)
    assert len(w) == 4


def test_waiter_to_info_transfer_on_simulated_data(scenarios):
    tr = transfer(scenarios["waiter"], scenarios["info"], "lc", "f5", cache=False)
    assert tr.sequence.n_positive == int(scenarios["info"].sequences["label"].sum())
    # the transfer scores exactly what fit_predict gives on the info data
    again = fit_predict("lc", scenarios["waiter"], scenarios["info"], "f5", cache=False)
    assert tr.sequence.auroc == pytest.approx(
        sequence_metrics(again, scenarios["info"].sequences).auroc, abs=1e-12)
    # and a random score transfers at its own chance level, not at the model's
    rnd = transfer(scenarios["waiter"], scenarios["info"], "random", "f5", cache=False)
    assert abs(rnd.pooled_auroc - 0.5) < 0.05


def _walkers_and_passers(n, t0=0.0):
    """n people walking up to the robot and staying (interacting), n crossing at 3 m."""
    from conftest import passer, walker
    parts = []
    for i in range(n):
        parts.append(walker(track_id=2 * i, t0=t0 + 40 * i, speed=1.0 + 0.05 * i))
        parts.append(passer(track_id=2 * i + 1, t0=t0 + 40 * i + 20, lateral=2.5 + 0.1 * i))
    tracks = pd.concat(parts, ignore_index=True)
    return intent.label_by_distance(intent.segment(tracks))


def test_transfer_known_answers_on_hand_built_tracks():
    """Distance separates walkers-up (closest approach 0.5 m) from passers (>= 2.5 m)
    perfectly, so a model trained on distance, and the closest approach alone, transfer with
    sequence AUROC exactly 1; random scores do not."""
    train, test = _walkers_and_passers(4), _walkers_and_passers(3, t0=1000.0)
    assert test.sequences["label"].tolist().count(1) == 3
    assert transfer(train, test, "lc", "f1", cache=False).sequence.auroc == 1.0
    assert transfer(train, test, *CONTROLS["closest_approach"], cache=False).sequence.auroc == 1.0
    assert transfer(train, test, "random", "f1", cache=False).sequence.auroc < 1.0
