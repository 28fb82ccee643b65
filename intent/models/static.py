"""The per-sample classifiers of the paper (sec. 3.3) and the random control.

* ``lc``  -- logistic regression (standardised inputs).
* ``rf``  -- random forest.
* ``mlp`` -- multi-layer perceptron, 2 hidden layers of 30 logistic (sigmoid) units, early
  stopped on the validation loss (:class:`ValLossMLP`).
* ``hgb`` -- gradient-boosted trees (scikit-learn's ``HistGradientBoostingClassifier``), a
  per-sample learner for the look-ahead cues.
* ``random`` -- :class:`RandomScore`, seeded uniform scores that see nothing (a control).

Each is a :class:`StaticClassifier` (a ``StandardScaler`` and a scikit-learn estimator); they
accept and ignore ``groups`` so that they are called like the sequence model.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.ensemble import HistGradientBoostingClassifier, RandomForestClassifier
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import log_loss
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

from .inputs import binary_classes, check_weights, check_Xy

__all__ = ["StaticClassifier", "ValLossMLP", "RandomScore", "STATIC_MAX_TRAIN_SAMPLES",
           "make_lc", "make_rf", "make_mlp", "make_hgb"]


class StaticClassifier(ClassifierMixin, BaseEstimator):
    """A per-sample scikit-learn classifier behind a ``StandardScaler``.

    Parameters
    ----------
    estimator : an unfitted scikit-learn classifier; cloned at fit.
    scale : standardise the features (fitted on the training rows) before the estimator.
    max_train_samples : fit on at most this many training rows, drawn at random (seeded by
        ``seed``) without replacement; None uses all rows. Prediction always covers all rows.
    seed : seed of that subsample.

    ``fit``/``predict_proba`` accept and ignore ``groups``, so that static and sequence models
    are called the same way. After fit, ``pipeline_`` is the fitted ``Pipeline``.
    """

    is_sequence_model = False

    def __init__(self, estimator=None, scale: bool = True, max_train_samples: int | None = None,
                 seed: int = 0):
        self.estimator = estimator
        self.scale = scale
        self.max_train_samples = max_train_samples
        self.seed = seed

    def fit(self, X, y, groups=None, sample_weight=None):
        """Fit on the rows of ``X, y``; rows whose ``sample_weight`` is 0 (the history of a
        sequence, out of the loss) are dropped first, before the ``max_train_samples``
        subsample, and the number dropped is kept in ``n_dropped_weight0_``. Other weights
        are not used (the per-sample models fit every kept row alike)."""
        X, y = check_Xy(X, y)
        w = check_weights(sample_weight, len(X))
        self.n_dropped_weight0_ = 0
        if w is not None:
            self.n_dropped_weight0_ = int(np.sum(w == 0))
            X, y = X[w > 0], y[w > 0]
        self.classes_ = binary_classes(y)
        self.n_train_rows_ = len(X)
        if self.max_train_samples and len(X) > self.max_train_samples:
            # consecutive 10 Hz samples of one person are near duplicates for a per-sample
            # model: a seeded random subset of the training rows carries the same information
            rows = np.sort(np.random.default_rng(self.seed).choice(
                len(X), int(self.max_train_samples), replace=False))
            X, y = X[rows], y[rows]
            if len(np.unique(y)) < 2:
                raise ValueError("the training subsample holds one class; raise "
                                 "max_train_samples")
        steps = [("scaler", StandardScaler())] if self.scale else []
        est = clone(self.estimator) if self.estimator is not None else LogisticRegression()
        bs = est.get_params().get("batch_size")
        if isinstance(bs, int) and bs > len(X):
            est.set_params(batch_size=len(X))      # small data: one batch
        with warnings.catch_warnings():
            # an epoch cap that is reached is recorded (fit_history: hit_cap), not warned
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.pipeline_ = Pipeline(steps + [("clf", est)]).fit(X, y.astype(int))
        self.n_features_in_ = X.shape[1]
        clf = self.pipeline_.named_steps["clf"]
        if hasattr(clf, "history_"):
            for a in ("history_", "best_epoch_", "stopped_epoch_", "epoch_limit_", "hit_cap_"):
                setattr(self, a, getattr(clf, a))
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "pipeline_")
        X = check_Xy(X)
        return self.pipeline_.predict_proba(X)

    def predict(self, X, groups=None) -> np.ndarray:
        return self.classes_[(self.predict_proba(X, groups)[:, 1] > 0.5).astype(int)]


def make_lc(seed: int, **params) -> StaticClassifier:
    outer, params = _split_params(params)
    kw = dict(max_iter=1000)
    kw.update(params)
    return StaticClassifier(LogisticRegression(random_state=seed, **kw), seed=seed, **outer)


#: Training rows of the RF and MLP (a seeded random subset of the training samples; the
#: coffee data hold ~5 x 10^5 training samples per fold at 10 Hz, ~1 in 13 is kept).
STATIC_MAX_TRAIN_SAMPLES = 40_000


def _split_params(params):
    outer = {k: params.pop(k) for k in ("max_train_samples", "scale") if k in params}
    return outer, params


def make_rf(seed: int, **params) -> StaticClassifier:
    # The paper states no RF hyper-parameters. Chosen for speed on ~10^5 correlated samples:
    # 50 trees, each on a 25% bootstrap of the training subsample, leaves of >= 20 samples.
    outer, params = _split_params(params)
    kw = dict(n_estimators=50, max_samples=0.25, min_samples_leaf=20, n_jobs=1)
    kw.update(params)
    return StaticClassifier(RandomForestClassifier(random_state=seed, **kw), seed=seed,
                            **{"max_train_samples": STATIC_MAX_TRAIN_SAMPLES, **outer})


class ValLossMLP(MLPClassifier):
    """scikit-learn's ``MLPClassifier`` (Adam), early-stopped on the validation *loss*.

    sklearn's own ``early_stopping`` watches the validation accuracy; here, with
    ``early_stopping=True``, a seeded ``validation_fraction`` of the rows is held out, one
    epoch is run at a time (``partial_fit`` on the other rows, reshuffled every epoch), and
    training stops when the held-out log-loss has not improved by more than ``tol`` for
    ``n_iter_no_change`` epochs; the best epoch's weights are kept. ``max_iter`` is the
    epoch bound. With ``early_stopping=False`` it is plain ``MLPClassifier``.

    After fit: ``history_`` (per epoch ``epoch, train_loss, val_loss``), ``best_epoch_``,
    ``stopped_epoch_``, ``epoch_limit_`` (= ``max_iter``) and ``hit_cap_``.
    """

    def fit(self, X, y, sample_weight=None):
        if not self.early_stopping:
            return super().fit(X, y, sample_weight=sample_weight)
        X = np.asarray(X, dtype=np.float64)
        y = np.asarray(y)
        classes = np.unique(y)
        rng = np.random.default_rng(self.random_state)
        n_val = int(round(self.validation_fraction * len(X)))
        perm = rng.permutation(len(X))
        va, tr = perm[:n_val], perm[n_val:]
        if n_val < 2 or len(np.unique(y[tr])) < 2 or len(np.unique(y[va])) < 2:
            raise ValueError(f"{len(X)} rows are too few to hold out a validation split "
                             "with both classes; use early_stopping=False")
        best, bad, best_state = math.inf, 0, None
        self.history_, self.best_epoch_, self.hit_cap_ = [], 0, True
        self.early_stopping = False     # partial_fit refuses sklearn's own early stopping
        try:
            for epoch in range(1, int(self.max_iter) + 1):
                rows = tr[rng.permutation(len(tr))]
                self.partial_fit(X[rows], y[rows], classes=classes)
                va_loss = float(log_loss(y[va], self.predict_proba(X[va]), labels=classes))
                self.history_.append(dict(epoch=epoch, train_loss=float(self.loss_),
                                          val_loss=va_loss))
                if va_loss < best - self.tol:
                    best, bad, self.best_epoch_ = va_loss, 0, epoch
                    best_state = ([c.copy() for c in self.coefs_],
                                  [b.copy() for b in self.intercepts_])
                else:
                    bad += 1
                    if bad >= self.n_iter_no_change:
                        self.hit_cap_ = False
                        break
        finally:
            self.early_stopping = True
        self.coefs_, self.intercepts_ = best_state
        self.stopped_epoch_ = len(self.history_)
        self.epoch_limit_ = int(self.max_iter)
        return self


def make_mlp(seed: int, **params) -> StaticClassifier:
    # Paper: 2 hidden layers of 30 sigmoid units (~1.2k parameters). Adam on mini-batches of
    # 250 samples until the log-loss on a 10% validation split of the training rows stops
    # improving (5 epochs without a gain > 1e-4; the epoch bound of 300 is a safety net).
    outer, params = _split_params(params)
    kw = dict(hidden_layer_sizes=(30, 30), activation="logistic", batch_size=250,
              learning_rate_init=1e-2, max_iter=300, early_stopping=True,
              validation_fraction=0.1, n_iter_no_change=5, tol=1e-4)
    kw.update(params)
    return StaticClassifier(ValLossMLP(random_state=seed, **kw), seed=seed,
                            **{"max_train_samples": STATIC_MAX_TRAIN_SAMPLES, **outer})


def make_hgb(seed: int, **params) -> StaticClassifier:
    # scikit-learn's defaults (log loss, so its probabilities are fitted as probabilities;
    # 31-leaf trees, learning rate 0.1), early-stopped on the log-loss of a seeded 10% of the
    # training rows (at most 200 rounds, 10 without a gain), smaller leaves ruled out (>= 50
    # samples: consecutive 10 Hz samples of one person are near duplicates). Trees need no
    # scaling. Fixed here, never chosen on a test place.
    outer, params = _split_params(params)
    kw = dict(max_iter=200, early_stopping=True, validation_fraction=0.1,
              n_iter_no_change=10, min_samples_leaf=50)
    kw.update(params)
    return StaticClassifier(HistGradientBoostingClassifier(random_state=seed, **kw), seed=seed,
                            **{"scale": False, "max_train_samples": STATIC_MAX_TRAIN_SAMPLES,
                               **outer})


class RandomScore(ClassifierMixin, BaseEstimator):
    """Control model: P(interacts) drawn uniformly from [0, 1] for every row, seeded.

    It learns nothing and sees nothing: any claim that also holds for these scores is not
    informative (e.g. a max-over-sequence AUROC above 0.5 when positive and negative sequences
    differ in length). ``predict_proba`` of the same rows with the same seed is the same.
    """

    is_sequence_model = False

    def __init__(self, seed: int = 0):
        self.seed = seed

    def fit(self, X, y=None, groups=None, sample_weight=None):
        X = check_Xy(X)
        self.classes_ = np.array([0, 1])
        self.n_features_in_ = X.shape[1]
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "classes_")
        X = check_Xy(X)
        # the stream depends on the seed and the rows' content, so every fold gets its own
        h = int(np.frombuffer(np.ascontiguousarray(X[: min(len(X), 64)]).tobytes(),
                              dtype=np.uint8).sum()) if len(X) else 0
        p = np.random.default_rng([int(self.seed), len(X), h]).uniform(0.0, 1.0, len(X))
        return np.column_stack([1.0 - p, p])

    def predict(self, X, groups=None) -> np.ndarray:
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)

