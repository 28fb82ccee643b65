"""The study as a schedule (intent.report.schedule): the notebooks' declared reads,
the order they allow, the estimate of the rest, and notebooks run side by side in processes
of their own: a reader starts only after what it reads ended, a failure stops its readers."""
from __future__ import annotations

import time
from pathlib import Path

import pytest

from intent import cores
from intent.config import NOTEBOOKS_DIR
from intent.report import notebooks
from intent.report.schedule import (critical_path, declared_reads, dependency_graph,
                                    remaining_estimate, run_scheduled)
from sched_helpers import fake_run


def _nb(d: Path, name: str, reads=None, reads_headlines=None) -> Path:
    arg = "" if reads is None else f", reads={tuple(reads)!r}"
    arg += "" if reads_headlines is None else f", reads_headlines={tuple(reads_headlines)!r}"
    p = d / f"{name}.py"
    p.write_text(f"# %%\nfrom intent import study\n\n# %%\nrun = study.start({name!r}, globals(){arg})\n")
    return p


def test_the_study_declares_what_each_notebook_reads():
    g = dependency_graph(notebooks(NOTEBOOKS_DIR))
    assert g["00-data"] == () and g["06-robot-scenarios"] == ()
    assert g["03-per-bin-auroc"] == g["04-sequence-level"] == ("02-feature-ablation",)
    assert set(g["07-deployment"]) == {"00-data", "06-robot-scenarios"}
    # 08 and 10 read only headlines (08: report 07's; 10: the main run's claims, every
    # report before it but 09, which holds none): they start at once and wait where they
    # read them; 09 (anticipation) and 11 (the tutorial) read nothing
    late = dependency_graph(notebooks(NOTEBOOKS_DIR), keyword="reads_headlines")
    assert g["08-real-recordings"] == g["10-worlds"] == ()
    assert late["08-real-recordings"] == ("07-deployment",)
    assert set(late["10-worlds"]) == set(g) - {"09-anticipation", "10-worlds",
                                               "11-own-recording"}
    assert g["11-own-recording"] == late["11-own-recording"] == ()
    assert g["09-anticipation"] == late["09-anticipation"] == ()
    assert not any(late[n] for n in g if n not in ("08-real-recordings", "10-worlds"))


def test_declarations_are_checked(tmp_path):
    a, b = _nb(tmp_path, "00-a"), _nb(tmp_path, "01-b", ["00-a"])
    assert declared_reads(a) == () and declared_reads(b) == ("00-a",)
    with pytest.raises(ValueError, match=r"01-x.py declares reads='09-z', which is no notebook"):
        dependency_graph([a, _nb(tmp_path, "01-x", ["09-z"])])
    with pytest.raises(ValueError, match=r"00-y.py declares it reads 01-b, which comes after it"):
        dependency_graph([_nb(tmp_path, "00-y", ["01-b"]), b])
    (tmp_path / "02-none.py").write_text("x = 1\n")
    with pytest.raises(ValueError, match="no study.start"):
        declared_reads(tmp_path / "02-none.py")
    # a run of some notebooks: what they read outside it is taken as done
    assert dependency_graph([b], known=["00-a", "01-b"]) == {"01-b": ()}


def test_critical_path_and_the_estimate_of_the_rest():
    g = {"a": (), "b": ("a",), "c": ("a",), "d": ("b", "c")}
    sec = {"a": 10.0, "b": 50.0, "c": 20.0, "d": 5.0}
    assert critical_path(g, sec) == {"a": 65.0, "b": 55.0, "c": 25.0, "d": 5.0}
    last = {n: {"seconds": s, "cpu_seconds": 2 * s} for n, s in sec.items()}
    # 2 cores: the CPU (170 s) over 2 = 85 s beats the longest chain (65 s)
    assert remaining_estimate(list(g), g, last, 2) == 85.0
    # b has run 30 s: the chain left is b (20) + d (5) = 25 s; CPU (100 - 30 + 10) / 4 = 20 s
    assert remaining_estimate(["b", "d"], g, last, 4, {"b": 30.0}) == 25.0
    assert remaining_estimate(["b", "d"], g, last, 1, {"b": 30.0}) == 80.0
    assert remaining_estimate(["x"], g, last, 2) is None and remaining_estimate([], g, last, 2) == 0.0


def _spans(log: Path) -> dict:
    return {n: (float(a), float(b)) for n, a, b, _ in
            (line.split() for line in log.read_text().splitlines())}


def _met(log: Path) -> dict:
    return {n: m for n, _, _, m in (line.split() for line in log.read_text().splitlines())}


