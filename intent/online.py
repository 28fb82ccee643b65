"""Real-time use: multi-person prediction, the robot's reaction policy, self-supervised loop.

The paper's deployment (sections 2.3, 3.2, 4.2): the classifier runs on every tracked person
at the sensor's frame rate, the robot attends to the closest person predicted to interact, and
it keeps collecting self-labelled sequences and retraining from scratch on all of them.

* :class:`IntentionPredictor` -- ``update(t, persons) -> {track_id: probability}`` once per
  frame. It reproduces the offline pipeline (:func:`intent.segment` -> feature set -> model)
  *causally*: the same sequences, the same uniform time grid ``t0 + k / rate_hz``, the same
  linear interpolation, the same causal velocity, and for the LSTM the same hidden state,
  stepped in numpy for all people of a frame at once (one matmul per layer).
* :class:`ReactionPolicy` -- probabilities -> ``engage`` / ``release`` events (hysteresis,
  minimum hold time), or the irreversible decision of :func:`intent.evaluate.sequence_metrics`.
* :class:`SequenceStore` -- an append-only, crash-safe on-disk store of labelled sequences.
* :class:`SelfSupervisedCollector` -- labels each finished track (distance heuristic, external
  events, or your own labeller), appends it to the store, and ``retrain()`` trains a new model
  version from scratch on everything stored, with its metrics.

Units: seconds, metres, radians; robot frame (x forward, y left).
"""
from __future__ import annotations

import hashlib
import io
import json
import logging
import math
import os
import re
import tempfile
import time
import uuid
import warnings
from itertools import repeat as _repeat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from .features import FEATURE_SETS, VELOCITY_TAU_S, get_feature_set
from .models.bundle import fsync_dir as _fsync_dir
from .schema import wrap_angle
from .segment import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M

log = logging.getLogger("intent")

__all__ = [
    "OnlineInputError",
    "FrameResult",
    "SequenceEnd",
    "IntentionPredictor",
    "NumpyLSTM",
    "ReactionEvent",
    "ReactionPolicy",
    "SequenceStore",
    "StoreWarning",
    "SelfSupervisedCollector",
    "RetrainResult",
    "replay",
    "frames_of",
    "busy_window",
    "engagement_table",
    "engagement_summary",
    "plot_filmstrip",
    "ssl_over_days",
]

#: slack (in grid steps) when deciding whether a grid time has been reached: the same as
#: :func:`intent.segment.uniform_grid`.
_GRID_EPS = 1e-9
_TWO_PI = 2.0 * np.pi


class OnlineInputError(ValueError):
    """Bad input to the online predictor that it refuses (e.g. time going backwards, strict)."""


# ------------------------------------------------------------------------------------------
# the LSTM, stepped in numpy
# ------------------------------------------------------------------------------------------

class NumpyLSTM:
    """One time step of a fitted `intent.models.LSTMClassifier`, for a batch of people, in numpy.

    The torch weights are copied once. The input scaler is folded into the first layer, the
    two biases are summed, and the input/forget/output gate rows are pre-scaled by 1/2 so that
    ``sigmoid(z) = (1 + tanh(z/2)) / 2`` and ``tanh(z)`` come out of *one* ``tanh`` over all
    four gates: per layer one matmul ``[x, h] @ W`` and one ``tanh``. The state lives in
    per-layer buffers ``[input | h]`` of shape (capacity, in + H) so that a layer's input is a
    view (no concatenation) when the people of a frame occupy contiguous slots.

    ``dtype`` float32 (default, like torch) is about 3x faster than float64; both equal
    ``LSTMClassifier.predict_proba`` to about 1e-6.
    """

    def __init__(self, estimator: Any, dtype: Any = np.float32):
        module = getattr(estimator, "module_", None)
        scaler = getattr(estimator, "scaler_", None)
        lstm = getattr(module, "lstm", None)
        head = getattr(module, "head", None)
        if lstm is None or head is None or scaler is None:
            raise TypeError(
                f"{type(estimator).__name__} is not a fitted LSTMClassifier (needs scaler_ and "
                "module_.lstm / module_.head)")
        if lstm.bidirectional or getattr(lstm, "proj_size", 0) or not lstm.batch_first \
                or not lstm.bias:
            raise TypeError("NumpyLSTM supports a unidirectional batch_first LSTM with biases")
        self.dtype = np.dtype(dtype)
        H, L = int(lstm.hidden_size), int(lstm.num_layers)
        mean = np.asarray(scaler.mean_, float)
        scale = np.asarray(scaler.scale_, float)
        gate_scale = np.ones(4 * H)
        gate_scale[: 2 * H] = 0.5          # torch gate order: i, f, g, o
        gate_scale[3 * H:] = 0.5
        self.W: list[np.ndarray] = []
        self.b: list[np.ndarray] = []
        self.n_in: list[int] = []
        sd = {k: v.detach().cpu().double().numpy() for k, v in lstm.state_dict().items()}
        for layer in range(L):
            w_ih = sd[f"weight_ih_l{layer}"]
            w_hh = sd[f"weight_hh_l{layer}"]
            b = sd[f"bias_ih_l{layer}"] + sd[f"bias_hh_l{layer}"]
            if layer == 0:                 # fold (x - mean) / scale into the first layer
                b = b - w_ih @ (mean / scale)
                w_ih = w_ih / scale[None, :]
            W = np.concatenate([w_ih, w_hh], axis=1) * gate_scale[:, None]
            self.W.append(np.ascontiguousarray(W.T, dtype=self.dtype))   # (in + H, 4H)
            self.b.append((b * gate_scale).astype(self.dtype))
            self.n_in.append(int(w_ih.shape[1]))
        hsd = {k: v.detach().cpu().double().numpy() for k, v in head.state_dict().items()}
        self.w_head = (0.5 * hsd["weight"].reshape(-1)).astype(self.dtype)   # (H,)
        self.b_head = self.dtype.type(0.5 * float(hsd["bias"].reshape(-1)[0]))
        self.hidden_size, self.num_layers = H, L
        self.n_features = self.n_in[0]
        self.alloc(1)

    def alloc(self, cap: int) -> None:
        """(Re)allocate zero state for ``cap`` slots."""
        H = self.hidden_size
        self.buf = [np.zeros((cap, n + H), self.dtype) for n in self.n_in]
        self.c = [np.zeros((cap, H), self.dtype) for _ in self.n_in]

    def grow(self, cap: int) -> None:
        """Enlarge the state to ``cap`` slots, keeping the existing ones."""
        old_buf, old_c = self.buf, self.c
        n = old_buf[0].shape[0]
        self.alloc(cap)
        for a, b in zip(self.buf, old_buf):
            a[:n] = b
        for a, b in zip(self.c, old_c):
            a[:n] = b

    def reset(self, slots) -> None:
        """Zero the hidden and cell state of ``slots`` (a new sequence)."""
        for a in self.buf:
            a[slots] = 0
        for a in self.c:
            a[slots] = 0

    def hidden(self, slot: int) -> np.ndarray:
        """(L, H) hidden state of one slot (for inspection)."""
        return np.stack([b[slot, n:] for b, n in zip(self.buf, self.n_in)])

    def state_bytes(self) -> int:
        """Bytes of state per slot."""
        return sum(b.shape[1] for b in self.buf) * self.dtype.itemsize \
            + sum(c.shape[1] for c in self.c) * self.dtype.itemsize

    def step(self, X: np.ndarray, slots) -> np.ndarray:
        """Advance ``slots`` (index array or slice) one step with raw features ``X`` (m, k).

        Returns the probability of interaction at this step, shape (m,), float64.
        """
        H = self.hidden_size
        L = self.num_layers
        buf = self.buf
        buf[0][slots, : self.n_in[0]] = X
        hn = None
        for layer in range(L):
            n_in = self.n_in[layer]
            z = buf[layer][slots] @ self.W[layer]
            z += self.b[layer]
            np.tanh(z, out=z)
            # sigmoid(a) = 0.5 * (1 + tanh(a / 2)); the 1/2 is in the weights already
            z[:, :2 * H] += 1.0
            z[:, 3 * H:] += 1.0
            cl = z[:, H:2 * H] * self.c[layer][slots]
            cl += z[:, :H] * z[:, 2 * H:3 * H]
            cl *= 0.5
            self.c[layer][slots] = cl
            hn = np.tanh(cl, out=cl)
            hn *= z[:, 3 * H:]
            hn *= 0.5
            buf[layer][slots, n_in:] = hn
            if layer + 1 < L:
                buf[layer + 1][slots, :H] = hn
        return (0.5 + 0.5 * np.tanh(hn @ self.w_head + self.b_head)).astype(np.float64)


class _StaticEngine:
    """A static (per-sample) model: the probability of a step depends on that step only."""

    def __init__(self, estimator: Any):
        self.estimator = estimator

    def alloc(self, cap):
        pass

    def grow(self, cap):
        pass

    def reset(self, slots):
        pass

    def state_bytes(self) -> int:
        return 0

    def step(self, X, slots):
        return np.asarray(self.estimator.predict_proba(X), dtype=np.float64)[:, 1]


# ------------------------------------------------------------------------------------------
# per-frame input
# ------------------------------------------------------------------------------------------

