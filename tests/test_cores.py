"""The machine's cores as slots shared across processes (intent.cores): at most as
many computations as slots, a lent slot goes to another process, and one builder per cache
entry. Real processes, real locks; the assertions are on the order of events, not on speed."""
from __future__ import annotations

import multiprocessing
import time

import pytest

from intent import cores


def _hold(slot_dir, log, name, hold_s):
    import os
    os.environ[cores.ENV_SLOTS] = str(slot_dir)
    with cores.cpu_slot():
        with open(log, "a") as f:
            f.write(f"{name} start {time.time():.6f}\n")
        time.sleep(hold_s)
        with open(log, "a") as f:
            f.write(f"{name} end {time.time():.6f}\n")


def _events(log):
    rows = [line.split() for line in open(log).read().splitlines()]
    return sorted(((float(t), n, kind) for n, kind, t in rows))


def _max_overlap(events) -> int:
    now = most = 0
    for _, _, kind in events:
        now += 1 if kind == "start" else -1
        most = max(most, now)
    return most


@pytest.mark.slow
def test_no_more_computations_at_once_than_slots(tmp_path):
    d = cores.create_slots(tmp_path / "slots", 2)
    log = tmp_path / "log"
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_hold, args=(d, log, f"p{i}", 0.4)) for i in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    ev = _events(log)
    assert len(ev) == 8 and all(p.exitcode == 0 for p in procs)
    assert _max_overlap(ev) <= 2
    # the rule that counts overlap can see more than two (it is no constant)
    assert _max_overlap([(0, "a", "start"), (1, "b", "start"), (2, "c", "start")]) == 3


def test_slots_are_a_no_op_outside_a_scheduled_run(monkeypatch):
    monkeypatch.delenv(cores.ENV_SLOTS, raising=False)
    with cores.cpu_slot():
        assert not cores.holding()
    cores.hold_slot()
    assert not cores.holding()
    with cores.lent_slot():
        pass


def test_a_lent_slot_goes_to_another_process(tmp_path, monkeypatch):
    d = cores.create_slots(tmp_path / "slots", 1)
    monkeypatch.setenv(cores.ENV_SLOTS, str(d))
    log = tmp_path / "log"
    cores.hold_slot()                       # this process takes the only core
    try:
        ctx = multiprocessing.get_context("spawn")
        p = ctx.Process(target=_hold, args=(d, log, "worker", 0.1))
        p.start()
        time.sleep(1.0)
        assert not log.exists()             # it waits: the one slot is held here
        with cores.lent_slot():             # lent while "our workers" compute
            p.join(60)
            assert p.exitcode == 0 and log.exists()
        assert cores.holding()              # taken back
    finally:
        from intent.cores import _held, _release
        if _held.fd is not None:
            _release(_held.fd)
            _held.fd = None


def _build(lock_dir, entry, log, name):
    with cores.building(lock_dir, "key"):
        with open(log, "a") as f:
            f.write(f"{name} start {time.time():.6f}\n")
        if not entry.exists():              # what a cache does: build only when absent
            time.sleep(0.5)
            entry.write_text(name)
        with open(log, "a") as f:
            f.write(f"{name} end {time.time():.6f}\n")


@pytest.mark.slow
def test_one_builder_per_cache_entry(tmp_path):
    log, entry = tmp_path / "log", tmp_path / "entry"
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_build, args=(tmp_path / "locks", entry, log, f"p{i}"))
             for i in range(3)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    ev = _events(log)
    assert _max_overlap(ev) == 1            # never two inside at once
    assert entry.read_text() == ev[0][1]    # the first built it; the others found it


def test_create_slots_refuses_nothing_and_counts(tmp_path):
    d = cores.create_slots(tmp_path / "s", 3)
    assert sorted(p.name for p in d.iterdir()) == ["slot-0.lock", "slot-1.lock", "slot-2.lock"]
    cores.create_slots(d, 1)                # recreated: the old files go
    assert [p.name for p in d.iterdir()] == ["slot-0.lock"]
    with pytest.raises(RuntimeError, match="no slot files"):
        cores._acquire(tmp_path)
