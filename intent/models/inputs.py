"""Input checks shared by the models: feature matrices, labels, loss weights, sequences.

Every model of :mod:`intent.models` calls these on what it is given, so a bad input (a NaN, a
label that is not 0/1, a weight below 0, a sequence split into two runs of rows) fails with
the same message whichever model meets it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["check_Xy", "binary_classes", "check_weights", "sequence_slices"]


def check_Xy(X, y=None):
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2:
        raise ValueError(f"X must be 2-D (n_samples, n_features); got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("X contains NaN or infinite values; drop or impute them before fitting")
    if y is None:
        return X
    y = np.asarray(y).ravel()
    if len(y) != len(X):
        raise ValueError(f"X has {len(X)} rows but y has {len(y)}")
    return X, y


def binary_classes(y) -> np.ndarray:
    classes = np.unique(y)
    if len(classes) != 2 or not set(classes.tolist()) <= {0, 1}:
        raise ValueError(f"y must hold both classes 0 and 1 (interacts); got classes {classes}")
    return classes


def sequence_slices(groups) -> list[slice]:
    """Contiguous row ranges of each sequence, in row order.

    Parameters
    ----------
    groups : sequence id of every row; the rows of one sequence must be contiguous (and, for a
        sequence model, time ordered), as in ``LabelledData.samples``.

    Raises ``ValueError`` when a sequence id appears in two separate runs of rows.
    """
    g = np.asarray(groups).ravel()
    if len(g) == 0:
        return []
    starts = np.r_[0, np.flatnonzero(g[1:] != g[:-1]) + 1]
    ends = np.r_[starts[1:], len(g)]
    if len(np.unique(g[starts])) != len(starts):
        raise ValueError("the rows of each sequence must be contiguous (sort samples by "
                         "sequence_id, t); some sequence id appears in two separate runs")
    return [slice(int(a), int(b)) for a, b in zip(starts, ends)]



def check_weights(sample_weight, n: int) -> np.ndarray | None:
    """Per-row loss weights (>= 0, finite, one per row) as float64, or None."""
    if sample_weight is None:
        return None
    w = np.asarray(sample_weight, dtype=np.float64).ravel()
    if len(w) != n:
        raise ValueError(f"X has {n} rows but sample_weight has {len(w)}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        bad = int(np.flatnonzero(~np.isfinite(w) | (w < 0))[0])
        raise ValueError(f"sample_weight must be finite and >= 0; row {bad} holds {w[bad]}")
    if not np.any(w > 0):
        raise ValueError("every sample_weight is 0: nothing to train on")
    return w

