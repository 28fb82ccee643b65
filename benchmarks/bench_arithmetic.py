"""Benchmark: what the pinned arithmetic (intent.arithmetic) costs, pinned against native.

1. **LSTM training throughput** (always): one LSTM fit on 80% of the quick coffee data (100
   sequences, f5, one thread), in a fresh child process per run (the kernels are chosen when
   torch loads), pinned and native (``INTENT_ARITHMETIC=native``) alternately, ``--repeats``
   times each: training samples (time steps) per second of epoch time, and the MLP's fit time on
   the same rows. The two modes' fits follow other rounding, so their epoch counts may differ:
   throughput is per sample-step, not per fit.
2. **The cold full run** (``--full``, about 45 minutes on this 2-core machine; ``make bench
   FULL=1``): ``python -m intent.report`` (every notebook, full protocol) from an empty cache
   (``$INTENT_CACHE_DIR`` a new temporary directory), pinned, then native: wall seconds of each,
   and how far the native run's headline numbers are from the pinned run's (leaves that differ,
   the largest difference, claim verdicts that change). ``--pinned-out DIR`` writes the pinned
   run's reports to DIR (``reports``: the committed re-render is that run) instead of a temporary
   directory.

3. **The cold quick run** (``--quick-runs``, about 30 minutes): pinned and native alternately,
   ``--repeats`` times each, from empty caches; the native wall time estimated from each pinned
   run's census (its LSTM fit CPU seconds scaled by part 1's rate ratio, the rest unchanged)
   beside the measured one: the estimate's error; the same estimate for the committed full
   run's census (``reproduce_full.json``), with that error as its range.

Without ``--full`` (``--quick-runs``) the previous figures in the results file are kept, marked
with the commit and date they were measured at. Results: ``benchmarks/results/arithmetic.json``.
Usage: ``python benchmarks/bench_arithmetic.py [--repeats 3] [--quick-runs] [--full [--pinned-out reports]]``.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from intent import arithmetic  # noqa: E402
from intent.config import BENCH_DIR, git_commit  # noqa: E402

OUT = BENCH_DIR / "arithmetic.json"

#: a child's training rows, after its ``import intent``: 80% of the quick coffee data (100
#: sequences, f5; folds 1-4 of 5): ``des`` (the design) and ``tr`` (the rows' indices)
TRAIN_ROWS = r"""
import numpy as np
from intent import evaluate as ev
from intent.study.data import load_data
data = load_data("coffee", seed=0, n_sequences=100).labelled
des = ev.runner.Design.of(data, "f5")
folds = ev.fold_assignment(data, 5, 0)
tr = np.flatnonzero(folds.reindex(des.g).to_numpy() != 0)
"""

#: the child of part 1: prints one JSON line
FIT_CHILD = r"""
import json, time
import intent
from intent import arithmetic
from intent.models import make_model
""" + TRAIN_ROWS + r"""
m = make_model("lstm", seed=0, n_threads=1)
t0 = time.perf_counter(); m.fit(des.X[tr], des.y[tr], groups=des.g[tr]); fit_s = time.perf_counter() - t0
epochs = len(m.history_); train_s = sum(h["seconds"] for h in m.history_)
mlp = make_model("mlp", seed=0)
t1 = time.perf_counter(); mlp.fit(des.X[tr], des.y[tr], groups=des.g[tr]); mlp_s = time.perf_counter() - t1
print(json.dumps(dict(samples_per_second=m.n_train_samples_ * epochs / train_s, epochs=epochs,
                      train_samples=int(m.n_train_samples_), lstm_fit_seconds=fit_s,
                      mlp_fit_seconds=mlp_s, mlp_iterations=int(getattr(mlp, "n_iter_", 0) or 0),
                      arithmetic=arithmetic.describe())))
