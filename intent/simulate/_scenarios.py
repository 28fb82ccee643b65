"""The three scenarios as worlds of people: who comes, what they want, how they move.

Each ``*World`` dataclass names every behaviour parameter a user may change (units in the
comments); ``plan_*`` turns a world into a list of :class:`~._engine.Person` plans plus the
ground truth per person. No parameter is set from a label: the self-labels come later, from
the tracked data, through the scenario's own signal.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._engine import Leg, Person
from ._tracker import Sensor

DEG = np.pi / 180


def _beta(rng, ab):
    return float(rng.beta(*ab))


def _gaze(ahead, target, poi=0.0, away=0.1):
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


def _person(rng, w, x0, y0, yaw0, start, speed=None):
    v = speed if speed is not None else float(np.clip(rng.normal(w.speed_mean, w.speed_sd),
                                                      *w.speed_clip))
    p = Person(x0=x0, y0=y0, yaw0=yaw0, v0=v, start_s=start,
               tau_v=rng.uniform(0.45, 0.8), a_max=rng.uniform(1.0, 1.5),
               decel=rng.uniform(0.45, 0.8), tau_torso=rng.uniform(0.25, 0.5),
               tau_head=rng.uniform(0.1, 0.22), t_fix=rng.uniform(0.4, 2.0))
    return p, v


def _entry(rng, w):
    """A corridor entry: side (+1 = from +y end), lane x, start point."""
    side = 1.0 if rng.random() < 0.5 else -1.0
    lane = rng.uniform(*w.corridor_x)
    return side, lane, (lane, side * w.corridor_end_y), -side * np.pi / 2


def _exit_legs(rng, w, p_from, v, side_in, gaze, via=True):
    """Legs back into the corridor and out of one of its ends."""
    back = rng.random() < 0.6
    side_out = side_in if back else -side_in
    lane = rng.uniform(*w.corridor_x)
    legs = []
    if via:
        legs.append(Leg(lane - 0.3, side_out * rng.uniform(0.5, 1.8), v, r_pass=0.8, gaze=gaze))
    legs.append(Leg(lane + rng.normal(0, 0.2), side_out * (w.corridor_end_y + 0.5), v, gaze=gaze))
    return legs


class _Machine:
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


def _user(rng, w, start, machine, truth_kind="interact", looks=None, entry=None,
          companion=False):
    """A machine user (or, if the wait exceeds their patience, one who changes their mind).

    ``companion``: comes with a colleague and waits beside the machine rather than queuing.
    """
    where = "corridor"
    if entry is None:
        ks = list(w.user_entry)
        pe = np.array([w.user_entry[k] for k in ks], float)
        where = ks[int(rng.choice(len(ks), p=pe / pe.sum()))]
        entry = _entry(rng, w)
    side, lane, (x0, y0), yaw0 = entry
    v0 = None
    if where == "door":
        x0, y0 = w.door_xy[0] + rng.normal(0, 0.2), side * w.door_xy[1]
        yaw0 = np.arctan2(-y0, -x0) + rng.normal(0, 0.2)
    elif where == "table":
        x0, y0, yaw0 = _table_seat(rng, w)
        v0 = 0.1
    p, v = _person(rng, w, x0, y0, yaw0, start)
    if v0 is not None:
        p.v0 = v0
    no_look = rng.random() < w.no_look_fraction if looks is None else not looks
    look = _beta(rng, w.look_other if no_look else w.look_user)
    g_app = _gaze(1 - look - 0.05, look, 0, 0.05)
    if where == "corridor":
        ty = side * rng.uniform(*w.turn_y)
        legs = [Leg(lane - rng.uniform(0.0, 0.5), ty, v, r_pass=0.9, gaze=g_app)]
        path = abs(w.corridor_end_y - abs(ty)) + np.hypot(lane, ty)
    else:
        side = np.sign(y0) if y0 != 0 else 1.0
        mx_, my_ = rng.uniform(1.0, 1.8), y0 * rng.uniform(0.3, 0.6)
        legs = [Leg(mx_, my_, v, r_pass=0.8, gaze=g_app)]
        path = np.hypot(x0, y0)
    t_arr = start + path / v + 2.0
    use_s = rng.uniform(*w.coffee_s)
    begin, position = machine.plan(t_arr, use_s)
    wait = begin - t_arr
    patience = rng.uniform(*w.patience_s)
    mx, my = rng.uniform(*w.machine_spot_x), rng.normal(w.machine_spot_y, w.machine_spot_y_sd)
    face = w.machine_face + rng.normal(0, w.machine_face_sd)
    if rng.random() < w.user_counter_first:
        cx, cy, cface = _counter_spot(rng, w)
        legs.append(Leg(cx, cy, v, stop=True, dwell=rng.uniform(1.5, 5.0), face=cface,
                        gaze=_gaze(0.4, 0.3, 0, 0.3)))
        t_arr += 4.0
    g_stand = _gaze(0.25, 0.55, 0, 0.2)
    kind = truth_kind
    if position > 0 or wait > 1.0:
        qd = rng.uniform(*(w.queue_d if position <= 1 else w.queue2_d))
        qa = rng.normal(0, 0.35) + (0.3 * side)
        if companion:
            qd = rng.uniform(*w.companion_d)
            qa = side * rng.uniform(0.8, 1.3)
            patience = np.inf
        qx, qy = max(qd * np.cos(qa), w.wall_x + 0.1), qd * np.sin(qa)
        if wait > patience:
            kind = "change-mind"
            legs.append(Leg(qx, qy, v, stop=True, dwell=rng.uniform(2.0, 6.0),
                            face=np.arctan2(-qy, -qx), gaze=_gaze(0.3, 0.5, 0, 0.2)))
            legs += _exit_legs(rng, w, (qx, qy), v, side, _gaze(0.85, 0.05, 0, 0.1))
            p.legs = legs
            return [(p, kind, np.nan)]
        legs.append(Leg(qx, qy, v, stop=True, dwell=0.0, release=begin - start - 1.0,
                        face=np.arctan2(-qy, -qx), gaze=_gaze(0.3, 0.45, 0, 0.25)))
    machine.commit(begin, use_s)
    if companion or rng.random() < w.user_turned_fraction:
        # talking to a colleague or looking into the room while the machine works
        face = face + side * rng.uniform(0.5, 1.2)
        g_stand = _gaze(0.3, 0.3, 0, 0.4)
    legs.append(Leg(mx, my, v * 0.9, stop=True, dwell=use_s, face=face, gaze=g_stand,
                    event_delay=rng.uniform(*w.press_delay_s)))
    legs += _exit_legs(rng, w, (mx, my), v, side, _gaze(0.8, 0.05, 0, 0.15))
    p.legs = legs
    return [(p, kind, begin)]


def _companion(rng, w, start, entry, friend):
    """Keeps a machine user company beside the machine without taking a coffee."""
    fp, _, begin = friend
    side, lane, (x0, y0), yaw0 = entry
    p, v = _person(rng, w, x0, y0, yaw0, start, speed=fp.v0)
    d, a = rng.uniform(*w.companion_d), side * rng.uniform(0.5, 1.2)
    sx, sy = max(d * np.cos(a), w.wall_x + 0.1), d * np.sin(a)
    machine_leg = next((g for g in fp.legs if np.isfinite(g.event_delay)), None)
    if machine_leg is None:          # the friend gave up queuing: leave with them
        machine_leg = fp.legs[1]
        end = 8.0
    else:
        end = begin - fp.start_s + machine_leg.dwell + 1.0
    legs = [Leg(lane - 0.2, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=_gaze(0.6, 0.35, 0, 0.05)),
            Leg(sx, sy, v, stop=True, dwell=0.0, release=end + fp.start_s - start,
                face=np.arctan2(-sy, -sx) + rng.normal(0, 0.4),
                gaze=_gaze(0.2, 0.35, 0.3, 0.15), poi=(machine_leg.x, machine_leg.y))]
    legs += _exit_legs(rng, w, (sx, sy), v, side, _gaze(0.8, 0.05, 0, 0.15))
    p.legs = legs
    return [(p, "linger", np.nan)]


def _passer(rng, w, start, pair=False):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    v = float(np.clip(rng.normal(w.speed_mean, w.speed_sd), *w.speed_clip))
    out = []
    offsets = (-0.32, 0.32) if pair else (0.0,)
    for off in offsets:
        look = _beta(rng, w.look_other)
        away = 0.35 if pair else 0.08
        g = _gaze(1 - look - away, look, 0, away)
        p, _ = _person(rng, w, x0 + off, y0, yaw0, start, speed=v * rng.uniform(0.98, 1.02))
        mid = lane + off + rng.normal(0, 0.15)
        vm, gm = v, g
        if not pair and rng.random() < w.passer_check_fraction:
            # slows down and looks at the machine (is there a queue?), walks on
            vm, gm = v * rng.uniform(0.6, 0.85), _gaze(0.45, 0.45, 0, 0.1)
            mid -= rng.uniform(0.0, 0.5)
        p.legs = [Leg(mid, side * rng.uniform(1.0, 2.5), v, r_pass=1.0, gaze=g),
                  Leg(mid, -side * rng.uniform(-0.5, 0.5), vm, r_pass=1.0, gaze=gm),
                  Leg(mid + rng.normal(0, 0.2), -side * (w.corridor_end_y + 0.5), v, gaze=g)]
        if pair:
            p.gait_m = 0.015
        out.append((p, "pass", np.nan))
    return out


def _tap(rng, w, start):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    fridge = rng.random() < 0.45
    tx, ty = w.fridge_xy if fridge else w.tap_xy
    spot = (tx - rng.uniform(0.0, 0.2), ty - np.sign(ty) * rng.uniform(0.3, 0.45))
    face = np.arctan2(ty - spot[1], tx - spot[0])
    look = _beta(rng, (2.0, 8.0))
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=_gaze(0.5 - look / 2, look, 0.4, 0.1), poi=(tx, ty))]
    if rng.random() < w.tap_via_machine_fraction:
        a = rng.uniform(-0.6, 0.6)
        d = rng.uniform(0.7, 1.1)
        legs.append(Leg(d * np.cos(a), d * np.sin(a), v * 0.8, r_pass=0.5,
                        gaze=_gaze(0.5, 0.3, 0.2, 0.0), poi=(tx, ty)))
    legs.append(Leg(*spot, v, stop=True, dwell=rng.uniform(*w.tap_s), face=face,
                    gaze=_gaze(0.2, 0.1, 0.5, 0.2), poi=(tx, ty)))
    legs += _exit_legs(rng, w, spot, v, side, _gaze(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, "other-target", np.nan)]


def _chat(rng, w, start, machine, hot=0.0):
    size = int(rng.choice([2, 3, 4], p=[0.55, 0.3, 0.15]))
    cd = rng.uniform(*w.chat_d)
    ca = rng.uniform(-w.chat_bearing_deg, w.chat_bearing_deg) * DEG + hot
    cx, cy = cd * np.cos(ca), cd * np.sin(ca)
    r = 0.45 + 0.1 * size
    th0 = rng.uniform(-np.pi, np.pi)
    spots = []
    for i in range(size):
        th = th0 + 2 * np.pi * i / size + rng.normal(0, 0.2)
        sx, sy = cx + r * np.cos(th), cy + r * np.sin(th)
        d = np.hypot(sx, sy)
        if d < w.chat_min_d:
            k = (w.chat_min_d + rng.uniform(0, 0.1)) / d
            sx, sy = sx * k, sy * k
        sx = max(sx, 0.3)
        spots.append((sx, sy))
    end = start + w.chat_arrival_s + rng.uniform(*w.chat_s)
    out = []
    for i, (sx, sy) in enumerate(spots):
        t_i = start + rng.uniform(0, w.chat_arrival_s)
        partner = spots[(i + 1 + rng.integers(0, size - 1)) % size]
        face = np.arctan2(cy - sy, cx - sx) + rng.normal(0, w.chat_face_sd)
        g_chat = _gaze(0.15, 0.08, 0.55, 0.22)
        if rng.random() < w.chat_coffee_first:
            # gets a coffee first, then joins the group: a user until the interaction
            res = _user(rng, w, t_i, machine)
            p, kind, t_int = res[0]
            if kind == "interact":
                exit_legs = p.legs[-2:]
                p.legs = p.legs[:-2] + [
                    Leg(sx, sy, p.v0, stop=True, dwell=0.0, release=end - t_i + rng.uniform(0, 8),
                        face=face, gaze=g_chat, poi=partner)] + exit_legs
            out.append((p, kind, t_int))
            continue
        side, lane, (x0, y0), yaw0 = _entry(rng, w)
        p, v = _person(rng, w, x0, y0, yaw0, t_i)
        look = _beta(rng, w.look_other)
        legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                    gaze=_gaze(0.7 - look, look, 0.2, 0.1), poi=(cx, cy))]
        if rng.random() < w.chat_coffee_later:
            # chats first, then takes a coffee (a hard positive: standing near the machine,
            # facing colleagues, then a few steps to it)
            t_go = t_i + 15.0 + rng.uniform(0.1, 0.9) * (end - t_i - 15.0)
            use_s = rng.uniform(*w.coffee_s)
            begin, _ = machine.plan(t_go + 2.0, use_s)
            machine.commit(begin, use_s)
            mx, my = rng.uniform(*w.machine_spot_x), rng.normal(w.machine_spot_y,
                                                                 w.machine_spot_y_sd)
            legs += [Leg(sx, sy, v, stop=True, dwell=0.0, release=max(t_go, begin - 2.5) - t_i,
                         face=face, gaze=_gaze(0.15, 0.15, 0.5, 0.2), poi=partner),
                     Leg(mx, my, v * 0.7, stop=True, dwell=use_s,
                         face=w.machine_face + rng.normal(0, w.machine_face_sd),
                         gaze=_gaze(0.25, 0.45, 0.15, 0.15), poi=partner,
                         event_delay=rng.uniform(*w.press_delay_s))]
            legs += _exit_legs(rng, w, (mx, my), v, side, _gaze(0.8, 0.05, 0.05, 0.1))
            p.legs = legs
            out.append((p, "interact", begin))
            continue
        legs.append(Leg(sx, sy, v, stop=True, dwell=0.0, release=end - t_i + rng.uniform(0, 8),
                        face=face, gaze=g_chat, poi=partner))
        legs += _exit_legs(rng, w, (sx, sy), v, side, _gaze(0.8, 0.05, 0.05, 0.1))
        p.legs = legs
        out.append((p, "linger", np.nan))
    return out


def _table_seat(rng, w):
    """A seat at the table: position and the direction it faces (the table's centre)."""
    th = rng.uniform(-np.pi, np.pi)
    r = rng.uniform(*w.table_r)
    tx, ty = w.table_xy
    sx, sy = tx + r * np.cos(th), ty + r * np.sin(th)
    return sx, sy, np.arctan2(ty - sy, tx - sx)


def _mingle(rng, w, start, hot=0.0):
    """People hanging around near the machine for a long time, shifting spot now and then."""
    size = int(rng.integers(w.mingle_size[0], w.mingle_size[1] + 1))
    dur = rng.uniform(*w.mingle_s)
    out = []
    spots0 = []
    for i in range(size):
        side, lane, (x0, y0), yaw0 = _entry(rng, w)
        p, v = _person(rng, w, x0, y0, yaw0, start + rng.uniform(0, 15))
        look = _beta(rng, w.look_other)
        legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                    gaze=_gaze(0.8 - look, look, 0.1, 0.1))]
        n_mv = int(rng.integers(w.mingle_moves[0], w.mingle_moves[1] + 1))
        cuts = np.sort(rng.uniform(0, 1, n_mv))
        dw = np.diff(np.r_[0.0, cuts, 1.0]) * dur
        faces_machine = rng.random() < w.mingle_face_machine
        last = None
        for k, dk in enumerate(dw):
            dd = rng.uniform(*w.mingle_d)
            a = float(np.clip(rng.uniform(-60, 60) * DEG + hot, -75 * DEG, 75 * DEG))
            sx, sy = max(dd * np.cos(a), w.wall_x + 0.15), dd * np.sin(a)
            partner = spots0[0] if spots0 else (sx + 0.8 * np.cos(a + 2.0),
                                                sy + 0.8 * np.sin(a + 2.0))
            if faces_machine:
                face = np.arctan2(-sy, -sx) + rng.normal(0, 0.4)
                g = _gaze(0.2, 0.4, 0.2, 0.2)
            else:
                face = np.arctan2(partner[1] - sy, partner[0] - sx) + rng.normal(0, 0.4)
                g = _gaze(0.15, 0.12, 0.5, 0.23)
            if k and rng.random() < w.mingle_brush_fraction:
                # on the way to the next spot, brushes past the machine without stopping
                bd, ba = rng.uniform(*w.mingle_brush_d), rng.uniform(-0.7, 0.7)
                legs.append(Leg(max(bd * np.cos(ba), w.wall_x + 0.15), bd * np.sin(ba),
                                0.7 * v, r_pass=0.35, gaze=_gaze(0.4, 0.4, 0.1, 0.1)))
            legs.append(Leg(sx, sy, 0.75 * v, stop=True, dwell=float(dk), face=face, gaze=g,
                            poi=partner))
            last = (sx, sy)
            if k == 0:
                spots0.append(last)
        legs += _exit_legs(rng, w, last, v, side, _gaze(0.85, 0.05, 0, 0.1))
        p.legs = legs
        out.append((p, "linger", np.nan))
    return out


