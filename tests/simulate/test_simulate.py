"""The behavioural simulator: counts, behaviour statistics, determinism, Kinect round trip."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import intent
from intent.simulate import (CoffeeWorld, InfoWorld, Sensor, TrackerNoise, WaiterWorld,
                             simulate, write_kinect_json)
from intent.dataset import label_simulation

TRACK_COLUMNS = {"track_id", "t", "x", "y", "torso_yaw", "head_yaw", "scenario", "day"}


@pytest.fixture(scope="module")
def coffee():
    sim = simulate("coffee", seed=0, n_sequences=300)
    return sim, label_simulation(sim)


@pytest.fixture(scope="module")
def waiter():
    sim = simulate("waiter", seed=0)
    return sim, label_simulation(sim)


@pytest.fixture(scope="module")
def info():
    sim = simulate("info", seed=0)
    return sim, label_simulation(sim)


def _speed(samples: pd.DataFrame, lag: int = 5) -> pd.Series:
    """Speed (m/s) over ``lag`` samples (0.5 s at 10 Hz) within each sequence."""
    g = samples.groupby("sequence_id")
    dx = g["x"].diff(lag)
    dy = g["y"].diff(lag)
    dt = g["t"].diff(lag)
    return np.hypot(dx, dy) / dt


# ----------------------------------------------------------------------------- counts
def test_waiter_counts(waiter):
    sim, data = waiter
    assert data.n_sequences == 200
    assert data.sequences["label"].value_counts().to_dict() == {1: 100, 0: 100}
    assert sorted(data.sequences["day"].unique()) == [0, 1, 2]
    assert len(sim.events) == 100
    assert data.source == "SIMULATED waiter scenario, seed 0, n=200"
    # difficult passes come as close as the takers (0.5-0.9 m) without taking a chocolate
    dmin = _closest(data)
    neg = dmin[data.sequences.set_index("sequence_id")["label"].loc[dmin.index] == 0]
    assert (neg < 0.9).sum() >= 40
    assert ((neg > 0.9) & (neg < 1.6)).sum() >= 15


def _closest(data) -> pd.Series:
    """Closest approach to the robot (m) per sequence."""
    s = data.samples
    return np.hypot(s.x, s.y).groupby(s["sequence_id"]).min()


def _closest_auroc(data) -> float:
    from sklearn.metrics import roc_auc_score
    dmin = _closest(data)
    lab = data.sequences.set_index("sequence_id")["label"].loc[dmin.index]
    return float(roc_auc_score(lab, -dmin))


@pytest.mark.parametrize("name", ["waiter", "info"])
def test_difficult_passers_make_the_closest_approach_less_telling(name):
    """The parameter does what it says: the more of the walks past come as close as an
    interacting person, the lower the closest approach's AUROC. (No test pins that AUROC to
    a target: that would make a claim's outcome a requirement; report 00 lists the range.)"""
    field = "difficult_pass_fraction" if name == "waiter" else "pass_near_fraction"
    cls = WaiterWorld if name == "waiter" else InfoWorld
    auc = {f: _closest_auroc(label_simulation(simulate(name, seed=0, world=cls(**{field: f}))))
           for f in (0.0, 0.8)}
    assert auc[0.0] > auc[0.8] + 0.05


def test_info_counts(info):
    sim, data = info
    seq = data.sequences
    assert data.n_sequences == 72
    assert seq["label"].value_counts().to_dict() == {1: 36, 0: 36}
    assert seq["participant"].nunique() == 12
    per = seq.groupby("participant")["label"].agg(["size", "sum"])
    assert (per["size"] == 6).all() and (per["sum"] == 3).all()
    # tracks begin at the last corner, 5.2-6.5 m from the robot (within the head sensor's range)
    first = sim.tracks.groupby("track_id").first()
    assert np.hypot(first.x, first.y).median() == pytest.approx(5.85, abs=0.6)
    # walking up, stopping gently and reaching for the head takes time: a touch sequence
    # (within the 4 m social radius) lasts about 5 s, a walk past about 2.5 s
    dur = (seq["t_end"] - seq["t_start"]).groupby(seq["label"]).median()
    assert dur[1] > 4.5 and dur[0] < 3.5


