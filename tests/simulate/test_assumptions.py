"""intent.simulate.assumptions: every uncertain simulator parameter as a range with a source;
the registry matches the simulator, and each parameter does what it says."""
from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from intent.dataset import label_simulation
from intent.simulate import assumptions as asm
from intent.simulate import simulate


def test_the_registry_is_the_simulators_defaults():
    assert asm.check_defaults() == []
    names = [a.name for a in asm.ASSUMPTIONS]
    assert len(names) == len(set(names)) >= 20
    for a in asm.ASSUMPTIONS:
        assert a.field in asm.field_names(a.world), a.name
        assert a.source.strip() and a.what.strip()
    assert {a.source_kind for a in asm.ASSUMPTIONS} <= set(asm.SOURCE_KINDS)
    assert sources_without_their_figure(asm.ASSUMPTIONS) == []


def sources_without_their_figure(registry) -> list[str]:
    """The assumptions whose source does not give what its kind promises: a paper or sensor
    source a number, a recordings source the statistic it is built from, a judgement a
    reason."""
    bad = []
    for a in registry:
        if a.source_kind in ("paper", "sensor") and not re.search(r"\d", a.source):
            bad.append(a.name)
        if a.source_kind == "recordings" and not a.recording_stat:
            bad.append(a.name)
        if a.source_kind == "judgement" and len(a.source.split()) < 5:
            bad.append(a.name)
    return bad


def test_a_source_without_its_figure_is_found():
    a = asm.BY_NAME["coffee_user_spot_far"]
    no_number = replace(a, source="the paper: users stand close to the machine")
    no_stat = replace(asm.BY_NAME["coffee_walking_speed"], recording_stat=None)
    terse = replace(asm.BY_NAME["coffee_stay_min"], source="a guess")
    assert sources_without_their_figure([a, no_number, no_stat, terse]) == [
        "coffee_user_spot_far", "coffee_walking_speed", "coffee_stay_min"]


def test_the_check_can_fail(monkeypatch):
    bad = asm.Assumption("x", "coffee", "chat_min_d", None, 1.0, 0.5, 1.5, "m", "w", "judgement",
                         "s")
    monkeypatch.setattr(asm, "ASSUMPTIONS", asm.ASSUMPTIONS + (bad,))
    assert asm.check_defaults() == ["x: registry 1.0 != coffee.chat_min_d 1.2"]


def test_worlds_with_sets_each_assumption_and_refuses_the_rest():
    base = asm.default_worlds()
    for a in asm.ASSUMPTIONS:
        v = a.low if a.low != a.default else a.high
        w = asm.worlds_with({a.name: v})
        got = getattr(w[a.world], a.field)
        assert (got if a.part is None else got[a.part]) == pytest.approx(v), a.name
        others = [k for k in w if k != a.world]
        assert all(w[k] == base[k] for k in others)
    # moving the lower end above the upper keeps the pair ordered
    w = asm.worlds_with({"coffee_user_spot_far": 0.5})
    lo, hi = w["coffee"].machine_spot_x
    assert lo <= hi == 0.5
    with pytest.raises(ValueError, match=r"outside its range \[0.6, 1.15\]"):
        asm.worlds_with({"coffee_mingler_min_d": 0.3})
    with pytest.raises(ValueError, match="no simulator assumption 'speed'"):
        asm.worlds_with({"speed": 1.2})
    with pytest.raises(ValueError, match="outside"):
        asm.Assumption("y", "coffee", "chat_min_d", None, 2.0, 0.5, 1.5, "m", "w", "judgement",
                       "s")


def _non_user_samples_within_1m(world) -> float:
    sim = simulate("coffee", seed=0, n_sequences=300, world=world)
    data = label_simulation(sim)
    s = data.samples
    d = np.hypot(s["x"], s["y"])
    neg = s["interacts"] == 0
    return float(((d < 1.0) & neg).sum() / neg.sum())


