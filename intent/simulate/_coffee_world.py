"""The coffee-break world (paper, sec. 3): its behaviour parameters and the building blocks of
its people (entries, exits, the machine).

Each ``*World`` dataclass names every behaviour parameter a user may change (units in the
comments); no parameter is set from a label: the self-labels come later, from the tracked data,
through the scenario's own signal.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._engine import Leg, Person
from ._tracker import Sensor

DEG = np.pi / 180


def beta_draw(rng, ab):
    return float(rng.beta(*ab))


def gaze_weights(ahead, target, poi=0.0, away=0.1):
    return (max(ahead, 1e-3), max(target, 0.0), max(poi, 0.0), max(away, 0.0))


# --------------------------------------------------------------------------- coffee
@dataclass(frozen=True)
class CoffeeWorld:
    """The coffee break area (robot frame = the coffee machine at the origin, facing +x).

    Geometry (m): the machine stands against the wall x = 0; a corridor runs along y at
    ``corridor_x`` (lane range), its ends ``corridor_end_y`` beyond the field of view; a tap at
    ``tap_xy`` and a fridge at ``fridge_xy`` (1.5-2.5 m from the machine); users stand at
    ``machine_spot_x`` in front of it; queuers wait at ``queue_d`` from it.

    Populations (``mix``, fractions of arriving *parties*; each day draws its own mix from a
    Dirichlet with concentration ``day_mix_concentration`` around these, so proportions vary a
    little from day to day):

    * ``passer``: walks through the corridor; ``pair``: two colleagues walking side by side;
    * ``user``: comes in, slows, curves to the machine, makes a coffee (``coffee_s``), may queue;
      a fraction ``no_look_fraction`` walks straight in without looking around;
      ``user_pair``: two colleagues come for a coffee together; one waits beside the machine
      (``companion_d`` from it, chatting) while the other makes theirs, then swaps - or, with
      probability ``companion_no_coffee``, only keeps the colleague company and leaves;
    * ``tap``: visits the tap or fridge (``tap_s``), some brushing past the machine;
    * ``chat``: a group of 2-4 standing 0.7-2.5 m from the machine for ``chat_s`` facing each
      other, members arriving within ``chat_arrival_s``; some get a coffee first;
    * ``change``: approaches like a user, stops ``change_d`` from the machine for ``change_s``,
      and leaves (queue too long, no cups, forgot the mug); users facing a wait longer than
      their patience (``patience_s``) do the same;
    * ``cross``: crosses the break area to a side door;
    * ``wait``: stands alone in the area (on the phone, waiting for someone) for ``wait_s``;
    * ``counter``: goes to the counter beside the machine (cups, sugar, the bin, the dish rack:
      ``counter_d`` from it, ``counter_s``); a fraction ``user_counter_first`` of the users
      also stops there for a cup before using the machine; a fraction ``user_turned_fraction``
      (and every user with a companion) stands turned toward the room / the colleague.

    * ``mingle``: 1-3 people hanging around ``mingle_d`` from the machine for ``mingle_s``,
      shifting spot ``mingle_moves`` times, a fraction ``mingle_face_machine`` of them facing
      the machine (waiting for someone, reading the notice board, finishing a cup). People who
      do not use the machine keep a social distance from it (and from whoever is using it):
      minglers, chatters (``chat_min_d``) and companions (``companion_d``) stand beyond ~1.1 m;
      a fraction ``mingle_brush_fraction`` of the minglers' moves brushes past the machine
      (``mingle_brush_d``, without stopping: a glance at the notice board, a napkin);
    * ``table``: people sitting at the table (``table_xy``, ``table_r``) for ``table_s``; a
      fraction ``table_then_coffee`` then walks straight to the machine for a coffee.
    Users enter from the corridor, the side door (``door_xy``) or the table (``user_entry``);
    a fraction ``chat_coffee_later`` of chatting people chat first and only then take a coffee;
    a fraction ``passer_check_fraction`` of passers-by slow down and look at the machine (is
    there a queue?) without stopping. Each day draws its busyness (arrival rate factor,
    lognormal sd ``day_busy_sd``) and its mix (Dirichlet, ``day_mix_concentration``).

    Persons: preferred speed ~ N(``speed_mean``, ``speed_sd``) m/s (Bohannon & Williams Andrews
    2011), clipped to ``speed_clip``; the Beta distributions ``look_user``, ``look_other`` give
    each person's propensity to look at the machine while approaching / passing. Personal
    style, drawn the same way for everybody whatever their intent: gaze toward the machine and
    glances away scaled by lognormal factors (sd ``style_look_sd``, ``style_away_sd``), leg
    speeds varying by up to ``style_speed_var`` (relative sd), pass-through waypoints shifted by
    up to ``style_path_m`` (path curvature), a habitual standing orientation offset. The office
    has ``n_regulars`` regulars whose style is fixed across days (a fraction
    ``regular_fraction`` of the people, drawn with Zipf weights ``rank ** -regular_zipf``: some
    come every day, others rarely); everyone else is a guest with a fresh style. Where groups
    stand (chats, people hanging around) shifts from day to day by ~N(0,
    ``day_hotspot_sd_deg``) in bearing.
    """

    n_days: int = 10
    parties_per_hour: float = 150.0
    day_start_s: float = 8 * 3600.0
    mix: dict = field(default_factory=lambda: {
        "passer": 0.36, "pair": 0.06, "user": 0.17, "user_pair": 0.04, "tap": 0.07,
        "chat": 0.05, "change": 0.04, "cross": 0.04, "wait": 0.03, "counter": 0.04,
        "mingle": 0.06, "table": 0.04})
    day_mix_concentration: float = 30.0
    day_busy_sd: float = 0.25
    corridor_x: tuple = (2.3, 3.7)
    corridor_end_y: float = 7.5
    turn_y: tuple = (0.8, 2.8)
    machine_spot_x: tuple = (0.35, 0.6)
    machine_spot_y: float = -0.08
    machine_spot_y_sd: float = 0.12
    machine_face: float = np.pi - 15 * DEG
    machine_face_sd: float = 12 * DEG
    queue_d: tuple = (1.05, 1.5)
    queue2_d: tuple = (1.6, 2.2)
    companion_d: tuple = (1.1, 1.6)
    companion_no_coffee: float = 0.4
    chat_face_sd: float = 35 * DEG
    tap_xy: tuple = (1.2, 1.75)
    fridge_xy: tuple = (1.5, -1.6)
    door_y: float = 3.5
    speed_mean: float = 1.35
    speed_sd: float = 0.2
    speed_clip: tuple = (0.7, 2.1)
    look_user: tuple = (3.0, 3.0)
    look_other: tuple = (1.5, 7.0)
    no_look_fraction: float = 0.2
    coffee_s: tuple = (20.0, 70.0)
    press_delay_s: tuple = (1.5, 4.0)
    patience_s: tuple = (15.0, 90.0)
    tap_s: tuple = (4.0, 40.0)
    tap_via_machine_fraction: float = 0.35
    chat_s: tuple = (40.0, 220.0)
    chat_arrival_s: float = 25.0
    chat_d: tuple = (1.2, 2.6)
    chat_min_d: float = 1.2
    chat_bearing_deg: float = 40.0
    chat_coffee_first: float = 0.25
    change_d: tuple = (0.6, 2.2)
    change_s: tuple = (1.0, 4.0)
    wait_s: tuple = (20.0, 200.0)
    counter_d: tuple = (0.55, 1.2)
    counter_s: tuple = (2.0, 15.0)
    user_counter_first: float = 0.25
    user_turned_fraction: float = 0.2
    user_entry: dict = field(default_factory=lambda: {"corridor": 0.75, "door": 0.15,
                                                      "table": 0.10})
    door_xy: tuple = (2.0, 4.8)
    chat_coffee_later: float = 0.3
    mingle_size: tuple = (1, 3)
    mingle_d: tuple = (1.15, 2.8)
    mingle_brush_fraction: float = 0.15
    mingle_brush_d: tuple = (0.6, 1.0)
    mingle_s: tuple = (25.0, 150.0)
    mingle_moves: tuple = (2, 5)
    mingle_face_machine: float = 0.5
    table_xy: tuple = (1.9, -2.7)
    table_r: tuple = (0.5, 0.8)
    table_s: tuple = (30.0, 200.0)
    table_then_coffee: float = 0.35
    passer_check_fraction: float = 0.15
    style_look_sd: float = 0.6
    style_away_sd: float = 0.6
    style_speed_var: float = 0.12
    style_path_m: float = 0.35
    n_regulars: int = 160
    regular_fraction: float = 0.85
    regular_zipf: float = 0.7
    day_hotspot_sd_deg: float = 25.0
    wall_x: float = 0.25
    sensor: Sensor = Sensor(x_m=0.0, y_m=0.0, height_m=2.0, pitch_rad=25 * DEG,
                            fov_deg=120.0, min_range_m=0.1, max_range_m=5.5)


def new_person(rng, w, x0, y0, yaw0, start, speed=None):
    v = speed if speed is not None else float(np.clip(rng.normal(w.speed_mean, w.speed_sd),
                                                      *w.speed_clip))
    p = Person(x0=x0, y0=y0, yaw0=yaw0, v0=v, start_s=start,
               tau_v=rng.uniform(0.45, 0.8), a_max=rng.uniform(1.0, 1.5),
               decel=rng.uniform(0.45, 0.8), tau_torso=rng.uniform(0.25, 0.5),
               tau_head=rng.uniform(0.1, 0.22), t_fix=rng.uniform(0.4, 2.0))
    return p, v


def corridor_entry(rng, w):
    """A corridor entry: side (+1 = from +y end), lane x, start point."""
    side = 1.0 if rng.random() < 0.5 else -1.0
    lane = rng.uniform(*w.corridor_x)
    return side, lane, (lane, side * w.corridor_end_y), -side * np.pi / 2


def corridor_exit_legs(rng, w, p_from, v, side_in, gaze, via=True):
    """Legs back into the corridor and out of one of its ends."""
    back = rng.random() < 0.6
    side_out = side_in if back else -side_in
    lane = rng.uniform(*w.corridor_x)
    legs = []
    if via:
        legs.append(Leg(lane - 0.3, side_out * rng.uniform(0.5, 1.8), v, r_pass=0.8, gaze=gaze))
    legs.append(Leg(lane + rng.normal(0, 0.2), side_out * (w.corridor_end_y + 0.5), v, gaze=gaze))
    return legs


class MachineBookings:
    """Occupancy of the coffee machine (times in s of the day's session): booked intervals,
    so that a use planned far ahead (a colleague who chats first) leaves the gaps free."""

    def __init__(self):
        self.slots = []          # (begin, end) of planned uses, sorted by begin

    def plan(self, t_arrive, use_s):
        """When a user arriving at ``t_arrive`` can start; queue position (0 = free)."""
        begin = t_arrive
        for b, e in self.slots:
            if begin < e + 1.0 and begin + use_s + 1.5 > b:
                begin = e + 1.0
        position = sum(1 for b, e in self.slots if b > t_arrive - 1e-9 and b < begin) + int(
            any(b <= t_arrive < e for b, e in self.slots))
        return begin, position

    def commit(self, begin, use_s):
        self.slots.append((begin, begin + use_s + 1.5))
        self.slots.sort()


