"""Tests of intent.models: factory, sklearn conventions, LSTM causality, engagement score, cached fits."""
from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from sklearn.base import clone

from intent.models import (MODEL_NAMES, EngagementScore, LSTMClassifier, engagement_score,
                           make_model, n_parameters, sequence_slices)
from intent.dataset import label_simulation


def _sequences(n_seq=40, k=3, seed=0, min_len=5, max_len=30):
    """Random sequences: label 1 sequences drift upwards in feature 0 (learnable in time)."""
    rng = np.random.default_rng(seed)
    lens = rng.integers(min_len, max_len, n_seq)
    lab = np.arange(n_seq) % 2
    X, y, g = [], [], []
    for i, (n, c) in enumerate(zip(lens, lab)):
        drift = (0.15 if c else -0.15) * np.arange(n)
        xi = rng.normal(size=(n, k))
        xi[:, 0] += drift
        X.append(xi)
        y.append(np.full(n, c))
        g.append(np.full(n, i))
    return np.vstack(X), np.concatenate(y), np.concatenate(g)


TINY = dict(max_epochs=3, min_updates=0, batch_size=8)


def test_unknown_name_lists_valid_names():
    with pytest.raises(ValueError) as e:
        make_model("svm")
    for name in MODEL_NAMES:
        assert name in str(e.value)


@pytest.mark.parametrize("name", ["lc", "rf", "mlp", pytest.param("lstm", marks=pytest.mark.slow),
                                  "hgb", "engagement"])
def test_every_model_follows_the_contract(name):
    X, y, g = _sequences(k=6)
    params = TINY if name == "lstm" else ({"n_estimators": 10} if name == "rf" else {})
    m = make_model(name, seed=0, **params)
    assert isinstance(m.is_sequence_model, bool)
    assert m.is_sequence_model == (name == "lstm")
    assert isinstance(m.get_params(), dict)
    clone(m)
    assert m.fit(X, y, groups=g) is m
    p = m.predict_proba(X, groups=g)
    assert p.shape == (len(X), 2)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert np.all((p >= 0) & (p <= 1))
    assert list(m.classes_) == [0, 1]


def test_params_override_defaults_and_seed_is_used():
    m = make_model("mlp", seed=3, max_iter=7)
    est = m.get_params()["estimator"]
    assert est.max_iter == 7 and est.random_state == 3
    assert est.hidden_layer_sizes == (30, 30) and est.activation == "logistic"
    assert make_model("lstm", seed=5, lr=0.1).get_params()["lr"] == 0.1


@pytest.mark.slow
def test_scaling_is_fitted_inside_the_estimator():
    X, y, g = _sequences(k=2)
    X = X * 1000 + 5000
    lc = make_model("lc").fit(X, y)
    sc = lc.pipeline_.named_steps["scaler"]
    np.testing.assert_allclose(sc.mean_, X.mean(axis=0))
    lstm = make_model("lstm", **TINY).fit(X, y, groups=g)
    np.testing.assert_allclose(lstm.scaler_.mean_, X.mean(axis=0))


def test_lstm_architecture_matches_the_paper_and_contract():
    X, y, g = _sequences(k=6)
    m = make_model("lstm", **TINY).fit(X, y, groups=g)
    import torch
    assert isinstance(m.module_.lstm, torch.nn.LSTM)
    assert m.module_.lstm.hidden_size == 10 and m.module_.lstm.num_layers == 2
    assert m.module_.lstm.batch_first and m.module_.lstm.input_size == 6
    assert isinstance(m.module_.head, torch.nn.Linear)
    assert (m.module_.head.in_features, m.module_.head.out_features) == (10, 1)
    assert 1300 <= n_parameters(m.module_) <= 1800       # paper: "approximately 1500"


def test_lstm_needs_groups():
    X, y, g = _sequences()
    with pytest.raises(ValueError, match="groups"):
        make_model("lstm", **TINY).fit(X, y)


