"""The study over a family of simulated worlds (report 10): every claim judged again in N worlds
drawn over the simulator's assumption ranges (:func:`intent.simulate.assumptions.family_design`),
each world run through a reduced protocol (:class:`FamilyProtocol`) with its own simulation and
training seeds, on both views (the paper's protocol and the anticipation view).

What a world runs, in the order of the notebooks: the coffee data, its self-labels against the
simulator's truth (01); the ablation grid of every model and feature set with its intervals and
its anticipation view (02, 03, the velocity tests); the sequence-level study of the LSTM on f5
with its controls (04); the waiter days and the transfer to the info robot (06); anticipation as
the robot meets people on the coffee room, the waiter and the info robot, the measurement the
notebooks' before-arrival readings use (:func:`world_meetings`). It does not run
the SSL days (05: twenty shuffled runs of ten daily retrains per world do not fit the budget),
so claims 8 and 8b are ``not available`` in every world (:data:`NOT_IN_FAMILY`). Each world's
headlines have the shape of the notebooks', so the same claim rules judge them
(:func:`intent.study.claims.evaluate_claims`).

Worlds run side by side in worker processes (``n_jobs``, default
:func:`intent.evaluate.default_n_jobs`), each fitting serially, so both cores stay busy through
the simulation and the bootstraps as well as the fits; every fit is cached on disk like the
notebooks' and counted in the report's census (:func:`intent.evaluate.merge_fit_records`).
What the worlds say of each claim (counts with their intervals, world 0 over its training seeds,
what decides a claim, the per-world records) is :mod:`intent.study.family_claims`.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from .. import evaluate
from ..config import QUICK_MODEL_PARAMS, mode_value
from ..models import make_model
from ..simulate.assumptions import BY_NAME, family_design, worlds_with
from . import meeting, paper
from .claims import evaluate_claims
from .data import load_data
from .robots import robot_study
from .ablation_checks import best_of, velocity_tests
from .before_arrival import anticipation_ablation
from .label_checks import label_quality
from .sequence_experiment import sequence_study
from .headlines import (headline_ablation, headline_labeling, headline_per_bin, headline_robot,
                        headline_sequence_level)
from .run import jsonable, run_headlines
from .seeds import fits_of, run_in_workers
from .family_claims import (CLAIM_GROUPS, NOT_IN_FAMILY, claims_over_worlds,  # noqa: F401
                            headline_worlds, over_worlds_table, readings_table, world_table)


@dataclass(frozen=True)
class FamilyProtocol:
    """The sizes every world of the family runs with (smaller than the main run's: a world
    cannot afford its 1,700 CPU-seconds). Sequences: None keeps the scenario's paper size."""

    n_worlds: int
    coffee_sequences: int
    waiter_sequences: int | None
    info_sequences: int | None
    n_folds: int
    n_boot: int            # replicates of the ablation's intervals (per model and feature set)
    n_boot_seq: int        # replicates of the sequence-level intervals and paired tests
    waiter_days: int
    models: tuple = ("lc", "rf", "mlp", "lstm", "engagement")
    feature_sets: tuple = paper.PAPER_FEATURE_SETS
    # world 0 (the defaults, the main run's simulation seed) at these sizes with this many
    # training seeds (the main run's seed, then the next ones): about 100 CPU-s each in the
    # full run; 0: not run
    reference_seeds: int = 0
    static_max_train_samples: int | None = 5_000   # RF / MLP training rows (main run: 40,000)


#: the family's sizes in the full run and in quick mode (``make reproduce QUICK=1``)
FAMILY_PROTOCOL = {
    # 24 worlds and world 0 with 5 training seeds: about 2,800 CPU-s (a world costs about 100)
    False: FamilyProtocol(n_worlds=24, coffee_sequences=250, waiter_sequences=None,
                          info_sequences=None, n_folds=2, n_boot=20, n_boot_seq=50,
                          waiter_days=3, reference_seeds=5),
    # quick mode exercises every step on tiny worlds: two models and three feature sets, so
    # the claims that need the other models or f2 - f4 are not available there
    True: FamilyProtocol(n_worlds=2, coffee_sequences=40, waiter_sequences=30,
                         info_sequences=12, n_folds=2, n_boot=10, n_boot_seq=20,
                         waiter_days=3, models=("lc", "lstm", "engagement"),
                         feature_sets=("f1", "f5", "f6"), reference_seeds=2),
}

