"""The paper's six feature sets (sec. 2.2) and the causal velocity they use.

=====  ==================================================================  =================
name   columns                                                             needs
=====  ==================================================================  =================
f1     d = hypot(x, y) (m)                                                 positions
f2     torso_yaw (rad)                                                     torso_yaw
f3     x, y (m)                                                            positions
f4     f3 + sin(torso_yaw), cos(torso_yaw)                                 torso_yaw
f5     f4 + sin(head_yaw), cos(head_yaw)                                   torso + head yaw
f6     f5 + vx, vy (m/s)                                                   torso + head yaw
fa     the look-ahead cues (:data:`LOOKAHEAD_COLUMNS`)                     positions
f3a    f3 + the look-ahead cues                                            positions
f5a    f5 + the look-ahead cues                                            torso + head yaw
=====  ==================================================================  =================

f1-f6 are the paper's; the look-ahead cues (not the paper's) say where the person is going
relative to the robot (:func:`cue_columns`): the speed toward the robot and around it, the
heading relative to the bearing of the robot, the constant-velocity closest approach and the
time to it, the time to reach the interaction radius at the current speed.

Velocity is *causal* (from the past only) so that the same numbers come out offline and on the
robot: finite differences of the torso position smoothed by a first-order low-pass filter with
time constant :data:`VELOCITY_TAU_S`, starting from v = 0 at the first sample of a sequence.
:class:`VelocityFilter` computes it one step at a time.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .config import INTERACTION_RADIUS_M, STOP_SPEED_M_S, within

#: time constant of the causal velocity low-pass filter, seconds: the causal smoothing window
#: of the velocity and of every look-ahead cue
VELOCITY_TAU_S = 0.5
#: the look-ahead cues (:func:`cue_columns`): m/s, m/s, cosine, m, s, s
LOOKAHEAD_COLUMNS = ("radial_mps", "tangential_mps", "heading_cos", "cv_min_distance_m",
                     "cv_time_to_min_s", "time_to_radius_s")
#: the look-ahead cues' times are capped at this (s): a person standing, or walking away, has
#: no finite time to the robot
CUE_TIME_CAP_S = 30.0
#: below this speed (m/s) a person has no heading: ``heading_cos`` is 0
STANDING_MPS = 0.05
#: the columns computed from the causal velocity
VELOCITY_COLUMNS = ("vx", "vy") + LOOKAHEAD_COLUMNS


@dataclass(frozen=True)
class FeatureSet:
    """A named feature set: the columns it produces and the track-table columns it needs."""

    name: str
    columns: tuple[str, ...]
    needs: tuple[str, ...]
    description: str


_POS = ("x", "y")
_TORSO = ("sin_torso_yaw", "cos_torso_yaw")
_HEAD = ("sin_head_yaw", "cos_head_yaw")
FEATURE_SETS: dict[str, FeatureSet] = {
    "f1": FeatureSet("f1", ("d",), (), "distance to the robot"),
    "f2": FeatureSet("f2", ("torso_yaw",), ("torso_yaw",), "torso orientation"),
    "f3": FeatureSet("f3", _POS, (), "torso position"),
    "f4": FeatureSet("f4", _POS + _TORSO, ("torso_yaw",), "position + torso orientation"),
    "f5": FeatureSet("f5", _POS + _TORSO + _HEAD, ("torso_yaw", "head_yaw"),
                     "position + torso and head orientation"),
    "f6": FeatureSet("f6", _POS + _TORSO + _HEAD + ("vx", "vy"), ("torso_yaw", "head_yaw"),
                     "position + orientations + velocity"),
    "fa": FeatureSet("fa", LOOKAHEAD_COLUMNS, (), "look-ahead cues"),
    "f3a": FeatureSet("f3a", _POS + LOOKAHEAD_COLUMNS, (), "position + look-ahead cues"),
    "f5a": FeatureSet("f5a", _POS + _TORSO + _HEAD + LOOKAHEAD_COLUMNS,
                      ("torso_yaw", "head_yaw"), "position + orientations + look-ahead cues"),
}


#: "near the robot" for the presence cues: at most this distance (m), the interaction radius
#: (:data:`intent.config.INTERACTION_RADIUS_M`, that of the paper's rule: 1 m for 5 s)
NEAR_RADIUS_M = INTERACTION_RADIUS_M
#: "standing still" for the presence cues: causal speed below this (m/s), the stop speed of
#: :func:`intent.pedestrians.walking_stats`
STILL_SPEED_MPS = STOP_SPEED_M_S

#: Cues used alone as controls (not the paper's): a claim that also holds for a score on one
#: of these alone is not informative. All are causal (the past of the sequence only).
#: ``c_time``: time since the sequence's first sample (s); ``c_closest``: the smallest distance
#: to the robot so far in the sequence (m), i.e. the closest approach up to now; ``c_dwell``:
#: the time spent within :data:`NEAR_RADIUS_M` so far (s); ``c_still``: the time spent within
#: :data:`NEAR_RADIUS_M` and slower than :data:`STILL_SPEED_MPS` so far (s). The last two know
#: only "already there": on the paper's coffee protocol, whose interaction is the end of a 5 s
#: stay within 1 m, they see the stay itself.
CONTROL_FEATURE_SETS: dict[str, FeatureSet] = {
    "c_time": FeatureSet("c_time", ("t_since_start",), (), "time since the sequence began"),
    "c_closest": FeatureSet("c_closest", ("d_min_so_far",), (), "closest approach so far"),
    "c_dwell": FeatureSet("c_dwell", ("dwell_so_far",), (),
                          f"time within {NEAR_RADIUS_M:g} m so far"),
    "c_still": FeatureSet("c_still", ("still_near_so_far",), (),
                          f"time standing still (< {STILL_SPEED_MPS:g} m/s) within "
                          f"{NEAR_RADIUS_M:g} m so far"),
}


#: the feature sets that need positions only
_POSITION_ONLY = {n for n, f in FEATURE_SETS.items() if not f.needs}


def get_feature_set(name: str) -> FeatureSet:
    """The :class:`FeatureSet` called ``name`` (f1 ... f6, or a control cue of
    :data:`CONTROL_FEATURE_SETS`); a clear error lists the valid names."""
    try:
        return FEATURE_SETS[name] if name in FEATURE_SETS else CONTROL_FEATURE_SETS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown feature set {name!r}; valid feature sets are "
                         f"{', '.join(FEATURE_SETS)} (controls: "
                         f"{', '.join(CONTROL_FEATURE_SETS)})") from None


def available_feature_sets(df: pd.DataFrame) -> list[str]:
    """Feature sets this table can give (those whose yaw columns are present)."""
    have = {c for c in ("torso_yaw", "head_yaw") if c in df.columns and df[c].notna().any()}
    return [n for n, fs in FEATURE_SETS.items() if set(fs.needs) <= have]


def distance(samples: pd.DataFrame) -> np.ndarray:
    """Distance of each sample to the robot, hypot(x, y), metres."""
    return np.hypot(samples["x"].to_numpy(float), samples["y"].to_numpy(float))


def causal_velocity(t, x, y, tau_s: float = VELOCITY_TAU_S) -> tuple[np.ndarray, np.ndarray]:
    """Causal velocity (m/s) of one sequence sampled at times ``t`` (s), positions in m.

    ``v_0 = 0``; ``v_k = a_k (p_k - p_{k-1}) / dt_k + (1 - a_k) v_{k-1}`` with
    ``a_k = dt_k / (tau_s + dt_k)``. Uses only samples up to k.
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    n = len(t)
    vx, vy = np.zeros(n), np.zeros(n)
    if n < 2:
        return vx, vy
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("causal_velocity: times must be strictly increasing")
    if np.allclose(dt, dt[0], rtol=1e-6, atol=1e-9):
        from scipy.signal import lfilter          # imported here: scipy.signal is slow to import

        a = dt[0] / (tau_s + dt[0])
        b, den = [a], [1.0, -(1.0 - a)]
        vx[1:] = lfilter(b, den, np.diff(x) / dt)
        vy[1:] = lfilter(b, den, np.diff(y) / dt)
        return vx, vy
    f = VelocityFilter(tau_s)
    for k in range(n):
        vx[k], vy[k] = f.update(t[k], x[k], y[k])
    return vx, vy


