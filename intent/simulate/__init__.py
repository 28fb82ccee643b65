"""A behavioural simulator of the paper's three scenarios: the embedded default data set.

The paper's recordings were never published. This module simulates *people*, not labels:
each simulated person has an intention (use the machine, pass by, chat, fetch water, change
their mind, take a chocolate, touch the robot's head ...) that acts only through behaviour -
where they walk, how fast, when they slow down and curve toward a goal, where the torso and
head point, how long they stand - and a body tracker model turns the true poses into the track
table a real recording gives (field of view, 30 Hz with jitter, noise, jumps, flips, dropouts,
ID switches). The self-labels then come, as in the paper, from the scenario's own signal
applied to the tracked data: the 1 m / 5 s distance heuristic for the coffee machine, the
chocolate-taken / head-touch events for the robots.

>>> sim = simulate("waiter", seed=0)
>>> data = intent.dataset.label_simulation(sim)   # segment + label_by_events, 10 Hz
>>> data.sequences["label"].value_counts()   # 100 / 100

Public names: :func:`simulate`, :class:`Simulation`, :func:`write_kinect_json`, the world
dataclasses :class:`CoffeeWorld`, :class:`WaiterWorld`, :class:`InfoWorld` (every behaviour
parameter, documented, with defaults), :class:`TrackerNoise` and :class:`Sensor`.
Units: metres, seconds, radians (degrees only where a name says ``_deg``).
"""
from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..config import DEFAULT_MAX_GAP_S, DEFAULT_SOCIAL_RADIUS_M, SCENARIOS
from . import _engine
from ._kinect import write_kinect_json
from ._coffee_day import plan_coffee_day, regulars
from ._coffee_world import CoffeeWorld
from ._robots import InfoWorld, WaiterWorld, plan_info, plan_waiter
from ._tracker import Sensor, TrackerNoise, frame_time, track

DEFAULT_N = {"coffee": 3422, "waiter": 200, "info": 72}
#: the tracker of the robot scenarios (controlled recordings of one walk at a time): no long
#: losses or ID switches, so that each walk is one sequence, as in the paper's 200 / 72.
#: the tracker artefacts the robots' scenes do not have (one actor, participants walking alone)
ROBOT_OFF = ("loss_rate_hz", "id_switch_rate_hz", "close_switch_rate_hz")
ROBOT_NOISE = TrackerNoise(**dict.fromkeys(ROBOT_OFF, 0.0))
_MIN_SEQ_S = 0.5          # intent.segment's default min_duration_s
_DAY_S = 86400.0