def _table(rng, w, start, machine):
    """Sits at the table; some then walk straight to the machine for a coffee."""
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    sx, sy, face = _table_seat(rng, w)
    sit = rng.uniform(*w.table_s)
    look = _beta(rng, w.look_other)
    legs = [Leg(lane - 0.4, -abs(rng.uniform(*w.turn_y)) - 0.5, v, r_pass=0.9,
                gaze=_gaze(0.85 - look, look, 0.1, 0.05), poi=w.table_xy),
            Leg(sx, sy, v, stop=True, dwell=sit, face=face, gaze=_gaze(0.2, 0.1, 0.45, 0.25),
                poi=w.table_xy)]
    kind, t_int = "linger", np.nan
    if rng.random() < w.table_then_coffee:
        path = abs(w.corridor_end_y - 2.5) + 3.0
        use_s = rng.uniform(*w.coffee_s)
        begin, _ = machine.plan(start + path / v + sit + 3.0, use_s)
        machine.commit(begin, use_s)
        lk = _beta(rng, w.look_user)
        mx, my = rng.uniform(*w.machine_spot_x), rng.normal(w.machine_spot_y,
                                                             w.machine_spot_y_sd)
        legs[-1].release = begin - start - 3.0
        legs.append(Leg(mx, my, v * 0.9, stop=True, dwell=use_s,
                        face=w.machine_face + rng.normal(0, w.machine_face_sd),
                        gaze=_gaze(0.9 - lk, lk, 0, 0.1),
                        event_delay=rng.uniform(*w.press_delay_s)))
        sx, sy = mx, my
        kind, t_int = "interact", begin
    legs += _exit_legs(rng, w, (sx, sy), v, -1.0, _gaze(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, kind, t_int)]