class VelocityFilter:
    """One-step version of :func:`causal_velocity`, for one tracked person."""

    __slots__ = ("tau_s", "t", "x", "y", "vx", "vy")

    def __init__(self, tau_s: float = VELOCITY_TAU_S):
        self.tau_s = tau_s
        self.t = None
        self.x = self.y = 0.0
        self.vx = self.vy = 0.0

    def update(self, t: float, x: float, y: float) -> tuple[float, float]:
        """Feed one sample (s, m, m); returns the velocity estimate (m/s, m/s)."""
        if self.t is not None:
            dt = t - self.t
            if dt <= 0:
                raise ValueError(f"VelocityFilter: time went from {self.t} to {t} s")
            a = dt / (self.tau_s + dt)
            self.vx = a * (x - self.x) / dt + (1 - a) * self.vx
            self.vy = a * (y - self.y) / dt + (1 - a) * self.vy
        self.t, self.x, self.y = t, x, y
        return self.vx, self.vy


def add_velocity(samples: pd.DataFrame, tau_s: float = VELOCITY_TAU_S) -> pd.DataFrame:
    """Return ``samples`` with causal ``vx, vy`` (m/s) per sequence (needs sequence_id, t)."""
    for c in ("sequence_id", "t", "x", "y"):
        if c not in samples.columns:
            raise ValueError(f"velocity needs column '{c}' (run intent.segment first)")
    out = samples.copy()
    vx = np.zeros(len(out))
    vy = np.zeros(len(out))
    sid = out["sequence_id"].to_numpy()
    if len(sid) and np.any(np.diff(sid) < 0):
        raise ValueError("velocity: samples must be sorted by (sequence_id, t)")
    bounds = np.r_[0, np.flatnonzero(np.diff(sid)) + 1, len(sid)]
    t, x, y = (out[c].to_numpy(float) for c in ("t", "x", "y"))
    for s0, s1 in zip(bounds[:-1], bounds[1:]):
        vx[s0:s1], vy[s0:s1] = causal_velocity(t[s0:s1], x[s0:s1], y[s0:s1], tau_s)
    out["vx"], out["vy"] = vx, vy
    return out


