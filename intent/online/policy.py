"""The robot's reaction policy: per-person probabilities -> engage / release (paper, sec. 3.2).

Units: seconds, metres.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd

from ..models.calibration import PAPER_THRESHOLD
from .frames import FrameResult

log = logging.getLogger("intent")

__all__ = ["ReactionEvent", "ReactionPolicy"]


@dataclass(frozen=True)
class ReactionEvent:
    """A reaction of the robot: ``kind`` is ``"engage"`` or ``"release"``.

    ``t`` (s), ``track_id``, ``sequence_key`` (predictor's key, or the track id), the
    ``probability`` and ``distance_m`` (m) of that person at the event, and the ``reason``.
    """

    t: float
    kind: str
    track_id: Any
    sequence_key: Any
    probability: float
    distance_m: float
    reason: str


class ReactionPolicy:
    """Turn per-person probabilities into the robot's reactions (paper, sec. 3.2).

    Reversible mode (default): the robot attends to the closest person whose probability is
    at or above ``threshold``. It emits ``engage(id)`` when it starts attending to someone and
    ``release(id)`` when it stops, with

    * hysteresis: the engaged person is kept while their probability stays at or above
      ``release_threshold`` (default ``threshold - 0.1``, floored at 0), and is released for a
      drop only once the probability has stayed below it for ``release_dwell_s`` (s): a
      calibrated (isotonic) probability jumps between plateaus, and a dip of a few frames
      below the band would otherwise release and re-engage the same person;
    * a minimum hold time: no release for a probability drop, and no switch to a closer
      candidate, within ``min_hold_s`` (s) of the engagement; a person whose sequence ends
      (left the social space, lost) is released at once;
    * switching: after the hold time, a candidate closer than the engaged person by more than
      ``switch_margin_m`` (m) takes over (release, then engage).

    Irreversible mode (``irreversible=True``), the decision simulated by
    `intent.evaluate.sequence_metrics`: each *sequence* is decided positive the first time its
    probability exceeds ``threshold`` (``>``; ``>=`` when ``inclusive=True``); that emits one
    ``engage`` and the decision is never withdrawn; a ``release`` with reason
    ``"sequence_ended"`` follows only when the sequence ends. `attended` is then the closest
    decided person.

    The threshold: ``threshold`` when given; else, with ``model`` (a `ModelBundle` or an
    `IntentionPredictor`), the operating point stored in the model file at training time;
    else the paper's 0.86. ``threshold_source`` says which; ``describe()`` prints it (and
    ``verbose=True`` prints it at construction).
    """

    def __init__(self, threshold: float | None = None, *, release_threshold: float | None = None,
                 min_hold_s: float = 1.0, switch_margin_m: float = 0.25,
                 release_dwell_s: float = 1.0, irreversible: bool = False, inclusive: bool | None = None,
                 model: Any = None, verbose: bool = False):
        if model is not None and hasattr(model, "threshold_source"):   # an IntentionPredictor
            threshold, source = ((float(threshold), "given by the caller")
                                 if threshold is not None
                                 else (model.threshold, model.threshold_source))
        elif model is not None:                                          # a ModelBundle
            threshold, source = model.threshold(threshold)
        elif threshold is not None:
            source = "given by the caller"
        else:
            threshold, source = PAPER_THRESHOLD, "the paper's operating point (no model given)"
        self.threshold_source = source
        threshold = float(threshold)
        if not 0.0 <= threshold <= 1.0:
            raise ValueError(f"threshold must be a probability in [0, 1], got {threshold}")
        if release_threshold is None:
            release_threshold = max(0.0, threshold - 0.1)
        release_threshold = float(release_threshold)
        if not 0.0 <= release_threshold <= threshold:
            raise ValueError(f"release_threshold must be in [0, threshold={threshold}], "
                             f"got {release_threshold}")
        if not min_hold_s >= 0:
            raise ValueError(f"min_hold_s must be >= 0 seconds, got {min_hold_s}")
        if not release_dwell_s >= 0:
            raise ValueError(f"release_dwell_s must be >= 0 seconds, got {release_dwell_s}")
        self.release_dwell_s = float(release_dwell_s)
        self._below_since: float | None = None
        self.threshold = threshold
        self.release_threshold = release_threshold
        self.min_hold_s = float(min_hold_s)
        self.switch_margin_m = float(switch_margin_m)
        self.irreversible = bool(irreversible)
        # reversible mode: ">= threshold" engages; irreversible: "> threshold" like
        # sequence_metrics, unless told otherwise
        self.inclusive = (not irreversible) if inclusive is None else bool(inclusive)
        self.events: list[ReactionEvent] = []
        self.engaged: Any = None               # track id attended to (reversible mode)
        self._engaged_key: Any = None
        self._engaged_since = -math.inf
        self._decided: dict = {}               # irreversible: key -> (track_id, t)
        self._last = {}                        # track_id -> (p, d, key)
        self._t = None
        log.info("reaction policy: %s", self.describe())
        if verbose:
            print(self.describe())

    def describe(self) -> str:
        """One line: the threshold in use and where it came from."""
        mode = "irreversible" if self.irreversible else (
            f"release below {self.release_threshold:.3g} for {self.release_dwell_s:g} s, "
            f"hold {self.min_hold_s:g} s")
        return f"threshold {self.threshold:.3g} ({self.threshold_source}); {mode}"

    def _above(self, p: float) -> bool:
        return p >= self.threshold if self.inclusive else p > self.threshold

    def _emit(self, t, kind, tid, key, p, d, reason) -> ReactionEvent:
        e = ReactionEvent(float(t), kind, tid, key, float(p), float(d), reason)
        self.events.append(e)
        return e

    @property
    def attended(self) -> Any:
        """Track id the robot is attending to now (None when nobody)."""
        if not self.irreversible:
            return self.engaged
        best, best_d = None, math.inf
        for key, (tid, _) in self._decided.items():
            last = self._last.get(tid)
            if last is not None and last[2] == key and last[1] < best_d:
                best, best_d = tid, last[1]
        return best

    def step(self, frame: FrameResult) -> list[ReactionEvent]:
        """React to one `IntentionPredictor` frame (``predictor.last_frame``)."""
        if frame.dropped:
            return []
        peak = frame.peak
        p = frame.probabilities
        if self.irreversible and peak is not None and len(peak) == len(p):
            p = np.where(np.isnan(peak), p, np.fmax(peak, p))
        return self.update(frame.t, dict(zip(frame.track_ids, np.asarray(p).tolist())),
                           frame.distances(),
                           dict(zip(frame.track_ids, np.asarray(frame.sequence_keys).tolist())),
                           ended=frame.ended)

    def update(self, t: float, probabilities: Mapping, distances: Mapping | None = None,
               sequence_keys: Mapping | None = None, *, ended: Iterable = ()
               ) -> list[ReactionEvent]:
        """React to one frame: ``{track_id: p}``, ``{track_id: distance m}``, returns events.

        ``distances`` default to 0 for everybody (then the choice among candidates is by
        probability). ``sequence_keys`` (``{track_id: key}``) tell a reused track id from the
        person who had it before; without them a track absent from ``probabilities`` for a
        frame is taken as ended.
        """
        t = float(t)
        out: list[ReactionEvent] = []
        dist = distances or {}
        keys = sequence_keys or {}
        cur = {tid: (float(pv), float(dist.get(tid, 0.0)), keys.get(tid, tid))
               for tid, pv in probabilities.items() if pv is not None and math.isfinite(pv)}
        ended_keys = {getattr(e, "sequence_key", e) for e in ended}
        if self.irreversible:
            for key in list(self._decided):
                tid, _ = self._decided[key]
                now = cur.get(tid)
                if key in ended_keys or now is None or now[2] != key:
                    last = self._last.get(tid, (float("nan"), float("nan"), key))
                    out.append(self._emit(t, "release", tid, key, last[0], last[1],
                                          "sequence_ended"))
                    del self._decided[key]
            for tid, (pv, dv, key) in sorted(cur.items(), key=lambda kv: kv[1][1]):
                if key not in self._decided and self._above(pv):
                    self._decided[key] = (tid, t)
                    out.append(self._emit(t, "engage", tid, key, pv, dv, "threshold_crossed"))
            self._last = cur
            self._t = t
            return out
        # reversible
        if self.engaged is not None:
            now = cur.get(self.engaged)
            gone = now is None or now[2] != self._engaged_key or self._engaged_key in ended_keys
            held = t - self._engaged_since >= self.min_hold_s - 1e-12
            if gone:
                last = self._last.get(self.engaged, (float("nan"), float("nan"), None))
                out.append(self._emit(t, "release", self.engaged, self._engaged_key, last[0],
                                      last[1], "sequence_ended"))
                self.engaged = self._engaged_key = None
            elif now[0] < self.release_threshold:
                if self._below_since is None:
                    self._below_since = t
                if held and t - self._below_since >= self.release_dwell_s - 1e-12:
                    out.append(self._emit(t, "release", self.engaged, self._engaged_key,
                                          now[0], now[1], "probability_dropped"))
                    self.engaged = self._engaged_key = None
                    self._below_since = None
            else:
                self._below_since = None
        candidates = [(dv, -pv, str(tid), tid) for tid, (pv, dv, key) in cur.items()
                      if self._above(pv)]
        if candidates:
            dv, npv, _, best = min(candidates)
            if self.engaged is None:
                pv, dv, key = cur[best]
                out.append(self._emit(t, "engage", best, key, pv, dv, "closest_above_threshold"))
                self.engaged, self._engaged_key, self._engaged_since = best, key, t
                self._below_since = None
            elif best != self.engaged:
                pe, de, ke = cur[self.engaged]
                held = t - self._engaged_since >= self.min_hold_s - 1e-12
                if held and dv < de - self.switch_margin_m:
                    out.append(self._emit(t, "release", self.engaged, ke, pe, de,
                                          "closer_person"))
                    pv, dv, key = cur[best]
                    out.append(self._emit(t, "engage", best, key, pv, dv, "closer_person"))
                    self.engaged, self._engaged_key, self._engaged_since = best, key, t
                    self._below_since = None
        self._last = cur
        self._t = t
        return out

    @staticmethod
    def empty_events() -> pd.DataFrame:
        return pd.DataFrame(columns=["t", "kind", "track_id", "sequence_key", "probability",
                                     "distance_m", "reason"])

    def events_frame(self) -> pd.DataFrame:
        """All events so far as a DataFrame (t, kind, track_id, sequence_key, probability,
        distance_m, reason)."""
        if not self.events:
            return self.empty_events()
        return pd.DataFrame([e.__dict__ for e in self.events])