def _draw_style(rng, w):
    """One person's style (same distribution for everybody, whatever they intend)."""
    return {"look": float(np.exp(rng.normal(0, w.style_look_sd))),
            "away": float(np.exp(rng.normal(0, w.style_away_sd))),
            "speed_var": float(rng.uniform(0, w.style_speed_var)),
            "path_m": float(rng.uniform(0, w.style_path_m)),
            "speed": float(np.clip(rng.normal(w.speed_mean, w.speed_sd), *w.speed_clip)),
            "t_fix": float(rng.uniform(0.4, 2.0)), "tau_head": float(rng.uniform(0.1, 0.22)),
            "tau_torso": float(rng.uniform(0.25, 0.5)), "face": float(rng.normal(0, 0.25))}


def regulars(w, rng):
    """The styles of the office's regulars (fixed across days)."""
    return [_draw_style(rng, w) for _ in range(max(int(w.n_regulars), 0))]


def _personalise(rng, w, p, st):
    """Apply a style ``st`` (:func:`_draw_style`) to a person's plan."""
    k = st["speed"] / max(p.v0, 1e-3) if p.v0 > 0.3 else 1.0
    p.v0 *= k
    p.t_fix, p.tau_head, p.tau_torso = st["t_fix"], st["tau_head"], st["tau_torso"]
    n = len(p.legs)
    for j, g in enumerate(p.legs):
        a, t, poi, aw = g.gaze
        g.gaze = _gaze(a, t * st["look"], poi, aw * st["away"])
        g.speed = float(g.speed * k)
        if not g.stop:
            g.speed = float(g.speed * np.clip(1 + rng.normal(0, st["speed_var"]), 0.75, 1.3))
            if j < n - 1:
                # (never behind the counter: a waypoint there could not be reached)
                g.x = float(max(g.x + rng.normal(0, st["path_m"]), w.wall_x + 0.3))
                g.y = float(g.y + rng.normal(0, st["path_m"]))
        elif np.isfinite(g.face):
            g.face = float(g.face + st["face"])


