"""Does this machine give the committed numbers? ``make verify`` runs the quick study from an
empty cache in a temporary folder and compares every headline leaf of every report (and every
claim's verdicts) with the committed reference of the quick run, ``reports/quick-reference.json``;
``make verify-update`` rewrites that reference on purpose. Either records the machine in the
ledger ``benchmarks/results/machines.json``.

Command line::

    python -m intent.report.verify [--update] [--reports DIR] [--reference FILE] [--ledger FILE]

``--reports DIR`` compares the quick reports already in ``DIR`` instead of running the study.
Leaves are compared bit for bit (a float equal to its reference to the last digit of its JSON
form); the exit status is 1 when any differs, is missing or is new.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .. import arithmetic
from ..config import BENCH_DIR, REPORTS_DIR, ROOT, git_commit

REFERENCE = REPORTS_DIR / "quick-reference.json"
LEDGER = BENCH_DIR / "machines.json"
#: the libraries whose arithmetic the numbers go through
LIBRARIES = ("numpy", "scipy", "sklearn", "torch", "pandas")
#: leaves that are durations of this run, not results: wall-clock times (the worlds' family
#: times) and CPU costs (the family's ``cost`` block and its "(CPU s)" summary line); not
#: compared, and counted
TIMING_LEAF = re.compile(r"(/seconds|run time \(s\)|/cost/[^/\[]+|\(CPU s\))$")
#: the instruction-set flags of /proc/cpuinfo that choose kernels in those libraries
ISA_FLAGS = ("sse4_2", "avx", "avx2", "fma", "f16c", "avx512f", "avx512bw", "avx512vl",
             "avx512dq", "avx512_vnni", "avx512_bf16", "amx_tile")


# the leaves
# --------------------------------------------------------------------------------------------
def _flatten(x, prefix: str, out: dict) -> None:
    if isinstance(x, dict):
        for k, v in x.items():
            _flatten(v, f"{prefix}/{k}", out)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            _flatten(v, f"{prefix}[{i}]", out)
    else:
        out[prefix] = x


def headline_leaves(report_dir: Path | str) -> dict:
    """Every leaf of every report's ``headline`` in ``report_dir`` (``NN-topic.json``), keyed
    ``NN-topic/path/to[0]/leaf``, and every claim's verdicts (``claims/<id>/verdict``,
    ``claims/<id>/anticipation``) from ``claims.json``. Raises FileNotFoundError naming the
    folder when it holds no report."""
    report_dir = Path(report_dir)
    files = sorted(p for p in report_dir.glob("[0-9][0-9]-*.json"))
    if not files:
        raise FileNotFoundError(f"{report_dir}: no report JSON (NN-topic.json) here: run the "
                                f"quick study into it (python -m intent.report --quick --out "
                                f"{report_dir})")
    out: dict = {}
    for f in files:
        _flatten(json.loads(f.read_text()).get("headline"), f.stem, out)
    claims = report_dir / "claims.json"
    if claims.exists():
        for c in json.loads(claims.read_text()).get("claims", []):
            out[f"claims/{c['id']}/verdict"] = c.get("verdict")
            out[f"claims/{c['id']}/anticipation"] = (c.get("anticipation") or {}).get("verdict")
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def _gap(a, b) -> float:
    """How far apart two leaves are: |a - b| for numbers, inf for anything else."""
    num = (int, float)
    if isinstance(a, num) and isinstance(b, num) and not isinstance(a, bool) \
            and not isinstance(b, bool) and math.isfinite(a) and math.isfinite(b):
        return abs(float(a) - float(b))
    return math.inf


def compare(reference: dict, leaves: dict, largest: int = 10) -> dict:
    """Leaf by leaf: ``leaves`` (the count compared: the union of both key sets but the
    :data:`TIMING_LEAF` durations, counted in ``timings``), ``differing`` (a value differs, or
    the leaf is only on one side), ``missing`` (in the reference only), ``new`` (here only)
    and the ``largest`` differences, furthest first (non-numbers first)."""
    every = set(reference) | set(leaves)
    keys = sorted(k for k in every if not TIMING_LEAF.search(k))
    diffs = [k for k in keys if k not in reference or k not in leaves
             or not _same(reference[k], leaves[k])]
    changed = [k for k in diffs if k in reference and k in leaves]
    changed.sort(key=lambda k: -_gap(reference[k], leaves[k]))
    return {"leaves": len(keys), "differing": len(diffs), "timings": len(every) - len(keys),
            "missing": sorted(set(reference) - set(leaves)),
            "new": sorted(set(leaves) - set(reference)),
            "largest": [{"leaf": k, "reference": reference[k], "here": leaves[k],
                         "gap": _gap(reference[k], leaves[k])} for k in changed[:largest]]}


def describe(result: dict) -> str:
    """The comparison in a few lines: ``N of M headline leaves differ`` and the largest."""
    lines = [f"{result['differing']} of {result['leaves']} headline leaves differ"
             + (f" ({result['timings']} durations (wall clock, CPU cost) not compared)"
                if result.get("timings") else "")]
    for d in result["largest"]:
        gap = "" if math.isinf(d["gap"]) else f" (|difference| {d['gap']:.3g})"
        lines.append(f"    {d['leaf']}: reference {d['reference']!r}, here {d['here']!r}{gap}")
    for what in ("missing", "new"):
        if result[what]:
            lines.append(f"    {len(result[what])} leaves {what}"
                         f"{' here' if what == 'missing' else ' (not in the reference)'}: "
                         + ", ".join(result[what][:5]) + (" ..." if len(result[what]) > 5 else ""))
    return "\n".join(lines)


# the ledger
# --------------------------------------------------------------------------------------------
def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version
    names = {"sklearn": "scikit-learn"}
    out = {"python": platform.python_version()}
    for lib in LIBRARIES:
        try:
            out[lib] = version(names.get(lib, lib))
        except PackageNotFoundError:
            out[lib] = None
    return out


def machine_row(kind: str, result: dict | None, reference_commit: str | None,
                seconds: float | None) -> dict:
    """A ledger row for this machine: CPU vendor and model, ISA flags, generation (family,
    model number, cache sizes: :func:`intent.arithmetic.cpu_generation`), library versions, the
    arithmetic mode, what was checked (``kind``) and how many leaves differed."""
    m = arithmetic.machine()
    flags = arithmetic.cpu_flags()
    return {"date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d"),
            "kind": kind, "cpu_vendor": m["vendor"], "cpu_model": m["cpu"], "cores": m["cores"],
            "capability": m["capability"], "isa_flags": [f for f in ISA_FLAGS if f in flags],
            "cpu_generation": arithmetic.cpu_generation(),
            "arithmetic": arithmetic.status()["mode"], "libraries": _versions(),
            "commit": git_commit(), "reference_commit": reference_commit,
            "leaves": None if result is None else result["leaves"],
            "differing_leaves": None if result is None else result["differing"],
            "seconds": None if seconds is None else round(seconds, 1)}


def _row_key(row: dict) -> tuple:
    """One machine and one check: the CPU (vendor, model name, ISA flags, family, model
    number and caches: one model name covers CPUs of several generations), arithmetic,
    libraries, kind and reference."""
    return (row["kind"], row["cpu_vendor"], row["cpu_model"], row.get("capability"),
            tuple(row.get("isa_flags") or ()),
            json.dumps(row.get("cpu_generation"), sort_keys=True), row["arithmetic"],
            json.dumps(row["libraries"], sort_keys=True), row["reference_commit"])


def record(row: dict, ledger: Path | str = LEDGER) -> list[dict]:
    """Add ``row`` to the ledger, replacing the row of the same machine (CPU and its ISA flags),
    libraries, arithmetic, kind and reference (the latest check of a machine is the one
    listed); returns the rows."""
    ledger = Path(ledger)
    rows = json.loads(ledger.read_text())["machines"] if ledger.exists() else []
    rows = [r for r in rows if _row_key(r) != _row_key(row)] + [row]
    ledger.parent.mkdir(parents=True, exist_ok=True)
    ledger.write_text(json.dumps({"what": "machines on which make verify (or the full study) "
                                          "was checked against the committed reference",
                                  "machines": rows}, indent=1) + "\n")
    return rows


# the run
# --------------------------------------------------------------------------------------------
def run_quick_study(folder: Path, data: str = "coffee", seed: int = 0) -> float:
    """The quick study into ``folder/reports`` with an empty cache (``folder/cache``), in a
    child process that inherits this one's arithmetic; returns its wall seconds. Raises
    RuntimeError with the run's last lines when it fails."""
    env = {**os.environ, "INTENT_CACHE_DIR": str(folder / "cache")}
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "intent.report", "--quick", "--data", data,
                           "--seed", str(seed), "--out", str(folder / "reports")],
                          cwd=ROOT, env=env, text=True, capture_output=True)
    if proc.returncode:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-20:])
        raise RuntimeError(f"the quick study failed in {folder} (exit {proc.returncode}):\n{tail}")
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m intent.report.verify",
                                 description="Compare a cold quick run's headline leaves and "
                                             "verdicts with the committed reference.")
    ap.add_argument("--update", action="store_true",
                    help="write the reference from this run (make verify-update)")
    ap.add_argument("--reports", default=None,
                    help="compare the quick reports in this folder instead of running the study")
    ap.add_argument("--reference", default=str(REFERENCE))
    ap.add_argument("--ledger", default=str(LEDGER))
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    a = ap.parse_args(argv)
    reference = Path(a.reference)
    if not a.update and not reference.exists():
        print(f"error: no reference {reference}: make verify-update writes one", file=sys.stderr)
        return 2
    tmp, seconds = None, None
    try:
        if a.reports is None:
            tmp = Path(tempfile.mkdtemp(prefix="intent-verify-"))
            print(f"verify: the quick study from an empty cache in {tmp} ...", flush=True)
            seconds = run_quick_study(tmp)
            report_dir = tmp / "reports"
        else:
            report_dir = Path(a.reports)
        leaves = headline_leaves(report_dir)
        run = json.loads((report_dir / "run.json").read_text()) \
            if (report_dir / "run.json").exists() else {}
        commit = git_commit()
        if a.update:
            reference.write_text(json.dumps({"commit": commit, "run_id": run.get("run_id"),
                                             "machine": arithmetic.machine(),
                                             "leaves": leaves}, indent=0, sort_keys=True) + "\n")
            record(machine_row("verify-update", compare(leaves, leaves), commit, seconds),
                   a.ledger)
            print(f"verify: wrote {reference} ({len(leaves)} leaves) and a row of {a.ledger}")
            return 0
        ref = json.loads(reference.read_text())
        result = compare(ref["leaves"], leaves)
        print(describe(result))
        record(machine_row("verify", result, ref.get("commit"), seconds), a.ledger)
        print(f"verify: this machine ({arithmetic.machine()['cpu']}) recorded in {a.ledger}")
        return 1 if result["differing"] else 0
    finally:
        if tmp is not None and not a.keep:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