@pytest.mark.slow
def test_coffee_counts_days_and_labels(coffee):
    sim, data = coffee
    assert set(sim.tracks.columns) == TRACK_COLUMNS          # nothing from the truth leaks
    assert abs(data.n_sequences - 300) <= 6
    assert sim.report["expected_sequences"] == data.n_sequences
    seq = data.sequences
    assert sorted(seq["day"].unique()) == list(range(10))
    day_t = sim.tracks.groupby("day")["t"].agg(["min", "max"])
    assert (day_t["min"].to_numpy()[1:] > day_t["max"].to_numpy()[:-1]).all()
    assert 0.1 < seq["label"].mean() < 0.35
    # the self-labels are compared with what people intended (their precision is a claim's
    # statistic, reported, never required); the world holds hard cases, so not all agree
    agree = sim.agreement(data)
    assert agree["agreement"] < 1.0
    assert agree["label_rate_by_true_intent"]["pass"] == 0.0
    assert agree["label_rate_by_true_intent"]["linger"] < 0.05
    assert set(sim.truth["true_intent"]) >= {"interact", "pass", "linger", "other-target",
                                            "change-mind"}


def test_coffee_hard_cases_near_the_machine(coffee):
    sim, data = coffee
    truth = sim.truth
    assert set(truth["party_kind"]) >= {"mingle", "table", "chat", "user", "passer"}
    # some chatting people only take a coffee after chatting (hard positives)
    assert (truth.loc[truth["party_kind"] == "chat", "true_intent"] == "interact").any()
    # people hang around near the machine without using it (hard negatives), keeping a social
    # distance from it; a few brush past inside 1 m
    s = data.samples
    d = np.hypot(s.x, s.y)
    neg = s["interacts"] == 0
    assert ((d > 1.0) & (d < 1.6) & neg).sum() > 0.15 * neg.sum()
    assert ((d > 0.7) & (d < 1.0) & neg).sum() > 0.002 * neg.sum()
    # samples spread over the paper's distance bins: none holds more than 40 %
    share = np.bincount(np.digitize(d, (0.75, 1.0, 1.25, 2.0, 2.5, 3.0)), minlength=7) / len(d)
    assert share.max() < 0.4 and share[-1] > 0.05


@pytest.mark.slow
def test_coffee_same_seed_same_tables():
    a = simulate("coffee", seed=5, n_sequences=40)
    b = simulate("coffee", seed=5, n_sequences=40)
    pd.testing.assert_frame_equal(a.tracks, b.tracks)
    pd.testing.assert_frame_equal(a.truth, b.truth)


def test_coffee_tracker_artefacts(coffee):
    sim, _ = coffee
    r = sim.report
    assert r["id_switches"] > 0 and r["position_jumps"] > 0 and r["torso_flip_rows"] > 0
    dt = sim.tracks.groupby("track_id")["t"].diff().dropna()
    assert dt.median() == pytest.approx(1 / 30, abs=0.002)
    assert dt.std() > 0.001                                  # timestamp jitter and drops
    # tracks start at the edge of the view, not inside the social space
    first = sim.tracks.groupby("track_id").first()
    assert (np.hypot(first.x, first.y) > 4.0).mean() > 0.5


# ----------------------------------------------------------------------------- behaviour
def test_passer_speed_and_stance(coffee):
    sim, data = coffee
    s = data.samples.assign(v=_speed(data.samples))
    intent_of = sim.truth.set_index("track_id")["true_intent"]
    s["true_intent"] = s["track_id"].map(intent_of)
    passers = s[s["true_intent"] == "pass"]
    med = passers.groupby("sequence_id")["v"].median().median()
    assert 1.2 <= med <= 1.45
    # users standing at the machine during the 5 s dwell: stance speed near 0
    pos = s[(s["interacts"] == 1) & (np.hypot(s.x, s.y) < 0.7)]
    assert pos["v"].median() < 0.12
    # accelerations stay human (true motion, 0.5 s differences of 0.5 s velocities)
    assert np.nanpercentile(np.abs(passers.groupby("sequence_id")["v"].diff(5) / 0.5), 95) < 1.5


