"""The command line: ``python -m intent.report --data coffee --seed 0 [--quick] [--out DIR]
[--only NN ...] [--keep-going] [--sequential | --parallel N] [--check]`` (``make reproduce``
calls it)."""
from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ..config import NOTEBOOKS_DIR, REPORTS_DIR
from .execute import QUICK_REPORTS_DIR, notebooks, run_all
from .provenance import current_run, staleness

# CLI
# --------------------------------------------------------------------------------------------
#: the first paragraph of the runner's docstring (what ``--help`` says)
DESCRIPTION = ("Run the study's notebooks headlessly and publish them as self-contained HTML "
               "reports.")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m intent.report", description=DESCRIPTION)
    ap.add_argument("--data", default="coffee",
                    help="simulator scenario (coffee, waiter, info) or a recording "
                         "(.parquet / .csv track table, Kinect .json)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="small data and few runs (<= 2 min)")
    ap.add_argument("--out", default=None,
                    help="output directory (default reports/; quick runs: reports/quick/, so a "
                         "quick run never overwrites the committed reports of the full run)")
    ap.add_argument("--only", nargs="*", help="run only these notebooks (name or NN prefix)")
    ap.add_argument("--notebooks", default=str(NOTEBOOKS_DIR), help=argparse.SUPPRESS)
    ap.add_argument("--keep-going", action="store_true",
                    help="run the remaining notebooks after a failure (the run still fails)")
    ap.add_argument("--sequential", action="store_true",
                    help="run the notebooks one after another in order (default: side by side "
                         "as their declared inputs allow, sharing the cores; same numbers)")
    ap.add_argument("--parallel", type=int, default=None, metavar="N",
                    help="notebooks run at once (default: the number of cores the fits use)")
    ap.add_argument("--check", action="store_true",
                    help="run nothing: compare the commit the reports were rendered from with "
                         "the code; exit status 1 when the reports are older than the code")
    ap.add_argument("--if-stale", action="store_true",
                    help="run nothing when the reports in --out are already this tree's complete "
                         "run with these parameters (make reproduce QUICK=1 after make test; "
                         "FORCE=1 runs it again)")
    a = ap.parse_args(argv)
    if a.check:
        st = staleness(a.out or REPORTS_DIR)
        print(("WARNING: " if st["stale"] else "ok: ") + st["message"])
        for f in st["changed"][:20]:
            print("    changed: " + f)
        if len(st["changed"]) > 20:
            print(f"    ... and {len(st['changed']) - 20} more")
        for f in st["untracked"][:20]:
            print("    untracked: " + f)
        return 1 if st["stale"] else 0
    if a.out is None:
        a.out = str(QUICK_REPORTS_DIR if a.quick else REPORTS_DIR)
    if a.if_stale and not a.only:
        why = current_run(a.out, a.data, a.seed, a.quick,
                          [p.stem for p in notebooks(Path(a.notebooks))])
        if why:
            print(f"intent.report: nothing to run: {why} (FORCE=1 runs it again)")
            return 0
    committed = staleness(REPORTS_DIR)
    if committed["stale"]:
        print("WARNING: " + committed["message"], file=sys.stderr)
    logging.basicConfig(level=logging.WARNING)
    logging.getLogger("traitlets").setLevel(logging.ERROR)  # nbconvert's alt-text nagging
    if a.parallel is not None and a.parallel < 1:
        ap.error(f"--parallel {a.parallel}: give a positive number of notebooks")
    print(f"intent.report: DATA={a.data} SEED={a.seed} QUICK={a.quick} -> {a.out} "
          f"({'sequential' if a.sequential else 'scheduled'})")
    res = run_all(a.data, a.seed, a.quick, out_dir=a.out, only=a.only, keep_going=a.keep_going,
                  nb_dir=a.notebooks, sequential=a.sequential, max_parallel=a.parallel)
    total = sum(r.html_bytes for r in res.results)
    print(f"{'done' if res.ok else 'FAILED'} in {res.seconds:.1f} s; "
          f"{sum(r.ok for r in res.results)} reports, {total / 1e6:.2f} MB; "
          f"index: {Path(a.out) / 'index.html'}")
    if not res.ok:
        for r in res.results:
            if not r.ok:
                print("error: " + r.error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
