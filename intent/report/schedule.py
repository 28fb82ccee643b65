"""The study as a schedule: which notebook reads which, and the notebooks run side by side.

Each notebook declares what it reads in its ``study.start`` call (``reads=("02-feature-
ablation",)``: report 02's fits feed 03 and 04; 00 builds the coffee data 01-05 read; 06's
robot data feed 07; ...). :func:`dependency_graph` reads those declarations from the
notebooks' sources; :func:`run_scheduled` runs every notebook whose inputs are ready in a
process of its own, up to ``max_parallel`` at once, the longest chain to the end first (by the
last run's times). The machine's cores are shared through :mod:`intent.cores`: each kernel and
each fit worker holds a core while it computes, so the notebooks together never run more than
the machine has cores. Numbers do not depend on the schedule (every computation is seeded,
and no two processes build the same cache entry: :func:`intent.cores.building`).
"""
from __future__ import annotations

import ast
import json
import math
import multiprocessing
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Callable

from .. import cores
from .results import NotebookResult

#: how often (s) the scheduler looks whether a notebook has begun to wait
_POLL_S = 0.5

#: what each notebook's process imports before it runs (``run_notebook``'s modules): loaded once
#: in the run's fork server, so that a notebook's process starts forked from it, not as a
#: new interpreter importing them again (about 5 CPU-seconds a notebook); ``export_warmup``
#: exports an empty notebook there (a process's first export loads nbconvert's templates)
CHILD_PRELOAD = ("intent.report.execute", "intent.report.index", "intent.report.provenance",
                 "intent.study", "jupytext", "papermill", "nbconvert",
                 "intent.report.export_warmup")


