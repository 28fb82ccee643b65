"""How far a training seed moves the main configurations (report 03): the same data and folds,
only the training seed changed, so a reader can tell a difference between configurations from
noise."""
from __future__ import annotations

import os
import time

import pandas as pd

from .. import cores, evaluate
from ..config import QUICK_MODEL_PARAMS
from ..models import make_model
from .data import load_data


#: the configurations whose training-seed spread the default world states (report 10)
SPREAD_CONFIGS = (("lstm", "f5"), ("lstm", "f6"), ("mlp", "f5"), ("mlp", "f6"))


def fits_of(fn, n_jobs: int | None = None):
    """Run ``fn()`` in a worker and return its result with the fit records and cache counts it
    added to this process (for the worker to hand back to the reporting process); ``n_jobs``:
    the parallel fits inside it (``$INTENT_N_JOBS``; None: as the process decides)."""
    if n_jobs is not None:
        os.environ["INTENT_N_JOBS"] = str(int(n_jobs))
    start = evaluate.snapshot()
    out = fn()
    s1 = evaluate.cache_stats()
    return out, evaluate.records_since(start), {k: s1[k] - start["cache"].get(k, 0) for k in s1}


def training_seed_spread(data, *, seeds=(0, 1, 2), configs=SPREAD_CONFIGS, n_folds: int = 5,
                         fold_seed: int = 0, quick: bool = False) -> pd.DataFrame:
    """How much the main configurations move when only the training seed changes: each
    (model, feature set) of ``configs`` trained with each of ``seeds`` (weights, shuffling and
    validation split; the folds fixed by ``fold_seed``, so seed ``fold_seed`` is the main run's
    fit, read from the cache) on ``data`` (a :class:`StudyData`, the main run's coffee data; in
    ``quick`` mode with the quick schedule). One row per configuration and seed: the mean
    per-bin, pooled and sequence AUROC."""
    rows = []
    for s in seeds:
        for m in dict.fromkeys(m for m, _ in configs):     # one call per model: the keys
            est = make_model(m, seed=int(s),                # name its class, not its name
                             **(QUICK_MODEL_PARAMS.get(m, {}) if quick else {}))
            sets = [f for m2, f in configs if m2 == m]
            preds = evaluate.ablation_predictions(data.labelled, [est], sets, n_folds=n_folds,
                                                  seed=fold_seed)
            for (_, fs), pred in preds.items():
                sm = evaluate.sequence_metrics(pred, data.labelled.sequences)
                rows.append({"model": m, "feature_set": fs, "seed": int(s),
                             "mean_bin_auroc": evaluate.mean_bin_auroc(pred),
                             "pooled_auroc": evaluate.pooled_auroc(pred),
                             "sequence_auroc": sm.auroc})
    return pd.DataFrame(rows)


def _spread_task(*, spec: str, n_sequences: int | None, seed: int, n_folds: int,
                 fold_seed: int, data_seed: int | None = None, quick: bool = False,
                 configs=SPREAD_CONFIGS, n_jobs: int | None = None) -> dict:
    """One training seed (and ``configs``) of :func:`training_seed_spread` in a worker: the
    data ``spec`` (read from the disk cache the notebooks filled) and its rows, with the fits'
    records."""
    data = load_data(spec, seed=int(fold_seed if data_seed is None else data_seed),
                     n_sequences=n_sequences)
    spread, records, counts = fits_of(lambda: training_seed_spread(
        data, seeds=(seed,), configs=tuple(configs), n_folds=n_folds, fold_seed=fold_seed,
        quick=quick), n_jobs)
    return {"rows": spread.to_dict(orient="records"), "fit_records": records,
            "cache_counts": counts}


def _in_slot(fn, kw: dict) -> dict:
    """``fn(**kw)`` in a worker, holding a CPU slot of a scheduled run (:mod:`intent.cores`),
    its CPU seconds added to the result as ``task_cpu_seconds``."""
    with cores.cpu_slot():
        c0 = time.process_time()
        out = fn(**kw)
        return {**out, "task_cpu_seconds": time.process_time() - c0}