def _per_sequence(samples: pd.DataFrame, values: np.ndarray, how: str) -> np.ndarray:
    if "sequence_id" not in samples.columns:
        raise ValueError("control cues need the sequence_id column (run intent.segment first)")
    return pd.Series(values).groupby(samples["sequence_id"].to_numpy()).transform(how).to_numpy()


def _column(samples: pd.DataFrame, col: str) -> np.ndarray:
    if col == "d":
        return distance(samples)
    if col == "t_since_start":
        t = samples["t"].to_numpy(float)
        return t - _per_sequence(samples, t, "min")
    if col == "d_min_so_far":
        return _per_sequence(samples, distance(samples), "cummin")
    if col in ("dwell_so_far", "still_near_so_far"):
        return time_near_so_far(samples, still=col == "still_near_so_far")
    if col in ("x", "y", "torso_yaw", "head_yaw", "vx", "vy"):
        return samples[col].to_numpy(float)
    base, fn = col.split("_", 1)[1], np.sin if col.startswith("sin_") else np.cos
    return fn(samples[base].to_numpy(float))


def cue_columns(x, y, vx, vy, *, radius_m: float = INTERACTION_RADIUS_M) -> dict:
    """The look-ahead cues of positions ``x, y`` (m, robot frame) and causal velocities
    ``vx, vy`` (m/s), one value per element (the same function offline and online):

    ``radial_mps``
        speed toward the robot (m/s; negative: away).
    ``tangential_mps``
        speed around the robot, counter-clockwise positive (m/s).
    ``heading_cos``
        cosine between the velocity and the direction to the robot (1: straight at it; 0 below
        :data:`STANDING_MPS`).
    ``cv_min_distance_m``, ``cv_time_to_min_s``
        the constant-velocity closest approach, at ``tau* = max(0, -p.v / |v|^2)`` (the
        distance now for a person standing or walking away), and ``tau*`` (s, at most
        :data:`CUE_TIME_CAP_S`).
    ``time_to_radius_s``
        the time to come within ``radius_m`` at the current radial speed (s; 0 within it,
        :data:`CUE_TIME_CAP_S` when not approaching, at most that).
    """
    x, y, vx, vy = (np.asarray(a, dtype=float) for a in (x, y, vx, vy))
    d = np.hypot(x, y)
    dd = np.maximum(d, 1e-9)
    speed = np.hypot(vx, vy)
    radial = -(x * vx + y * vy) / dd
    moving = speed >= STANDING_MPS
    v2 = vx * vx + vy * vy
    tau = np.where(v2 > 0, np.maximum(0.0, -(x * vx + y * vy) / np.where(v2 > 0, v2, 1.0)), 0.0)
    approaching = radial > 0
    to_radius = np.where(approaching, (d - radius_m) / np.where(approaching, radial, 1.0),
                         CUE_TIME_CAP_S)
    return {"radial_mps": radial, "tangential_mps": (x * vy - y * vx) / dd,
            "heading_cos": np.where(moving, radial / np.where(moving, speed, 1.0), 0.0),
            "cv_min_distance_m": np.hypot(x + vx * tau, y + vy * tau),
            "cv_time_to_min_s": np.minimum(tau, CUE_TIME_CAP_S),
            "cv_time_to_min_uncapped_s": tau,
            "time_to_radius_s": np.where(within(d, radius_m), 0.0,
                                         np.minimum(to_radius, CUE_TIME_CAP_S))}