def child_context():
    """The multiprocessing context of the notebooks' processes: a fork server with
    :data:`CHILD_PRELOAD` loaded (a fresh, single-threaded process: forking it is safe,
    unlike forking the runner, whose pool has threads)."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(list(CHILD_PRELOAD))
    return ctx


def start_child_server() -> None:
    """Start the notebooks' fork server now (it imports :data:`CHILD_PRELOAD` while the
    runner prepares the run), rather than at the first notebook."""
    from multiprocessing import forkserver

    child_context()
    forkserver.ensure_running()


def _in_environment(env: dict, run_one: Callable, *args):
    """``run_one(*args)`` under the environment ``env`` (the runner's when it submitted): a
    process forked from the fork server has the server's environment, set when the server
    started (an earlier run's, in a process that runs several)."""
    os.environ.clear()
    os.environ.update(env)
    return run_one(*args)


__all__ = ["CHILD_PRELOAD", "child_context", "start_child_server", "declared_reads",
           "dependency_graph", "merged", "critical_path", "simulated_makespan",
           "schedule_priorities", "last_run_times", "census_times", "remaining_estimate",
           "run_scheduled", "progress_line", "NOTEBOOK_START_S", "blocked", "mark_result"]


def declared_reads(nb_path: Path, keyword: str = "reads") -> tuple[str, ...]:
    """The ``reads=`` (or ``keyword=``, e.g. ``reads_headlines``) of the notebook's
    ``study.start(...)`` call (a literal tuple of notebook names; none: ``()``). A notebook
    without that call raises ValueError naming it."""
    tree = ast.parse(Path(nb_path).read_text(), filename=str(nb_path))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "start" and isinstance(node.func.value, ast.Name)
                and node.func.value.id == "study"):
            for kw in node.keywords:
                if kw.arg == keyword:
                    try:
                        return tuple(str(r) for r in ast.literal_eval(kw.value))
                    except ValueError:
                        raise ValueError(f"{nb_path}: study.start({keyword}=...) must be a "
                                         "literal tuple of notebook names") from None
            return ()
    raise ValueError(f"{nb_path}: no study.start(...) call; every notebook begins with one")


def dependency_graph(nbs: list[Path], known: list[str] | None = None,
                     keyword: str = "reads") -> dict[str, tuple[str, ...]]:
    """Notebook name -> the notebooks among ``nbs`` it reads (``keyword``: ``reads``, what
    must end before it starts, or ``reads_headlines``, what it waits for where it reads their
    headlines). A name that is no notebook (``known``: every notebook's name; default those
    of ``nbs``), or a later notebook, is an error naming both: the reports keep their order,
    so a notebook reads only earlier ones. Notebooks outside ``nbs`` (a run of some of them)
    are taken as done."""
    order = {p.stem: i for i, p in enumerate(nbs)}
    known = set(known if known is not None else order)
    graph = {}
    for p in nbs:
        reads = declared_reads(p, keyword)
        for r in reads:
            if r not in known:
                raise ValueError(f"{p.name} declares {keyword}={r!r}, which is no notebook "
                                 f"(known: {', '.join(sorted(known))})")
            if r in order and order[r] >= order[p.stem]:
                raise ValueError(f"{p.name} declares it reads {r}, which comes after it: a "
                                 "notebook reads only earlier ones (rename to reorder)")
        graph[p.stem] = tuple(r for r in reads if r in order)
    return graph


def critical_path(graph: dict[str, tuple[str, ...]], seconds: dict[str, float]) -> dict[str, float]:
    """Per notebook, its time plus the longest chain of notebooks that read it (directly or
    not) after it: run the longest first and the run ends soonest."""
    readers = {n: [m for m, deps in graph.items() if n in deps] for n in graph}
    memo: dict[str, float] = {}

    def path(n: str) -> float:
        if n not in memo:
            memo[n] = seconds.get(n, 1.0) + max((path(m) for m in readers[n]), default=0.0)
        return memo[n]

    return {n: path(n) for n in graph}


def last_run_times(out_dir: Path, slots: int = 2) -> dict[str, dict]:
    """What each notebook would take cold, by the last run written to ``out_dir`` (its
    ``NN-*.json``, read before this run replaces them): the runner's estimates. The fits that
    run read from the cache are added back at the CPU seconds they cost when they ran (each
    fit's record keeps them), over ``slots`` cores for the wall time, so that a warm re-render
    still estimates a cold run."""
    out = {}
    for f in sorted(Path(out_dir).glob("[0-9][0-9]-*.json")):
        try:
            d = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        cached = sum(float(r.get("cpu_seconds") or 0.0) * r.get("from_cache", 0) / r["fits"]
                     for r in d.get("fits") or [] if r.get("fits"))
        wall = float(d.get("seconds") or 0.0)
        cpu = (d.get("cpu_seconds") or {}).get("total")
        out[f.stem] = {"seconds": wall + cached / max(1, slots),
                       "cpu_seconds": (wall if cpu is None else float(cpu)) + cached}
    return out


def simulated_makespan(prio: dict[str, float], graph: dict, late: dict, seconds: dict,
                       seats: int) -> float:
    """The wall time of a run that starts the ready notebooks by ``prio`` (highest first), by
    the times ``seconds`` (unknown: 1 s), ``seats`` notebooks computing at once. A headline
    reader (``late``) computes its own time, then leaves its seat and ends when the last of
    what it reads has ended. What :func:`run_scheduled` does, simulated: to compare orders."""
    sec = {n: float(seconds.get(n, 1.0)) for n in graph}
    end: dict[str, float] = {}
    computing: dict[str, float] = {}      # name -> end of its own work
    waiting: set = set()
    now, pending = 0.0, set(graph)
    while pending or computing or waiting:
        for n in [n for n in waiting if all(d in end for d in late.get(n, ()))]:
            waiting.discard(n)
            end[n] = now
        ready = sorted((n for n in pending if all(d in end for d in graph[n])),
                       key=lambda n: -prio.get(n, 0.0))
        while ready and len(computing) < seats:
            n = ready.pop(0)
            pending.discard(n)
            computing[n] = now + sec[n]
        if not computing:      # nothing runs, so no wait can end and nothing more start
            break
        now = min(computing.values())
        for n in [n for n, t in computing.items() if t <= now]:
            del computing[n]
            if late.get(n):
                waiting.add(n)
            else:
                end[n] = now
    return max(end.values(), default=0.0)


def schedule_priorities(graph: dict, late: dict | None, seconds: dict,
                        seats: int) -> dict[str, float]:
    """The order to start ready notebooks in: of the longest chain through what each must
    wait for (start and headline reads), through its start reads only, or the first with
    the headline readers ahead of all (their own work while what they wait for runs), the
    one whose simulated run ends soonest (:func:`simulated_makespan`; a tie keeps the
    first)."""
    late = late or {}
    through = critical_path(merged(graph, late), seconds)
    top = max(through.values(), default=0.0)
    orders = [through, critical_path(graph, seconds),
              # the headline readers first: their own work while the chains they wait for run
              {n: v + top if late.get(n) else v for n, v in through.items()}]
    return min(orders, key=lambda p: simulated_makespan(p, graph, late, seconds, seats))


#: seconds a notebook's process spends outside its cells (the kernel's start, the export): the
#: runner's time of each notebook less its own, 3.9-6.3 s per notebook in a quick run
NOTEBOOK_START_S = 5.0


def census_times(path: Path) -> dict[str, dict]:
    """Each report's time and CPU seconds in a run's census (``benchmarks/census.py``'s
    ``reproduce_<mode>.json``), as :func:`last_run_times` gives them; ``{}`` without it. The
    time is the lesser of its wall and CPU seconds (its own work, without the wait of a
    headline reader, whose wall includes it, or the second core of a notebook fitting in two
    workers) and :data:`NOTEBOOK_START_S`."""
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}
    out = {}
    for r in doc.get("per_report") or []:
        if r.get("report"):
            own = min(float(r.get("wall_seconds") or 0.0), float(r.get("cpu_seconds") or math.inf))
            out[r["report"]] = {"seconds": NOTEBOOK_START_S + own,
                                "cpu_seconds": float(r.get("cpu_seconds") or 0.0)}
    return out


