"""The ROC curve and its area, bit for bit as scikit-learn computes them, without its checks.

``sklearn.metrics.roc_auc_score`` spends about 5 ms a call validating its inputs (target type,
array checks, parameter validation), 50 times the arithmetic on a few thousand samples; the
study calls it thousands of times (per bin, per bootstrap draw, per world). :func:`roc_curve`
and :func:`roc_auc` do scikit-learn's own arithmetic (``confusion_matrix_at_thresholds``, the
collinear points dropped, the curve's trapezoids by ``scipy.integrate.trapezoid``) in the same
order on the same float64 values, so they return the same bits (``tests/evaluate/test_roc.py``
compares them on tied, float32, boolean and {1, 3} targets). Without weights every partial sum
is a count, exact in float64, so the order of tied samples cannot change a bit. Anything this
fast path does not cover (sample weights, a target that is not two numeric classes, a score
that is not finite) is handed to scikit-learn itself, which raises or computes as before.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import trapezoid

__all__ = ["roc_curve", "roc_auc"]


def _binary(y_true, y_score, sample_weight, any_labels: bool = True, classes=None):
    """``(positive as float64 0/1, score as float64)``, or None where scikit-learn must decide
    (weights, not two numeric classes, scores not finite, lengths differ; ``any_labels``
    False: classes other than {0, 1} or {-1, 1}, which ``roc_curve`` refuses). ``classes``:
    ``np.unique(y_true)`` if the caller has it already."""
    if sample_weight is not None:
        return None
    y = np.asarray(y_true)
    s = np.asarray(y_score)
    if (y.ndim != 1 or s.ndim != 1 or len(y) != len(s) or len(y) < 2
            or y.dtype.kind not in "biuf" or s.dtype.kind not in "biuf"):
        return None
    classes = np.unique(y) if classes is None else np.asarray(classes)
    if len(classes) != 2 or not np.isfinite(classes).all():
        return None
    if not any_labels and classes.tolist() not in ([0, 1], [-1, 1]):
        return None
    s = s.astype(np.float64, copy=False)
    if not np.isfinite(s).all():
        return None
    return (y == classes[1]).astype(np.float64), s


def _points(pos: np.ndarray, s: np.ndarray):
    """False and true positive counts and thresholds at each distinct score, descending
    (scikit-learn's ``confusion_matrix_at_thresholds``, then ``roc_curve``'s drop of the
    points collinear with their neighbours)."""
    order = np.argsort(-s, kind="stable")
    s, pos = s[order], pos[order]
    idx = np.r_[np.flatnonzero(np.diff(s)), len(s) - 1]
    tps = np.cumsum(pos, dtype=np.float64)[idx]
    fps = 1 + idx.astype(np.float64) - tps
    thr = s[idx]
    if len(fps) > 2:
        keep = np.flatnonzero(np.r_[True, np.logical_or(np.diff(fps, 2), np.diff(tps, 2)), True])
        fps, tps, thr = fps[keep], tps[keep], thr[keep]
    return np.r_[0.0, fps], np.r_[0.0, tps], np.r_[np.inf, thr]


def roc_curve(y_true, y_score, sample_weight=None):
    """``(fpr, tpr, thresholds)`` of ``sklearn.metrics.roc_curve`` (``drop_intermediate``)."""
    b = _binary(y_true, y_score, sample_weight, any_labels=False)
    if b is None:
        from sklearn.metrics import roc_curve as sk_roc_curve
        return sk_roc_curve(y_true, y_score, sample_weight=sample_weight)
    fps, tps, thr = _points(*b)
    return fps / fps[-1], tps / tps[-1], thr


def roc_auc(y_true, y_score, sample_weight=None, *, classes=None) -> float:
    """``sklearn.metrics.roc_auc_score`` of a binary target (the larger label positive).
    ``classes``: ``np.unique(y_true)``, where the caller found it already (one sort less)."""
    b = _binary(y_true, y_score, sample_weight, classes=classes)
    if b is None:
        from sklearn.metrics import roc_auc_score
        return float(roc_auc_score(y_true, y_score, sample_weight=sample_weight))
    fps, tps, _ = _points(*b)
    return float(trapezoid(tps / tps[-1], fps / fps[-1]))
