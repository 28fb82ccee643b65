"""The claims read as a robot meets people (04, 06): the interaction detected more than 3 s
before the person arrives, on the anticipation records of :mod:`intent.evaluate.amoc` (matched
AUROC and the share detected at 10 % false alarms), against the six anticipation controls and
the model on distance alone."""
from __future__ import annotations

from .base import MARGIN, ClaimRow, fmt, get_at, num


#: the lead of the new claims: "detected more than 3 s in advance", before arrival
THREE_S = 3.0
#: fewer interacting people in the matched windows: no verdict (the records' ``enough``)
MIN_LEAD_POSITIVES = 10
#: the anticipation controls a model must beat (intent.evaluate.forecasts), beside chance and
#: the model on distance alone
_ANTICIPATION_CONTROLS = ("random", "elapsed", "closest_fixed", "cv_min_distance", "heading",
                          "entry_position")
#: the controls that know nothing of intention: a rule they pass (beating every other control
#: by the margin) says the figure itself favours them, and the claim is not informative
_CHANCE_LIKE = ("random", "elapsed")
#: the two figures of the rule: the matched AUROC (chance 0.5) and the share detected at the
#: 10 % false-alarm budget (a deployment figure)
_FIGURES = (("auroc_matched", "matched AUROC"), ("detected_at_fa10", "detected at 10% FA"))


def _meeting_records(heads, nb, place, horizon):
    """``predictor -> record`` of the notebook's anticipation records at ``horizon`` (s) for
    ``place`` (None: the notebook's only place)."""
    recs = get_at(heads, nb, "anticipation")
    if not isinstance(recs, list):
        return {}
    return {r.get("predictor"): r for r in recs if isinstance(r, dict)
            and num(r.get("horizon_s")) == horizon and (place is None or r.get("place") == place)}


def _beats(rec, rivals) -> tuple[bool, float, str]:
    """Whether ``rec`` beats every rival (and chance: 0.5 for the AUROC) by :data:`MARGIN` on
    both figures; the smaller gap; a text."""
    gaps, parts = [], []
    for key, label in _FIGURES:
        v = num(rec.get(key))
        floor = 0.5 if key == "auroc_matched" else 0.0
        top = max([floor] + [x for x in (num(r.get(key)) for r in rivals) if x is not None])
        gap = (v - top) if v is not None else -1.0
        gaps.append(gap)
        parts.append(f"{label} {fmt(v)} ({gap:+.3f})")
    return min(gaps) >= MARGIN, min(gaps), "; ".join(parts)


def _c_ahead_of_arrival(heads, cid, where, nb, place, model_key):
    c = ClaimRow(cid, f"{where}: the interaction is detected more than {THREE_S:g} s before the "
               "person arrives (as the robot meets people)", nb,
               "detected more than 3 s in advance (abstract, sec. 4.3), read as an alarm at least "
               "3 s before the person first comes within 1 m",
               f"every person scored at every sample; at h = {THREE_S:g} s (at least "
               f"{MIN_LEAD_POSITIVES} interacting people in the 2 s matched windows), the model's "
               "matched AUROC above chance (0.5) and its share detected at 10 % false alarms "
               "above those of random, elapsed, the closest approach so far, the "
               "constant-velocity closest approach, the heading, the entry position and the "
               f"model on distance alone, each by at least {MARGIN}", tolerance=MARGIN,
               kind="better than")
    recs = _meeting_records(heads, nb, place, THREE_S)
    label = model_key if place else (get_at(heads, nb, "model_label") or model_key)
    m = recs.get(label)
    if m is None:
        return c.missing("needs the anticipation records of the model (as the robot meets "
                         "people)")
    n_pos = int(num(m.get("n_interacting")) or 0)
    if not m.get("enough") or n_pos < MIN_LEAD_POSITIVES:
        return c.missing(
            f"only {n_pos} interacting people are seen {THREE_S + 2:g} s before they arrive "
            f"({int(num(m.get('n_interacting_left_out')) or 0)} left out): the tracker's "
            "reach, not the model, decides this")
    f1 = label.rsplit("_", 1)[0] + "_f1"
    names = [n for n in (*_ANTICIPATION_CONTROLS, f1) if n != label]
    if any(n not in recs for n in names):
        return c.missing("needs every control's record at 3 s: missing " + ", ".join(
            n for n in names if n not in recs))
    gone = [f"{n}'s {key}" for n in (label, *names) for key, _ in _FIGURES
            if num(recs[n].get(key)) is None]
    if gone:
        return c.missing("needs both figures of every record at 3 s: missing " + ", ".join(gone))
    ok, gap, text = _beats(m, [recs[n] for n in names])
    for n in _CHANCE_LIKE:
        h2, g2, t2 = _beats(recs[n], [recs[k] for k in names if k != n])
        c.control(f"{n} in place of the model", num(recs[n].get("auroc_matched")), h2, t2)
    return c.done(gap, f"{label}: {text} at {THREE_S:g} s before arrival ({n_pos} interacting, "
                  f"{int(num(m.get('n_passers')) or 0)} passers-by); " + "; ".join(
                      f"{k.replace('_', ' ')} {fmt(num(recs[k].get('auroc_matched')))} / "
                      f"{fmt(num(recs[k].get('detected_at_fa10')))}" for k in names), ok)


def c_coffee_ahead(heads):
    return _c_ahead_of_arrival(heads, "19a", "Coffee", "04-sequence-level", None, "lstm_f5")


def c_waiter_ahead(heads):
    return _c_ahead_of_arrival(heads, "19b", "Waiter robot", "06-robot-scenarios", "waiter",
                               "lstm_f5")


def c_info_ahead(heads):
    return _c_ahead_of_arrival(heads, "19c", "Info robot (transfer)", "06-robot-scenarios",
                               "info", "lstm_f5")


for _fn in (c_coffee_ahead, c_waiter_ahead, c_info_ahead):
    _fn.on_anticipation_view = True