_FIELDS = ("x", "y", "torso_yaw", "head_yaw")


def _persons_columns(persons: Any) -> tuple[list, dict[str, np.ndarray | None]]:
    """Normalise one frame's people into (track ids, {field: float array or None}).

    Accepts a DataFrame, a mapping of columns (``{"track_id": [...], "x": [...], ...}``), a
    mapping ``{track_id: {"x": .., "y": .., ...}}``, or an iterable of mappings / objects with
    attributes. Missing fields become NaN; a field absent for everybody becomes None.
    """
    if persons is None:
        return [], {f: None for f in _FIELDS}
    if isinstance(persons, pd.DataFrame):
        if "track_id" not in persons.columns:
            raise OnlineInputError("persons DataFrame needs a 'track_id' column")
        ids = persons["track_id"].tolist()
        cols = {f: (persons[f].to_numpy(dtype=float) if f in persons.columns else None)
                for f in _FIELDS}
        return ids, cols
    if isinstance(persons, Mapping):
        if "track_id" in persons:
            ids = persons["track_id"]
            ids = ids.tolist() if isinstance(ids, np.ndarray) else list(ids)
            cols = {}
            for f in _FIELDS:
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
    for f in _FIELDS:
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


# ------------------------------------------------------------------------------------------
# the predictor
# ------------------------------------------------------------------------------------------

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

    def as_dict(self) -> dict:
        """``{track_id: probability}``."""
        return dict(zip(self.track_ids, np.asarray(self.probabilities).tolist()))

    def distances(self) -> dict:
        """``{track_id: distance (m)}``."""
        return dict(zip(self.track_ids, np.asarray(self.distances_m).tolist()))


class _LazyFrame(FrameResult):
    """A FrameResult whose per-track arrays are built from the predictor on first access."""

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
        if name not in _LazyFrame._LAZY:
            raise AttributeError(name)
        pred = self.__dict__["_pred"]
        if pred.stats["frames"] != self.__dict__["_frame_no"]:
            raise RuntimeError("IntentionPredictor.last_frame is only valid until the next "
                               "update(); read it before feeding the next frame")
        tids = list(pred._slot_of.keys())
        slots = np.fromiter(pred._slot_of.values(), dtype=np.intp, count=len(tids))
        pk = np.full(pred._cap, np.nan)
        pk[self._sl] = self._peak_sel
        self.__dict__.update(track_ids=tids, probabilities=pred._prob[slots].copy(),
                             distances_m=pred._dist[slots].copy(),
                             sequence_keys=pred._key[slots].copy(), peak=pk[slots])
        return self.__dict__[name]


