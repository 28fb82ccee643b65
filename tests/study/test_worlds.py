"""intent.study.worlds: report 00's table of the simulator's assumptions, with the real
recordings' statistic computed in the run beside the assumption it bears on."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent.pedestrians import walking_stats
from intent.simulate import assumptions as asm
from intent.simulate.assumptions import ASSUMPTIONS
from intent.study import worlds


def _walkers(speed_mps: float) -> pd.DataFrame:
    t = np.arange(0.0, 10.0, 0.4)
    return pd.concat([pd.DataFrame({"track_id": k, "t": t, "x": speed_mps * t, "y": float(k)})
                      for k in range(3)], ignore_index=True)


def test_the_table_shows_the_recordings_statistic_beside_its_assumption():
    tab = worlds.assumptions_table({"here": _walkers(1.0), "there": _walkers(1.5)})
    assert list(tab.index) == [a.name for a in ASSUMPTIONS]
    speed = tab.loc["coffee_walking_speed"]
    assert speed["real recordings"].startswith("1.25 m/s pooled; here 1.00, there 1.50")
    assert speed["range"] == "1.2-1.5" and speed["default"] == 1.35
    assert speed["range the recordings give"] == "1-1.5"      # the two sets' medians
    assert tab.loc["coffee_mingler_min_d", "set with claims in view"] == "15, 1, 4"
    assert tab.loc["coffee_mingler_min_d", "sets"] == "coffee.mingle_d[min]"
    # without recordings the statistic is said to be absent, not invented
    empty = worlds.assumptions_table({})
    assert empty.loc["coffee_walking_speed", "real recordings"] == "recordings absent"
    assert empty.loc["coffee_walking_speed", "range the recordings give"] == ""


def _stopper(stops_s) -> pd.DataFrame:
    """One track that walks 2 s, then stands still for each of ``stops_s`` (s) in turn."""
    xs, x = [], 0.0
    for stop in stops_s:
        xs += [x + 1.2 * 0.4 * i for i in range(5)]
        x = xs[-1]
        xs += [x] * int(round(stop / 0.4))
    return pd.DataFrame({"track_id": 0, "t": 0.4 * np.arange(len(xs)), "x": xs, "y": 0.0})


def test_a_stop_range_runs_from_the_median_to_the_upper_quartile_rounded_outward():
    got = worlds.ranges_from_recordings({"a": _stopper([1.2, 2.4, 3.6, 6.0, 9.6])})
    # walking_stats reads 1.6, 2.8, 4.0, 6.4 and 9.6 s (a stop counts the step into it, the
    # last ends with the track): median 4.0 s, upper quartile 6.4 s, so 4.0-6.5 s
    assert got["stop_median_s"] == (4.0, 6.5)
    assert got["speed_median_mps"] == (1.2, 1.2)


def test_the_ranges_built_on_the_recordings_are_the_ones_they_give():
    from intent.pedestrians import load_real

    real = load_real()
    if not real:
        pytest.skip("needs the real pedestrian recordings in ../shared/data (../shared is "
                    "absent)")
    built = worlds.ranges_from_recordings(real)
    for a in ASSUMPTIONS:
        if a.source_kind == "recordings":
            assert (a.low, a.high) == built[a.recording_stat], a.name
    # the figures the sources quote are the recordings' own
    st = [walking_stats(t) for t in real.values()]
    for s in st:
        assert f"{np.median(s['speed_mps']):.2f}" in asm.RECORDED_SPEEDS
    stops = np.concatenate([s["stop_s"] for s in st])
    q50, q75 = np.quantile(stops, [0.5, 0.75])
    assert f"({len(stops)} runs" in asm.RECORDED_STOPS
    assert f"median {q50:.1f} s, upper quartile {q75:.1f} s" in asm.RECORDED_STOPS


def _design(n=12, seed=0):
    from intent.simulate.assumptions import family_design
    return family_design(n, seed=seed).drop(columns=["sim_seed", "train_seed"])


def test_decided_by_finds_the_parameter_a_statistic_follows():
    d = _design()
    rng = np.random.default_rng(1)
    stat = 0.9 - 0.3 * (d["coffee_mingler_min_d"] - 0.6) + rng.normal(0, 0.01, len(d))
    name, rho, p = worlds.decided_by(d, stat, n_perm=500)
    assert name == "coffee_mingler_min_d" and rho < -0.9 and p < 0.01
    # worlds where the claim was not available are left out, not counted as zeros
    stat2 = stat.copy()
    stat2.iloc[:2] = np.nan
    assert worlds.decided_by(d, stat2, n_perm=500)[0] == "coffee_mingler_min_d"


def test_decided_by_says_none_when_no_parameter_beats_the_null():
    d = _design()
    noise = np.random.default_rng(3).normal(size=len(d))
    # with 20 parameters swept, the best |rho| of pure noise is large by chance: the
    # permutation p-value of the maximum is not small
    assert worlds.decided_by(d, noise, n_perm=500) == "none"
    assert worlds.decided_by(d, np.full(len(d), 0.7)) == "none"        # constant
    assert worlds.decided_by(d.iloc[:3], [0.1, 0.2, 0.3]) == "none"     # too few worlds
    with pytest.raises(ValueError, match="12 worlds"):
        worlds.decided_by(d, [0.1, 0.2])


def test_verdicts_over_worlds_counts_each_kind():
    got = worlds.verdicts_over_worlds(["holds", "fails", "holds", "not available"])
    assert got == {"n": 4, "holds": 2, "not informative": 0, "fails": 1, "not available": 1,
                   "holds_ci": pytest.approx([0.0676, 0.9324], abs=1e-4)}
    with pytest.raises(ValueError, match="unknown verdict"):
        worlds.verdicts_over_worlds(["holds", "maybe"])


def test_false_discovery_adjusts_every_test_together():
    """Benjamini-Hochberg on four p-values: 0.04 and 0.045, below 0.05 alone, are not
    discoveries among four tests (q 0.06); 0.01 is (q 0.04)."""
    tests = {k: {"name": k, "rho": 0.9, "p": p}
             for k, p in (("a", 0.01), ("b", 0.04), ("c", 0.045), ("d", 0.3))}
    tests["e"] = {"why": "its verdict never turns: fails in every world judged"}
    got = worlds.false_discovery(tests)
    assert [round(got[k]["q"], 4) for k in "abcd"] == [0.04, 0.06, 0.06, 0.3]
    assert got["a"]["decided_by"] == ["a", 0.9, 0.01, pytest.approx(0.04)]
    assert got["b"]["decided_by"] == got["c"]["decided_by"] == "none"
    assert got["e"]["decided_by"] == "none" and "q" not in got["e"]
    assert tests["a"].keys() == {"name", "rho", "p"}          # the input is left as it was
    assert worlds.false_discovery({}) == {}


def test_share_interval_is_clopper_pearsons():
    assert worlds.share_interval(8, 8) == pytest.approx([0.6306, 1.0], abs=1e-4)
    assert worlds.share_interval(0, 8) == pytest.approx([0.0, 0.3694], abs=1e-4)
    assert worlds.share_interval(0, 0) is None
    # 24 worlds narrow it: 24 of 24 reaches down to 0.86
    assert worlds.share_interval(24, 24)[0] == pytest.approx(0.8575, abs=1e-4)
    assert worlds.share_text({"n": 10, "holds": 5}) == "5 of 10 (95% CI 0.19-0.81)"


def test_flip_point_is_where_the_verdict_turns():
    x = np.linspace(0.0, 1.0, 21)
    v = np.where(x > 0.5, "holds", "fails")
    f = worlds.flip_point(x, v, 0.0, 1.0, n_boot=200)
    assert f["at"] == pytest.approx(0.5, abs=0.03) and f["holds_when"] == "above"
    assert f["ci"][0] <= f["at"] <= f["ci"][1] and f["ci"][1] - f["ci"][0] < 0.3
    # the same in a parameter's unit, turned the other way; a world not judged is left out
    v2 = list(np.where(x < 0.5, "holds", "not informative"))
    v2[0] = "not available"
    g = worlds.flip_point(0.3 + 0.9 * x, v2, 0.3, 1.2, n_boot=50)
    assert g["at"] == pytest.approx(0.75, abs=0.03) and g["holds_when"] == "below"
    # a verdict that does not follow the parameter does not cross inside its range
    flat = ["holds", "holds", "fails", "holds", "holds", "fails", "holds", "holds", "fails",
            "holds", "holds", "fails", "holds", "holds", "fails", "holds", "holds", "fails",
            "holds", "holds", "holds"]
    assert worlds.flip_point(x, flat, 0.0, 1.0, n_boot=50)["at"] is None
    assert "why" in worlds.flip_point(x, ["holds"] * 21, 0.0, 1.0)
    # the penalised fit is the maximum likelihood's where the classes overlap
    rng = np.random.default_rng(0)
    u = rng.uniform(0, 1, 200)
    y = (rng.uniform(size=200) < 1 / (1 + np.exp(-(8 * u - 4)))).astype(int)
    b0, b1 = worlds._logistic(u, y, c=1e9)
    assert -b0 / b1 == pytest.approx(0.5, abs=0.06) and b1 == pytest.approx(8, rel=0.35)


def _noise_tests(n_worlds=24, n_cols=10, n_tests=30, seed=3):
    rng = np.random.default_rng(seed)
    design = pd.DataFrame(rng.uniform(size=(n_worlds, n_cols)),
                          columns=[f"a{i}" for i in range(n_cols)])
    tests = []
    for i in range(n_tests):
        cols = list(rng.choice(design.columns, size=int(rng.integers(3, n_cols + 1)),
                               replace=False))
        y = rng.standard_normal(n_worlds).round(1)                     # ties, as real ones
        y[rng.choice(n_worlds, size=i % 4, replace=False)] = np.nan        # worlds without one
        tests.append((cols, y))
    return design, tests


def test_decided_by_on_noise_names_an_assumption_at_about_alpha():
    """On pure noise, each permutation test rejects at about alpha and the
    Benjamini-Hochberg step names an assumption in few draws (30 tests a draw)."""
    design, tests = _noise_tests()
    r = worlds.noise_false_hits(design, tests, n_draws=60, n_perm=200, seed=0)
    assert r["draws"] == 60 and r["tests"] == 30
    assert 0.02 <= r["uncorrected_share"] <= 0.09
    assert r["any_hit_share"] <= 0.15
    assert r["any_hit_ci"][0] <= r["any_hit_share"] <= r["any_hit_ci"][1]


def test_the_noise_check_catches_an_anti_conservative_test(monkeypatch):
    """A test whose p-values are too small (here a tenth of the true ones) shows as a share far
    above alpha: the check can fail."""
    true = worlds._permutation_p
    monkeypatch.setattr(worlds, "_permutation_p", lambda top, null: true(top, null) / 10)
    design, tests = _noise_tests()
    r = worlds.noise_false_hits(design, tests, n_draws=60, n_perm=200, seed=0)
    assert r["uncorrected_share"] > 0.3 and r["any_hit_share"] > 0.25


def test_the_noise_check_leaves_out_what_deciding_test_would_not_run():
    """A constant statistic, fewer than 4 worlds or only constant candidates: not a test (as
    deciding_test says why instead), so no false hit can come of it."""
    design = pd.DataFrame({"a": np.arange(6.0), "flat": np.ones(6)})
    y = np.arange(6.0)
    tests = [(["flat"], y), (["a"], np.ones(6)), (["a"], np.array([1, 2, 3] + [np.nan] * 3)),
             (["a"], y)]
    r = worlds.noise_false_hits(design, tests, n_draws=20, n_perm=100, seed=0)
    assert r["tests"] == 1
    assert "why" in worlds.deciding_test(design[["flat"]], y)