@dataclass
class Simulation:
    """A simulated recording.

    Attributes
    ----------
    scenario : "coffee", "waiter" or "info".
    seed : the seed it was generated with.
    rate_hz : tracker frame rate, Hz.
    tracks : the track table (``track_id, t, x, y, torso_yaw, head_yaw`` in s, m, rad, robot
        frame) plus ``scenario``, ``day`` and, for "info", ``participant``: what a tracker
        would have recorded.
    events : ``track_id, t`` (s): interaction moments from the scenario's own signal (coffee:
        the true moments the machine was operated - the paper had no such signal, its labels
        come from the distance heuristic; waiter: the chocolate seen taken; info: head touched).
    truth : one row per track: ``track_id, person_id, party_id, party_kind, true_intent``
        (interact, pass, linger, other-target, change-mind), ``t_interaction`` (s, the person's
        true interaction moment, NaN when none), ``interaction_in_track`` (it happened while this
        track was alive), ``day``. For auditing the self-labels only: never an input of labels,
        features or training.
    world, noise : the behaviour parameters and tracker artefacts used.
    sensor : the sensor placement and field of view.
    report : counts (people, parties, rows, calibration of the number of sequences).
    """

    scenario: str
    seed: int
    rate_hz: float
    tracks: pd.DataFrame
    events: pd.DataFrame
    truth: pd.DataFrame
    world: object
    noise: TrackerNoise
    sensor: Sensor
    report: dict = field(default_factory=dict)

    @property
    def source(self) -> str:
        n = self.report.get("target_sequences")
        return f"SIMULATED {self.scenario} scenario, seed {self.seed}, n={n}"

    def agreement(self, data) -> dict:
        """Agreement of self-labels with the ground truth, per labelled sequence.

        A sequence is truly positive when its person truly interacted while it was recorded
        (``t_interaction`` within [t_start - 0.5 s, t_end + 5 s]: the distance heuristic fires
        5 s after arrival, later than the true button press). Returns counts and rates, and the
        self-label rate per true intent.
        """
        seq = data.sequences.merge(self.truth[["track_id", "true_intent", "t_interaction"]]
                                   .rename(columns={"t_interaction": "t_true"}),
                                   on="track_id", how="left")
        t_true = seq["t_true"].to_numpy(float)
        truly = (np.isfinite(t_true) & (t_true >= seq["t_start"] - 0.5)
                 & (t_true <= seq["t_end"] + 5.0)).astype(int)
        lab = seq["label"].to_numpy()
        out = {"sequences": int(len(seq)),
               "true_positive": int(((lab == 1) & (truly == 1)).sum()),
               "false_positive": int(((lab == 1) & (truly == 0)).sum()),
               "false_negative": int(((lab == 0) & (truly == 1)).sum()),
               "true_negative": int(((lab == 0) & (truly == 0)).sum())}
        out["agreement"] = (out["true_positive"] + out["true_negative"]) / max(1, len(seq))
        out["label_rate_by_true_intent"] = (seq.groupby("true_intent")["label"].mean()
                                            .round(4).to_dict())
        out["sequences_by_true_intent"] = seq["true_intent"].value_counts().to_dict()
        return out


# --------------------------------------------------------------------------- helpers
def _check(scenario, seed, n_sequences, rate_hz):
    if not isinstance(scenario, str) or scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose one of {list(SCENARIOS)}")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, numbers.Real) or not (
            np.isfinite(rate_hz) and 1.0 <= rate_hz <= 240.0):
        raise ValueError(f"rate_hz must be a frame rate in Hz between 1 and 240 (a Kinect "
                         f"runs at 30), got {rate_hz!r}")
    if n_sequences is None:
        return DEFAULT_N[scenario]
    if isinstance(n_sequences, bool) or not isinstance(n_sequences, numbers.Integral):
        raise ValueError(f"n_sequences must be a positive integer, got {n_sequences!r}")
    n = int(n_sequences)
    if n <= 0:
        raise ValueError(f"n_sequences must be positive, got {n}")
    if scenario == "waiter" and (n < 2 or n % 2):
        raise ValueError(f"waiter: n_sequences must be even (half interacting), got {n}")
    if scenario == "info" and n % 6:
        raise ValueError(f"info: n_sequences must be a multiple of 6 (each participant walks "
                         f"3 times to the robot and 3 times past it), got {n}")
    if scenario == "coffee" and n < 10:
        raise ValueError(f"coffee: n_sequences must be at least 10 (10 days), got {n}")
    return n


def _steps(rate_hz):
    sub = int(np.ceil(20.0 / rate_hz)) if rate_hz < 20 else 1
    return 1.0 / (rate_hz * sub), sub


def _run(people, rate_hz, rng, x_min_m):
    dt, sub = _steps(rate_hz)
    return _engine.run(people, dt, rng, record_every=sub, x_min_m=x_min_m)


def _sequence_counts(tr, agent_of_row, n_agents):
    """Sequences :func:`intent.segment` will cut, per agent (same rules, defaults)."""
    inside = np.hypot(tr.x, tr.y) <= DEFAULT_SOCIAL_RADIUS_M
    idx = np.flatnonzero(inside)
    counts = np.zeros(n_agents, np.int64)
    if not len(idx):
        return counts
    tk, t = tr.track[idx], tr.t[idx]
    new = np.r_[True, (tk[1:] != tk[:-1]) | (np.diff(t) > DEFAULT_MAX_GAP_S)]
    starts = np.flatnonzero(new)
    ends = np.r_[starts[1:], len(idx)] - 1
    ok = (t[ends] - t[starts]) >= _MIN_SEQ_S
    np.add.at(counts, agent_of_row[idx[starts[ok]]], 1)
    return counts