class IntentionPredictor:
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
      arrived, interpolating linearly between the last two valid inside observations (yaw
      unwrapped first, wrapped after) -- exactly what `intent.segment` does with hindsight.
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
        from .models.bundle import ModelBundle, load_model
        from .models.calibration import PAPER_THRESHOLD

        if isinstance(model, (str, os.PathLike)):
            model = load_model(model, feature_set=feature_set)
        if isinstance(model, ModelBundle):
            model.check_feature_set(feature_set)
            self.bundle = model
            estimator = model.estimator
            feature_set = model.feature_set
            rate_hz = model.rate_hz if rate_hz is None else rate_hz
            social_radius_m = model.social_radius_m if social_radius_m is None else social_radius_m
            max_gap_s = model.max_gap_s if max_gap_s is None else max_gap_s
        else:
            self.bundle = None
            estimator = model
            if feature_set is None:
                raise ValueError("IntentionPredictor(estimator) needs feature_set= "
                                 "(or pass a ModelBundle / model file)")
            if rate_hz is None:
                rate_hz = DEFAULT_RATE_HZ
        if on_bad_time not in ("drop", "raise"):
            raise ValueError(f"on_bad_time must be 'drop' or 'raise', got {on_bad_time!r}")
        if self.bundle is not None:
            self.calibration = self.bundle.calibration if calibrated else None
            self.threshold, self.threshold_source = self.bundle.threshold(threshold)
        else:
            self.calibration = None
            self.threshold, self.threshold_source = (
                (float(threshold), "given by the caller") if threshold is not None
                else (PAPER_THRESHOLD, "the paper's operating point (a bare estimator "
                                       "carries none)"))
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
        cols = self.feature_set.columns
        self._need_torso = "torso_yaw" in self.feature_set.needs
        self._need_head = "head_yaw" in self.feature_set.needs
        self._need_velocity = "vx" in cols
        self.n_features = len(cols)
        if getattr(estimator, "is_sequence_model", False):
            self.engine = NumpyLSTM(estimator, dtype=dtype)
            if self.engine.n_features != self.n_features:
                raise ValueError(
                    f"the model takes {self.engine.n_features} inputs but feature set "
                    f"{self.feature_set.name} has {self.n_features}")
        else:
            if not hasattr(estimator, "predict_proba"):
                raise TypeError(f"{type(estimator).__name__} has no predict_proba")
            self.engine = _StaticEngine(estimator)
        self._alloc(max(int(capacity), 1))
        self._slot_of: dict = {}
        self._free: list[int] = list(range(self._cap - 1, -1, -1))
        self._next_key = 0
        self._last_frame_t: float | None = None
        self._out: dict = {}
        self._steps: list[tuple] = []
        self.ended: list[SequenceEnd] = []
        self.last_frame: FrameResult | None = None
        self.stats: dict[str, int] = {
            "frames": 0, "frames_dropped_time_backwards": 0, "frames_dropped_duplicate_time": 0,
            "person_observations": 0, "persons_skipped_invalid": 0,
            "persons_skipped_duplicate_id": 0, "observations_outside_social_space": 0,
            "sequences_started": 0, "sequences_ended": 0, "model_steps": 0,
        }
        self._a_vel = (1.0 / self.rate_hz) / (self.velocity_tau_s + 1.0 / self.rate_hz)

    # -- state storage ---------------------------------------------------------------------
    _SCALARS = ("t0", "last_t", "last_x", "last_y", "raw_ty", "unw_ty", "raw_hy", "unw_hy",
                "prob", "dist", "gx", "gy", "gt", "vx", "vy")

    def _alloc(self, cap: int) -> None:
        self._cap = cap
        self.engine.alloc(cap)
        for name in self._SCALARS:
            setattr(self, "_" + name, np.zeros(cap))
        self._k_next = np.zeros(cap, dtype=np.int64)
        self._key = np.full(cap, -1, dtype=np.int64)
        self._active = np.zeros(cap, dtype=bool)
        self._tid: list = [None] * cap

    def _grow(self, need: int) -> None:
        old = self._cap
        new = max(2 * old, old + need)
        saved = {n: getattr(self, "_" + n) for n in self._SCALARS}
        k_next, key, active, tid = self._k_next, self._key, self._active, self._tid
        self._cap = new
        for name in self._SCALARS:
            setattr(self, "_" + name, np.zeros(new))
        self._k_next = np.zeros(new, dtype=np.int64)
        self._key = np.full(new, -1, dtype=np.int64)
        self._active = np.zeros(new, dtype=bool)
        self._tid = [None] * new
        self.engine.grow(new)
        for n, v in saved.items():
            getattr(self, "_" + n)[:old] = v
        self._k_next[:old] = k_next
        self._key[:old] = key
        self._active[:old] = active
        self._tid[:old] = tid
        self._free.extend(range(new - 1, old - 1, -1))

    @property
    def n_active(self) -> int:
        """Number of tracks with an active sequence."""
        return len(self._slot_of)

    def state_bytes(self) -> int:
        """Bytes of numeric state held per track slot (model state, filters, bookkeeping)."""
        return self.engine.state_bytes() + len(self._SCALARS) * 8 + 8 + 8 + 1 + 8

    # -- sequence bookkeeping --------------------------------------------------------------
    def _end(self, slot: int, reason: str, ended: list) -> None:
        tid = self._tid[slot]
        n_steps = int(self._k_next[slot])
        e = SequenceEnd(int(self._key[slot]), tid, float(self._t0[slot]),
                        float(self._last_t[slot]), n_steps, reason)
        ended.append(e)
        self.ended.append(e)
        self._active[slot] = False
        self._key[slot] = -1
        self._tid[slot] = None
        del self._slot_of[tid]
        self._out.pop(tid, None)
        self._free.append(slot)
        self.stats["sequences_ended"] += 1

    def close(self, t: float | None = None) -> list[SequenceEnd]:
        """End every active sequence (end of a recording, or shutting down)."""
        ended: list[SequenceEnd] = []
        for slot in list(self._slot_of.values()):
            self._end(slot, "closed", ended)
        return ended

    def reset(self) -> None:
        """Forget every track and the frame clock (keeps the model and the counters)."""
        self.close()
        self._last_frame_t = None

    def sequence_keys(self) -> dict:
        """``{track_id: key}`` of the active sequences (keys are unique per predictor)."""
        return {tid: int(self._key[s]) for tid, s in self._slot_of.items()}

    # -- the frame update ------------------------------------------------------------------
    def update(self, t: float, persons: Any) -> dict:
        """Process one frame at time ``t`` (s); returns ``{track_id: probability}``.

        ``persons``: the people tracked in this frame, with ``track_id``, ``x``, ``y`` (m) and
        ``torso_yaw``, ``head_yaw`` (rad) -- a DataFrame, a mapping of columns (fastest: numpy
        arrays), a mapping ``{track_id: {...}}`` or a list of mappings. Yaw may be absent when
        the model's feature set does not need it.

        The result holds every track with an active sequence (see the class notes);
        `last_frame` holds the details (distances, sequence keys, started / ended).
        """
        t = float(t)
        if not math.isfinite(t):
            raise OnlineInputError(f"frame time must be a finite number of seconds, got {t}")
        prev = self._last_frame_t
        if prev is not None and t <= prev:
            kind = "duplicate_time" if t == prev else "time_backwards"
            if self.on_bad_time == "raise":
                raise OnlineInputError(
                    f"frame at t={t!r} s is not after the previous frame (t={prev!r} s): "
                    f"{kind.replace('_', ' ')}; pass frames in time order or use "
                    "on_bad_time='drop'")
            self.stats["frames_dropped_" + kind] += 1
            lf = self.last_frame
            self.last_frame = FrameResult(
                t, [] if lf is None else lf.track_ids,
                np.zeros(0) if lf is None else lf.probabilities,
                np.zeros(0) if lf is None else lf.distances_m,
                np.zeros(0, np.int64) if lf is None else lf.sequence_keys,
                np.zeros(0) if lf is None else np.full(len(lf.track_ids), np.nan),
                dropped=kind)
            return dict(self._out)
        self._last_frame_t = t
        self.stats["frames"] += 1
        ids, cols = _persons_columns(persons)
        n = len(ids)
        ended: list[SequenceEnd] = []
        started: list[int] = []
        # 1. sequences whose track has been unseen (inside the social space) > max_gap_s
        if self._slot_of:
            stale = np.flatnonzero(self._active & (t - self._last_t > self.max_gap_s))
            for s in stale.tolist():
                self._end(s, "gap", ended)
        if n == 0:
            return self._finish(t, np.zeros(0, np.intp), np.zeros(0), started, ended)
        self.stats["person_observations"] += n
        x, y = cols["x"], cols["y"]
        if x is None or y is None:
            raise OnlineInputError("every frame needs x and y (m) for its persons")
        if len(x) != n or len(y) != n:
            raise OnlineInputError(f"frame at t={t} s: {n} track ids but {len(x)} x values")
        valid = np.isfinite(x) & np.isfinite(y)
        ty, hy = cols["torso_yaw"], cols["head_yaw"]
        for need, arr, name in ((self._need_torso, ty, "torso_yaw"),
                                (self._need_head, hy, "head_yaw")):
            if need:
                if arr is None:
                    raise OnlineInputError(
                        f"feature set {self.feature_set.name} needs {name} but the frame at "
                        f"t={t} s has none; this tracker gives positions only: use a model "
                        "trained on f1 or f3")
                valid &= np.isfinite(arr)
        if len(set(ids)) < n:                          # duplicate ids: keep the first row
            seen: set = set()
            for i, tid in enumerate(ids):
                if tid in seen:
                    if valid[i]:
                        valid[i] = False
                    self.stats["persons_skipped_duplicate_id"] += 1
                seen.add(tid)
        self.stats["persons_skipped_invalid"] += int(n - valid.sum())
        d = np.hypot(x, y)
        inside = valid & (d <= self.social_radius_m)
        self.stats["observations_outside_social_space"] += int((valid & ~inside).sum())
        sel = np.flatnonzero(inside)
        if len(sel) == 0:
            return self._finish(t, np.zeros(0, np.intp), np.zeros(0), started, ended)
        get = self._slot_of.get
        if len(sel) == n:
            sl = np.array(list(map(get, ids, _repeat(-1, n))), dtype=np.intp)
        else:
            sl = np.array([get(ids[i], -1) for i in sel.tolist()], dtype=np.intp)
        new = sl < 0
        if new.any():
            new_idx = np.flatnonzero(new)
            if len(new_idx) > len(self._free):
                self._grow(len(new_idx) - len(self._free))
            for j in new_idx.tolist():
                i = int(sel[j])
                s = self._free.pop()
                tid = ids[i]
                self._slot_of[tid] = s
                self._tid[s] = tid
                self._key[s] = self._next_key
                started.append(self._next_key)
                self._next_key += 1
                self._active[s] = True
                sl[j] = s
            ns = sl[new]
            xi, yi = x[sel[new]], y[sel[new]]
            self._t0[ns] = t
            self._last_t[ns] = t
            self._last_x[ns] = xi
            self._last_y[ns] = yi
            self._k_next[ns] = 0
            self.engine.reset(ns)
            self._vx[ns] = 0.0
            self._vy[ns] = 0.0
            self._gt[ns] = np.nan
            if ty is not None:
                self._raw_ty[ns] = ty[sel[new]]
                self._unw_ty[ns] = ty[sel[new]]
            if hy is not None:
                self._raw_hy[ns] = hy[sel[new]]
                self._unw_hy[ns] = hy[sel[new]]
            self.stats["sequences_started"] += int(new.sum())
        # current observation of the selected persons
        m_all = len(sl)
        # contiguous ascending slots (the steady state): index the state with a slice (views)
        if sl[-1] - sl[0] == m_all - 1 and (m_all == 1 or bool((np.diff(sl) == 1).all())):
            idx_all: Any = slice(int(sl[0]), int(sl[0]) + m_all)
        else:
            idx_all = sl
        cx, cy = x[sel], y[sel]
        # unwrapped yaw of the current observation, continuing each track's unwrapping
        cty = chy = None
        if ty is not None:
            raw = ty[sel]
            dd = raw - self._raw_ty[sl]
            cty = self._unw_ty[sl] + (np.mod(dd + np.pi, _TWO_PI) - np.pi)
            cty = np.where(np.isfinite(cty), cty, raw)
        if hy is not None:
            raw = hy[sel]
            dd = raw - self._raw_hy[sl]
            chy = self._unw_hy[sl] + (np.mod(dd + np.pi, _TWO_PI) - np.pi)
            chy = np.where(np.isfinite(chy), chy, raw)
        t0 = self._t0[sl]
        k_next = self._k_next[sl]
        k_hi = np.floor((t - t0) * self.rate_hz + _GRID_EPS).astype(np.int64)
        count = k_hi - k_next + 1
        count[count < 0] = 0
        lt = self._last_t[sl]
        span = t - lt
        peak = np.full(len(sel), np.nan)
        max_count = int(count.max()) if len(count) else 0
        for r in range(max_count):
            m = count > r if max_count > 1 or not (count == 1).all() else slice(None)
            ss = idx_all if isinstance(m, slice) else sl[m]
            k = k_next[m] + r
            g = t0[m] + k / self.rate_hz
            sp = span[m]
            with np.errstate(invalid="ignore", divide="ignore"):
                w = np.where(sp > 0, (g - lt[m]) / sp, 1.0)
            lx, ly = self._last_x[ss], self._last_y[ss]
            gx = lx + w * (cx[m] - lx)
            gy = ly + w * (cy[m] - ly)
            gty = ghy = None
            if cty is not None:
                lu = self._unw_ty[ss]
                gty = lu + w * (cty[m] - lu)
            if chy is not None:
                lu = self._unw_hy[ss]
                ghy = lu + w * (chy[m] - lu)
            X = self._features(ss, g, gx, gy, gty, ghy)
            p = self.engine.step(X, ss)
            if self.calibration is not None:
                p = self.calibration(p)
            self._prob[ss] = p
            if isinstance(m, slice):
                peak = p.copy() if r == 0 else np.maximum(peak, p)
            else:
                peak[m] = np.where(np.isnan(peak[m]), p, np.maximum(peak[m], p))
            if self.record_steps:
                keys = self._key[ss]
                ssa = np.arange(self._cap)[ss]
                tids = [self._tid[s] for s in ssa.tolist()]
                self._steps.append((keys.copy(), tids, g.copy(), k.copy(), p.copy()))
            self.stats["model_steps"] += len(g)
        ia = idx_all
        self._k_next[ia] = k_next + count
        self._last_t[ia] = t
        self._last_x[ia] = cx
        self._last_y[ia] = cy
        self._dist[ia] = d[sel]
        if ty is not None:
            self._raw_ty[ia] = ty[sel]
            self._unw_ty[ia] = cty
        if hy is not None:
            self._raw_hy[ia] = hy[sel]
            self._unw_hy[ia] = chy
        sel_ids = ids if len(sel) == n else [ids[i] for i in sel.tolist()]
        return self._finish(t, ia, peak, started, ended, sel_ids)

    def _finish(self, t, sl, peak, started, ended, sel_ids=None) -> dict:
        out = self._out
        if sel_ids:
            out.update(zip(sel_ids, self._prob[sl].tolist()))
        self.last_frame = _LazyFrame(self, t, sl, peak, started, ended)
        return dict(out)

    def _features(self, ss, g, gx, gy, gty, ghy) -> np.ndarray:
        """The feature rows (m, k) of grid samples, in the feature set's column order."""
        cols = []
        for name in self.feature_set.columns:
            if name == "x":
                cols.append(gx)
            elif name == "y":
                cols.append(gy)
            elif name == "d":
                cols.append(np.hypot(gx, gy))
            elif name == "torso_yaw":
                cols.append(wrap_angle(gty))
            elif name == "sin_torso_yaw":
                cols.append(np.sin(gty))
            elif name == "cos_torso_yaw":
                cols.append(np.cos(gty))
            elif name == "sin_head_yaw":
                cols.append(np.sin(ghy))
            elif name == "cos_head_yaw":
                cols.append(np.cos(ghy))
            elif name in ("vx", "vy"):
                if name == "vx":
                    vx, vy = self._velocity(ss, g, gx, gy)
                    cols.append(vx)
                else:
                    cols.append(vy)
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

    def steps(self) -> pd.DataFrame:
        """Every model step made so far (needs ``record_steps=True``).

        Columns: ``sequence_key``, ``track_id``, ``t`` (grid time, s), ``k`` (grid index),
        ``probability``; sorted by (sequence_key, k).
        """
        if not self.record_steps:
            raise RuntimeError("IntentionPredictor(record_steps=True) is needed for steps()")
        if not self._steps:
            return pd.DataFrame(columns=["sequence_key", "track_id", "t", "k", "probability"])
        df = pd.DataFrame({
            "sequence_key": np.concatenate([s[0] for s in self._steps]),
            "track_id": [tid for s in self._steps for tid in s[1]],
            "t": np.concatenate([s[2] for s in self._steps]),
            "k": np.concatenate([s[3] for s in self._steps]),
            "probability": np.concatenate([s[4] for s in self._steps]),
        })
        return df.sort_values(["sequence_key", "k"], kind="stable").reset_index(drop=True)


