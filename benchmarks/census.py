"""Where a `make reproduce` run spent its time: per report its wall time and, per protocol step
and model, the fits it asked for (from the cache or run), epochs per fit, fits that ended at
their epoch bound, and the fit / CPU seconds those fits took when they ran (recorded with each
fit, so a re-render from a warm cache still shows what a cold run costs).

Reads the reports' JSON files (``reports/`` by default; ``--reports reports/quick`` for the quick
run) and writes ``benchmarks/results/reproduce_<full|quick>.json``; prints a table. No fitting
happens here. Usage: ``python benchmarks/census.py [--reports DIR]``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from intent.config import BENCH_DIR, REPORTS_DIR  # noqa: E402
from intent.report.provenance import rendered_commit  # noqa: E402


def _run_share(row: dict) -> float:
    """CPU seconds of the fits of ``row`` that ran in this run (not read from the cache): exact
    when none or all came from the cache, else pro rata (a row sums fits of one step and
    model)."""
    return row["cpu_seconds"] * (row["fits"] - row["from_cache"]) / row["fits"] if row["fits"] else 0.0


def census(reports: Path) -> dict:
    """The per-report and per-step records of the run in ``reports``, and the run's floor:
    all its CPU seconds (every notebook's kernel and workers) over the cores it had, against
    its wall time (``run.json`` of the runner; without it, the notebooks' summed times)."""
    per_report, steps = [], []
    docs = [json.loads(f.read_text()) for f in sorted(reports.glob("[0-9][0-9]-*.json"))]
    for d in docs:
        fits = d.get("fits") or []
        cpu = d.get("cpu_seconds") or {}
        per_report.append(dict(report=d["notebook"], wall_seconds=d.get("seconds"),
                               fits=sum(r["fits"] for r in fits),
                               fits_from_cache=sum(r["from_cache"] for r in fits),
                               fit_cpu_seconds=round(sum(r["cpu_seconds"] for r in fits), 1),
                               fit_cpu_seconds_run=round(sum(_run_share(r) for r in fits), 1),
                               cpu_seconds=cpu.get("total"), kernel_cpu_seconds=cpu.get("kernel"),
                               worker_cpu_seconds=cpu.get("workers"),
                               slot_wait_seconds=d.get("slot_wait_seconds")))
        steps += [dict(report=d["notebook"], **r) for r in fits]
    quick = any(d["params"].get("QUICK") for d in docs)
    # which run this is: its id, commit and date (the reports of one run share them); the
    # commit as the run's index records it when the run starts (a report's own "commit" reads
    # "+dirty" once earlier reports of the same run have rewritten their tracked pages)
    ident = {k: sorted({str(d.get(k)) for d in docs if d.get(k)}) for k in ("run_id", "commit")}
    indexed = rendered_commit(reports)
    if indexed:
        ident["commit"] = [indexed]
    epoch_fits = [s for s in steps if s["epochs_median"] is not None]
    n_epoch_fits = sum(s["fits"] for s in epoch_fits)
    run = json.loads((reports / "run.json").read_text()) if (reports / "run.json").exists() else {}
    notebooks_wall = round(sum(r["wall_seconds"] or 0 for r in per_report), 1)
    cpu_total = (round(sum(r["cpu_seconds"] for r in per_report), 1)
                 if per_report and all(r["cpu_seconds"] is not None for r in per_report) else None)
    # a run of some notebooks (--only) leaves the others' reports in place: its census mixes
    # them with this run's, so it is kept apart from a whole run's
    ran = [n.get("notebook") for n in run.get("notebooks") or []]
    partial = bool(ran) and len(ran) < len(per_report)
    slots = int(run.get("slots") or 2)
    wall = run.get("wall_seconds", notebooks_wall)
    floor = None if cpu_total is None else round(cpu_total / slots, 1)
    return dict(reports_dir=str(reports), run_id=", ".join(ident["run_id"]),
                commit=", ".join(ident["commit"]), started=min(
                    (str(d.get("started")) for d in docs if d.get("started")), default=None),
                quick=quick, mode=run.get("mode", "sequential"),
                partial=partial, notebooks_run=ran if partial else None,
                slots=slots, wall_seconds_total=wall, notebook_seconds_total=notebooks_wall,
                cpu_seconds_total=cpu_total, floor_seconds=floor,
                wall_over_floor=None if not floor else round(wall / floor, 3),
                # issue 24's target: within 1.15 x the floor + 60 s
                target_seconds=None if floor is None else round(1.15 * floor + 60, 1),
                fit_cpu_seconds_total=round(sum(r["fit_cpu_seconds"] for r in per_report), 1),
                # what this run's own fitting cost (fits read from the cache excluded): the
                # fitting a cold run needs, apart from report 07's online retrains
                fit_cpu_seconds_run=round(sum(r["fit_cpu_seconds_run"] for r in per_report), 1),
                fits_total=sum(r["fits"] for r in per_report),
                # a re-render from a warm cache (most fits read back) is not a timing
                warm=2 * sum(r["fits_from_cache"] for r in per_report)
                > sum(r["fits"] for r in per_report) > 0,
                fits_trained_by_epochs=n_epoch_fits,
                fits_at_epoch_bound=sum(s["at_epoch_bound"] for s in epoch_fits),
                family=family_cost(next(
                    (d for d in docs if d["notebook"] == FAMILY_REPORT), None)),
                per_report=per_report, steps=steps)


FAMILY_REPORT = "10-worlds"


def family_cost(doc: dict | None) -> dict | None:
    """What the family of worlds (report 10) costs from an empty cache, as the report measured
    it (``headline["cost"]``: :func:`intent.study.family.family_cost`, its fits read back from
    the cache counted at the CPU seconds they took when they ran), with its worlds and world
    0's seeds. None without report 10 or its measurement."""
    head = (doc or {}).get("headline") or {}
    cost = head.get("cost")
    if not cost:
        return None
    proto = head.get("protocol") or {}
    return dict(worlds=proto.get("n_worlds"), reference_seeds=proto.get("reference_seeds"),
                **cost)


def output_path(res: dict, bench_dir: Path = BENCH_DIR) -> Path:
    """``reproduce_<quick|full>.json``, ``reproduce_<...>_warm.json`` for a warm run or
    ``reproduce_<...>_partial.json`` for a run of some notebooks: a re-render's census never
    replaces a cold run's, nor a part a whole."""
    kind = "_partial" if res.get("partial") else "_warm" if res["warm"] else ""
    return Path(bench_dir) / f"reproduce_{'quick' if res['quick'] else 'full'}{kind}.json"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reports", default=str(REPORTS_DIR))
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    res = census(Path(args.reports))
    if not res["per_report"]:
        raise SystemExit(f"{args.reports}: no report JSON files (run make reproduce first)")
    out = Path(args.out) if args.out else output_path(res)
    if res["warm"]:
        print(f"a warm run (most of its {res['fits_total']} fits read from the cache): its wall "
              f"time is not a timing; written to {out.name}, beside the cold run's census")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    print(f"{'report':24s} {'wall s':>8s} {'fits':>6s} {'cached':>7s} {'fit CPU s':>10s} "
          f"{'run now':>8s}")
    for r in res["per_report"]:
        print(f"{r['report']:24s} {r['wall_seconds'] or 0:8.1f} {r['fits']:6d} "
              f"{r['fits_from_cache']:7d} {r['fit_cpu_seconds']:10.1f} "
              f"{r['fit_cpu_seconds_run']:8.1f}")
    if res["floor_seconds"] is not None:
        print(f"run wall {res['wall_seconds_total']} s ({res['mode']}, {res['slots']} cores); all "
              f"its CPU {res['cpu_seconds_total']} s -> floor {res['floor_seconds']} s, wall / "
              f"floor {res['wall_over_floor']} (target <= {res['target_seconds']} s)")
    fam = res.get("family")
    if fam and fam.get("cpu_seconds_cold") is not None:
        print(f"family of worlds: {fam['runs']} runs ({fam['worlds']} worlds, world 0 with "
              f"{fam['reference_seeds']} seeds) cost {fam['cpu_seconds_cold']} CPU s from an "
              f"empty cache ({fam['cpu_seconds_per_run']} a run) against a budget of "
              f"{fam['budget_cpu_seconds']:g}: {'within' if fam['within_budget'] else 'over'}")
    print(f"total wall {res['wall_seconds_total']} s, fit CPU of the fits run "
          f"{res['fit_cpu_seconds_run']} s (all fits asked: {res['fit_cpu_seconds_total']} s), "
          f"{res['fits_at_epoch_bound']}/{res['fits_trained_by_epochs']} epoch-trained fits at "
          f"their bound -> {out}")


if __name__ == "__main__":
    main()
