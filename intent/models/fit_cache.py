"""Cached fits: ``clone(estimator).fit(...)`` on disk, keyed by the estimator, its inputs and
the sources of the models (:func:`source_hash`).

The cache mechanics live apart from the models they cache (this module is one of
:data:`NOT_IN_FITS`): how a fit is stored, looked up or counted takes no part in what it
computes, so a change here keeps every cached fit.
"""
from __future__ import annotations

import contextlib
import hashlib
import time
from pathlib import Path

import joblib
import numpy as np
from sklearn.base import clone

from .. import arithmetic, cores
from ..config import CACHE_DIR

__all__ = ["fit_cached", "fit_in_place", "source_hash", "NOT_IN_FITS", "FIT_LOG", "census_step",
           "fit_records"]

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


def _fit_and_time(key: str, estimator, X, y, groups, sample_weight):
    """``(fitted clone, {fit_seconds, cpu_seconds})``: the cached computation (its timings
    are those of the fit that ran, also when it is read back from the cache)."""
    t0, c0 = time.perf_counter(), time.thread_time()
    m = clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)
    return m, {"fit_seconds": time.perf_counter() - t0, "cpu_seconds": time.thread_time() - c0}


def fit_cached(estimator, X, y, groups=None, sample_weight=None, *, cache=True):
    """``clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)``, cached on
    disk (joblib.Memory under ``CACHE_DIR/fits``, or the directory ``cache``; False: no
    cache) by the estimator's class and parameters, the inputs and the sources of the models
    package (:func:`source_hash`): a second identical fit (e.g. a report re-render, or a
    notebook re-training what another already trained) loads the fitted model instead of
    training it again. Fits are seeded, so the loaded model is the one the fit would give.
    Every call is counted in :data:`FIT_LOG` (from the cache or run)."""
    if cache is False or cache is None:
        m, info = _fit_and_time("", estimator, X, y, groups, sample_weight)
        _record(m, info, False)
        return m
    key = joblib.hash((source_hash(), type(estimator).__name__, estimator.get_params(deep=True),
                       np.asarray(X), np.asarray(y), None if groups is None else np.asarray(groups),
                       None if sample_weight is None else np.asarray(sample_weight)))
    root = Path(CACHE_DIR if cache is True else cache) / "fits"
    mem = joblib.Memory(root, verbose=0)
    fn = mem.cache(_fit_and_time, ignore=["estimator", "X", "y", "groups", "sample_weight"])
    # one builder per fit across the processes of a run: a second waits, then loads it
    with cores.building(root / "locks", key):
        hit = bool(fn.check_call_in_cache(key, estimator, X, y, groups, sample_weight))
        m, info = fn(key, estimator, X, y, groups, sample_weight)
    _record(m, info, hit)
    return m


# ------------------------------------------------------------------------------------------
# the census of the fits made outside the cross-validation grid (intent.evaluate counts its
# own): the deployment models, the online collector's retraining, the command line's train
# ------------------------------------------------------------------------------------------

#: one record per fit this process made through :func:`fit_in_place` or :func:`fit_cached`
#: (the schema of :func:`intent.evaluate.fit_records`)
FIT_LOG: list[dict] = []
_STEP = {"name": "model fits"}


@contextlib.contextmanager
def census_step(name: str):
    """Name the step of the fits made in the block (e.g. "SSL online retrain"), for the
    census; the fits of every thread of the process take it."""
    old, _STEP["name"] = _STEP["name"], str(name)
    try:
        yield
    finally:
        _STEP["name"] = old


def _record(model, info: dict, cached: bool) -> None:
    hist = list(getattr(model, "history_", []) or [])
    FIT_LOG.append(dict(
        what=_STEP["name"], model=type(model).__name__, cached=bool(cached),
        epochs=len(hist), hit_cap=(bool(getattr(model, "hit_cap_", False)) if hist else None),
        fit_seconds=float(info["fit_seconds"]), cpu_seconds=float(info["cpu_seconds"]),
        steps=int(getattr(model, "n_train_samples_", 0) or 0) * max(1, len(hist))))


def fit_in_place(estimator, X, y, groups=None, sample_weight=None):
    """``estimator.fit(X, y, groups=groups, sample_weight=sample_weight)`` (the estimator
    itself, not a clone), counted in :data:`FIT_LOG` with its wall and CPU seconds (of the
    calling thread: the fits are single-threaded)."""
    t0, c0 = time.perf_counter(), time.thread_time()
    out = estimator.fit(X, y, groups=groups, sample_weight=sample_weight)
    _record(out, {"fit_seconds": time.perf_counter() - t0,
                  "cpu_seconds": time.thread_time() - c0}, False)
    return out


def fit_records() -> list[dict]:
    """A copy of :data:`FIT_LOG` (for :func:`intent.evaluate.fit_records`)."""
    return [dict(r) for r in FIT_LOG]
