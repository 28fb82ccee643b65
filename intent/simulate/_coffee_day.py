"""The coffee-break day: the kinds of people (users, companions, passers, chatters, ...) and
:func:`plan_coffee_day`, which turns a :class:`CoffeeWorld` into a list of
:class:`~._engine.Person` plans plus the ground truth per person."""
from __future__ import annotations

import numpy as np

from ._coffee_world import (DEG, CoffeeWorld, beta_draw, corridor_entry, corridor_exit_legs, gaze_weights, MachineBookings,
                            new_person)
from ._engine import Leg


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
        entry = corridor_entry(rng, w)
    side, lane, (x0, y0), yaw0 = entry
    v0 = None
    if where == "door":
        x0, y0 = w.door_xy[0] + rng.normal(0, 0.2), side * w.door_xy[1]
        yaw0 = np.arctan2(-y0, -x0) + rng.normal(0, 0.2)
    elif where == "table":
        x0, y0, yaw0 = _table_seat(rng, w)
        v0 = 0.1
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    if v0 is not None:
        p.v0 = v0
    no_look = rng.random() < w.no_look_fraction if looks is None else not looks
    look = beta_draw(rng, w.look_other if no_look else w.look_user)
    g_app = gaze_weights(1 - look - 0.05, look, 0, 0.05)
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
                        gaze=gaze_weights(0.4, 0.3, 0, 0.3)))
        t_arr += 4.0
    g_stand = gaze_weights(0.25, 0.55, 0, 0.2)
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
                            face=np.arctan2(-qy, -qx), gaze=gaze_weights(0.3, 0.5, 0, 0.2)))
            legs += corridor_exit_legs(rng, w, (qx, qy), v, side, gaze_weights(0.85, 0.05, 0, 0.1))
            p.legs = legs
            return [(p, kind, np.nan)]
        legs.append(Leg(qx, qy, v, stop=True, dwell=0.0, release=begin - start - 1.0,
                        face=np.arctan2(-qy, -qx), gaze=gaze_weights(0.3, 0.45, 0, 0.25)))
    machine.commit(begin, use_s)
    if companion or rng.random() < w.user_turned_fraction:
        # talking to a colleague or looking into the room while the machine works
        face = face + side * rng.uniform(0.5, 1.2)
        g_stand = gaze_weights(0.3, 0.3, 0, 0.4)
    legs.append(Leg(mx, my, v * 0.9, stop=True, dwell=use_s, face=face, gaze=g_stand,
                    event_delay=rng.uniform(*w.press_delay_s)))
    legs += corridor_exit_legs(rng, w, (mx, my), v, side, gaze_weights(0.8, 0.05, 0, 0.15))
    p.legs = legs
    return [(p, kind, begin)]


def _companion(rng, w, start, entry, friend):
    """Keeps a machine user company beside the machine without taking a coffee."""
    fp, _, begin = friend
    side, lane, (x0, y0), yaw0 = entry
    p, v = new_person(rng, w, x0, y0, yaw0, start, speed=fp.v0)
    d, a = rng.uniform(*w.companion_d), side * rng.uniform(0.5, 1.2)
    sx, sy = max(d * np.cos(a), w.wall_x + 0.1), d * np.sin(a)
    machine_leg = next((g for g in fp.legs if np.isfinite(g.event_delay)), None)
    if machine_leg is None:          # the friend gave up queuing: leave with them
        machine_leg = fp.legs[1]
        end = 8.0
    else:
        end = begin - fp.start_s + machine_leg.dwell + 1.0
    legs = [Leg(lane - 0.2, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=gaze_weights(0.6, 0.35, 0, 0.05)),
            Leg(sx, sy, v, stop=True, dwell=0.0, release=end + fp.start_s - start,
                face=np.arctan2(-sy, -sx) + rng.normal(0, 0.4),
                gaze=gaze_weights(0.2, 0.35, 0.3, 0.15), poi=(machine_leg.x, machine_leg.y))]
    legs += corridor_exit_legs(rng, w, (sx, sy), v, side, gaze_weights(0.8, 0.05, 0, 0.15))
    p.legs = legs
    return [(p, "linger", np.nan)]


