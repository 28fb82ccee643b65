"""A robot arriving at a new real place, day by day (report 09): what its own recordings add to
a predictor trained elsewhere, and what data would close the gap to the training-free forecasts.

Each place's recording (segmented within its visible radius, :mod:`intent.study.realmeeting`)
is cut into time slices in recording order (:func:`intent.evaluate.day_groups`; a person
belongs to the slice of their first sequence, so nobody is on both sides). The last
:data:`TEST_DAYS` slices are the *test days*: every predictor is scored on the same people
there. The first :data:`TRAIN_DAYS` slices are the days the robot collects, self-labelled by
the place's own rule: after d days it retrains the anticipators (:data:`DAY_MODELS`, on the
2 s-ahead target of :func:`intent.label.horizon_target`) on them alone (``here``) and on the
other real places pooled with them (``elsewhere + here``; with d = 0 the robot's first day is
the transferred model). The controls are scored on the test days' people, and each predictor
is compared with the best of them there by the paired person-bootstrap difference of matched
AUROC at 2 s (:func:`intent.evaluate.paired.paired_difference`, one place).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import evaluate as ev
from ..label import concat_labelled, horizon_target
from . import meeting
from .realmeeting import AHEAD_S, POOLED_LEVEL, best_rival, anticipator_name

#: the slices the robot collects, in time order, and the slices it is scored on after them
TRAIN_DAYS = 3
TEST_DAYS = 2
#: the anticipators retrained each day: (model, feature set, trained with the other places)
DAY_MODELS = (("hgb", "fa", True), ("hgb", "f3a", False), ("hgb", "fa", False))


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


def _interacting(lab) -> int:
    return int(lab.sequences.groupby("person" if "person" in lab.sequences else "sequence_id")
               ["label"].max().sum()) if len(lab.sequences) else 0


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
        if lab.sequences["person"].nunique() < train_days + test_days:
            continue
        day = person_days(lab, train_days + test_days)
        test = lab.subset(day.index[day >= train_days])
        target = horizon_target(lab, AHEAD_S)
        others = {a: horizon_target(measured[a]["data"].labelled, AHEAD_S)
                  for a in dict.fromkeys(a for a, t in pairs if t == b)}
        preds, collected = {}, {}
        for d in range(train_days + 1):
            here = target.subset(day.index[day < d])
            collected[d] = {"interacting": _interacting(here),
                            "people": int(here.sequences["person"].nunique())}
            for m, fs, elsewhere in DAY_MODELS:
                if elsewhere and not others or not elsewhere and d == 0:
                    continue
                parts = {**(others if elsewhere else {}), **({b: here} if d else {})}
                train = concat_labelled(parts)
                preds[day_name(m, fs, elsewhere, d)] = ev.fit_predict(
                    run.model(m), train, test, fs, seed=seed)
        out[b] = {"measurement": meeting.measure(test, preds, place=b, source="real",
                                                 setting="days", n_boot=run.setting("n_boot"),
                                                 seed=seed, n_folds=run.setting("n_folds")),
                  "collected": collected, "train_days": train_days, "test_days": test_days}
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
    interval; ``above 0`` decides, only where the test days hold ``enough`` people)."""
    rows = []
    for b, v in days.items():
        m = v["measurement"]
        recs = [r for r in m["records"] if r["horizon_s"] == AHEAD_S]
        rival = best_rival(m["records"], b, enough=False)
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
    return pd.DataFrame(rows).set_index(["place", "predictor"])


def _span(iv) -> str:
    return "(no interval)" if iv is None else f"[{iv[0]:+.3f}, {iv[1]:+.3f}]"


def needed_people(diff: float, interval, n: int) -> int | None:
    """Interacting people in the windows at which an interval of this width (it narrows as
    1 / sqrt(n)) would lie above 0 around ``diff``; None when ``diff`` <= 0 (more of the same
    data narrows the interval around a point at or below 0: it cannot clear it)."""
    if interval is None or diff <= 0:
        return None
    half = (interval[1] - interval[0]) / 2
    return int(np.ceil(n * (half / diff) ** 2))


def _best_of(rows: list, kind: str, place: str) -> dict | None:
    mine = [r for r in rows if r["kind"] == kind and place in r["per_place"]]
    return max(mine, key=lambda r: r["per_place"][place]["difference"]) if mine else None


def _days_sentence(days_tab: pd.DataFrame, place: str) -> str:
    if "days here" not in days_tab or place not in days_tab.index.get_level_values(0):
        return ""
    d = days_tab.loc[place]
    d = d[d["days here"].notna() & d["matched AUROC"].notna() & d["difference"].notna()]
    if not len(d):
        return ""
    last = d[d["days here"] == d["days here"].max()]
    b = last.loc[last["matched AUROC"].idxmax()]
    return (f" On its last days, after {int(b['days here'])} collected days "
            f"({int(b['interacting collected'])} interacting people), the best retrained "
            f"anticipator ({b.name}) reads {b['matched AUROC']:.3f}, {b['difference']:+.3f} "
            f"{b['90% interval']} against {b['vs']}.")


def closing_lines(pooled: dict, days_tab: pd.DataFrame, measured: dict, *,
                  n_folds: int) -> list[str]:
    """Per place of the pooled rule (:func:`intent.study.realmeeting.pooled_difference`),
    sentences computed from it and from :func:`days_table`: by how much the best anticipator
    trained on the other places misses (or beats) the place's best control, with its 90 %
    interval; what the place's own data give in place (out of fold) and over the days; and
    what data would close the gap (:func:`needed_people`)."""
    out, rows = [], pooled.get("rows") or []
    for p in pooled.get("places") or []:
        t = _best_of(rows, "anticipator", p)
        if t is None:
            continue
        tp = t["per_place"][p]
        s = (f"{p}: trained on the other places, the best anticipator ({t['predictor']}) is "
             f"{tp['difference']:+.3f} {_span(tp.get('interval'))} against {tp['vs']} "
             "(matched AUROC at 2 s, paired person bootstrap).")
        i = _best_of(rows, "anticipator (in place)", p)
        if i is not None:
            ip = i["per_place"][p]
            n = int(np.sum(measured[p]["measurement"]["maxima"][ip["vs"]]["label"]))
            need = needed_people(ip["difference"], ip.get("interval"), n)
            s += (f" Trained in place (out of fold: on {n_folds - 1} in {n_folds} of the "
                  f"place's people), {i['predictor']} is {ip['difference']:+.3f} "
                  f"{_span(ip.get('interval'))}:")
            if ip.get("interval") and ip["interval"][0] > 0:
                s += " the place's own recordings close the gap."
            elif need is not None:
                s += (f" above 0 on the point, not on the interval; at that difference about "
                      f"{need} interacting people in the 2 s windows (here {n}) would clear it.")
            else:
                s += (" more of the same data would narrow the interval around a point at or "
                      "below 0, not clear it: cues the predictor does not have are needed.")
        out.append(s + _days_sentence(days_tab, p))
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
           "days_table", "needed_people", "closing_lines",
           "headline"]