@pytest.mark.slow
def test_people_speed_distribution():
    sim = simulate("coffee", seed=1, n_sequences=60, noise=TrackerNoise.off())
    w = CoffeeWorld()
    assert sim.truth["person_id"].nunique() > 30
    # people walking through (passers-by, pairs) walk at their preferred speed; others stroll
    through = sim.truth.loc[sim.truth["party_kind"].isin(["passer", "pair"]), "track_id"]
    tr = sim.tracks[sim.tracks["track_id"].isin(through)]
    v = np.hypot(tr.groupby("track_id")["x"].diff(), tr.groupby("track_id")["y"].diff()) / \
        tr.groupby("track_id")["t"].diff()
    walking = v[v > 0.6]
    assert walking.median() == pytest.approx(w.speed_mean, abs=0.15)


def test_head_leads_and_looks(waiter):
    sim, data = waiter
    s = data.samples
    to_robot = np.arctan2(-s.y, -s.x)
    off = pd.Series(np.abs(intent.wrap_angle(s["head_yaw"] - to_robot)), index=s.index)
    lab = s["interacts"] == 1
    # takers look at the robot more than passers-by; both classes overlap
    assert off[lab].median() < off[~lab].median()
    assert (off[~lab] < 0.3).mean() > 0.05


# ----------------------------------------------------------------------------- determinism
def test_same_seed_same_tables_different_seed_different():
    a = simulate("info", seed=3)
    b = simulate("info", seed=3)
    pd.testing.assert_frame_equal(a.tracks, b.tracks)
    pd.testing.assert_frame_equal(a.events, b.events)
    pd.testing.assert_frame_equal(a.truth, b.truth)
    c = simulate("info", seed=4)
    assert len(c.tracks) != len(a.tracks) or not np.allclose(c.tracks.x, a.tracks.x)


def test_other_rate():
    sim = simulate("waiter", n_sequences=10, rate_hz=15.0)
    dt = sim.tracks.groupby("track_id")["t"].diff().dropna()
    assert dt.median() == pytest.approx(1 / 15, abs=0.003)
    assert label_simulation(sim).n_sequences == 10


# ----------------------------------------------------------------------------- Kinect
@pytest.mark.parametrize("pose", [
    intent.SensorPose(height_m=1.3),                                        # level
    intent.SensorPose(height_m=2.0, pitch_rad=np.deg2rad(25), x_m=-0.1, y_m=0.2,
                      yaw_rad=np.deg2rad(10)),                             # tilted
])
def test_kinect_round_trip(tmp_path, pose):
    sim = simulate("waiter", seed=2, n_sequences=4)
    path = write_kinect_json(sim, tmp_path / "walks.json", pose, fov_deg=120,
                             max_range_m=6.0, min_range_m=0.2)
    back = intent.read_tracks(path, sensor_pose=pose)
    ref = sim.tracks.assign(usec=np.round(sim.tracks.t * 1e6).astype(np.int64))
    back = back.assign(usec=np.round(back.t * 1e6).astype(np.int64))
    m = back.merge(ref, on=["track_id", "usec"], suffixes=("", "_ref"))
    assert len(m) == len(back) and len(m) > 0.8 * len(ref)
    assert np.abs(m.x - m.x_ref).max() < 0.002
    assert np.abs(m.y - m.y_ref).max() < 0.002
    for c in ("torso_yaw", "head_yaw"):
        assert np.abs(intent.wrap_angle(m[c] - m[c + "_ref"])).max() < 0.005


def test_kinect_only_bodies_in_view(tmp_path):
    sim = simulate("waiter", seed=2, n_sequences=4)
    pose = intent.SensorPose(height_m=1.3)
    wide = intent.read_tracks(write_kinect_json(sim, tmp_path / "w.json", pose, fov_deg=120),
                              sensor_pose=pose)
    narrow = intent.read_tracks(write_kinect_json(sim, tmp_path / "n.json", pose, fov_deg=40,
                                                  max_range_m=3.0), sensor_pose=pose)
    assert 0 < len(narrow) < len(wide)
    bearing = np.degrees(np.abs(np.arctan2(narrow.y, narrow.x)))
    assert bearing.max() <= 20.5 and np.hypot(narrow.x, narrow.y).max() <= 3.01


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kw, match", [
    (dict(scenario="kitchen"), "unknown scenario"),
    (dict(scenario="coffee", n_sequences=0), "positive"),
    (dict(scenario="coffee", n_sequences=-5), "positive"),
    (dict(scenario="coffee", n_sequences=2.5), "integer"),
    (dict(scenario="coffee", rate_hz=0), "rate_hz"),
    (dict(scenario="coffee", rate_hz=-30.0), "rate_hz"),
    (dict(scenario="coffee", rate_hz=float("nan")), "rate_hz"),
    (dict(scenario="waiter", n_sequences=7), "even"),
    (dict(scenario="info", n_sequences=10), "multiple of 6"),
    (dict(scenario="coffee", seed=-1), "seed"),
    (dict(scenario="coffee", world=WaiterWorld()), "CoffeeWorld"),
    (dict(scenario="info", noise="lots"), "TrackerNoise"),
])
def test_bad_parameters(kw, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kw)


