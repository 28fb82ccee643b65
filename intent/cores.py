"""The machine's cores as slots that every process of a run shares (a job server).

`make reproduce` runs notebooks side by side (:mod:`intent.report.schedule`), and each
notebook's fit grid runs in worker processes. So that together they never run more
computations at once than the machine has cores, and never leave a core idle while work is
waiting, every computation holds a *slot* while it runs: the report runner creates one lock
file per core in a directory named by :data:`ENV_SLOTS` (inherited by the kernels and their
workers); a process holds a slot by an exclusive ``flock`` on one of the files (the kernel
while it runs its cells; a worker while it runs a task). A kernel that hands work to its
workers lends its slot while it waits (:func:`lent_slot`), so its workers can take it.

Slots are held per thread (the SSL loop retrains seeds in threads: each takes a slot).
Without :data:`ENV_SLOTS` (the tests, a notebook opened in JupyterLab, the command line)
every function here does nothing: the slots exist only inside a scheduled run. A slot is
released by the operating system when its process ends, so a crashed worker frees its core.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import random
import threading
import time
from pathlib import Path

__all__ = ["ENV_SLOTS", "create_slots", "slots_dir", "holding", "cpu_slot", "hold_slot",
           "lent_slot", "slot_wait_seconds", "building", "mark_ended", "ended", "waiting_now",
           "await_ended", "OUTSIDE_RUN"]

#: environment variable: the directory of the run's slot files (set by the report runner)
ENV_SLOTS = "INTENT_CPU_SLOTS"
_POLL_S = 0.02

#: environment variable: the fit workers of a notebook (its ``n_jobs``; the runner's quick mode
#: sets 1)
ENV_N_JOBS = "INTENT_N_JOBS"


def default_n_jobs() -> int:
    """Parallel fits: ``$INTENT_N_JOBS`` if set, else min(2, cores). Every fit runs torch and
    the BLAS on one thread (the LSTM's ``n_threads=1``; joblib's worker processes limit
    BLAS/OpenMP to cores // n_jobs), so n_jobs workers use n_jobs cores."""
    env = os.environ.get(ENV_N_JOBS)
    if env:
        return max(1, int(env))
    return max(1, min(2, os.cpu_count() or 1))


class _Held(threading.local):
    fd = None            # the slot file this thread holds (None: none)


_held = _Held()
_waited = {"seconds": 0.0}


def create_slots(directory: str | os.PathLike, n: int) -> Path:
    """A slot directory with ``n`` slot files (one per core); returns it."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    for old in d.glob("slot-*.lock"):
        old.unlink()
    for i in range(int(n)):
        (d / f"slot-{i}.lock").touch()
    return d


def slots_dir() -> Path | None:
    """The run's slot directory, or None outside a scheduled run."""
    d = os.environ.get(ENV_SLOTS)
    return Path(d) if d else None


def holding() -> bool:
    """Whether this thread holds a slot now."""
    return _held.fd is not None


def _acquire(d: Path) -> int:
    files = sorted(d.glob("slot-*.lock"))
    if not files:
        raise RuntimeError(f"{d}: no slot files (slot-N.lock); the report runner makes them")
    t0 = time.perf_counter()
    while True:
        for f in random.sample(files, len(files)):
            fd = os.open(f, os.O_RDWR)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                continue
            _waited["seconds"] += time.perf_counter() - t0
            return fd
        time.sleep(_POLL_S)


def _release(fd: int) -> None:
    fcntl.flock(fd, fcntl.LOCK_UN)
    os.close(fd)


@contextlib.contextmanager
def cpu_slot():
    """Hold a slot for the block (waiting for a free one), in this thread; a thread already
    holding one (a kernel fitting in-process) takes no second."""
    d = slots_dir()
    if d is None or _held.fd is not None:
        yield
        return
    _held.fd = _acquire(d)
    try:
        yield
    finally:
        fd, _held.fd = _held.fd, None
        _release(fd)


def hold_slot() -> None:
    """Take a slot and keep it for the rest of the process (a notebook kernel from its first
    cell, :func:`intent.study.start`); nothing outside a scheduled run or when held."""
    d = slots_dir()
    if d is not None and _held.fd is None:
        _held.fd = _acquire(d)


@contextlib.contextmanager
def lent_slot():
    """Give this process's slot up for the block (while its workers compute) and take one
    again after; nothing when it holds none."""
    fd = _held.fd
    if fd is None:
        yield
        return
    _held.fd = None
    _release(fd)
    try:
        yield
    finally:
        _held.fd = _acquire(slots_dir())


def slot_wait_seconds() -> float:
    """Seconds this process has waited for a slot (the run's contention, per process)."""
    return _waited["seconds"]


@contextlib.contextmanager
def building(directory: str | os.PathLike, key: str):
    """One builder at a time for the cache entry ``key`` across processes (an exclusive
    ``flock`` on ``<directory>/<key>.lock``): a second process asking for the same entry
    waits, then finds it built. While it waits it lends its CPU slot (:func:`lent_slot`), so
    no core idles and no two processes wait on each other. Works with or without slots."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    fd = os.open(d / f"{key}.lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            with lent_slot():
                fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


# --------------------------------------------------------------------------------------------
# notebooks that read another's headline while it may still run (study.start(reads_headlines=))

#: the state the runner marks for a notebook that is not part of the run (``--only``)
OUTSIDE_RUN = "outside the run"


def _marks(kind: str) -> Path | None:
    d = slots_dir()
    return None if d is None else d / kind


def mark_ended(name: str, state: str) -> None:
    """The runner's mark that notebook ``name`` has ended in this run: ``ok``, ``failed``,
    ``not run`` or :data:`OUTSIDE_RUN` (nothing outside a scheduled run)."""
    d = _marks("ended")
    if d is not None:
        d.mkdir(exist_ok=True)
        tmp = d / f".{name}.tmp"
        tmp.write_text(state)
        os.replace(tmp, d / name)


def ended() -> dict[str, str]:
    """Notebook name -> its state, of every notebook the runner marked ended."""
    d = _marks("ended")
    if d is None or not d.exists():
        return {}
    return {p.name: p.read_text() for p in d.iterdir() if not p.name.startswith(".")}


def waiting_now() -> set[str]:
    """The notebooks waiting in :func:`await_ended` now (the scheduler starts another
    notebook in the seat of each)."""
    d = _marks("waiting")
    return set() if d is None or not d.exists() else {p.name for p in d.iterdir()}


def await_ended(me: str, names) -> dict[str, str]:
    """Wait until the runner has marked every notebook of ``names`` ended, then return their
    states. Meanwhile notebook ``me`` lends its core (:func:`lent_slot`) and says it waits
    (:func:`waiting_now`). Outside a scheduled run: at once, ``{}``."""
    names = tuple(names)
    if slots_dir() is None or not names:
        return {}
    if any(n not in ended() for n in names):
        flag = _marks("waiting") / me
        flag.parent.mkdir(exist_ok=True)
        flag.touch()
        try:
            with lent_slot():
                while any(n not in ended() for n in names):
                    time.sleep(10 * _POLL_S)
        finally:
            flag.unlink(missing_ok=True)
    states = ended()
    return {n: states[n] for n in names}
