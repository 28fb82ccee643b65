"""The waiter and the information robot (paper, sec. 4.2): their worlds and the plans of
their participants (:func:`plan_waiter`, :func:`plan_info`)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._coffee_world import DEG, beta_draw, gaze_weights
from ._engine import Leg, Person
from ._tracker import Sensor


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
        look = beta_draw(rng, look_ab_take)
        g = _glance(gaze_weights(0.95 - look, look, 0, 0.05), gs)
        d = rng.uniform(*take_d)
        a = float(np.clip(np.arctan2(y0, x0) * 0.3 + rng.normal(lateral_pref, side_sd),
                          -0.6, 0.6))    # (in front of the robot, in the camera's view)
        sx, sy = d * np.cos(a), d * np.sin(a)
        legs = [Leg(sx, sy, v, stop=True, dwell=rng.uniform(*take_stand),
                    face=np.arctan2(-sy, -sx) + rng.normal(0, 0.1),
                    gaze=_glance(gaze_weights(0.2, 0.7, 0, 0.1), gs),
                    event_delay=rng.uniform(*take_delay))]
        legs.append(Leg(exit_xy[0] * 0.5 + 1.0, exit_xy[1] * 0.5, v, r_pass=0.8,
                        gaze=_glance(gaze_weights(0.85, 0.05, 0, 0.1), gs)))
        legs.append(Leg(*exit_xy, v, gaze=_glance(gaze_weights(0.85, 0.05, 0, 0.1), gs)))
        return legs, "interact"
    look = beta_draw(rng, look_ab_pass)
    g = _glance(gaze_weights(0.9 - look, look, 0, 0.1), gs)
    d = rng.uniform(*pass_d)
    # the closest point of the pass, on the far side of the start-exit line
    mid = np.array([(x0 + exit_xy[0]) / 2, (y0 + exit_xy[1]) / 2])
    ang = np.arctan2(mid[1], mid[0]) + rng.normal(0, 0.25)
    cx, cy = d * np.cos(ang), d * np.sin(ang)
    if slow is None:
        return [Leg(cx, cy, v, r_pass=0.35, gaze=g), Leg(*exit_xy, v, gaze=g)], "pass"
    # slows down on the way in, looks at the robot (the chocolate), and walks on
    look_c = min(0.85, look + rng.uniform(0.2, 0.5))
    g_c = _glance(gaze_weights(0.9 - look_c, look_c, 0, 0.1), gs)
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
                gaze=_glance(gaze_weights(0.7, 0.25, 0, 0.05), gs))
    g_exit = _glance(gaze_weights(0.85, 0.05, 0, 0.1), gs)
    if interact:
        look = beta_draw(rng, look_take)
        g = _glance(gaze_weights(0.95 - look, look, 0, 0.05), gs)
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
                    gaze=_glance(gaze_weights(0.2, 0.7, 0, 0.1), gs),
                    event_delay=rng.uniform(*w.touch_delay_s))
        return [first, mid, touch, Leg(ex, 1.2, v, r_pass=0.6, gaze=g_exit),
                Leg(ex, w.exit_y, v, gaze=g_exit)], "interact"
    look = beta_draw(rng, look_pass)
    vp = v * rng.uniform(*w.pass_speed)
    first.speed = vp
    if rng.random() < w.pass_near_fraction:
        # curious: walks up to the robot as close as a toucher, slowing and looking at it,
        # then turns away into the exit (the inner corner of the turn)
        look_c = min(0.85, look + rng.uniform(0.2, 0.5))
        g = _glance(gaze_weights(0.9 - look_c, look_c, 0, 0.1), gs)
        d = rng.uniform(*w.pass_near_d)
        a = rng.uniform(0.1, 0.75)                 # toward the exit side (+y)
        cx, cy = max(d * np.cos(a), w.wall_x + 0.15), d * np.sin(a)
        vs = vp * rng.uniform(*w.pass_near_slow)
        legs = [first, Leg(0.5 * (x0 - 1.3 + cx) + 0.3, 0.5 * (lane + cy), vs, r_pass=0.7,
                           gaze=g),
                Leg(cx, cy, vs, r_pass=0.3, gaze=g), Leg(ex, 1.4, vp, r_pass=0.6, gaze=g_exit),
                Leg(ex, w.exit_y, vp, gaze=g_exit)]
        return legs, "pass"
    g = _glance(gaze_weights(0.9 - look, look, 0, 0.1), style["glance"])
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
