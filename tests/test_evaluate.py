"""Tests of intent.evaluate with known answers, on hand-built LabelledData."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.metrics import average_precision_score, roc_auc_score

from intent.evaluate import (BIN_LABELS, CONTROLS, PAPER_BINS, _Ranker, ablation_table,
                             best_configuration, bootstrap_ci, cross_val_predict_sequences,
                             day_groups, fit_predict, fold_assignment, mean_bin_auroc,
                             paired_bootstrap_test, per_bin_auroc, pooled_auroc,
                             predictions_frame, run_feature_ablation, sequence_metrics,
                             ssl_days, ssl_summary, transfer, waiter_days)
from intent.label import LabelledData
import intent
from intent.dataset import label_simulation

RATE = 10.0


def _data(n_seq=60, seed=0, kind="approach", min_len=10, max_len=40) -> LabelledData:
    """Hand-built labelled data at 10 Hz.

    kind:
      "approach"  positives walk towards the robot looking at it, negatives walk across
                  looking ahead (learnable from position, yaw and motion);
      "noise"     every feature is noise, labels random;
      "separable" positives at x in [0.5, 1], negatives at x in [2, 3] (f3 separates);
      "distance"  the sample's distance bin depends on the class, but within a bin the
                  distance is uniform for both classes: only distance separates, and only
                  across bins.
    """
    rng = np.random.default_rng(seed)
    rows, seqs = [], []
    t0 = 0.0
    for i in range(n_seq):
        lab = int(i % 3 == 0)
        n = int(rng.integers(min_len, max_len))
        t = t0 + np.arange(n) / RATE
        if kind == "approach":
            if lab:
                d = np.linspace(rng.uniform(2.5, 4.0), 0.6, n)
                ang = rng.uniform(-0.5, 0.5)
                x, y = d * np.cos(ang), d * np.sin(ang)
                torso = np.arctan2(-y, -x)
                head = torso + rng.normal(0, 0.1, n)
            else:
                x = np.full(n, rng.uniform(0.8, 3.5))
                y = np.linspace(-2.0, 2.0, n) * rng.choice([-1, 1])
                torso = np.full(n, math.pi / 2 * np.sign(y[-1] - y[0]))
                head = torso + rng.normal(0, 0.3, n)
            x = x + rng.normal(0, 0.05, n)
        elif kind == "noise":
            lab = int(rng.integers(0, 2))
            x, y = rng.uniform(0.3, 4, n), rng.uniform(-2, 2, n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        elif kind == "separable":
            x = rng.uniform(0.5, 1.0, n) if lab else rng.uniform(2.0, 3.0, n)
            y = np.zeros(n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        elif kind == "distance":
            edges = np.r_[[lo for lo, _ in PAPER_BINS], 4.0]
            w = np.array([6, 5, 4, 3, 2, 1.5, 1.0])
            prob = w / w.sum() if lab else w[::-1] / w.sum()
            b = rng.choice(7, size=n, p=prob)
            x = rng.uniform(edges[b], edges[b + 1])
            y = np.zeros(n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        else:
            raise ValueError(kind)
        rows.append(pd.DataFrame({"sequence_id": i, "track_id": 100 + i, "t": t, "x": x,
                                  "y": y, "torso_yaw": np.angle(np.exp(1j * torso)),
                                  "head_yaw": np.angle(np.exp(1j * head)),
                                  "interacts": lab}))
        seqs.append(dict(sequence_id=i, track_id=100 + i, t_start=t[0], t_end=t[-1],
                         t_interaction=t[-1] if lab else np.nan, label=lab, n_samples=n))
        t0 = t[-1] + 0.5
    samples = pd.concat(rows, ignore_index=True)
    return LabelledData(samples, pd.DataFrame(seqs), {}, RATE, f"test data ({kind})")


# ----------------------------------------------------------------------------- folds / CV

def test_folds_are_even_disjoint_and_stratified():
    data = _data(n_seq=53)
    f = fold_assignment(data, 5, seed=0)
    assert f.index.is_unique and set(f.index) == set(data.sequences["sequence_id"])
    sizes = f.value_counts()
    assert sizes.max() - sizes.min() <= 1 and len(sizes) == 5
    lab = data.sequences.set_index("sequence_id")["label"]
    pos = lab.reindex(f.index).groupby(f.to_numpy()).sum()
    assert pos.max() - pos.min() <= 1
    pd.testing.assert_series_equal(f, fold_assignment(data, 5, seed=0))
    assert not f.equals(fold_assignment(data, 5, seed=1))


def test_no_sequence_in_two_folds_and_every_sample_predicted():
    data = _data()
    pred = cross_val_predict_sequences("lc", data, "f5", n_folds=5, seed=0, n_jobs=1,
                                       cache=False)
    assert len(pred) == len(data.samples) and pred["proba"].notna().all()
    assert (pred.groupby("sequence_id")["fold"].nunique() == 1).all()
    np.testing.assert_array_equal(pred["sequence_id"], data.samples["sequence_id"])


def test_noise_gives_auroc_one_half():
    data = _data(n_seq=300, kind="noise", seed=1)
    pred = cross_val_predict_sequences("lc", data, "f5", n_jobs=1, cache=False)
    assert abs(pooled_auroc(pred) - 0.5) < 0.05


def test_separable_gives_auroc_one():
    data = _data(n_seq=60, kind="separable")
    pred = cross_val_predict_sequences("lc", data, "f3", n_jobs=1, cache=False)
    assert pooled_auroc(pred) == 1.0


def test_distance_only_separates_across_bins_not_within():
    data = _data(n_seq=400, kind="distance", seed=2)
    pred = cross_val_predict_sequences("lc", data, "f1", n_jobs=1, cache=False)
    assert pooled_auroc(pred) > 0.7
    pb = per_bin_auroc(pred)
    assert list(pb["bin"]) == list(BIN_LABELS) + ["mean"]
    assert np.all(np.abs(pb["auroc"].iloc[:-1] - 0.5) < 0.06)
    assert abs(mean_bin_auroc(pred) - 0.5) < 0.03


def test_same_seed_identical_numbers_lstm():
    data = _data(n_seq=30)
    kw = dict(n_folds=3, seed=4, n_jobs=1, cache=False)
    from intent.models import make_model
    m = make_model("lstm", seed=4, max_epochs=2, min_updates=0, batch_size=8)
    a = cross_val_predict_sequences(m, data, "f5", **kw)
    b = cross_val_predict_sequences(m, data, "f5", **kw)
    np.testing.assert_array_equal(a["proba"], b["proba"])


class _CountingLC(ClassifierMixin, BaseEstimator):
    """Logistic regression that counts its fits (to observe the disk cache)."""

    fits = 0
    is_sequence_model = False

    def __init__(self, C=1.0):
        self.C = C

    def fit(self, X, y, groups=None):
        from sklearn.linear_model import LogisticRegression
        type(self).fits += 1
        self.m_ = LogisticRegression(C=self.C).fit(X, y)
        self.classes_ = self.m_.classes_
        return self

    def predict_proba(self, X, groups=None):
        return self.m_.predict_proba(X)


def test_fits_are_cached_on_disk(tmp_path):
    data = _data(n_seq=30)
    _CountingLC.fits = 0
    a = cross_val_predict_sequences(_CountingLC(), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 5
    b = cross_val_predict_sequences(_CountingLC(), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 5                       # nothing retrained
    np.testing.assert_array_equal(a["proba"], b["proba"])
    cross_val_predict_sequences(_CountingLC(C=0.1), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 10                      # changed parameters retrain


def test_parallel_equals_serial():
    data = _data(n_seq=40)
    a = cross_val_predict_sequences("lc", data, "f4", n_jobs=1, cache=False)
    b = cross_val_predict_sequences("lc", data, "f4", n_jobs=2, cache=False)
    np.testing.assert_allclose(a["proba"], b["proba"])


# ------------------------------------------------------------------------- per-bin metrics

def test_one_class_bin_is_nan_with_counts():
    pred = pd.DataFrame({"sequence_id": [0, 0, 1, 1, 2], "t": [0, .1, 0, .1, 0],
                         "d": [0.5, 0.6, 0.5, 3.2, 3.5], "interacts": [1, 1, 0, 0, 1],
                         "proba": [.9, .8, .2, .3, .7]})
    pb = per_bin_auroc(pred).set_index("bin")
    assert pb.loc["<0.75", "auroc"] == 1.0
    assert pb.loc[">=3", "auroc"] == 1.0
    assert np.isnan(pb.loc["1-1.25", "auroc"]) and pb.loc["1-1.25", "n_samples"] == 0
    assert pb.loc["mean", "auroc"] == 1.0 and pb.loc["mean", "n_samples"] == 5
    one = pred[pred["d"] < 1].assign(interacts=1)
    pb1 = per_bin_auroc(one).set_index("bin")
    assert np.isnan(pb1.loc["<0.75", "auroc"]) and pb1.loc["<0.75", "n_pos"] == 3
    assert np.isnan(pooled_auroc(one))


# ----------------------------------------------------------------------- sequence metrics

def _three_sequences():
    """Two positive sequences (interaction at their last sample) and one negative."""
    pred = pd.DataFrame({
        "sequence_id": [0, 0, 0, 0, 1, 1, 1, 2, 2, 2],
        "t": [0., 1., 2., 3., 10., 11., 12., 20., 21., 22.],
        "d": [3., 2., 1., .5, 3.5, 2.5, 1.5, 2., 1.8, 2.5],
        "interacts": [1, 1, 1, 1, 1, 1, 1, 0, 0, 0],
        "proba": [.2, .6, .9, .7, .1, .3, .4, .5, .7, .2]})
    seqs = pd.DataFrame({"sequence_id": [0, 1, 2], "label": [1, 1, 0],
                         "t_interaction": [3.0, 12.0, np.nan]})
    return pred, seqs


def test_three_hand_made_sequences_give_the_hand_computed_metrics():
    pred, seqs = _three_sequences()
    sm = sequence_metrics(pred, seqs, thresholds=[0.25, 0.5, 0.8, 0.95])
    c = sm.curve.set_index("threshold")
    # h = 0.25: seq0 crosses at t=1 (adv 2 s, 2 m), seq1 at t=11 (adv 1 s, 2.5 m), seq2 FP
    r = c.loc[0.25]
    assert (r.tp, r.fp, r.tn, r.fn) == (2, 1, 0, 0)
    assert r.tpr == 1 and r.fpr == 1 and r.precision == pytest.approx(2 / 3)
    assert r.advance_time_s == pytest.approx(1.5) and r.advance_distance_m == pytest.approx(2.25)
    # h = 0.5: p must *exceed* h: seq2 crosses at t=21 (0.7), not at 0.5; seq1 never
    r = c.loc[0.5]
    assert (r.tp, r.fp, r.tn, r.fn) == (1, 1, 0, 1)
    assert r.tpr == 0.5 and r.fpr == 1 and r.precision == 0.5
    assert r.advance_time_s == pytest.approx(2.0) and r.advance_distance_m == pytest.approx(2.0)
    # h = 0.8: seq0 at t=2 (adv 1 s, 1 m) only
    r = c.loc[0.8]
    assert (r.tp, r.fp, r.tn, r.fn) == (1, 0, 1, 1)
    assert r.precision == 1 and r.advance_time_s == pytest.approx(1.0)
    # h = 0.95: nothing crosses
    r = c.loc[0.95]
    assert (r.tp, r.fp) == (0, 0) and np.isnan(r.precision) and np.isnan(r.advance_time_s)
    # sequence AUROC over max scores: positives 0.9, 0.4 vs negative 0.7 -> 1/2
    assert sm.auroc == 0.5
    assert sm.recall1_threshold == 0.25 and sm.recall1["precision"] == pytest.approx(2 / 3)
    # default grid: recall 1 needs h < 0.4 -> 0.395
    sm2 = sequence_metrics(pred, seqs)
    assert sm2.recall1_threshold == pytest.approx(0.395)
    assert sm2.at(0.5)["tp"] == 1


def test_sequence_metrics_brute_force_agreement():
    rng = np.random.default_rng(0)
    data = _data(n_seq=40, seed=3)
    pred = predictions_frame(data, rng.uniform(size=len(data.samples)))
    thr = np.linspace(0, 1, 21)
    sm = sequence_metrics(pred, data.sequences, thr)
    for h, row in zip(thr, sm.curve.itertuples()):
        tp = fp = 0
        adv = []
        for sid, g in pred.groupby("sequence_id"):
            over = np.flatnonzero(g["proba"].to_numpy() > h)
            lab = data.sequences.set_index("sequence_id").loc[sid, "label"]
            if len(over):
                if lab:
                    tp += 1
                    ti = data.sequences.set_index("sequence_id").loc[sid, "t_interaction"]
                    adv.append(ti - g["t"].to_numpy()[over[0]])
                else:
                    fp += 1
        assert (row.tp, row.fp) == (tp, fp)
        if adv:
            assert row.advance_time_s == pytest.approx(np.mean(adv))


# --------------------------------------------------------------------------- bootstrap

def test_weighted_ranker_matches_sklearn():
    rng = np.random.default_rng(0)
    y = rng.integers(0, 2, 500)
    p = np.round(rng.uniform(size=500), 2)           # ties on purpose
    codes = rng.integers(0, 50, 500)
    w = rng.integers(0, 4, 50).astype(float)
    r = _Ranker(y, p, codes, 50)
    assert r.auc(w)[0] == pytest.approx(roc_auc_score(y, p, sample_weight=w[codes]))
    assert r.ap(w)[0] == pytest.approx(average_precision_score(y, p, sample_weight=w[codes]))
    # many replicates at once
    W = rng.integers(0, 3, (5, 50)).astype(float)
    np.testing.assert_allclose(r.auc(W), [roc_auc_score(y, p, sample_weight=x[codes])
                                          for x in W])
    # continuous scores: grouped into quantile levels, AUROC within 1 / levels
    pc = rng.uniform(size=500) + 0.3 * y
    rq = _Ranker(y, pc, codes, 50, levels=64)
    assert abs(rq.auc(w)[0] - roc_auc_score(y, pc, sample_weight=w[codes])) < 1 / 64


def test_bootstrap_ci_brackets_estimate_and_paired_test():
    data = _data(n_seq=90, seed=5)
    a = cross_val_predict_sequences("lc", data, "f5", n_jobs=1, cache=False)
    b = cross_val_predict_sequences("lc", data, "f1", n_jobs=1, cache=False)
    for metric in ("pooled_auroc", "average_precision", "mean_bin_auroc", "sequence_auroc"):
        ci = bootstrap_ci(a, metric, n_boot=100, seed=0)
        assert ci["low"] <= ci["estimate"] <= ci["high"]
        assert ci["n_sequences"] == 90
    assert bootstrap_ci(a, n_boot=50, seed=1) == bootstrap_ci(a, n_boot=50, seed=1)
    same = paired_bootstrap_test(a, a, n_boot=50)
    assert same["difference"] == 0 and same["p_value"] == 1.0
    t = paired_bootstrap_test(a, b, "pooled_auroc", n_boot=200)
    assert t["low"] <= t["difference"] <= t["high"]
    assert t["estimate_a"] == pytest.approx(pooled_auroc(a))


# ------------------------------------------------------------------------- ablation grid

def test_run_feature_ablation_tidy_table(tmp_path):
    data = _data(n_seq=60, seed=6)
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
    data = _data(n_seq=47)
    g = day_groups(data, 10)
    order = data.sequences.sort_values("t_start")["sequence_id"]
    assert np.all(np.diff(g.reindex(order).to_numpy()) >= 0)
    assert g.value_counts().max() - g.value_counts().min() <= 1


def test_ssl_days_one_row_per_run_and_day():
    data = _data(n_seq=60, seed=7)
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


def test_waiter_days_and_transfer():
    waiter = _data(n_seq=45, seed=8)
    info = _data(n_seq=24, seed=9)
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
def test_protocol_runs_on_every_scenario(scenarios, scenario):
    from intent.models import make_model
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


def test_folds_by_person_never_split_a_person():
    seqs = pd.DataFrame({"sequence_id": np.arange(60), "label": np.tile([0, 1, 0], 20),
                         "person": np.repeat([f"p{i}" for i in range(12)], 5)})
    folds = fold_assignment(seqs, 5, seed=3, by="person")
    per_person = pd.Series(folds.to_numpy(), index=seqs.set_index("sequence_id")
                           .loc[folds.index, "person"]).groupby(level=0).nunique()
    assert (per_person == 1).all() and folds.nunique() == 5
    # the paper's folds by sequence do split persons
    by_seq = fold_assignment(seqs, 5, seed=3, by="sequence")
    split = pd.Series(by_seq.to_numpy(), index=seqs.set_index("sequence_id")
                      .loc[by_seq.index, "person"]).groupby(level=0).nunique()
    assert (split > 1).any()
    with pytest.raises(ValueError, match="person"):
        fold_assignment(seqs.drop(columns="person"), 5, by="person")


def test_bootstrap_resamples_persons_when_known():
    rng = np.random.default_rng(0)
    n = 400
    person = np.repeat(np.arange(4), 100)
    y = np.repeat(np.tile([0, 1], 20), 10)
    # each person scores on their own scale (a shared offset): the samples of one person are
    # not independent, and only resampling persons shows how much that moves the AUROC
    offset = np.array([-0.6, -0.2, 0.2, 0.6])[person]
    pred = pd.DataFrame({"sequence_id": np.repeat(np.arange(40), 10), "t": np.tile(
        np.arange(10.0), 40), "d": 1.0, "interacts": y,
        "proba": 0.3 * y + offset * (1 - 0.8 * y) + 0.1 * rng.normal(size=n)})
    by_seq = bootstrap_ci(pred, "pooled_auroc", n_boot=300, seed=0)
    # 40 sequences of 4 persons: resampling persons gives a wider interval
    pred["person"] = person
    by_person = bootstrap_ci(pred, "pooled_auroc", n_boot=300, seed=0)
    assert by_person["unit"] == "person" and by_person["n_units"] == 4
    assert by_seq["unit"] == "sequence" and by_seq["n_units"] == 40
    assert by_person["estimate"] == by_seq["estimate"]
    assert (by_person["high"] - by_person["low"]) > (by_seq["high"] - by_seq["low"])


def test_history_samples_are_out_of_every_sample_metric():
    pred = pd.DataFrame({"sequence_id": [0, 0, 0, 1, 1], "t": [0, 1, 2, 0, 1.0],
                         "d": [3.0, 2.0, 0.5, 3.0, 2.0], "interacts": [0, 1, 1, 0, 0],
                         "scored": [False, True, True, True, True],
                         "proba": [0.99, 0.9, 0.8, 0.1, 0.2]})
    # with the unscored history sample (label 0, score 0.99) the AUROC would be below 1
    assert pooled_auroc(pred) == 1.0
    assert pooled_auroc(pred.assign(scored=True)) < 1.0
    assert per_bin_auroc(pred)["n_samples"].iloc[-1] == 4
    # the sequence-level decision sees the whole sequence: the crossing at t=0 counts
    sm = sequence_metrics(pred, thresholds=[0.95])
    assert sm.curve["tp"].iloc[0] == 1 and sm.curve["advance_time_s"].iloc[0] == 2.0


def test_advance_before_entering_1_m():
    pred = pd.DataFrame({"sequence_id": [0] * 5, "t": [0.0, 1, 2, 3, 4],
                         "d": [3.0, 2.0, 0.9, 0.8, 0.7], "interacts": [1] * 5,
                         "proba": [0.1, 0.7, 0.8, 0.9, 0.95]})
    c = sequence_metrics(pred, thresholds=[0.5, 0.85]).curve.set_index("threshold")
    # first entry within 1 m at t = 2 s; the interaction (last sample) at t = 4 s
    assert c.loc[0.5, "advance_time_s"] == 3.0 and c.loc[0.5, "advance_before_entry_s"] == 1.0
    assert c.loc[0.5, "share_before_entry"] == 1.0
    assert c.loc[0.85, "advance_before_entry_s"] == -1.0 and c.loc[0.85, "share_before_entry"] == 0


def test_training_days_with_one_class_give_the_constant_score():
    """A model cannot be learned from one class: the robot has no model yet (AUROC 0.5)."""
    from intent.evaluate import _fit_predict_task

    X = np.random.default_rng(0).normal(size=(20, 2))
    y = np.r_[np.zeros(10), np.ones(10)].astype(int)
    g = np.arange(20)
    p, info = _fit_predict_task("k", intent.make_model("lc"), X, y, g, np.ones(20),
                                np.arange(10), np.arange(10, 20))
    assert info["one_class"] and np.all(p == 0.5)