def test_bad_noise_and_world_values():
    with pytest.raises(ValueError, match="pos_sigma_m"):
        TrackerNoise(pos_sigma_m=-0.01)
    with pytest.raises(ValueError, match="even"):
        simulate("waiter", n_sequences=3)


def test_custom_world_changes_behaviour():
    slow = simulate("info", world=InfoWorld(speed_mean=0.9, speed_sd=0.01),
                    noise=TrackerNoise.off())
    fast = simulate("info", world=InfoWorld(speed_mean=1.6, speed_sd=0.01),
                    noise=TrackerNoise.off())
    dur = lambda s: (s.truth["t_end"] - s.truth["t_start"]).median()  # noqa: E731
    assert dur(slow) > 1.3 * dur(fast)
    assert isinstance(simulate("waiter", n_sequences=4).sensor, Sensor)


@pytest.mark.slow
def test_default_coffee_size():
    sim = simulate("coffee")
    data = label_simulation(sim)
    assert abs(data.n_sequences - 3422) <= 30
    assert 12.0 <= sim.report["recorded_hours"] <= 16.0     # paper: "more than 12 hours"


# ----------------------------------------------------------------------------- realism
@pytest.fixture(scope="module")
def coffee_full():
    """The default coffee data set (3422 sequences, seed 0), as the reports use it."""
    sim = simulate("coffee", seed=0)
    return sim, label_simulation(sim)


def _precision_recall(sim, data):
    ag = sim.agreement(data)
    tp, fp, fn = ag["true_positive"], ag["false_positive"], ag["false_negative"]
    return tp / (tp + fp), tp / (tp + fn)


@pytest.mark.slow
def test_coffee_default_size_and_hours(coffee_full):
    """Default settings, tracker artefacts on: as many sequences as the paper's data set and
    as long (more than 12 h over its 3422 sequences). The self-labels' precision is claim 15's
    statistic: measured in report 01 and over the family of worlds, not required here."""
    sim, data = coffee_full
    assert sim.noise.enabled and sim.report["id_switches"] > 0
    seq = data.sequences
    assert abs(len(seq) - 3422) <= 10
    assert (seq["t_end"] - seq["t_start"]).sum() / 3600.0 > 12.0


@pytest.mark.slow
def test_coffee_minglers_near_the_machine_spoil_the_labels():
    """The mechanism behind claim 15: minglers, chatters and companions standing inside 1 m
    give the heuristic false positives, so its precision drops against the default world's
    (the same seed and size)."""
    near = CoffeeWorld(mingle_d=(0.65, 1.5), mingle_brush_fraction=0.0, chat_min_d=0.75,
                       companion_d=(0.75, 1.3))
    prec = {}
    for name, world in (("default", CoffeeWorld()), ("near", near)):
        sim = simulate("coffee", seed=0, n_sequences=600, world=world)
        prec[name], _ = _precision_recall(sim, label_simulation(sim))
    assert prec["near"] < prec["default"] - 0.1