"""


def _env(mode: str, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in arithmetic.PINNED_VARIABLES}
    env.pop(arithmetic.ENV_MODE, None)
    env.pop("DASK_SCHEDULER", None)          # the benchmark measures this machine
    if mode == "native":
        env[arithmetic.ENV_MODE] = "native"
    env.update(extra)
    return arithmetic.pinned_environment(env)


def lstm_throughput(repeats: int) -> dict:
    """Part 1: per mode, the runs and their medians."""
    runs = {"pinned": [], "native": []}
    # warm the simulated-data cache first, so that no timed child simulates
    for mode in runs:
        subprocess.run([sys.executable, "-c", "import intent; from intent.study.data import "
                        "load_data; load_data('coffee', seed=0, n_sequences=100)"],
                       env=_env(mode), check=True)
    for i in range(repeats):
        for mode in (("pinned", "native") if i % 2 == 0 else ("native", "pinned")):
            out = subprocess.run([sys.executable, "-c", FIT_CHILD], env=_env(mode), check=True,
                                 capture_output=True, text=True).stdout
            r = json.loads(out.strip().splitlines()[-1])
            runs[mode].append(r)
            print(f"  {mode:6s} LSTM {r['samples_per_second']:8.0f} samples/s "
                  f"({r['epochs']} epochs), MLP fit {r['mlp_fit_seconds']:.2f} s", flush=True)
    med = {m: {k: statistics.median(r[k] for r in rs)
               for k in ("samples_per_second", "lstm_fit_seconds", "mlp_fit_seconds")}
           for m, rs in runs.items()}
    return {"repeats": repeats, "median": med,
            "pinned_over_native_samples_per_second": round(
                med["pinned"]["samples_per_second"] / med["native"]["samples_per_second"], 3),
            "pinned_over_native_mlp_fit_seconds": round(
                med["pinned"]["mlp_fit_seconds"] / med["native"]["mlp_fit_seconds"], 3),
            "runs": runs}


# --------------------------------------------------------------------------------------------
# part 2: the cold full run
# --------------------------------------------------------------------------------------------

def _leaves(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, f"{prefix}/{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _leaves(v, f"{prefix}[{i}]")
    else:
        yield prefix, obj


def compare_runs(a_dir: Path, b_dir: Path) -> dict:
    """Headline leaves of every report and the claims' verdicts of run ``b`` against ``a``."""
    per_report, n_all, n_diff = {}, 0, 0
    names = sorted({f.name for d in (a_dir, b_dir) for f in Path(d).glob("[0-9][0-9]-*.json")})
    for name in names:
        fa, fb = Path(a_dir) / name, Path(b_dir) / name
        if not (fa.exists() and fb.exists()):
            per_report[Path(name).stem] = {"only_in": "a" if fa.exists() else "b"}
            continue
        la = dict(_leaves(json.loads(fa.read_text())["headline"]))
        lb = dict(_leaves(json.loads(fb.read_text())["headline"]))
        diff, largest = [], (0.0, None)
        for k in sorted(set(la) | set(lb)):
            va, vb = la.get(k), lb.get(k)
            if va == vb or (isinstance(va, float) and isinstance(vb, float)
                            and math.isnan(va) and math.isnan(vb)):
                continue
            diff.append(k)
            if isinstance(va, (int, float)) and isinstance(vb, (int, float)) \
                    and not isinstance(va, bool) and math.isfinite(va) and math.isfinite(vb):
                if abs(vb - va) > largest[0]:
                    largest = (abs(vb - va), k)
        per_report[fa.stem] = {"leaves": len(set(la) | set(lb)), "differ": len(diff),
                               "largest_abs_difference": largest[0], "largest_at": largest[1]}
        n_all += len(set(la) | set(lb))
        n_diff += len(diff)
    verdicts = {}
    ca, cb = Path(a_dir) / "claims.json", Path(b_dir) / "claims.json"
    if ca.exists() and cb.exists():
        va = {c["id"]: c["verdict"] for c in json.loads(ca.read_text())["claims"]}
        vb = {c["id"]: c["verdict"] for c in json.loads(cb.read_text())["claims"]}
        verdicts = {"claims": len(va),
                    "changed": {i: [va[i], vb.get(i)] for i in va if va[i] != vb.get(i)}}
    return {"leaves": n_all, "differ": n_diff, "per_report": per_report, "verdicts": verdicts}


