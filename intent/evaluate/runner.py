"""Cross-validation machinery: folds, cached and parallel fits (paper, sec. 4.1.1).

:func:`cross_val_predict_sequences` -- out-of-fold probability of every sample, 5 evenly sized,
non-overlapping groups of *sequences* (:func:`fold_assignment`; by person where the data know
who is who); :func:`fit_predict` -- train on one data set, predict another.

Fitted results (:func:`intent.evaluate.fitting.fit_predict_task`) are cached on disk
(:func:`intent.cache.memory`), keyed by the feature matrix, labels, sequence ids, the
training/test rows, the estimator's parameters and the code the fit runs
(:func:`intent.cache.code_key`), so re-rendering a report does not retrain. The fits
run in parallel worker processes (:func:`default_n_jobs`), or on a Dask cluster named by
``$DASK_SCHEDULER``.
"""
from __future__ import annotations

import contextlib
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path

import joblib
import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.model_selection import StratifiedGroupKFold

from .. import models as _models
from .. import arithmetic
from ..cache import code_key, code_of, memory
from ..features import feature_matrix
from ..progress import bar
from .. import cores
from ..cores import ENV_N_JOBS, default_n_jobs  # noqa: F401 (re-exported)
from .census import _CACHE_STATS, add_worker_cpu, log_fits
from .fitting import fit_predict_task
from .metrics import predictions_frame, scored_mask

log = logging.getLogger("intent")

# =============================================================================================
# infrastructure: jobs, cache
# =============================================================================================

#: environment variable naming a Dask scheduler (``host:port``); when set, the fit grid runs
#: on that cluster through joblib's ``dask`` backend instead of local worker processes
ENV_DASK_SCHEDULER = "DASK_SCHEDULER"
#: seconds to wait for the Dask scheduler before the run fails naming it
#: (``$DASK_CONNECT_TIMEOUT_S``, default 20)
ENV_DASK_CONNECT_TIMEOUT = "DASK_CONNECT_TIMEOUT_S"
DASK_CONNECT_TIMEOUT_S = 20.0
_DASK_CLIENTS: dict = {}


def dask_scheduler() -> str | None:
    """The Dask scheduler address of ``$DASK_SCHEDULER`` (``host:port`` or
    ``tcp://host:port``), or None: fits run locally."""
    addr = (os.environ.get(ENV_DASK_SCHEDULER) or "").strip()
    return addr or None


def dask_connect_timeout_s() -> float:
    """Seconds to wait for the Dask scheduler: ``$DASK_CONNECT_TIMEOUT_S`` (a positive number),
    else :data:`DASK_CONNECT_TIMEOUT_S`."""
    raw = (os.environ.get(ENV_DASK_CONNECT_TIMEOUT) or "").strip()
    if not raw:
        return DASK_CONNECT_TIMEOUT_S
    try:
        value = float(raw)
    except ValueError:
        value = float("nan")
    if not value > 0:
        raise ValueError(f"{ENV_DASK_CONNECT_TIMEOUT}={raw!r}: give the seconds to wait for the "
                         f"Dask scheduler as a positive number (default "
                         f"{DASK_CONNECT_TIMEOUT_S:g}), or unset it")
    return value


def dask_client(address: str):
    """A ``distributed.Client`` connected to ``address`` (one per address and process)."""
    if address not in _DASK_CLIENTS or _DASK_CLIENTS[address].status != "running":
        try:
            from distributed import Client
        except ImportError as e:  # pragma: no cover - pinned in requirements.txt
            raise RuntimeError(f"{ENV_DASK_SCHEDULER}={address} is set but the 'distributed' "
                               "package is missing: pip install -r "
                               "environment/requirements.txt") from e
        try:
            timeout_s = dask_connect_timeout_s()
            _DASK_CLIENTS[address] = Client(address, timeout=f"{timeout_s}s",
                                            set_as_default=False)
        except OSError as e:
            raise RuntimeError(f"cannot reach the Dask scheduler {address} named by "
                               f"${ENV_DASK_SCHEDULER} within {timeout_s:g} s "
                               f"(${ENV_DASK_CONNECT_TIMEOUT}): {e}; start one (dask scheduler) "
                               "or unset the variable to run locally") from e
    return _DASK_CLIENTS[address]


def task_memory(cache) -> joblib.Memory | None:
    """The cache of the cross-validation fits (:func:`intent.cache.memory` ``evaluate``)."""
    return memory("evaluate", cache)