def _passer(rng, w, start, pair=False):
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    v = float(np.clip(rng.normal(w.speed_mean, w.speed_sd), *w.speed_clip))
    out = []
    offsets = (-0.32, 0.32) if pair else (0.0,)
    for off in offsets:
        look = beta_draw(rng, w.look_other)
        away = 0.35 if pair else 0.08
        g = gaze_weights(1 - look - away, look, 0, away)
        p, _ = new_person(rng, w, x0 + off, y0, yaw0, start, speed=v * rng.uniform(0.98, 1.02))
        mid = lane + off + rng.normal(0, 0.15)
        vm, gm = v, g
        if not pair and rng.random() < w.passer_check_fraction:
            # slows down and looks at the machine (is there a queue?), walks on
            vm, gm = v * rng.uniform(0.6, 0.85), gaze_weights(0.45, 0.45, 0, 0.1)
            mid -= rng.uniform(0.0, 0.5)
        p.legs = [Leg(mid, side * rng.uniform(1.0, 2.5), v, r_pass=1.0, gaze=g),
                  Leg(mid, -side * rng.uniform(-0.5, 0.5), vm, r_pass=1.0, gaze=gm),
                  Leg(mid + rng.normal(0, 0.2), -side * (w.corridor_end_y + 0.5), v, gaze=g)]
        if pair:
            p.gait_m = 0.015
        out.append((p, "pass", np.nan))
    return out


def _tap(rng, w, start):
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    fridge = rng.random() < 0.45
    tx, ty = w.fridge_xy if fridge else w.tap_xy
    spot = (tx - rng.uniform(0.0, 0.2), ty - np.sign(ty) * rng.uniform(0.3, 0.45))
    face = np.arctan2(ty - spot[1], tx - spot[0])
    look = beta_draw(rng, (2.0, 8.0))
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=gaze_weights(0.5 - look / 2, look, 0.4, 0.1), poi=(tx, ty))]
    if rng.random() < w.tap_via_machine_fraction:
        a = rng.uniform(-0.6, 0.6)
        d = rng.uniform(0.7, 1.1)
        legs.append(Leg(d * np.cos(a), d * np.sin(a), v * 0.8, r_pass=0.5,
                        gaze=gaze_weights(0.5, 0.3, 0.2, 0.0), poi=(tx, ty)))
    legs.append(Leg(*spot, v, stop=True, dwell=rng.uniform(*w.tap_s), face=face,
                    gaze=gaze_weights(0.2, 0.1, 0.5, 0.2), poi=(tx, ty)))
    legs += corridor_exit_legs(rng, w, spot, v, side, gaze_weights(0.85, 0.05, 0, 0.1))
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
        g_chat = gaze_weights(0.15, 0.08, 0.55, 0.22)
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
        side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
        p, v = new_person(rng, w, x0, y0, yaw0, t_i)
        look = beta_draw(rng, w.look_other)
        legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                    gaze=gaze_weights(0.7 - look, look, 0.2, 0.1), poi=(cx, cy))]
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
                         face=face, gaze=gaze_weights(0.15, 0.15, 0.5, 0.2), poi=partner),
                     Leg(mx, my, v * 0.7, stop=True, dwell=use_s,
                         face=w.machine_face + rng.normal(0, w.machine_face_sd),
                         gaze=gaze_weights(0.25, 0.45, 0.15, 0.15), poi=partner,
                         event_delay=rng.uniform(*w.press_delay_s))]
            legs += corridor_exit_legs(rng, w, (mx, my), v, side, gaze_weights(0.8, 0.05, 0.05, 0.1))
            p.legs = legs
            out.append((p, "interact", begin))
            continue
        legs.append(Leg(sx, sy, v, stop=True, dwell=0.0, release=end - t_i + rng.uniform(0, 8),
                        face=face, gaze=g_chat, poi=partner))
        legs += corridor_exit_legs(rng, w, (sx, sy), v, side, gaze_weights(0.8, 0.05, 0.05, 0.1))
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
        side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
        p, v = new_person(rng, w, x0, y0, yaw0, start + rng.uniform(0, 15))
        look = beta_draw(rng, w.look_other)
        legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                    gaze=gaze_weights(0.8 - look, look, 0.1, 0.1))]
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
                g = gaze_weights(0.2, 0.4, 0.2, 0.2)
            else:
                face = np.arctan2(partner[1] - sy, partner[0] - sx) + rng.normal(0, 0.4)
                g = gaze_weights(0.15, 0.12, 0.5, 0.23)
            if k and rng.random() < w.mingle_brush_fraction:
                # on the way to the next spot, brushes past the machine without stopping
                bd, ba = rng.uniform(*w.mingle_brush_d), rng.uniform(-0.7, 0.7)
                legs.append(Leg(max(bd * np.cos(ba), w.wall_x + 0.15), bd * np.sin(ba),
                                0.7 * v, r_pass=0.35, gaze=gaze_weights(0.4, 0.4, 0.1, 0.1)))
            legs.append(Leg(sx, sy, 0.75 * v, stop=True, dwell=float(dk), face=face, gaze=g,
                            poi=partner))
            last = (sx, sy)
            if k == 0:
                spots0.append(last)
        legs += corridor_exit_legs(rng, w, last, v, side, gaze_weights(0.85, 0.05, 0, 0.1))
        p.legs = legs
        out.append((p, "linger", np.nan))
    return out


