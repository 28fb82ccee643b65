"""A stand-in for run_notebook in the scheduler's tests: records when each notebook ran (it
runs in a process of its own, as a notebook does) and fails the ones named to fail."""
from __future__ import annotations

import time
from pathlib import Path

from intent.report.results import NotebookResult


def fake_run(nb_path: Path, log: Path, seconds: dict, fail: tuple = ()):
    name = Path(nb_path).stem
    t0 = time.time()
    time.sleep(seconds.get(name, 0.2))
    with open(log, "a") as f:
        f.write(f"{name} {t0:.6f} {time.time():.6f}\n")
    ok = name not in fail
    return NotebookResult(name, ok, time.time() - t0, error="" if ok else "failed on purpose")