@pytest.mark.slow
def test_the_non_users_standing_distance_follows_its_setting():
    """Minglers and chatters allowed to stand down to 0.6 / 0.7 m put more negative samples
    inside 1 m than the default world (same seed, same size, no brushing past)."""
    quiet = {"coffee_brush_fraction": 0.0}
    default = asm.worlds_with(quiet)["coffee"]
    near = asm.worlds_with({**quiet, "coffee_mingler_min_d": 0.6,
                            "coffee_chatter_min_d": 0.7})["coffee"]
    assert _non_user_samples_within_1m(near) > 2 * _non_user_samples_within_1m(default)


def test_the_family_design_fills_every_range_once_per_stratum():
    n = 8
    d = asm.family_design(n, seed=0)
    assert list(d.index) == list(range(1, n + 1))
    for a in asm.ASSUMPTIONS:
        v = d[a.name].to_numpy()
        assert ((v >= a.low) & (v <= a.high)).all(), a.name
        # a Latin hypercube: each of the n equal strata of the range holds one world
        strata = np.floor((v - a.low) / (a.high - a.low) * n).clip(0, n - 1)
        assert sorted(strata) == list(range(n)), a.name
    assert d["sim_seed"].is_unique and (d["train_seed"] == d["sim_seed"]).all()
    pd.testing.assert_frame_equal(d, asm.family_design(n, seed=0))           # seeded
    assert not np.allclose(d.iloc[:, 0], asm.family_design(n, seed=1).iloc[:, 0])
    # each designed world is a valid set of worlds
    w = asm.worlds_with(d.drop(columns=["sim_seed", "train_seed"]).iloc[0].to_dict())
    assert w["coffee"].mingle_d[0] == pytest.approx(d.iloc[0]["coffee_mingler_min_d"])
    few = asm.family_design(2, seed=0, names=["tracker_flip_rate"])
    assert list(few.columns) == ["tracker_flip_rate", "sim_seed", "train_seed"]
    with pytest.raises(ValueError, match=">= 2"):
        asm.family_design(1)
    with pytest.raises(ValueError, match="no simulator assumption"):
        asm.family_design(4, names=["nope"])


def _tracks(scenario: str, values: dict) -> pd.DataFrame:
    """The simulated data of ``scenario`` (small) in the world of ``values``, as
    intent.dataset builds them (the scenario's world and its tracker): its tracks, and its
    interaction moments as rows of their own."""
    from intent.simulate import scenario_noise

    w = asm.worlds_with(values)
    n = {"coffee": 12, "waiter": 20, "info": 12}[scenario]
    sim = simulate(scenario, seed=4, n_sequences=n, world=w[scenario],
                   noise=scenario_noise(scenario, w["tracker"]))
    events = sim.events[["track_id", "t"]].assign(event=True)
    return pd.concat([sim.tracks, events], ignore_index=True)


def _far_end(a) -> float:
    return a.high if a.high - a.default >= a.default - a.low else a.low


@pytest.mark.slow
def test_each_scenario_reads_its_declared_assumptions_and_no_other():
    """An assumption a scenario does not read, moved to the far end of its range, leaves that
    scenario's simulated data as it was; one it reads changes them."""
    assert set(asm.read_by("coffee")) & set(asm.read_by("waiter")) == \
        {"tracker_noise_slope", "tracker_flip_rate"}
    assert "info_touch_delay" not in asm.read_by("coffee")
    with pytest.raises(ValueError, match="unknown scenario"):
        asm.read_by("kitchen")
    robots = {s: _tracks(s, {}) for s in ("waiter", "info")}
    for s, base in robots.items():
        for a in asm.ASSUMPTIONS:
            moved = _tracks(s, {a.name: _far_end(a)})
            same = moved.shape == base.shape and moved.equals(base)
            assert same == (a.name not in asm.read_by(s)), (s, a.name)
    # the coffee room (a day's plan: slower to simulate): the info robot's touch delay it does
    # not read; the tracker's ID switches, which the robots do not have, it does
    base = _tracks("coffee", {})
    pd.testing.assert_frame_equal(_tracks("coffee", {"info_touch_delay": 1.5}), base)
    assert not _tracks("coffee", {"tracker_id_switch_rate": 0.01}).equals(base)