# ------------------------------------------------------------------------------------------
# replaying a recording
# ------------------------------------------------------------------------------------------

def frames_of(tracks: pd.DataFrame) -> Iterable[tuple[float, pd.DataFrame]]:
    """Split a track table into frames: ``(t, rows of that time)`` in time order.

    Rows with exactly the same ``t`` form one frame (a Kinect body-tracking frame, a row of a
    simulator's output); trackers with per-person timestamps give one frame per timestamp.
    """
    df = tracks.sort_values("t", kind="stable")
    t = df["t"].to_numpy(float)
    cols = {c: df[c].to_numpy() for c in ("track_id", *_FIELDS) if c in df.columns}
    bounds = np.r_[0, np.flatnonzero(np.diff(t)) + 1, len(t)]
    for a, b in zip(bounds[:-1], bounds[1:]):
        yield float(t[a]), {c: v[a:b] for c, v in cols.items()}


def replay(tracks: pd.DataFrame, predictor: IntentionPredictor,
           policy: "ReactionPolicy | None" = None, *, keep_frames: bool = True,
           progress: bool = False) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Feed a recording frame by frame through ``predictor`` (and ``policy``).

    Returns ``(frames, events)``: ``frames`` has one row per (frame, active track):
    ``t, track_id, sequence_key, probability, distance_m`` (empty when ``keep_frames`` is
    False); ``events`` is the policy's event table (empty without a policy). ``progress``: a
    tqdm bar over the frames when stderr is a terminal (`intent.progress`).
    """
    from .progress import bar

    rows_t, rows_id, rows_key, rows_p, rows_d = [], [], [], [], []
    n_frames = int(tracks["t"].nunique()) if progress else None
    for t, persons in bar(frames_of(tracks), total=n_frames, desc="replay", unit="frame",
                          enabled=progress):
        predictor.update(t, persons)
        fr = predictor.last_frame
        if policy is not None:
            policy.step(fr)
        if keep_frames and fr.track_ids:
            n = len(fr.track_ids)
            rows_t.append(np.full(n, t))
            rows_id.extend(fr.track_ids)
            rows_key.append(fr.sequence_keys)
            rows_p.append(fr.probabilities)
            rows_d.append(fr.distances_m)
    last_t = predictor._last_frame_t
    ends = predictor.close()
    if policy is not None and last_t is not None:
        policy.step(FrameResult(last_t, [], np.zeros(0), np.zeros(0), np.zeros(0, np.int64),
                                np.zeros(0), ended=ends))
    frames = pd.DataFrame({
        "t": np.concatenate(rows_t) if rows_t else np.zeros(0),
        "track_id": rows_id,
        "sequence_key": np.concatenate(rows_key) if rows_key else np.zeros(0, np.int64),
        "probability": np.concatenate(rows_p) if rows_p else np.zeros(0),
        "distance_m": np.concatenate(rows_d) if rows_d else np.zeros(0),
    })
    events = policy.events_frame() if policy is not None else ReactionPolicy.empty_events()
    return frames, events


# ------------------------------------------------------------------------------------------
# reaction policy
# ------------------------------------------------------------------------------------------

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
        from .models.calibration import PAPER_THRESHOLD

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


# ------------------------------------------------------------------------------------------
# crash-safe append-only store
# ------------------------------------------------------------------------------------------

class StoreWarning(UserWarning):
    """A file in a `SequenceStore` was half-written or corrupt and is ignored."""


_REC_MAGIC = b"INTENT-SEQ\n"
_REC_RE = re.compile(r"^r(\d{9})-([0-9a-f]{32})\.seq$")


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    df = df.copy()
    df.attrs = {}
    if "track_id" in df.columns and df["track_id"].dtype == object:
        df["track_id"] = df["track_id"].astype(str)
    df.to_parquet(buf, index=False)
    return buf.getvalue()


class SequenceStore:
    """Append-only, crash-safe store of labelled sequences in a directory.

    Each `append` writes one record file ``r<index>-<uuid>.seq``: a header line with its
    metadata and the SHA-256 of its payload (the samples and sequence tables, Parquet). It is
    written to a temporary ``.r<...>.tmp`` in the same directory, flushed and fsync-ed, then
    *hard-linked* to its final name (which fails instead of overwriting) and the directory is
    fsync-ed. A process killed at any instant leaves either no record or a complete one;
    a leftover temporary file or a record whose checksum fails is reported with a
    `StoreWarning` and never read.

    Records are never modified or deleted by this class: the store only grows.
    """

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)
        self.dir = self.root / "sequences"
        self.dir.mkdir(parents=True, exist_ok=True)
        self._warned: set[str] = set()

    # -- writing ---------------------------------------------------------------------------
    def _next_index(self) -> int:
        best = -1
        for name in os.listdir(self.dir):
            m = _REC_RE.match(name)
            if m:
                best = max(best, int(m.group(1)))
        return best + 1

    def append(self, samples: pd.DataFrame, sequences: pd.DataFrame,
               meta: Mapping[str, Any] | None = None) -> str:
        """Append one record (a labelled track: its samples and sequence rows); returns its id.

        The call returns only after the record is durable (fsync of file and directory).
        """
        s_bytes = _parquet_bytes(samples)
        q_bytes = _parquet_bytes(sequences)
        payload = s_bytes + q_bytes
        rec_id = uuid.uuid4().hex
        header = {
            "id": rec_id,
            "created_unix_s": time.time(),
            "samples_bytes": len(s_bytes),
            "sequences_bytes": len(q_bytes),
            "sha256": hashlib.sha256(payload).hexdigest(),
            "n_sequences": int(len(sequences)),
            "n_samples": int(len(samples)),
            "meta": _json_safe(dict(meta or {})),
        }
        head = json.dumps(header, sort_keys=True).encode()
        data = _REC_MAGIC + head + b"\n" + payload
        fd, tmp = tempfile.mkstemp(prefix=f".r-{rec_id}.", suffix=".tmp", dir=self.dir)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            while True:
                final = self.dir / f"r{self._next_index():09d}-{rec_id}.seq"
                try:
                    os.link(tmp, final)        # never overwrites an existing record
                    break
                except FileExistsError:        # pragma: no cover - concurrent writer
                    continue
            _fsync_dir(self.dir)
        finally:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        _fsync_dir(self.dir)
        return rec_id

    # -- reading ---------------------------------------------------------------------------
    def _warn(self, path: Path, what: str) -> None:
        key = f"{path.name}:{what}"
        if key in self._warned:
            return
        self._warned.add(key)
        warnings.warn(f"sequence store {self.dir}: {path.name} {what}; ignored (never read "
                      "as data)", StoreWarning, stacklevel=3)

    #: parsed valid records by (file, size, mtime): a record file is never modified once
    #: written, so a store read every day (the online loop's `retrain`) parses each file once;
    #: `forget` drops a store's entries (its directory removed)
    _parsed: dict = {}

    @classmethod
    def forget(cls, root: str | os.PathLike) -> int:
        """Drop the parsed records of the store at ``root`` from memory; returns how many."""
        pre = str(Path(root) / "sequences") + os.sep
        keys = [k for k in cls._parsed if k[0].startswith(pre)]
        for k in keys:
            del cls._parsed[k]
        return len(keys)

    def _read(self, path: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame] | None:
        try:
            st = path.stat()
            key = (str(path), st.st_size, st.st_mtime_ns)
        except OSError:
            key = None
        if key is not None and key in self._parsed:
            return self._parsed[key]
        r = self._read_file(path)
        if r is not None and key is not None:
            self._parsed[key] = r
        return r

    def _read_file(self, path: Path) -> tuple[dict, pd.DataFrame, pd.DataFrame] | None:
        try:
            raw = path.read_bytes()
        except OSError as exc:
            self._warn(path, f"cannot be read ({exc})")
            return None
        if not raw.startswith(_REC_MAGIC):
            self._warn(path, "is not a record (bad magic)")
            return None
        end = raw.find(b"\n", len(_REC_MAGIC))
        try:
            header = json.loads(raw[len(_REC_MAGIC):end])
            payload = raw[end + 1:]
            if len(payload) != header["samples_bytes"] + header["sequences_bytes"]:
                raise ValueError("truncated")
            if hashlib.sha256(payload).hexdigest() != header["sha256"]:
                raise ValueError("checksum mismatch")
            ns = header["samples_bytes"]
            samples = pd.read_parquet(io.BytesIO(payload[:ns]))
            sequences = pd.read_parquet(io.BytesIO(payload[ns:]))
        except Exception as exc:
            self._warn(path, f"is corrupt or half-written ({exc})")
            return None
        return header, samples, sequences

    def records(self) -> list[dict]:
        """Headers of the valid records, in append order (with ``"file"``)."""
        out = []
        for path in self._scan():
            r = self._read(path)
            if r is not None:
                h = dict(r[0])
                h["file"] = path.name
                out.append(h)
        return out

    def _scan(self) -> list[Path]:
        recs = []
        for name in sorted(os.listdir(self.dir)):
            path = self.dir / name
            if _REC_RE.match(name):
                recs.append(path)
            elif name.endswith(".tmp"):
                self._warn(path, "is a half-written temporary file (the writer was "
                                 "interrupted)")
            else:
                self._warn(path, "is not a record file")
        recs.sort(key=lambda p: int(_REC_RE.match(p.name).group(1)))
        return recs

    def __len__(self) -> int:
        return len(self.records())

    def remove_temporaries(self) -> int:
        """Delete leftover ``.tmp`` files of interrupted writes; returns how many.

        Call it only from the store's single writer (a running writer's temporary would go).
        """
        n = 0
        for path in self.dir.glob("*.tmp"):
            self._warn(path, "is a half-written temporary file (the writer was interrupted)")
            try:
                path.unlink()
                n += 1
            except OSError:  # pragma: no cover
                pass
        return n

    def load(self, *, rate_hz: float | None = None, source: str | None = None):
        """Everything stored, as one `intent.label.LabelledData` (sequence ids renumbered).

        Adds ``record`` (append index) and ``record_id`` columns to both tables. Returns None
        when the store is empty.
        """
        from .label import LabelledData

        samples, seqs, n_seq, rate = [], [], 0, rate_hz
        for i, path in enumerate(self._scan()):
            r = self._read(path)
            if r is None:
                continue
            header, s, q = r
            if len(q) == 0:
                continue
            old = q["sequence_id"].to_numpy()
            mapping = {int(o): n_seq + j for j, o in enumerate(old)}
            s = s.copy()
            q = q.copy()
            s["sequence_id"] = s["sequence_id"].map(mapping).astype(np.int64)
            q["sequence_id"] = q["sequence_id"].map(mapping).astype(np.int64)
            for df in (s, q):
                df["record"] = len(seqs)
                df["record_id"] = header["id"]
            n_seq += len(q)
            samples.append(s)
            seqs.append(q)
            if rate is None:
                rate = header.get("meta", {}).get("rate_hz")
        if not seqs:
            return None
        S = pd.concat(samples, ignore_index=True)
        Q = pd.concat(seqs, ignore_index=True)
        S = S.sort_values(["sequence_id", "t"], kind="stable").reset_index(drop=True)
        report = {"records": len(seqs), "sequences": int(len(Q)),
                  "positive_sequences": int(Q["label"].sum()), "samples": int(len(S))}
        return LabelledData(S, Q, report, float(rate or DEFAULT_RATE_HZ),
                            source or f"self-labelled sequences in {self.root}")


def _json_safe(obj: Any) -> Any:
    from .models.bundle import jsonable as _jsonable

    return _jsonable(obj)


# ------------------------------------------------------------------------------------------
# the self-supervised collector
# ------------------------------------------------------------------------------------------

@dataclass
class RetrainResult:
    """A new model version: number, file, training-set size and metrics."""

    version: int
    path: Path
    n_sequences: int
    n_positive: int
    metrics: dict = field(default_factory=dict)


_MODEL_RE = re.compile(r"^v(\d{4,})\.model$")


class SelfSupervisedCollector:
    """The robot's self-supervised data loop (paper, sec. 2.3 and 4.1.3).

    Feed it every frame with `step` (or `observe`). When a track ends -- unseen for longer
    than ``max_gap_s`` -- its raw observations are segmented (`intent.segment`) and labelled
    by ``labeller``, and the labelled sequences are appended to a crash-safe
    `SequenceStore` under ``store_dir``. `retrain` trains a new model *from scratch* on
    everything stored (the paper's choice), scores the previous version on the sequences that
    arrived since it was trained (a prospective, out-of-sample test), and saves the new
    version as ``store_dir/models/vNNNN.model`` with its metrics. Before the first model exists
    `step` returns no probabilities: the robot does not react.

    Parameters
    ----------
    store_dir : directory of the store (created; reopened with its data and models).
    labeller : ``"distance"`` (the paper's 1 m / 5 s / 10 s heuristic), ``"events"`` (the
        interaction moments given to `record_event`: a touch, a button, a camera), or a
        callable ``labeller(segmented, events) -> LabelledData`` (``segmented`` is the output
        of `intent.segment` for one track, ``events`` a DataFrame of ``track_id, t``).
    model : model name for `intent.models.make_model` (default ``"lstm"``).
    feature_set : feature set of the models (default ``"f5"``).
    rate_hz, social_radius_m, max_gap_s : segmentation parameters (Hz, m, s).
    seed : model seed.
    model_params : extra hyper-parameters for `make_model`.
    label_params : extra keyword arguments for the labeller (e.g. ``radius_m``).
    min_sequences : `retrain` needs at least this many stored sequences, of both classes.
    models_subdir : folder of the store holding this collector's model versions (several
        collectors with other model seeds can train on one store, each in its own folder;
        only one of them may write data).
    """

    def __init__(self, store_dir: str | os.PathLike, labeller: Any = "distance", *,
                 model: str = "lstm", feature_set: str = "f5",
                 rate_hz: float = DEFAULT_RATE_HZ,
                 social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M,
                 max_gap_s: float = DEFAULT_MAX_GAP_S, seed: int = 0,
                 model_params: Mapping[str, Any] | None = None,
                 label_params: Mapping[str, Any] | None = None, min_sequences: int = 10,
                 models_subdir: str = "models"):
        if not (labeller in ("distance", "events") or callable(labeller)):
            raise ValueError("labeller must be 'distance', 'events' or a callable "
                             "labeller(segmented, events) -> LabelledData")
        get_feature_set(feature_set)
        self.store = SequenceStore(store_dir)
        self.store.remove_temporaries()      # this collector is the store's only writer
        self.root = self.store.root
        self.models_dir = self.root / models_subdir
        self.models_dir.mkdir(parents=True, exist_ok=True)
        self.labeller = labeller
        self.model_name = model
        self.feature_set = feature_set
        self.rate_hz = float(rate_hz)
        self.social_radius_m = float(social_radius_m)
        self.max_gap_s = float(max_gap_s)
        self.seed = int(seed)
        self.model_params = dict(model_params or {})
        self.label_params = dict(label_params or {})
        self.min_sequences = int(min_sequences)
        self._buf: dict = {}          # track_id -> list of row dicts (raw observations)
        self._last_seen: dict = {}    # track_id -> last time seen (s)
        self._events: list[tuple] = []
        self._last_t: float | None = None
        self.stats = {"tracks_ended": 0, "tracks_without_sequence": 0, "records_written": 0,
                      "frames_dropped_time": 0}
        self.bundle = None
        self.version = 0
        self.predictor: IntentionPredictor | None = None
        self._load_latest_model()

    # -- models ------------------------------------------------------------------------------
    def _model_files(self) -> list[tuple[int, Path]]:
        out = []
        for name in os.listdir(self.models_dir):
            m = _MODEL_RE.match(name)
            if m:
                out.append((int(m.group(1)), self.models_dir / name))
            elif name.endswith(".tmp"):
                warnings.warn(f"{self.models_dir}: {name} is a half-written model file; "
                              "ignored", StoreWarning, stacklevel=3)
        return sorted(out)

    def _load_latest_model(self) -> None:
        from .models.bundle import ModelFileError, load_model

        for version, path in reversed(self._model_files()):
            try:
                bundle = load_model(path, feature_set=self.feature_set)
            except ModelFileError as exc:
                warnings.warn(f"{path}: {exc}; trying the previous version", StoreWarning,
                              stacklevel=3)
                continue
            self._set_model(bundle, version)
            return

    def _set_model(self, bundle, version: int) -> None:
        self.bundle = bundle
        self.version = version
        self.predictor = IntentionPredictor(bundle, social_radius_m=self.social_radius_m,
                                            max_gap_s=self.max_gap_s)
        self._warm_start()

    def _warm_start(self) -> None:
        """Bring the new predictor up to date on the tracks in progress (replays their rows)."""
        rows = [r for tid, buf in self._buf.items() for r in buf]
        if not rows or self.predictor is None:
            return
        df = pd.DataFrame(rows)
        for t, persons in frames_of(df):
            self.predictor.update(t, persons)

    def versions(self) -> pd.DataFrame:
        """One row per saved model version: version, file, training size and metrics."""
        from .models.bundle import ModelFileError, read_metadata

        rows = []
        for version, path in self._model_files():
            try:
                meta = read_metadata(path)
            except ModelFileError:
                continue
            td = meta.get("training_data", {})
            row = {"version": version, "file": path.name,
                   "n_sequences": td.get("n_sequences"), "n_positive": td.get("n_positive"),
                   "created_utc": meta.get("created_utc")}
            row.update(meta.get("metrics", {}) or {})
            rows.append(row)
        return pd.DataFrame(rows)

    # -- data --------------------------------------------------------------------------------
    def record_event(self, track_id: Any, t: float) -> None:
        """An external interaction signal (touch, button, camera) for ``track_id`` at ``t`` (s)."""
        self._events.append((track_id, float(t)))

    def observe(self, t: float, persons: Any) -> list[str]:
        """Buffer one frame of raw observations; end and store tracks unseen > max_gap_s.

        Returns the ids of the records written during this call.
        """
        t = float(t)
        if self._last_t is not None and t <= self._last_t:
            self.stats["frames_dropped_time"] += 1
            return []
        self._last_t = t
        ids, cols = _persons_columns(persons)
        for i, tid in enumerate(ids):
            row = {"track_id": tid, "t": t}
            for f in _FIELDS:
                if cols[f] is not None:
                    row[f] = float(cols[f][i])
            if not (math.isfinite(row.get("x", np.nan)) and math.isfinite(row.get("y", np.nan))):
                continue
            last = self._last_seen.get(tid)
            if last is not None and t - last > self.max_gap_s:
                # the same id after a long gap: the old track is over (a new sequence)
                self._flush(tid)
            self._buf.setdefault(tid, []).append(row)
            self._last_seen[tid] = t
        written = []
        for tid in [k for k, v in self._last_seen.items() if t - v > self.max_gap_s]:
            written.extend(self._flush(tid))
        return written

    def ingest(self, tracks: pd.DataFrame) -> list[str]:
        """Label and store every track of a recorded track table at once (one record a track).

        The same path as tracks ending during `observe`: `segment` + the labeller + append.
        """
        written = []
        for tid, g in tracks.groupby("track_id", sort=False):
            cols = [c for c in ("track_id", "t", *_FIELDS) if c in g.columns]
            rows = g[cols].sort_values("t").to_dict("records")
            self._buf[tid] = rows
            written.extend(self._flush(tid))
        return written

    def ingest_batch(self, tracks: pd.DataFrame) -> list[str]:
        """Label every track of a recorded track table at once and store them as ONE record
        (a day's recording read back at the end of the day): the same segmentation and
        labeller as `ingest`, applied to all tracks together (both work per track, so the
        labelled sequences are those of `ingest`, in the same order), without a parquet file
        and two fsyncs per track. Returns the record id (empty list when no track gave a
        sequence). The counters in ``stats`` count tracks as `ingest` does."""
        from .label import label_by_distance, label_by_events
        from .segment import segment

        cols = [c for c in ("track_id", "t", *_FIELDS) if c in tracks.columns]
        order = pd.unique(tracks["track_id"])             # first-seen order, as ingest
        n_tracks = len(order)
        self.stats["tracks_ended"] += n_tracks
        if not n_tracks:
            return []
        tab = tracks[cols].copy()
        tab["_order"] = pd.Categorical(tab["track_id"], categories=order).codes
        tab = tab.sort_values(["_order", "t"], kind="stable").drop(columns="_order")
        tab = tab.reset_index(drop=True)
        tab.attrs["source"] = f"collector batch of {n_tracks} tracks"
        try:
            seg = segment(tab, social_radius_m=self.social_radius_m,
                          max_gap_s=self.max_gap_s, rate_hz=self.rate_hz)
        except ValueError:
            self.stats["tracks_without_sequence"] += n_tracks
            return []
        ev = pd.DataFrame([e for e in self._events], columns=["track_id", "t"])
        if self.labeller == "distance":
            data = label_by_distance(seg, **self.label_params)
        elif self.labeller == "events":
            data = label_by_events(seg, ev, **self.label_params)
        else:
            data = self.labeller(seg, ev)
        t_last = float(tab["t"].max())
        self._events = [e for e in self._events if e[1] > t_last + self.max_gap_s]
        n_with = int(data.sequences["track_id"].nunique()) if len(data.sequences) else 0
        self.stats["tracks_without_sequence"] += n_tracks - n_with
        if not len(data.sequences):
            return []
        # sequences in the track order of ``ingest`` (one track after the other)
        q = data.sequences.assign(_o=pd.Categorical(data.sequences["track_id"],
                                                    categories=order).codes)
        q = q.sort_values(["_o", "t_start"], kind="stable").drop(columns="_o")
        rank = pd.Series(np.arange(len(q)), index=q["sequence_id"].to_numpy())
        smp = data.samples.assign(_r=rank.reindex(data.samples["sequence_id"]).to_numpy())
        smp = smp.sort_values(["_r", "t"], kind="stable").drop(columns="_r")
        rec = self.store.append(smp.reset_index(drop=True), q.reset_index(drop=True),
                                {"track_id": None, "n_tracks": n_with,
                                 "rate_hz": self.rate_hz, "model_version": self.version,
                                 "report": data.report})
        self.stats["records_written"] += 1
        return [rec]

    def step(self, t: float, persons: Any) -> dict:
        """`observe` the frame, then predict with the current model: ``{track_id: p}``.

        Returns an empty dict while no model exists (the robot does not react).
        """
        self.observe(t, persons)
        if self.predictor is None:
            return {}
        return self.predictor.update(t, persons)

    def close(self) -> list[str]:
        """End every buffered track and store it (shutdown, end of a day)."""
        written = []
        for tid in list(self._buf):
            written.extend(self._flush(tid))
        if self.predictor is not None:
            self.predictor.close()
        return written

    def _label(self, tid, rows: list[dict]):
        from .label import label_by_distance, label_by_events
        from .segment import segment

        tracks = pd.DataFrame(rows)
        tracks.attrs["source"] = f"collector track {tid!r}"
        try:
            seg = segment(tracks, social_radius_m=self.social_radius_m,
                          max_gap_s=self.max_gap_s, rate_hz=self.rate_hz)
        except ValueError:
            return None                         # never inside the social space long enough
        ev = pd.DataFrame([e for e in self._events if e[0] == tid], columns=["track_id", "t"])
        if self.labeller == "distance":
            return label_by_distance(seg, **self.label_params)
        if self.labeller == "events":
            return label_by_events(seg, ev, **self.label_params)
        return self.labeller(seg, ev)

    def _flush(self, tid) -> list[str]:
        rows = self._buf.pop(tid, None)
        self._last_seen.pop(tid, None)
        if not rows:
            return []
        self.stats["tracks_ended"] += 1
        data = self._label(tid, rows)
        self._events = [e for e in self._events if e[0] != tid or e[1] > rows[-1]["t"]
                        + self.max_gap_s]
        if data is None or len(data.sequences) == 0:
            self.stats["tracks_without_sequence"] += 1
            return []
        rec = self.store.append(data.samples, data.sequences,
                                {"track_id": tid, "rate_hz": self.rate_hz,
                                 "model_version": self.version, "report": data.report})
        self.stats["records_written"] += 1
        return [rec]

    def data(self):
        """Everything stored so far as `LabelledData` (None when empty)."""
        return self.store.load(rate_hz=self.rate_hz)

    # -- retraining --------------------------------------------------------------------------
    def retrain(self, *, extra_metrics: Mapping[str, Any] | None = None) -> RetrainResult:
        """Train a new model from scratch on every stored sequence; save it as a new version.

        Metrics saved with the version: the training-set size, and -- when a previous version
        exists -- that version's pooled and mean per-bin AUROC on the sequences stored since it
        was trained (``prev_*``: what the robot actually achieved on new people).
        Raises ValueError when there are fewer than ``min_sequences`` sequences or one class.
        """
        from .features import feature_matrix
        from .models import fit_cached, make_model
        from .models.bundle import ModelBundle, save_model

        data = self.data()
        if data is None or len(data.sequences) < self.min_sequences:
            n = 0 if data is None else len(data.sequences)
            raise ValueError(f"retrain needs at least {self.min_sequences} stored sequences; "
                             f"the store holds {n}")
        labels = data.sequences["label"].to_numpy()
        if len(np.unique(labels)) < 2:
            raise ValueError(f"retrain needs both classes; all {len(labels)} stored sequences "
                             f"have label {labels[0]}")
        metrics: dict[str, Any] = {}
        if self.bundle is not None:
            trained_on = int((self.bundle.metadata.get("training_data") or {})
                             .get("n_records", -1))
            new_ids = data.sequences.loc[data.sequences["record"] >= trained_on, "sequence_id"]
            if trained_on >= 0 and len(new_ids):
                new = data.subset(new_ids.to_numpy())
                metrics.update(self._score(self.bundle, new, prefix="prev_"))
                metrics["prev_version"] = self.version
        X = feature_matrix(data.samples, self.feature_set)
        y = data.samples["interacts"].to_numpy()
        groups = data.samples["sequence_id"].to_numpy()
        t0 = time.perf_counter()
        # cached on disk by the training data and parameters: re-rendering a report, or the
        # same store retrained again, loads the model instead of training it anew; history
        # samples (scored False) are fed to the model but out of its loss
        est = fit_cached(make_model(self.model_name, seed=self.seed, **self.model_params),
                         X, y, groups=groups,
                         sample_weight=data.samples["scored"].to_numpy(float)
                         if "scored" in data.samples else None)
        metrics["fit_seconds"] = float(getattr(est, "fit_seconds_", time.perf_counter() - t0))
        metrics["n_records"] = int(data.sequences["record"].max()) + 1
        if extra_metrics:
            metrics.update(dict(extra_metrics))
        version = (self._model_files()[-1][0] + 1) if self._model_files() else 1
        path = self.models_dir / f"v{version:04d}.model"
        from .models.bundle import training_summary

        summary = training_summary(data)
        summary["n_records"] = metrics["n_records"]
        bundle = ModelBundle(est, self.feature_set, self.rate_hz, self.social_radius_m,
                             self.max_gap_s, {"training_data": summary})
        save_model(bundle, path, model_name=self.model_name, metrics=metrics,
                   extra={"version": version})
        from .models.bundle import load_model

        self._set_model(load_model(path, feature_set=self.feature_set), version)
        return RetrainResult(version, path, int(len(data.sequences)),
                             int(labels.sum()), metrics)

    @staticmethod
    def _score(bundle, data, prefix: str = "") -> dict:
        """Pooled AUROC, mean per-bin AUROC and AP of ``bundle`` on ``data`` (NaN if 1 class)."""
        from .evaluate import average_precision, mean_bin_auroc, pooled_auroc, predictions_frame

        pred = predictions_frame(data, bundle.predict_proba(data.samples))
        return {f"{prefix}n_sequences": int(len(data.sequences)),
                f"{prefix}n_positive": int(data.sequences["label"].sum()),
                f"{prefix}pooled_auroc": pooled_auroc(pred),
                f"{prefix}mean_bin_auroc": mean_bin_auroc(pred),
                f"{prefix}average_precision": average_precision(pred)}


# ------------------------------------------------------------------------------------------
# helpers for the deployment notebook (07-deployment)
# ------------------------------------------------------------------------------------------

def engagement_table(events: pd.DataFrame, sequences: pd.DataFrame,
                     tol_s: float = 0.5, *, earlier: pd.DataFrame | None = None
                     ) -> pd.DataFrame:
    """Per sequence of ``sequences`` (a `LabelledData.sequences`): was it engaged, when, and
    was that before the interaction.

    Each ``engage`` event of ``events`` (from `replay`) is matched to the sequence of the same
    track whose span ``[t_start - tol_s, t_end + tol_s]`` holds it. Columns: ``sequence_id,
    track_id, label, t_start, t_interaction, n_engagements, t_first_engage`` (s, NaN if never),
    ``engaged`` (bool), ``in_advance`` (engaged at or before the interaction), ``advance_s``
    (``t_interaction - t_first_engage``, s). ``.attrs["unmatched_engagements"]`` counts engage
    events no sequence holds (online segmentation starting a sequence the offline one cut);
    ``.attrs["unmatched_after_interaction"]`` those of a person whose interaction had already
    happened (an offline sequence ends at its interaction; online the person is still seen,
    e.g. standing at the coffee machine, and can be engaged then); ``earlier``: more
    sequences (e.g. all of the recording's) searched for that interaction only.
    """
    seqs = sequences
    eng = events[events["kind"] == "engage"] if len(events) else events
    first = np.full(len(seqs), np.nan)
    count = np.zeros(len(seqs), dtype=int)
    by_track: dict = {}
    for i, (tid, a, b) in enumerate(zip(seqs["track_id"].astype(str), seqs["t_start"],
                                         seqs["t_end"])):
        by_track.setdefault(tid, []).append((a - tol_s, b + tol_s, i))
    unmatched = after = 0
    hist = seqs if earlier is None else earlier
    done: dict = {}                      # track -> interaction times (s)
    if "t_interaction" in hist:
        for tid, ti in zip(hist["track_id"].astype(str), hist["t_interaction"].to_numpy(float)):
            if np.isfinite(ti):
                done.setdefault(tid, []).append(ti)
    for tid, t in zip(eng["track_id"].astype(str) if len(eng) else [],
                      eng["t"].to_numpy(float) if len(eng) else []):
        hit = [i for a, b, i in by_track.get(tid, []) if a <= t <= b]
        if not hit:
            unmatched += 1
            # a labelled sequence ends at its interaction: a person still at the robot
            # after it (using the machine) is engaged outside every sequence
            if any(ti <= t for ti in done.get(tid, [])):
                after += 1
            continue
        i = hit[0]
        count[i] += 1
        first[i] = t if not np.isfinite(first[i]) else min(first[i], t)
    t_int = (seqs["t_interaction"].to_numpy(float) if "t_interaction" in seqs
             else np.full(len(seqs), np.nan))
    out = pd.DataFrame({
        "sequence_id": seqs["sequence_id"].to_numpy(), "track_id": seqs["track_id"].to_numpy(),
        "label": seqs["label"].to_numpy(int), "t_start": seqs["t_start"].to_numpy(float),
        "t_interaction": t_int, "n_engagements": count, "t_first_engage": first,
        "engaged": count > 0,
        "in_advance": (count > 0) & np.isfinite(t_int) & (first <= t_int + 1e-9),
        "advance_s": t_int - first,
    })
    out.attrs["unmatched_engagements"] = unmatched
    out.attrs["unmatched_after_interaction"] = after
    return out


def engagement_summary(events: pd.DataFrame, sequences: pd.DataFrame, *,
                       earlier: pd.DataFrame | None = None) -> dict:
    """The robot's engagements scored against the true interactions of a recording.

    From :func:`engagement_table`: ``n_engagements`` (engage events), ``engaged_sequences``,
    ``engaged_interacting`` (engaged sequences ending in an interaction), ``precision`` (their
    share of the engaged sequences), ``interactions``, ``anticipated`` (interactions engaged at
    or before their start), ``recall`` (anticipated / interactions), ``late`` (engaged only
    after the interaction started), ``mean_advance_s`` (over the anticipated), and
    ``unmatched_engagements``. Precision/recall are NaN when undefined.
    """
    tab = engagement_table(events, sequences, earlier=earlier)
    eng = tab[tab["engaged"]]
    pos = tab[tab["label"] == 1]
    n_eng_pos = int((eng["label"] == 1).sum())
    ant = pos[pos["in_advance"]]
    return {
        "n_engagements": int(tab["n_engagements"].sum() + tab.attrs["unmatched_engagements"]),
        "engaged_sequences": int(len(eng)), "engaged_interacting": n_eng_pos,
        "precision": n_eng_pos / len(eng) if len(eng) else float("nan"),
        "interactions": int(len(pos)), "anticipated": int(len(ant)),
        "recall": len(ant) / len(pos) if len(pos) else float("nan"),
        "late": int((pos["engaged"] & ~pos["in_advance"]).sum()),
        "mean_advance_s": float(ant["advance_s"].mean()) if len(ant) else float("nan"),
        "unmatched_engagements": int(tab.attrs["unmatched_engagements"]),
        "engaged_after_interaction": int(tab.attrs["unmatched_after_interaction"]),
    }


def busy_window(tracks: pd.DataFrame, data, *, length_s: float = 20.0,
                social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M) -> tuple[float, float]:
    """A ``length_s`` window (s) that ends at an interaction and holds the most other people.

    ``data`` is the `LabelledData` of ``tracks`` (its ``t_interaction`` marks the
    interactions). Returns ``(t_start, t_end)`` in seconds.
    """
    pos = data.sequences[np.isfinite(data.sequences["t_interaction"])]
    if not len(pos):
        raise ValueError("the data hold no interaction to show")
    inside = tracks[np.hypot(tracks["x"], tracks["y"]) <= social_radius_m]
    best, best_n = None, -1
    t_all = inside["t"].to_numpy()
    ids = inside["track_id"].to_numpy()
    for ti in pos["t_interaction"].to_numpy():
        a, b = ti - length_s + 1.0, ti + 1.0
        m = (t_all >= a) & (t_all <= b)
        n = len(np.unique(ids[m]))
        if n > best_n:
            best, best_n = (float(a), float(b)), n
    return best


_LABEL_OFFSETS_PT = ((8, 8), (8, -8), (-8, 8), (-8, -8), (0, 12), (0, -12), (12, 0),
                     (-12, 0), (16, 16), (-16, -16), (16, -16), (-16, 16))


def _free_offset(ax, x: float, y: float, placed: list, n_chars: int):
    """An offset (points) from the data point ``(x, y)`` where a label of ``n_chars`` digits
    overlaps no box in ``placed`` (boxes in points; the chosen one is appended); None when
    every candidate of ``_LABEL_OFFSETS_PT`` overlaps."""
    fig = ax.figure
    px, py = ax.transData.transform((x, y)) * 72.0 / fig.dpi
    w, h = 4.5 * n_chars + 2, 9.0
    for dx, dy in _LABEL_OFFSETS_PT:
        cx, cy = px + dx, py + dy
        box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
        if all(box[2] <= b[0] or box[0] >= b[2] or box[3] <= b[1] or box[1] >= b[3]
               for b in placed):
            placed.append(box)
            return (dx, dy)
    return None


def plot_filmstrip(frames: pd.DataFrame, tracks: pd.DataFrame, events: pd.DataFrame, *,
                   n_panels: int = 6, radius_m: float = DEFAULT_SOCIAL_RADIUS_M,
                   tail_s: float = 2.0, interacting: Iterable = ()):
    """Floor-plan filmstrip of a replay: people coloured by probability, engaged one ringed.

    ``frames`` and ``events`` come from `replay`; ``tracks`` is the replayed track table;
    ``interacting``: track ids that truly interact (drawn as stars). Panels are spread over
    the replay with one at each engagement when there are few. Axes in metres (robot frame, x
    forward); colour scale cividis (colour-blind safe); labels offset in turn to stay apart.
    People inside ``radius_m`` carry a number (closest first) placed where it overlaps no
    other number (`_free_offset`); the key under each panel gives number, track id and
    P(interact). Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    ts = np.unique(frames["t"].to_numpy())
    picks = ts[np.linspace(0, len(ts) - 1, n_panels).round().astype(int)]
    eng_t = events.loc[events["kind"] == "engage", "t"].to_numpy(float) if len(events) else []
    if len(eng_t):       # show the engagements: replace the panels nearest to them
        for te in eng_t[: n_panels // 2]:
            i = int(np.argmin(np.abs(picks - te)))
            picks[i] = ts[min(np.searchsorted(ts, te), len(ts) - 1)]
        picks = np.unique(picks)
    inter = {str(i) for i in interacting}
    ncol = min(len(picks), 3)
    nrow = int(np.ceil(len(picks) / ncol))
    lim = radius_m + 0.4
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol, 4.2 * nrow), squeeze=False)
    cmap = plt.get_cmap("cividis")
    ev = events.sort_values("t") if len(events) else events
    for ax, t in zip(axes.ravel(), picks):
        ax.add_patch(plt.Circle((0, 0), radius_m, fill=False, ls=":", color="0.5"))
        ax.add_patch(plt.Circle((0, 0), 1.0, fill=False, ls="--", color="0.7"))
        ax.plot(0, 0, marker="s", color="k", ms=7)
        past = tracks[(tracks["t"] <= t) & (tracks["t"] > t - tail_s)]
        for _, g in past.groupby("track_id"):
            ax.plot(g["x"], g["y"], color="0.7", lw=0.8)
        now = frames[frames["t"] == t]
        last = tracks[tracks["t"] <= t].groupby("track_id").tail(1).set_index("track_id")
        engaged = None
        if len(ev):
            before = ev[ev["t"] <= t]
            if len(before) and before.iloc[-1]["kind"] == "engage":
                engaged = before.iloc[-1]["track_id"]
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        placed: list = []            # label boxes placed in this panel (points, figure space)
        key = []
        k = 0
        for r in now.sort_values("distance_m").itertuples(index=False):
            if r.track_id not in last.index:
                continue
            px, py = last.loc[r.track_id, ["x", "y"]]
            star = str(r.track_id) in inter
            ax.scatter(px, py, c=[cmap(r.probability)], s=140 if star else 80,
                       marker="*" if star else "o", edgecolors="k", zorder=3)
            if "head_yaw" in last.columns:
                hy = last.loc[r.track_id, "head_yaw"]
                ax.plot([px, px + 0.4 * np.cos(hy)], [py, py + 0.4 * np.sin(hy)], color="k",
                        lw=1)
            if engaged is not None and str(r.track_id) == str(engaged):
                ax.scatter(px, py, s=380, facecolors="none", edgecolors="#D55E00", lw=2.2,
                           zorder=4)
            if r.distance_m > radius_m:
                continue                  # outside the social space: no label
            k += 1
            key.append(f"{k}: {r.track_id} {r.probability:.2f}")
            off = _free_offset(ax, px, py, placed, len(str(k)))
            if off is None:
                continue                  # no free place: the key still lists it
            ax.annotate(str(k), (px, py), xytext=off, textcoords="offset points",
                        fontsize=7, fontweight="bold", ha="center", va="center", zorder=5)
        if key:
            lines = ["  ".join(key[i:i + 3]) for i in range(0, len(key), 3)]
            ax.text(0.0, -0.24, "\n".join(lines), transform=ax.transAxes, fontsize=6,
                    va="top", ha="left", family="monospace")
        ax.set_title(f"t = {t - ts[0]:.1f} s" + (f", engaged: {engaged}" if engaged is not None
                                                 else ""), fontsize=8)
        ax.set_xticks(np.arange(-4, 5, 2))
        ax.set_yticks(np.arange(-4, 5, 2))
        ax.tick_params(labelsize=7)
        ax.set_xlabel("x (m)", fontsize=7)
        ax.set_ylabel("y (m)", fontsize=7)
    for ax in axes.ravel()[len(picks):]:
        ax.axis("off")
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1))
    fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.6, label="P(interact)")
    return fig


