"""Every simulator assumption does what its description says: moved to one end of its range
(the other settings at their defaults, the same seed and size), it moves a statistic of the
simulated tracks that its description names, in the stated direction. One test per
assumption; each compares the moved world with the default world."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent.simulate import assumptions as asm
from intent.simulate import scenario_noise, simulate

pytestmark = pytest.mark.slow

#: sizes: the coffee room at 90 sequences, the robots at their paper sizes' scale
SIZES = {"coffee": 90, "waiter": 80, "info": 48}
RATE_HZ = 30.0          # the simulator's own rate


def _sim(scenario: str, values: dict):
    w = asm.worlds_with(values)
    return simulate(scenario, seed=4, n_sequences=SIZES[scenario], rate_hz=RATE_HZ,
                    world=w[scenario], noise=scenario_noise(scenario, w["tracker"]))


def _tracks(sim) -> pd.DataFrame:
    """The tracks with each row's truth (party kind, intent) and its distance (m) and speed
    (m/s, over 0.5 s) to the robot."""
    t = sim.tracks.sort_values(["track_id", "t"]).reset_index(drop=True)
    truth = sim.truth.drop_duplicates("track_id").set_index("track_id")
    t = t.join(truth[["party_kind", "true_intent", "party_id"]], on="track_id")
    t["d"] = np.hypot(t["x"], t["y"])
    g = t.groupby("track_id")
    k = int(0.5 * RATE_HZ)
    dx, dy, dt = (g["x"].diff(k), g["y"].diff(k), g["t"].diff(k))
    t["speed"] = np.hypot(dx, dy) / dt
    return t


def _per_track(t: pd.DataFrame, mask, fn) -> pd.Series:
    return t[mask].groupby("track_id").apply(fn, include_groups=False)


def _min_d(kind):
    def stat(t):
        return float(_per_track(t, t["party_kind"] == kind, lambda g: g["d"].min()).median())
    return stat


def _companion_min_d(t):
    m = (t["party_kind"] == "user_pair") & (t["true_intent"] != "interact")
    return float(_per_track(t, m, lambda g: g["d"].min()).median())


def _mingler_time_inside_1m(t):
    """The share of the minglers' samples within 1 m (their brushes past the machine: a track
    that walks in from the corridor may pass within 1 m once whatever it does there)."""
    m = t["party_kind"] == "mingle"
    return float((t.loc[m, "d"] <= 1.0).mean())


def _users(t):
    return t["true_intent"] == "interact"


def _user_standing_d(t):
    m = _users(t) & (t["d"] < 1.3) & (t["speed"] < 0.2)
    return float(_per_track(t, m, lambda g: g["d"].median()).median())


def _user_time_within_1m(t):
    return float(_per_track(t, _users(t), lambda g: (g["d"] <= 1.0).sum() / RATE_HZ).median())


def _user_head_off_bearing(t):
    """Mean angle (rad) between a user's head and the bearing to the robot, 1.5-3 m away."""
    m = _users(t) & t["d"].between(1.5, 3.0)
    off = np.angle(np.exp(1j * (t["head_yaw"] - np.arctan2(-t["y"], -t["x"]))))
    return float(np.abs(off[m]).mean())


def _turn_away_still_time(t):
    """Median over the people who walk up and turn away of their time (s) standing still
    (under 0.2 m/s) within 2.5 m of the robot."""
    m = t["party_kind"] == "change"
    return float(_per_track(t, m, lambda g: ((g["speed"] < 0.2) & (g["d"] < 2.5)).sum()
                            / RATE_HZ).median())


def _passer_slowest(t):
    m = (t["party_kind"] == "passer") & (t["d"] < 3.5)
    return float(_per_track(t, m, lambda g: g["speed"].min()).median())


def _walking_speed(t):
    return float(t.loc[t["speed"] > 0.5, "speed"].median())


def _user_turn_distance(t):
    """Median over users of their distance (m) where they first walk toward the robot
    (heading within 30 degrees of the bearing to it, over 1 m/s): a user who turns off the
    corridor farther from the machine starts toward it from farther away."""
    k = int(0.5 * RATE_HZ)
    g = t.groupby("track_id")
    head = np.arctan2(g["y"].diff(k), g["x"].diff(k))
    off = np.abs(np.angle(np.exp(1j * (head - np.arctan2(-t["y"], -t["x"])))))
    toward = _users(t) & (off < np.radians(30)) & (t["speed"] > 1.0)
    return float(t[toward].groupby("track_id")["d"].first().median())


def _near_pass_share(t):
    m = t["true_intent"] == "pass"
    return float((_per_track(t, m, lambda g: g["d"].min()) < 1.5).mean())


