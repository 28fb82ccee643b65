"""One frame in and out of the online predictor: the people of a frame, and what it did.

* :func:`persons_columns` -- a frame's people (DataFrame, mapping of columns, mapping of
  persons, list of records) as track ids and float arrays of ``x, y`` (m) and
  ``torso_yaw, head_yaw`` (rad).
* :class:`FrameResult` -- per track: probability, distance (m), sequence key; started and
  ended sequences (:class:`SequenceEnd`).

Units: seconds, metres, radians; robot frame (x forward, y left, yaw CCW from x).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import pandas as pd

__all__ = ["OnlineInputError", "FIELDS", "persons_columns", "SequenceEnd", "FrameResult",
           "LazyFrame"]


class OnlineInputError(ValueError):
    """Bad input to the online predictor that it refuses (e.g. time going backwards, strict)."""


FIELDS = ("x", "y", "torso_yaw", "head_yaw")


def persons_columns(persons: Any) -> tuple[list, dict[str, np.ndarray | None]]:
    """Normalise one frame's people into (track ids, {field: float array or None}).

    Accepts a DataFrame, a mapping of columns (``{"track_id": [...], "x": [...], ...}``), a
    mapping ``{track_id: {"x": .., "y": .., ...}}``, or an iterable of mappings / objects with
    attributes. Missing fields become NaN; a field absent for everybody becomes None.
    """
    if persons is None:
        return [], {f: None for f in FIELDS}
    if isinstance(persons, pd.DataFrame):
        if "track_id" not in persons.columns:
            raise OnlineInputError("persons DataFrame needs a 'track_id' column")
        ids = persons["track_id"].tolist()
        cols = {f: (persons[f].to_numpy(dtype=float) if f in persons.columns else None)
                for f in FIELDS}
        return ids, cols
    if isinstance(persons, Mapping):
        if "track_id" in persons:
            ids = persons["track_id"]
            ids = ids.tolist() if isinstance(ids, np.ndarray) else list(ids)
            cols = {}
            for f in FIELDS:
                v = persons.get(f)
                cols[f] = None if v is None else np.asarray(v, dtype=float).reshape(-1)
            return ids, cols
        items = list(persons.items())
        ids = [k for k, _ in items]
        rows = [v for _, v in items]
    else:
        rows = list(persons)
        ids = []
        for r in rows:
            tid = r.get("track_id") if isinstance(r, Mapping) else getattr(r, "track_id", None)
            ids.append(tid)
    cols = {}
    for f in FIELDS:
        vals = []
        seen = False
        for r in rows:
            v = r.get(f) if isinstance(r, Mapping) else getattr(r, f, None)
            if v is None:
                vals.append(np.nan)
            else:
                seen = True
                try:
                    vals.append(float(v))
                except (TypeError, ValueError):
                    vals.append(np.nan)
        cols[f] = np.asarray(vals, dtype=float) if seen else None
    return ids, cols


@dataclass(frozen=True)
class SequenceEnd:
    """A sequence the predictor closed: why, and when (s)."""

    sequence_key: int
    track_id: Any
    t_start: float
    t_last: float
    n_steps: int
    reason: str          # "gap" (unseen or outside the social space > max_gap_s), "closed"


class FrameResult:
    """What one `IntentionPredictor.update` call did.

    Attributes
    ----------
    t : frame time (s).
    track_ids : list of the tracks with an active sequence after this frame.
    probabilities : (n,) latest probability of each (held between model steps and over short
        dropouts).
    distances_m : (n,) distance to the robot at each track's latest inside observation (m).
    sequence_keys : (n,) the predictor's unique key of each track's current sequence.
    peak : (n,) the highest probability of the model steps made during this frame (equal to
        ``probabilities`` unless the input is slower than the model rate); NaN where the track
        had no step this frame.
    started : keys of the sequences started this frame.
    ended : `SequenceEnd` of the sequences closed this frame.
    dropped : reason when the whole frame was dropped (time not increasing), else None.

    ``predictor.last_frame`` builds its arrays only when read, and is valid until the next
    ``update`` (read it, or copy what you need, before feeding the next frame).
    """

    def __init__(self, t, track_ids, probabilities, distances_m, sequence_keys, peak,
                 started=(), ended=(), dropped=None):
        self.t = t
        self.track_ids = track_ids
        self.probabilities = probabilities
        self.distances_m = distances_m
        self.sequence_keys = sequence_keys
        self.peak = peak
        self.started = list(started)
        self.ended = list(ended)
        self.dropped = dropped

    @classmethod
    def empty(cls, t: float, ended=(), dropped=None) -> "FrameResult":
        """A frame without tracks at ``t`` (s): the end of a replay, or a dropped frame."""
        return cls(t, [], np.zeros(0), np.zeros(0), np.zeros(0, np.int64), np.zeros(0),
                   ended=ended, dropped=dropped)

    def as_dict(self) -> dict:
        """``{track_id: probability}``."""
        return dict(zip(self.track_ids, np.asarray(self.probabilities).tolist()))

    def distances(self) -> dict:
        """``{track_id: distance (m)}``."""
        return dict(zip(self.track_ids, np.asarray(self.distances_m).tolist()))


class LazyFrame(FrameResult):
    """A FrameResult whose per-track arrays are built by the predictor on first access
    (``predictor.frame_arrays``); valid until the predictor's next frame."""

    _LAZY = ("track_ids", "probabilities", "distances_m", "sequence_keys", "peak")

    def __init__(self, pred, t, sl, peak, started, ended):
        self.t = t
        self.started = list(started)
        self.ended = list(ended)
        self.dropped = None
        self._pred = pred
        self._sl = sl
        self._peak_sel = peak
        self._frame_no = pred.stats["frames"]

    def __getattr__(self, name):
        if name not in LazyFrame._LAZY:
            raise AttributeError(name)
        pred = self.__dict__["_pred"]
        if pred.stats["frames"] != self.__dict__["_frame_no"]:
            raise RuntimeError("IntentionPredictor.last_frame is only valid until the next "
                               "update(); read it before feeding the next frame")
        self.__dict__.update(pred.frame_arrays(self.__dict__["_sl"],
                                               self.__dict__["_peak_sel"]))
        return self.__dict__[name]