def ssl_over_days(tracks: pd.DataFrame, store_dir: str | os.PathLike, *, day_column: str = "day",
                  feature_set: str = "f5", model: str = "lstm", seed: int = 0,
                  model_params: Mapping[str, Any] | None = None,
                  labeller: Any = "distance", min_sequences: int = 10,
                  seeds: Sequence[int] | None = None, n_jobs: int | None = None
                  ) -> pd.DataFrame:
    """The online self-supervised loop over the days of a recording.

    Day by day: the day's tracks go into a `SelfSupervisedCollector` (segmented, self-labelled
    and appended to the crash-safe store with `ingest_batch`: the labelling of the end of each
    track on the robot, applied to the whole day at once, one record a day);
    at the end of the day `retrain` trains a new version from scratch on everything stored,
    and scores the previous version on that day's sequences (prospective: those people were
    never seen by it). Returns one row per day: ``day, version, n_sequences`` (stored),
    ``auroc_on_day`` and ``mean_bin_auroc_on_day`` of the model that was deployed during the
    day (0.5 / NaN on the first day: no model, the robot does not react).

    ``seeds``: run the loop once per model seed (column ``run`` = the seed). The
    self-labelling does not depend on the model, so the runs share one store: the day's
    tracks are labelled and stored once, and each seed's collector retrains on it into its
    own ``models-seed<S>`` folder, the seeds' retrains of a day in ``n_jobs`` threads
    (default `intent.evaluate.default_n_jobs`; fits are seeded and thread-safe, so the
    numbers are those of separate runs).
    """
    from concurrent.futures import ThreadPoolExecutor

    multi = seeds is not None
    seeds = [int(seed)] if seeds is None else [int(s) for s in seeds]
    if not seeds:
        raise ValueError("ssl_over_days: seeds is empty; give at least one model seed")
    kw = dict(model=model, feature_set=feature_set, model_params=model_params,
              min_sequences=min_sequences)
    cols = [SelfSupervisedCollector(store_dir, labeller, seed=s,
                                    models_subdir=f"models-seed{s}" if multi else "models",
                                    **kw) for s in seeds]
    writer = cols[0]
    if n_jobs is None:
        from .evaluate import default_n_jobs

        n_jobs = default_n_jobs()
    n_jobs = max(1, min(int(n_jobs), len(cols)))

    def retrain(col):
        try:
            return col.retrain()
        except ValueError as exc:               # not enough data yet: keep collecting
            return exc

    rows = []
    try:
        for day in sorted(tracks[day_column].unique()):
            writer.ingest_batch(tracks[tracks[day_column] == day])
            deployed = [c.version for c in cols]
            if n_jobs > 1:
                with ThreadPoolExecutor(n_jobs) as pool:
                    results = list(pool.map(retrain, cols))
            else:
                results = [retrain(c) for c in cols]
            for col, dep, res in zip(cols, deployed, results):
                row = {"day": day, "deployed_version": dep}
                if isinstance(res, ValueError):
                    data = col.data()
                    row.update(version=col.version,
                               n_sequences=len(data.sequences) if data is not None else 0,
                               note=str(res))
                else:
                    m = res.metrics
                    row.update(version=res.version, n_sequences=res.n_sequences,
                               auroc_on_day=m.get("prev_pooled_auroc",
                                                  0.5 if dep == 0 else np.nan),
                               mean_bin_auroc_on_day=m.get("prev_mean_bin_auroc",
                                                           0.5 if dep == 0 else np.nan),
                               fit_seconds=m.get("fit_seconds"))
                if multi:
                    row["run"] = col.seed
                rows.append(row)
    finally:
        SequenceStore.forget(writer.root)
    out = pd.DataFrame(rows)
    if multi:
        out = out.sort_values(["run", "day"], kind="stable").reset_index(drop=True)
    return out