def _near_pass_slowest(t):
    closest = _per_track(t, t["true_intent"] == "pass", lambda g: g["d"].min())
    near = closest.index[closest < 1.5]
    m = t["track_id"].isin(near) & (t["d"] < 2.5)
    return float(_per_track(t, m, lambda g: g["speed"].min()).median())


def _delay_from_stop_to_event(sim):
    """Median over the events of the time (s) from the person's stop (speed < 0.2 m/s within
    1.5 m, the last such start before the event) to the event."""
    t = _tracks(sim)
    out = []
    for tid, te in sim.events.itertuples(index=False):
        g = t[(t["track_id"] == tid) & (t["t"] <= te)]
        still = (g["speed"] < 0.2) & (g["d"] < 1.5)
        if not still.any():
            continue
        moving = g.loc[~still, "t"]
        t_stop = g.loc[still & (g["t"] > (moving.max() if len(moving) else -np.inf)), "t"]
        if len(t_stop):
            out.append(te - t_stop.min())
    return float(np.median(out))


def _jitter_far(t):
    far = t[t["d"] > 2.5]
    return float(far.groupby("track_id")["x"].diff().diff().std())


def _flips_per_sample(t):
    jump = np.abs(np.angle(np.exp(1j * t.groupby("track_id")["torso_yaw"].diff())))
    return float((jump > 2.5).mean())


def _tracks_per_person(sim):
    return sim.tracks["track_id"].nunique() / sim.truth["person_id"].nunique()


#: assumption -> (scenario, moved value, statistic of the tracks (or of the simulation),
#: reads the simulation, expected sign of moved - default, extra settings of both worlds)
CASES = {
    "coffee_mingler_min_d": ("coffee", 0.6, _min_d("mingle"), False, -1,
                             {"coffee_brush_fraction": 0.0}),
    "coffee_chatter_min_d": ("coffee", 0.7, _min_d("chat"), False, -1, {}),
    "coffee_companion_min_d": ("coffee", 0.7, _companion_min_d, False, -1, {}),
    "coffee_brush_fraction": ("coffee", 0.5, _mingler_time_inside_1m, False, +1, {}),
    "coffee_user_spot_far": ("coffee", 0.9, _user_standing_d, False, +1, {}),
    "coffee_stay_min": ("coffee", 8.0, _user_time_within_1m, False, -1, {}),
    "coffee_no_look_fraction": ("coffee", 0.5, _user_head_off_bearing, False, +1, {}),
    "coffee_passer_check": ("coffee", 0.4, _passer_slowest, False, -1, {}),
    "coffee_walking_speed": ("coffee", 1.2, _walking_speed, False, -1, {}),
    "coffee_turn_away_stop": ("coffee", 8.5, _turn_away_still_time, False, +1, {}),
    "coffee_turn_far": ("coffee", 3.5, _user_turn_distance, False, +1, {}),
    "waiter_difficult_fraction": ("waiter", 0.2, _near_pass_share, False, -1, {}),
    "waiter_difficult_slow": ("waiter", 0.8, _near_pass_slowest, False, +1, {}),
    "waiter_take_delay": ("waiter", 1.2, _delay_from_stop_to_event, True, +1, {}),
    "info_pass_near_fraction": ("info", 0.2, _near_pass_share, False, -1, {}),
    "info_touch_delay": ("info", 1.5, _delay_from_stop_to_event, True, +1, {}),
    "info_pass_near_slow": ("info", 0.85, _near_pass_slowest, False, +1, {}),
    "tracker_noise_slope": ("waiter", 0.012, _jitter_far, False, +1, {}),
    "tracker_id_switch_rate": ("coffee", 0.01, _tracks_per_person, True, +1, {}),
    "tracker_flip_rate": ("waiter", 0.05, _flips_per_sample, False, +1, {}),
    "tracker_close_switch_rate": ("coffee", 0.05, _tracks_per_person, True, +1, {}),
}


def test_every_assumption_has_a_direction_test():
    assert set(CASES) == set(asm.BY_NAME)


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_assumption_moves_its_statistic_the_stated_way(name):
    scenario, value, stat, whole, sign, extra = CASES[name]
    a = asm.BY_NAME[name]
    assert a.low <= value <= a.high and value != a.default, (name, a.low, a.high)
    read = (lambda s: stat(s)) if whole else (lambda s: stat(_tracks(s)))
    base = read(_sim(scenario, extra))
    moved = read(_sim(scenario, {**extra, name: value}))
    assert np.isfinite(base) and np.isfinite(moved), (name, base, moved)
    assert np.sign(moved - base) == sign, (name, a.default, value, base, moved)
