"""The one training recipe: a labelled data set -> feature matrix, labels, sequences, loss
weights -> a fitted estimator (cached fits: :mod:`intent.models.fit_cache`); the training
record of a fit.

Every trainer of the package (the command line's ``train``, the deployment model, the online
collector's retraining, the cross-validation of :mod:`intent.evaluate`) fits the same way::

    X = feature_matrix(data.samples, feature_set)       # (n_samples, k)
    y = data.samples["interacts"]                        # 0/1 per sample
    groups = data.samples["sequence_id"]                 # rows of a sequence contiguous, by t
    sample_weight = data.samples["scored"]               # 0: history, fed but out of the loss

:func:`training_arrays` builds these four arrays and :func:`fit_on` fits on them.
"""
from __future__ import annotations

from ..features import feature_matrix
from .fit_cache import fit_cached, fit_in_place

__all__ = ["training_arrays", "fit_on", "fit_cached", "fit_history"]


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
    Either way the fit is counted in :data:`intent.models.fit_cache.FIT_LOG`.
    ``cache=True`` or a directory: :func:`fit_cached`, a fitted clone, loaded from the disk
    cache when the same estimator was fitted on the same arrays before.
    """
    X, y, groups, w = training_arrays(data, feature_set)
    if cache is False or cache is None:
        return fit_in_place(estimator, X, y, groups=groups, sample_weight=w)
    return fit_cached(estimator, X, y, groups=groups, sample_weight=w, cache=cache)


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
