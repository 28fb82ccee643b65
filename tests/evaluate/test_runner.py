"""Tests of intent.evaluate.runner: folds, cross-validated predictions, the fit cache."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression

import intent
from intent.evaluate import (BIN_LABELS, cross_val_predict_sequences, fold_assignment,
                             mean_bin_auroc, per_bin_auroc, pooled_auroc)
from intent.evaluate.runner import fit_predict_task
from intent.models import make_model

from .synthetic import labelled_data


# ----------------------------------------------------------------------------- folds / CV

def test_folds_are_even_disjoint_and_stratified():
    data = labelled_data(n_seq=53)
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
    data = labelled_data()
    pred = cross_val_predict_sequences("lc", data, "f5", n_folds=5, seed=0, n_jobs=1,
                                       cache=False)
    assert len(pred) == len(data.samples) and pred["proba"].notna().all()
    assert (pred.groupby("sequence_id")["fold"].nunique() == 1).all()
    np.testing.assert_array_equal(pred["sequence_id"], data.samples["sequence_id"])


def test_noise_gives_auroc_one_half():
    data = labelled_data(n_seq=300, kind="noise", seed=1)
    pred = cross_val_predict_sequences("lc", data, "f5", n_jobs=1, cache=False)
    assert abs(pooled_auroc(pred) - 0.5) < 0.05


def test_separable_gives_auroc_one():
    data = labelled_data(n_seq=60, kind="separable")
    pred = cross_val_predict_sequences("lc", data, "f3", n_jobs=1, cache=False)
    assert pooled_auroc(pred) == 1.0


def test_distance_only_separates_across_bins_not_within():
    data = labelled_data(n_seq=400, kind="distance", seed=2)
    pred = cross_val_predict_sequences("lc", data, "f1", n_jobs=1, cache=False)
    assert pooled_auroc(pred) > 0.7
    pb = per_bin_auroc(pred)
    assert list(pb["bin"]) == list(BIN_LABELS) + ["mean"]
    assert np.all(np.abs(pb["auroc"].iloc[:-1] - 0.5) < 0.06)
    assert abs(mean_bin_auroc(pred) - 0.5) < 0.03


@pytest.mark.slow
def test_same_seed_identical_numbers_lstm():
    data = labelled_data(n_seq=30)
    kw = dict(n_folds=3, seed=4, n_jobs=1, cache=False)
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
        type(self).fits += 1
        self.m_ = LogisticRegression(C=self.C).fit(X, y)
        self.classes_ = self.m_.classes_
        return self

    def predict_proba(self, X, groups=None):
        return self.m_.predict_proba(X)


def test_fits_are_cached_on_disk(tmp_path):
    data = labelled_data(n_seq=30)
    _CountingLC.fits = 0
    a = cross_val_predict_sequences(_CountingLC(), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 5
    b = cross_val_predict_sequences(_CountingLC(), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 5                       # nothing retrained
    np.testing.assert_array_equal(a["proba"], b["proba"])
    cross_val_predict_sequences(_CountingLC(C=0.1), data, "f3", n_jobs=1, cache=tmp_path)
    assert _CountingLC.fits == 10                      # changed parameters retrain


@pytest.mark.slow
def test_parallel_equals_serial():
    data = labelled_data(n_seq=40)
    a = cross_val_predict_sequences("lc", data, "f4", n_jobs=1, cache=False)
    b = cross_val_predict_sequences("lc", data, "f4", n_jobs=2, cache=False)
    np.testing.assert_allclose(a["proba"], b["proba"])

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

def test_training_days_with_one_class_give_the_constant_score():
    """A model cannot be learned from one class: the robot has no model yet (AUROC 0.5)."""
    X = np.random.default_rng(0).normal(size=(20, 2))
    y = np.r_[np.zeros(10), np.ones(10)].astype(int)
    g = np.arange(20)
    p, info = fit_predict_task("k", intent.make_model("lc"), X, y, g, np.ones(20),
                                np.arange(10), np.arange(10, 20))
    assert info["one_class"] and np.all(p == 0.5)
    # the census counts it, so the report can say which fits scored a constant
    from intent.evaluate import census
    rec = census.fit_census([dict(what="ssl days", model="StaticClassifier", cached=False,
                                  epochs=0, hit_cap=None, fit_seconds=0.0, cpu_seconds=0.0,
                                  steps=0, one_class=c) for c in (True, False, False)])
    assert rec[0]["fits"] == 3 and rec[0]["one_class_constant"] == 1


@pytest.mark.slow
def test_fit_census_counts_fits_cache_hits_and_epochs(tmp_path):
    from intent.evaluate import census as runner
    from intent.models import fit_cache

    runner._FIT_LOG.clear()
    fit_cache.FIT_LOG.clear()      # the fits of earlier tests outside the grid
    data = labelled_data(n_seq=30)
    lstm = make_model("lstm", seed=0, max_epochs=3, patience=1, min_updates=0)
    for _ in range(2):          # cold, then the same fits from the cache
        cross_val_predict_sequences(lstm, data, "f5", n_folds=3, seed=0, n_jobs=1,
                                    cache=tmp_path)
    cross_val_predict_sequences("lc", data, "f5", n_folds=3, seed=0, n_jobs=1, cache=tmp_path)
    rows = {r["model"]: r for r in runner.fit_census()}
    assert rows["LSTMClassifier"]["fits"] == 6 and rows["LSTMClassifier"]["from_cache"] == 3
    assert 1 <= rows["LSTMClassifier"]["epochs_max"] <= 3
    assert rows["LSTMClassifier"]["fit_seconds"] > 0
    assert rows["StaticClassifier"]["fits"] == 3 and rows["StaticClassifier"]["from_cache"] == 0
    assert rows["StaticClassifier"]["epochs_median"] is None
    assert rows["StaticClassifier"]["at_epoch_bound"] == 0
    runner._FIT_LOG.clear()


def _fit_in_process(cache, log):
    from evaluate.synthetic import CountingScore, labelled_data
    from intent.evaluate import fit_predict
    data = labelled_data(n_seq=30)
    pred = fit_predict(CountingScore(log=str(log)), data, data, "f1", cache=cache)
    return float(pred["proba"].iloc[0])


@pytest.mark.slow
def test_no_two_processes_build_the_same_fit_at_once(tmp_path):
    """Notebooks run side by side must not fit the same cache entry twice: the
    second process waits for the first's build lock, then loads the entry."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    log = tmp_path / "fits.log"
    with ProcessPoolExecutor(3, mp_context=multiprocessing.get_context("spawn")) as pool:
        ps = list(pool.map(_fit_in_process, [tmp_path / "cache"] * 3, [log] * 3))
    assert len(log.read_text().splitlines()) == 1       # one fit for three processes
    assert ps[0] == ps[1] == ps[2]
