"""Self-labelling: the robot labels each sequence in hindsight (paper, sec. 3.1).

Two labellers, with the same output (:class:`LabelledData`):

* :func:`label_by_distance`, the coffee-machine heuristic: an interaction is detected when the
  person stays within ``radius_m`` (1 m) of the machine for an uninterrupted ``dwell_s`` (5 s);
  it happens at the end of that stay; the sequence ends there and its samples in the preceding
  ``window_s`` (10 s) are positive.
* :func:`label_by_events`, the same with interaction moments from another signal (a touch, a
  button, the robot's camera seeing the chocolate taken).

Sequences without an interaction are negative in every sample. Samples of a positive sequence
earlier than the window ("early" samples) are handled by ``early_positive``:

* ``"history"`` (default): kept, with ``interacts = 0`` and ``scored = False``. Sequence models
  see every sequence from its real start, but these samples are left out of the training loss and
  of every sample-level metric. Cutting positive sequences to their last 10 s while negative ones
  keep their whole length would hand the classifier a length cue (time since the sequence began
  separates the classes by itself); keeping them as history removes it.
* ``"drop"``: dropped (one reading of the paper: every kept sample carries the sequence's label).
* ``"negative"``: kept with label 0 and scored (the other reading of the paper).

Where the positive window ends is ``anchor`` (the event itself is always the labeller's, so
labels stay free):

* ``"interaction"`` (default, the paper's): the window is the ``window_s`` before the
  interaction. With the distance heuristic that is the end of the 5 s stay, so half of every
  positive window is the person already standing at the robot: a model trained on it learns to
  recognise arrival as much as to anticipate it.
* ``"arrival"``: the window is the ``window_s`` before the person's **arrival**, the first
  sample within 1 m (at the latest the interaction); the samples from arrival to the
  interaction are kept as history (``scored`` False: they train nothing). A positive that
  starts within 1 m has no window (counted). :func:`anchor_window` re-anchors labelled data.

Every sample carries ``scored`` (bool): True where it counts in the loss and the metrics.
Everything dropped is counted in ``LabelledData.report``.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .config import DEFAULT_RATE_HZ, INTERACTION_RADIUS_M, STAY_S, WINDOW_S, near_robot
from .schema import id_shown, id_kind

log = logging.getLogger("intent")

SEQUENCE_COLUMNS = ("sequence_id", "track_id", "t_start", "t_end", "t_interaction", "label",
                    "n_samples")


@dataclass
class LabelledData:
    """Labelled sequences: what the classifiers train and are evaluated on.

    Attributes
    ----------
    samples : one row per resampled sample, sorted by (sequence_id, t): the columns of
        :func:`intent.segment` plus ``interacts`` (0/1) and ``scored`` (bool: the sample counts in
        the training loss and the sample-level metrics; False for the history of a positive
        sequence before its window, see ``early_positive``).
    sequences : one row per sequence: ``sequence_id, track_id, t_start, t_end`` (s),
        ``t_interaction`` (s, NaN when none), ``label`` (0/1), ``n_samples``, and the
        pass-through columns (``day``, ``scenario``, ``participant``, ...).
    report : counts of what each stage kept and dropped.
    rate_hz : sample rate of ``samples``, Hz.
    source : where the data came from (e.g. "SIMULATED coffee scenario, seed 0").
    """

    samples: pd.DataFrame
    sequences: pd.DataFrame
    report: dict = field(default_factory=dict)
    rate_hz: float = DEFAULT_RATE_HZ
    source: str = ""

    def subset(self, sequence_ids) -> "LabelledData":
        """The same data restricted to ``sequence_ids`` (ids are kept as they are)."""
        ids = np.asarray(sequence_ids)
        samples = self.samples[self.samples["sequence_id"].isin(ids)].reset_index(drop=True)
        sequences = self.sequences[self.sequences["sequence_id"].isin(ids)].reset_index(drop=True)
        return LabelledData(samples, sequences, dict(self.report), self.rate_hz, self.source)

    @property
    def n_sequences(self) -> int:
        return int(len(self.sequences))

    def __repr__(self) -> str:
        pos = int(self.sequences["label"].sum()) if len(self.sequences) else 0
        return (f"LabelledData({self.n_sequences} sequences, {pos} positive, "
                f"{len(self.samples)} samples at {self.rate_hz:g} Hz; {self.source or 'no source'})")


def _check_seqs(seqs: pd.DataFrame) -> None:
    for c in ("sequence_id", "track_id", "t", "x", "y"):
        if c not in seqs.columns:
            raise ValueError(f"labelling needs the output of intent.segment(); column '{c}' "
                             "is missing")


#: how samples of a positive sequence before the positive window are handled (module docstring)
EARLY_POSITIVE_MODES = ("history", "drop", "negative")


def _early_mode(early_positive: str, drop_early_positive: bool | None) -> str:
    if drop_early_positive is not None:           # the older boolean spelling
        return "drop" if drop_early_positive else "negative"
    if early_positive not in EARLY_POSITIVE_MODES:
        raise ValueError(f"early_positive={early_positive!r}; valid: "
                         f"{', '.join(EARLY_POSITIVE_MODES)}")
    return early_positive


#: where the 10 s positive window of a positive sequence ends (module docstring)
WINDOW_ANCHORS = ("interaction", "arrival")


def _check_anchor(anchor: str) -> None:
    if anchor not in WINDOW_ANCHORS:
        raise ValueError(f"anchor={anchor!r}; valid: {', '.join(WINDOW_ANCHORS)} (where the "
                         "positive window ends: at the interaction, the paper's, or at the "
                         "person's arrival within radius_m)")


def _arrival(samples: pd.DataFrame, candidate: np.ndarray, ti: np.ndarray,
             radius_m: float) -> np.ndarray:
    """Per sample of ``samples`` (sorted by sequence and time), its sequence's arrival (s):
    the first of its ``candidate`` samples within ``radius_m`` (m) of the robot, at the latest
    ``ti`` (the sample's sequence interaction time; inf where none is within)."""
    near = candidate & near_robot(samples["x"].to_numpy(float), samples["y"].to_numpy(float),
                                    radius_m)
    first = pd.Series(np.where(near, samples["t"].to_numpy(float), np.inf)).groupby(
        samples["sequence_id"].to_numpy()).transform("min").to_numpy()
    return np.fmin(first, ti)


def _window(seqs: pd.DataFrame, ti: np.ndarray, *, window_s: float, early_positive: str,
            anchor: str, radius_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """``(keep, interacts, scored, counts)`` per sample of ``seqs`` (sorted by sequence and
    time) given each sample's sequence interaction time ``ti`` (s, NaN: none): the samples
    after the interaction are dropped; the window ``window_s`` before the anchor is positive;
    with ``anchor="arrival"`` the window ends at the first sample within ``radius_m`` (at the
    latest the interaction) and the samples from arrival to the interaction are kept unscored
    (they do not train the model)."""
    sid, t = seqs["sequence_id"].to_numpy(), seqs["t"].to_numpy()
    positive_seq = np.isfinite(ti)
    after = positive_seq & (t > ti + 1e-9)
    end, at_robot, counts = ti, np.zeros_like(after), {}
    if anchor == "arrival":
        end = np.where(positive_seq, _arrival(seqs, positive_seq & ~after, ti, radius_m),
                       np.nan)
        at_robot = positive_seq & ~after & (t >= end - 1e-9)
        pos_ids = np.unique(sid[positive_seq])
        with_window = np.unique(sid[positive_seq & ~after & ~at_robot])
        counts = {"window_anchor": "arrival", "arrival_radius_m": float(radius_m),
                  "samples_after_arrival_kept_unscored": int(at_robot.sum()),
                  "positive_sequences_arriving_at_start": int(len(pos_ids) - len(with_window))}
    in_window = positive_seq & ~after & ~at_robot & (t > end - window_s + 1e-9)
    early = positive_seq & ~after & ~at_robot & ~in_window
    keep = ~after & ~(early if early_positive == "drop" else np.zeros_like(early))
    counts["samples_after_interaction_dropped"] = int(after.sum())
    counts["early_positive"] = early_positive
    counts[{"drop": "samples_early_positive_dropped",
            "negative": "samples_early_positive_kept_as_0",
            "history": "samples_early_positive_kept_as_history"}[early_positive]] = int(early.sum())
    scored = (~early if early_positive == "history" else np.ones_like(early)) & ~at_robot
    return keep, in_window, scored, counts


def _finish(seqs: pd.DataFrame, t_int: dict, *, window_s: float, early_positive: str,
            report: dict, source: str, anchor: str = "interaction",
            radius_m: float = INTERACTION_RADIUS_M) -> LabelledData:
    """Truncate positive sequences at the interaction, label, build the sequence table."""
    sid = seqs["sequence_id"].to_numpy()
    t = seqs["t"].to_numpy()
    ti = np.array([t_int.get(s, np.nan) for s in sid])
    keep, in_window, scored, counts = _window(seqs, ti, window_s=window_s,
                                              early_positive=early_positive, anchor=anchor,
                                              radius_m=radius_m)
    report.update(counts)
    samples = seqs.loc[keep].copy()
    samples["interacts"] = in_window[keep].astype(int)
    samples["scored"] = scored[keep]
    samples = samples.reset_index(drop=True)
    samples.attrs = {}
    passthrough = [c for c in samples.columns if c not in
                   ("sequence_id", "track_id", "t", "x", "y", "torso_yaw", "head_yaw",
                    "interacts", "scored")]
    g = samples.groupby("sequence_id", sort=True)
    sequences = g.agg(track_id=("track_id", "first"), t_start=("t", "min"), t_end=("t", "max"),
                      n_samples=("t", "size"), **{c: (c, "first") for c in passthrough})
    sequences = sequences.reset_index()
    sequences["t_interaction"] = sequences["sequence_id"].map(t_int).astype(float)
    sequences["label"] = np.isfinite(sequences["t_interaction"]).astype(int)
    sequences = sequences[list(SEQUENCE_COLUMNS) + passthrough]
    report["sequences"] = int(len(sequences))
    report["positive_sequences"] = int(sequences["label"].sum())
    report["samples"] = int(len(samples))
    report["positive_samples"] = int(samples["interacts"].sum())
    report["scored_samples"] = int(samples["scored"].sum())
    rate = float(seqs.attrs.get("segment_report", {}).get("rate_hz", np.nan))
    if not np.isfinite(rate):
        dt = np.diff(t[: min(len(t), 50)])
        dt = dt[dt > 0]
        rate = float(1.0 / np.median(dt)) if len(dt) else 10.0
    return LabelledData(samples, sequences, report, rate, source)


def _base_report(seqs: pd.DataFrame) -> dict:
    report = dict(seqs.attrs.get("segment_report", {}))
    report["sequences_in"] = int(seqs["sequence_id"].nunique())
    return report


def label_by_distance(seqs: pd.DataFrame, *, radius_m: float = INTERACTION_RADIUS_M,
                      dwell_s: float = STAY_S, window_s: float = WINDOW_S,
                      early_positive: str = "history",
                      drop_early_positive: bool | None = None, anchor: str = "interaction",
                      source: str = "") -> LabelledData:
    """Label sequences with the paper's distance heuristic (1 m / 5 s / 10 s).

    Parameters
    ----------
    seqs : output of :func:`intent.segment` (uniformly resampled sequences).
    radius_m : the person must stay within this distance of the robot, metres.
    dwell_s : ... for this long without interruption, seconds; the interaction is at the end.
    window_s : samples within this many seconds before the interaction are positive.
    early_positive : ``"history"`` (default), ``"drop"`` or ``"negative"``: what happens to
        the samples of a positive sequence before the window (module docstring).
    drop_early_positive : older spelling: True = ``"drop"``, False = ``"negative"``.
    anchor : ``"interaction"`` (the paper's: the window ends at the end of the stay) or
        ``"arrival"`` (it ends when the person first comes within ``radius_m``; module
        docstring).
    """
    _check_seqs(seqs)
    _check_anchor(anchor)
    if not (radius_m > 0 and dwell_s > 0 and window_s > 0):
        raise ValueError("radius_m, dwell_s and window_s must be positive (m, s, s)")
    sid = seqs["sequence_id"].to_numpy()
    t = seqs["t"].to_numpy()
    close = near_robot(seqs["x"].to_numpy(), seqs["y"].to_numpy(), radius_m)
    # Start time of the current uninterrupted close stay, per sample (NaN when not close).
    new_run = close & np.r_[True, ~close[:-1] | (sid[1:] != sid[:-1])]
    run_id = np.cumsum(new_run)
    run_start = np.where(new_run, t, np.nan)
    start_of_run = pd.Series(run_start).groupby(run_id).transform("first").to_numpy()
    fired = close & (t - start_of_run >= dwell_s - 1e-9)
    t_int = {}
    if fired.any():
        first = pd.DataFrame({"sid": sid[fired], "t": start_of_run[fired] + dwell_s})
        t_int = first.groupby("sid")["t"].first().to_dict()
    report = _base_report(seqs)
    report["labeller"] = f"distance (radius {radius_m} m, dwell {dwell_s} s, window {window_s} s)"
    return _finish(seqs, t_int, window_s=window_s,
                   early_positive=_early_mode(early_positive, drop_early_positive),
                   report=report, source=source, anchor=anchor, radius_m=radius_m)


def _check_event_ids(ev_ids: pd.Series, seq_ids: pd.Series) -> None:
    """Refuse events whose ``track_id`` is text where the sequences' are numbers (or the
    reverse, :func:`~intent.schema.id_kind`): no event could match, and pandas' merge would
    fail on the types."""
    kinds = id_kind(ev_ids), id_kind(seq_ids)
    if len(ev_ids) and len(seq_ids) and kinds[0] != kinds[1]:
        raise ValueError(
            f"events' track_id are {kinds[0]} (e.g. {id_shown(ev_ids.iloc[0])}) but the "
            f"sequences' are {kinds[1]} (e.g. {id_shown(seq_ids.iloc[0])}): read the events "
            "with intent.read_events(path, tracks), which converts them, or convert the column.")


def label_by_events(seqs: pd.DataFrame, events: pd.DataFrame, *, window_s: float = WINDOW_S,
                    max_delay_s: float = 1.0, early_positive: str = "history",
                    drop_early_positive: bool | None = None, anchor: str = "interaction",
                    arrival_radius_m: float = INTERACTION_RADIUS_M,
                    source: str = "") -> LabelledData:
    """Label sequences with interaction moments from another signal.

    Parameters
    ----------
    seqs : output of :func:`intent.segment`.
    events : DataFrame with ``track_id`` and ``t`` (s): the moment each interaction happened
        (a touch, a button press, a vision detection).
    window_s : samples within this many seconds before the event are positive.
    max_delay_s : an event up to this many seconds after its track's sequence ended still
        belongs to it (the tracker often loses a person who is touching the robot).
    early_positive, drop_early_positive, anchor : as in :func:`label_by_distance`; with
        ``anchor="arrival"`` the window ends at the first sample within ``arrival_radius_m``
        (metres) before the event.

    Each sequence takes the first event of its track between its start and its end plus
    ``max_delay_s``; events that match no sequence are counted in the report.
    """
    _check_seqs(seqs)
    _check_anchor(anchor)
    for c in ("track_id", "t"):
        if c not in events.columns:
            raise ValueError(f"events need columns 'track_id' and 't' (s); '{c}' is missing")
    bounds = seqs.groupby("sequence_id").agg(track_id=("track_id", "first"),
                                             t0=("t", "min"), t1=("t", "max")).reset_index()
    ev = events[["track_id", "t"]]
    blank = ev.isna().any(axis=1)
    ev = ev.loc[~blank].sort_values("t")
    _check_event_ids(ev["track_id"], bounds["track_id"])
    m = bounds.merge(ev, on="track_id", how="inner")
    m = m[(m["t"] >= m["t0"]) & (m["t"] <= m["t1"] + max_delay_s)]
    first = m.groupby("sequence_id")["t"].min()
    t_int = first.to_dict()
    report = _base_report(seqs)
    report["labeller"] = f"events (window {window_s} s, max delay {max_delay_s} s)"
    used = m.loc[m.groupby("sequence_id")["t"].idxmin()] if len(m) else m
    report["events_in"] = int(len(ev))
    report["events_blank_dropped"] = int(blank.sum())     # no track_id or no t
    report["events_unmatched"] = int(len(ev) - len(used))
    if report["events_unmatched"]:
        log.info("label_by_events: %d of %d events match no sequence (outside the social "
                 "space, or a second event of one sequence)", report["events_unmatched"],
                 len(ev))
    return _finish(seqs, t_int, window_s=window_s,
                   early_positive=_early_mode(early_positive, drop_early_positive),
                   report=report, source=source, anchor=anchor, radius_m=arrival_radius_m)


def anchor_window(data: LabelledData, anchor: str = "arrival", *, window_s: float = WINDOW_S,
                  radius_m: float = INTERACTION_RADIUS_M) -> LabelledData:
    """``data`` with its positive windows re-anchored: the same sequences, samples and
    interaction times (the event is still the labeller's), only ``interacts`` and ``scored``
    recomputed as :func:`label_by_distance` would with ``anchor`` (``"arrival"``: the
    ``window_s`` window ends at the person's first sample within ``radius_m``; the samples
    from there to the interaction are kept unscored). Needs every sample up to the
    interaction, i.e. data labelled with ``early_positive="history"`` (the default) or
    ``"negative"``; with ``"drop"`` the early samples are gone and a ValueError says so."""
    _check_anchor(anchor)
    mode = data.report.get("early_positive", "history")
    if mode == "drop":
        raise ValueError("anchor_window needs the samples before the positive window, which "
                         "early_positive='drop' removed; label with early_positive='history' "
                         "(the default)")
    smp = data.samples
    ti = smp["sequence_id"].map(data.sequences.set_index("sequence_id")["t_interaction"]) \
        .to_numpy(float)
    keep, in_window, scored, counts = _window(smp, ti, window_s=window_s, early_positive=mode,
                                              anchor=anchor, radius_m=radius_m)
    samples = smp.copy()
    samples["interacts"] = in_window.astype(int)
    samples["scored"] = scored
    report = {**data.report, **counts, "positive_samples": int(in_window.sum()),
              "scored_samples": int(scored.sum())}
    source = data.source + ("" if anchor == "interaction" else
                            f"; positive window ending at arrival within {radius_m:g} m")
    return LabelledData(samples, data.sequences.copy(), report, data.rate_hz, source)


def horizon_target(data: LabelledData, horizon_s: float, *,
                   radius_m: float = INTERACTION_RADIUS_M) -> LabelledData:
    """``data`` relabelled with a target that asks about the future, for a predictor that
    anticipates by ``horizon_s`` (s): every sample of an interacting person up to arrival -
    ``horizon_s`` is positive and scored; the later ones are history (``scored`` False: they
    feed a sequence model's state and train nothing; a per-sample model drops them); every
    sample of a person who does not interact is negative and scored. Arrival is the first
    sample within ``radius_m`` (m), at the latest the interaction (a positive without an
    interaction time: its last sample). The outcome enters only the training target, never a
    feature. The same sequences and samples; ``report`` counts the positive and history
    samples and the interacting sequences with no sample that early (they train nothing)."""
    if not np.isfinite(horizon_s) or horizon_s < 0:
        raise ValueError(f"horizon_s must be a number of seconds >= 0; got {horizon_s!r}")
    smp = data.samples
    seqs = data.sequences.set_index("sequence_id")
    sid, t = smp["sequence_id"], smp["t"].to_numpy(float)
    positive = sid.map(seqs["label"]).to_numpy() == 1
    ti = sid.map(seqs["t_interaction"]).to_numpy(float)
    last = smp.groupby("sequence_id")["t"].transform("max").to_numpy(float)
    ti = np.where(positive & ~np.isfinite(ti), last, ti)
    arrival = _arrival(smp, positive, ti, radius_m)
    early = positive & (t <= arrival - horizon_s + 1e-9)
    samples = smp.copy()
    samples["interacts"] = early.astype(int)
    samples["scored"] = early | ~positive
    pos_ids = np.unique(sid.to_numpy()[positive])
    report = {**data.report, "target": f"interacts {horizon_s:g} s before arrival within "
                                       f"{radius_m:g} m",
              "horizon_s": float(horizon_s), "positive_samples": int(early.sum()),
              "samples_within_horizon_kept_unscored": int((positive & ~early).sum()),
              "positive_sequences_without_early_sample":
                  int(len(pos_ids) - len(np.unique(sid.to_numpy()[early]))),
              "scored_samples": int(samples["scored"].sum())}
    source = data.source + f"; target: interacts {horizon_s:g} s ahead"
    return LabelledData(samples, data.sequences.copy(), report, data.rate_hz, source)


def concat_labelled(parts: dict) -> LabelledData:
    """Several labelled data sets as one (name -> :class:`LabelledData`, one sample rate):
    the sequences are numbered anew, part after part (``sequence_id`` 0, 1, ...; no two parts
    share one), ``part`` says where each row came from and ``part_sequence_id`` its id there;
    the reports are kept per part under ``parts``."""
    if not parts:
        raise ValueError("concat_labelled: no data sets given")
    rates = {float(d.rate_hz) for d in parts.values()}
    if len(rates) > 1:
        raise ValueError(f"concat_labelled: the parts have different sample rates {sorted(rates)}"
                         " Hz; resample them to one rate first")
    samples, sequences, offset = [], [], 0
    for name, d in parts.items():
        ids = pd.Index(np.unique(d.sequences["sequence_id"]))
        for df, out in ((d.samples, samples), (d.sequences, sequences)):
            df = df.copy()
            df["part"], df["part_sequence_id"] = str(name), df["sequence_id"]
            df["sequence_id"] = offset + ids.get_indexer(df["sequence_id"])
            out.append(df.sort_values(["sequence_id", "t"] if "t" in df else "sequence_id",
                                      kind="stable"))
        offset += len(ids)
    return LabelledData(pd.concat(samples, ignore_index=True),
                        pd.concat(sequences, ignore_index=True),
                        {"parts": {n: dict(d.report) for n, d in parts.items()}}, rates.pop(),
                        " + ".join(d.source for d in parts.values()))


__all__ = ["LabelledData", "label_by_distance", "label_by_events", "SEQUENCE_COLUMNS",
           "EARLY_POSITIVE_MODES", "WINDOW_ANCHORS", "anchor_window", "horizon_target",
           "concat_labelled"]
