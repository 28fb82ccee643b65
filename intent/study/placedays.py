"""A robot arriving at a new real place, day by day (report 09): what its own recordings add to
a predictor trained elsewhere, and what data would close the gap to the training-free forecasts.

Each place's recording (segmented within its visible radius, :mod:`intent.study.realmeeting`)
is cut into time slices in recording order (:func:`intent.evaluate.day_groups`). The last
:data:`TEST_DAYS` slices are the *test days*: the people first seen there (every sequence of
theirs) are scored, the same people for every predictor. The first :data:`TRAIN_DAYS` slices
are the days the robot collects, self-labelled by the place's own rule: after d days it
retrains the anticipators (:data:`DAY_MODELS`, on the 2 s-ahead target of
:func:`intent.label.horizon_target`) on the sequences of those days (by the sequence's own
slice: nothing recorded later trains them) alone (``here``) and pooled with the other real
places (``elsewhere + here``; with d = 0 the robot's first day is the transferred model).
Each is compared with the best training-free control of the test days (:data:`DAY_RIVALS`:
the place prior ``entry_position`` would have to be fitted on the test people, so it is not
one of them) by the paired person-bootstrap difference of matched AUROC at 2 s
(:func:`intent.evaluate.paired.paired_difference`, one place). The rival is the best of them
on the test people, which favours the control.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..label import concat_labelled, horizon_target
from . import meeting
from .realmeeting import AHEAD_S, POOLED_LEVEL, RIVALS, best_rival, anticipator_name

#: the slices the robot collects, in time order, and the slices it is scored on after them
TRAIN_DAYS = 3
TEST_DAYS = 2
#: the anticipators retrained each day: (model, feature set, trained with the other places)
DAY_MODELS = (("hgb", "fa", True), ("hgb", "f3a", False), ("hgb", "fa", False))
#: the controls a retrained anticipator is compared with on the test days: the training-free
#: ones (the place prior would be fitted on the test people themselves)
DAY_RIVALS = tuple(c for c in RIVALS if c != "entry_position")
#: the predictors the closing sentences read, named before any result: the trees on the
#: cues from the other places (positions belong to one place), on the cues and the position in
#: place, and on the cues from the other places with every collected day
NAMED = {"transfer": anticipator_name("hgb", "fa") + " from the other places",
         "in_place": anticipator_name("hgb", "f3a")}


def person_days(lab, n_slices: int) -> pd.Series:
    """Sequence id -> slice 0..n_slices-1 in time order (:func:`intent.evaluate.day_groups`),
    every sequence of a person (``person`` column, else the sequence) in the slice of the
    person's first one."""
    day = ev.day_groups(lab, n_slices)
    seqs = lab.sequences.set_index("sequence_id")
    who = seqs["person"] if "person" in seqs else pd.Series(seqs.index, index=seqs.index)
    first = day.groupby(who.reindex(day.index).to_numpy()).transform("min")
    return first.rename("day")


def day_name(model: str, feature_set: str, elsewhere: bool, days: int) -> str:
    base = anticipator_name(model, feature_set, AHEAD_S)
    return f"{base} from {'elsewhere + ' if elsewhere else ''}{days} days here"


def _who(lab) -> str:
    return "person" if "person" in lab.sequences else "sequence_id"


def _interacting(lab) -> int:
    return int(lab.sequences.groupby(_who(lab))["label"].max().sum()) if len(lab.sequences) \
        else 0


def day_splits(lab, train_days: int = TRAIN_DAYS, test_days: int = TEST_DAYS) -> tuple:
    """``(test ids, [ids collected after 0 .. train_days days])``: the test people are those
    first seen in the last ``test_days`` slices (every sequence of theirs); after d days the
    robot has the sequences whose own slice is before d (a person first seen earlier but
    seen again in the test period keeps that later sequence out of every side: counted in
    ``unused``)."""
    n = train_days + test_days
    first, own = person_days(lab, n), ev.day_groups(lab, n)
    test = first.index[first >= train_days]
    collected = [own.index[own < d] for d in range(train_days + 1)]
    unused = int(((own >= train_days) & (first < train_days)).sum())
    return test, collected, unused