def cold_run(mode: str, out_dir: Path, quick: bool = False) -> dict:
    """``python -m intent.report`` (full, or ``quick``) from an empty cache; its wall time."""
    what = "quick" if quick else "full"
    with tempfile.TemporaryDirectory(prefix=f"intent-cold-{mode}-") as cache:
        env = _env(mode, INTENT_CACHE_DIR=cache)
        print(f"== cold {what} run, {mode}: reports to {out_dir}", flush=True)
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "intent.report", "--data", "coffee",
                               "--seed", "0", "--out", str(out_dir)]
                              + (["--quick"] if quick else []), env=env, cwd=ROOT,
                              capture_output=quick, text=True)
        seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"the cold {what} {mode} run failed (exit {proc.returncode}); "
                         + ((proc.stdout or "") + (proc.stderr or ""))[-2000:])
    return {"wall_seconds": round(seconds, 1), "out_dir": str(out_dir)}


def lstm_cpu_share(census_result: dict) -> tuple[float, float]:
    """``(LSTM fit CPU seconds run in this run, all CPU seconds of the run)`` of a census
    (``benchmarks/census.py``)."""
    lstm = sum(r["cpu_seconds"] * (r["fits"] - r["from_cache"]) / r["fits"]
               for r in census_result["steps"] if r["model"] == "LSTMClassifier" and r["fits"])
    return float(lstm), float(census_result["cpu_seconds_total"])


def native_estimate(pinned_wall: float, census_result: dict, samples_ratio: float) -> float:
    """The native run's wall seconds estimated from the pinned run's: its LSTM fit CPU
    seconds scaled by ``samples_ratio`` (pinned over native LSTM training samples per second:
    native trains as many samples in that share of the time), everything else as it was."""
    lstm, total = lstm_cpu_share(census_result)
    return pinned_wall * (total - lstm * (1.0 - samples_ratio)) / total


def quick_runs(repeats: int, samples_ratio: float, commit: str | None = None) -> dict:
    """The cold quick run pinned and native, alternating, ``repeats`` times each; the native
    wall time estimated from each pinned run (:func:`native_estimate`) against the measured
    native one (the estimate's error), and the same estimate applied to the committed full
    run's census (``benchmarks/results/reproduce_full.json``)."""
    from census import census

    runs = {"pinned": [], "native": []}
    with tempfile.TemporaryDirectory(prefix="intent-bench-quick-") as tmp:
        for i in range(repeats):
            for mode in (("pinned", "native") if i % 2 == 0 else ("native", "pinned")):
                out = Path(tmp) / f"{mode}-{i}"
                r = cold_run(mode, out, quick=True)
                r["census"] = {k: v for k, v in census(out).items()
                               if k in ("cpu_seconds_total", "fit_cpu_seconds_run")}
                r["lstm_cpu_seconds"], _ = lstm_cpu_share(census(out))
                if mode == "pinned":
                    r["native_estimate_s"] = native_estimate(r["wall_seconds"], census(out),
                                                             samples_ratio)
                runs[mode].append({k: v for k, v in r.items() if k != "out_dir"})
                print(f"  {mode:6s} quick run {r['wall_seconds']:.1f} s", flush=True)
    med = {m: statistics.median(r["wall_seconds"] for r in rs) for m, rs in runs.items()}
    est = statistics.median(r["native_estimate_s"] for r in runs["pinned"])
    error = est / med["native"] - 1.0
    full = json.loads((BENCH_DIR / "reproduce_full.json").read_text())
    full_est = native_estimate(float(full["wall_seconds_total"]), full, samples_ratio)
    return {"repeats": repeats, "runs": runs, "median_wall_s": med,
            "pinned_over_native_wall": round(med["pinned"] / med["native"], 3),
            "native_estimate_s": est, "estimate_error": round(error, 3),
            "full_run": {"pinned_wall_s": full["wall_seconds_total"], "commit": full["commit"],
                         "native_estimate_s": round(full_est, 1),
                         "native_estimate_range_s": sorted(
                             [round(full_est / (1 + error), 1), round(full_est, 1)])},
            "commit": commit or git_commit(),
            "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds")}


