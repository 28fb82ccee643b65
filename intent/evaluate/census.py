"""The census of a process's work: every fit it asked for (the cross-validation grid's, and
those of :mod:`intent.models.fit_cache`: deployment models, online retraining), the cache
counters, and the CPU seconds its worker processes spent on its behalf.

A report counts its own run: :func:`snapshot` at its start, :func:`since` at its end.
"""
from __future__ import annotations

import time

import pandas as pd

from ..models import fit_cache as _fit_cache

__all__ = ["cache_stats", "fit_records", "merge_fit_records", "fit_census", "add_worker_cpu",
           "worker_cpu_seconds", "snapshot", "since", "records_since", "prefix_steps_since"]

#: fits of this process found in the cache / run (looked up before running; see cache_stats)
_CACHE_STATS = {"fits_cached": 0, "fits_run": 0}
#: one record per fit of the cross-validation grid this process asked for (run or from the
#: cache), see fit_census; the other fits are in intent.models.fit_cache.FIT_LOG
_FIT_LOG: list[dict] = []
#: CPU seconds of work done for this process in worker processes (fits run there, whole tasks)
_WORKER_CPU = {"seconds": 0.0}


def cache_stats() -> dict:
    """``{"fits_cached": n, "fits_run": m}``: the cross-validation fits this process took
    from the on-disk cache and those it ran, since it started (a report re-rendered from a
    warm cache shows ``fits_run == 0``); ``model_fits_cached`` / ``model_fits_run``: the
    other fits (:mod:`intent.models.fit_cache`)."""
    log = _fit_cache.FIT_LOG
    hits = sum(bool(r["cached"]) for r in log)
    return {**_CACHE_STATS, "model_fits_cached": hits, "model_fits_run": len(log) - hits}


def log_fits(what: str, calls: list, cached: list, results: list) -> None:
    """Record each fit's model, whether it came from the cache, and its training record
    (epochs, epoch bound, fit and CPU seconds and training steps, as measured when it ran)."""
    for c, hit, (_, info) in zip(calls, cached, results):
        _FIT_LOG.append(dict(
            what=what, model=type(c[1]).__name__, cached=bool(hit),
            epochs=int(info.get("epochs") or 0), hit_cap=info.get("hit_cap"),
            fit_seconds=float(info.get("fit_seconds", 0.0)),
            cpu_seconds=float(info.get("cpu_seconds", 0.0)),
            steps=int(info.get("n_train_steps", 0)) * int(info.get("epochs") or 1),
            one_class=bool(info.get("one_class", False))))


def fit_records() -> list[dict]:
    """A copy of this process's fit records, the grid's and the others' (one per fit asked
    for; see :func:`fit_census`), e.g. for a worker process to hand back to the process that
    reports."""
    return [dict(r) for r in _FIT_LOG] + _fit_cache.fit_records()


def merge_fit_records(records: list[dict], *, step_prefix: str = "",
                      cache_counts: dict | None = None) -> None:
    """Add fit records of another process (:func:`fit_records`) to this process's census,
    their step named ``step_prefix + step``; ``cache_counts`` (that process's
    :func:`cache_stats`) is added to this process's cache counters."""
    for r in records:
        _FIT_LOG.append({**r, "what": step_prefix + str(r["what"])})
    for k, v in (cache_counts or {}).items():
        if k in _CACHE_STATS:
            _CACHE_STATS[k] += int(v)


def add_worker_cpu(seconds: float) -> None:
    """Count ``seconds`` of CPU spent for this process in a worker process."""
    _WORKER_CPU["seconds"] += float(seconds)


def worker_cpu_seconds() -> float:
    """CPU seconds spent for this process in worker processes so far."""
    return _WORKER_CPU["seconds"]


def _all_records() -> list[dict]:
    return list(_FIT_LOG) + list(_fit_cache.FIT_LOG)


def fit_census(records: list[dict] | None = None) -> list[dict]:
    """Per (step, model) of this process's fits (or of ``records``): how many, how many from
    the cache, epochs per fit (median, max; models trained by epochs), how many ended at
    their epoch bound rather than by early stopping, the fit and CPU seconds they took when
    they ran (seconds; also for fits now read from the cache), the training steps
    (samples x epochs) per second of fit time, and ``one_class_constant``: the fits whose
    training samples held one class, so that their test samples got the constant score 0.5. What a cold run costs, and where, read off
    any run."""
    records = _all_records() if records is None else records
    if not records:
        return []
    df = pd.DataFrame(records)
    rows = []
    for (what, model), g in df.groupby(["what", "model"], sort=False):
        ep = g.loc[g["epochs"] > 0, "epochs"]
        rows.append(dict(step=what, model=model, fits=int(len(g)),
                         from_cache=int(g["cached"].sum()),
                         epochs_median=float(ep.median()) if len(ep) else None,
                         epochs_max=int(ep.max()) if len(ep) else None,
                         at_epoch_bound=int((g["hit_cap"] == True).sum()),  # noqa: E712
                         one_class_constant=(int((g["one_class"] == True).sum())  # noqa: E712
                                             if "one_class" in g else 0),
                         fit_seconds=round(float(g["fit_seconds"].sum()), 1),
                         cpu_seconds=round(float(g["cpu_seconds"].sum()), 1),
                         steps_per_second=(round(float(g["steps"].sum() / g["fit_seconds"].sum()))
                                           if g["fit_seconds"].sum() > 0 else None)))
    return rows


def snapshot() -> dict:
    """Where this process's counters stand (for :func:`since`): the cache counters, the
    number of fit records of each log, the worker and the process's own CPU seconds."""
    return {"cache": cache_stats(), "grid": len(_FIT_LOG), "models": len(_fit_cache.FIT_LOG),
            "worker_cpu": worker_cpu_seconds(), "cpu": time.process_time()}


def records_since(start: dict) -> list[dict]:
    """The fit records (:func:`fit_records`) added since the :func:`snapshot` ``start``."""
    return ([dict(r) for r in _FIT_LOG[start["grid"]:]]
            + [dict(r) for r in _fit_cache.FIT_LOG[start["models"]:]])


def prefix_steps_since(start: dict, step_prefix: str) -> None:
    """Name the step of every fit record added since the :func:`snapshot` ``start``
    ``step_prefix + step``: fits run in this process named as :func:`merge_fit_records` names
    a worker's (the census does not depend on where a task ran)."""
    for log, n in ((_FIT_LOG, start["grid"]), (_fit_cache.FIT_LOG, start["models"])):
        for r in log[n:]:
            r["what"] = step_prefix + str(r["what"])


def since(start: dict) -> dict:
    """This process's work since the :func:`snapshot` ``start``: ``cache`` (the counters'
    differences), ``fits`` (:func:`fit_census` of the fits asked for since), ``cpu_seconds``
    (``kernel``: this process's own, ``workers``: its worker processes', ``total``)."""
    now = cache_stats()
    recs = records_since(start)
    kernel = time.process_time() - start["cpu"]
    workers = worker_cpu_seconds() - start["worker_cpu"]
    return {"cache": {k: int(v - start["cache"].get(k, 0)) for k, v in now.items()},
            "fits": fit_census(recs),
            "cpu_seconds": {"kernel": round(kernel, 1), "workers": round(workers, 1),
                            "total": round(kernel + workers, 1)}}