def task_key(estimator, *inputs) -> str:
    """The cache key of ``estimator`` fitted by :func:`fit_predict_task` on ``inputs`` (the
    design's key, the rows): the code both run (:func:`intent.cache.code_key` of the fit and
    of the estimator's classes, :func:`intent.cache.code_of`), the estimator's class and
    parameters, the inputs."""
    return content_hash(code_key(fit_predict_task, *code_of(estimator)),
                        type(estimator).__name__, estimator.get_params(deep=True), *inputs)


def clear_cache(cache=True) -> None:
    """Delete the cached fits (``CACHE_DIR/evaluate``, or the directory ``cache``)."""
    mem = task_memory(cache)
    if mem is not None:
        mem.clear(warn=False)


def resolve_model(model, seed: int):
    """A model as the protocol takes it: a name (``make_model(name, seed=seed)``), an
    estimator (cloned), or a ``(name, estimator)`` pair (the estimator, cloned, reported under
    the name: two estimators of one class, e.g. an RF and an MLP with their own settings)."""
    if isinstance(model, tuple):
        model = model[1]
    if isinstance(model, str):
        return _models.make_model(model, seed=seed)
    return clone(model)


def model_name(model) -> str:
    if isinstance(model, tuple):
        return str(model[0])
    if isinstance(model, str):
        return model.lower()
    return type(model).__name__


_CACHED = {}
def _task_fn(cache):
    mem = task_memory(cache)
    if mem is None:
        return fit_predict_task
    loc = str(mem.location)
    if loc not in _CACHED:
        _CACHED[loc] = mem.cache(fit_predict_task,
                                 ignore=["estimator", "X", "y", "g", "w", "train_rows",
                                         "test_rows"])
    return _CACHED[loc]


def content_hash(*objs) -> str:
    return joblib.hash(objs)


@dataclass
class Design:
    """Feature matrix, labels, sequence ids and loss weights (1 = scored, 0 = history) of a
    data set for one feature set."""

    X: np.ndarray
    y: np.ndarray
    g: np.ndarray
    w: np.ndarray
    key: str

    @classmethod
    def of(cls, data, feature_set: str):
        s = data.samples
        X = feature_matrix(s, feature_set)
        y = s["interacts"].to_numpy(dtype=np.int64)
        g = s["sequence_id"].to_numpy()
        w = scored_mask(s).astype(np.float64)
        return cls(X, y, g, w, content_hash(X, y, g, w))

    def rows(self, sequence_ids) -> np.ndarray:
        return np.flatnonzero(np.isin(self.g, np.asarray(sequence_ids)))


def _guarded(fn, lock_dir, call):
    """One task, where it runs (this process or a worker): the build lock of its cache entry
    (:func:`intent.cores.building`: no two processes compute the same fit at once), a CPU
    slot (:func:`intent.cores.cpu_slot`), the task. Returns ``(result, ran, cpu_seconds)``:
    ``ran`` False when the entry was in the cache (built meanwhile by another process)."""
    lock = cores.building(lock_dir, call[0]) if lock_dir is not None else contextlib.nullcontext()
    with lock:
        hit = lock_dir is not None and bool(fn.check_call_in_cache(*call))
        with cores.cpu_slot():
            c0 = time.process_time()
            out = fn(*call)
            return out, not hit, time.process_time() - c0


def run_tasks(tasks: list[tuple], cache, n_jobs: int | None, what: str = "fits"):
    """Run (estimator, design, train_rows, test_rows) tasks, cached and in parallel."""
    fn = _task_fn(cache)
    calls = []
    for est, des, tr, te in tasks:
        key = task_key(est, des.key, tr, te)
        calls.append((key, est, des.X, des.y, des.g, des.w, tr, te))
    lock_dir = None if fn is fit_predict_task else Path(task_memory(cache).location) / "locks"
    n_jobs = default_n_jobs() if n_jobs is None else int(n_jobs)
    scheduler = dask_scheduler()
    t0 = time.perf_counter()
    # a bar over the fits only for a person at a terminal (never in a notebook kernel, whose
    # stderr is no terminal, nor in CI or redirected output: intent.progress)
    if scheduler is None and (n_jobs <= 1 or len(calls) <= 1):
        res = [_guarded(fn, lock_dir, c) for c in bar(calls, total=len(calls), desc=what,
                                                       unit="fit", enabled=len(calls) > 1)]
    else:
        # sequence models first, largest training sets first: the long tasks go first so
        # the workers finish together
        order = sorted(range(len(calls)),
                       key=lambda i: (not getattr(calls[i][1], "is_sequence_model", False),
                                      -len(calls[i][6])))
        res = [None] * len(calls)
        for i, r in zip(order, _run_parallel(fn, lock_dir, [calls[i] for i in order], n_jobs,
                                             scheduler, what)):
            res[i] = r
    out = [r[0] for r in res]
    cached = [not r[1] for r in res]
    _CACHE_STATS["fits_cached"] += sum(cached)
    _CACHE_STATS["fits_run"] += len(calls) - sum(cached)
    log_fits(what, calls, cached, out)
    log.debug("%d %s in %.1f s%s", len(calls), what, time.perf_counter() - t0,
              f" on {scheduler}" if scheduler else "")
    return out


