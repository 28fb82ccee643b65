"""Cached fits: ``clone(estimator).fit(...)`` on disk, keyed by the estimator, its inputs and
the sources of the models (:func:`source_hash`).

The cache mechanics live apart from the models they cache (this module is one of
:data:`NOT_IN_FITS`): how a fit is stored, looked up or counted takes no part in what it
computes, so a change here keeps every cached fit.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import joblib
import numpy as np
from sklearn.base import clone

from .. import arithmetic
from ..config import CACHE_DIR

__all__ = ["fit_cached", "source_hash", "NOT_IN_FITS"]

#: modules of :mod:`intent.models` that take no part in a cached fit: the cache itself,
#: writing and reading model files, and the calibration fitted afterwards on held-out
#: predictions (never cached): a change there (a message, a check) does not retrain
NOT_IN_FITS = ("bundle.py", "calibration.py", "fit_cache.py", "model_file.py")


def source_hash() -> str:
    """Hash (12 hex digits) of the sources of the :mod:`intent.models` package, every
    ``*.py`` file in name order but :data:`NOT_IN_FITS`, and of the arithmetic
    (:func:`intent.arithmetic.fingerprint`): part of the key of every cached fit, so that a
    change anywhere in the models, or a fit under other kernels (native mode), retrains."""
    h = hashlib.sha1(arithmetic.fingerprint().encode())
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        if path.name in NOT_IN_FITS:
            continue
        h.update(path.name.encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def _fit_estimator(key: str, estimator, X, y, groups, sample_weight):
    m = clone(estimator)
    return m.fit(X, y, groups=groups, sample_weight=sample_weight)


def fit_cached(estimator, X, y, groups=None, sample_weight=None, *, cache=True):
    """``clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)``, cached on
    disk (joblib.Memory under ``CACHE_DIR/fits``, or the directory ``cache``; False: no
    cache) by the estimator's class and parameters, the inputs and the sources of the models
    package (:func:`source_hash`): a second identical fit (e.g. a report re-render, or a
    notebook re-training what another already trained) loads the fitted model instead of
    training it again. Fits are seeded, so the loaded model is the one the fit would give."""
    if cache is False or cache is None:
        return _fit_estimator("", estimator, X, y, groups, sample_weight)
    key = joblib.hash((source_hash(), type(estimator).__name__, estimator.get_params(deep=True),
                       np.asarray(X), np.asarray(y), None if groups is None else np.asarray(groups),
                       None if sample_weight is None else np.asarray(sample_weight)))
    mem = joblib.Memory(Path(CACHE_DIR if cache is True else cache) / "fits", verbose=0)
    fn = mem.cache(_fit_estimator, ignore=["estimator", "X", "y", "groups", "sample_weight"])
    return fn(key, estimator, X, y, groups, sample_weight)
