"""The controls: scores that could produce a claim's result by accident, evaluated by the same
protocol as the study's models (same folds, bootstrap and cache).

:data:`CONTROLS` maps a name to ``(model, feature set)``:

``random``
    uniformly random scores (:class:`intent.models.RandomScore`): sees nothing.
``time_since_start``
    time since the sequence began, alone, through a logistic regression (its sign is learnt out
    of fold). A sample-level control: at sequence level a negative learnt slope makes every
    sequence's maximum its first sample's score, one value per fold, which cannot rank
    sequences (:func:`sequence_score_degeneracy` refuses it there).
``elapsed``
    time since the sequence began with a fixed positive sign (:class:`CueScore`): at sequence
    level its maximum is the sequence's duration, the length cue.
``closest_approach``
    minus the smallest distance so far (logistic regression on ``c_closest``).
``dwell_so_far``
    the time spent within 1 m so far (:class:`CueScore` on ``c_dwell``), fixed positive sign.
``still_near``
    the time spent standing still (< 0.2 m/s) within 1 m so far (:class:`CueScore` on
    ``c_still``), fixed positive sign.

The last two know only "already there": a model that merely recognises someone standing at the
robot scores like them. :data:`SAMPLE_CONTROLS` and :data:`SEQUENCE_CONTROLS` say which
controls each level of claim is checked against. The same model family on f1 is the "distance
alone" control of each model (in the ablation grid itself).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted


class CueScore(ClassifierMixin, BaseEstimator):
    """A control that learns nothing: the score of its one non-negative cue column ``x``
    (seconds), increasing: ``P(interacts) = x / (x + scale_s)``.

    ``scale_s`` (default 10 s, the length of the paper's positive window) only spreads the
    scores over [0, 1) so that a threshold grid has points to stand on. The score is strictly
    increasing in ``x`` and the same function in every fold: every AUROC and every sequence's
    first crossing are those of the cue itself (a sequence's maximum of ``elapsed`` ranks
    sequences exactly as their durations do).
    """

    is_sequence_model = False

    def __init__(self, column: int = 0, scale_s: float = 10.0):
        self.column = column
        self.scale_s = scale_s

    def _cue(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=np.float64)
        X = X[:, None] if X.ndim == 1 else X
        if X.ndim != 2 or not np.all(np.isfinite(X)):
            raise ValueError(f"CueScore: X must be a finite 2-D array; got shape {X.shape}")
        if not 0 <= self.column < X.shape[1]:
            raise ValueError(f"CueScore: column {self.column} of a {X.shape[1]}-column X")
        x = X[:, self.column]
        if len(x) and x.min() < 0:
            raise ValueError(f"CueScore: the cue must be >= 0 (seconds); got {x.min():g}. "
                             "Use it on c_time, c_dwell or c_still")
        return x

    def fit(self, X, y=None, groups=None, sample_weight=None):
        x = self._cue(X)
        if not self.scale_s > 0:
            raise ValueError(f"CueScore: scale_s must be > 0 s; got {self.scale_s!r}")
        self.n_features_in_ = np.asarray(X).reshape(len(x), -1).shape[1]
        self.classes_ = np.array([0, 1])
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "classes_")
        x = self._cue(X)
        p = x / (x + float(self.scale_s))
        return np.column_stack([1.0 - p, p])

    def predict(self, X, groups=None) -> np.ndarray:
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)


#: The controls (name -> (model, feature set)); see the module docstring.
CONTROLS: dict[str, tuple] = {
    "random": ("random", "f1"),
    "time_since_start": ("lc", "c_time"),
    "elapsed": (CueScore(), "c_time"),
    "closest_approach": ("lc", "c_closest"),
    "dwell_so_far": (CueScore(), "c_dwell"),
    "still_near": (CueScore(), "c_still"),
}
#: the feature-set label of the controls' rows in the ablation table
CONTROL_SET = "control"
#: the controls of the sample-level claims (pooled, per-bin, per-day AUROCs)
SAMPLE_CONTROLS = ("random", "time_since_start", "dwell_so_far", "still_near")
#: the controls of the sequence-level claims (max over each sequence, first crossings):
#: ``elapsed`` in place of the learnt-sign time control, and the closest approach
SEQUENCE_CONTROLS = ("random", "elapsed", "closest_approach", "dwell_so_far", "still_near")
#: the distance-only scores of the "needs more than distance" claims, beside the model on f1
DISTANCE_ONLY_CONTROLS = ("closest_approach", "dwell_so_far", "still_near")
#: the controls that know only "already there": zero before arrival by construction, so on the
#: anticipation view (intent.evaluate.anticipation) they are shown as such, not as failing
PRESENCE_CONTROLS = ("dwell_so_far", "still_near")


def sequence_score_degeneracy(pred: pd.DataFrame, score: str = "proba") -> str | None:
    """Why the sequence scores of ``pred`` (each sequence's maximum) cannot rank sequences, or
    ``None`` when they can. They cannot when they take one value (the ROC has the single
    operating point "all" / "none"), or one value per fold of a cross-validated prediction
    (then only the folds' fits differ, not the sequences)."""
    mx = pred.groupby("sequence_id", sort=True)[score].max()
    n = len(mx)
    if n == 0:
        return "no sequence"
    if mx.nunique() <= 1:
        return f"its {n} sequence scores are all equal ({float(mx.iloc[0]):.4g})"
    if "fold" in pred.columns:
        fold = pred.groupby("sequence_id", sort=True)["fold"].first()
        per_fold = mx.groupby(fold.to_numpy()).nunique()
        if (per_fold <= 1).all():
            return (f"its {n} sequence scores take one value per fold ({len(per_fold)} "
                    "values): each is its fold's first-sample score")
    return None


__all__ = ["CueScore", "CONTROLS", "CONTROL_SET", "SAMPLE_CONTROLS", "SEQUENCE_CONTROLS",
           "DISTANCE_ONLY_CONTROLS", "PRESENCE_CONTROLS", "sequence_score_degeneracy"]
