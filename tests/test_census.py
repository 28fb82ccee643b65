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
    out = tmp_path / "out.json"
    census.main(["--reports", str(tmp_path), "--out", str(out)])
    assert json.loads(out.read_text())["fits_total"] == 120


def test_census_refuses_an_empty_directory(tmp_path):
    with pytest.raises(SystemExit, match="no report JSON"):
        census.main(["--reports", str(tmp_path)])
