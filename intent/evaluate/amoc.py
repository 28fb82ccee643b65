"""Anticipation as a robot meets people: lead time against false alarms per passer-by.

The measurement is the activity-monitoring operating characteristic (AMOC; Fawcett and Provost
1999, used for early event detection by Hoai and De la Torre 2014). One *person* here is one
sequence: a pass through the area the robot sees, scored at every sample, causally.

Arrival (s)
    an interacting person's first sample within the interaction radius (at the latest their
    interaction: :func:`intent.evaluate.anticipation.arrival_times`).
Alarm at threshold theta
    a person's first sample with score strictly above theta.
Detected at horizon h (s)
    an interacting person whose alarm comes at least h s before arrival; the lead is arrival
    minus alarm. The denominator holds every interacting person seen at least h s before
    arrival (first sample <= arrival - h); the others are left out and counted.
False alarm
    a person who does not interact and has any sample of their whole visible track above theta.

Sweeping theta gives the AMOC curve (:func:`amoc_curve`): the detected share against the share
of passers-by with a false alarm, per horizon. :func:`detection_at_budget` reads it at the
threshold where at most ``budget`` (10 %) of the passers-by get an alarm: ``detected_at_fa10``,
``median_lead_s`` and the false alarms per hour of recording at that threshold.

A ranking figure whose chance level is 0.5 (:func:`matched_windows`): every person's score is
the maximum over a window of the same length W (s): ending at arrival - h for an interacting
person, ending at a seeded time drawn uniformly between first sight + W and the last sample for
the others. Interacting people seen less than W + h s before arrival and passers-by seen less
than W s are left out and counted. A window is half-open, (end - W, end], so it holds W x rate
samples wherever its end falls on the sample grid: random scores rank those windows at 0.5 in
expectation (the same number of samples on both sides); the maximum of a view cut at arrival - h for positives
and kept whole for negatives does not (:func:`cut_view_auroc` keeps that biased figure for the
test that shows it). A record with fewer than :data:`MIN_INTERACTING` interacting people in its
windows is marked ``enough: false`` and decides nothing.

Units: seconds, metres.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .anticipation import arrival_times
from .bootstrap import resampling_units, sorted_quantile
from .roc import roc_auc

#: the horizons of the records, seconds before arrival
HORIZONS_S = (0.0, 1.0, 2.0, 3.0, 5.0)
#: the length of the matched windows, seconds
WINDOW_S = 2.0
#: the false-alarm budget of the headline: at most this share of passers-by get an alarm
FA_BUDGET = 0.10
#: a record with fewer interacting people in its windows decides nothing
MIN_INTERACTING = 10
#: seeded draws the random control's figures are averaged over
N_RANDOM_DRAWS = 100
#: float slack of the time comparisons, seconds (samples are on a 0.1 s grid)
_EPS_S = 1e-6


class People:
    """The persons of a predictions frame, with the per-sample arrays sorted by person and
    time: ``ids``, ``label`` (0/1), ``t_first``, ``t_last``, ``t_arrival`` (s; NaN for the
    passers-by), ``unit`` (the bootstrap unit: the person id where the frame has one), ``fold``
    (or None), and per sample ``t``, ``start``/``stop`` (slices of each person's samples)."""

    def __init__(self, pred: pd.DataFrame, sequences: pd.DataFrame | None = None, *,
                 radius_m: float | None = None):
        kw = {} if radius_m is None else {"radius_m": radius_m}
        order = np.lexsort((pred["t"].to_numpy(float), pred["sequence_id"].to_numpy()))
        self.order = order
        sid = pred["sequence_id"].to_numpy()[order]
        self.t = pred["t"].to_numpy(float)[order]
        self.ids, self.start = np.unique(sid, return_index=True)
        self.stop = np.r_[self.start[1:], len(sid)]
        lab = pred["interacts"].to_numpy()[order]
        label = np.maximum.reduceat(lab, self.start).astype(int) if len(sid) else lab
        if sequences is not None and "label" in sequences:
            given = sequences.set_index("sequence_id")["label"].reindex(self.ids)
            label = np.where(given.notna(), given.fillna(0).to_numpy(), label).astype(int)
        self.label = label
        self.t_first, self.t_last = self.t[self.start], self.t[self.stop - 1]
        arr = arrival_times(pred, sequences, **kw).reindex(self.ids).to_numpy(float)
        self.t_arrival = np.where(label == 1, arr, np.nan)
        units = resampling_units(pred)[order]
        self.unit = units[self.start]
        self.fold = (pred["fold"].to_numpy()[order][self.start] if "fold" in pred.columns
                     else None)

    def scores(self, pred: pd.DataFrame, score: str = "proba") -> np.ndarray:
        """``pred[score]`` in this object's sample order (``pred`` must be the frame, or a
        frame with the same rows, it was built from)."""
        if len(pred) != len(self.order):
            raise ValueError(f"amoc: {len(pred)} scores for the {len(self.order)} samples of "
                             "these people")
        return np.asarray(pred[score].to_numpy(float)[self.order])

    def person_of_sample(self) -> np.ndarray:
        """The index (into ``ids``) of every sample's person."""
        return np.repeat(np.arange(len(self.ids)), self.stop - self.start)

    def segment_max(self, s: np.ndarray, lo: np.ndarray, hi: np.ndarray, *,
                    open_lo: bool = False) -> np.ndarray:
        """Per person, the maximum of ``s`` over the samples with ``lo <= t <= hi`` (s;
        ``open_lo``: ``lo < t <= hi``, so that a window of length W holds W x rate samples
        wherever it falls on the sample grid); -inf where there is none."""
        if not len(s):
            return np.zeros(0)
        who = self.person_of_sample()
        low = (self.t > lo[who] + _EPS_S) if open_lo else (self.t >= lo[who] - _EPS_S)
        inside = low & (self.t <= hi[who] + _EPS_S)
        return np.maximum.reduceat(np.where(inside, s, -np.inf), self.start)

    def whole_max(self, s: np.ndarray) -> np.ndarray:
        """Per person, the maximum of ``s`` over every sample of the visible track."""
        return np.maximum.reduceat(s, self.start) if len(s) else np.zeros(0)


def checked_scores(s: np.ndarray) -> np.ndarray:
    if not np.all(np.isfinite(s)):
        raise ValueError(f"amoc: {int((~np.isfinite(s)).sum())} scores are not finite numbers; "
                         "every sample the robot sees needs a score")
    return s


def budget_threshold(passer_max: np.ndarray, budget: float = FA_BUDGET) -> float | None:
    """The lowest threshold at which at most ``budget`` of the passers-by (their whole-track
    maxima ``passer_max``) have a score strictly above it; None without passers-by."""
    if not 0 <= budget <= 1:
        raise ValueError(f"budget must be a share in [0, 1]; got {budget!r}")
    m = np.sort(np.asarray(passer_max, float))[::-1]
    if not len(m):
        return None
    k = int(np.floor(budget * len(m) + 1e-9))
    return float(m[k]) if k < len(m) else float(m[-1]) - 1.0


def _alarm_leads(people: People, s: np.ndarray, threshold) -> np.ndarray:
    """Per person, arrival minus the first sample above ``threshold`` (a number, or one per
    person) (s; NaN without alarm or arrival)."""
    if not len(s):
        return np.zeros(0)
    who = people.person_of_sample()
    th = np.broadcast_to(np.asarray(threshold, float), (len(people.ids),))
    n = len(s)
    first = np.minimum.reduceat(np.where(s > th[who], np.arange(n), n), people.start)
    t_alarm = np.where(first < n, people.t[np.minimum(first, n - 1)], np.nan)
    # the clocks are absolute (hours of recording): round off the subtraction's last bits
    return np.round(people.t_arrival - t_alarm, 6)


def detection_at_budget(people: People, s: np.ndarray, horizon_s: float, *,
                        budget: float = FA_BUDGET, threshold: float | None = None,
                        hours: float | None = None) -> dict:
    """The AMOC read at one threshold: ``threshold`` given (a stored one) or, when None, the
    one where at most ``budget`` of the passers-by get an alarm (:func:`budget_threshold`).

    Returns ``threshold``, ``detected`` (share of the detectable interacting people detected
    >= ``horizon_s`` ahead), ``median_lead_s`` (over those), ``n_detectable``,
    ``n_interacting_left_out`` (seen less than ``horizon_s`` before arrival), ``false_alarms``
    (count), ``false_alarm_share`` (of passers-by) and ``false_alarms_per_hour`` (with
    ``hours`` of recording)."""
    s = checked_scores(np.asarray(s, float))
    pos, neg = people.label == 1, people.label == 0
    passer_max = people.whole_max(s)[neg]
    th = budget_threshold(passer_max, budget) if threshold is None else float(threshold)
    detectable = pos & (people.t_first <= people.t_arrival - horizon_s + _EPS_S)
    out = {"threshold": th, "detected": None, "median_lead_s": None,
           "n_detectable": int(detectable.sum()),
           "n_interacting_left_out": int(pos.sum() - detectable.sum()),
           "false_alarms": None, "false_alarm_share": None, "false_alarms_per_hour": None}
    if th is None:
        return out
    fa = int(np.sum(passer_max > th))
    out.update(false_alarms=fa, false_alarm_share=fa / len(passer_max) if len(passer_max)
               else None, false_alarms_per_hour=fa / hours if hours else None)
    if detectable.any():
        lead = _alarm_leads(people, s, th)[detectable]
        hit = lead >= horizon_s - _EPS_S
        out["detected"] = float(hit.mean())
        if hit.any():
            out["median_lead_s"] = round(float(np.median(lead[hit])), 6)
    return out


def amoc_curve(people: People, s: np.ndarray, horizon_s: float) -> pd.DataFrame:
    """The AMOC at ``horizon_s``: for every threshold where a figure changes, ``threshold``,
    ``false_alarm_share`` (passers-by with any sample above it) and ``detected`` (share of the
    detectable interacting people with a sample above it at least ``horizon_s`` before
    arrival), from the strictest threshold to the loosest."""
    s = checked_scores(np.asarray(s, float))
    pos, neg = people.label == 1, people.label == 0
    detectable = pos & (people.t_first <= people.t_arrival - horizon_s + _EPS_S)
    early = people.segment_max(s, people.t_first, people.t_arrival - horizon_s)[detectable]
    passer = people.whole_max(s)[neg]
    th = np.unique(np.r_[early, passer])[::-1]
    th = np.r_[np.inf, th, th[-1] - 1.0] if len(th) else np.array([np.inf])

    def share_above(v):
        if not len(v):
            return np.full(len(th), np.nan)
        v = np.sort(v)
        return (len(v) - np.searchsorted(v, th, side="right")) / len(v)

    return pd.DataFrame({"threshold": th, "false_alarm_share": share_above(passer),
                         "detected": share_above(early)})


def window_seed(seed: int, horizon_s: float) -> int:
    """The seed of the passers-by's window ends at ``horizon_s`` for the run's ``seed``."""
    return int(seed) * 1000 + int(round(10 * float(horizon_s)))


def matched_windows(people: People, horizon_s: float, *, window_s: float = WINDOW_S,
                    seed: int = 0) -> dict:
    """The windows of the ranking figure (module docstring): ``lo``, ``hi`` per person (s; NaN
    for a person left out), ``use`` (in the figure), ``n_interacting``, ``n_passers``,
    ``n_interacting_left_out``, ``n_passers_left_out``. The passers-by's window ends are drawn
    with ``seed`` (the same for every predictor scored on these people)."""
    if not window_s > 0:
        raise ValueError(f"window_s must be > 0 s; got {window_s!r}")
    pos, neg = people.label == 1, people.label == 0
    hi = np.full(len(people.ids), np.nan)
    hi[pos] = people.t_arrival[pos] - horizon_s
    rng = np.random.default_rng(seed)
    u = rng.random(len(people.ids))
    span = people.t_last - (people.t_first + window_s)
    hi[neg] = (people.t_first + window_s + u * np.maximum(span, 0.0))[neg]
    lo = hi - window_s
    use = (pos | neg) & (lo >= people.t_first - _EPS_S)
    use &= ~(neg & (span < -_EPS_S))
    lo, hi = np.where(use, lo, np.nan), np.where(use, hi, np.nan)
    return {"lo": lo, "hi": hi, "use": use, "n_interacting": int((use & pos).sum()),
            "n_passers": int((use & neg).sum()),
            "n_interacting_left_out": int((pos & ~use).sum()),
            "n_passers_left_out": int((neg & ~use).sum())}


def window_maxima(people: People, s: np.ndarray, windows: dict) -> dict:
    """Per person in the matched windows (``windows["use"]``): ``label`` (0/1), ``unit``
    (the bootstrap unit: the person) and ``max``, the maximum of ``s`` (per-sample scores in
    ``people``'s sample order) over that person's window."""
    use = windows["use"]
    lo, hi = np.where(use, windows["lo"], 0.0), np.where(use, windows["hi"], -np.inf)
    m = people.segment_max(checked_scores(np.asarray(s, float)), lo, hi, open_lo=True)[use]
    return {"label": people.label[use].astype(int), "unit": np.asarray(people.unit[use]),
            "max": m}


def matched_auroc(people: People, s: np.ndarray, windows: dict, *, n_boot: int = 0,
                  seed: int = 0, level: float = 0.95) -> tuple[float | None, list | None]:
    """The AUROC of the window maxima of ``s`` over the people of ``windows`` (None without
    both classes) and its ``level`` percentile interval over ``n_boot`` replicates resampling
    bootstrap units (persons), or None."""
    mx = window_maxima(people, s, windows)
    y, m = mx["label"], mx["max"]
    if not (0 < y.sum() < len(y)):
        return None, None
    est = float(roc_auc(y, m))
    if not n_boot:
        return est, None
    codes, units = pd.factorize(mx["unit"])
    rng = np.random.default_rng(seed)
    rank = TieRanks(y, m)
    reps = []
    for _ in range(int(n_boot)):
        w = np.bincount(rng.integers(0, len(units), len(units)), minlength=len(units))[codes]
        a = rank.auc(w.astype(float))
        if a is not None:
            reps.append(a)
    if not reps:
        return est, None
    r = np.sort(np.asarray(reps, float))
    lo_q, hi_q = sorted_quantile(r, [(1 - level) / 2, (1 + level) / 2])
    return est, [float(lo_q), float(hi_q)]


class TieRanks:
    """The weighted AUROC of fixed scores under many weightings (the bootstrap): the scores
    are sorted and grouped into ties once; each weighting costs two bincounts. Equal to
    ``roc_auc_score(y, m, sample_weight=w)`` (ties count one half)."""

    def __init__(self, y: np.ndarray, m: np.ndarray):
        self.y = np.asarray(y, int)
        _, self.group = np.unique(np.asarray(m, float), return_inverse=True)
        self.n_groups = int(self.group.max()) + 1 if len(self.group) else 0

    def auc(self, w: np.ndarray) -> float | None:
        pos = np.bincount(self.group, weights=w * self.y, minlength=self.n_groups)
        neg = np.bincount(self.group, weights=w * (1 - self.y), minlength=self.n_groups)
        tp, tn = pos.sum(), neg.sum()
        if not (tp > 0 and tn > 0):
            return None
        below = np.cumsum(neg) - neg
        return float(np.sum(pos * (below + 0.5 * neg)) / (tp * tn))


def cut_view_auroc(people: People, s: np.ndarray, horizon_s: float) -> float | None:
    """The AUROC of the maxima of a view cut at arrival - ``horizon_s`` for the interacting
    people and kept whole for the passers-by: a figure whose chance level is not 0.5 when the
    two views differ in length (kept to show that bias; the records use
    :func:`matched_auroc`)."""
    s = checked_scores(np.asarray(s, float))
    pos = people.label == 1
    hi = np.where(pos, people.t_arrival - horizon_s - _EPS_S * 2, people.t_last)
    m = people.segment_max(s, people.t_first, hi)
    keep = np.isfinite(m)
    y = people.label[keep]
    return float(roc_auc(y, m[keep])) if 0 < y.sum() < len(y) else None


def stored_thresholds(people: People, s: np.ndarray, *, budget: float = FA_BUDGET) -> np.ndarray:
    """Per person, the threshold a robot would have stored from its training folds: the
    false-alarm budget threshold of the passers-by of the *other* folds (out-of-fold scores).
    Needs the frame's ``fold`` column. Not nested: those scores come from the other folds'
    models, each of which was trained with this fold's people among others (a nested split
    would need a second level of fits); on the waiter, where the folds are days, the other
    days include later ones."""
    if people.fold is None:
        raise ValueError("stored thresholds need cross-validated predictions (a 'fold' column)")
    s = checked_scores(np.asarray(s, float))
    mx = people.whole_max(s)
    out = np.full(len(people.ids), np.nan)
    for f in np.unique(people.fold):
        train = (people.fold != f) & (people.label == 0)
        th = budget_threshold(mx[train], budget)
        out[people.fold == f] = np.nan if th is None else th
    return out


def detection_at_stored(people: People, s: np.ndarray, horizon_s: float, *,
                        budget: float = FA_BUDGET, hours: float | None = None) -> dict:
    """:func:`detection_at_budget`'s figures when each person is judged at the threshold
    stored from the other folds (:func:`stored_thresholds`): what the robot would really do."""
    s = checked_scores(np.asarray(s, float))
    th = stored_thresholds(people, s, budget=budget)
    pos, neg = people.label == 1, people.label == 0
    mx = people.whole_max(s)
    fa_mask = neg & (mx > th)
    detectable = pos & (people.t_first <= people.t_arrival - horizon_s + _EPS_S)
    lead = _alarm_leads(people, s, np.where(np.isfinite(th), th, np.inf))
    hit = detectable & (lead >= horizon_s - _EPS_S)
    n_fa = int(fa_mask.sum())
    return {"detected": float(hit.sum() / detectable.sum()) if detectable.any() else None,
            "median_lead_s": round(float(np.median(lead[hit])), 6) if hit.any() else None,
            "false_alarms": n_fa,
            "false_alarm_share": n_fa / int(neg.sum()) if neg.any() else None,
            "false_alarms_per_hour": n_fa / hours if hours else None}


def recording_hours(samples: pd.DataFrame) -> float:
    """Hours of recording of a samples table: the time from the first to the last sample of
    each recording (``recording`` and/or ``day`` columns; the whole table without them)."""
    keys = [c for c in ("recording", "day") if c in samples.columns]
    t = samples["t"].astype(float)
    span = (t.groupby([samples[k] for k in keys]).agg(lambda v: v.max() - v.min()).sum()
            if keys else t.max() - t.min())
    return float(span) / 3600.0


#: the keys of a record (:func:`anticipation_records`)
RECORD_KEYS = ("place", "source", "predictor", "setting", "horizon_s", "window_s",
               "auroc_matched", "auroc_ci", "detected_at_fa10", "median_lead_s",
               "threshold_fa10", "false_alarms_at_fa10", "false_alarms_per_hour_at_fa10",
               "n_interacting", "n_passers", "n_interacting_left_out", "n_passers_left_out",
               "n_detectable", "n_detectable_left_out", "enough", "hours", "at_stored")


def _record_one(people, s, h, windows, *, n_boot, seed, budget, hours, stored) -> dict:
    auc, ci = matched_auroc(people, s, windows, n_boot=n_boot, seed=seed)
    det = detection_at_budget(people, s, h, budget=budget, hours=hours)
    out = {"auroc_matched": auc, "auroc_ci": ci, "detected_at_fa10": det["detected"],
           "median_lead_s": det["median_lead_s"], "threshold_fa10": det["threshold"],
           "false_alarms_at_fa10": det["false_alarms"],
           "false_alarms_per_hour_at_fa10": det["false_alarms_per_hour"],
           "n_detectable": det["n_detectable"],
           "n_detectable_left_out": det["n_interacting_left_out"], "at_stored": None}
    if stored:
        out["at_stored"] = detection_at_stored(people, s, h, budget=budget, hours=hours)
    return out


def _random_record(people, h, windows, *, seed, budget, hours, n_draws) -> dict:
    """The random control: the mean of its figures over ``n_draws`` seeded draws; its
    ``auroc_ci`` is the 2.5-97.5 % range of the draws (the spread of chance)."""
    rng = np.random.default_rng([seed, 7919])
    aucs, dets, leads, fas, per_hour = [], [], [], [], []
    for _ in range(int(n_draws)):
        s = rng.random(len(people.t))
        a, _ = matched_auroc(people, s, windows)
        d = detection_at_budget(people, s, h, budget=budget, hours=hours)
        aucs.append(np.nan if a is None else a)
        for out, key in ((dets, "detected"), (leads, "median_lead_s"), (fas, "false_alarms"),
                         (per_hour, "false_alarms_per_hour")):
            out.append(np.nan if d[key] is None else d[key])

    def mean(v):
        v = np.asarray(v, float)
        return float(np.nanmean(v)) if np.isfinite(v).any() else None
    a = np.asarray(aucs, float)
    ci = ([float(np.nanquantile(a, 0.025)), float(np.nanquantile(a, 0.975))]
          if np.isfinite(a).any() else None)
    return {"auroc_matched": mean(aucs), "auroc_ci": ci, "detected_at_fa10": mean(dets),
            "median_lead_s": mean(leads), "threshold_fa10": None,
            "false_alarms_at_fa10": mean(fas), "false_alarms_per_hour_at_fa10": mean(per_hour),
            "n_detectable": d["n_detectable"],
            "n_detectable_left_out": d["n_interacting_left_out"], "at_stored": None,
            "n_draws": int(n_draws)}


def anticipation_records(scores: dict, pred: pd.DataFrame, sequences: pd.DataFrame | None, *,
                         place: str, source: str, horizons=HORIZONS_S,
                         window_s: float = WINDOW_S, n_boot: int = 200, seed: int = 0,
                         budget: float = FA_BUDGET, hours: float | None = None,
                         min_interacting: int = MIN_INTERACTING,
                         n_random_draws: int = N_RANDOM_DRAWS) -> list[dict]:
    """The records of every predictor on one place: ``scores`` maps a predictor name to
    ``(setting, per-sample scores in pred's row order, stored)`` (``setting``: ``in_place``,
    ``transfer`` or ``untrained``; ``stored``: also read at the threshold stored from the
    other folds, which needs ``pred``'s ``fold`` column); the name ``random`` is redrawn
    ``n_random_draws`` times (its array is ignored). ``pred`` gives the people (its
    ``sequence_id, t, d, interacts`` and ``person``/``fold`` where present). Every predictor is
    scored on the same matched windows (seeded by ``seed`` and the horizon). Keys:
    :data:`RECORD_KEYS`."""
    people = People(pred, sequences)
    out = []
    for h in horizons:
        windows = matched_windows(people, float(h), window_s=window_s,
                                  seed=window_seed(seed, h))
        base = {"place": place, "source": source, "horizon_s": float(h),
                "window_s": float(window_s), "n_interacting": windows["n_interacting"],
                "n_passers": windows["n_passers"],
                "n_interacting_left_out": windows["n_interacting_left_out"],
                "n_passers_left_out": windows["n_passers_left_out"],
                "enough": windows["n_interacting"] >= min_interacting, "hours": hours}
        for name, (setting, s, stored) in scores.items():
            if name == "random":
                r = _random_record(people, float(h), windows, seed=seed, budget=budget,
                                   hours=hours, n_draws=n_random_draws)
            else:
                r = _record_one(people, people.scores(pd.DataFrame({"s": np.asarray(s, float)}),
                                                      "s"), float(h), windows, n_boot=n_boot,
                                seed=seed, budget=budget, hours=hours, stored=stored)
            out.append({**base, "predictor": name, "setting": setting, **r})
    return out


def deployment_figures(pred: pd.DataFrame, sequences: pd.DataFrame | None, threshold: float, *,
                       horizon_s: float = 2.0, hours: float | None = None,
                       score: str = "proba") -> dict:
    """What a robot alarming at ``threshold`` does on the people of ``pred``: ``n_detected`` of
    ``n_detectable`` interacting people alarmed at least ``horizon_s`` s before arrival
    (``detected``: the share), ``median_lead_s``, ``false_alarms`` of ``n_passers`` passers-by
    (``false_alarm_share``) and ``false_alarms_per_hour`` (with ``hours`` of recording)."""
    people = People(pred, sequences)
    r = detection_at_budget(people, people.scores(pred, score), horizon_s,
                            threshold=threshold, hours=hours)
    n_det = r["n_detectable"]
    return {"threshold": float(threshold), "horizon_s": float(horizon_s),
            "n_detectable": n_det, "n_detected": (None if r["detected"] is None
                                                  else int(round(r["detected"] * n_det))),
            "detected": r["detected"], "median_lead_s": r["median_lead_s"],
            "false_alarms": r["false_alarms"], "n_passers": int((people.label == 0).sum()),
            "false_alarm_share": r["false_alarm_share"],
            "false_alarms_per_hour": r["false_alarms_per_hour"], "hours": hours}


def deployment_line(fig: dict, indent: str = "  ") -> str:
    """:func:`deployment_figures` as one line of text."""
    def f(v, nd=3):
        return "n/a" if v is None else f"{v:.{nd}f}"
    per_hour = ("" if fig.get("false_alarms_per_hour") is None else
                f", {f(fig['false_alarms_per_hour'], 1)} per hour of recording "
                f"({f(fig['hours'], 2)} h)")
    return (f"{indent}as the robot meets people: {fig['n_detected'] or 0} of "
            f"{fig['n_detectable']} interacting people alarmed >= {fig['horizon_s']:g} s before "
            f"arrival (share {f(fig['detected'])}, median lead {f(fig['median_lead_s'], 1)} s); "
            f"false alarms on {fig['false_alarms']} of {fig['n_passers']} passers-by (share "
            f"{f(fig['false_alarm_share'])}{per_hour})")


__all__ = ["window_maxima", "deployment_figures", "deployment_line", "RECORD_KEYS", "anticipation_records", "HORIZONS_S", "WINDOW_S", "FA_BUDGET", "MIN_INTERACTING", "N_RANDOM_DRAWS", "People",
           "budget_threshold", "detection_at_budget", "amoc_curve", "matched_windows", "window_seed", "TieRanks",
           "matched_auroc", "cut_view_auroc", "stored_thresholds", "detection_at_stored",
           "recording_hours"]