def full_runs(pinned_out: Path | None, commit: str | None = None) -> dict:
    with tempfile.TemporaryDirectory(prefix="intent-bench-reports-") as tmp:
        p_out = Path(pinned_out) if pinned_out else Path(tmp) / "pinned"
        n_out = Path(tmp) / "native"
        pinned = cold_run("pinned", p_out)
        native = cold_run("native", n_out)
        moved = compare_runs(p_out, n_out)
    return {"pinned": pinned, "native": native,
            "pinned_over_native_wall": round(pinned["wall_seconds"] / native["wall_seconds"], 3),
            "native_against_pinned": moved,
            "commit": commit or git_commit(),
            "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--full", action="store_true", help="also the two cold full runs (~45 min)")
    ap.add_argument("--quick-runs", action="store_true",
                    help="also the cold quick run pinned and native, --repeats times each, and "
                         "the full run's native cost estimated from its census (~30 min)")
    ap.add_argument("--pinned-out", type=Path, default=None,
                    help="write the pinned full run's reports here (default: a temporary dir)")
    args = ap.parse_args(argv)
    previous = json.loads(OUT.read_text()) if OUT.exists() else {}
    print("== LSTM throughput, pinned against native", flush=True)
    result = {"machine": arithmetic.machine(), "pinned_env": arithmetic.pinned_settings(),
              "native_means": "INTENT_ARITHMETIC=native: every library's own kernels and "
                              "thread counts (OpenBLAS and OpenMP on all cores; the LSTM "
                              "keeps its own one torch thread)",
              "commit": git_commit(),
              "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
              "lstm_throughput": lstm_throughput(args.repeats)}
    result["cold_full_run"] = previous.get("cold_full_run",
                                           {"note": "not measured yet: make bench FULL=1"})
    result["cold_quick_runs"] = previous.get("cold_quick_runs",
                                             {"note": "not measured yet: --quick-runs"})
    OUT.parent.mkdir(parents=True, exist_ok=True)
    # part 1 is written before the full runs start: an interrupted full run keeps it
    OUT.write_text(json.dumps(result, indent=1) + "\n")
    if args.quick_runs:
        # the commit the run started at: part 1 has written the (tracked) results file since
        result["cold_quick_runs"] = quick_runs(
            args.repeats, result["lstm_throughput"]["pinned_over_native_samples_per_second"],
            result["commit"])
        OUT.write_text(json.dumps(result, indent=1) + "\n")
        q = result["cold_quick_runs"]
        print(f"cold quick run: pinned / native wall {q['pinned_over_native_wall']}; the "
              f"estimate from the census is off by {100 * q['estimate_error']:+.1f} %; the full "
              f"run natively: about {q['full_run']['native_estimate_s']} s")
    if args.full:
        result["cold_full_run"] = full_runs(args.pinned_out, result["commit"])
        OUT.write_text(json.dumps(result, indent=1) + "\n")
    thr = result["lstm_throughput"]
    print(f"LSTM samples/s pinned / native = {thr['pinned_over_native_samples_per_second']}, "
          f"MLP fit s pinned / native = {thr['pinned_over_native_mlp_fit_seconds']}")
    full = result["cold_full_run"]
    if "pinned" in full:
        print(f"cold full run: pinned {full['pinned']['wall_seconds']} s, native "
              f"{full['native']['wall_seconds']} s (measured at {full['commit']}, {full['date']})")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