def _change(rng, w, start):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    look = _beta(rng, w.look_user)
    d, a = rng.uniform(*w.change_d), rng.normal(0, 0.4)
    sx, sy = d * np.cos(a), d * np.sin(a)
    legs = [Leg(lane - rng.uniform(0, 0.5), side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=_gaze(0.95 - look, look, 0, 0.05)),
            Leg(sx, sy, v, stop=True, dwell=rng.uniform(*w.change_s),
                face=np.arctan2(-sy, -sx) + rng.normal(0, 0.3), gaze=_gaze(0.3, 0.5, 0, 0.2))]
    legs += _exit_legs(rng, w, (sx, sy), v, side, _gaze(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, "change-mind", np.nan)]


def _cross(rng, w, start):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    look = _beta(rng, w.look_other)
    g = _gaze(0.9 - look, look, 0, 0.1)
    d, a = rng.uniform(0.9, 1.8), rng.uniform(-0.5, 0.5)
    door = -side
    p.legs = [Leg(lane - 0.2, side * rng.uniform(*w.turn_y), v, r_pass=0.9, gaze=g),
              Leg(d * np.cos(a), d * np.sin(a), v, r_pass=0.7, gaze=g),
              Leg(rng.uniform(0.6, 1.0), door * (w.door_y + 2.0), v, gaze=g)]
    return [(p, "pass", np.nan)]