def _run_parallel(fn, lock_dir, calls: list, n_jobs: int, scheduler, what: str) -> list:
    """``_guarded(fn, lock_dir, c)`` of every call in worker processes (``n_jobs`` local
    workers, this process's CPU slot lent to them meanwhile, their CPU seconds counted in the
    census), or on the Dask cluster ``scheduler``."""
    if scheduler is not None:
        # every fit is a task on the cluster (the large arrays are scattered once); each
        # fit is seeded and single-threaded, so the numbers equal a local run's. The
        # cache is the workers' (same CACHE_DIR path: shared with a local cluster).
        client = dask_client(scheduler)
        # every worker (those that joined since too) must compute with this run's
        # kernels (intent.arithmetic), or its fits would give other numbers
        arithmetic.check_workers(client)
        hits = [lock_dir is not None and bool(fn.check_call_in_cache(*c)) for c in calls]
        with joblib.parallel_config(backend="dask", client=client):
            out = joblib.Parallel(n_jobs=-1)(joblib.delayed(fn)(*c) for c in calls)
        return [(r, not h, 0.0) for r, h in zip(out, hits)]
    jobs = (joblib.delayed(_guarded)(fn, lock_dir, c) for c in calls)
    with cores.lent_slot():
        res = list(bar(joblib.Parallel(n_jobs=n_jobs, max_nbytes="1M",
                                       return_as="generator")(jobs),
                       total=len(calls), desc=what, unit="fit"))
    add_worker_cpu(sum(r[2] for r in res))
    return res


def fit_predict(model, train, test, feature_set: str, *, seed: int = 0, cache=True):
    """Fit ``model`` on LabelledData ``train`` and return the predictions frame on ``test``.

    Parameters
    ----------
    model : a name for :func:`intent.make_model` or an unfitted estimator.
    train, test : :class:`intent.LabelledData`.
    feature_set : ``f1`` ... ``f6``.
    """
    est = resolve_model(model, seed)
    dtr, dte = Design.of(train, feature_set), Design.of(test, feature_set)
    both = Design(np.vstack([dtr.X, dte.X]), np.r_[dtr.y, dte.y],
                   np.r_[_tag(dtr.g, "a"), _tag(dte.g, "b")], np.r_[dtr.w, dte.w],
                   content_hash(dtr.key, dte.key))
    tr = np.arange(len(dtr.y))
    te = np.arange(len(dtr.y), len(both.y))
    (p, info), = run_tasks([(est, both, tr, te)], cache, 1)
    pred = predictions_frame(test, p)
    pred.attrs.update(model=model_name(model), feature_set=feature_set, fit=info)
    return pred


def _tag(g, prefix):
    """Distinct group ids for two data sets stacked together (their sequence ids may
    coincide): integer ids of the second set ("b") are shifted to negatives."""
    g = np.asarray(g)
    if np.issubdtype(g.dtype, np.integer):
        return g.astype(np.int64) if prefix == "a" else -1 - g.astype(np.int64)
    return np.array([f"{prefix}{v}" for v in g], dtype=object)


# =============================================================================================
# folds and cross-validated predictions
# =============================================================================================

#: how folds are formed: ``sequence`` (the paper's protocol), ``person`` (no person in two
#: folds; needs a ``person`` column), ``auto`` (person when the data know who is who and hold at
#: least as many persons as folds, else sequence)
FOLD_GROUPINGS = ("auto", "person", "sequence")


def resolve_grouping(data, n_folds: int = 5, by: str = "auto") -> str:
    """``person`` or ``sequence``: what :func:`fold_assignment` groups by for ``by``."""
    if by not in FOLD_GROUPINGS:
        raise ValueError(f"by={by!r}; valid: {', '.join(FOLD_GROUPINGS)}")
    seqs = getattr(data, "sequences", data)
    has = "person" in seqs.columns and seqs["person"].notna().all()
    if by == "person" and not has:
        raise ValueError("folds by person need a 'person' column in the sequences (the "
                         "simulator's person_id, or a 'person' column in the recording); use "
                         "by='sequence' for the paper's folds")
    if by == "auto":
        return "person" if has and seqs["person"].nunique() >= n_folds else "sequence"
    return by