def _table(rng, w, start, machine):
    """Sits at the table; some then walk straight to the machine for a coffee."""
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    sx, sy, face = _table_seat(rng, w)
    sit = rng.uniform(*w.table_s)
    look = beta_draw(rng, w.look_other)
    legs = [Leg(lane - 0.4, -abs(rng.uniform(*w.turn_y)) - 0.5, v, r_pass=0.9,
                gaze=gaze_weights(0.85 - look, look, 0.1, 0.05), poi=w.table_xy),
            Leg(sx, sy, v, stop=True, dwell=sit, face=face, gaze=gaze_weights(0.2, 0.1, 0.45, 0.25),
                poi=w.table_xy)]
    kind, t_int = "linger", np.nan
    if rng.random() < w.table_then_coffee:
        path = abs(w.corridor_end_y - 2.5) + 3.0
        use_s = rng.uniform(*w.coffee_s)
        begin, _ = machine.plan(start + path / v + sit + 3.0, use_s)
        machine.commit(begin, use_s)
        lk = beta_draw(rng, w.look_user)
        mx, my = rng.uniform(*w.machine_spot_x), rng.normal(w.machine_spot_y,
                                                             w.machine_spot_y_sd)
        legs[-1].release = begin - start - 3.0
        legs.append(Leg(mx, my, v * 0.9, stop=True, dwell=use_s,
                        face=w.machine_face + rng.normal(0, w.machine_face_sd),
                        gaze=gaze_weights(0.9 - lk, lk, 0, 0.1),
                        event_delay=rng.uniform(*w.press_delay_s)))
        sx, sy = mx, my
        kind, t_int = "interact", begin
    legs += corridor_exit_legs(rng, w, (sx, sy), v, -1.0, gaze_weights(0.85, 0.05, 0, 0.1))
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
        g.gaze = gaze_weights(a, t * st["look"], poi, aw * st["away"])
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
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    look = beta_draw(rng, w.look_user)
    d, a = rng.uniform(*w.change_d), rng.normal(0, 0.4)
    sx, sy = d * np.cos(a), d * np.sin(a)
    legs = [Leg(lane - rng.uniform(0, 0.5), side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=gaze_weights(0.95 - look, look, 0, 0.05)),
            Leg(sx, sy, v, stop=True, dwell=rng.uniform(*w.change_s),
                face=np.arctan2(-sy, -sx) + rng.normal(0, 0.3), gaze=gaze_weights(0.3, 0.5, 0, 0.2))]
    legs += corridor_exit_legs(rng, w, (sx, sy), v, side, gaze_weights(0.85, 0.05, 0, 0.1))
    p.legs = legs
    return [(p, "change-mind", np.nan)]


def _cross(rng, w, start):
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    look = beta_draw(rng, w.look_other)
    g = gaze_weights(0.9 - look, look, 0, 0.1)
    d, a = rng.uniform(0.9, 1.8), rng.uniform(-0.5, 0.5)
    door = -side
    p.legs = [Leg(lane - 0.2, side * rng.uniform(*w.turn_y), v, r_pass=0.9, gaze=g),
              Leg(d * np.cos(a), d * np.sin(a), v, r_pass=0.7, gaze=g),
              Leg(rng.uniform(0.6, 1.0), door * (w.door_y + 2.0), v, gaze=g)]
    return [(p, "pass", np.nan)]


def _wait(rng, w, start, hot=0.0):
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    d, a = rng.uniform(1.1, 3.6), float(np.clip(rng.uniform(-0.9, 0.9) + hot, -1.2, 1.2))
    sx, sy = max(d * np.cos(a), w.wall_x + 0.2), d * np.sin(a)
    look = beta_draw(rng, w.look_other)
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=gaze_weights(0.9 - look, look, 0, 0.1)),
            Leg(sx, sy, v, stop=True, dwell=rng.uniform(*w.wait_s),
                face=rng.uniform(-np.pi, np.pi), gaze=gaze_weights(0.45, look, 0, 0.5))]
    legs += corridor_exit_legs(rng, w, (sx, sy), v, side, gaze_weights(0.85, 0.05, 0, 0.1))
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
    side, lane, (x0, y0), yaw0 = corridor_entry(rng, w)
    p, v = new_person(rng, w, x0, y0, yaw0, start)
    cx, cy, face = _counter_spot(rng, w)
    look = beta_draw(rng, w.look_other)
    legs = [Leg(lane - 0.3, side * rng.uniform(*w.turn_y), v, r_pass=0.9,
                gaze=gaze_weights(0.9 - look, look, 0, 0.1)),
            Leg(cx, cy, v, stop=True, dwell=rng.uniform(*w.counter_s), face=face,
                gaze=gaze_weights(0.45, 0.25, 0, 0.3))]
    legs += corridor_exit_legs(rng, w, (cx, cy), v, side, gaze_weights(0.85, 0.05, 0, 0.1))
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
    machine = MachineBookings()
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
            entry = corridor_entry(rng, w)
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