def remaining_estimate(left: list[str], graph: dict, last: dict, slots: int,
                       running: dict[str, float] | None = None) -> float | None:
    """Seconds the notebooks ``left`` (not finished; ``running``: name -> seconds they have
    run) will take by the last run's times: the longer of their longest chain and their CPU
    seconds over ``slots`` cores; None without a last run for each of them."""
    if not left or any(n not in last for n in left):
        return None if left else 0.0
    running = running or {}
    wall = {n: max(0.0, last[n]["seconds"] - running.get(n, 0.0)) for n in left}
    cpu = sum(max(0.0, last[n]["cpu_seconds"] - running.get(n, 0.0)) for n in left)
    sub = {n: tuple(d for d in graph.get(n, ()) if d in wall) for n in left}
    chain = max(critical_path(sub, wall).values())
    return max(chain, cpu / max(1, slots))


def blocked(name: str, graph: dict, done: dict, not_run: list, failed: bool,
            keep_going: bool) -> bool:
    """Whether notebook ``name`` is not to run: a notebook it reads failed or was not run, or,
    without ``keep_going``, any notebook failed. The one rule of both runners."""
    return (failed and not keep_going) or any(
        d in not_run or (d in done and not done[d].ok) for d in graph.get(name, ()))


def mark_result(r: NotebookResult) -> None:
    """Mark that notebook ``r.name`` ended, well or not (:func:`intent.cores.mark_ended`, what
    its headline readers wait for). Both runners mark so."""
    cores.mark_ended(r.name, "ok" if r.ok else "failed")


def merged(graph: dict, late: dict | None) -> dict[str, tuple[str, ...]]:
    """Each notebook's start reads and headline reads together (what it needs to end)."""
    return {n: tuple(dict.fromkeys(graph.get(n, ()) + (late or {}).get(n, ()))) for n in graph}