@pytest.mark.slow
def test_notebooks_run_side_by_side_after_what_they_read(tmp_path):
    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-b", ["00-a"]), _nb(tmp_path, "02-c", ["00-a"]),
           _nb(tmp_path, "03-d"), _nb(tmp_path, "04-e", ["01-b", "02-c"])]
    g = dependency_graph(nbs)
    log = tmp_path / "log"
    secs = {"00-a": 0.5, "01-b": 1.0, "02-c": 1.0, "03-d": 1.0, "04-e": 0.2}
    # 00-a and 03-d read nothing: both start at once, and wait for each other to prove it
    meet = {"00-a": "03-d", "03-d": "00-a"}
    res, not_run, timeline = run_scheduled(nbs, fake_run, (log, secs, (), meet), graph=g,
                                           max_parallel=2,
                                           slots=2, keep_going=False, last={}, echo=None,
                                           t0=time.perf_counter())
    s = _spans(log)
    assert [r.name for r in res] == [p.stem for p in nbs] and not not_run and all(r.ok for r in res)
    assert s["01-b"][0] >= s["00-a"][1] and s["02-c"][0] >= s["00-a"][1]
    assert s["04-e"][0] >= max(s["01-b"][1], s["02-c"][1])
    # two did run at once (00-a beside 03-d), and never more than two
    assert _met(log)["00-a"] == _met(log)["03-d"] == "met"
    events = sorted([(a, 1) for a, _ in s.values()] + [(b, -1) for _, b in s.values()])
    now = most = 0
    for _, k in events:
        now += k
        most = max(most, now)
    assert most == 2
    assert set(timeline) == set(g) and all(v["end_s"] >= v["start_s"] for v in timeline.values())


@pytest.mark.slow
def test_a_failure_stops_its_readers_only_with_keep_going(tmp_path):
    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-b", ["00-a"]), _nb(tmp_path, "02-c")]
    g = dependency_graph(nbs)
    log = tmp_path / "log"
    res, not_run, _ = run_scheduled(nbs, fake_run, (log, {}, ("00-a",)), graph=g, max_parallel=1,
                                    slots=2, keep_going=True, last={}, echo=None,
                                    t0=time.perf_counter())
    assert not_run == ["01-b"] and {r.name: r.ok for r in res} == {"00-a": False, "02-c": True}
    log.unlink()
    res, not_run, _ = run_scheduled(nbs, fake_run, (log, {}, ("00-a",)), graph=g, max_parallel=1,
                                    slots=2, keep_going=False, last={}, echo=None,
                                    t0=time.perf_counter())
    # the longest chain first (00-a -> 01-b), then nothing more after the failure
    assert [r.name for r in res] == ["00-a"] and not_run == ["01-b", "02-c"]


def test_the_longest_chain_starts_first_also_without_a_last_run(tmp_path):
    """A first quick run has no last run of its own: the order comes from ``order_by`` (the
    committed full run's times), else from the chains' lengths in notebooks."""
    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-b", ["00-a"]), _nb(tmp_path, "02-c")]
    g = dependency_graph(nbs)
    full = {"00-a": {"seconds": 1.0}, "01-b": {"seconds": 1.0}, "02-c": {"seconds": 10.0}}
    for order_by, first in ((None, "00-a"), (full, "02-c")):
        log = tmp_path / f"log-{first}"
        run_scheduled(nbs, fake_run, (log, {}), graph=g, max_parallel=1, slots=1,
                      keep_going=False, last={}, echo=None, t0=time.perf_counter(),
                      order_by=order_by)
        assert log.read_text().split()[0] == first


def test_an_interrupt_keeps_what_finished(tmp_path):
    from intent.report.results import RunResult
    from intent.report.execute import _settle

    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-b", ["00-a"]), _nb(tmp_path, "02-c", ["01-b"])]
    g = dependency_graph(nbs)
    record: dict = {}
    with pytest.raises(KeyboardInterrupt):
        run_scheduled(nbs, fake_run, (tmp_path / "log", {}, (), None, ("01-b",)), graph=g,
                      max_parallel=1, slots=1, keep_going=False, last={}, echo=None,
                      t0=time.perf_counter(), record=record)
    assert list(record["done"]) == ["00-a"] and record["done"]["00-a"].ok
    # in the run's staging folder, _settle keeps 00-a's outputs and marks the rest not run
    # (their pages removed there; the previous reports are kept or replaced at publish)
    out = tmp_path / "out"
    out.mkdir()
    for n in ("00-a", "01-b"):
        (out / f"{n}.html").write_text("x")
    result = RunResult(run_id="r", params={}, out_dir=out, started="now")
    record["not_run"] = result.not_run
    _settle(nbs, out, result, record)
    assert [r.name for r in result.results] == ["00-a"] and result.not_run == ["01-b", "02-c"]
    assert (out / "00-a.html").exists() and not (out / "01-b.html").exists()


