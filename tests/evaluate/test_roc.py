"""intent.evaluate.roc returns scikit-learn's ROC curve and AUROC bit for bit, and hands to
scikit-learn what its fast path does not cover."""
from __future__ import annotations

import numpy as np
import pytest
from sklearn.metrics import roc_auc_score, roc_curve as sk_roc_curve

from intent.evaluate.roc import _binary, roc_auc, roc_curve


def _cases():
    rng = np.random.default_rng(7)
    for n in (2, 3, 5, 17, 200, 5000):
        y = rng.integers(0, 2, n)
        y[0], y[-1] = 0, 1                                   # both classes
        yield "continuous", y, rng.random(n)
        yield "heavy ties", y, np.round(rng.random(n), 1)     # few distinct scores
        yield "all tied", y, np.full(n, 0.5)
        yield "float32", y, rng.random(n).astype(np.float32)
        yield "boolean target", y.astype(bool), rng.random(n)
        yield "labels 1 and 3", np.where(y == 1, 3, 1), rng.random(n)
        yield "labels -1 and 1 as floats", np.where(y == 1, 1.0, -1.0), rng.normal(size=n)
        yield "integer scores", y, rng.integers(0, 4, n)
        yield "imbalanced", (rng.random(n) < 0.03) | (np.arange(n) == 0), rng.random(n) ** 3


@pytest.mark.parametrize("kind,y,s", list(_cases()),
                         ids=[f"{k}-{len(y)}" for k, y, s in _cases()])
def test_same_bits_as_scikit_learn(kind, y, s):
    a = roc_auc(y, s)
    b = float(roc_auc_score(y, s))
    assert a.hex() == b.hex(), (kind, a, b)
    if kind == "labels 1 and 3":                     # roc_curve wants {0, 1} or {-1, 1}
        for f in (roc_curve, sk_roc_curve):
            with pytest.raises(ValueError, match="pos_label"):
                f(y, s)
        return
    mine, theirs = roc_curve(y, s), sk_roc_curve(y, s)
    for m, t in zip(mine, theirs):
        assert m.dtype == t.dtype and m.tobytes() == t.tobytes(), kind


def test_a_perfect_and_a_reversed_ranking():
    y = np.array([0, 0, 1, 1])
    assert roc_auc(y, [0.1, 0.2, 0.8, 0.9]) == 1.0
    assert roc_auc(y, [0.9, 0.8, 0.2, 0.1]) == 0.0
    assert roc_auc(y, [0.1, 0.8, 0.2, 0.9]) == 0.75     # one of the four pairs misordered


@pytest.mark.parametrize("y,s,w", [
    ([0, 1, 1], [0.1, 0.4, 0.3], [1.0, 2.0, 0.5]),      # weights: scikit-learn's path
    ([0, 1, 2], [0.1, 0.4, 0.3], None),                 # three classes
    (["a", "b", "a"], [0.1, 0.4, 0.3], None),           # text labels
    ([0, 1, 1], [0.1, np.nan, 0.3], None),              # a score that is not finite
])
def test_what_the_fast_path_leaves_to_scikit_learn(y, s, w):
    assert _binary(y, s, w) is None


def test_scikit_learns_errors_are_kept():
    with pytest.raises(ValueError, match="NaN"):
        roc_auc([0, 1, 1], [0.1, np.nan, 0.3])
    with pytest.raises(ValueError):
        roc_auc([0, 1, 2], [0.1, 0.4, 0.3])
    w = [1.0, 2.0, 0.5]
    assert roc_auc([0, 1, 1], [0.1, 0.4, 0.3], w) == roc_auc_score([0, 1, 1], [0.1, 0.4, 0.3],
                                                                    sample_weight=w)
