"""Operating point and calibration chosen at training time, on held-out training sequences.

A robot needs one number to act on: the probability at or above which it engages. The paper
picked 0.86 for its information robot (sec. 4.2.2); a model trained on another scenario has
other probabilities, so the threshold is chosen for *each* model, on sequences of its training
data it was not fitted on, by a stated rule, and written into the model file with the
validation precision, recall, false-positive rate and advance time it gives.

* :func:`validation_split` -- an internal validation split of the training data, by person when
  a ``person`` column exists (no person on both sides), else by sequence.
* :class:`Calibration` / :func:`fit_calibration` -- isotonic or Platt calibration of the
  model's probabilities on held-out scored samples (scikit-learn), stored as plain JSON numbers
  and applied in numpy (the same in batch and online).
* :func:`choose_operating_point` -- the threshold by a rule: ``recall`` (highest threshold with
  sequence recall >= target; default 0.95), ``precision`` (lowest threshold with sequence
  precision >= target, i.e. the most recall at that precision) or ``fixed`` (a given value, e.g.
  the paper's 0.86), with the sequence-level metrics of :func:`intent.evaluate.sequence_metrics`
  there.
* :func:`brier_score`, :func:`reliability_table` -- how well probabilities mean frequencies.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import pandas as pd
from sklearn.isotonic import IsotonicRegression
from sklearn.linear_model import LogisticRegression

__all__ = ["Calibration", "fit_calibration", "validation_split", "OperatingRule",
           "parse_rule", "choose_operating_point", "calibrate_and_choose", "brier_score", "reliability_table",
           "CALIBRATION_METHODS", "DEFAULT_RULE", "PAPER_THRESHOLD"]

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
                "brier_before": _num(self.brier_before), "brier_after": _num(self.brier_after)}

    @classmethod
    def from_dict(cls, d: Mapping | None) -> "Calibration | None":
        if not d:
            return None
        if d.get("method") not in CALIBRATION_METHODS:
            raise ValueError(f"model file: unknown calibration method {d.get('method')!r}; "
                             f"known: {', '.join(CALIBRATION_METHODS)}")
        return cls(d["method"], tuple(d.get("x") or ()), tuple(d.get("y") or ()),
                   float(d.get("a", 1.0)), float(d.get("b", 0.0)), int(d.get("n_samples", 0)),
                   int(d.get("n_sequences", 0)),
                   math.nan if d.get("brier_before") is None else float(d["brier_before"]),
                   math.nan if d.get("brier_after") is None else float(d["brier_after"]))


def _num(v):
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


# ------------------------------------------------------------------------- validation split
def validation_split(data, fraction: float = 0.2, *, seed: int = 0,
                     by: str = "auto") -> tuple[np.ndarray, np.ndarray, str]:
    """Split the sequence ids of ``data`` (a `LabelledData`) into ``(fit_ids, val_ids, unit)``.

    ``unit`` is ``"person"`` when ``by`` is "auto" and the sequences have a ``person`` column
    (every sequence of a person on the same side), else ``"sequence"``. About ``fraction`` of
    the units go to validation, drawn with ``seed`` separately among units with and without an
    interaction (so both classes are on both sides whenever each has >= 2 units).
    """
    if not 0 < fraction < 1:
        raise ValueError(f"validation fraction must be in (0, 1), got {fraction}")
    seqs = data.sequences
    unit = "person" if (by == "person" or (by == "auto" and "person" in seqs)) else "sequence"
    key = seqs["person"] if unit == "person" else seqs["sequence_id"]
    pos = seqs.groupby(key.to_numpy())["label"].max()
    rng = np.random.default_rng(seed)
    val_units = []
    for cls in (1, 0):
        units = np.asarray(pos.index[pos.to_numpy() == cls])
        if len(units) < 2:
            continue
        k = min(len(units) - 1, max(1, int(round(fraction * len(units)))))
        val_units.extend(rng.permutation(units)[:k].tolist())
    in_val = key.isin(val_units).to_numpy()
    ids = seqs["sequence_id"].to_numpy()
    return ids[~in_val], ids[in_val], unit


# ------------------------------------------------------------------------- operating point
@dataclass(frozen=True)
class OperatingRule:
    """How the threshold is chosen: ``kind`` "recall" / "precision" (target in [0, 1]) or
    "fixed" (the threshold itself)."""

    kind: str = "recall"
    value: float = 0.95

    def __str__(self) -> str:
        return {"recall": f"highest threshold with sequence recall >= {self.value:g}",
                "precision": f"lowest threshold with sequence precision >= {self.value:g}",
                "fixed": f"fixed threshold {self.value:g}"}[self.kind]


DEFAULT_RULE = OperatingRule("recall", 0.95)


def parse_rule(text: str) -> OperatingRule:
    """``"recall=0.95"``, ``"precision=0.9"``, ``"fixed=0.86"`` (``:`` also accepted)."""
    kind, sep, val = str(text).replace(":", "=").partition("=")
    kind = kind.strip().lower()
    if kind not in ("recall", "precision", "fixed") or not sep:
        raise ValueError(f"operating point {text!r}: write recall=R, precision=P or fixed=T "
                         "(e.g. recall=0.95, the default, or fixed=0.86, the paper's)")
    try:
        v = float(val)
    except ValueError:
        raise ValueError(f"operating point {text!r}: {val!r} is not a number") from None
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"operating point {text!r}: {v} is not in [0, 1]")
    return OperatingRule(kind, v)


def choose_operating_point(pred: pd.DataFrame, sequences: pd.DataFrame,
                           rule: OperatingRule | str = DEFAULT_RULE, *,
                           score: str = "proba") -> dict:
    """The threshold by ``rule`` on held-out predictions, and the sequence-level metrics there.

    Uses the irreversible decision of :func:`intent.evaluate.sequence_metrics` (a sequence is
    positive once its probability exceeds the threshold) on its 0.005 grid. Returns a JSON-able
    dict: ``threshold, rule, rule_kind, rule_value, target_met`` (False when no threshold meets
    a precision target: then the threshold of highest precision is taken), ``precision, recall,
    fpr, advance_time_s, advance_before_entry_s, n_sequences, n_positive, sequence_auroc``.
    """
    # evaluate is a later stage than models and imports them: imported on use (no cycle)
    from ..evaluate import sequence_metrics

    rule = parse_rule(rule) if isinstance(rule, str) else rule
    sm = sequence_metrics(pred, sequences, score=score)
    c = sm.curve
    met = True
    if rule.kind == "fixed":
        thr = float(rule.value)
        row = sequence_metrics(pred, sequences, [thr], score=score).curve.iloc[0]
    else:
        if rule.kind == "recall":
            row = sm.at_recall(rule.value)       # highest threshold with recall >= target
            if not row:      # cannot happen unless no positive: threshold 0 has recall 1
                raise ValueError("no threshold reaches the recall target: the held-out "
                                 "sequences hold no interaction")
        else:
            ok = c[c["precision"].to_numpy(float) >= rule.value - 1e-12]
            if len(ok):
                row = ok.iloc[0]                 # lowest threshold with precision >= target
            else:
                met = False
                row = c.iloc[int(np.nanargmax(c["precision"].to_numpy(float)))]
        thr = float(row["threshold"])
    tab = sequences.set_index("sequence_id")["label"].reindex(pred["sequence_id"].unique())
    return {
        "threshold": thr, "rule": str(rule), "rule_kind": rule.kind,
        "rule_value": float(rule.value), "target_met": bool(met),
        "precision": _num(row["precision"]), "recall": _num(row["tpr"]),
        "fpr": _num(row["fpr"]), "advance_time_s": _num(row["advance_time_s"]),
        "advance_before_entry_s": _num(row["advance_before_entry_s"]),
        "n_sequences": int(len(tab)), "n_positive": int(np.nansum(tab.to_numpy())),
        "sequence_auroc": _num(sm.auroc),
    }


def calibrate_and_choose(bundle, val, rule: OperatingRule | str = DEFAULT_RULE,
                         calibration: str | None = "isotonic") -> dict:
    """On held-out ``val`` (a `LabelledData`): fit ``calibration`` (None / "none": keep raw)
    to ``bundle``'s probabilities, store it in ``bundle.metadata["calibration"]``, then choose
    the threshold by ``rule`` on the calibrated probabilities and store it in
    ``bundle.metadata["operating_point"]``. Returns the operating point. The threshold is chosen
    on the same samples the calibration was fitted on (calibration is monotone: it changes the
    scale of the threshold, not which sequences cross it, apart from ties)."""
    # evaluate is a later stage than models and imports them: imported on use (no cycle)
    from ..evaluate import predictions_frame

    bundle.metadata.pop("calibration", None)
    if calibration not in (None, "none"):
        raw = predictions_frame(val, bundle.predict_proba(val.samples))
        bundle.metadata["calibration"] = fit_calibration(raw, calibration).to_dict()
    pred = predictions_frame(val, bundle.predict_proba(val.samples))
    op = choose_operating_point(pred, val.sequences, rule)
    bundle.metadata["operating_point"] = op
    return op
