"""Tracker model: true poses -> the track table a body tracker would record.

Applies, each switchable and seeded (see :class:`TrackerNoise`): the sensor's field of view
and range (a person is only tracked while visible; a person who leaves the view and comes back
gets a new id), a global 30 Hz frame clock with timestamp jitter and dropped frames, short
dropouts (same id) and rare long losses (new id), ID switches, AR(1) position noise with rare
5-9 cm jumps, yaw noise (larger on the head, and larger still when the face points away from
the sensor) and rare 180-degree torso flips (a left/right skeleton swap).

Range and occlusion: position and yaw noise sds grow linearly with the horizontal distance
from the sensor; ID switches, long losses and torso flips are hazards that grow with the
square of that distance and jump while another person stands between the sensor and the body
(occlusion, decided per frame from the true positions). The head pose the tracker reports is
not the gaze direction: people turn the head only part of the way toward what they look at
(the eyes do the rest), each with their own gain and a habitual offset.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..schema import SensorPose, wrap_angle
from ._engine import Trajectories


@dataclass(frozen=True)
class Sensor:
    """Where the body-tracking sensor sits (robot frame) and what it can see.

    x_m, y_m : sensor position, m. height_m : optical centre above the floor, m.
    yaw_rad : direction of the optical axis, rad (0 = along the robot's +x).
    pitch_rad : downward tilt of the optical axis, rad.
    fov_deg : horizontal field of view, degrees (Azure Kinect: 120 wide mode, 75 narrow mode).
    min_range_m, max_range_m : horizontal distance from the sensor within which bodies are
        tracked, m (the Kinect body tracker loses people beyond ~5-6 m).
    """

    x_m: float = 0.0
    y_m: float = 0.0
    height_m: float = 2.0
    yaw_rad: float = 0.0
    pitch_rad: float = np.deg2rad(25.0)
    fov_deg: float = 120.0
    min_range_m: float = 0.3
    max_range_m: float = 5.5

    def pose(self):
        """The same placement as an :class:`intent.SensorPose` (for the Kinect JSON)."""
        return SensorPose(height_m=self.height_m, pitch_rad=self.pitch_rad, x_m=self.x_m,
                          y_m=self.y_m, yaw_rad=self.yaw_rad)

    def visible(self, x, y):
        """Boolean mask: robot-frame points (m) inside the field of view and range."""
        dx, dy = np.asarray(x) - self.x_m, np.asarray(y) - self.y_m
        r = np.hypot(dx, dy)
        bearing = wrap_angle(np.arctan2(dy, dx) - self.yaw_rad)
        return ((np.abs(bearing) <= np.deg2rad(self.fov_deg) / 2)
                & (r >= self.min_range_m) & (r <= self.max_range_m))


@dataclass(frozen=True)
class TrackerNoise:
    """Artefacts of a body tracker (set ``enabled=False`` for perfect tracking).

    All rates are per second of a tracked person unless said otherwise; durations in s;
    lengths in m; angles in rad.

    timestamp_jitter_s : sd of the frame timestamp jitter around the nominal 1/rate clock.
    frame_drop_prob : probability that the sensor drops a whole frame (all bodies).
    pos_sigma_m : sd of the position noise per axis (AR(1) over frames, ``pos_corr``) at the
        sensor (plus ``pos_sigma_per_m`` per m of range, see below).
    jump_rate_hz, jump_min_m, jump_max_m : rare position jumps of 5-9 cm lasting 1-3 frames.
    torso_yaw_sigma_rad, head_yaw_sigma_rad : yaw noise sd (AR(1), ``yaw_corr``).
    head_back_sigma_rad : extra head yaw noise sd when the face points away from the sensor.
    flip_rate_hz, flip_s : rare 180-degree torso flips, lasting ``flip_s`` = (min, max) s.
    dropout_rate_hz, dropout_s : short losses (id kept), durations (min, max) s.
    loss_rate_hz, loss_s : rare long losses (the person comes back with a new id).
    id_switch_rate_hz : the tracker gives the same person a new id (splits the track).
    close_range_m, close_switch_rate_hz : below this horizontal distance from the sensor the
        body no longer fits the view (a sensor above a machine sees a user from above, the
        legs out of frame): the tracker re-detects the person under a new id at this extra
        rate (per s spent that close); off by default (it multiplies the heuristic positives
        of users standing at the machine: one per fragment).

    Range model (``range_effects``; r = horizontal distance from the sensor, m): the sd of
    position noise is ``pos_sigma_m + pos_sigma_per_m * r``, of the yaws
    ``*_yaw_sigma_rad + *_yaw_sigma_per_m * r``; the hazards of ID switches, long losses and
    torso flips are their base rates times ``(r / range_ref_m) ** 2`` (so they are the base
    rates at ``range_ref_m``). Numbers: the Azure Kinect depth error grows with distance
    (Toelgyessy et al. 2021, "Evaluation of the Azure Kinect and its comparison to Kinect V1
    and Kinect V2", Sensors 21(2):413: depth sd of a few mm at 1 m rising several-fold toward
    4-5 m), and its body tracking's joint positions scatter by about 1-2 cm near the sensor and
    several cm at 3-5 m, with more lost / mis-oriented skeletons (left/right swaps) far away and
    in side views (Albert et al. 2020, "Evaluation of the pose tracking performance of the Azure
    Kinect and Kinect v2 for gait analysis", Sensors 20(18):5104; Romeo et al. 2021, Sensors
    21(3):984). The defaults give a pelvis sd of 1.2 cm at 1 m and 3.9 cm at 5.5 m, head-yaw
    sd 7.5 deg at 1 m and 19 deg at 5.5 m; with ``range_effects=False`` the sds and rates are
    the values at ``range_ref_m`` everywhere (no range dependence).

    Occlusion (``occlusion_effects``): a body is occluded in a frame when another tracked
    person is nearer the sensor by more than 0.3 m and within ``occlusion_width_m`` of its line
    of sight, and tall enough to cut it (:func:`occluded`); while occluded, the ID-switch hazard grows by
    ``occlusion_switch_rate_hz``, the long-loss hazard by ``occlusion_loss_rate_hz`` and the flip
    hazard is multiplied by ``occlusion_flip_factor``.

    Head pose (``head_gain``, ``head_offset_sd_rad``; ``partial_head_turn``): the reported head
    yaw relative to the torso is ``gain * (gaze - torso) + offset`` with a person-specific
    ``gain`` ~ U(``head_gain``) and ``offset`` ~ N(0, ``head_offset_sd_rad``): in orienting
    shifts the head contributes only part of the gaze shift, typically 50-90 % and less for
    small shifts (Freedman 2008, "Coordination of the eyes and head during visual orienting",
    Exp Brain Res 190:369; Stahl 1999, Exp Brain Res 126:41).
    """

    enabled: bool = True
    timestamp_jitter_s: float = 0.002
    frame_drop_prob: float = 0.005
    pos_sigma_m: float = 0.006
    pos_corr: float = 0.6
    jump_rate_hz: float = 0.05
    jump_min_m: float = 0.05
    jump_max_m: float = 0.09
    torso_yaw_sigma_rad: float = np.deg2rad(2.0)
    head_yaw_sigma_rad: float = np.deg2rad(5.0)
    head_back_sigma_rad: float = np.deg2rad(20.0)
    yaw_corr: float = 0.7
    flip_rate_hz: float = 0.01
    flip_s: tuple = (0.1, 0.8)
    dropout_rate_hz: float = 0.03
    dropout_s: tuple = (0.07, 0.5)
    loss_rate_hz: float = 0.002
    loss_s: tuple = (1.2, 3.0)
    id_switch_rate_hz: float = 0.002
    close_range_m: float = 0.75
    close_switch_rate_hz: float = 0.0
    range_effects: bool = True
    range_ref_m: float = 3.0
    pos_sigma_per_m: float = 0.006
    torso_yaw_sigma_per_m: float = np.deg2rad(0.8)
    head_yaw_sigma_per_m: float = np.deg2rad(2.5)
    occlusion_effects: bool = True
    occlusion_width_m: float = 0.25
    occlusion_switch_rate_hz: float = 0.01
    occlusion_loss_rate_hz: float = 0.005
    occlusion_flip_factor: float = 5.0
    partial_head_turn: bool = True
    head_gain: tuple = (0.55, 0.9)
    head_offset_sd_rad: float = np.deg2rad(6.0)

    def __post_init__(self):
        for name, val in self.__dict__.items():
            if isinstance(val, bool):
                continue
            vals = val if isinstance(val, tuple) else (val,)
            if any((not np.isfinite(v)) or v < 0 for v in vals):
                raise ValueError(f"TrackerNoise.{name} must be finite and >= 0, got {val}")
        for name in ("pos_corr", "yaw_corr", "frame_drop_prob"):
            if getattr(self, name) >= 1:
                raise ValueError(f"TrackerNoise.{name} must be < 1, got {getattr(self, name)}")
        if self.range_ref_m <= 0:
            raise ValueError(f"TrackerNoise.range_ref_m must be > 0 m, got {self.range_ref_m}")
        if self.head_gain[1] > 1.5:
            raise ValueError(f"TrackerNoise.head_gain = {self.head_gain}: a fraction of the "
                             "gaze shift the head makes, (min, max) <= 1.5")
        for name in ("flip_s", "dropout_s", "loss_s", "head_gain"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"TrackerNoise.{name} = {getattr(self, name)}: (min, max) s")

    @classmethod
    def off(cls) -> "TrackerNoise":
        """Perfect tracking: no noise, no losses (field of view and range still apply)."""
        return cls(enabled=False)


def _row_intervals(rng, hazard, row_end, lo_s, hi_s, dt):
    """Random intervals starting at rows with per-row ``hazard`` (1/s): returns the start rows
    and the end rows (exclusive, clipped to each row's agent: ``row_end``)."""
    start = np.flatnonzero(rng.random(len(hazard)) < hazard * dt)
    length = np.maximum(1, np.round(rng.uniform(lo_s, hi_s, len(start)) / dt)).astype(np.int64)
    return start, np.minimum(start + length, row_end[start])


def _mark(n_rows, start, end):
    """Boolean mask over rows covered by the intervals [start, end)."""
    diff = np.zeros(n_rows + 1, np.int64)
    np.add.at(diff, start, 1)
    np.add.at(diff, end, -1)
    return np.cumsum(diff[:-1]) > 0


def occluded(g, x, y, sensor: Sensor, visible, width_m=0.25, margin_m=0.3):
    """Per row: another visible person in the same frame ``g`` stands nearer the sensor (by
    more than ``margin_m``) within ``width_m`` of the line of sight (m) to this body's chest
    (1.3 m high), and high enough (1.7 m) to cut it: a sensor above head height sees over
    people close to it (those nearer than ``(h - 1.7) / (h - 1.3)`` of the range)."""
    h = sensor.height_m
    near_frac = float(np.clip((h - 1.7) / (h - 1.3), 0.0, 1.0)) if h > 1.3 else 0.0
    idx = np.flatnonzero(visible)
    out = np.zeros(len(g), bool)
    if len(idx) < 2:
        return out
    idx = idx[np.argsort(g[idx], kind="stable")]
    gg = g[idx]
    dx, dy = x[idx] - sensor.x_m, y[idx] - sensor.y_m
    r = np.hypot(dx, dy)
    ux, uy = dx / np.maximum(r, 1e-6), dy / np.maximum(r, 1e-6)
    occ = np.zeros(len(idx), bool)
    k = 1
    while k < len(idx):
        same = np.flatnonzero(gg[k:] == gg[:-k])
        if not len(same):
            break
        i, j = same, same + k
        for a, b in ((i, j), (j, i)):      # does b hide a?
            along = dx[b] * ux[a] + dy[b] * uy[a]
            across = np.abs(dx[b] * uy[a] - dy[b] * ux[a])
            occ[a] |= ((along < r[a] - margin_m) & (along > near_frac * r[a])
                       & (across < width_m))
        k += 1
    out[idx] = occ
    return out


def _ar1(rng, n, sigma, rho):
    e = rng.standard_normal(n) * sigma * np.sqrt(1 - rho ** 2)
    from scipy.signal import lfilter      # imported here: scipy.signal is slow to import

    return lfilter([1.0], [1.0, -rho], e)


@dataclass
class Tracked:
    """Tracker output (rows kept, in the order of the trajectory rows)."""

    rows: np.ndarray            # index into the trajectory rows
    track: np.ndarray           # track id per kept row (0..T-1, by first appearance)
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    torso: np.ndarray
    head: np.ndarray
    report: dict


def _frame_clock(traj: Trajectories, day, start_frame, n_days: int, noise: TrackerNoise, rng):
    """Per row its day's frame, the day, and the frame's global index; per frame the timestamp
    jitter (s) and whether the tracker dropped it."""
    dt = traj.dt
    frame = start_frame[traj.agent] + traj.step.astype(np.int64)
    d = day[traj.agent]
    n_frames = np.zeros(n_days, np.int64)
    np.maximum.at(n_frames, d, frame + 1)
    off = np.r_[0, np.cumsum(n_frames)[:-1]]
    g = off[d] + frame
    total = int(n_frames.sum())
    on = noise.enabled
    jit = (np.clip(rng.normal(0, noise.timestamp_jitter_s, total), -0.4 * dt, 0.4 * dt)
           if on else np.zeros(total))
    drop_frame = (rng.random(total) < noise.frame_drop_prob) if on else np.zeros(total, bool)
    return frame, d, g, jit, drop_frame


def _hazards(traj: Trajectories, g, visible, row_end, rng_true, sensor: Sensor,
             noise: TrackerNoise, rng):
    """Rows lost to dropouts and long losses, id switches and torso flips (all growing with
    range and occlusion); returns (drop, loss, switch, flip, n_losses, n_occluded_rows)."""
    dt = traj.dt
    n_rows = len(traj.agent)
    rf = ((rng_true / noise.range_ref_m) ** 2 if noise.range_effects else np.ones(n_rows))
    occ = (occluded(g, traj.x, traj.y, sensor, visible, noise.occlusion_width_m)
           if noise.occlusion_effects else np.zeros(n_rows, bool))
    drop = _mark(n_rows, *_row_intervals(rng, np.full(n_rows, noise.dropout_rate_hz),
                                         row_end, *noise.dropout_s, dt))
    loss_h = noise.loss_rate_hz * rf + noise.occlusion_loss_rate_hz * occ
    ls, le = _row_intervals(rng, loss_h, row_end, *noise.loss_s, dt)
    loss = _mark(n_rows, ls, le)
    sw_h = noise.id_switch_rate_hz * rf + noise.occlusion_switch_rate_hz * occ
    switch = rng.random(n_rows) < sw_h * dt
    if noise.close_switch_rate_hz > 0:
        close = rng_true < noise.close_range_m
        switch |= close & (rng.random(n_rows) < noise.close_switch_rate_hz * dt)
    # a long loss ends with a new id
    switch[np.minimum(le, row_end[ls] - 1)] = True
    flip_h = noise.flip_rate_hz * rf * np.where(occ, noise.occlusion_flip_factor, 1.0)
    flip_all = _mark(n_rows, *_row_intervals(rng, flip_h, row_end, *noise.flip_s, dt))
    return drop, loss, switch, flip_all, int(len(ls)), int((occ & visible).sum())


def _position_noise(x, y, r_k, dt: float, noise: TrackerNoise, rng) -> int:
    """Correlated position noise growing with range (m) and short position jumps, added to
    ``x``, ``y`` in place; returns the number of jumps."""
    m = len(x)
    sig = noise.pos_sigma_m + noise.pos_sigma_per_m * r_k
    x += _ar1(rng, m, 1.0, noise.pos_corr) * sig
    y += _ar1(rng, m, 1.0, noise.pos_corr) * sig
    js = np.flatnonzero(rng.random(m) < noise.jump_rate_hz * dt)
    if len(js):
        ln = rng.integers(1, 4, len(js))
        mag = rng.uniform(noise.jump_min_m, noise.jump_max_m, len(js))
        ang = rng.uniform(-np.pi, np.pi, len(js))
        idx = np.concatenate([js + i for i in range(3)])
        use = np.concatenate([ln > i for i in range(3)])
        jx, jy = np.tile(mag * np.cos(ang), 3), np.tile(mag * np.sin(ang), 3)
        ok = use & (idx < m)
        np.add.at(x, idx[ok], jx[ok])
        np.add.at(y, idx[ok], jy[ok])
    return int(len(js))


def _yaw_noise(torso, head, x, y, r_k, ag, n_agents: int, sensor: Sensor,
               noise: TrackerNoise, rng):
    """The partial head turn (per person gain and offset), yaw noise growing with range, and
    the poorly observed head of a face turned away from the sensor; returns (torso, head),
    radians, unwrapped."""
    m = len(torso)
    if noise.partial_head_turn:
        # the head makes only part of the gaze shift, with a habitual offset (per person)
        gain = rng.uniform(*noise.head_gain, n_agents)
        offset = rng.normal(0, noise.head_offset_sd_rad, n_agents)
        head = torso + gain[ag] * wrap_angle(head - torso) + offset[ag]
    torso = torso + _ar1(rng, m, 1.0, noise.yaw_corr) * (
        noise.torso_yaw_sigma_rad + noise.torso_yaw_sigma_per_m * r_k)
    # the face points away from the sensor: head orientation is poorly observed
    to_sensor = np.arctan2(sensor.y_m - y, sensor.x_m - x)
    away = np.abs(wrap_angle(head - to_sensor)) > np.pi / 2
    head = head + _ar1(rng, m, 1.0, noise.yaw_corr) * (
        noise.head_yaw_sigma_rad + noise.head_yaw_sigma_per_m * r_k) + np.where(
        away, _ar1(rng, m, noise.head_back_sigma_rad, noise.yaw_corr), 0.0)
    return torso, head


def _kept_rows(traj: Trajectories, visible, switch, drop, loss, dropped_frame,
               single_take: bool):
    """The rows the tracker reports and their track ids (a new id at every reappearance and
    switch; ids by first appearance, tracks contiguous)."""
    a, n_steps = traj.agent, traj.n_steps
    row0 = np.r_[0, np.cumsum(n_steps)[:-1]]
    first = np.zeros(len(a), bool)
    first[row0[n_steps > 0]] = True
    prev_vis = np.r_[False, visible[:-1]] & ~first
    new_track = (visible & ~prev_vis) | switch
    run = np.cumsum(new_track)
    keep = visible & ~drop & ~loss & ~dropped_frame
    if single_take:
        vis_idx = np.flatnonzero(visible)
        first_run = np.full(len(n_steps), -1, np.int64)
        ua, ui = np.unique(a[vis_idx], return_index=True)
        first_run[ua] = run[vis_idx[ui]]
        keep &= run == first_run[a]
    rows = np.flatnonzero(keep)
    run_k = run[rows]
    track_id = np.cumsum(np.r_[0, np.diff(run_k) != 0]).astype(np.int64)
    return rows, track_id


def track(traj: Trajectories, *, day: np.ndarray, start_frame: np.ndarray,
          day_t0: np.ndarray, sensor: Sensor, noise: TrackerNoise,
          rng: np.random.Generator, single_take: bool = False) -> Tracked:
    """Apply the sensor and tracker model to the true trajectories.

    ``day`` and ``start_frame`` are per agent (the agent's step 0 is frame ``start_frame`` of its
    day's frame clock); ``day_t0`` is the absolute time (s) of frame 0 of each day.
    """
    dt = traj.dt
    a = traj.agent
    n_rows = len(a)
    n_steps = traj.n_steps
    row0 = np.r_[0, np.cumsum(n_steps)[:-1]]
    frame, d, g, jit, drop_frame = _frame_clock(traj, day, start_frame, len(day_t0), noise,
                                                rng)
    visible = sensor.visible(traj.x, traj.y)
    row_end = (row0 + n_steps)[a]
    rng_true = np.hypot(traj.x - sensor.x_m, traj.y - sensor.y_m).astype(np.float64)
    on = noise.enabled
    if on:
        drop, loss, switch, flip_all, n_loss, n_occ = _hazards(
            traj, g, visible, row_end, rng_true, sensor, noise, rng)
    else:
        drop = loss = switch = flip_all = np.zeros(n_rows, bool)
    n_dropout_rows = int((drop & visible).sum())
    rows, track_id = _kept_rows(traj, visible, switch, drop, loss, drop_frame[g], single_take)
    del drop, loss
    t = day_t0[d[rows]] + frame[rows] * dt + jit[g[rows]]
    f64 = np.float64
    x, y = traj.x[rows].astype(f64), traj.y[rows].astype(f64)
    torso, head = traj.torso[rows].astype(f64), traj.head[rows].astype(f64)
    m = len(rows)
    report = {"rows_true": int(n_rows), "rows_visible": int(visible.sum()),
              "rows_kept": int(m), "tracks": int(track_id.max() + 1) if m else 0}
    if on and m:
        r_k = rng_true[rows] if noise.range_effects else np.full(m, noise.range_ref_m)
        n_jumps = _position_noise(x, y, r_k, dt, noise, rng)
        torso, head = _yaw_noise(torso, head, x, y, r_k, a[rows], len(n_steps), sensor,
                                 noise, rng)
        flip = flip_all[rows]
        torso = torso + np.where(flip, np.pi, 0.0)
        report.update(position_jumps=n_jumps, torso_flip_rows=int(flip.sum()),
                      id_switches=int(switch.sum()), long_losses=n_loss,
                      dropout_rows=n_dropout_rows, occluded_rows=n_occ)
    return Tracked(rows, track_id, t, x, y, wrap_angle(torso), wrap_angle(head), report)


def frame_time(day_t0, day, frame, dt):
    """Nominal (jitter-free) absolute time of a frame, s: the clock of other signals."""
    return day_t0[day] + frame * dt
