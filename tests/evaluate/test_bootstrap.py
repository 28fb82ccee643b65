"""Tests of intent.evaluate.bootstrap: weighted ranks, intervals, paired tests."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import average_precision_score, roc_auc_score

from intent.evaluate import (bootstrap_ci, cross_val_predict_sequences, paired_bootstrap_test,
                             pooled_auroc)
from intent.evaluate.bootstrap import Ranker

from .synthetic import labelled_data


# --------------------------------------------------------------------------- bootstrap

def test_weighted_ranker_matches_sklearn():
    rng = np.random.default_rng(0)
    y = rng.integers(0, 2, 500)
    p = np.round(rng.uniform(size=500), 2)           # ties on purpose
    codes = rng.integers(0, 50, 500)
    w = rng.integers(0, 4, 50).astype(float)
    r = Ranker(y, p, codes, 50)
    assert r.auc(w)[0] == pytest.approx(roc_auc_score(y, p, sample_weight=w[codes]))
    assert r.ap(w)[0] == pytest.approx(average_precision_score(y, p, sample_weight=w[codes]))
    # many replicates at once
    W = rng.integers(0, 3, (5, 50)).astype(float)
    np.testing.assert_allclose(r.auc(W), [roc_auc_score(y, p, sample_weight=x[codes])
                                          for x in W])
    # continuous scores: grouped into quantile levels, AUROC within 1 / levels
    pc = rng.uniform(size=500) + 0.3 * y
    rq = Ranker(y, pc, codes, 50, levels=64)
    assert abs(rq.auc(w)[0] - roc_auc_score(y, pc, sample_weight=w[codes])) < 1 / 64


def test_bootstrap_ci_brackets_estimate_and_paired_test():
    data = labelled_data(n_seq=90, seed=5)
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
    # equivalence (two one-sided tests): a model against itself is equivalent within any
    # margin; against another whose AUROC differs by more than the margin it is not
    eq = paired_bootstrap_test(a, a, "pooled_auroc", n_boot=50, equivalence_margin=0.02)
    assert eq["equivalence"]["equivalent"] and eq["equivalence"]["p"] == 0.0
    far = paired_bootstrap_test(a, b, "pooled_auroc", n_boot=200,
                                equivalence_margin=abs(t["difference"]) / 4)
    e = far["equivalence"]
    assert not e["equivalent"] and e["level"] == pytest.approx(0.90)
    assert e["low"] >= t["low"] and e["high"] <= t["high"]      # the 90% interval is inside
    with pytest.raises(ValueError, match="equivalence_margin"):
        paired_bootstrap_test(a, a, n_boot=10, equivalence_margin=0)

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


@pytest.mark.slow
def test_sorted_quantile_is_numpys_quantile_bit_for_bit():
    """The Ranker's levels: numpy's linear quantile on the sorted scores, the same floats
    (uniform, heavy-tailed, tied and large-valued scores; the grid of 4,095 levels and
    random quantiles, 0 and 1 included)."""
    from intent.evaluate.bootstrap import sorted_quantile

    rng = np.random.default_rng(3)
    grid = np.linspace(0, 1, 4097)[1:-1]
    for i in range(200):
        n = int(rng.integers(2, 30_000))
        p = [rng.random(n), rng.normal(size=n) * 1e3, np.round(rng.random(n), 3),
             rng.random(n) ** 8][i % 4]
        for q in (grid, np.r_[0.0, rng.random(9), 1.0]):
            assert np.array_equal(np.quantile(p, q), sorted_quantile(np.sort(p), q))
    # a quantile is a value of the array or between its neighbours, never outside
    s = np.sort(rng.random(101))
    assert sorted_quantile(s, [0.0, 1.0]).tolist() == [s[0], s[-1]]
    assert sorted_quantile(s, [0.5]).tolist() == [s[50]]
