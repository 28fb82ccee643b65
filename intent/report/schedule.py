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
import multiprocessing
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Callable

from .results import NotebookResult

#: what each notebook's process imports before it runs (``run_notebook``'s modules): loaded once
#: in the run's fork server, so that a notebook's process starts forked from it, not as a
#: new interpreter importing them again (about 5 CPU-seconds a notebook)
CHILD_PRELOAD = ("intent.report.runner", "papermill", "nbconvert")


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


__all__ = ["CHILD_PRELOAD", "child_context", "start_child_server", "declared_reads", "dependency_graph", "critical_path", "last_run_times",
           "remaining_estimate", "run_scheduled", "progress_line"]


def declared_reads(nb_path: Path) -> tuple[str, ...]:
    """The ``reads=`` of the notebook's ``study.start(...)`` call (a literal tuple of notebook
    names; none: ``()``). A notebook without that call raises ValueError naming it."""
    tree = ast.parse(Path(nb_path).read_text(), filename=str(nb_path))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "start" and isinstance(node.func.value, ast.Name)
                and node.func.value.id == "study"):
            for kw in node.keywords:
                if kw.arg == "reads":
                    try:
                        return tuple(str(r) for r in ast.literal_eval(kw.value))
                    except ValueError:
                        raise ValueError(f"{nb_path}: study.start(reads=...) must be a literal "
                                         "tuple of notebook names") from None
            return ()
    raise ValueError(f"{nb_path}: no study.start(...) call; every notebook begins with one")


def dependency_graph(nbs: list[Path], known: list[str] | None = None) -> dict[str, tuple[str, ...]]:
    """Notebook name -> the notebooks among ``nbs`` it reads. A name that is no notebook
    (``known``: every notebook's name; default those of ``nbs``), or a later notebook, is an
    error naming both: the reports keep their order, so a notebook reads only earlier ones.
    Notebooks outside ``nbs`` (a run of some of them) are taken as done."""
    order = {p.stem: i for i, p in enumerate(nbs)}
    known = set(known if known is not None else order)
    graph = {}
    for p in nbs:
        reads = declared_reads(p)
        for r in reads:
            if r not in known:
                raise ValueError(f"{p.name} declares reads={r!r}, which is no notebook "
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


def run_scheduled(nbs: list[Path], run_one: Callable, args: tuple, *, graph: dict,
                  max_parallel: int, slots: int, keep_going: bool, last: dict,
                  echo: Callable | None, t0: float, record: dict | None = None,
                  order_by: dict | None = None) -> tuple[list[NotebookResult], list[str], dict]:
    """Run ``run_one(nb, *args)`` for every notebook of ``nbs`` in processes of their own, a
    notebook once every notebook it reads has finished well, up to ``max_parallel`` at once,
    the longest chain first (:func:`critical_path` of the ``last`` run's times). Returns the
    results (in the notebooks' order), the notebooks not run (:func:`blocked`) and each
    notebook's start and end (s from ``t0``). ``record`` (a dict) is filled as the run goes
    (``done``: name -> result, ``not_run``, ``timeline``): after an interrupt it holds the
    notebooks that finished. ``order_by``: the times that set the order when ``last`` has
    none (a first quick run: the committed full run's, whose proportions are the study's);
    the estimates of the rest come from ``last`` only."""
    by_name = {p.stem: p for p in nbs}
    prio = critical_path(graph, {n: v["seconds"] for n, v in (last or order_by or {}).items()})
    record = {} if record is None else record
    done, not_run, timeline = (record.setdefault(k, v()) for k, v in
                               (("done", dict), ("not_run", list), ("timeline", dict)))
    pending, running = list(by_name), {}
    failed = False
    with ProcessPoolExecutor(max_workers=max_parallel, mp_context=child_context(),
                             max_tasks_per_child=1) as pool:
        try:
            while pending or running:
                for n in [n for n in pending
                          if blocked(n, graph, done, not_run, failed, keep_going)]:
                    pending.remove(n)
                    not_run.append(n)
                ready = sorted((n for n in pending if all(d in done for d in graph[n])),
                               key=lambda n: -prio.get(n, 0.0))
                if not ready and not running:      # nothing can start: the rest is not run
                    not_run.extend(pending)
                    pending.clear()
                    break
                while ready and len(running) < max_parallel:
                    n = ready.pop(0)
                    pending.remove(n)
                    timeline[n] = {"start_s": round(time.perf_counter() - t0, 1)}
                    running[pool.submit(_in_environment, dict(os.environ), run_one, by_name[n],
                                         *args)] = n
                    if echo:
                        echo(f"  start {n} ({', '.join(running.values())} running)", flush=True)
                if not running:
                    continue
                finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
                for fut in finished:
                    n = running.pop(fut)
                    r = fut.result()
                    done[n] = r
                    timeline[n]["end_s"] = round(time.perf_counter() - t0, 1)
                    failed = failed or not r.ok
                    if echo:
                        progress_line(echo, r, len(done), len(nbs), t0, pending, running, graph,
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
