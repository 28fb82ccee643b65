"""Vectorised pedestrian motion engine: plans of people -> true planar poses over time.

Every simulated person follows a *plan*: a list of legs, each a waypoint with a walking speed,
an arrival behaviour (pass through, or slow down and stop), a stance (how long to stand, which
way to face, optionally until an absolute release time, e.g. the machine becoming free) and an
attention policy for the head. Intent acts only through the plan, i.e. through behaviour.

Dynamics, integrated for all people at once with numpy (one step = ``dt`` seconds):

* velocity relaxes toward the desired velocity (toward the waypoint at the leg's speed, slowed
  near a stop as ``sqrt(2 * decel * distance)``) with time constant ``tau_v``; the acceleration
  is clipped to ``a_max`` (m/s^2). Turns therefore curve smoothly toward the goal;
* standing people keep a small postural sway (Ornstein-Uhlenbeck offset, ~3 cm);
* the torso yaw follows the walking direction (or, standing, the leg's facing direction) with
  a first-order lag ``tau_torso`` and a turn-rate limit;
* the head yaw follows its own target with a faster lag ``tau_head``: a target of attention
  chosen at random every fixation (mean ``t_fix``) among *ahead* (where the person is going:
  the current, or next, waypoint - so the head leads turns), *target* (the machine / robot at
  the origin), *poi* (the leg's point of interest: a colleague, the tap, a chat partner) and
  *away* (a random glance); the head-on-torso angle is limited to +-75 degrees;
* the pelvis sways laterally at the stride frequency while walking (~1.5 cm).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..schema import wrap_angle

NECK_LIMIT_RAD = np.deg2rad(75.0)
N_GAZE = 4          # ahead, target (origin), poi, away
G_AHEAD, G_TARGET, G_POI, G_AWAY = range(N_GAZE)


@dataclass
class Leg:
    """One leg of a plan (all in the robot frame; metres, seconds, radians, m/s)."""

    x: float
    y: float
    speed: float                        # desired walking speed on this leg, m/s
    stop: bool = False                  # slow down and stand at the waypoint
    dwell: float = 0.0                  # minimum standing time, s (stop legs)
    release: float = -np.inf            # stand at least until this local time, s
    face: float = np.nan                # facing direction while standing, rad (nan: keep)
    r_pass: float = 0.6                 # a pass-through waypoint counts as reached within, m
    gaze: tuple = (0.8, 0.1, 0.0, 0.1)  # weights of ahead, target, poi, away
    poi: tuple = (np.nan, np.nan)       # point of interest of the leg, m
    event_delay: float = np.nan         # an interaction event this long after arrival, s


@dataclass
class Person:
    """Personal constants of one simulated person (units in the field comments)."""

    x0: float
    y0: float
    yaw0: float                 # initial walking direction, rad
    v0: float                   # initial speed, m/s
    start_s: float              # start time within the day's session, s
    legs: list = field(default_factory=list)
    tau_v: float = 0.6          # velocity relaxation time, s
    a_max: float = 1.4          # acceleration limit, m/s^2
    decel: float = 0.6          # comfortable deceleration when stopping, m/s^2
    tau_torso: float = 0.35     # torso yaw lag, s
    tau_head: float = 0.15      # head yaw lag, s
    t_fix: float = 0.9          # mean duration of a head fixation, s
    sway_m: float = 0.03        # postural sway while standing, m
    gait_m: float = 0.015       # lateral pelvis sway while walking, m


@dataclass
class Trajectories:
    """Engine output: one row per person per step, sorted by (agent, step)."""

    agent: np.ndarray           # int32, index into the person list
    step: np.ndarray            # int32, local (recorded) step since the person's start
    x: np.ndarray               # float32 true torso position, m
    y: np.ndarray
    torso: np.ndarray           # float32 true yaws, rad
    head: np.ndarray
    arrive_step: np.ndarray     # (n_agents, max_legs) step at which each leg was reached, -1
    n_steps: np.ndarray         # (n_agents,) steps simulated per person
    dt: float


def _plan_arrays(people: list[Person]) -> dict:
    """The legs of every person as (n, L) arrays (L = the most legs of anyone)."""
    n = len(people)
    L = max(len(p.legs) for p in people)
    f = np.float64
    wp = np.zeros((n, L, 2), f)
    speed = np.zeros((n, L), f)
    stop = np.zeros((n, L), bool)
    dwell = np.zeros((n, L), f)
    release = np.full((n, L), -np.inf, f)
    face = np.full((n, L), np.nan, f)
    r_pass = np.full((n, L), 0.6, f)
    gaze = np.zeros((n, L, N_GAZE), f)
    poi = np.full((n, L, 2), np.nan, f)
    n_legs = np.zeros(n, np.int64)
    for i, p in enumerate(people):
        n_legs[i] = len(p.legs)
        for j, g in enumerate(p.legs):
            wp[i, j] = g.x, g.y
            speed[i, j] = g.speed
            stop[i, j] = g.stop
            dwell[i, j] = g.dwell
            release[i, j] = g.release
            face[i, j] = g.face
            r_pass[i, j] = g.r_pass
            w = np.asarray(g.gaze, f)
            gaze[i, j] = w / w.sum()
            poi[i, j] = g.poi
    return dict(wp=wp, speed=speed, stop=stop, dwell=dwell, release=release, face=face,
                r_pass=r_pass, gcum=np.cumsum(gaze, axis=2), poi=poi, n_legs=n_legs)


def _initial_state(people: list[Person], rng: np.random.Generator) -> dict:
    """Compactable per-agent state: every array indexed by the active agent."""
    n = len(people)
    f = np.float64
    attr = lambda name: np.array([getattr(p, name) for p in people], f)  # noqa: E731
    pos = np.column_stack([attr("x0"), attr("y0")])
    yaw0 = attr("yaw0")
    vel = attr("v0")[:, None] * np.column_stack([np.cos(yaw0), np.sin(yaw0)])
    return dict(aid=np.arange(n), **_plan_arrays(people), pos=pos, vel=vel,
                tau_v=attr("tau_v"), a_max=attr("a_max"), decel=attr("decel"),
                tau_t=attr("tau_torso"), tau_h=attr("tau_head"), t_fix=attr("t_fix"),
                sway_m=attr("sway_m"), gait_m=attr("gait_m"), torso=yaw0.copy(),
                head=yaw0.copy(), gait_phase=rng.uniform(0, 2 * np.pi, n),
                sway=np.zeros((n, 2), f), leg=np.zeros(n, np.int64),
                standing=np.zeros(n, bool), stand_k=np.zeros(n, np.int64),
                gaze_cat=np.zeros(n, np.int64), gaze_until=np.zeros(n, np.int64),
                gaze_off=np.zeros(n, f), alive=np.ones(n, bool))


def _move(s: dict, ar, li, dt: float, rng, x_min_m: float):
    """One step of the translation: velocity towards the current leg's waypoint (braking at a
    stop, postural sway when standing), acceleration-limited, and the wall. Returns the
    waypoint, its distance (m), the stop flags and the speed (m/s) and heading (rad)."""
    m = len(s["aid"])
    p, v = s["pos"], s["vel"]
    w = s["wp"][ar, li]
    dvec = w - p
    dist = np.hypot(dvec[:, 0], dvec[:, 1])
    u = dvec / np.maximum(dist, 1e-9)[:, None]
    stp = s["stop"][ar, li]
    standing = s["standing"]
    s_des = s["speed"][ar, li]
    s_des = np.where(stp, np.minimum(s_des, np.sqrt(2 * s["decel"] * np.maximum(
        dist - 0.03 - 0.5 * s["tau_v"] * np.hypot(v[:, 0], v[:, 1]), 0))),
                     s_des)
    v_des = u * s_des[:, None]
    if standing.any():
        # postural sway: an OU offset around the standing spot
        sw = s["sway"]
        sw += (-sw * dt / 3.0 + s["sway_m"][:, None] * np.sqrt(2 * dt / 3.0)
               * rng.standard_normal((m, 2)))
        pull = (w + sw - p) * 1.0
        v_des = np.where(standing[:, None], np.clip(pull, -0.3, 0.3), v_des)
    dv = (v_des - v) * (dt / s["tau_v"])[:, None]
    dvn = np.hypot(dv[:, 0], dv[:, 1])
    lim = s["a_max"] * dt
    dv *= np.minimum(1.0, lim / np.maximum(dvn, 1e-12))[:, None]
    v += dv
    p += v * dt
    if np.isfinite(x_min_m):
        wall = p[:, 0] < x_min_m
        if wall.any():
            p[wall, 0] = x_min_m
            v[wall, 0] = np.maximum(v[wall, 0], 0.0)
    spd = np.hypot(v[:, 0], v[:, 1])
    heading = np.arctan2(v[:, 1], v[:, 0])
    return w, dist, stp, spd, heading


def _turn(s: dict, ar, li, k: int, dt: float, rng, w, dist, stp, spd, heading):
    """One step of the torso (walking direction when walking, facing direction when standing)
    and of the head (a new fixation target when the current one expires), turn-rate limited."""
    w_max_t, w_max_h = 3.0, 6.0                 # turn-rate limits, rad/s
    p = s["pos"]
    fc = s["face"][ar, li]
    walking = (spd > 0.3) & ~s["standing"]
    tgt_t = np.where(walking, heading, np.where(np.isnan(fc), s["torso"], fc))
    err = wrap_angle(tgt_t - s["torso"])
    s["torso"] = wrap_angle(s["torso"] + np.clip(err * dt / s["tau_t"], -w_max_t * dt,
                                                 w_max_t * dt))
    sw_idx = np.flatnonzero(k >= s["gaze_until"])
    if len(sw_idx):
        r = rng.random(len(sw_idx))
        cats = (r[:, None] > s["gcum"][sw_idx, li[sw_idx]]).sum(axis=1)
        s["gaze_cat"][sw_idx] = np.minimum(cats, N_GAZE - 1)
        dur = rng.exponential(s["t_fix"][sw_idx]) + 0.15
        s["gaze_until"][sw_idx] = k + np.ceil(dur / dt).astype(np.int64)
        s["gaze_off"][sw_idx] = rng.choice([-1.0, 1.0], len(sw_idx)) * rng.uniform(
            0.4, 1.2, len(sw_idx))
    nxt = np.minimum(li + 1, s["n_legs"] - 1)
    w_look = np.where(((dist < 1.5) & ~stp)[:, None], s["wp"][ar, nxt], w)
    ahead = np.where(walking, np.arctan2(w_look[:, 1] - p[:, 1], w_look[:, 0] - p[:, 0]),
                     s["torso"])
    at_target = np.arctan2(-p[:, 1], -p[:, 0])
    pp = s["poi"][ar, li]
    at_poi = np.arctan2(pp[:, 1] - p[:, 1], pp[:, 0] - p[:, 0])
    at_poi = np.where(np.isnan(at_poi), ahead, at_poi)
    gc = s["gaze_cat"]
    tgt_h = np.select([gc == G_AHEAD, gc == G_TARGET, gc == G_POI],
                      [ahead, at_target, at_poi], s["torso"] + s["gaze_off"])
    rel = np.clip(wrap_angle(tgt_h - s["torso"]), -NECK_LIMIT_RAD, NECK_LIMIT_RAD)
    err = wrap_angle(s["torso"] + rel - s["head"])
    s["head"] = wrap_angle(s["head"] + np.clip(err * dt / s["tau_h"], -w_max_h * dt,
                                               w_max_h * dt))


def _record(out: dict, s: dict, k: int, dt: float, record_every: int, spd, heading) -> None:
    """Append the living agents' positions (with the gait's lateral sway, m) and yaws (rad),
    as float32, to ``out``."""
    p = s["pos"]
    al = s["alive"]
    g = s["gait_m"] * np.minimum(spd, 1.4) / 1.4 * np.sin(
        s["gait_phase"] + 2 * np.pi * 0.95 * k * dt)
    f32 = np.float32
    out["agent"].append(s["aid"][al].astype(np.int32))
    out["step"].append(np.full(int(al.sum()), k // record_every, np.int32))
    out["x"].append((p[:, 0] - np.sin(heading) * g)[al].astype(f32))
    out["y"].append((p[:, 1] + np.cos(heading) * g)[al].astype(f32))
    out["torso"].append(s["torso"][al].astype(f32))
    out["head"].append(s["head"][al].astype(f32))


def _advance_legs(s: dict, ar, li, k: int, dt: float, record_every: int, dist, stp, spd,
                  arrive_step, n_steps) -> dict:
    """Leg transitions (arrival at a stop, passing a waypoint, leaving after the dwell), the
    finished agents, and the compaction of the state; returns the (possibly new) state."""
    m = len(s["aid"])
    standing = s["standing"]
    arrive = ~standing & stp & ((dist < 0.08) | ((dist < 0.3) & (spd < 0.15)))
    passed = ~standing & ~stp & (dist < s["r_pass"][ar, li])
    if arrive.any():
        standing[arrive] = True
        s["stand_k"][arrive] = k
        s["sway"][arrive] = 0.0
    tl = k * dt
    leave = standing & ((k - s["stand_k"]) * dt >= s["dwell"][ar, li]) & (
        tl >= s["release"][ar, li])
    reached = (arrive | passed) & s["alive"]
    if reached.any():
        arrive_step[s["aid"][reached], li[reached]] = k // record_every
    adv = passed | leave
    if adv.any():
        s["leg"][adv] += 1
        standing[leave] = False
    done = s["alive"] & (s["leg"] >= s["n_legs"])
    if done.any():
        n_steps[s["aid"][done]] = k // record_every + 1
        s["alive"][done] = False
        n_dead = m - int(s["alive"].sum())
        if n_dead >= max(16, m // 10) or n_dead == m:
            keep = s["alive"]
            return {key: val[keep] for key, val in s.items()}
    return s


def run(people: list[Person], dt: float, rng: np.random.Generator, *,
        record_every: int = 1, max_duration_s: float = 3600.0,
        x_min_m: float = -np.inf) -> Trajectories:
    """Integrate all ``people`` (see the module docstring) with time step ``dt`` (s).

    Rows are recorded every ``record_every`` steps; ``step`` counts recorded rows.
    ``x_min_m`` is a wall (the machine's counter, the robot's table): nobody gets closer to
    the robot along x than this (m).
    """
    n = len(people)
    L = max(len(p.legs) for p in people)
    state = _initial_state(people, rng)
    arrive_step = np.full((n, L), -1, np.int64)
    n_steps = np.zeros(n, np.int64)
    out = {k: [] for k in ("agent", "step", "x", "y", "torso", "head")}
    max_steps = int(np.ceil(max_duration_s / dt))
    k = 0
    while len(state["aid"]) and k < max_steps:
        s = state
        ar = np.arange(len(s["aid"]))
        li = np.minimum(s["leg"], s["n_legs"] - 1)
        w, dist, stp, spd, heading = _move(s, ar, li, dt, rng, x_min_m)
        _turn(s, ar, li, k, dt, rng, w, dist, stp, spd, heading)
        if k % record_every == 0:
            _record(out, s, k, dt, record_every, spd, heading)
        state = _advance_legs(s, ar, li, k, dt, record_every, dist, stp, spd, arrive_step,
                              n_steps)
        k += 1
    if len(state["aid"]):
        left = state["aid"][state["alive"]]
        n_steps[left] = k // record_every
    agent = np.concatenate(out.pop("agent"))
    step = np.concatenate(out.pop("step"))
    order = np.lexsort((step, agent))
    cat = {"agent": agent[order], "step": step[order]}
    del agent, step
    for key in list(out):
        cat[key] = np.concatenate(out.pop(key))[order]
    return Trajectories(cat["agent"], cat["step"], cat["x"], cat["y"], cat["torso"],
                        cat["head"], arrive_step, n_steps, dt * record_every)
