"""One cross-validation fit, what the fit cache stores: a clone of the estimator trained on
the training rows of a design, its probabilities on the test rows and the fit's record.

The cached computation lives apart from the machinery that schedules it
(:mod:`intent.evaluate.runner`), so an edit there keeps every cached fit: the cache key
(:func:`intent.cache.code_key`) is the import closure of this module (the models package and
what it imports) and of the estimator's classes.
"""
from __future__ import annotations

import inspect
import logging
import time

import numpy as np
from sklearn.base import clone

from .. import models as _models

log = logging.getLogger("intent")

__all__ = ["fit_predict_task"]


def fit_predict_task(key: str, estimator, X, y, g, w, train_rows, test_rows):
    """Fit a clone of ``estimator`` on ``train_rows`` (weights ``w``: 0 = history, out of the
    loss) and return (P(interacts) on ``test_rows``, info). ``key`` identifies the inputs for
    the cache. ``info`` holds the timings, sizes and the training record of
    :func:`intent.models.fit_history` (``history, epochs, best_epoch, stopped_epoch,
    epoch_limit, hit_cap``)."""
    t0, c0 = time.perf_counter(), time.process_time()
    m = clone(estimator)
    Xtr, ytr, gtr, wtr = X[train_rows], y[train_rows], g[train_rows], w[train_rows]
    if len(np.unique(ytr[wtr > 0])) < 2:
        # Training days with one class only (a tiny data set): no model can be learned, so
        # the robot has none yet -- the constant score of day 0 (AUROC 0.5), counted in info.
        only = "no interaction" if not np.any(ytr[wtr > 0]) else "interactions only"
        log.warning("%s fit %s: its %d training samples hold one class (%s), so no model "
                    "can be learned: its %d test samples get the constant score 0.5 (AUROC "
                    "0.5 there, like a robot that has not seen both outcomes yet)",
                    type(m).__name__, key[:8], len(ytr), only, len(test_rows))
        p = np.full(len(test_rows), 0.5, dtype=np.float32)
        info = dict(fit_seconds=0.0, predict_seconds=0.0, cpu_seconds=0.0,
                    n_train=int(len(train_rows)), n_test=int(len(test_rows)),
                    n_train_steps=0, one_class=True, **_models.fit_history(m))
        return p, info
    _fit_weighted(m, Xtr, ytr, gtr, wtr)
    t1 = time.perf_counter()
    p = m.predict_proba(X[test_rows], groups=g[test_rows])[:, 1]
    t2, c2 = time.perf_counter(), time.process_time()
    info = dict(fit_seconds=t1 - t0, predict_seconds=t2 - t1, cpu_seconds=c2 - c0,
                n_train=int(len(train_rows)),
                n_test=int(len(test_rows)),
                n_train_steps=int(getattr(m, "n_train_samples_", len(train_rows))),
                # per-epoch (epoch, train_loss, val_loss), epochs run, stopping epoch and
                # whether the epoch bound ended the fit (models.fit_history)
                **_models.fit_history(m))
    # float32 halves the cache on disk; probabilities need no more than 7 digits
    return np.asarray(p, dtype=np.float32), info


def _fit_weighted(m, X, y, g, w):
    """``m.fit`` with history rows (weight 0) out of the loss: passed as ``sample_weight`` to
    estimators that take it; dropped for per-sample estimators that do not."""
    if np.all(w > 0):
        return m.fit(X, y, groups=g)
    if "sample_weight" in inspect.signature(m.fit).parameters:
        return m.fit(X, y, groups=g, sample_weight=w)
    if getattr(m, "is_sequence_model", False):
        raise TypeError(f"{type(m).__name__}.fit takes no sample_weight, so it cannot leave the "
                        "history samples out of its loss; add the argument, or label with "
                        "early_positive='drop'")
    keep = w > 0
    return m.fit(X[keep], y[keep], groups=g[keep])
