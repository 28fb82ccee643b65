"""The online predictor: every tracked person, every frame, batched (paper, sec. 3.2).

:class:`IntentionPredictor` -- ``update(t, persons) -> {track_id: probability}`` once per
frame. It reproduces the offline pipeline (:func:`intent.segment` -> feature set -> model)
*causally*: the same sequences, the same uniform time grid ``t0 + k / rate_hz``, the same
zero-order hold (each grid sample the last observation at or before its time), the same
causal velocity, and for the LSTM the same hidden state, stepped in numpy for all people of a
frame at once (`intent.online.engines`).

Units: seconds, metres, radians; robot frame (x forward, y left, yaw CCW from x).
"""
from __future__ import annotations

import math
import os
from itertools import repeat as _repeat
from typing import Any

import numpy as np

from ..config import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M
from ..features import (VELOCITY_COLUMNS, LOOKAHEAD_COLUMNS, VELOCITY_TAU_S, cue_columns,
                        get_feature_set)
from ..models.bundle import ModelBundle
from ..models.model_file import load_model
from ..models.calibration import PAPER_THRESHOLD
from ..schema import wrap_angle
from .engines import make_engine
from .frames import FrameResult, LazyFrame, OnlineInputError, SequenceEnd, persons_columns
from .slots import TrackSlots

__all__ = ["IntentionPredictor"]

#: slack (in grid steps) when deciding whether a grid time has been reached, and whether an
#: observation is at a grid time: the same as :data:`intent.segment.GRID_EPS`.
_GRID_EPS = 1e-9
_TWO_PI = 2.0 * np.pi
#: the yaw feature columns: (function, which yaw)
_TRIG = {"sin_torso_yaw": (np.sin, "torso"), "cos_torso_yaw": (np.cos, "torso"),
         "sin_head_yaw": (np.sin, "head"), "cos_head_yaw": (np.cos, "head")}


def _unwrap(raw: np.ndarray, raw_prev: np.ndarray, unw_prev: np.ndarray) -> np.ndarray:
    """Yaw (rad) ``raw`` unwrapped to continue each track's unwrapped yaw ``unw_prev`` from
    its previous raw value ``raw_prev`` (the step taken in (-pi, pi]); ``raw`` where the
    previous value is not finite."""
    dd = raw - raw_prev
    unw = unw_prev + (np.mod(dd + np.pi, _TWO_PI) - np.pi)
    return np.where(np.isfinite(unw), unw, raw)


def _as_index(sl: np.ndarray) -> Any:
    """``sl`` as a slice when the slots are contiguous and ascending (the steady state: the
    state is then indexed with views), else ``sl``."""
    m_all = len(sl)
    if sl[-1] - sl[0] == m_all - 1 and (m_all == 1 or bool((np.diff(sl) == 1).all())):
        return slice(int(sl[0]), int(sl[0]) + m_all)
    return sl