def _event_table(tr, agent_of_row, ev_agent, ev_step, start_frame, day, day_t0, dt):
    """Interaction events -> (track_id, t) using the person's latest track before the event."""
    t_ev = frame_time(day_t0, day[ev_agent], start_frame[ev_agent] + ev_step, dt)
    rows_agent = agent_of_row
    out_track = np.full(len(ev_agent), -1, np.int64)
    if len(tr.rows):
        order = np.lexsort((tr.t, rows_agent))
        a_sorted, t_sorted = rows_agent[order], tr.t[order]
        for i, (a, te) in enumerate(zip(ev_agent, t_ev)):
            lo, hi = np.searchsorted(a_sorted, [a, a + 1])
            if lo == hi:
                continue
            j = lo + np.searchsorted(t_sorted[lo:hi], te, side="right") - 1
            if j < lo:
                j = lo
            if abs(t_sorted[j] - te) <= 2.0:
                out_track[i] = tr.track[order[j]]
    ok = out_track >= 0
    return (pd.DataFrame({"track_id": out_track[ok], "t": t_ev[ok]}),
            t_ev, int((~ok).sum()))


def _assemble(scenario, seed, rate_hz, people, kinds, party_id, party_kind, day, extra,
              world, noise, sensor, day_t0, rng_track, rng_motion, traj=None, report=None,
              keep_agents=None, tr=None, single_take=False):
    """Run engine and tracker (unless given), then build the Simulation tables."""
    dt_rec = 1.0 / rate_hz
    if traj is None:
        traj = _run(people, rate_hz, rng_motion, world.wall_x)
    start_frame = np.array([int(round(p.start_s * rate_hz)) for p in people], np.int64)
    if tr is None:
        tr = track(traj, day=day, start_frame=start_frame, day_t0=day_t0, sensor=sensor,
                   noise=noise, rng=rng_track, single_take=single_take)
    agent_of_row = traj.agent[tr.rows]
    report = dict(report or {})
    if keep_agents is not None:
        sel = keep_agents[agent_of_row]
        tr = dataclasses.replace(tr, rows=tr.rows[sel], track=tr.track[sel], t=tr.t[sel],
                                 x=tr.x[sel], y=tr.y[sel], torso=tr.torso[sel],
                                 head=tr.head[sel])
        agent_of_row = agent_of_row[sel]
    # renumber 0..T-1 in order of appearance (tracks are contiguous runs of rows)
    tid = np.cumsum(np.r_[0, np.diff(tr.track) != 0]).astype(np.int64)
    tr = dataclasses.replace(tr, track=tid)
    # events from the plans: the leg with an event delay, reached at arrive_step
    ev_agent, ev_step = [], []
    for i, p in enumerate(people):
        if keep_agents is not None and not keep_agents[i]:
            continue
        for j, leg in enumerate(p.legs):
            if np.isfinite(leg.event_delay) and traj.arrive_step[i, j] >= 0:
                ev_agent.append(i)
                ev_step.append(traj.arrive_step[i, j] + int(round(leg.event_delay / dt_rec)))
    ev_agent = np.asarray(ev_agent, np.int64)
    ev_step = np.asarray(ev_step, np.int64)
    events, t_ev, unmatched = _event_table(tr, agent_of_row, ev_agent, ev_step, start_frame,
                                           day, day_t0, dt_rec)
    t_int_agent = np.full(len(people), np.nan)
    t_int_agent[ev_agent] = t_ev
    # tracks table
    cols = {"track_id": tid.astype(np.int64), "t": tr.t, "x": tr.x, "y": tr.y,
            "torso_yaw": tr.torso, "head_yaw": tr.head}
    df = pd.DataFrame(cols)
    del cols
    df["scenario"] = pd.Categorical.from_codes(np.zeros(len(df), np.int8), [scenario])
    df["day"] = day[agent_of_row].astype(np.int64)
    for name, per_agent in extra.items():
        df[name] = np.asarray(per_agent)[agent_of_row]
    # rows are already sorted by (track_id, t): tracks are contiguous, time increasing
    # truth per track
    ta = pd.DataFrame({"track_id": tid, "agent": agent_of_row, "t": tr.t})
    g = ta.groupby("track_id").agg(person_id=("agent", "first"), t_start=("t", "min"),
                                   t_end=("t", "max")).reset_index()
    pa = g["person_id"].to_numpy()
    g["party_id"] = np.asarray(party_id)[pa]
    g["party_kind"] = np.asarray(party_kind, dtype=object)[pa]
    g["true_intent"] = np.asarray(kinds, dtype=object)[pa]
    g["t_interaction"] = t_int_agent[pa]
    g["interaction_in_track"] = ((g["t_interaction"] >= g["t_start"])
                                 & (g["t_interaction"] <= g["t_end"] + 1.0))
    g["day"] = day[pa].astype(np.int64)
    truth = g[["track_id", "person_id", "party_id", "party_kind", "true_intent",
               "t_interaction", "interaction_in_track", "t_start", "t_end", "day"]]
    report.update(tr.report)
    report.update(people=int(len(people) if keep_agents is None else keep_agents.sum()),
                  events=int(len(events)), events_untracked=unmatched,
                  rows=int(len(df)), tracks_out=int(df["track_id"].nunique()))
    df.attrs["source"] = f"SIMULATED {scenario} scenario, seed {seed}"
    return Simulation(scenario, int(seed), float(rate_hz), df, events, truth, world, noise,
                      sensor, report), tr, agent_of_row


