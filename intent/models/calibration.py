"""Calibration of a model's probabilities, chosen at training time on held-out scored
samples: isotonic or Platt (scikit-learn), stored in the model file as plain JSON numbers and
applied in numpy (the same in batch and online); the Brier score and the reliability table
say how well probabilities mean frequencies. The paper's robot threshold (0.86, sec. 4.2.2)
is :data:`PAPER_THRESHOLD`; the threshold of a trained model is chosen by
:mod:`intent.evaluate.operating`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import pandas as pd
from sklearn.isotonic import IsotonicRegression
from sklearn.linear_model import LogisticRegression

# (the operating point, chosen on the same held-out sequences: intent.evaluate.operating)
__all__ = ["Calibration", "check_calibration_table", "fit_calibration", "finite_or_none",
           "brier_score", "reliability_table", "CALIBRATION_METHODS", "PAPER_THRESHOLD"]

CALIBRATION_METHODS = ("isotonic", "platt")
#: the paper's operating point for the information robot (sec. 4.2.2)
PAPER_THRESHOLD = 0.86
_EPS = 1e-6


# ------------------------------------------------------------------------------ calibration
@dataclass(frozen=True)
class Calibration:
    """A monotone map from the model's probability to a calibrated probability.

    ``method`` "isotonic": piecewise-linear through ``x`` -> ``y`` (the fitted
    `sklearn.isotonic.IsotonicRegression` thresholds; clipped outside); "platt":
    ``sigmoid(a * logit(p) + b)``. ``n_samples`` / ``n_sequences``: the held-out data it was
    fitted on; ``brier_before`` / ``brier_after``: Brier score there, raw and calibrated.
    """

    method: str
    x: tuple = ()
    y: tuple = ()
    a: float = 1.0
    b: float = 0.0
    n_samples: int = 0
    n_sequences: int = 0
    brier_before: float = math.nan
    brier_after: float = math.nan

    def __call__(self, p) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        if self.method == "isotonic":
            return np.interp(p, np.asarray(self.x, float), np.asarray(self.y, float))
        if self.method == "platt":
            q = np.clip(p, _EPS, 1 - _EPS)
            z = self.a * np.log(q / (1 - q)) + self.b
            return 1.0 / (1.0 + np.exp(-z))
        raise ValueError(f"unknown calibration method {self.method!r}")

    def to_dict(self) -> dict:
        return {"method": self.method, "x": [float(v) for v in self.x],
                "y": [float(v) for v in self.y], "a": float(self.a), "b": float(self.b),
                "n_samples": int(self.n_samples), "n_sequences": int(self.n_sequences),
                "brier_before": finite_or_none(self.brier_before), "brier_after": finite_or_none(self.brier_after)}

    @classmethod
    def from_dict(cls, d: Mapping | None) -> "Calibration | None":
        """The calibration stored as ``d`` (:meth:`to_dict`), None for none; a table that
        cannot be a monotone map of probabilities raises ValueError naming the field."""
        if not d:
            return None
        check_calibration_table(d)
        return cls(d["method"], tuple(d.get("x") or ()), tuple(d.get("y") or ()),
                   float(d.get("a", 1.0)), float(d.get("b", 0.0)), int(d.get("n_samples", 0)),
                   int(d.get("n_sequences", 0)),
                   math.nan if d.get("brier_before") is None else float(d["brier_before"]),
                   math.nan if d.get("brier_after") is None else float(d["brier_after"]))


def check_calibration_table(d: Mapping) -> None:
    """Raise ValueError, naming the field, when the stored calibration ``d`` is not a monotone
    map of probabilities: an unknown ``method``; isotonic knots ``x`` and ``y`` of different
    lengths, none, not finite, ``x`` decreasing or ``y`` outside [0, 1]; Platt ``a``, ``b``
    not finite numbers."""
    if not isinstance(d, Mapping) or d.get("method") not in CALIBRATION_METHODS:
        method = d.get("method") if isinstance(d, Mapping) else d
        raise ValueError(f"calibration.method is {method!r}; known: "
                         f"{', '.join(CALIBRATION_METHODS)}")
    try:
        if d["method"] == "platt":
            ab = np.array([d.get("a", 1.0), d.get("b", 0.0)], dtype=float)
            if not np.isfinite(ab).all():
                raise ValueError(f"calibration.a, .b are {d.get('a')!r}, {d.get('b')!r}: "
                                 "not finite numbers")
            return
        x = np.asarray(d.get("x") or (), dtype=float)
        y = np.asarray(d.get("y") or (), dtype=float)
    except (TypeError, ValueError) as exc:
        if str(exc).startswith("calibration."):
            raise
        raise ValueError(f"calibration: a knot is not a number ({exc})") from None
    if x.ndim != 1 or y.ndim != 1 or len(x) != len(y) or not len(x):
        raise ValueError(f"calibration.x and .y have {x.size} and {y.size} values: an "
                         "isotonic map needs the same number (at least one) of each")
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        raise ValueError("calibration.x or .y holds a value that is not finite")
    if np.any(np.diff(x) < 0):
        raise ValueError("calibration.x decreases: the knots of an isotonic map are sorted")
    if y.min() < 0 or y.max() > 1:
        raise ValueError(f"calibration.y spans {y.min():g} to {y.max():g}: probabilities "
                         "lie in [0, 1]")


def finite_or_none(v):
    """``float(v)``, or None when it is NaN or infinite (JSON has no NaN)."""
    v = float(v)
    return None if not math.isfinite(v) else v


def brier_score(y, p, sample_weight=None) -> float:
    """Mean squared difference between probability ``p`` and outcome ``y`` (0/1), weighted."""
    y, p = np.asarray(y, float), np.asarray(p, float)
    w = np.ones(len(y)) if sample_weight is None else np.asarray(sample_weight, float)
    if not w.sum() > 0:
        return math.nan
    return float(np.sum(w * (p - y) ** 2) / w.sum())


def _scored_mask(pred: pd.DataFrame) -> np.ndarray:
    return (pred["scored"].to_numpy(bool) if "scored" in pred
            else np.ones(len(pred), dtype=bool))


def fit_calibration(pred: pd.DataFrame, method: str = "isotonic", *,
                    score: str = "proba") -> Calibration:
    """Fit a calibration on held-out predictions (``interacts``, ``score``, optional
    ``scored``: unscored history rows are left out, as in the sample metrics)."""
    if method not in CALIBRATION_METHODS:
        raise ValueError(f"calibration method {method!r}: use one of "
                         f"{', '.join(CALIBRATION_METHODS)}")
    m = _scored_mask(pred)
    p = pred.loc[m, score].to_numpy(float)
    y = pred.loc[m, "interacts"].to_numpy(int)
    n_seq = int(pred.loc[m, "sequence_id"].nunique()) if "sequence_id" in pred else 0
    if len(np.unique(y)) < 2:
        raise ValueError(f"calibration needs both classes among the held-out scored samples "
                         f"({len(y)} samples, all {'positive' if len(y) and y[0] else 'negative'})")
    if method == "isotonic":
        iso = IsotonicRegression(y_min=0.0, y_max=1.0, out_of_bounds="clip").fit(p, y)
        cal = Calibration("isotonic", tuple(map(float, iso.X_thresholds_)),
                          tuple(map(float, iso.y_thresholds_)))
    else:
        q = np.clip(p, _EPS, 1 - _EPS)
        lr = LogisticRegression(C=1e6).fit(np.log(q / (1 - q))[:, None], y)
        cal = Calibration("platt", a=float(lr.coef_[0, 0]), b=float(lr.intercept_[0]))
    return Calibration(cal.method, cal.x, cal.y, cal.a, cal.b, len(y), n_seq,
                       brier_score(y, p), brier_score(y, cal(p)))


def reliability_table(pred: pd.DataFrame, *, score: str = "proba", n_bins: int = 10
                      ) -> pd.DataFrame:
    """Scored samples in ``n_bins`` equal-width probability bins: ``bin_low, bin_high, n,
    mean_predicted, observed_rate`` (fraction interacting). Empty bins are kept with n = 0."""
    m = _scored_mask(pred)
    p = pred.loc[m, score].to_numpy(float)
    y = pred.loc[m, "interacts"].to_numpy(float)
    edges = np.linspace(0, 1, n_bins + 1)
    idx = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, n_bins - 1)
    n = np.bincount(idx, minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        mp = np.bincount(idx, weights=p, minlength=n_bins) / n
        obs = np.bincount(idx, weights=y, minlength=n_bins) / n
    return pd.DataFrame({"bin_low": edges[:-1], "bin_high": edges[1:], "n": n,
                         "mean_predicted": mp, "observed_rate": obs})
