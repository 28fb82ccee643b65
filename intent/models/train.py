"""The one training recipe: a labelled data set -> feature matrix, labels, sequences, loss
weights -> a fitted estimator; cached fits; the training record of a fit.

Every trainer of the package (the command line's ``train``, the deployment model, the online
collector's retraining, the cross-validation of :mod:`intent.evaluate`) fits the same way::

    X = feature_matrix(data.samples, feature_set)       # (n_samples, k)
    y = data.samples["interacts"]                        # 0/1 per sample
    groups = data.samples["sequence_id"]                 # rows of a sequence contiguous, by t
    sample_weight = data.samples["scored"]               # 0: history, fed but out of the loss

:func:`training_arrays` builds these four arrays and :func:`fit_on` fits on them.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import joblib
import numpy as np
from sklearn.base import clone

from .. import arithmetic
from ..config import CACHE_DIR
from ..features import feature_matrix

__all__ = ["training_arrays", "fit_on", "fit_cached", "fit_history", "source_hash"]


def training_arrays(data, feature_set: str):
    """``(X, y, groups, sample_weight)`` of the samples of ``data`` (a `LabelledData`).

    ``X`` is ``feature_matrix(data.samples, feature_set)``; ``y`` the ``interacts`` column
    (0/1); ``groups`` the ``sequence_id`` column; ``sample_weight`` the ``scored`` column as
    float (1: in the loss, 0: history fed to sequence models but out of the loss), or None
    when the samples have no ``scored`` column (every sample scored).
    """
    samples = data.samples
    X = feature_matrix(samples, feature_set)
    y = samples["interacts"].to_numpy()
    groups = samples["sequence_id"].to_numpy()
    w = samples["scored"].to_numpy(float) if "scored" in samples else None
    return X, y, groups, w


def fit_on(estimator, data, feature_set: str, *, cache=False):
    """Fit ``estimator`` on the samples of ``data`` with the features ``feature_set``
    (:func:`training_arrays`); returns the fitted estimator.

    ``cache=False`` (default): ``estimator`` itself is fitted (in place) and returned.
    ``cache=True`` or a directory: :func:`fit_cached`, a fitted clone, loaded from the disk
    cache when the same estimator was fitted on the same arrays before.
    """
    X, y, groups, w = training_arrays(data, feature_set)
    if cache is False or cache is None:
        return estimator.fit(X, y, groups=groups, sample_weight=w)
    return fit_cached(estimator, X, y, groups=groups, sample_weight=w, cache=cache)


def source_hash() -> str:
    """Hash (12 hex digits) of the sources of the :mod:`intent.models` package, every
    ``*.py`` file in name order, and of the arithmetic (:func:`intent.arithmetic.fingerprint`):
    part of the key of every cached fit, so that a change anywhere in the models, or a fit
    under other kernels (native mode), retrains."""
    h = hashlib.sha1(arithmetic.fingerprint().encode())
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def fit_history(model) -> dict:
    """Training record of a fitted model, for the fit info of :mod:`intent.evaluate`:
    ``history`` (list of ``{epoch, train_loss, val_loss}``), ``epochs`` (run),
    ``best_epoch``, ``stopped_epoch``, ``epoch_limit`` and ``hit_cap`` (the fit ended at its
    epoch bound, not by early stopping). Models trained without epochs (lc, rf, engagement)
    give ``epochs=0``, an empty history and ``hit_cap=None``."""
    hist = list(getattr(model, "history_", []) or [])
    if not hist:
        return dict(history=[], epochs=0, best_epoch=None, stopped_epoch=None,
                    epoch_limit=None, hit_cap=None)
    return dict(history=[dict(epoch=int(h["epoch"]), train_loss=float(h["train_loss"]),
                              val_loss=float(h["val_loss"])) for h in hist],
                epochs=len(hist), best_epoch=int(model.best_epoch_),
                stopped_epoch=int(model.stopped_epoch_), epoch_limit=int(model.epoch_limit_),
                hit_cap=bool(model.hit_cap_))


def _fit_estimator(key: str, estimator, X, y, groups, sample_weight):
    m = clone(estimator)
    return m.fit(X, y, groups=groups, sample_weight=sample_weight)


def fit_cached(estimator, X, y, groups=None, sample_weight=None, *, cache=True):
    """``clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)``, cached on
    disk (joblib.Memory under ``CACHE_DIR/fits``, or the directory ``cache``; False: no
    cache) by the estimator's class and parameters, the inputs and the sources of the models
    package (:func:`source_hash`): a second identical fit (e.g. a report re-render, or a notebook re-training what another
    already trained) loads the fitted model instead of training it again. Fits are seeded, so
    the loaded model is the one the fit would give."""
    if cache is False or cache is None:
        return _fit_estimator("", estimator, X, y, groups, sample_weight)
    key = joblib.hash((source_hash(), type(estimator).__name__, estimator.get_params(deep=True),
                       np.asarray(X), np.asarray(y), None if groups is None else np.asarray(groups),
                       None if sample_weight is None else np.asarray(sample_weight)))
    mem = joblib.Memory(Path(CACHE_DIR if cache is True else cache) / "fits", verbose=0)
    fn = mem.cache(_fit_estimator, ignore=["estimator", "X", "y", "groups", "sample_weight"])
    return fn(key, estimator, X, y, groups, sample_weight)