# --------------------------------------------------------------------------- scenarios
def _coffee(n, seed, rate_hz, world: CoffeeWorld, noise):
    D = world.n_days
    if D < 1 or n < D:
        raise ValueError(f"coffee: need n_sequences >= n_days ({D}), got {n}")
    target = np.full(D, n // D) + (np.arange(D) < n % D)
    # over-generate parties; keep, per day, the prefix whose sequences meet the target
    for factor in (1.15, 1.6, 2.5):
        try:
            return _coffee_try(n, target, factor, seed, rate_hz, world, noise)
        except _ShortDay:
            continue
    raise RuntimeError("coffee: could not reach the requested number of sequences")


class _ShortDay(Exception):
    pass


def _coffee_try(n, target, factor, seed, rate_hz, world, noise):
    ss = np.random.SeedSequence(seed)
    rng_plan, rng_motion, rng_track = (np.random.default_rng(s) for s in ss.spawn(3))
    D = world.n_days
    n_par = np.ceil(target / 1.45 * factor + 6).astype(int)
    people, kinds, party_id, party_kind, day, pmix = [], [], [], [], [], []
    party_counter = 0
    sessions = []
    pool = regulars(world, rng_plan)
    for d in range(D):
        parties, session, mix = plan_coffee_day(world, rng_plan, int(n_par[d]), d, pool)
        sessions.append(session)
        pmix.append(mix)
        for kind, members in parties:
            for p, intent, _ in members:
                people.append(p)
                kinds.append(intent)
                party_id.append(party_counter)
                party_kind.append(kind)
                day.append(d)
            party_counter += 1
    day = np.asarray(day, np.int64)
    party_id = np.asarray(party_id, np.int64)
    day_t0 = np.arange(D) * _DAY_S + world.day_start_s
    traj = _run(people, rate_hz, rng_motion, world.wall_x)
    # count the sequences each party will produce
    start_frame = np.array([int(round(p.start_s * rate_hz)) for p in people], np.int64)
    tr = track(traj, day=day, start_frame=start_frame, day_t0=day_t0, sensor=world.sensor,
               noise=noise, rng=rng_track)
    per_agent = _sequence_counts(tr, traj.agent[tr.rows], len(people))
    per_party = np.bincount(party_id, weights=per_agent, minlength=party_counter)
    party_day = np.zeros(party_counter, np.int64)
    party_day[party_id] = day
    keep_party = np.zeros(party_counter, bool)
    got = np.zeros(D, np.int64)
    for d in range(D):
        ids = np.flatnonzero(party_day == d)
        cum = np.cumsum(per_party[ids])
        # the day's target plus what earlier days missed (a party comes whole)
        goal = int(target[: d + 1].sum() - got[:d].sum())
        k = int(np.searchsorted(cum, goal, side="left"))
        if k >= len(ids):
            raise _ShortDay(d)
        # the closest prefix to the goal
        if k > 0 and abs(cum[k - 1] - goal) < abs(cum[k] - goal):
            k -= 1
        keep_party[ids[: k + 1]] = True
        got[d] = int(cum[k])
    keep_agents = keep_party[party_id]
    report = {"target_sequences": int(n), "expected_sequences": int(got.sum()),
              "expected_sequences_per_day": got.tolist(),
              "parties": int(keep_party.sum()), "parties_generated": int(party_counter),
              "overgeneration_factor": factor,
              "day_mix": pmix, "session_s_per_day": [round(s, 1) for s in sessions]}
    sim, tr2, aor = _assemble("coffee", seed, rate_hz, people, kinds, party_id,
                              party_kind, day, {}, world, noise, world.sensor, day_t0,
                              rng_track, rng_motion, traj=traj, report=report,
                              keep_agents=keep_agents, tr=tr)
    # session spans (recorded hours) of the kept parties
    last = sim.tracks.groupby("day")["t"].agg(["min", "max"])
    sim.report["recorded_hours"] = float(((last["max"] - last["min"]).sum()) / 3600.0)
    return sim


def _check_one_per_walk(sim, tr, agent_of_row, n):
    """Controlled scenarios: every walk must give exactly one sequence (paper: 200 / 72)."""
    counts = _sequence_counts(tr, agent_of_row, n)
    sim.report["walks_not_one_sequence"] = int((counts != 1).sum())
    sim.report["expected_sequences"] = int(counts.sum())
    if (counts != 1).any():
        bad = np.flatnonzero(counts != 1)[:5].tolist()
        raise RuntimeError(f"{sim.scenario}: walks {bad} give {counts[bad].tolist()} sequences "
                           "instead of 1; the world's geometry keeps walkers out of view")


def _waiter(n, seed, rate_hz, world: WaiterWorld, noise):
    ss = np.random.SeedSequence(seed + 1_000_003)
    rng_plan, rng_motion, rng_track = (np.random.default_rng(s) for s in ss.spawn(3))
    walks = plan_waiter(world, rng_plan, n)
    people = [w[1] for w in walks]
    day = np.array([w[0] for w in walks], np.int64)
    kinds = [w[2] for w in walks]
    day_t0 = np.arange(world.n_days) * _DAY_S + world.day_start_s
    sim, tr, aor = _assemble("waiter", seed, rate_hz, people, kinds, np.arange(n), ["walk"] * n,
                          day, {}, world, noise, world.sensor, day_t0, rng_track,
                          rng_motion, report={"target_sequences": int(n)}, single_take=True)
    _check_one_per_walk(sim, tr, aor, n)
    return sim


def _info(n, seed, rate_hz, world: InfoWorld, noise):
    ss = np.random.SeedSequence(seed + 2_000_003)
    rng_plan, rng_motion, rng_track = (np.random.default_rng(s) for s in ss.spawn(3))
    n_part = n // (2 * world.interact_per_participant)
    walks = plan_info(world, rng_plan, n_part)
    people = [w[1] for w in walks]
    participant = np.array([w[0] for w in walks], np.int64)
    kinds = [w[2] for w in walks]
    day = np.zeros(len(people), np.int64)
    day_t0 = np.array([world.day_start_s])
    sim, tr, aor = _assemble("info", seed, rate_hz, people, kinds, np.arange(len(people)),
                          ["walk"] * len(people), day, {"participant": participant}, world,
                          noise, world.sensor, day_t0, rng_track, rng_motion,
                          report={"target_sequences": int(n), "participants": int(n_part)},
                          single_take=True)
    _check_one_per_walk(sim, tr, aor, n)
    return sim


_WORLDS = {"coffee": CoffeeWorld, "waiter": WaiterWorld, "info": InfoWorld}


def scenario_noise(scenario: str, tracker: TrackerNoise | None = None) -> TrackerNoise:
    """The tracker of ``scenario`` in a world whose tracker is ``tracker`` (default
    ``TrackerNoise()``): the coffee room uses it as it is; the robots (one actor, participants
    walking alone: sec. 4.2) keep the artefacts :data:`ROBOT_OFF` switched off (long losses,
    ID switches, close switches) and take every other field (range noise, torso flips...)."""
    tracker = TrackerNoise() if tracker is None else tracker
    if not isinstance(tracker, TrackerNoise):
        raise ValueError(f"tracker must be an intent.simulate.TrackerNoise, got {type(tracker)}")
    if scenario == "coffee":
        return tracker
    return dataclasses.replace(tracker, **dict.fromkeys(ROBOT_OFF, 0.0))


def simulate(scenario: str = "coffee", *, seed: int = 0, n_sequences: int | None = None,
             rate_hz: float = 30.0, world=None, noise: TrackerNoise | None = None) -> Simulation:
    """Simulate one of the paper's scenarios as a tracker would have recorded it.

    Parameters
    ----------
    scenario : "coffee" (default 3422 sequences over 10 days, ~12 h), "waiter" (200 walks of
        one actor over 3 days, half taking a chocolate) or "info" (72 walks: 12 participants x
        (3 touching the robot's head + 3 walking past)).
    seed : non-negative integer; the same seed gives identical tables.
    n_sequences : number of sequences the documented pipeline (:meth:`Simulation.label`)
        should yield; coffee: the number of people is calibrated to it (the difference is in
        ``report``), waiter: even, info: a multiple of 6.
    rate_hz : tracker frame rate, Hz (Azure Kinect: 30).
    world : a :class:`CoffeeWorld` / :class:`WaiterWorld` / :class:`InfoWorld` with the
        behaviour parameters (default: the documented defaults).
    noise : :class:`TrackerNoise` (default: all artefacts on; for waiter and info without long
        losses and ID switches, see :data:`ROBOT_NOISE`). ``TrackerNoise.off()`` for perfect
        tracking.

    Raises
    ------
    ValueError : unknown scenario, or impossible parameters (n_sequences <= 0, rate_hz <= 0,
        a world of the wrong scenario, ...).
    """
    n = _check(scenario, seed, n_sequences, rate_hz)
    wcls = _WORLDS[scenario]
    if world is None:
        world = wcls()
    elif not isinstance(world, wcls):
        raise ValueError(f"scenario {scenario!r} needs world={wcls.__name__}(...), "
                         f"got {type(world).__name__}")
    if noise is None:
        noise = scenario_noise(scenario)
    elif not isinstance(noise, TrackerNoise):
        raise ValueError(f"noise must be an intent.simulate.TrackerNoise, got {type(noise)}")
    fn = {"coffee": _coffee, "waiter": _waiter, "info": _info}[scenario]
    return fn(n, int(seed), float(rate_hz), world, noise)


__all__ = ["simulate", "Simulation", "write_kinect_json", "CoffeeWorld", "WaiterWorld",
           "InfoWorld", "TrackerNoise", "Sensor", "SCENARIOS", "DEFAULT_N", "ROBOT_NOISE", "scenario_noise"]
