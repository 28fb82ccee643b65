"""make reproduce QUICK=1 runs nothing only when the quick reports are this tree's complete run
with the same parameters and arithmetic; every other case runs the study."""
from __future__ import annotations

import json

import pytest

from intent import arithmetic
from intent.report import provenance

NAMES = ["00-data", "01-labeling"]


@pytest.fixture
def run_dir(tmp_path, monkeypatch):
    """A complete quick run's files for NAMES, rendered (says the stubbed git) from this tree."""
    monkeypatch.setattr(provenance, "staleness",
                        lambda out: {"stale": False, "rendered": "abc1234", "changed": [],
                                     "untracked": []})
    monkeypatch.setattr(provenance, "newest_outside_input", lambda: 0.0)
    fp = arithmetic.fingerprint()
    for n in NAMES:
        (tmp_path / f"{n}.html").write_text("<html></html>")
        (tmp_path / f"{n}.json").write_text(json.dumps(
            {"params": {"DATA": "coffee", "SEED": 0, "QUICK": True, "N_SEQUENCES": None},
             "arithmetic": {"fingerprint": fp}}))
    (tmp_path / "run.json").write_text(json.dumps(
        {"run_id": "r1", "notebooks": [{"notebook": n, "ok": True} for n in NAMES],
         "not_run": [], "kept": {}}))
    return tmp_path


def _edit(path, fn):
    d = json.loads(path.read_text())
    fn(d)
    path.write_text(json.dumps(d))


def test_a_complete_run_of_this_tree_is_current(run_dir):
    why = provenance.current_run(run_dir, "coffee", 0, True, NAMES)
    assert why is not None and "complete run" in why and "abc1234" in why and "r1" in why


@pytest.mark.parametrize("data,seed,quick", [("waiter", 0, True), ("coffee", 1, True),
                                             ("coffee", 0, False)])
def test_other_parameters_run_again(run_dir, data, seed, quick):
    assert provenance.current_run(run_dir, data, seed, quick, NAMES) is None


def test_a_failed_missing_or_kept_notebook_runs_again(run_dir):
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES + ["02-feature-ablation"]) \
        is None
    (run_dir / "01-labeling.html").unlink()
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None
    (run_dir / "01-labeling.html").write_text("<html></html>")
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is not None
    _edit(run_dir / "run.json", lambda d: d["notebooks"][1].update(ok=False))
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None
    _edit(run_dir / "run.json", lambda d: (d["notebooks"][1].update(ok=True),
                                           d.update(kept={"01-labeling": "older run"})))
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None


def test_other_arithmetic_runs_again(run_dir):
    _edit(run_dir / "00-data.json", lambda d: d["arithmetic"].update(fingerprint="native"))
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None


def test_stale_code_or_untracked_code_runs_again(run_dir, monkeypatch):
    """Changed or untracked code makes the reports stale (:func:`staleness`): run again."""
    monkeypatch.setattr(provenance, "staleness", lambda out: {"stale": True})
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None


def test_newer_shared_data_or_packages_or_a_recording_run_again(run_dir, monkeypatch):
    import time

    monkeypatch.setattr(provenance, "newest_outside_input", lambda: time.time() + 60)
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None
    monkeypatch.setattr(provenance, "newest_outside_input", lambda: 0.0)
    assert provenance.current_run(run_dir, str(run_dir / "rec.parquet"), 0, True, NAMES) is None
    assert provenance.current_run(run_dir, "coffee", 0, True, []) is None


def test_the_outside_inputs_include_the_shared_data_and_the_packages():
    import sysconfig

    from intent.config import SHARED_DATA_DIR

    newest = provenance.newest_outside_input()
    from pathlib import Path
    site = Path(sysconfig.get_paths()["purelib"])
    assert newest >= site.stat().st_mtime
    if Path(SHARED_DATA_DIR).is_dir():
        assert newest >= max(f.stat().st_mtime for f in Path(SHARED_DATA_DIR).rglob("*"))


def test_no_run_json_runs_again(run_dir):
    (run_dir / "run.json").unlink()
    assert provenance.current_run(run_dir, "coffee", 0, True, NAMES) is None


def test_if_stale_runs_nothing_for_a_current_run_and_runs_otherwise(tmp_path, monkeypatch,
                                                                    capsys):
    from intent.report import __main__ as cli

    calls = []
    monkeypatch.setattr(cli, "run_all", lambda *a, **k: calls.append(a) or (_ for _ in ()).throw(
        SystemExit(7)))
    monkeypatch.setattr(cli, "current_run", lambda *a: "the reports are a complete run")
    assert cli.main(["--quick", "--if-stale", "--out", str(tmp_path)]) == 0
    assert "nothing to run" in capsys.readouterr().out and calls == []
    # without --if-stale, or with --only, it runs
    with pytest.raises(SystemExit):
        cli.main(["--quick", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        cli.main(["--quick", "--if-stale", "--only", "00", "--out", str(tmp_path)])
    monkeypatch.setattr(cli, "current_run", lambda *a: None)
    with pytest.raises(SystemExit):
        cli.main(["--quick", "--if-stale", "--out", str(tmp_path)])
    assert len(calls) == 3