def fold_assignment(data, n_folds: int = 5, seed: int = 0, by: str = "auto") -> pd.Series:
    """Sequence -> fold (0..n_folds-1).

    ``by="sequence"`` (the paper): evenly sized, non-overlapping groups of sequences -- the
    sequences are shuffled (seeded) within each class and dealt round-robin, so the folds differ
    in size by at most one sequence and hold the same share of positive sequences.
    ``by="person"``: every person's sequences fall in one fold (scikit-learn's
    ``StratifiedGroupKFold``, shuffled with ``seed``, balancing the share of positive
    sequences). ``by="auto"`` (default): :func:`resolve_grouping`.

    Parameters
    ----------
    data : LabelledData (or its ``sequences`` table with ``sequence_id``, ``label`` and, for
        person folds, ``person``).
    """
    seqs = getattr(data, "sequences", data)
    if n_folds < 2:
        raise ValueError("n_folds must be >= 2")
    if len(seqs) < n_folds:
        raise ValueError(f"{len(seqs)} sequences cannot fill {n_folds} folds")
    if resolve_grouping(seqs, n_folds, by) == "person":
        if seqs["person"].nunique() < n_folds:
            raise ValueError(f"{seqs['person'].nunique()} persons cannot fill {n_folds} folds")
        ids = seqs["sequence_id"].to_numpy()
        cv = StratifiedGroupKFold(n_splits=n_folds, shuffle=True, random_state=seed)
        fold = np.empty(len(ids), dtype=int)
        for k, (_, te) in enumerate(cv.split(ids, seqs["label"].to_numpy(),
                                             seqs["person"].astype(str).to_numpy())):
            fold[te] = k
        return pd.Series(fold, index=pd.Index(ids, name="sequence_id"),
                         name="fold").sort_index()
    rng = np.random.default_rng(seed)
    ids = seqs["sequence_id"].to_numpy()
    lab = seqs["label"].to_numpy()
    order = np.concatenate([rng.permutation(ids[lab == c]) for c in (1, 0)])
    fold = np.empty(len(order), dtype=int)
    fold[:] = np.arange(len(order)) % n_folds
    # randomise which fold gets the extra sequence of each class
    fold = rng.permutation(n_folds)[fold]
    return pd.Series(fold, index=pd.Index(order, name="sequence_id"), name="fold").sort_index()


def cv_tasks(model, data, feature_set, n_folds, seed, design=None, by="auto"):
    est = resolve_model(model, seed)
    des = design or Design.of(data, feature_set)
    folds = fold_assignment(data, n_folds, seed, by)
    row_fold = folds.reindex(des.g).to_numpy()
    tasks = []
    for k in range(n_folds):
        te = np.flatnonzero(row_fold == k)
        tr = np.flatnonzero(row_fold != k)
        tasks.append((est, des, tr, te))
    return tasks, row_fold


def assemble_predictions(tasks, results, n):
    p = np.full(n, np.nan)
    infos = []
    for (_, _, _, te), (pk, info) in zip(tasks, results):
        p[te] = pk
        infos.append(info)
    return p, infos


def cross_val_predict_sequences(model, data, feature_set: str, *, n_folds: int = 5,
                                seed: int = 0, n_jobs: int | None = None,
                                cache=True, by: str = "auto") -> pd.DataFrame:
    """Out-of-fold P(interacts) of every sample (paper, sec. 4.1.1).

    The sequences are split into ``n_folds`` evenly sized, non-overlapping groups
    (:func:`fold_assignment`); the samples of each group are scored by a model trained on the
    sequences of the other groups. Works for static and sequence models alike.

    Parameters
    ----------
    model : a name for :func:`intent.make_model` (seeded with ``seed``) or an unfitted
        estimator.
    data : :class:`intent.LabelledData`.
    feature_set : ``f1`` ... ``f6`` (:func:`intent.feature_matrix`).
    n_jobs : parallel fits (default :func:`default_n_jobs`).
    cache : True (``CACHE_DIR``), False, or a directory.
    by : fold grouping, ``auto`` / ``person`` / ``sequence`` (:func:`fold_assignment`).

    Returns the predictions frame (row order of ``data.samples``) with a ``fold`` column;
    ``attrs`` hold ``model``, ``feature_set``, ``grouping`` and per-fold fit ``infos``.
    """
    tasks, row_fold = cv_tasks(model, data, feature_set, n_folds, seed, by=by)
    res = run_tasks(tasks, cache, n_jobs)
    p, infos = assemble_predictions(tasks, res, len(row_fold))
    pred = predictions_frame(data, p, row_fold)
    pred.attrs.update(model=model_name(model), feature_set=feature_set, infos=infos,
                      grouping=resolve_grouping(data, n_folds, by))
    return pred