def run_scheduled(nbs: list[Path], run_one: Callable, args: tuple, *, graph: dict,
                  max_parallel: int, slots: int, keep_going: bool, last: dict,
                  echo: Callable | None, t0: float, record: dict | None = None,
                  order_by: dict | None = None, late: dict | None = None
                  ) -> tuple[list[NotebookResult], list[str], dict]:
    """Run ``run_one(nb, *args)`` for every notebook of ``nbs`` in processes of their own, a
    notebook once every notebook it reads (``graph``) has finished well, up to
    ``max_parallel`` at once, in the order of :func:`schedule_priorities` (of the three
    candidate orders, the one whose simulated run by the ``last`` run's times ends soonest).
    ``late``: the notebooks each reads only the headlines of
    (``reads_headlines``): it may start before they end, and waits for them where it reads
    them (:func:`intent.cores.await_ended`); a notebook waiting there leaves its seat to
    another. Returns the results (in the notebooks' order), the notebooks not run
    (:func:`blocked`) and each notebook's start and end (s from ``t0``). ``record`` (a dict)
    is filled as the run goes (``done``: name -> result, ``not_run``, ``timeline``): after an
    interrupt it holds the notebooks that finished. ``order_by``: the times that set the
    order when ``last`` has none (a first run: the committed census of its mode); the
    estimates of the rest come from ``last`` only."""
    by_name = {p.stem: p for p in nbs}
    needs = merged(graph, late)
    times = {n: v["seconds"] for n, v in (last or order_by or {}).items()}
    prio = schedule_priorities(graph, late, times, max_parallel)
    record = {} if record is None else record
    done, not_run, timeline = (record.setdefault(k, v()) for k, v in
                               (("done", dict), ("not_run", list), ("timeline", dict)))
    pending, running = list(by_name), {}
    failed = False
    with ProcessPoolExecutor(max_workers=len(nbs), mp_context=child_context(),
                             max_tasks_per_child=1) as pool:
        try:
            while pending or running:
                for n in [n for n in pending
                          if blocked(n, needs, done, not_run, failed, keep_going)]:
                    pending.remove(n)
                    not_run.append(n)
                    cores.mark_ended(n, "not run")
                ready = sorted((n for n in pending if all(d in done for d in graph[n])),
                               key=lambda n: -prio.get(n, 0.0))
                if not ready and not running:      # nothing can start: the rest is not run
                    for n in pending:
                        cores.mark_ended(n, "not run")
                    not_run.extend(pending)
                    pending.clear()
                    break
                waiting = cores.waiting_now()
                while ready and sum(m not in waiting for m in running.values()) < max_parallel:
                    n = ready.pop(0)
                    pending.remove(n)
                    timeline[n] = {"start_s": round(time.perf_counter() - t0, 1)}
                    running[pool.submit(_in_environment, dict(os.environ), run_one, by_name[n],
                                        *args)] = n
                    if echo:
                        echo(f"  start {n} ({', '.join(running.values())} running)", flush=True)
                if not running:
                    continue
                # a short timeout where a notebook may begin to wait (it frees its seat)
                finished, _ = wait(list(running), return_when=FIRST_COMPLETED,
                                   timeout=_POLL_S if any((late or {}).values()) else None)
                for fut in finished:
                    n = running.pop(fut)
                    r = fut.result()
                    done[n] = r
                    timeline[n]["end_s"] = round(time.perf_counter() - t0, 1)
                    mark_result(r)
                    failed = failed or not r.ok
                    if echo:
                        progress_line(echo, r, len(done), len(nbs), t0, pending, running, needs,
                                      last, slots, timeline)
        except BaseException:
            for fut in running:
                fut.cancel()
            raise
    results = [done[p.stem] for p in nbs if p.stem in done]
    return results, [p.stem for p in nbs if p.stem in not_run], timeline


def progress_line(echo, r: NotebookResult, k: int, n: int, t0: float, pending, running, graph,
              last, slots, timeline) -> None:
    """One line per finished notebook: its time, the run's so far and the estimate of the
    rest (by the last run's times)."""
    now = time.perf_counter() - t0
    ran = {m: now - timeline[m]["start_s"] for m in running.values()}
    rest = remaining_estimate(list(pending) + list(running.values()), graph, last, slots, ran)
    left = ("" if rest is None else
            f"; about {rest:.0f} s left by the last run's times" if rest else "; done")
    echo(f"[{k}/{n}] {r.name}: {'ok' if r.ok else 'FAILED'} in {r.seconds:.1f} s"
         + (f", {r.html_bytes / 1e6:.2f} MB" if r.ok else "")
         + f" (run {now:.0f} s so far{left})", flush=True)
    for w in r.warnings:
        echo("    stderr: " + " | ".join(w.strip().splitlines()[-2:])[:300])
    if not r.ok:
        echo("    " + r.error)