def _wait(rng, w, start, hot=0.0):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    d, a = rng.uniform(1.1, 3.6), float(np.clip(rng.uniform(-0.9, 0.9) + hot, -1.2, 1.2))
    sx, sy = max(d * np.cos(a), w.wall_x + 0.2), d * np.sin(a)
    look = _beta(rng, w.look_other)
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=_gaze(0.9 - look, look, 0, 0.1)),
            Leg(sx, sy, v, stop=True, dwell=rng.uniform(*w.wait_s),
                face=rng.uniform(-np.pi, np.pi), gaze=_gaze(0.45, look, 0, 0.5))]
    legs += _exit_legs(rng, w, (sx, sy), v, side, _gaze(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, "linger", np.nan)]


def _counter_spot(rng, w):
    """A spot at the counter beside the machine and the direction it faces."""
    side = 1.0 if rng.random() < 0.5 else -1.0
    d = rng.uniform(*w.counter_d)
    cy = side * np.sqrt(max(d ** 2 - 0.35 ** 2, 0.05))
    cx = max(w.wall_x + 0.1, np.sqrt(max(d ** 2 - cy ** 2, 0.0)))
    return cx, cy, np.pi + rng.normal(0, 0.3)


def _counter(rng, w, start):
    side, lane, (x0, y0), yaw0 = _entry(rng, w)
    p, v = _person(rng, w, x0, y0, yaw0, start)
    cx, cy, face = _counter_spot(rng, w)
    look = _beta(rng, w.look_other)
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=_gaze(0.9 - look, look, 0, 0.1)),
            Leg(cx, cy, v, stop=True, dwell=rng.uniform(*w.counter_s), face=face,
                gaze=_gaze(0.45, 0.25, 0, 0.3))]
    legs += _exit_legs(rng, w, (cx, cy), v, side, _gaze(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, "other-target", np.nan)]


def plan_coffee_day(w: CoffeeWorld, rng, n_parties: int, day: int, pool=None):
    """Plans of ``n_parties`` parties arriving over one day's session.

    Returns a list of (party index, [(Person, true_intent, t_use_begin)]) in arrival order and
    the session length (s). Later parties depend on earlier ones (machine queue), never the
    reverse, so any prefix of the list is a consistent world.
    """
    kinds = list(w.mix)
    base = np.array([w.mix[k] for k in kinds], float)
    base = base / base.sum()
    p_day = rng.dirichlet(base * w.day_mix_concentration)
    busy = float(np.exp(rng.normal(0, w.day_busy_sd)))
    hot = float(rng.normal(0, w.day_hotspot_sd_deg)) * DEG
    if pool is None:
        pool = regulars(w, rng)
    zipf = np.arange(1, len(pool) + 1, dtype=float) ** -w.regular_zipf
    zipf /= max(zipf.sum(), 1e-12)
    session = n_parties / (w.parties_per_hour * busy) * 3600.0
    starts = np.sort(rng.uniform(0, session, n_parties))
    choice = rng.choice(len(kinds), size=n_parties, p=p_day)
    machine = _Machine()
    parties = []
    for i, (t0, c) in enumerate(zip(starts, choice)):
        kind = kinds[c]
        if kind == "passer":
            mem = _passer(rng, w, t0)
        elif kind == "pair":
            mem = _passer(rng, w, t0, pair=True)
        elif kind == "user":
            mem = _user(rng, w, t0, machine)
        elif kind == "user_pair":
            entry = _entry(rng, w)
            mem = _user(rng, w, t0, machine, entry=entry)
            lane_off = (entry[0], entry[1] + 0.4, (entry[2][0] + 0.4, entry[2][1]), entry[3])
            if rng.random() < w.companion_no_coffee:
                mem += _companion(rng, w, t0 + rng.uniform(0.3, 1.0), lane_off, mem[0])
            else:
                mem += _user(rng, w, t0 + rng.uniform(0.3, 1.0), machine, entry=lane_off,
                             companion=True)
        elif kind == "tap":
            mem = _tap(rng, w, t0)
        elif kind == "chat":
            mem = _chat(rng, w, t0, machine, hot)
        elif kind == "change":
            mem = _change(rng, w, t0)
        elif kind == "cross":
            mem = _cross(rng, w, t0)
        elif kind == "wait":
            mem = _wait(rng, w, t0, hot)
        elif kind == "counter":
            mem = _counter(rng, w, t0)
        elif kind == "mingle":
            mem = _mingle(rng, w, t0, hot)
        elif kind == "table":
            mem = _table(rng, w, t0, machine)
        else:  # pragma: no cover - guarded by validation
            raise ValueError(kind)
        v_party = None
        for p, _, _ in mem:
            if len(pool) and rng.random() < w.regular_fraction:
                st = pool[int(rng.choice(len(pool), p=zipf))]
            else:
                st = _draw_style(rng, w)
            if kind in ("pair", "user_pair"):      # walking together: one pace
                v_party = st["speed"] if v_party is None else v_party
                st = dict(st, speed=v_party)
            _personalise(rng, w, p, st)
        parties.append((kind, mem))
    return parties, session, dict(zip(kinds, p_day.round(4).tolist()))