def days_at_place(run, measured: dict, pairs: list, *, seed: int = 0,
                  train_days: int = TRAIN_DAYS, test_days: int = TEST_DAYS) -> dict:
    """Per studied place: the test days' measurement (:func:`intent.study.meeting.measure`,
    setting ``days``) of :data:`DAY_MODELS` after 0..``train_days`` collected days, and
    ``collected``: days -> interacting people and people collected by then. ``measured``:
    place -> :func:`intent.study.realmeeting.place_measurement`; ``pairs``: the (train, test)
    place pairs of the transfer (the other places of a place)."""
    out = {}
    for b, v in measured.items():
        lab = v["data"].labelled
        if lab.sequences[_who(lab)].nunique() < train_days + test_days:
            continue
        test_ids, have, unused = day_splits(lab, train_days, test_days)
        test = lab.subset(test_ids)
        target = horizon_target(lab, AHEAD_S)
        others = {a: horizon_target(measured[a]["data"].labelled, AHEAD_S)
                  for a in dict.fromkeys(a for a, t in pairs if t == b)}
        preds, collected = {}, {}
        for d, ids in enumerate(have):
            here = target.subset(ids)
            collected[d] = {"interacting": _interacting(here),
                            "people": int(here.sequences[_who(here)].nunique())}
            for m, fs, elsewhere in DAY_MODELS:
                if elsewhere and not others or not elsewhere and d == 0:
                    continue
                parts = {**(others if elsewhere else {}), **({b: here} if d else {})}
                preds[day_name(m, fs, elsewhere, d)] = ev.fit_predict(
                    run.model(m), concat_labelled(parts), test, fs, seed=seed)
        out[b] = {"measurement": meeting.measure(test, preds, place=b, source="real",
                                                 setting="days", n_boot=run.setting("n_boot"),
                                                 seed=seed, n_folds=run.setting("n_folds")),
                  "collected": collected, "train_days": train_days, "test_days": test_days,
                  "unused_sequences": unused}
    return out


def _versus(m: dict, name: str, rival: str, *, n_boot: int, seed: int) -> dict | None:
    from ..evaluate.paired import paired_difference

    a, b = m["maxima"].get(name), m["maxima"].get(rival)
    if a is None or b is None or not (0 < a["label"].sum() < len(a["label"])):
        return None
    return paired_difference({"p": (a, b)}, n_boot=n_boot, seed=seed, level=POOLED_LEVEL)


def days_table(days: dict, *, n_boot: int = 1000, seed: int = 0) -> pd.DataFrame:
    """One row per place, predictor and collected days: the interacting people collected by
    then, matched AUROC at 2 s on the test days with its interval, the share detected at 10 %
    false alarms, and the paired difference against the best control of the test days (90 %
    interval; ``above 0`` decides, only where the test days hold ``enough`` people: one
    one-sided call per row, not corrected across the rows)."""
    rows = []
    for b, v in days.items():
        m = v["measurement"]
        recs = [r for r in m["records"] if r["horizon_s"] == AHEAD_S]
        rival = best_rival(m["records"], b, DAY_RIVALS, enough=False)
        for r in recs:
            if r["setting"] != "days" and r["predictor"] != rival:
                continue
            d = int(r["predictor"].rsplit(" days here", 1)[0].rsplit(" ", 1)[-1]) \
                if r["setting"] == "days" else None
            vs = None if rival is None or r["predictor"] == rival else _versus(
                m, r["predictor"], rival, n_boot=n_boot, seed=seed)
            ci = r.get("auroc_ci") or [None, None]
            rows.append({"place": b, "predictor": r["predictor"], "days here": d,
                         "interacting collected": None if d is None
                         else v["collected"][d]["interacting"],
                         "matched AUROC": r["auroc_matched"], "CI low": ci[0], "CI high": ci[1],
                         "detected at 10% FA": r["detected_at_fa10"],
                         "vs": None if vs is None else rival,
                         "difference": None if vs is None else vs["difference"],
                         "90% interval": None if vs is None or vs["interval"] is None
                         else f"[{vs['interval'][0]:.3f}, {vs['interval'][1]:.3f}]",
                         "above 0": None if vs is None or vs["interval"] is None
                         or not r["enough"] else vs["interval"][0] > 0,
                         "test interacting / passers": f"{r['n_interacting']} / {r['n_passers']}",
                         "enough": r["enough"]})
    if not rows:
        return pd.DataFrame({"note": ["no place with enough people for the days"]})
    out = pd.DataFrame(rows)
    for c in ("days here", "interacting collected"):
        out[c] = out[c].astype("Int64")
    return out.set_index(["place", "predictor"])


def _span(iv) -> str:
    return "(no interval)" if iv is None else f"[{iv[0]:+.3f}, {iv[1]:+.3f}]"


def needed_people(diff: float, interval, n: int) -> int | None:
    """Interacting people in the windows at which the interval's lower end would reach 0:
    the distance from ``diff`` down to the lower end shrinks as 1 / sqrt(n) (passers-by
    growing in proportion), so it clears 0 from n * ((diff - low) / diff)^2 on. None when
    ``diff`` <= 0 (more people to score narrow the interval around a point at or below 0:
    they cannot clear it) or without an interval."""
    if interval is None or diff <= 0:
        return None
    return int(np.ceil(n * ((diff - interval[0]) / diff) ** 2))