#: report 10's figures: one per group of claims, with its caption
FAMILY_FIGURES = tuple(
    (g, f"Claims on {what}: in how many worlds each holds (green), is not informative (orange), "
        "fails (vermillion) or is not available (grey), on the paper's protocol (left) and "
        "before arrival within 1 m (right); beside each bar the main run's verdict.")
    for g, what in (("self-labels", "the self-labels (report 01)"),
                    ("sample level", "the samples (reports 02 and 03)"),
                    ("sequence level", "the coffee sequences (report 04)"),
                    ("robots", "the robots (report 06)"),
                    ("SSL days", "the SSL days (report 05; not run in the worlds)")))


def family_protocol(quick: bool, **sizes) -> FamilyProtocol:
    """The family's protocol: :data:`FAMILY_PROTOCOL` of the full run with ``sizes`` (fields of
    :class:`FamilyProtocol`, as the notebook's parameters give them) replaced; in quick mode a
    value still at its full default becomes the quick one (as
    :func:`intent.config.protocol_sizes` does: :func:`intent.config.mode_value`). None
    keeps the mode's value."""
    full, mode = FAMILY_PROTOCOL[False], FAMILY_PROTOCOL[bool(quick)]
    unknown = sorted(set(sizes) - set(asdict(full)))
    if unknown:
        raise KeyError(f"family_protocol: no field {unknown}; the fields are "
                       f"{sorted(asdict(full))}")
    got = {k: mode_value(quick, tuple(v) if isinstance(v, list) else v, getattr(full, k),
                         getattr(mode, k))
           for k, v in sizes.items() if v is not None}
    return replace(mode, **got)


def family_protocol_table(protocol: FamilyProtocol) -> pd.DataFrame:
    """The sizes of a world beside the main run's (:data:`intent.config.FULL_SETTINGS`)."""
    from ..config import FULL_SETTINGS
    from ..models.static import STATIC_MAX_TRAIN_SAMPLES
    from ..simulate import DEFAULT_N

    p = protocol
    rows = [("worlds", p.n_worlds, "one (the default)"),
            ("world 0 (the defaults) at these sizes: training seeds",
             p.reference_seeds or "not run", "one"),
            ("coffee sequences", p.coffee_sequences, DEFAULT_N["coffee"]),
            ("waiter sequences", p.waiter_sequences or DEFAULT_N["waiter"], DEFAULT_N["waiter"]),
            ("info sequences", p.info_sequences or DEFAULT_N["info"], DEFAULT_N["info"]),
            ("folds", p.n_folds, FULL_SETTINGS["n_folds"]),
            ("ablation bootstrap replicates", p.n_boot, FULL_SETTINGS["n_boot"]),
            ("sequence-level bootstrap replicates", p.n_boot_seq, FULL_SETTINGS["n_boot_seq"]),
            ("waiter days", p.waiter_days, FULL_SETTINGS["waiter_days"]),
            ("RF / MLP training samples at most", p.static_max_train_samples or "all",
             STATIC_MAX_TRAIN_SAMPLES),
            ("models", ", ".join(p.models), "lc, rf, mlp, lstm, engagement"),
            ("feature sets", ", ".join(p.feature_sets), ", ".join(paper.PAPER_FEATURE_SETS)),
            ("SSL days", "not run", f"{FULL_SETTINGS['n_runs']} runs x "
                                    f"{FULL_SETTINGS['n_days']} days")]
    return pd.DataFrame(rows, columns=["setting", "each world", "main run"]).set_index("setting")


#: quick mode only: the worlds' schedule, the quick run's (no stretch of the LSTM's schedule
#: on the tiny training sets, which would multiply its epochs): quick mode exercises the
#: family's code, its numbers are not read
FAMILY_QUICK_MODEL_PARAMS = QUICK_MODEL_PARAMS


def _model(name: str, quick: bool, seed: int, static_rows: int | None = None):
    """The model of a world: its name (the default estimator, seeded by the protocol's seed);
    the RF and MLP on at most ``static_rows`` training samples, as a ``(name, estimator)``
    pair; in quick mode the family's quick schedule (:data:`FAMILY_QUICK_MODEL_PARAMS`)."""
    params = dict(FAMILY_QUICK_MODEL_PARAMS.get(name) or {}) if quick else {}
    if static_rows and name in ("rf", "mlp"):
        params["max_train_samples"] = int(static_rows)
    return (name, make_model(name, seed=seed, **params)) if params else name


