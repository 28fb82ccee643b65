"""Operating point chosen at training time, on held-out training sequences.

A robot needs one number to act on: the probability at or above which it engages. The paper
picked 0.86 for its information robot (sec. 4.2.2); a model trained on another scenario has
other probabilities, so the threshold is chosen for *each* model, on sequences of its training
data it was not fitted on, by a stated rule, and written into the model file with the
validation precision, recall, false-positive rate and advance time it gives.

* :func:`validation_split` -- an internal validation split of the training data, by person when
  a ``person`` column exists (no person on both sides), else by sequence.
* :func:`choose_operating_point` -- the threshold by a rule: ``recall`` (highest threshold with
  sequence recall >= target; default 0.95), ``precision`` (lowest threshold with sequence
  precision >= target, i.e. the most recall at that precision) or ``fixed`` (a given value, e.g.
  the paper's 0.86), with the sequence-level metrics of :func:`intent.evaluate.sequence_metrics`
  there.
* :func:`calibrate_and_choose` -- both, on a model bundle: the calibration
  (:mod:`intent.models.calibration`) and the threshold, into its metadata.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..models.calibration import finite_or_none, fit_calibration
from .amoc import People, budget_threshold, deployment_figures
from .anticipation import ARRIVAL_FIGURES, arrival_decisions
from .metrics import predictions_frame, sequence_metrics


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
                "false_alarms": f"lowest threshold with at most {self.value:g} of the "
                                "passers-by alarmed",
                "fixed": f"fixed threshold {self.value:g}"}[self.kind]


DEFAULT_RULE = OperatingRule("recall", 0.95)


def parse_rule(text: str) -> OperatingRule:
    """``"recall=0.95"``, ``"precision=0.9"``, ``"false_alarms=0.1"`` (at most that share of
    the passers-by alarmed), ``"fixed=0.86"`` (``:`` also accepted)."""
    kind, sep, val = str(text).replace(":", "=").partition("=")
    kind = kind.strip().lower()
    if kind not in ("recall", "precision", "false_alarms", "fixed") or not sep:
        raise ValueError(f"operating point {text!r}: write recall=R, precision=P, "
                         "false_alarms=F or fixed=T (e.g. recall=0.95, the default, "
                         "false_alarms=0.1, or fixed=0.86, the paper's)")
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
    fpr, advance_time_s, advance_before_entry_s, n_sequences, n_positive, sequence_auroc`` and,
    in arrival terms (:func:`intent.evaluate.anticipation.arrival_decisions`: arrival = the first
    sample within 1 m), ``n_decided_before_arrival, share_decided_before_arrival`` (of all
    interactions), ``median_distance_at_decision_m, distance_at_decision_range_m`` (metres) and
    ``median_advance_before_arrival_s`` (seconds; negative: decided after arriving).
    """

    rule = parse_rule(rule) if isinstance(rule, str) else rule
    sm = sequence_metrics(pred, sequences, score=score)
    c = sm.curve
    met = True
    if rule.kind in ("fixed", "false_alarms"):
        thr = float(rule.value) if rule.kind == "fixed" else _false_alarm_threshold(
            pred, sequences, rule.value, score)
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
    arr = arrival_decisions(pred, sequences, thr, score=score)
    return {
        "threshold": thr, "rule": str(rule), "rule_kind": rule.kind,
        "rule_value": float(rule.value), "target_met": bool(met),
        "precision": finite_or_none(row["precision"]), "recall": finite_or_none(row["tpr"]),
        "fpr": finite_or_none(row["fpr"]), "advance_time_s": finite_or_none(row["advance_time_s"]),
        "advance_before_entry_s": finite_or_none(row["advance_before_entry_s"]),
        "n_sequences": int(len(tab)), "n_positive": int(np.nansum(tab.to_numpy())),
        "sequence_auroc": finite_or_none(sm.auroc),
        **{k: arr[k] for k in ARRIVAL_FIGURES},
        "deployment": deployment_figures(pred, sequences, thr, score=score),
    }


def _false_alarm_threshold(pred, sequences, budget: float, score: str) -> float:
    """The lowest threshold with at most ``budget`` of the passers-by of ``pred`` alarmed."""
    people = People(pred, sequences)
    th = budget_threshold(people.whole_max(people.scores(pred, score))[people.label == 0],
                          budget)
    if th is None:
        raise ValueError("false_alarms: the held-out sequences hold no passer-by to count "
                         "false alarms on")
    return th


def calibrate_and_choose(bundle, val, rule: OperatingRule | str = DEFAULT_RULE,
                         calibration: str | None = "isotonic") -> dict:
    """On held-out ``val`` (a `LabelledData`): fit ``calibration`` (None / "none": keep raw)
    to ``bundle``'s probabilities, store it in ``bundle.metadata["calibration"]``, then choose
    the threshold by ``rule`` on the calibrated probabilities and store it in
    ``bundle.metadata["operating_point"]``. Returns the operating point. The threshold is chosen
    on the same samples the calibration was fitted on (calibration is monotone: it changes the
    scale of the threshold, not which sequences cross it, apart from ties)."""

    bundle.metadata.pop("calibration", None)
    if calibration not in (None, "none"):
        raw = predictions_frame(val, bundle.predict_proba(val.samples))
        bundle.metadata["calibration"] = fit_calibration(raw, calibration).to_dict()
    pred = predictions_frame(val, bundle.predict_proba(val.samples))
    op = choose_operating_point(pred, val.sequences, rule)
    bundle.metadata["operating_point"] = op
    return op