def _row(rows: list, name: str, place: str) -> dict | None:
    return next((r for r in rows if r["predictor"] == name and place in r["per_place"]), None)


def _days_sentence(days_tab: pd.DataFrame, place: str, train_days: int) -> str:
    name = day_name("hgb", "fa", True, train_days)
    if "days here" not in days_tab or (place, name) not in days_tab.index:
        return ""
    b = days_tab.loc[(place, name)]
    if pd.isna(b["matched AUROC"]) or pd.isna(b["difference"]):
        return ""
    enough = "" if b["enough"] else " (too few interacting people there for a verdict)"
    return (f" On its last {TEST_DAYS} slices, {name} ({int(b['interacting collected'])} "
            f"interacting people of its own) reads {b['matched AUROC']:.3f}, "
            f"{b['difference']:+.3f} {b['90% interval']} against {b['vs']}{enough}.")


def _in_place_sentence(ip: dict, name: str, n: int, n_folds: int) -> str:
    iv = ip.get("interval")
    s = (f" Trained in place (out of fold: on {n_folds - 1} in {n_folds} of the place's "
         f"people), {name} is {ip['difference']:+.3f} {_span(iv)}:")
    if iv is None:
        return s + " no interval (too few replicates with both classes)."
    if iv[0] > 0:
        return s + " the place's own recordings close the gap."
    need = needed_people(ip["difference"], iv, n)
    if need is not None:
        return s + (f" above 0 on the point, not on the interval; at that difference about "
                    f"{need} interacting people in the 2 s windows (here {n}; passers-by in "
                    "proportion) would clear it.")
    return s + (" more people to score would narrow the interval around a point at or below "
                "0, not clear it; whether more training days help is the days table's "
                "question.")


def closing_lines(pooled: dict, days_tab: pd.DataFrame, measured: dict, *, n_folds: int,
                  train_days: int = TRAIN_DAYS) -> list[str]:
    """Per place of the pooled rule (:func:`intent.study.realmeeting.pooled_difference`),
    sentences computed from it and from :func:`days_table` for the predictors of
    :data:`NAMED` (named before any result; the tables hold the others): by how much the
    trees trained on the other places miss (or beat) the place's best control, with the 90 %
    interval; what the place's own data give in place (out of fold) and after the collected
    days; and what data would close the gap (:func:`needed_people`)."""
    out, rows = [], pooled.get("rows") or []
    for p in pooled.get("places") or []:
        t = _row(rows, NAMED["transfer"], p)
        if t is None:
            continue
        tp = t["per_place"][p]
        s = (f"{p}: trained on the other places, {t['predictor']} is {tp['difference']:+.3f} "
             f"{_span(tp.get('interval'))} against {tp['vs']} (matched AUROC at 2 s, paired "
             "person bootstrap).")
        i = _row(rows, NAMED["in_place"], p)
        if i is not None:
            ip = i["per_place"][p]
            n = int(np.sum(measured[p]["measurement"]["maxima"][ip["vs"]]["label"]))
            s += _in_place_sentence(ip, i["predictor"], n, n_folds)
        out.append(s + _days_sentence(days_tab, p, train_days))
    return out or ["No place holds enough interacting people in its 2 s windows for the rule."]


def headline(measured: dict, transferred: dict, from_sim: dict, pooled: dict,
             days_tab: pd.DataFrame, closing: list, skipped: str | None = None) -> dict:
    """Headline of 09-anticipation: every anticipation record of the real places
    (:func:`intent.study.realmeeting.records`), the pooled rule, the days table as records,
    the closing sentences and the summary lines."""
    from .realmeeting import records, summary_lines

    recs = records(measured, transferred, from_sim)
    days = ([] if "note" in days_tab else
            [{k: (None if isinstance(v, float) and np.isnan(v) else v) for k, v in r.items()}
             for r in days_tab.reset_index().to_dict("records")])
    summary = {"skipped": skipped} if skipped else summary_lines(recs)
    return {"places": sorted(measured), "anticipation": recs, "anticipation_pooled": pooled,
            "days_at_place": days, "closing": list(closing), "skipped": skipped,
            "summary": summary}


__all__ = ["TRAIN_DAYS", "TEST_DAYS", "DAY_MODELS", "person_days", "day_name", "days_at_place",
           "days_table", "needed_people", "closing_lines", "day_splits", "DAY_RIVALS", "NAMED",
           "headline"]