def lookahead_cues(samples: pd.DataFrame, *, tau_s: float = VELOCITY_TAU_S) -> pd.DataFrame:
    """Per sample: ``d`` (m), ``vx, vy`` (m/s, causal with time constant ``tau_s``) and the
    look-ahead cues of :func:`cue_columns` (and ``cv_time_to_min_uncapped_s``), indexed like
    ``samples`` (sorted by sequence and time)."""
    s = add_velocity(samples[["sequence_id", "t", "x", "y"]], tau_s)
    x, y, vx, vy = (s[c].to_numpy(float) for c in ("x", "y", "vx", "vy"))
    return pd.DataFrame({"d": np.hypot(x, y), "vx": vx, "vy": vy,
                         **cue_columns(x, y, vx, vy)}, index=samples.index)


def time_near_so_far(samples: pd.DataFrame, *, radius_m: float = NEAR_RADIUS_M,
                     still: bool = False, still_mps: float = STILL_SPEED_MPS) -> np.ndarray:
    """Per sample, the seconds its sequence has spent within ``radius_m`` of the robot up to and
    including this sample (causal). Sample k counts the interval from sample k-1 to k when its
    distance is at most ``radius_m`` (m) (and, with ``still``, its causal speed is below
    ``still_mps`` m/s); a sequence's first sample counts 0 s. Needs ``sequence_id, t, x, y``
    in time order within each sequence."""
    if "sequence_id" not in samples.columns:
        raise ValueError("control cues need the sequence_id column (run intent.segment first)")
    sid = samples["sequence_id"].to_numpy()
    t = samples["t"].to_numpy(float)
    first = np.r_[True, sid[1:] != sid[:-1]]
    dt = np.where(first, 0.0, np.diff(t, prepend=t[0]))
    near = within(distance(samples), radius_m)
    if still:
        v = samples if {"vx", "vy"} <= set(samples.columns) else add_velocity(samples)
        near &= np.hypot(v["vx"].to_numpy(float), v["vy"].to_numpy(float)) < still_mps
    return _per_sequence(samples, np.where(near, dt, 0.0), "cumsum")


def feature_matrix(samples: pd.DataFrame, name: str) -> np.ndarray:
    """The (n_samples, k) float64 feature matrix of feature set ``name`` (f1 ... f6).

    Rows are in the order of ``samples``. Raises ``ValueError`` for an unknown feature set,
    for data lacking the yaw columns a set needs, and for NaN features (naming the sequences).
    """
    fs = get_feature_set(name)
    missing = [c for c in fs.needs if c not in samples.columns or samples[c].isna().all()]
    if missing:
        usable = available_feature_sets(samples)
        raise ValueError(
            f"{name} needs {' and '.join(missing)}; this recording has "
            f"{'only positions' if set(usable) <= _POSITION_ONLY else 'no ' + missing[0]}; "
            f"use {' or '.join(usable) if usable else 'f1 or f3'}")
    if set(VELOCITY_COLUMNS) & set(fs.columns) and not {"vx", "vy"} <= set(samples.columns):
        samples = add_velocity(samples)
    cues = (cue_columns(*(samples[c].to_numpy(float) for c in ("x", "y", "vx", "vy")))
            if set(LOOKAHEAD_COLUMNS) & set(fs.columns) else {})
    X = np.column_stack([cues[c] if c in cues else _column(samples, c)
                         for c in fs.columns]).astype(np.float64)
    bad = ~np.isfinite(X).all(axis=1)
    if bad.any():
        where = (f"sequences {sorted(samples['sequence_id'].to_numpy()[bad][:5].tolist())}"
                 if "sequence_id" in samples.columns else f"rows {np.flatnonzero(bad)[:5]}")
        raise ValueError(f"{name}: {int(bad.sum())} samples have NaN/inf features ({where}); "
                         "a yaw column is empty there: drop those sequences or use f1/f3")
    return X


__all__ = ["FEATURE_SETS", "CONTROL_FEATURE_SETS", "NEAR_RADIUS_M", "STILL_SPEED_MPS",
           "time_near_so_far", "FeatureSet", "get_feature_set", "available_feature_sets",
           "feature_matrix", "distance", "causal_velocity", "VelocityFilter", "add_velocity",
           "VELOCITY_TAU_S", "LOOKAHEAD_COLUMNS", "VELOCITY_COLUMNS", "CUE_TIME_CAP_S", "STANDING_MPS",
           "cue_columns", "lookahead_cues"]
