"""A stand-in for run_notebook in the scheduler's tests: records when each notebook ran (it
runs in a process of its own, as a notebook does) and fails the ones named to fail. Two
notebooks named in `meet` wait for each other's start (a rendezvous through files beside the
log, up to MEET_TIMEOUT_S): they both end only if they ran at once, whatever the machine's
speed at starting processes."""
from __future__ import annotations

import time
from pathlib import Path

from intent import cores
from intent.report.results import NotebookResult


MEET_TIMEOUT_S = 60.0


def _meet(log: Path, name: str, partner: str) -> bool:
    """Mark `name` started and wait for `partner`'s mark; False if it never came."""
    Path(f"{log}.{name}.started").touch()
    deadline = time.time() + MEET_TIMEOUT_S
    while time.time() < deadline:
        if Path(f"{log}.{partner}.started").exists():
            return True
        time.sleep(0.02)
    return False


def fake_run(nb_path: Path, log: Path, seconds: dict, fail: tuple = (), meet: dict | None = None,
             interrupt: tuple = (), late: dict | None = None):
    """``late``: name -> the notebooks whose headlines it reads: it waits for them first
    (intent.cores.await_ended, as study.run_headlines does) and logs their states."""
    name = Path(nb_path).stem
    if name in interrupt:          # as if Ctrl-C reached the notebook's process
        raise KeyboardInterrupt(name)
    t0 = time.time()
    met = "-"
    if meet and name in meet:
        met = "met" if _meet(log, name, meet[name]) else "alone"
    if late and late.get(name):
        met = ",".join(f"{n}={s.replace(' ', '_')}"
                       for n, s in cores.await_ended(name, late[name]).items())
    time.sleep(seconds.get(name, 0.2))
    with open(log, "a") as f:
        f.write(f"{name} {t0:.6f} {time.time():.6f} {met}\n")
    ok = name not in fail
    return NotebookResult(name, ok, time.time() - t0, error="" if ok else "failed on purpose")