def test_lstm_is_causal_and_equals_running_the_module_from_zero_state():
    import torch
    X, y, g = _sequences(k=3, seed=1)
    m = make_model("lstm", **TINY).fit(X, y, groups=g)
    p = m.predict_proba(X, groups=g)[:, 1]
    sl = sequence_slices(g)
    s = sl[3]
    xs = X[s]
    # prefix probabilities do not depend on what comes after
    for cut in (1, 4, len(xs) // 2):
        pp = m.predict_proba(xs[:cut], groups=np.zeros(cut))[:, 1]
        np.testing.assert_allclose(pp, p[s][:cut], atol=1e-6)
    # changing the future leaves the past unchanged
    xf = xs.copy()
    xf[len(xs) // 2:] += 100.0
    pf = m.predict_proba(xf, groups=np.zeros(len(xs)))[:, 1]
    np.testing.assert_allclose(pf[: len(xs) // 2], p[s][: len(xs) // 2], atol=1e-6)
    # contract: sigmoid(head(lstm(scaled x[:i+1]))[-1]) from a zero state
    with torch.no_grad():
        z = torch.from_numpy(m.scaler_.transform(xs).astype(np.float32))[None]
        out, _ = m.module_.lstm(z)
        manual = torch.sigmoid(m.module_.head(out)).numpy().ravel()
    np.testing.assert_allclose(manual, p[s], atol=1e-6)


@pytest.mark.slow
def test_lstm_learns_a_temporal_pattern():
    from sklearn.metrics import roc_auc_score
    X, y, g = _sequences(n_seq=80, k=2, seed=2, min_len=15)
    Xt, yt, gt = _sequences(n_seq=40, k=2, seed=3, min_len=15)
    m = make_model("lstm", max_epochs=15, batch_size=8, seed=0).fit(X, y, groups=g)
    assert m.best_epoch_ >= 1 and len(m.history_) >= 1
    assert roc_auc_score(yt, m.predict_proba(Xt, groups=gt)[:, 1]) > 0.8


def test_lstm_same_seed_same_numbers_and_pickle_roundtrip():
    X, y, g = _sequences(seed=4)
    a = make_model("lstm", seed=7, **TINY).fit(X, y, groups=g).predict_proba(X, groups=g)
    m = make_model("lstm", seed=7, **TINY).fit(X, y, groups=g)
    b = m.predict_proba(X, groups=g)
    np.testing.assert_array_equal(a, b)
    m2 = pickle.loads(pickle.dumps(m))
    np.testing.assert_allclose(m2.predict_proba(X, groups=g), b, atol=1e-7)
    c = make_model("lstm", seed=8, **TINY).fit(X, y, groups=g).predict_proba(X, groups=g)
    assert not np.allclose(a, c)


def test_sequence_slices_rejects_interleaved_rows():
    assert sequence_slices([1, 1, 2, 2, 2, 0]) == [slice(0, 2), slice(2, 5), slice(5, 6)]
    with pytest.raises(ValueError, match="contiguous"):
        sequence_slices([1, 2, 1])


def test_engagement_score_known_values():
    ln = math.log(3.0) / math.log(5.0)          # d = 2 m, d_max = 4 m
    # in front of the robot, looking straight at it: mutual gaze 1
    assert engagement_score([2.0], [0.0], [math.pi])[0] == pytest.approx(ln)
    # looking away
    assert engagement_score([2.0], [0.0], [0.0])[0] == 0.0
    # beyond d_max, and behind the robot
    assert engagement_score([4.5], [0.0], [math.pi])[0] == 0.0
    assert engagement_score([-2.0], [0.0], [0.0])[0] == 0.0
    # at the robot: log term 1
    assert engagement_score([1e-9], [0.0], [math.pi])[0] == pytest.approx(1.0)
    # off-axis person looking at the robot: robot's gaze term 1 - |y| / (tan(60 deg) x)
    x, y = 2.0, 1.0
    s = engagement_score([x], [y], [math.atan2(-y, -x)])[0]
    ld = math.log(4 + 1 - math.hypot(x, y)) / math.log(5)
    assert s == pytest.approx((1 - abs(y) / (math.tan(math.radians(60)) * x)) * ld)


def test_engagement_model_reads_f5_columns_and_needs_no_training():
    x, y, th_h = np.array([2.0, 2.0]), np.array([0.0, 0.0]), np.array([math.pi, 0.0])
    th_t = np.zeros(2)
    X = np.column_stack([x, y, np.sin(th_t), np.cos(th_t), np.sin(th_h), np.cos(th_h)])
    m = EngagementScore().fit(X, np.array([1, 0]))
    p = m.predict_proba(X)[:, 1]
    np.testing.assert_allclose(p, engagement_score(x, y, th_h))
    assert p[0] > p[1]
    with pytest.raises(ValueError, match="f5"):
        EngagementScore().fit(X[:, :4])


def test_single_class_training_data_is_a_clear_error():
    X, _, g = _sequences()
    with pytest.raises(ValueError, match="both classes"):
        make_model("lc").fit(X, np.zeros(len(X)))
    with pytest.raises(ValueError, match="both classes"):
        LSTMClassifier(**TINY).fit(X, np.zeros(len(X)), groups=g)


# ------------------------------------------------------------------ sample weights (history)
def _with_history(seed=0, n_seq=30, hist=20, win=10):
    """Sequences of ``hist`` history steps then ``win`` weighted steps; labels of the history
    steps are random (they must not matter), weights 0 there and 1 in the window."""
    X, y, g = _sequences(n_seq=n_seq, k=3, seed=seed, min_len=hist + win, max_len=hist + win + 1)
    w = np.zeros(len(X))
    for s in sequence_slices(g):
        w[s.stop - win:s.stop] = 1.0
    return X, y, g, w


def test_lstm_weight0_rows_are_history_fed_but_out_of_the_loss():
    X, y, g, w = _with_history()
    base = make_model("lstm", seed=0, **TINY).fit(X, y, groups=g, sample_weight=w)
    # the labels of weight-0 rows do not matter: flipping them gives the same model
    y2 = np.where(w == 0, 1 - y, y)
    same = make_model("lstm", seed=0, **TINY).fit(X, y2, groups=g, sample_weight=w)
    np.testing.assert_array_equal(base.predict_proba(X, groups=g), same.predict_proba(X, groups=g))
    assert [h["val_loss"] for h in base.history_] == [h["val_loss"] for h in same.history_]
    assert base.n_train_samples_ == int(w[np.isin(g, np.unique(g))].sum()) - 10 * base.n_val_sequences_
    assert base.n_input_steps_ == 3 * base.n_train_samples_     # 20 history + 10 loss steps
    # ... but their features are fed through the network: changing them changes the fit
    X3 = X.copy()
    X3[w == 0, 0] += 3.0
    other = make_model("lstm", seed=0, **TINY).fit(X3, y, groups=g, sample_weight=w)
    assert not np.allclose(base.predict_proba(X, groups=g), other.predict_proba(X, groups=g))
    # all-ones weights are today's unweighted fit, bit for bit
    a = make_model("lstm", seed=0, **TINY).fit(X, y, groups=g)
    b = make_model("lstm", seed=0, **TINY).fit(X, y, groups=g, sample_weight=np.ones(len(X)))
    np.testing.assert_array_equal(a.predict_proba(X, groups=g), b.predict_proba(X, groups=g))


def test_bad_sample_weights_are_clear_errors():
    X, y, g, w = _with_history()
    with pytest.raises(ValueError, match="sample_weight has"):
        make_model("lstm", **TINY).fit(X, y, groups=g, sample_weight=w[:-1])
    w[5] = -1.0
    with pytest.raises(ValueError, match="row 5"):
        make_model("lstm", **TINY).fit(X, y, groups=g, sample_weight=w)
    with pytest.raises(ValueError, match="every sample_weight is 0"):
        make_model("lc").fit(X, y, sample_weight=np.zeros(len(X)))


def test_loss_window_keeps_the_weighted_steps_and_history_before_them():
    from intent.models import loss_window
    # no weights: the first max_steps steps (the old truncation); short sequences whole
    assert loss_window(None, 500, 200) == slice(0, 200)
    assert loss_window(None, 150, 200) == slice(0, 150)
    assert loss_window(None, 500, None) == slice(0, 500)
    # a long positive sequence whose loss covers its last 100 steps (10 s at 10 Hz): those
    # 100 steps and the 100 steps of history just before them
    w = np.r_[np.zeros(600), np.ones(100)]
    assert loss_window(w, 700, 200) == slice(500, 700)
    # steps after the last weighted one are dropped (they change nothing before them)
    w = np.r_[np.zeros(50), np.ones(30), np.zeros(40)]
    assert loss_window(w, 120, 200) == slice(0, 80)
    # a weighted span longer than the cap: its first max_steps steps, no history
    w = np.r_[np.zeros(100), np.ones(300)]
    assert loss_window(w, 400, 200) == slice(100, 300)
    assert loss_window(np.zeros(10), 10, 200) == slice(0, 0)


def test_static_models_drop_weight0_rows_before_the_subsample():
    X, y, g, w = _with_history()
    m = make_model("lc", seed=0).fit(X, y, sample_weight=w)
    ref = make_model("lc", seed=0).fit(X[w > 0], y[w > 0])
    np.testing.assert_array_equal(m.predict_proba(X), ref.predict_proba(X))
    assert m.n_dropped_weight0_ == int((w == 0).sum()) and m.n_train_rows_ == int(w.sum())
    # the subsample is drawn from the weighted rows only
    rf = make_model("rf", seed=0, n_estimators=5, max_train_samples=100).fit(X, y, sample_weight=w)
    rf_ref = make_model("rf", seed=0, n_estimators=5, max_train_samples=100).fit(X[w > 0], y[w > 0])
    np.testing.assert_array_equal(rf.predict_proba(X), rf_ref.predict_proba(X))
    # engagement accepts and ignores weights
    X6 = np.column_stack([X, X])
    e = EngagementScore().fit(X6, y, sample_weight=w)
    np.testing.assert_array_equal(e.predict_proba(X6), EngagementScore().fit(X6, y).predict_proba(X6))


# ------------------------------------------------------------- converged training, records
def test_lstm_stops_on_its_validation_loss_and_records_it():
    from intent.models import fit_history
    X, y, g = _sequences(n_seq=60, k=2, seed=2, min_len=15)
    m = make_model("lstm", seed=0, batch_size=8, patience=2, min_updates=0).fit(X, y, groups=g)
    rec = fit_history(m)
    assert rec["hit_cap"] is False and rec["epoch_limit"] == 100
    assert rec["stopped_epoch"] == rec["epochs"] == len(rec["history"]) < 100
    # stopped = best epoch + patience: no improvement in the last 2 epochs
    assert rec["stopped_epoch"] == rec["best_epoch"] + 2
    vl = [h["val_loss"] for h in rec["history"]]
    assert min(vl) == vl[rec["best_epoch"] - 1]
    assert set(rec["history"][0]) == {"epoch", "train_loss", "val_loss"}
    # a bound below the stopping epoch is reached and recorded as such
    capped = fit_history(make_model("lstm", seed=0, batch_size=8, max_epochs=2,
                                    patience=5, min_updates=0).fit(X, y, groups=g))
    assert capped["hit_cap"] is True and capped["epochs"] == capped["epoch_limit"] == 2
    # models without epochs
    assert fit_history(make_model("lc").fit(X, y))["hit_cap"] is None


def test_mlp_stops_on_its_validation_log_loss():
    from sklearn.metrics import log_loss
    from intent.models import ValLossMLP, fit_history
    X, y, g = _sequences(n_seq=80, k=3, seed=5)
    m = make_model("mlp", seed=0).fit(X, y)
    rec = fit_history(m)
    clf = m.pipeline_.named_steps["clf"]
    assert isinstance(clf, ValLossMLP) and clf.early_stopping
    assert rec["hit_cap"] is False and rec["epoch_limit"] == 300
    assert rec["stopped_epoch"] == rec["best_epoch"] + 5
    # the kept weights are those of the best epoch: their validation log-loss is the minimum
    rng = np.random.default_rng(0)
    perm = rng.permutation(len(X))
    va = perm[:int(round(0.1 * len(X)))]
    Xs = m.pipeline_.named_steps["scaler"].transform(X)
    best = min(h["val_loss"] for h in rec["history"])
    assert log_loss(y[va], clf.predict_proba(Xs[va])) == pytest.approx(best, rel=1e-9)
    capped = fit_history(make_model("mlp", seed=0, max_iter=2).fit(X, y))
    assert capped["hit_cap"] is True and capped["epochs"] == 2
    # clone keeps the class and its parameters
    assert type(clone(clf)) is ValLossMLP


@pytest.mark.slow
def test_fit_records_reach_the_predictions_frame():
    from intent.evaluate import cross_val_predict_sequences
    from intent.simulate import simulate
    data = label_simulation(simulate("coffee", seed=0, n_sequences=40))
    p = cross_val_predict_sequences(make_model("lstm", seed=0, hidden_size=4, max_epochs=3,
                                               patience=1, min_updates=0), data, "f5", n_folds=2, cache=False)
    for info in p.attrs["infos"]:
        assert 1 <= info["stopped_epoch"] <= 3 and info["epoch_limit"] == 3
        if info["hit_cap"]:          # ran to the bound
            assert info["stopped_epoch"] == info["epoch_limit"]
        else:                        # early-stopped: the last epoch (patience 1) did not improve
            assert info["best_epoch"] == info["stopped_epoch"] - 1
        assert [h["epoch"] for h in info["history"]] == list(range(1, info["epochs"] + 1))
        assert all(np.isfinite(h["val_loss"]) for h in info["history"])


def test_fit_cached_loads_the_same_model_the_second_time(tmp_path):
    from intent.models import fit_cached
    X, y, g = _sequences(seed=6)
    est = make_model("lstm", seed=0, **TINY)
    a = fit_cached(est, X, y, groups=g, cache=tmp_path)
    b = fit_cached(est, X, y, groups=g, cache=tmp_path)
    assert b.fit_seconds_ == a.fit_seconds_            # loaded, not fitted again
    np.testing.assert_allclose(a.predict_proba(X, groups=g), b.predict_proba(X, groups=g),
                               atol=1e-7)
    c = fit_cached(make_model("lstm", seed=1, **TINY), X, y, groups=g, cache=tmp_path)
    assert c.fit_seconds_ != a.fit_seconds_            # other parameters: a new fit
    assert not hasattr(est, "module_")                 # the given estimator stays unfitted


def test_every_fit_outside_the_grid_is_counted(tmp_path):
    """Fits through fit_on / fit_cached (the deployment models, the online retraining) are
    in the census: each call is a record, from the cache or run,
    with the step named by census_step and the fit's own seconds when read back."""
    from intent.models import fit_cache
    X, y, g = _sequences(seed=6)
    n0 = len(fit_cache.FIT_LOG)
    with fit_cache.census_step("SSL online retrain"):
        a = fit_cache.fit_cached(make_model("lstm", seed=0, **TINY), X, y, groups=g, cache=tmp_path)
        fit_cache.fit_cached(make_model("lstm", seed=0, **TINY), X, y, groups=g, cache=tmp_path)
    fit_cache.fit_in_place(make_model("lc"), X, y, groups=g)
    new = fit_cache.fit_records()[n0:]
    assert [(r["what"], r["model"], r["cached"]) for r in new] == [
        ("SSL online retrain", "LSTMClassifier", False), ("SSL online retrain", "LSTMClassifier", True),
        ("model fits", "StaticClassifier", False)]
    assert new[0]["fit_seconds"] == new[1]["fit_seconds"] > 0   # the fit's time, read back
    assert new[0]["epochs"] == len(a.history_) > 0 and new[2]["epochs"] == 0
    assert all(r["cpu_seconds"] > 0 for r in (new[0], new[2]))


def test_small_training_sets_stretch_the_schedule():
    X, y, g = _sequences(n_seq=60, k=2, seed=2, min_len=15)
    # 51 training sequences in batches of 8: 7 batches per epoch, below min_updates=21
    m = make_model("lstm", seed=0, batch_size=8, max_epochs=4, patience=1,
                   min_updates=21).fit(X, y, groups=g)
    assert m.schedule_stretch_ == pytest.approx(3.0)
    assert m.epoch_limit_ == 12
    lrs = [h["lr"] for h in m.history_]
    assert lrs[1] / lrs[0] == pytest.approx(0.8 ** (1 / 3), rel=1e-6)
    if not m.hit_cap_:       # patience 1 x 3: three epochs without a gain
        assert m.stopped_epoch_ == m.best_epoch_ + 3
    big = make_model("lstm", seed=0, batch_size=8, max_epochs=4, min_updates=5).fit(X, y, groups=g)
    assert big.schedule_stretch_ == 1.0 and big.epoch_limit_ == 4


def test_gradient_boosting_learns_a_rule_a_linear_model_cannot_and_drops_history_rows():
    """hgb (trees, no scaling) ranks a ring-shaped class (|x0| < 1 positive) that no linear
    score can; weight-0 rows are out of its fit as for the other per-sample models."""
    rng = np.random.default_rng(0)
    X = rng.normal(size=(4000, 3))
    y = (np.abs(X[:, 0]) < 0.7).astype(int)
    from sklearn.metrics import roc_auc_score
    hgb = make_model("hgb", seed=0).fit(X, y)
    lc = make_model("lc", seed=0).fit(X, y)
    assert roc_auc_score(y, hgb.predict_proba(X)[:, 1]) > 0.95
    assert roc_auc_score(y, lc.predict_proba(X)[:, 1]) < 0.6
    assert "scaler" not in hgb.pipeline_.named_steps
    w = (np.arange(len(X)) % 4 != 0).astype(float)
    m = make_model("hgb", seed=0).fit(X, y, sample_weight=w)
    ref = make_model("hgb", seed=0).fit(X[w > 0], y[w > 0])
    np.testing.assert_array_equal(m.predict_proba(X), ref.predict_proba(X))
    assert m.n_dropped_weight0_ == 1000
    # seeded: the same seed, the same numbers
    np.testing.assert_array_equal(make_model("hgb", seed=0).fit(X, y).predict_proba(X),
                                  hgb.predict_proba(X))
