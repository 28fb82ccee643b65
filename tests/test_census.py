"""benchmarks/census.py: a run's cost read off its report JSON files."""
import importlib.util
import json
from pathlib import Path

import pytest

SPEC = importlib.util.spec_from_file_location(
    "census", Path(__file__).resolve().parents[1] / "benchmarks" / "census.py")
census = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(census)


def _report(d: Path, name: str, seconds: float, fits: list[dict]):
    (d / f"{name}.json").write_text(json.dumps(
        {"notebook": name, "params": {"QUICK": False}, "seconds": seconds, "fits": fits}))


def _step(what, model, fits, cached, cpu, epochs=None, bound=0):
    return dict(step=what, model=model, fits=fits, from_cache=cached,
                epochs_median=epochs, epochs_max=epochs, at_epoch_bound=bound,
                fit_seconds=cpu, cpu_seconds=cpu, steps_per_second=None)


def test_census_totals_and_epoch_bound(tmp_path):
    _report(tmp_path, "02-feature-ablation", 400.0,
            [_step("fits", "LSTMClassifier", 30, 0, 900.0, epochs=20, bound=1),
             _step("fits", "StaticClassifier", 60, 0, 300.0)])
    _report(tmp_path, "03-per-bin-auroc", 40.0,
            [_step("fits", "LSTMClassifier", 30, 30, 900.0, epochs=20)])
    res = census.census(tmp_path)
    assert res["wall_seconds_total"] == 440.0 and res["fits_total"] == 120
    assert res["fits_trained_by_epochs"] == 60 and res["fits_at_epoch_bound"] == 1
    assert [r["fits_from_cache"] for r in res["per_report"]] == [0, 30]
    assert res["fit_cpu_seconds_total"] == 2100.0 and res["quick"] is False
    assert res["fit_cpu_seconds_run"] == 1200.0          # 03's fits came from the cache
    assert res["warm"] is False and census.output_path(res, tmp_path).name == "reproduce_full.json"
    out = tmp_path / "out.json"
    census.main(["--reports", str(tmp_path), "--out", str(out)])
    assert json.loads(out.read_text())["fits_total"] == 120


def test_a_warm_rerender_does_not_replace_the_cold_census(tmp_path):
    _report(tmp_path, "02-feature-ablation", 40.0,
            [_step("fits", "LSTMClassifier", 30, 30, 900.0, epochs=20)])
    res = census.census(tmp_path)
    assert res["warm"] is True
    assert census.output_path(res, tmp_path).name == "reproduce_full_warm.json"


def test_census_refuses_an_empty_directory(tmp_path):
    with pytest.raises(SystemExit, match="no report JSON"):
        census.main(["--reports", str(tmp_path)])


def test_census_floor_from_every_cpu_second_and_the_run_wall(tmp_path):
    """The floor is all the run's CPU (kernels and workers) over its cores, the
    wall the runner's (notebooks overlap in a scheduled run), and their ratio."""
    for name, sec, cpu in (("00-data", 30.0, 40.0), ("01-labeling", 100.0, 160.0)):
        (tmp_path / f"{name}.json").write_text(json.dumps(
            {"notebook": name, "params": {"QUICK": False}, "seconds": sec, "fits": [],
             "cpu_seconds": {"kernel": 10.0, "workers": cpu - 10.0, "total": cpu},
             "slot_wait_seconds": 1.5}))
    res = census.census(tmp_path)
    assert res["cpu_seconds_total"] == 200.0 and res["floor_seconds"] == 100.0
    assert res["wall_seconds_total"] == 130.0 and res["mode"] == "sequential"
    (tmp_path / "run.json").write_text(json.dumps({"mode": "scheduled", "slots": 2,
                                                   "wall_seconds": 110.0}))
    res = census.census(tmp_path)
    assert res["wall_seconds_total"] == 110.0 and res["notebook_seconds_total"] == 130.0
    assert res["wall_over_floor"] == 1.1 and res["target_seconds"] == 175.0
    assert res["per_report"][1]["worker_cpu_seconds"] == 150.0
    # a report without its CPU seconds (an older run): no floor, not a made-up one
    (tmp_path / "02-x.json").write_text(json.dumps({"notebook": "02-x", "params": {},
                                                    "seconds": 5.0, "fits": []}))
    assert census.census(tmp_path)["floor_seconds"] is None


def test_the_native_estimate_scales_only_the_lstm_fits_that_ran():
    """benchmarks/bench_arithmetic.py: from a pinned run of 50 s wall and 100 CPU-s, of which
    40 are LSTM fits run now (the cached ones cost nothing), natively the LSTM trains as many
    samples in 0.75 of the time: 50 * (100 - 40 * 0.25) / 100 = 45 s."""
    import sys
    bench = Path(__file__).resolve().parents[1] / "benchmarks"
    sys.path.insert(0, str(bench))
    try:
        spec = importlib.util.spec_from_file_location("bench_arithmetic",
                                                      bench / "bench_arithmetic.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(bench))
    run = {"cpu_seconds_total": 100.0,
           "steps": [_step("fits", "LSTMClassifier", 20, 10, 80.0),      # 40 CPU-s run now
                     _step("fits", "StaticClassifier", 10, 0, 30.0)]}
    assert mod.lstm_cpu_share(run) == (40.0, 100.0)
    assert mod.native_estimate(50.0, run, 0.75) == pytest.approx(45.0)
    assert mod.native_estimate(50.0, run, 1.0) == pytest.approx(50.0)     # same rate: same time


def test_the_census_carries_the_familys_own_cost(tmp_path):
    cost = {"runs": 29, "cpu_seconds_cold": 5800.0, "cpu_seconds_per_run": 200.0,
            "budget_cpu_seconds": 3000.0, "within_budget": False}
    (tmp_path / "10-worlds.json").write_text(json.dumps(
        {"notebook": "10-worlds", "params": {"QUICK": False}, "seconds": 100.0, "fits": [],
         "headline": {"protocol": {"n_worlds": 24, "reference_seeds": 5}, "cost": cost}}))
    fam = census.census(tmp_path)["family"]
    assert fam == {"worlds": 24, "reference_seeds": 5, **cost}


def test_no_family_cost_without_report_10(tmp_path):
    _report(tmp_path, "02-feature-ablation", 40.0, [])
    assert census.census(tmp_path)["family"] is None


def test_a_run_of_some_notebooks_is_kept_apart(tmp_path):
    _report(tmp_path, "02-feature-ablation", 40.0, [])
    _report(tmp_path, "10-worlds", 400.0, [])
    (tmp_path / "run.json").write_text(json.dumps(
        {"wall_seconds": 400.0, "slots": 2, "notebooks": [{"notebook": "10-worlds"}]}))
    res = census.census(tmp_path)
    assert res["partial"] is True and res["notebooks_run"] == ["10-worlds"]
    assert census.output_path(res, tmp_path).name == "reproduce_full_partial.json"
    (tmp_path / "run.json").write_text(json.dumps(
        {"wall_seconds": 440.0, "slots": 2, "notebooks": [{"notebook": "02-feature-ablation"},
                                                          {"notebook": "10-worlds"}]}))
    assert census.census(tmp_path)["partial"] is False