def _noise_sd_by_range(noise, col="x"):
    """sd (m or rad) of the tracker's error on a person standing still, at 1 m and 5 m."""
    from intent.simulate._engine import Trajectories
    from intent.simulate._tracker import track
    n, steps = 2, 3000
    x = np.repeat([1.0, 5.0], steps).astype(np.float32)
    traj = Trajectories(np.repeat(np.arange(n), steps).astype(np.int32),
                        np.tile(np.arange(steps), n).astype(np.int32), x,
                        np.zeros(n * steps, np.float32), np.full(n * steps, np.pi, np.float32),
                        np.full(n * steps, np.pi, np.float32), np.zeros((n, 1), np.int64),
                        np.full(n, steps), 1 / 30)
    tr = track(traj, day=np.zeros(n, np.int64), start_frame=np.zeros(n, np.int64),
               day_t0=np.zeros(1), sensor=Sensor(), noise=noise, rng=np.random.default_rng(0))
    agent = traj.agent[tr.rows]
    err = {"x": tr.x - traj.x[tr.rows], "head": np.angle(np.exp(1j * (tr.head - np.pi)))}[col]
    return [float(np.std(err[agent == i])) for i in range(n)]


def test_tracker_noise_grows_with_range():
    quiet = dict(jump_rate_hz=0.0, flip_rate_hz=0.0, loss_rate_hz=0.0, id_switch_rate_hz=0.0,
                 partial_head_turn=False)
    near, far = _noise_sd_by_range(TrackerNoise(**quiet))
    assert near == pytest.approx(0.012, rel=0.25) and far == pytest.approx(0.036, rel=0.25)
    hn, hf = _noise_sd_by_range(TrackerNoise(**quiet), "head")
    assert hf > 1.8 * hn
    # switched off: the same noise at every range
    near, far = _noise_sd_by_range(TrackerNoise(range_effects=False, **quiet))
    assert far == pytest.approx(near, rel=0.15)


@pytest.mark.slow
def test_tracker_switches_toggle_off():
    """Range / occlusion-driven switches and flips and the partial head turn are seeded and
    each can be switched off."""
    base = simulate("coffee", seed=0, n_sequences=200)
    again = simulate("coffee", seed=0, n_sequences=200)
    assert base.report["id_switches"] == again.report["id_switches"]
    assert base.report["occluded_rows"] > 0
    off = simulate("coffee", seed=0, n_sequences=200,
                   noise=TrackerNoise(occlusion_effects=False, id_switch_rate_hz=0.0,
                                      loss_rate_hz=0.0, flip_rate_hz=0.0))
    assert off.report["occluded_rows"] == 0
    assert off.report["id_switches"] == 0 and off.report["long_losses"] == 0
    assert off.report["torso_flip_rows"] == 0
    # far people switch more often than near ones (hazard ~ range squared)
    n1 = TrackerNoise(range_effects=True)
    assert n1.range_ref_m == 3.0
    # head: with the partial turn the head yaw of a standing waiter taker points less exactly
    # at the robot than the gaze does
    def aimed(noise):
        sim = simulate("waiter", seed=0, noise=noise)
        data = label_simulation(sim)
        s = data.samples[data.samples["interacts"] == 1]
        err = np.angle(np.exp(1j * (s["head_yaw"] - np.arctan2(-s.y, -s.x))))
        return float(np.mean(np.abs(err) < np.deg2rad(10)))
    exact = dict(loss_rate_hz=0.0, id_switch_rate_hz=0.0, close_switch_rate_hz=0.0)
    assert aimed(TrackerNoise(**exact)) < aimed(TrackerNoise(partial_head_turn=False, **exact))


def test_walking_stats_on_known_tracks():
    from intent.pedestrians import walking_stats
    t = np.arange(0, 10, 1 / 30)
    straight = pd.DataFrame({"track_id": 0, "t": t, "x": 1.2 * t, "y": 0.0})
    # walks 3 s, stands 2 s, walks back 3 s: straightness 0, one 2 s stop
    x = np.interp(np.arange(0, 8, 1 / 30), [0, 3, 5, 8], [0, 3.6, 3.6, 0])
    back = pd.DataFrame({"track_id": 1, "t": np.arange(0, 8, 1 / 30) + 100, "x": x, "y": 0.0})
    st = walking_stats(pd.concat([straight, back]))
    assert np.median(st["speed_mps"]) == pytest.approx(1.2, abs=0.01)
    assert st["straightness"][0] == pytest.approx(1.0) and st["straightness"][1] < 0.1
    assert len(st["stop_s"]) == 1 and st["stop_s"][0] == pytest.approx(2.0, abs=0.45)
    with pytest.raises(ValueError, match="lacks columns"):
        walking_stats(straight.drop(columns="y"))