def test_both_runners_stop_the_readers_of_a_failure():
    from intent.report.results import NotebookResult
    from intent.report.schedule import blocked

    g = {"a": (), "b": ("a",), "c": ()}
    done = {"a": NotebookResult("a", False, 1.0, error="x")}
    assert blocked("b", g, done, [], True, keep_going=True)
    assert not blocked("c", g, done, [], True, keep_going=True)
    assert blocked("c", g, done, [], True, keep_going=False)
    assert blocked("d", {"d": ("b",)}, {}, ["b"], False, keep_going=True)   # b was not run
    assert not blocked("b", g, {"a": NotebookResult("a", True, 1.0)}, [], False, keep_going=False)


def test_the_progress_line_says_the_time_so_far_and_the_rest():
    from intent.report.results import NotebookResult
    from intent.report.schedule import progress_line

    lines = []
    g = {"a": (), "b": ("a",)}
    last = {"a": {"seconds": 10.0, "cpu_seconds": 12.0}, "b": {"seconds": 40.0, "cpu_seconds": 70.0}}
    t0 = time.perf_counter() - 11.0
    progress_line(lambda m, **k: lines.append(m), NotebookResult("a", True, 10.4, html_bytes=2_000_000),
                  1, 2, t0, ["b"], {}, g, last, 2, {"a": {"start_s": 0.0}})
    assert lines == ["[1/2] a: ok in 10.4 s, 2.00 MB (run 11 s so far; about 40 s left by the "
                     "last run's times)"]
    lines.clear()
    progress_line(lambda m, **k: lines.append(m), NotebookResult("b", False, 3.0, error="boom"),
                  2, 2, t0, [], {}, g, {}, 2, {})
    assert lines[0].startswith("[2/2] b: FAILED in 3.0 s (run 11 s so far; done)") and lines[1] == "    boom"


def test_a_warm_run_still_estimates_a_cold_one(tmp_path):
    """The committed reports are often a warm re-render: their fits from the cache are added
    back at the CPU seconds they cost when they ran (kept in each fit's record)."""
    import json

    from intent.report.schedule import last_run_times
    (tmp_path / "02-x.json").write_text(json.dumps({
        "seconds": 50.0, "cpu_seconds": {"total": 60.0},
        "fits": [{"fits": 10, "from_cache": 10, "cpu_seconds": 600.0},
                 {"fits": 4, "from_cache": 1, "cpu_seconds": 40.0}]}))
    (tmp_path / "00-y.json").write_text(json.dumps({"seconds": 20.0, "fits": []}))
    last = last_run_times(tmp_path, slots=2)
    assert last["02-x"] == {"seconds": 50.0 + 610.0 / 2, "cpu_seconds": 60.0 + 610.0}
    assert last["00-y"] == {"seconds": 20.0, "cpu_seconds": 20.0}     # no CPU recorded: its wall


@pytest.fixture
def run_slots(tmp_path, monkeypatch):
    """A scheduled run's slot directory (where the runner marks the notebooks that ended)."""
    monkeypatch.setenv(cores.ENV_SLOTS, str(cores.create_slots(tmp_path / "slots", 2)))


@pytest.mark.slow
def test_a_headline_reader_starts_at_once_waits_and_frees_its_seat(tmp_path, run_slots):
    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-w", reads_headlines=["00-a"]),
           _nb(tmp_path, "02-c")]
    g = dependency_graph(nbs)
    late = dependency_graph(nbs, keyword="reads_headlines")
    assert g["01-w"] == () and late["01-w"] == ("00-a",)
    log = tmp_path / "log"
    secs = {"00-a": 3.0, "01-w": 0.2, "02-c": 0.2}
    res, not_run, _ = run_scheduled(nbs, fake_run, (log, secs, (), None, (), late), graph=g,
                                    max_parallel=2, slots=2, keep_going=False, last={},
                                    echo=None, t0=time.perf_counter(), late=late)
    s, read = _spans(log), _met(log)
    assert all(r.ok for r in res) and not not_run
    # 01-w started while 00-a ran, and read it only after 00-a ended, well
    assert s["01-w"][0] < s["00-a"][1] and read["01-w"] == "00-a=ok"
    # while 01-w waited its seat went to 02-c: 02-c ran beside 00-a (two seats, three busy
    # notebooks otherwise: 02-c would have started only after 00-a ended)
    assert s["02-c"][1] < s["00-a"][1]
    assert cores.ended() == {"00-a": "ok", "01-w": "ok", "02-c": "ok"}


def test_a_headline_reader_hears_that_what_it_reads_failed(tmp_path, run_slots):
    nbs = [_nb(tmp_path, "00-a"), _nb(tmp_path, "01-w", reads_headlines=["00-a"])]
    g, late = dependency_graph(nbs), dependency_graph(nbs, keyword="reads_headlines")
    log = tmp_path / "log"
    res, not_run, _ = run_scheduled(nbs, fake_run, (log, {"00-a": 1.0}, ("00-a",), None, (), late),
                                    graph=g, max_parallel=2, slots=2, keep_going=True, last={},
                                    echo=None, t0=time.perf_counter(), late=late)
    # started at once beside 00-a, it learnt where it reads that 00-a failed
    assert _met(log)["01-w"] == "00-a=failed" and {r.name for r in res} == {"00-a", "01-w"}


