"""The simulator's uncertain assumptions, each a range with a source.

Every verdict on simulated data is a statement about the world the simulator draws. Some of its
parameters were set with a claim in view (the coffee non-users stand beyond 1.1 m, so that the
self-labels are 85 % precise, and the robots get difficult passers, so that the closest
approach alone does not separate the classes). Here each parameter a claim can depend on is
an :class:`Assumption`: its default (the value the simulator uses), a plausible range, where
the range comes from and which claims it was set with in view. :func:`worlds_with` builds the
scenario worlds and the tracker for any choice of values inside the ranges, so the study can
run over a family of worlds instead of one tuning.

Source kinds
    ``paper``       a quotation of the paper with the number the range is built on;
    ``recordings``  a statistic of the real pedestrian recordings in ``../shared/data``,
                    computed in the report that shows the table (``recording_stat``);
    ``sensor``      a number of a published sensor evaluation or datasheet, re-read for
                    this table (none is on disk here: the tracker's ranges are judgement,
                    :data:`SENSOR_UNCHECKED` says why);
    ``judgement``   our reading of the scene where nothing above gives a number, with the
                    reason (a quotation of the paper that gives no number is judgement).

Units are in :attr:`Assumption.unit` (metres, seconds, m/s, per second, fractions).

Scenarios
    :attr:`Assumption.scenarios` names the scenarios whose simulated data an assumption reaches
    (:data:`SCENARIO_NAMES`): a coffee, waiter or info parameter only its own scenario's; the
    tracker's range noise and torso flips every scenario's; its ID switches (and close-range
    switches) the coffee room's only, since the robots keep them switched off
    (``intent.simulate.ROBOT_OFF``). :func:`read_by` lists the assumptions a set of scenarios
    reads.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
import pandas as pd

from ._coffee_world import CoffeeWorld
from ._robots import InfoWorld, WaiterWorld
from ._tracker import TrackerNoise

#: the paper's only sentence on the people near the coffee machine (sec. 5)
PAPER_MINGLE = ("\"people in the vicinity of the device often mingle around it for a long "
                "time, chatting with others or being busy with other tasks, even if they do not "
                "end up interacting with the machine\" (sec. 5)")
PAPER_DISTRACTORS = ("\"other users hanging around chatting; users approaching the general area "
                     "to reach a nearby tap or fridge; users queuing up\" (sec. 3.1)")
PAPER_HEURISTIC = ("\"a person stays very close (i.e. within a distance of 1 m) to the coffee "
                   "machine for an uninterrupted period of 5 seconds\" (sec. 3.1)")
PAPER_INFO = ("\"participants are instructed to walk to the robot when they see it and touch "
              "its head\"; the others \"pretend that they do not wish to or do not have time to "
              "interact\" (sec. 3.3)")
PAPER_WAITER = ("\"a single user performing the same number of interacting and non-interacting "
                "actions\" (sec. 3.2); nothing on how close the non-interacting walks come")
#: the sensor evaluations the tracker's ranges were read from; their numbers could not be
#: re-read for this table (no copy of the papers or of a datasheet is in ../shared), so the
#: ranges built on them are judgement, said with this reason
SENSOR_UNCHECKED = ("judgement, not a sensor figure: the evaluation could not be re-read here "
                    "(no copy of it or of a datasheet in ../shared), so no number of it is "
                    "quoted")
KINECT_DEPTH = ("our reading of Toelgyessy et al. 2021, Sensors 21(2):413 (Azure Kinect depth "
                "error grows with distance); " + SENSOR_UNCHECKED)
KINECT_BODY = ("our reading of Albert et al. 2020, Sensors 20(18):5104 and Romeo et al. 2021, "
               "Sensors 21(3):984 (joint scatter grows with range; more lost and left/right-"
               "swapped skeletons far away); " + SENSOR_UNCHECKED)
#: the real recordings' statistics a range is built from (intent.study.worlds.
#: recording_statistics computes them; tests/study/test_worlds.py checks the ranges against
#: them where ../shared/data is present)
RECORDED_SPEEDS = ("the per-set medians of the real recordings' walking speeds (UCY zara01 "
                   "1.21, zara02 1.21, ETH hotel 1.48 m/s), rounded outward to 0.05 m/s, with "
                   "the paper's 1.35 m/s (Bohannon & Williams Andrews 2011) inside")
RECORDED_STOPS = ("the real recordings' pedestrian stops (184 runs under 0.2 m/s of at least "
                  "0.8 s, pooled over UCY zara01, zara02 and ETH hotel): median 4.0 s, upper "
                  "quartile 8.1 s; the longest stop of one who turns away lies between them "
                  "(rounded outward to 0.5 s)")
SOURCE_KINDS = ("paper", "recordings", "sensor", "judgement")
#: the simulated scenarios (:func:`intent.simulate.simulate`)
SCENARIO_NAMES = ("coffee", "waiter", "info")
#: the worlds an assumption can belong to, and their classes
WORLDS = {"coffee": CoffeeWorld, "waiter": WaiterWorld, "info": InfoWorld,
          "tracker": TrackerNoise}


@dataclass(frozen=True)
class Assumption:
    """One uncertain simulator parameter.

    ``world`` / ``field``: the dataclass field it sets (``part`` 0 or 1: the lower or upper end
    of a ``(min, max)`` field; None: a scalar). ``default``: the simulator's value; ``low``,
    ``high``: the plausible range (``unit``). ``source_kind`` (:data:`SOURCE_KINDS`) and
    ``source``: where the range comes from. ``in_view``: the claims the default was set with
    in view (empty: set without a claim in view). ``recording_stat``: the name of a statistic
    of the real recordings its range is built from, shown beside it (``speed_median_mps``,
    ``stop_median_s``), or None.
    ``scenarios``: the scenarios whose simulated data it reaches (:data:`SCENARIO_NAMES`;
    empty: the scenario of ``world``).
    """

    name: str
    world: str
    field: str
    part: int | None
    default: float
    low: float
    high: float
    unit: str
    what: str
    source_kind: str
    source: str
    in_view: tuple = ()
    recording_stat: str | None = None
    scenarios: tuple = ()

    def __post_init__(self):
        if not self.scenarios:
            if self.world not in SCENARIO_NAMES:
                raise ValueError(f"Assumption {self.name}: a {self.world} parameter names the "
                                 f"scenarios it reaches")
            object.__setattr__(self, "scenarios", (self.world,))
        bad = [s for s in self.scenarios if s not in SCENARIO_NAMES]
        if bad:
            raise ValueError(f"Assumption {self.name}: unknown scenario(s) {bad}")
        if self.world not in WORLDS:
            raise ValueError(f"Assumption {self.name}: world {self.world!r} not in {list(WORLDS)}")
        if self.source_kind not in SOURCE_KINDS:
            raise ValueError(f"Assumption {self.name}: source kind {self.source_kind!r}")
        if not self.low <= self.default <= self.high:
            raise ValueError(f"Assumption {self.name}: default {self.default} outside "
                             f"[{self.low}, {self.high}]")


def _a(name, world, field, part, default, low, high, unit, what, kind, source, in_view=(),
       stat=None, scenarios=()):
    return Assumption(name, world, field, part, default, low, high, unit, what, kind, source,
                      tuple(in_view), stat, tuple(scenarios))


#: the tracker's artefacts every scenario has, and those the robots switch off
_ALL, _COFFEE = SCENARIO_NAMES, ("coffee",)


#: every assumption a claim can depend on (module docstring)
ASSUMPTIONS: tuple[Assumption, ...] = (
    # coffee: the people who do not use the machine, and those who do
    _a("coffee_mingler_min_d", "coffee", "mingle_d", 0, 1.15, 0.6, 1.15, "m",
       "closest standing spot of people hanging around the machine", "judgement",
       "the paper gives no distance: " + PAPER_MINGLE + "; set beyond arm's reach of the "
       "machine: 1.15 m (0.65 m in the near-machine world of the label-noise sensitivity)",
       ("15", "1", "4")),
    _a("coffee_chatter_min_d", "coffee", "chat_min_d", None, 1.2, 0.7, 1.2, "m",
       "closest standing spot of chatting groups", "judgement",
       "the paper gives no distance: " + PAPER_DISTRACTORS + "; set beyond arm's reach of "
       "the machine: 1.2 m (0.75 m in the near-machine world of the label-noise sensitivity)",
       ("15", "1", "4")),
    _a("coffee_companion_min_d", "coffee", "companion_d", 0, 1.1, 0.7, 1.1, "m",
       "closest spot of a colleague keeping a user company", "judgement",
       "a companion waits beside the user, outside arm's reach of the machine: 1.1 m (0.75 m in "
       "the near-machine world of the label-noise sensitivity)", ("15",)),
    _a("coffee_brush_fraction", "coffee", "mingle_brush_fraction", None, 0.15, 0.0, 0.5, "",
       "share of the minglers' moves that brush past the machine inside 1 m", "judgement",
       "the paper gives no share: " + PAPER_MINGLE + " (how often they come inside 1 m is not "
       "said)", ()),
    _a("coffee_user_spot_far", "coffee", "machine_spot_x", 1, 0.6, 0.5, 0.9, "m",
       "farthest spot a user stands at while making a coffee", "paper",
       PAPER_HEURISTIC + ": users stand within 1 m; how far inside is not said", ("15",)),
    _a("coffee_stay_min", "coffee", "coffee_s", 0, 20.0, 8.0, 30.0, "s",
       "shortest time a user spends at the machine", "judgement",
       "longer than the heuristic's 5 s (the paper verified it works); a brew takes tens of "
       "seconds", ("15",)),
    _a("coffee_no_look_fraction", "coffee", "no_look_fraction", None, 0.2, 0.0, 0.5, "",
       "share of users who walk straight in without looking at the machine first", "judgement",
       "the paper: people approaching from afar \"exhibit clearer intention in their body "
       "language and gaze\" (sec. 5); how many do not is not said", ("2", "18a")),
    _a("coffee_passer_check", "coffee", "passer_check_fraction", None, 0.15, 0.0, 0.4, "",
       "share of passers-by who slow down and look at the machine without stopping",
       "judgement", "a distractor the paper does not list; our reading of a corridor scene", ()),
    _a("coffee_walking_speed", "coffee", "speed_mean", None, 1.35, 1.2, 1.5, "m/s",
       "mean preferred walking speed", "recordings", RECORDED_SPEEDS, (), "speed_median_mps"),
    _a("coffee_turn_away_stop", "coffee", "change_s", 1, 4.0, 4.0, 8.5, "s",
       "longest stop of one who walks up to the machine and turns away (queue, no cups)",
       "recordings", RECORDED_STOPS, (), "stop_median_s"),
    _a("coffee_turn_far", "coffee", "turn_y", 1, 2.8, 1.8, 3.5, "m",
       "farthest point along the corridor where users turn toward the machine", "judgement",
       "sets how early heading and gaze announce a user; not in the paper", ("19a",)),
    # waiter
    _a("waiter_difficult_fraction", "waiter", "difficult_pass_fraction", None, 0.6, 0.2, 0.8,
       "", "share of the non-interacting walks that come as close as a taker", "judgement",
       "the paper gives no share: " + PAPER_WAITER + "; 0.6, so that closest approach alone "
       "falls below AUROC 0.90",
       ("16a", "16b", "9")),
    _a("waiter_difficult_slow", "waiter", "difficult_slow", 0, 0.55, 0.4, 0.8, "",
       "slowest pace (fraction of walking speed) of a difficult pass", "judgement",
       "a person curious about the robot slows; by how much is not said", ("9",)),
    _a("waiter_take_delay", "waiter", "take_delay_s", 0, 0.6, 0.3, 1.2, "s",
       "shortest time from stopping to taking the chocolate", "judgement",
       "the robot's camera sees the take; the delay after arriving is not in the paper",
       ("17", "19b")),
    # info
    _a("info_pass_near_fraction", "info", "pass_near_fraction", None, 0.6, 0.2, 0.8, "",
       "share of the walks past that first come as close as a toucher", "judgement",
       "the paper gives no share: " + PAPER_INFO + "; 0.6 rather than 0.3, so that closest "
       "approach falls below 0.90",
       ("10", "16a", "16b")),
    _a("info_touch_delay", "info", "touch_delay_s", 0, 1.0, 0.3, 1.5, "s",
       "shortest time from stopping to touching the head", "judgement",
       "reaching for a head 1.3 m high after stopping; touchers stop 1-2 s before the touch, "
       "which the presence rules exploit", ("10", "19c")),
    _a("info_pass_near_slow", "info", "pass_near_slow", 0, 0.6, 0.4, 0.85, "",
       "slowest pace (fraction of walking speed) of a near pass", "judgement",
       "\"pretend that they do not have time\": they hardly slow; not quantified", ("10",)),
    # the tracker
    _a("tracker_noise_slope", "tracker", "pos_sigma_per_m", None, 0.006, 0.003, 0.012, "m/m",
       "growth of the position noise sd per metre of range", "judgement", KINECT_DEPTH, (),
       scenarios=_ALL),
    _a("tracker_id_switch_rate", "tracker", "id_switch_rate_hz", None, 0.002, 0.0005, 0.01,
       "1/s", "ID switches per second of a tracked person (at 3 m)", "judgement", KINECT_BODY,
       (), scenarios=_COFFEE),
    _a("tracker_flip_rate", "tracker", "flip_rate_hz", None, 0.01, 0.002, 0.05, "1/s",
       "180-degree torso flips per second (at 3 m)", "judgement", KINECT_BODY, (),
       scenarios=_ALL),
    _a("tracker_close_switch_rate", "tracker", "close_switch_rate_hz", None, 0.0, 0.0, 0.05,
       "1/s", "extra ID switches per second below 0.75 m of a sensor above the machine",
       "judgement", "a body seen from above, legs out of frame; report 01's sensitivity row uses "
       "0.05", ("15",), scenarios=_COFFEE),
)
BY_NAME = {a.name: a for a in ASSUMPTIONS}


def read_by(scenarios) -> tuple[str, ...]:
    """The assumptions (names, in :data:`ASSUMPTIONS`'s order) that reach the simulated data of
    any of ``scenarios`` (names of :data:`SCENARIO_NAMES`; an unknown one is a ValueError)."""
    scenarios = (scenarios,) if isinstance(scenarios, str) else tuple(scenarios)
    bad = [s for s in scenarios if s not in SCENARIO_NAMES]
    if bad:
        raise ValueError(f"read_by: unknown scenario(s) {bad}; known: {', '.join(SCENARIO_NAMES)}")
    return tuple(a.name for a in ASSUMPTIONS if set(a.scenarios) & set(scenarios))


def default_worlds() -> dict:
    """The default world of each kind (:data:`WORLDS`): what the simulator uses."""
    return {k: cls() for k, cls in WORLDS.items()}


def _value_of(world, a: Assumption) -> float:
    v = getattr(world, a.field)
    return float(v if a.part is None else v[a.part])


def worlds_with(values: dict | None = None, base: dict | None = None) -> dict:
    """The worlds (``{"coffee": CoffeeWorld, "waiter": ..., "info": ..., "tracker":
    TrackerNoise}``) of ``base`` (default :func:`default_worlds`) with the assumptions of
    ``values`` (name -> value, in the assumption's unit) set. A value outside its range, or an
    unknown name, is a ValueError naming it and the range. Setting one end of a ``(min, max)``
    field moves the other end too where the pair would cross."""
    out = dict(base or default_worlds())
    for name, v in (values or {}).items():
        a = BY_NAME.get(name)
        if a is None:
            raise ValueError(f"no simulator assumption {name!r}; known: {', '.join(BY_NAME)}")
        v = float(v)
        if not a.low <= v <= a.high:
            raise ValueError(f"assumption {name} = {v:g} {a.unit} is outside its range "
                             f"[{a.low:g}, {a.high:g}] (source: {a.source_kind})")
        w = out[a.world]
        if a.part is None:
            cur = getattr(w, a.field)
            new = type(cur)(v) if isinstance(cur, (int, float)) else v
        else:
            lo, hi = getattr(w, a.field)
            lo, hi = (v, max(hi, v)) if a.part == 0 else (min(lo, v), v)
            new = (lo, hi)
        out[a.world] = replace(w, **{a.field: new})
    return out


def check_defaults() -> list[str]:
    """The assumptions whose ``default`` is not the simulator's value (should be none)."""
    worlds = default_worlds()
    return [f"{a.name}: registry {a.default} != {a.world}.{a.field} {_value_of(worlds[a.world], a)}"
            for a in ASSUMPTIONS if abs(_value_of(worlds[a.world], a) - a.default) > 1e-12]


def family_design(n_worlds: int, seed: int = 0, names=None) -> pd.DataFrame:
    """A space-filling design of ``n_worlds`` worlds over the ranges of the assumptions
    ``names`` (default all of :data:`ASSUMPTIONS`): a Latin hypercube (each range cut into
    ``n_worlds`` equal strata, every stratum used once per assumption) with its coordinates
    permuted to lower the centred discrepancy (``scipy.stats.qmc.LatinHypercube``,
    ``optimization="random-cd"``), seeded. One row per world (``world`` 1..n; 0 is the default
    world, not in the design), one column per assumption in its unit, and ``sim_seed`` and
    ``train_seed`` (each world draws its people and trains its models with its own seeds)."""
    from scipy.stats import qmc

    if int(n_worlds) != n_worlds or n_worlds < 2:
        raise ValueError(f"family_design: n_worlds must be an integer >= 2; got {n_worlds!r}")
    names = list(names or BY_NAME)
    bad = [n for n in names if n not in BY_NAME]
    if bad:
        raise ValueError(f"family_design: no simulator assumption {bad}; known: "
                         f"{', '.join(BY_NAME)}")
    chosen = [BY_NAME[n] for n in names]
    u = qmc.LatinHypercube(d=len(chosen), optimization="random-cd",
                           rng=np.random.default_rng(seed)).random(int(n_worlds))
    lo = np.array([a.low for a in chosen])
    hi = np.array([a.high for a in chosen])
    out = pd.DataFrame(lo + u * (hi - lo), columns=names)
    out.insert(0, "world", np.arange(1, int(n_worlds) + 1))
    out["sim_seed"] = 1000 * (int(seed) + 1) + out["world"]
    out["train_seed"] = out["sim_seed"]
    return out.set_index("world")


def field_names(world: str) -> tuple[str, ...]:
    """The dataclass fields of a world kind (for error messages and tests)."""
    return tuple(f.name for f in fields(WORLDS[world]))


__all__ = ["Assumption", "ASSUMPTIONS", "BY_NAME", "SOURCE_KINDS", "SENSOR_UNCHECKED",
           "RECORDED_SPEEDS", "RECORDED_STOPS", "SCENARIO_NAMES", "WORLDS",
           "read_by", "default_worlds",
           "worlds_with", "check_defaults", "field_names", "family_design"]
