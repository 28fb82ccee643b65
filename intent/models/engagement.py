"""The training-free baseline: the Webb-Lemaignan visual social engagement score, as computed
by ROS4HRI ``hri_engagement`` (:func:`engagement_score`, :class:`EngagementScore`)."""
from __future__ import annotations

import math

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from .inputs import check_Xy

__all__ = ["engagement_score", "EngagementScore"]


def engagement_score(x, y, head_yaw, *, max_distance_m: float = 4.0,
                     field_of_view_rad: float = math.radians(60.0)) -> np.ndarray:
    """Webb-Lemaignan visual social engagement S_AB in [0, 1], per sample (planar form).

    Follows ROS4HRI ``hri_engagement`` (``PersonEngagement.assess_engagement``), with A the
    person and B the robot, both "looking" along their heading in the horizontal plane:

    * gaze_AB = max(0, 1 - |y_B| / (tan(fov) * x_B)) if x_B > 0 else 0, with (x_B, y_B) the
      robot's position in the person's head frame (head yaw ``head_yaw``);
    * gaze_BA = max(0, 1 - |y_A| / (tan(fov) * x_A)) if x_A > 0 else 0, with (x_A, y_A) =
      (x, y) the person's position in the robot frame (robot looks along +x);
    * log_d = log(d_max + 1 - d) / log(d_max + 1) (1 at d = 0, 0 at d = d_max), counted only
      when x_A > 0; persons beyond d_max score 0;
    * S = min(1, gaze_AB * gaze_BA * log_d).

    Parameters
    ----------
    x, y : person position in the robot frame, metres.
    head_yaw : head orientation in the robot frame, radians (counter-clockwise from +x).
    max_distance_m : d_max, metres (ROS4HRI default 4 m).
    field_of_view_rad : the ``field_of_view`` parameter of ROS4HRI (default 60 deg), used as
        ``tan(fov)`` exactly as there.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    th = np.asarray(head_yaw, dtype=float)
    d = np.hypot(x, y)
    tan_fov = math.tan(field_of_view_rad)
    # robot (origin) in the person's head frame: rotate (-x, -y) by -head_yaw
    c, s = np.cos(th), np.sin(th)
    xb = -x * c - y * s
    yb = x * s - y * c
    with np.errstate(divide="ignore", invalid="ignore"):
        gaze_ab = np.where(xb > 0, np.maximum(0.0, 1.0 - np.abs(yb) / (tan_fov * xb)), 0.0)
        gaze_ba = np.where(x > 0, np.maximum(0.0, 1.0 - np.abs(y) / (tan_fov * x)), 0.0)
        log_d = np.where((x > 0) & (d <= max_distance_m),
                         np.log(np.maximum(max_distance_m + 1.0 - d, 1.0))
                         / math.log(max_distance_m + 1.0), 0.0)
    score = np.minimum(1.0, gaze_ab * gaze_ba * log_d)
    return np.where(d > max_distance_m, 0.0, score)


class EngagementScore(ClassifierMixin, BaseEstimator):
    """Training-free baseline: P(interacts) := the visual social engagement score.

    Expects the columns of feature set f5 (or f6, whose first six columns are f5's):
    ``x, y, sin_torso_yaw, cos_torso_yaw, sin_head_yaw, cos_head_yaw``. ``fit`` only records
    the classes; nothing is learnt. See :func:`engagement_score`.

    Parameters
    ----------
    max_distance_m : d_max, metres.
    field_of_view_deg : ROS4HRI ``field_of_view``, degrees.
    """

    is_sequence_model = False

    def __init__(self, max_distance_m: float = 4.0, field_of_view_deg: float = 60.0):
        self.max_distance_m = max_distance_m
        self.field_of_view_deg = field_of_view_deg

    @staticmethod
    def _cols(X):
        X = check_Xy(X)
        if X.shape[1] < 6:
            raise ValueError("EngagementScore needs feature set f5 (x, y, sin/cos torso yaw, "
                             f"sin/cos head yaw) or f6; got {X.shape[1]} columns")
        return X

    def fit(self, X, y=None, groups=None, sample_weight=None):
        """Records the classes; ``y``, ``groups`` and ``sample_weight`` are ignored."""
        X = self._cols(X)
        self.classes_ = np.array([0, 1])
        self.n_features_in_ = X.shape[1]
        return self

    def predict_proba(self, X, groups=None) -> np.ndarray:
        check_is_fitted(self, "classes_")
        X = self._cols(X)
        s = engagement_score(X[:, 0], X[:, 1], np.arctan2(X[:, 4], X[:, 5]),
                             max_distance_m=self.max_distance_m,
                             field_of_view_rad=math.radians(self.field_of_view_deg))
        return np.column_stack([1.0 - s, s])

    def predict(self, X, groups=None) -> np.ndarray:
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)