def world_headlines(worlds: dict, *, sim_seed: int, train_seed: int,
                    protocol: FamilyProtocol, quick: bool = False) -> dict[str, dict]:
    """The headlines of notebooks 01, 02, 03, 04 and 06 for one world (``worlds``: as
    :func:`intent.simulate.assumptions.worlds_with` returns), at the sizes of ``protocol``,
    the people drawn with ``sim_seed`` and the folds, models and bootstraps seeded with
    ``train_seed``; as plain JSON, the shape the notebooks write."""
    p, seed = protocol, int(train_seed)
    load = dict(seed=int(sim_seed), worlds=worlds)
    coffee = load_data("coffee", n_sequences=p.coffee_sequences, **load)
    waiter = load_data("waiter", n_sequences=p.waiter_sequences, **load)
    info = load_data("info", n_sequences=p.info_sequences, **load)
    lstm = _model("lstm", quick, seed)
    models = [lstm if m == "lstm" else _model(m, quick, seed, p.static_max_train_samples)
              for m in p.models]
    table, preds = evaluate.run_feature_ablation(
        coffee.labelled, models, list(p.feature_sets), n_folds=p.n_folds, seed=seed,
        n_boot=p.n_boot, return_predictions=True)
    view_table = anticipation_ablation(preds, coffee.labelled, n_boot=p.n_boot, seed=seed)
    vt = velocity_tests(preds, n_boot=p.n_boot_seq, seed=seed)
    view_vt = velocity_tests(evaluate.anticipation_predictions(preds, coffee.labelled.sequences),
                             n_boot=p.n_boot_seq, seed=seed)
    grid = {k: v for k, v in preds.items() if k[0] in p.models and k[1] in p.feature_sets}
    best = best_of(grid)
    _, sm, seq, _ = sequence_study(
        coffee.labelled, lstm, "f5", n_folds=p.n_folds, seed=seed, n_boot=p.n_boot_seq,
        label="lstm_f5", extra={f"best_{best[0]}_{best[1]}": grid[best],
                                "lstm_f1": grid[("lstm", "f1")]})
    rs = robot_study(waiter, info, lstm, "f5", n_days=p.waiter_days, seed=seed,
                     n_boot=p.n_boot_seq, threshold=paper.TRANSFER_THRESHOLD)
    meet = world_meetings(coffee, waiter, info, grid, rs, protocol=p, seed=seed)
    heads = {"01-labeling": headline_labeling(coffee, label_quality(coffee, seed=seed)),
             "02-feature-ablation": headline_ablation(table, view_table),
             "03-per-bin-auroc": headline_per_bin(table, vt, view_table, view_vt),
             "04-sequence-level": headline_sequence_level(sm, study=seq,
                                                          meeting=meet["coffee"]),
             "06-robot-scenarios": headline_robot(rs["days"], rs["transfer"], study=rs,
                                                  meetings=[meet["waiter"], meet["info"]])}
    return jsonable(heads)


#: the predictors a world measures as the robot meets people: the claims read the LSTM on f5
#: beside the LSTM on distance alone (f1) and the six anticipation controls
MEETING_PREDICTORS = ("lstm_f5", "lstm_f1")


def world_meetings(coffee, waiter, info, grid: dict, robots: dict, *,
                   protocol: FamilyProtocol, seed: int) -> dict:
    """Anticipation as the robot meets people (:func:`intent.study.meeting.measure`, the
    measurement of notebooks 04 and 06) in one world: ``coffee`` on the ablation's out-of-fold
    LSTM on f5 and f1 (``grid``: ``(model, feature set)`` -> predictions), ``waiter`` on their
    last day's held-out predictions and ``info`` on the waiter models untouched (``robots``:
    :func:`intent.study.robots.robot_study`'s result), each beside the six anticipation
    controls, with ``protocol.n_boot`` person-bootstrap replicates (the notebooks pass their
    ``n_boot``). Returns place -> measurement."""
    p = protocol
    common = dict(source="simulated", n_boot=p.n_boot, seed=seed, n_folds=p.n_folds)
    coffee_preds = {k: v for k, v in grid.items() if "_".join(k) in MEETING_PREDICTORS}
    robot = robots["predictions"]
    return {"coffee": meeting.measure(coffee.labelled, coffee_preds, place="coffee", **common),
            "waiter": meeting.measure(waiter.labelled, dict(robot["waiter"]), place="waiter",
                                      **common),
            "info": meeting.measure(info.labelled, dict(robot["transfer"]), place="info",
                                    setting="transfer", **common)}


