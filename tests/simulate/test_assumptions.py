"""intent.simulate.assumptions: every uncertain simulator parameter as a range with a source;
the registry matches the simulator, and each parameter does what it says."""
from __future__ import annotations

import numpy as np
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
        if a.source_kind == "sensor":
            assert "unchecked" in a.source or "(" in a.source      # a reference, marked
    # every kind of source the issue names is used
    assert {a.source_kind for a in asm.ASSUMPTIONS} == set(asm.SOURCE_KINDS)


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


def test_the_non_users_standing_distance_follows_its_setting():
    """Minglers and chatters allowed to stand down to 0.6 / 0.7 m put more negative samples
    inside 1 m than the default world (same seed, same size, no brushing past)."""
    quiet = {"coffee_brush_fraction": 0.0}
    default = asm.worlds_with(quiet)["coffee"]
    near = asm.worlds_with({**quiet, "coffee_mingler_min_d": 0.6,
                            "coffee_chatter_min_d": 0.7})["coffee"]
    assert _non_user_samples_within_1m(near) > 2 * _non_user_samples_within_1m(default)
