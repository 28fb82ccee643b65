"""The one fit recipe of intent.models.train: training arrays, fit_on, the source hash."""
from __future__ import annotations

import numpy as np
import pytest

from intent.dataset import label_simulation
from intent.features import feature_matrix
from intent.models import fit_on, make_model, training_arrays
from intent.simulate import simulate


@pytest.fixture(scope="module")
def coffee():
    return label_simulation(simulate("coffee", seed=0, n_sequences=30))


@pytest.mark.slow
def test_training_arrays_are_the_samples_columns(coffee):
    X, y, g, w = training_arrays(coffee, "f3")
    s = coffee.samples
    np.testing.assert_array_equal(X, feature_matrix(s, "f3"))
    np.testing.assert_array_equal(y, s["interacts"].to_numpy())
    np.testing.assert_array_equal(g, s["sequence_id"].to_numpy())
    assert w.dtype == np.float64 and set(np.unique(w)) <= {0.0, 1.0}
    assert w.sum() == s["scored"].sum() and len(X) == len(s)


def test_training_arrays_without_scored_column_weigh_every_sample(coffee):
    class Data:
        samples = coffee.samples.drop(columns="scored")
    assert training_arrays(Data, "f1")[3] is None


def test_fit_on_fits_in_place_like_the_explicit_fit(coffee):
    est = make_model("lc", seed=0)
    assert fit_on(est, coffee, "f3") is est
    X, y, g, w = training_arrays(coffee, "f3")
    ref = make_model("lc", seed=0).fit(X, y, groups=g, sample_weight=w)
    np.testing.assert_array_equal(est.predict_proba(X), ref.predict_proba(X))
    # history samples (scored False) are out of the fit: lc drops them, and says how many
    assert est.n_dropped_weight0_ == int((w == 0).sum()) > 0


def test_fit_on_with_cache_returns_a_fitted_clone(coffee, tmp_path):
    est = make_model("lc", seed=0)
    a = fit_on(est, coffee, "f1", cache=tmp_path)
    assert a is not est and not hasattr(est, "pipeline_")
    assert any((tmp_path / "fits").rglob("*.pkl"))
    b = fit_on(est, coffee, "f1", cache=tmp_path)
    X = training_arrays(coffee, "f1")[0]
    np.testing.assert_array_equal(a.predict_proba(X), b.predict_proba(X))


def test_fit_on_refuses_missing_features(coffee):
    class Data:
        samples = coffee.samples.drop(columns="head_yaw")
    with pytest.raises(ValueError, match="head_yaw"):
        fit_on(make_model("lc"), Data, "f5")
