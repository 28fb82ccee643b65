"""The paper's four classifiers and a training-free engagement baseline (paper, sec. 3.3).

All models follow the scikit-learn estimator conventions and one call signature::

    model = make_model("lstm", seed=0)
    model.fit(X, y, groups=sequence_id)          # X: (n_samples, k) features, y: 0/1
    p = model.predict_proba(X, groups=sequence_id)[:, 1]

``groups`` (the sequence id of every row; rows of one sequence contiguous and time ordered) is
required by the sequence model (``lstm``) and ignored by the static ones. Feature scaling is
fitted on the training rows only, inside the estimator.

* ``lc``  -- logistic regression (standardised inputs).
* ``rf``  -- random forest.
* ``mlp`` -- multi-layer perceptron, 2 hidden layers of 30 logistic (sigmoid) units.
* ``lstm`` -- :class:`LSTMClassifier`, PyTorch: 2 stacked LSTM layers with a 10-d hidden
  state, a linear read-out and a sigmoid at every time step (causal: the probability at a
  sample depends on that sample and the earlier ones of its sequence only).
* ``hgb`` -- gradient-boosted trees (scikit-learn's ``HistGradientBoostingClassifier``), for
  the look-ahead cues (:func:`intent.features.cue_columns`).
* ``engagement`` -- :class:`EngagementScore`, the Webb-Lemaignan "visual social engagement"
  score as computed by ROS4HRI ``hri_engagement``; it needs no training.
* ``random`` -- :class:`RandomScore`, seeded uniform scores (a control).

Modules: ``static`` (lc, rf, mlp, random), ``lstm``, ``engagement``, ``inputs`` (the input
checks), ``train`` (the one fit recipe), ``fit_cache`` (cached fits), ``bundle`` (model files: the layout, writing),
``model_file`` (reading and checking them),
``operating`` (threshold and calibration chosen at training time).
"""
from __future__ import annotations

from typing import Any

from .engagement import EngagementScore, engagement_score
from .inputs import sequence_slices
from .lstm import LSTMClassifier, loss_window, n_parameters
from .static import (RandomScore, StaticClassifier, ValLossMLP, make_hgb, make_lc, make_mlp,
                     make_rf)
from .train import fit_cached, fit_history, fit_on, training_arrays

__all__ = [
    "MODEL_NAMES", "make_model", "StaticClassifier", "LSTMClassifier", "EngagementScore",
    "RandomScore", "engagement_score", "sequence_slices", "n_parameters", "loss_window",
    "fit_history", "ValLossMLP", "fit_cached", "fit_on", "training_arrays",
]

#: Valid names for :func:`make_model`.
MODEL_NAMES = ("lc", "rf", "mlp", "lstm", "hgb", "engagement", "random")


def make_model(name: str, *, seed: int = 0, **params: Any):
    """A fresh, unfitted model by name.

    Parameters
    ----------
    name : one of ``lc, rf, mlp, lstm, hgb, engagement``, or ``random`` (the control of
        :class:`RandomScore`).
    seed : random seed (ignored by ``engagement``).
    **params : hyper-parameters passed to the underlying estimator (sklearn's
        ``LogisticRegression``/``RandomForestClassifier``/``MLPClassifier``, or
        :class:`LSTMClassifier`/:class:`EngagementScore`), overriding the defaults here.
    """
    key = str(name).lower()
    if key == "lc":
        return make_lc(seed, **params)
    if key == "rf":
        return make_rf(seed, **params)
    if key == "mlp":
        return make_mlp(seed, **params)
    if key == "lstm":
        return LSTMClassifier(seed=seed, **params)
    if key == "hgb":
        return make_hgb(seed, **params)
    if key == "engagement":
        return EngagementScore(**params)
    if key == "random":
        return RandomScore(seed=seed, **params)
    raise ValueError(f"unknown model {name!r}; valid names: {', '.join(MODEL_NAMES)}")