def _statistic(v) -> float:
    """A claim's measured value as a number for :func:`intent.study.worlds.decided_by` (NaN
    when it is not one number)."""
    if isinstance(v, (bool, np.bool_)):
        return float(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        return float("nan")
    return x if np.isfinite(x) else float("nan")


def claim_readings(headlines: dict[str, dict]) -> list[dict]:
    """One record per claim and view judged on one world's ``headlines``: ``id, claim,
    notebook, view`` ("paper" or "anticipation"), ``verdict``, ``statistic`` (the measured
    value as a number, NaN when not one) and ``measured_text``; a claim without an
    anticipation reading has no record for that view; the claims of :data:`NOT_IN_FAMILY` are
    ``not available`` on both."""
    out = []
    for row in evaluate_claims(headlines):
        views = [("paper", row), ("anticipation", row.get("anticipation"))]
        if str(row["id"]) in NOT_IN_FAMILY:      # read on both views in the main run
            views = [("paper", row), ("anticipation", row)]
        for view, r in views:
            if not r:
                continue
            verdict = r.get("verdict", "not available")
            why = r.get("why") or ""
            if str(row["id"]) in NOT_IN_FAMILY:
                verdict, why = "not available", NOT_IN_FAMILY[str(row["id"])]
            out.append({"id": str(row["id"]), "claim": row["claim"],
                        "notebook": row.get("notebook") or "", "view": view,
                        "verdict": verdict, "statistic": _statistic(r.get("measured")),
                        "measured_text": r.get("measured_text") or "", "why": why})
    return out


def _key_numbers(heads: dict) -> dict:
    """A few numbers of a world, shown beside its verdicts (report 10's world table)."""
    def get(nb, *keys):
        v = heads.get(nb, {})
        for k in keys:
            v = v.get(k) if isinstance(v, dict) else None
        return _statistic(v)

    return {"coffee sequences": get("01-labeling", "n_sequences"),
            "coffee positives": get("01-labeling", "n_positive"),
            "self-label precision": get("01-labeling", "label_quality", "heuristic", "precision"),
            "LSTM f5 mean per-bin AUROC": get("03-per-bin-auroc", "per_bin_mean", "lstm", "f5"),
            "LSTM f5 sequence AUROC": get("04-sequence-level", "sequence_auroc"),
            "transfer sequence AUROC": get("06-robot-scenarios", "transfer_auroc")}


def run_world(values: dict, *, world: int, sim_seed: int, train_seed: int,
              protocol: FamilyProtocol, quick: bool = False, n_jobs: int | None = None) -> dict:
    """One world of the family: ``values`` (assumption name -> value; empty: the default
    world) through :func:`world_headlines`, judged by :func:`claim_readings`. Returns
    ``world, values, sim_seed, train_seed, readings, numbers, seconds, cpu_seconds`` and, for
    the census of the reporting process, ``fit_records`` and ``cache_counts`` of its fits.
    ``n_jobs``: parallel fits inside the world (None: as the caller's process decides)."""
    t0, c0 = time.perf_counter(), time.process_time()
    heads, records, counts = fits_of(lambda: world_headlines(
        worlds_with(values), sim_seed=sim_seed, train_seed=train_seed, protocol=protocol,
        quick=quick), n_jobs)
    cpu = time.process_time() - c0
    return {"world": int(world), "values": {k: float(v) for k, v in values.items()},
            "sim_seed": int(sim_seed), "train_seed": int(train_seed),
            "readings": claim_readings(heads), "numbers": _key_numbers(heads),
            "seconds": round(time.perf_counter() - t0, 1),
            "cpu_seconds": round(cpu, 1),
            "cpu_seconds_cold": round(cold_cpu_seconds(cpu, records), 1),
            "fit_records": records, "cache_counts": counts}


#: the family (world 0 over its seeds and the N worlds) may cost at most this many CPU
#: seconds from an empty cache
FAMILY_BUDGET_CPU_S = 3000.0


def cold_cpu_seconds(cpu_seconds: float, fit_records: list[dict]) -> float:
    """What a run that took ``cpu_seconds`` here costs from an empty cache: its fits read back
    from the cache counted at the CPU seconds they took when they ran (recorded with each fit,
    ``fit_records`` as :func:`intent.study.seeds.fits_of` returns them). A fit run in another
    process than the one timed is not in ``cpu_seconds``: run the world with ``n_jobs=1``."""
    return float(cpu_seconds) + sum(float(r.get("cpu_seconds") or 0.0)
                                    for r in fit_records if r.get("cached"))


def family_cost(worlds: list[dict], budget_cpu_s: float = FAMILY_BUDGET_CPU_S) -> dict:
    """The family's CPU seconds from an empty cache (the runs' ``cpu_seconds_cold``), per run,
    against ``budget_cpu_s``; ``within_budget`` is None where a run lacks its cost."""
    cold = [w.get("cpu_seconds_cold") for w in worlds]
    if not cold or any(c is None for c in cold):
        return {"runs": len(worlds), "cpu_seconds_cold": None, "cpu_seconds_per_run": None,
                "budget_cpu_seconds": float(budget_cpu_s), "within_budget": None}
    total = round(float(sum(cold)), 1)
    return {"runs": len(worlds), "cpu_seconds_cold": total,
            "cpu_seconds_per_run": round(total / len(worlds), 1),
            "budget_cpu_seconds": float(budget_cpu_s),
            "within_budget": bool(total <= budget_cpu_s)}


def family_cost_table(family: dict) -> pd.DataFrame:
    """What the family cost (:func:`family_cost` of :func:`family_study`'s result) beside what
    this run spent on it (fits read back from the cache cost nothing here)."""
    cost = family.get("cost") or family_cost(family["worlds"])
    here = sum(float(w.get("cpu_seconds") or 0.0) for w in family["worlds"])
    rows = [("runs (world 0 over its seeds, then the worlds)", cost["runs"]),
            ("CPU seconds from an empty cache", cost["cpu_seconds_cold"]),
            ("CPU seconds a run, from an empty cache", cost["cpu_seconds_per_run"]),
            ("budget (CPU seconds)", cost["budget_cpu_seconds"]),
            ("within the budget", {True: "yes", False: "no", None: "not measured"}[
                cost["within_budget"]]),
            ("CPU seconds in this run (the workers')", round(here, 1))]
    return pd.DataFrame(rows, columns=["", "family"]).set_index("")


def family_study(protocol: FamilyProtocol, *, seed: int = 0, quick: bool = False,
                 n_jobs: int | None = None) -> dict:
    """The family: world 0 (the default world at the family's sizes, simulated with the main
    run's seed ``seed`` and trained with ``protocol.reference_seeds`` training seeds from
    ``seed`` on: the reference of the reduced protocol and its seed spread; none when 0) and
    the ``protocol.n_worlds`` worlds of
    :func:`intent.simulate.assumptions.family_design` (seeded with ``seed``), run side by side
    in ``n_jobs`` worker processes (default :func:`intent.evaluate.default_n_jobs`), each fitting
    serially. The workers' fits join this process's census (steps named "family ..."). Returns
    ``design`` (DataFrame, one row per world 1..N), ``worlds`` (the records of
    :func:`run_world`, world 0 first, without their fit records), ``protocol``, ``seconds``
    and ``cost`` (:func:`family_cost`: its CPU seconds from an empty cache against
    :data:`FAMILY_BUDGET_CPU_S`).
    (The training-seed spread of the main configurations is report 03's:
    :func:`intent.study.seeds.seed_spread_study`.)"""

    design = family_design(protocol.n_worlds, seed=seed)
    swept = [c for c in design.columns if c in BY_NAME]
    # world 0 keeps the main run's simulation seed (its data are the main run's at these
    # sizes); its first training seed is the main run's
    ref = [(0, {}, int(seed), int(seed) + i) for i in range(int(protocol.reference_seeds))]
    worlds = ref + [
        (int(w), {c: float(r[c]) for c in swept}, int(r["sim_seed"]), int(r["train_seed"]))
        for w, r in design.iterrows()]
    tasks = [(run_world, dict(values=v, world=w, sim_seed=s, train_seed=t, protocol=protocol,
                              quick=quick)) for w, v, s, t in worlds]
    t0 = time.perf_counter()
    out = run_in_workers(tasks, n_jobs, step_prefix="family ")
    return {"design": design, "worlds": out, "protocol": asdict(protocol),
            "seconds": round(time.perf_counter() - t0, 1), "cost": family_cost(out)}


def main_run_claims(run) -> dict[str, dict]:
    """The claims of this run's notebooks 01-06 (claim id -> its claims.json row), the main
    run beside the worlds; empty when those notebooks have not run (report 10 alone)."""
    heads = run_headlines(run)
    if not any(nb in heads for nb in CLAIM_GROUPS):
        return {}
    return {str(r["id"]): r for r in evaluate_claims(heads)}


__all__ = ["FamilyProtocol", "FAMILY_PROTOCOL", "NOT_IN_FAMILY", "CLAIM_GROUPS",
           "FAMILY_FIGURES", "family_protocol", "family_protocol_table", "main_run_claims",
           "headline_worlds", "world_headlines", "world_meetings", "MEETING_PREDICTORS",
           "claim_readings", "run_world", "family_study", "FAMILY_BUDGET_CPU_S",
           "cold_cpu_seconds", "family_cost", "family_cost_table",
           "readings_table", "claims_over_worlds", "world_table", "over_worlds_table"]