def test_run_headlines_reads_what_ended_well_and_names_what_did_not(tmp_path, run_slots):
    import json

    from intent.study.run import Run, run_headlines

    run = Run(name="01-w", params={}, out_dir=tmp_path, run_id="r1", headless=True,
              reads_headlines=("00-a",))
    (tmp_path / "00-a.json").write_text(json.dumps(
        {"notebook": "00-a", "run_id": "r1", "headline": {"x": 1}}))
    cores.mark_ended("00-a", "ok")
    assert run_headlines(run) == {"00-a": {"x": 1}}
    cores.mark_ended("00-a", "failed")
    with pytest.raises(RuntimeError, match=r"01-w reads the headlines of 00-a \(failed\)"):
        run_headlines(run)
    cores.mark_ended("00-a", cores.OUTSIDE_RUN)          # a run of some notebooks (--only)
    assert run_headlines(run) == {"00-a": {"x": 1}}



def test_a_notebook_outside_the_run_is_read_from_its_previous_report(tmp_path, run_slots):
    import json

    from intent.study.run import Run, run_headlines

    params = {"DATA": "coffee", "SEED": 0, "QUICK": False}
    run = Run(name="02-w", params={**params, "N_WORLDS": 24}, out_dir=tmp_path, run_id="r2",
              headless=True, reads_headlines=("00-a", "01-b"))
    (tmp_path / "00-a.json").write_text(json.dumps(
        {"notebook": "00-a", "run_id": "r1", "commit": "abc", "params": {**params, "N": 5},
         "headline": {"x": 1}}))
    (tmp_path / "01-b.json").write_text(json.dumps(
        {"notebook": "01-b", "run_id": "r0", "commit": "def", "params": {**params, "SEED": 3},
         "headline": {"y": 2}}))
    cores.mark_ended("00-a", cores.OUTSIDE_RUN)
    cores.mark_ended("01-b", cores.OUTSIDE_RUN)
    # 00-a's previous report has this run's DATA, SEED and QUICK; 01-b's another seed
    assert run_headlines(run) == {"00-a": {"x": 1}}
    assert run.kept_headlines == {"00-a": {"run_id": "r1", "commit": "abc"}}
    # a notebook of this run that ended is read from this run only
    cores.mark_ended("00-a", "ok")
    run.kept_headlines.clear()
    assert run_headlines(run) == {} and run.kept_headlines == {}


def test_the_order_that_ends_sooner_in_a_simulated_run():
    from intent.report.schedule import schedule_priorities, simulated_makespan

    chain, sec = {"a": (), "b": ("a",), "c": ("b",)}, {"a": 1.0, "b": 2.0, "c": 3.0}
    assert simulated_makespan(critical_path(chain, sec), chain, {}, sec, 2) == 6.0
    pair = {"a": (), "b": ()}
    assert simulated_makespan({}, pair, {}, {"a": 4.0, "b": 5.0}, 2) == 5.0
    assert simulated_makespan({}, pair, {}, {"a": 4.0, "b": 5.0}, 1) == 9.0
    # four independent notebooks and one that reads all their headlines after its own 20 s:
    # counting its wait in their chains starts it last (it then computes alone: 40 s); by
    # the start reads only, it starts first and its wait costs nothing (30 s)
    g = {"p1": (), "p2": (), "p3": (), "p4": (), "w": ()}
    late = {"p1": (), "p2": (), "p3": (), "p4": (), "w": ("p1", "p2", "p3", "p4")}
    sec = {"p1": 10.0, "p2": 10.0, "p3": 10.0, "p4": 10.0, "w": 20.0}
    from intent.report.schedule import merged
    assert simulated_makespan(critical_path(merged(g, late), sec), g, late, sec, 2) == 40.0
    assert simulated_makespan(critical_path(g, sec), g, late, sec, 2) == 30.0
    prio = schedule_priorities(g, late, sec, 2)
    assert max(prio, key=prio.get) == "w"
    # where what the reader waits for is a long chain, the chain goes first
    g2 = {"a": (), "b": ("a",), "w": ()}
    late2 = {"a": (), "b": (), "w": ("b",)}
    sec2 = {"a": 10.0, "b": 10.0, "w": 5.0}
    prio2 = schedule_priorities(g2, late2, sec2, 1)
    assert prio2["a"] > prio2["w"]
    assert simulated_makespan(prio2, g2, late2, sec2, 1) == 25.0