class IntentionPredictor(TrackSlots):
    """Per-frame, multi-person intention prediction that reproduces the offline pipeline.

    Parameters
    ----------
    model : a `intent.models.bundle.ModelBundle` (from `load_model`), a path to a model file, or a
        fitted estimator (then ``feature_set`` and ``rate_hz`` are required).
    feature_set : feature set name; checked against the bundle's when both are given.
    rate_hz : model sample rate (Hz); default the bundle's.
    social_radius_m : radius of the social space (m); default the bundle's (paper: 4 m).
    max_gap_s : a track unseen -- lost, or outside the social space -- for longer than this
        (s) ends its sequence; the next sighting inside starts a new one (as `intent.segment`).
    on_bad_time : ``"drop"`` (default) or ``"raise"``: what to do with a frame whose time is
        not after the previous frame's (time going backwards, duplicate frame). Dropped frames
        change no state, are counted in ``stats`` and return the previous output.
    record_steps : keep every model step (sequence key, track id, grid time, probability) for
        `steps` -- for tests and replay; costs memory.
    velocity_tau_s : time constant of the causal velocity filter (s), feature set f6.
    dtype : float type of the LSTM arithmetic (float32 like torch, or float64).
    capacity : initial number of track slots (grows as needed).
    calibrated : apply the model file's calibration (`intent.models.calibration`) to every probability,
        as `ModelBundle.predict_proba` does (default True; no effect without one).
    threshold : the engagement threshold this predictor's probabilities are meant for; None
        (default) takes the model file's operating point (else the paper's 0.86). See
        ``threshold`` and ``threshold_source``; `ReactionPolicy(model=predictor)` uses them.

    Behaviour (documented choices)
    ------------------------------
    * A sequence starts at the first valid observation inside the social space; a model step
      is made at every grid time ``t0 + k / rate_hz`` once an observation at or after it has
      arrived, with the last valid inside observation at or before the grid time (the
      current one when it is at the grid time, else the previous one): the zero-order hold
      of `intent.segment`, which uses no observation after the grid time either.
    * Observations outside the social space are ignored (like `segment`): the sequence goes
      on if the person is back inside within ``max_gap_s``, else it ends.
    * A person with NaN or missing x / y, or a missing yaw the model needs, is skipped for that
      frame (counted in ``stats["persons_skipped_invalid"]``); offline, `segment` would have
      used the row's position, so results then differ slightly from offline for that track.
    * A track id seen twice in one frame: the first row is used, the others counted.
    * A track id that reappears after its sequence ended (gap, or reused by the tracker)
      starts a new sequence with a fresh state.
    * The output holds every track with an active sequence (also during a short dropout,
      with its last probability); a track absent from the output has no sequence.
    """

    def __init__(self, model: Any, *, feature_set: str | None = None,
                 rate_hz: float | None = None, social_radius_m: float | None = None,
                 max_gap_s: float | None = None, on_bad_time: str = "drop",
                 record_steps: bool = False, velocity_tau_s: float = VELOCITY_TAU_S,
                 dtype: Any = np.float32, capacity: int = 64, calibrated: bool = True,
                 threshold: float | None = None):
        if isinstance(model, (str, os.PathLike)):
            model = load_model(model, feature_set=feature_set)
        estimator, feature_set, rate_hz, social_radius_m, max_gap_s = self._settings(
            model, feature_set, rate_hz, social_radius_m, max_gap_s)
        if on_bad_time not in ("drop", "raise"):
            raise ValueError(f"on_bad_time must be 'drop' or 'raise', got {on_bad_time!r}")
        self._operating_point(calibrated, threshold)
        self.estimator = estimator
        self.feature_set = get_feature_set(feature_set)
        self.rate_hz = float(rate_hz)
        self.social_radius_m = float(DEFAULT_SOCIAL_RADIUS_M if social_radius_m is None
                                     else social_radius_m)
        self.max_gap_s = float(DEFAULT_MAX_GAP_S if max_gap_s is None else max_gap_s)
        if not (self.rate_hz > 0 and math.isfinite(self.rate_hz)):
            raise ValueError(f"rate_hz must be a positive number of Hz, got {rate_hz}")
        self.on_bad_time = on_bad_time
        self.record_steps = bool(record_steps)
        self.velocity_tau_s = float(velocity_tau_s)
        self._need_torso = "torso_yaw" in self.feature_set.needs
        self._need_head = "head_yaw" in self.feature_set.needs
        self.n_features = len(self.feature_set.columns)
        self.engine = make_engine(estimator, self.n_features, self.feature_set.name, dtype)
        self._init_slots(max(int(capacity), 1))
        self.last_frame: FrameResult | None = None
        self.stats: dict[str, int] = {
            "frames": 0, "frames_dropped_time_backwards": 0, "frames_dropped_duplicate_time": 0,
            "person_observations": 0, "persons_skipped_invalid": 0,
            "persons_skipped_duplicate_id": 0, "observations_outside_social_space": 0,
            "sequences_started": 0, "sequences_ended": 0, "model_steps": 0,
        }
        self._a_vel = (1.0 / self.rate_hz) / (self.velocity_tau_s + 1.0 / self.rate_hz)

    def _settings(self, model, feature_set, rate_hz, social_radius_m, max_gap_s):
        """The estimator and the segmentation settings: the bundle's unless given (sets
        ``self.bundle``, None for a bare estimator)."""
        if isinstance(model, ModelBundle):
            model.check_feature_set(feature_set)
            self.bundle = model
            return (model.estimator, model.feature_set,
                    model.rate_hz if rate_hz is None else rate_hz,
                    model.social_radius_m if social_radius_m is None else social_radius_m,
                    model.max_gap_s if max_gap_s is None else max_gap_s)
        self.bundle = None
        if feature_set is None:
            raise ValueError("IntentionPredictor(estimator) needs feature_set= "
                             "(or pass a ModelBundle / model file)")
        return (model, feature_set, DEFAULT_RATE_HZ if rate_hz is None else rate_hz,
                social_radius_m, max_gap_s)

    def _operating_point(self, calibrated: bool, threshold: float | None) -> None:
        """``calibration``, ``threshold`` and ``threshold_source`` (see the class notes)."""
        if self.bundle is not None:
            self.calibration = self.bundle.calibration if calibrated else None
            self.threshold, self.threshold_source = self.bundle.threshold(threshold)
        else:
            self.calibration = None
            self.threshold, self.threshold_source = (
                (float(threshold), "given by the caller") if threshold is not None
                else (PAPER_THRESHOLD, "the paper's operating point (a bare estimator "
                                       "carries none)"))

    # -- the frame update ------------------------------------------------------------------
    def update(self, t: float, persons: Any) -> dict:
        """Process one frame at time ``t`` (s); returns ``{track_id: probability}``.

        ``persons``: the people tracked in this frame, with ``track_id``, ``x``, ``y`` (m) and
        ``torso_yaw``, ``head_yaw`` (rad) -- a DataFrame, a mapping of columns (fastest: numpy
        arrays), a mapping ``{track_id: {...}}`` or a list of mappings. Yaw may be absent when
        the model's feature set does not need it.

        The result holds every track with an active sequence (see the class notes);
        `last_frame` holds the details (distances, sequence keys, started / ended).

        Steps: drop a frame not after the previous one (`_drop_frame`); end the sequences of
        tracks unseen > ``max_gap_s`` (`_end_stale`); keep the valid persons inside the social
        space (`_select`); give each a slot, starting new sequences (`_slots`); unwrap the
        yaw (`_unwrap`); step the model at every grid time reached (`_resample_and_step`);
        keep the observation for the next frame (`_commit`).
        """
        t = float(t)
        if not math.isfinite(t):
            raise OnlineInputError(f"frame time must be a finite number of seconds, got {t}")
        if self._last_frame_t is not None and t <= self._last_frame_t:
            return self._drop_frame(t)
        self._last_frame_t = t
        self.stats["frames"] += 1
        ids, cols = persons_columns(persons)
        ended: list[SequenceEnd] = []
        started: list[int] = []
        self._end_stale(t, ended)
        sel, d = self._select(t, ids, cols)
        if len(sel) == 0:
            return self._finish(t, np.zeros(0, np.intp), np.zeros(0), started, ended)
        sl = self._slots(ids, sel, t, cols, started)
        ty, hy = cols["torso_yaw"], cols["head_yaw"]
        cty = None if ty is None else _unwrap(ty[sel], self._raw_ty[sl], self._unw_ty[sl])
        chy = None if hy is None else _unwrap(hy[sel], self._raw_hy[sl], self._unw_hy[sl])
        idx_all = _as_index(sl)
        cx, cy = cols["x"][sel], cols["y"][sel]
        peak = self._resample_and_step(t, sl, idx_all, cx, cy, cty, chy)
        self._commit(t, idx_all, cx, cy, d[sel], ty, hy, sel, cty, chy)
        sel_ids = ids if len(sel) == len(ids) else [ids[i] for i in sel.tolist()]
        return self._finish(t, idx_all, peak, started, ended, sel_ids)

    def _drop_frame(self, t: float) -> dict:
        """A frame whose time is not after the previous one: raise, or count it and return
        the previous output (no state changes)."""
        prev = self._last_frame_t
        kind = "duplicate_time" if t == prev else "time_backwards"
        if self.on_bad_time == "raise":
            raise OnlineInputError(
                f"frame at t={t!r} s is not after the previous frame (t={prev!r} s): "
                f"{kind.replace('_', ' ')}; pass frames in time order or use "
                "on_bad_time='drop'")
        self.stats["frames_dropped_" + kind] += 1
        lf = self.last_frame
        if lf is None:
            self.last_frame = FrameResult.empty(t, dropped=kind)
        else:
            self.last_frame = FrameResult(t, lf.track_ids, lf.probabilities, lf.distances_m,
                                          lf.sequence_keys, np.full(len(lf.track_ids), np.nan),
                                          dropped=kind)
        return dict(self._out)

    def _end_stale(self, t: float, ended: list) -> None:
        """End the sequences whose track has been unseen (inside the social space) for more
        than ``max_gap_s`` at ``t`` (s)."""
        if self._slot_of:
            stale = np.flatnonzero(self._active & (t - self._last_t > self.max_gap_s))
            for s in stale.tolist():
                self._end(s, "gap", ended)

    def _select(self, t: float, ids: list, cols: dict) -> tuple[np.ndarray, np.ndarray | None]:
        """Indices of the frame's valid persons inside the social space, and every person's
        distance to the robot (m); counts the skipped ones in ``stats``."""
        n = len(ids)
        if n == 0:
            return np.zeros(0, np.intp), None
        self.stats["person_observations"] += n
        x, y = cols["x"], cols["y"]
        if x is None or y is None:
            raise OnlineInputError("every frame needs x and y (m) for its persons")
        if len(x) != n or len(y) != n:
            raise OnlineInputError(f"frame at t={t} s: {n} track ids but {len(x)} x values")
        valid = self._valid(t, ids, cols)
        self.stats["persons_skipped_invalid"] += int(n - valid.sum())
        d = np.hypot(x, y)
        inside = valid & (d <= self.social_radius_m)
        self.stats["observations_outside_social_space"] += int((valid & ~inside).sum())
        return np.flatnonzero(inside), d

    def _valid(self, t: float, ids: list, cols: dict) -> np.ndarray:
        """Persons with finite x, y and the yaw the model needs; of a track id given twice,
        the first row (the others counted in ``stats``)."""
        valid = np.isfinite(cols["x"]) & np.isfinite(cols["y"])
        for need, name in ((self._need_torso, "torso_yaw"), (self._need_head, "head_yaw")):
            if need:
                if cols[name] is None:
                    raise OnlineInputError(
                        f"feature set {self.feature_set.name} needs {name} but the frame at "
                        f"t={t} s has none; this tracker gives positions only: use a model "
                        "trained on f1 or f3")
                yaw = np.asarray(cols[name], dtype=float)
                big = np.isfinite(yaw) & (np.abs(yaw) > 2 * np.pi + 0.1)
                if big.any():                     # degrees are ambiguous: refuse, not guess
                    raise OnlineInputError(
                        f"frame at t={t} s: {name} of track {ids[int(np.flatnonzero(big)[0])]} "
                        f"is {yaw[big][0]:g}, beyond 2*pi: the angles look like degrees. The "
                        f"predictor takes radians: pass numpy.deg2rad({name}).")
                valid &= np.isfinite(yaw)
        if len(set(ids)) < len(ids):                    # duplicate ids: keep the first row
            seen: set = set()
            for i, tid in enumerate(ids):
                if tid in seen:
                    if valid[i]:
                        valid[i] = False
                    self.stats["persons_skipped_duplicate_id"] += 1
                seen.add(tid)
        return valid

    def _slots(self, ids: list, sel: np.ndarray, t: float, cols: dict,
               started: list) -> np.ndarray:
        """The state slot of each selected person; a track without a sequence starts one."""
        n = len(ids)
        get = self._slot_of.get
        if len(sel) == n:
            sl = np.array(list(map(get, ids, _repeat(-1, n))), dtype=np.intp)
        else:
            sl = np.array([get(ids[i], -1) for i in sel.tolist()], dtype=np.intp)
        new = sl < 0
        if new.any():
            self._start_sequences(sl, new, sel, ids, t, cols, started)
        return sl

    def _start_sequences(self, sl, new, sel, ids, t: float, cols: dict, started: list) -> None:
        """Allocate a slot to each new track (``sl[new]`` filled in) and start its sequence
        at its observation at ``t`` (s): fresh model state, zero velocity."""
        new_idx = np.flatnonzero(new)
        if len(new_idx) > len(self._free):
            self._grow(len(new_idx) - len(self._free))
        for j in new_idx.tolist():
            s = self._free.pop()
            tid = ids[int(sel[j])]
            self._slot_of[tid] = s
            self._tid[s] = tid
            self._key[s] = self._next_key
            started.append(self._next_key)
            self._next_key += 1
            self._active[s] = True
            sl[j] = s
        ns = sl[new]
        rows = sel[new]
        self._t0[ns] = t
        self._last_t[ns] = t
        self._last_x[ns] = cols["x"][rows]
        self._last_y[ns] = cols["y"][rows]
        self._k_next[ns] = 0
        self.engine.reset(ns)
        self._vx[ns] = 0.0
        self._vy[ns] = 0.0
        self._gt[ns] = np.nan
        for name, raw, unw in (("torso_yaw", self._raw_ty, self._unw_ty),
                               ("head_yaw", self._raw_hy, self._unw_hy)):
            if cols[name] is not None:
                raw[ns] = cols[name][rows]
                unw[ns] = cols[name][rows]
        self.stats["sequences_started"] += int(new.sum())

    def _resample_and_step(self, t, sl, idx_all, cx, cy, cty, chy) -> np.ndarray:
        """Step the model at every grid time ``t0 + k / rate_hz`` (s) reached by the frame at
        ``t``, each with the track's observation at or before it: the current one at a grid
        time within ``_GRID_EPS`` steps of ``t``, the previous one at the earlier grid times;
        returns the highest probability of each person's steps this frame (NaN: no step)."""
        t0 = self._t0[sl]
        k_next = self._k_next[sl]
        steps = (t - t0) * self.rate_hz
        k_hi = np.floor(steps + _GRID_EPS).astype(np.int64)
        count = k_hi - k_next + 1
        count[count < 0] = 0
        peak = np.full(len(sl), np.nan)
        max_count = int(count.max()) if len(count) else 0
        for r in range(max_count):
            m = count > r if max_count > 1 or not (count == 1).all() else slice(None)
            ss = idx_all if isinstance(m, slice) else sl[m]
            k = k_next[m] + r
            g = t0[m] + k / self.rate_hz
            now = steps[m] <= k + _GRID_EPS
            gx = np.where(now, cx[m], self._last_x[ss])
            gy = np.where(now, cy[m], self._last_y[ss])
            gty = None if cty is None else np.where(now, cty[m], self._unw_ty[ss])
            ghy = None if chy is None else np.where(now, chy[m], self._unw_hy[ss])
            p = self.engine.step(self._features(ss, g, gx, gy, gty, ghy), ss)
            if self.calibration is not None:
                p = self.calibration(p)
            self._prob[ss] = p
            if isinstance(m, slice):
                peak = p.copy() if r == 0 else np.maximum(peak, p)
            else:
                peak[m] = np.where(np.isnan(peak[m]), p, np.maximum(peak[m], p))
            if self.record_steps:
                self._record(ss, g, k, p)
            self.stats["model_steps"] += len(g)
        self._k_next[idx_all] = k_next + count
        return peak

    def _commit(self, t, ia, cx, cy, d_sel, ty, hy, sel, cty, chy) -> None:
        """Keep the current observation (time s, position m, raw and unwrapped yaw rad) of
        the selected persons: the held values of the next frame's earlier grid times."""
        self._last_t[ia] = t
        self._last_x[ia] = cx
        self._last_y[ia] = cy
        self._dist[ia] = d_sel
        if ty is not None:
            self._raw_ty[ia] = ty[sel]
            self._unw_ty[ia] = cty
        if hy is not None:
            self._raw_hy[ia] = hy[sel]
            self._unw_hy[ia] = chy

    def _finish(self, t, sl, peak, started, ended, sel_ids=None) -> dict:
        out = self._out
        if sel_ids:
            out.update(zip(sel_ids, self._prob[sl].tolist()))
        self.last_frame = LazyFrame(self, t, sl, peak, started, ended)
        return dict(out)

    def _features(self, ss, g, gx, gy, gty, ghy) -> np.ndarray:
        """The feature rows (m, k) of grid samples, in the feature set's column order.

        Not `intent.features.feature_matrix`: that takes a DataFrame of whole sequences (a
        frame here would cost a DataFrame per step) and the yaw there is wrapped before sin /
        cos, here unwrapped (the same angle, last-bit different numbers); the velocity is one
        step of the same filter (`_velocity`, once per step), and the look-ahead cues the same
        function of it (`intent.features.cue_columns`)."""
        cols = []
        names = self.feature_set.columns
        vx = vy = None
        if any(n in VELOCITY_COLUMNS for n in names):
            vx, vy = self._velocity(ss, g, gx, gy)
        cues = cue_columns(gx, gy, vx, vy) if any(n in LOOKAHEAD_COLUMNS for n in names) else {}
        for name in names:
            if name == "x":
                cols.append(gx)
            elif name == "y":
                cols.append(gy)
            elif name == "d":
                cols.append(np.hypot(gx, gy))
            elif name == "torso_yaw":
                cols.append(wrap_angle(gty))
            elif name in _TRIG:
                fn, field = _TRIG[name]
                cols.append(fn(gty if field == "torso" else ghy))
            elif name == "vx":
                cols.append(vx)
            elif name == "vy":
                cols.append(vy)
            elif name in cues:
                cols.append(cues[name])
            else:  # pragma: no cover - a feature set added without online support
                raise NotImplementedError(f"online feature column {name!r}")
        return np.column_stack(cols)

    def _velocity(self, ss, g, gx, gy):
        """Causal velocity (m/s) on the grid: `intent.features.causal_velocity`, one step."""
        gt = self._gt[ss]
        first = np.isnan(gt)
        with np.errstate(invalid="ignore", divide="ignore"):
            dt = g - gt
            a = self._a_vel
            vx = np.where(first, 0.0, a * (gx - self._gx[ss]) / dt + (1 - a) * self._vx[ss])
            vy = np.where(first, 0.0, a * (gy - self._gy[ss]) / dt + (1 - a) * self._vy[ss])
        self._vx[ss], self._vy[ss] = vx, vy
        self._gx[ss], self._gy[ss], self._gt[ss] = gx, gy, g
        return vx, vy
