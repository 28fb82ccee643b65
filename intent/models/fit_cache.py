"""Cached fits: ``clone(estimator).fit(...)`` on disk (:func:`intent.cache.memory` ``fits``),
keyed by the estimator's class and parameters, its inputs and the code the fit runs
(:func:`intent.cache.code_key` of the fit and of the estimator's classes)."""
from __future__ import annotations

import contextlib
import time
from pathlib import Path

import joblib
import numpy as np
from sklearn.base import clone

from .. import cores
from ..cache import code_key, code_of, memory

__all__ = ["fit_cached", "fit_in_place", "FIT_LOG", "census_step",
           "fit_records"]

def _fit_and_time(key: str, estimator, X, y, groups, sample_weight):
    """``(fitted clone, {fit_seconds, cpu_seconds})``: the cached computation (its timings
    are those of the fit that ran, also when it is read back from the cache)."""
    t0, c0 = time.perf_counter(), time.thread_time()
    m = clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)
    return m, {"fit_seconds": time.perf_counter() - t0, "cpu_seconds": time.thread_time() - c0}


def fit_cached(estimator, X, y, groups=None, sample_weight=None, *, cache=True):
    """``clone(estimator).fit(X, y, groups=groups, sample_weight=sample_weight)``, cached on
    disk (:func:`intent.cache.memory` ``fits`` under ``CACHE_DIR``, or the directory ``cache``;
    False: no cache) by the estimator's class and parameters, the inputs and the code the fit
    runs (:func:`intent.cache.code_key`): a second identical fit (e.g. a report re-render, or a
    notebook re-training what another already trained) loads the fitted model instead of
    training it again. Fits are seeded, so the loaded model is the one the fit would give.
    Every call is counted in :data:`FIT_LOG` (from the cache or run)."""
    if cache is False or cache is None:
        m, info = _fit_and_time("", estimator, X, y, groups, sample_weight)
        _record(m, info, False)
        return m
    key = joblib.hash((code_key(_fit_and_time, *code_of(estimator)), type(estimator).__name__,
                       estimator.get_params(deep=True), np.asarray(X), np.asarray(y),
                       None if groups is None else np.asarray(groups),
                       None if sample_weight is None else np.asarray(sample_weight)))
    mem = memory("fits", cache)
    root = Path(mem.location)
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