# --------------------------------------------------------------------------- waiter
@dataclass(frozen=True)
class WaiterWorld:
    """A waiter robot on a table offering chocolate (robot at the origin, facing +x).

    One actor walks ``n`` times (``n_days`` sessions), half of the walks to the table to take a
    chocolate (standing ``take_d`` from the robot, reaching over the table; the robot's camera
    sees it taken ``take_delay_s`` after the actor stops), the other half past it. The passes
    are of three kinds: a fraction ``difficult_pass_fraction`` walks up as close as a taker
    (``difficult_pass_d``), slows to ``difficult_slow`` of the pace, looks at the robot
    (a glance at the chocolate) and goes on - the paper's "difficult sequences in which people
    approach the robot just to pass by it", where distance alone fails; of the others a
    fraction ``close_pass_fraction`` comes within ``close_pass_d``, the rest within
    ``far_pass_d``. Walks start ``start_d`` away at a bearing within +-``start_bearing_deg``,
    one every ``walk_every_s``. The actor's style: ``speed`` (m/s, with per-walk sd
    ``speed_walk_sd``); walking to take, the pace varies by a factor ~U(``take_speed``) (a
    hurried grab or a leisurely look) and the side of the table taken by
    ~N(0, ``take_side_sd_rad``) around the line from the start; ``look_take`` / ``look_pass``
    (Beta of the propensity to look at the robot), ``glance_rad`` (amplitude scale of glances
    away).
    """

    n_days: int = 3
    day_start_s: float = 10 * 3600.0
    walk_every_s: float = 30.0
    start_d: tuple = (4.5, 5.5)
    start_bearing_deg: float = 45.0
    take_d: tuple = (0.5, 0.85)
    take_speed: tuple = (0.75, 1.15)
    take_side_sd_rad: float = 0.45
    difficult_pass_fraction: float = 0.6
    difficult_pass_d: tuple = (0.5, 0.9)
    difficult_slow: tuple = (0.55, 0.85)
    take_delay_s: tuple = (0.6, 1.5)
    take_stand_s: tuple = (1.5, 3.0)
    close_pass_fraction: float = 0.5
    close_pass_d: tuple = (1.0, 1.5)
    far_pass_d: tuple = (1.5, 3.2)
    speed: float = 1.25
    speed_walk_sd: float = 0.08
    look_take: tuple = (6.0, 2.5)
    look_pass: tuple = (2.0, 5.0)
    glance_rad: float = 1.0
    wall_x: float = 0.35
    sensor: Sensor = Sensor(x_m=0.0, y_m=0.35, height_m=1.1, pitch_rad=8 * DEG,
                            fov_deg=120.0, min_range_m=0.3, max_range_m=5.5)


def _actor_person(rng, x0, y0, yaw0, start, v, style):
    return Person(x0=x0, y0=y0, yaw0=yaw0, v0=v, start_s=start, tau_v=style["tau_v"],
                  a_max=style["a_max"], decel=style["decel"], tau_torso=style["tau_torso"],
                  tau_head=style["tau_head"], t_fix=style["t_fix"] * rng.uniform(0.9, 1.1))


def _glance(g, scale):
    a, t, p, aw = g
    return (a, t, p, aw * scale)


def _approach_or_pass(rng, interact, *, start_xy, v, style, look_ab_take, look_ab_pass,
                      take_d, take_delay, take_stand, pass_d, lateral_pref=0.0, exit_xy,
                      side_sd=0.15, slow=None):
    """Legs of one walk toward the waiter robot at the origin: take a chocolate, or pass it
    (``slow``: (min, max) fraction of the pace near the robot, a pass that slows down and
    looks at it)."""
    x0, y0 = start_xy
    gs = style["glance"]
    if interact:
        look = _beta(rng, look_ab_take)
        g = _glance(_gaze(0.95 - look, look, 0, 0.05), gs)
        d = rng.uniform(*take_d)
        a = float(np.clip(np.arctan2(y0, x0) * 0.3 + rng.normal(lateral_pref, side_sd),
                          -0.6, 0.6))    # (in front of the robot, in the camera's view)
        sx, sy = d * np.cos(a), d * np.sin(a)
        legs = [Leg(sx, sy, v, stop=True, dwell=rng.uniform(*take_stand),
                    face=np.arctan2(-sy, -sx) + rng.normal(0, 0.1),
                    gaze=_glance(_gaze(0.2, 0.7, 0, 0.1), gs),
                    event_delay=rng.uniform(*take_delay))]
        legs.append(Leg(exit_xy[0] * 0.5 + 1.0, exit_xy[1] * 0.5, v, r_pass=0.8,
                        gaze=_glance(_gaze(0.85, 0.05, 0, 0.1), gs)))
        legs.append(Leg(*exit_xy, v, gaze=_glance(_gaze(0.85, 0.05, 0, 0.1), gs)))
        return legs, "interact"
    look = _beta(rng, look_ab_pass)
    g = _glance(_gaze(0.9 - look, look, 0, 0.1), gs)
    d = rng.uniform(*pass_d)
    # the closest point of the pass, on the far side of the start-exit line
    mid = np.array([(x0 + exit_xy[0]) / 2, (y0 + exit_xy[1]) / 2])
    ang = np.arctan2(mid[1], mid[0]) + rng.normal(0, 0.25)
    cx, cy = d * np.cos(ang), d * np.sin(ang)
    if slow is None:
        return [Leg(cx, cy, v, r_pass=0.35, gaze=g), Leg(*exit_xy, v, gaze=g)], "pass"
    # slows down on the way in, looks at the robot (the chocolate), and walks on
    look_c = min(0.85, look + rng.uniform(0.2, 0.5))
    g_c = _glance(_gaze(0.9 - look_c, look_c, 0, 0.1), gs)
    vs = v * rng.uniform(*slow)
    ax, ay = 0.5 * (x0 + cx), 0.5 * (y0 + cy)
    legs = [Leg(ax, ay, v, r_pass=0.6, gaze=g), Leg(cx, cy, vs, r_pass=0.3, gaze=g_c),
            Leg(*exit_xy, v, gaze=g)]
    return legs, "pass"