def run_in_workers(tasks, n_jobs: int | None = None, *, step_prefix: str) -> list[dict]:
    """Run ``tasks`` (``(fn, kwargs)``; ``fn`` takes ``n_jobs`` and returns a dict with its
    ``fit_records`` and ``cache_counts``, as :func:`fits_of` gives them) in ``n_jobs`` loky
    workers (default :func:`intent.evaluate.default_n_jobs`), each fitting serially, in the
    order given (longest first keeps both cores busy to the end); the workers' fits join this
    process's census as steps named ``step_prefix + step``. Returns the results without those
    two fields. One worker: in this process."""
    import joblib

    n_jobs = evaluate.default_n_jobs() if n_jobs is None else int(n_jobs)
    if n_jobs <= 1:
        start = evaluate.snapshot()
        res = [fn(**kw) for fn, kw in tasks]
        evaluate.prefix_steps_since(start, step_prefix)    # named as a worker's would be
    else:
        with cores.lent_slot():         # a scheduled run's core goes to the workers
            res = joblib.Parallel(n_jobs=n_jobs, backend="loky")(
                joblib.delayed(_in_slot)(fn, {**kw, "n_jobs": 1}) for fn, kw in tasks)
        for r in res:
            evaluate.merge_fit_records(r["fit_records"], step_prefix=step_prefix,
                                       cache_counts=r["cache_counts"])
            evaluate.add_worker_cpu(r.pop("task_cpu_seconds"))
    return [{k: v for k, v in r.items() if k not in ("fit_records", "cache_counts")}
            for r in res]


def seed_spread_study(spec: str, *, n_sequences: int | None, seeds=(0, 1, 2), n_folds: int,
                      fold_seed: int = 0, quick: bool = False, n_jobs: int | None = None,
                      configs=SPREAD_CONFIGS, feature_sets=None) -> pd.DataFrame:
    """:func:`training_seed_spread` of ``configs`` on the data ``spec`` (as the notebook loaded
    it: read from the disk cache), one task per seed and model in worker processes
    (:func:`run_in_workers`: the LSTMs first, the longest), the fits counted in this process's
    census as "spread ..." steps. One row per configuration and seed, in the order of
    ``seeds`` then ``configs``. ``feature_sets``: those the data support (the others'
    configurations are left out; with none left the frame is empty and its
    ``attrs["skipped"]`` says why)."""
    if feature_sets is not None:
        left = [c for c in configs if c[1] not in feature_sets]
        configs = [c for c in configs if c[1] in feature_sets]
        if not configs:
            out = pd.DataFrame(columns=["model", "feature_set", "seed"])
            out.attrs["skipped"] = (
                "the training-seed spread of " + ", ".join(f"{m} on {f}" for m, f in left)
                + " needs feature sets these data do not support (" + ", ".join(
                    sorted({f for _, f in left})) + "; on a recording: the torso and head "
                "yaw): skipped")
            return out
    models = list(dict.fromkeys(m for m, _ in configs))
    tasks = [(_spread_task, dict(spec=spec, n_sequences=n_sequences, seed=int(s),
                                 n_folds=n_folds, fold_seed=fold_seed, quick=quick,
                                 configs=[c for c in configs if c[0] == m]))
             for m in sorted(models, key=lambda m: m != "lstm") for s in seeds]
    out = run_in_workers(tasks, n_jobs, step_prefix="spread ")
    order = list(configs)
    rows = sorted((row for r in out for row in r["rows"]),
                  key=lambda r: (list(seeds).index(r["seed"]),
                                 order.index((r["model"], r["feature_set"]))))
    return pd.DataFrame(rows)


def spread_reference(table: pd.DataFrame) -> dict[str, float]:
    """The mean per-bin AUROC of each configuration of an ablation table (``"model_fs"`` ->
    value), the crosses of the spread's figure."""
    t = table[table["metric"] == "mean_bin_auroc"]
    return {f"{r.model}_{r.feature_set}": float(r.value) for r in t.itertuples()
            if isinstance(r.value, (int, float))}


def spread_summary(spread: pd.DataFrame) -> pd.DataFrame:
    """Per configuration and metric of :func:`training_seed_spread`: the mean, the standard
    deviation and the range (max - min) over the training seeds (a note when it was
    skipped)."""
    if not len(spread):
        return pd.DataFrame({"note": [spread.attrs.get("skipped") or "no spread computed"]})
    long = spread.melt(id_vars=["model", "feature_set", "seed"], var_name="metric")
    g = long.groupby(["model", "feature_set", "metric"], sort=False)["value"]
    return pd.DataFrame({"seeds": g.size(), "mean": g.mean(), "sd": g.std(ddof=1),
                         "range": g.max() - g.min()})


def headline_spread(spread: pd.DataFrame) -> dict:
    """The spread's block of report 03's headline: the rows, the summary and the largest range
    of the mean per-bin AUROC over the seeds."""
    if spread is None or not len(spread):
        return {}
    ss = spread_summary(spread).reset_index()
    mb = ss[ss["metric"] == "mean_bin_auroc"]
    return {"rows": spread.to_dict(orient="records"), "summary": ss.to_dict(orient="records"),
            "seeds": sorted({int(s) for s in spread["seed"]}),
            "mean_bin_auroc_max_range": float(mb["range"].max()) if len(mb) else None}


__all__ = ["SPREAD_CONFIGS", "training_seed_spread", "spread_summary", "seed_spread_study",
           "spread_reference", "headline_spread", "run_in_workers"]