def plan_waiter(w: WaiterWorld, rng, n: int):
    """Plans of the actor's ``n`` walks (half interacting, in random order within each day)."""
    style = {"tau_v": 0.6, "a_max": 1.3, "decel": 0.65, "tau_torso": 0.35, "tau_head": 0.14,
             "t_fix": 0.8, "glance": w.glance_rad}
    labels = np.r_[np.ones(n // 2, bool), np.zeros(n - n // 2, bool)]
    days = np.sort(np.arange(n) % w.n_days)
    out = []
    slot = np.zeros(w.n_days, int)
    order = rng.permutation(n)
    for i in range(n):
        interact = bool(labels[order[i]])
        d = int(days[i])
        start = slot[d] * w.walk_every_s + rng.uniform(0, 3)
        slot[d] += 1
        r0 = rng.uniform(*w.start_d)
        b0 = rng.uniform(-w.start_bearing_deg, w.start_bearing_deg) * DEG
        x0, y0 = r0 * np.cos(b0), r0 * np.sin(b0)
        be = -np.sign(b0) * rng.uniform(60, 80) * DEG
        exit_xy = (6.5 * np.cos(be) + 1.0, 6.5 * np.sin(be))
        v = max(0.6, w.speed + rng.normal(0, w.speed_walk_sd))
        yaw0 = np.arctan2(-y0, -x0) + rng.normal(0, 0.3)
        p = _actor_person(rng, x0, y0, yaw0, start, v, style)
        difficult = rng.random() < w.difficult_pass_fraction
        close = rng.random() < w.close_pass_fraction
        pass_d = (w.difficult_pass_d if difficult else
                  w.close_pass_d if close else w.far_pass_d)
        if interact:
            v = v * rng.uniform(*w.take_speed)
        p.legs, kind = _approach_or_pass(
            rng, interact, start_xy=(x0, y0), v=v, style=style, look_ab_take=w.look_take,
            look_ab_pass=w.look_pass, take_d=w.take_d, take_delay=w.take_delay_s,
            take_stand=w.take_stand_s, pass_d=pass_d, exit_xy=exit_xy,
            side_sd=w.take_side_sd_rad, slow=w.difficult_slow if difficult else None)
        out.append((d, p, kind, None))
    return out


# --------------------------------------------------------------------------- info
@dataclass(frozen=True)
class InfoWorld:
    """An information robot at the end of a U-shaped corridor (robot at the origin, +x).

    The last leg of the corridor runs toward the robot from the corner at ``corner_x``; the
    corridor turns left (+y) at ``exit_x`` just before the robot, so participants cannot be
    seen before the corner (tracks begin there). Each of ``n_participants`` walks 6 times:
    ``interact_per_participant`` walks to the robot and touches its head (the event, ``touch
    _delay_s`` after stopping ``touch_d`` away), the others walk on past it. Each participant
    has a personal style drawn once: speed ~ N(``speed_mean``, ``speed_sd``) m/s, head-motion
    amplitude (glance scale ~ U(``glance_range``)), lateral path preference ~ N(0,
    ``lateral_sd``) m, and their own looking propensities. Walking up to the robot, people
    slow to ``approach_slow`` of their pace and stop gently (deceleration ~U(``approach_decel``)
    m/s^2), then reach for the head. The approach model is the corridor's own
    (:func:`_info_walk`): each participant has an approach style - walking straight down the
    corridor's middle, or hugging one wall and crossing over at the end
    (``approach_styles``) - and walks up to the robot at a pace varying by
    ~U(``approach_slow``), from a side ~N(lateral preference, ``touch_side_sd_rad``). The
    walks past turn left into the exit at ``exit_x``; a fraction ``pass_near_fraction`` first
    walks up to the robot as close as a toucher (``pass_near_d``, the inner corner of the
    turn), slowing to ``pass_near_slow`` of the pace and looking at it (curious, but no time),
    and turns away. Passing walkers keep the participant's pace (x ~U(``pass_speed``)). The
    corner is 5.4-6.3 m from the robot: participants see it from there, and the head sensor
    tracks up to ``sensor.max_range_m``.
    """

    n_participants: int = 12
    interact_per_participant: int = 3
    day_start_s: float = 14 * 3600.0
    walk_every_s: float = 40.0
    corner_x: tuple = (5.4, 6.3)
    corner_y: float = -0.9
    exit_x: tuple = (1.2, 2.2)
    exit_y: float = 4.5
    touch_d: tuple = (0.45, 0.8)
    touch_side_sd_rad: float = 0.35
    touch_delay_s: tuple = (1.0, 2.0)
    touch_stand_s: tuple = (2.0, 3.5)
    approach_slow: tuple = (0.7, 1.05)
    approach_styles: dict = field(default_factory=lambda: {"straight": 0.6, "wall": 0.4})
    pass_near_fraction: float = 0.6
    pass_near_d: tuple = (0.45, 0.9)
    pass_near_slow: tuple = (0.6, 0.9)
    pass_speed: tuple = (0.92, 1.08)
    approach_decel: tuple = (0.3, 0.5)
    speed_mean: float = 1.3
    speed_sd: float = 0.15
    glance_range: tuple = (0.3, 2.0)
    lateral_sd: float = 0.3
    wall_x: float = 0.3
    sensor: Sensor = Sensor(x_m=0.0, y_m=0.0, height_m=1.3, pitch_rad=0.0, fov_deg=75.0,
                            min_range_m=0.35, max_range_m=6.8)


def _info_walk(rng, w, interact, *, x0, y0, v, style, lat, wall_side, look_take, look_pass):
    """Legs of one walk down the info robot's corridor (after the corner at ``(x0, y0)``):
    touch the robot's head, or turn left into the exit before it.

    ``lat``: the participant's lateral preference (m); ``wall_side``: 0 for a walk down the
    middle, +-1 for one hugging the left / right wall and crossing over near the robot.
    """
    gs = style["glance"]
    ex = rng.uniform(*w.exit_x)
    lane = lat + wall_side * rng.uniform(0.4, 0.7) + rng.normal(0, 0.1)
    first = Leg(x0 - 1.3, lane, v, r_pass=0.9,
                gaze=_glance(_gaze(0.7, 0.25, 0, 0.05), gs))
    g_exit = _glance(_gaze(0.85, 0.05, 0, 0.1), gs)
    if interact:
        look = _beta(rng, look_take)
        g = _glance(_gaze(0.95 - look, look, 0, 0.05), gs)
        d = rng.uniform(*w.touch_d)
        a = float(np.clip(rng.normal(np.arctan2(lane, 2.5) * 0.5, w.touch_side_sd_rad),
                          -0.45, 0.45))            # within the head sensor's view
        sx, sy = d * np.cos(a), d * np.sin(a)
        va = v * rng.uniform(*w.approach_slow)
        mid = Leg(0.5 * (x0 - 1.3 + sx) + 0.3, 0.5 * (lane + sy), va, r_pass=0.7, gaze=g)
        # walking up to a robot: stopping gently, then reaching for its head (stop + reach:
        # touch_delay_s after standing still)
        touch = Leg(sx, sy, va, stop=True, dwell=rng.uniform(*w.touch_stand_s),
                    face=np.arctan2(-sy, -sx) + rng.normal(0, 0.1),
                    gaze=_glance(_gaze(0.2, 0.7, 0, 0.1), gs),
                    event_delay=rng.uniform(*w.touch_delay_s))
        return [first, mid, touch, Leg(ex, 1.2, v, r_pass=0.6, gaze=g_exit),
                Leg(ex, w.exit_y, v, gaze=g_exit)], "interact"
    look = _beta(rng, look_pass)
    vp = v * rng.uniform(*w.pass_speed)
    first.speed = vp
    if rng.random() < w.pass_near_fraction:
        # curious: walks up to the robot as close as a toucher, slowing and looking at it,
        # then turns away into the exit (the inner corner of the turn)
        look_c = min(0.85, look + rng.uniform(0.2, 0.5))
        g = _glance(_gaze(0.9 - look_c, look_c, 0, 0.1), gs)
        d = rng.uniform(*w.pass_near_d)
        a = rng.uniform(0.1, 0.75)                 # toward the exit side (+y)
        cx, cy = max(d * np.cos(a), w.wall_x + 0.15), d * np.sin(a)
        vs = vp * rng.uniform(*w.pass_near_slow)
        legs = [first, Leg(0.5 * (x0 - 1.3 + cx) + 0.3, 0.5 * (lane + cy), vs, r_pass=0.7,
                           gaze=g),
                Leg(cx, cy, vs, r_pass=0.3, gaze=g), Leg(ex, 1.4, vp, r_pass=0.6, gaze=g_exit),
                Leg(ex, w.exit_y, vp, gaze=g_exit)]
        return legs, "pass"
    g = _glance(_gaze(0.9 - look, look, 0, 0.1), style["glance"])
    legs = [first, Leg(ex + rng.uniform(0.2, 0.6), lane * 0.5 + rng.uniform(0.0, 0.5), vp,
                       r_pass=0.9, gaze=g),
            Leg(ex, w.exit_y, vp, gaze=g)]
    return legs, "pass"


def plan_info(w: InfoWorld, rng, n_participants: int):
    """Plans of every participant's 6 walks (order of interacting / not shuffled per person)."""
    out = []
    k = 0
    per = 2 * w.interact_per_participant
    ks = list(w.approach_styles)
    pst = np.array([w.approach_styles[c] for c in ks], float)
    for pid in range(n_participants):
        style = {"tau_v": rng.uniform(0.45, 0.8), "a_max": rng.uniform(1.0, 1.5),
                 "decel": rng.uniform(0.45, 0.8), "tau_torso": rng.uniform(0.25, 0.5),
                 "tau_head": rng.uniform(0.1, 0.22), "t_fix": rng.uniform(0.5, 1.5),
                 "glance": rng.uniform(*w.glance_range)}
        v_p = float(np.clip(rng.normal(w.speed_mean, w.speed_sd), 0.8, 1.9))
        lat = rng.normal(0, w.lateral_sd)
        look_take = (rng.uniform(3, 8), rng.uniform(1.5, 3))
        look_pass = (rng.uniform(1, 3), rng.uniform(4, 9))
        wall = ks[int(rng.choice(len(ks), p=pst / pst.sum()))] == "wall"
        acts = rng.permutation(np.r_[np.ones(w.interact_per_participant, bool),
                                     np.zeros(per - w.interact_per_participant, bool)])
        for interact in acts:
            start = k * w.walk_every_s + rng.uniform(0, 3)
            k += 1
            x0 = rng.uniform(*w.corner_x)
            y0 = w.corner_y + rng.normal(0, 0.15)
            v = max(0.6, v_p + rng.normal(0, 0.06))
            yaw0 = np.pi - rng.uniform(0.3, 0.7)  # finishing the turn at the corner
            p = _actor_person(rng, x0, y0, yaw0, start, v * 0.85, style)
            if interact:
                p.decel = min(p.decel, rng.uniform(*w.approach_decel))
            side = (1.0 if rng.random() < 0.5 else -1.0) if wall else 0.0
            p.legs, kind = _info_walk(rng, w, bool(interact), x0=x0, y0=y0, v=v, style=style,
                                      lat=lat, wall_side=side, look_take=look_take,
                                      look_pass=look_pass)
            out.append((pid, p, kind, None))
    return out
