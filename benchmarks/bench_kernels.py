"""Does the kernel fork server earn its place? The cold quick study with and without it.

Runs the quick study (``python -m intent.report --quick``) from an empty cache in a temporary
folder (``intent.report.verify.run_quick_study``), alternately with the notebooks' kernels
forked from the server (``intent.report.kernels``) and started the usual way
(``INTENT_KERNEL_SERVER=0``), ``--repeats`` times each (default 3), and records per run the
wall seconds and the CPU seconds of the child processes (``resource.getrusage``). The server
stays worth keeping when it saves more than 10 % of the cold quick run's wall time (median
over the repeats).

Writes ``benchmarks/results/kernels.json`` and prints a table. Usage:
``python -m intent.arithmetic -- python benchmarks/bench_kernels.py [--repeats N]``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from intent.config import BENCH_DIR  # noqa: E402
from intent.report.kernels import ENV_KERNEL_SERVER  # noqa: E402
from intent.report.verify import run_quick_study  # noqa: E402

#: the share of the cold quick run's wall time the server must save to stay
KEEP_IF_SAVES = 0.10


def one_run(forked: bool) -> dict:
    """One cold quick run; ``forked`` False sets ``INTENT_KERNEL_SERVER=0``."""
    saved = os.environ.get(ENV_KERNEL_SERVER)
    if forked:
        os.environ.pop(ENV_KERNEL_SERVER, None)
    else:
        os.environ[ENV_KERNEL_SERVER] = "0"
    try:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        with tempfile.TemporaryDirectory(prefix="intent-bench-kernels-") as tmp:
            wall = run_quick_study(Path(tmp))
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        if saved is None:
            os.environ.pop(ENV_KERNEL_SERVER, None)
        else:
            os.environ[ENV_KERNEL_SERVER] = saved
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"forked": forked, "wall_s": wall, "cpu_s": cpu}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    runs = []
    for _ in range(a.repeats):
        for forked in (True, False):             # alternating: a slow spell hits both
            runs.append(one_run(forked))
            r = runs[-1]
            print(f"{'forked' if forked else 'usual '} kernels: {r['wall_s']:.1f} s wall, "
                  f"{r['cpu_s']:.1f} CPU-s", flush=True)
    med = {k: {m: statistics.median(r[m] for r in runs if r["forked"] == k)
               for m in ("wall_s", "cpu_s")} for k in (True, False)}
    saves = 1.0 - med[True]["wall_s"] / med[False]["wall_s"]
    out = {"what": "cold quick study (empty cache), kernels forked from the server vs started "
                   "the usual way (INTENT_KERNEL_SERVER=0), alternating",
           "repeats": a.repeats, "runs": runs,
           "median": {"forked": med[True], "usual": med[False]},
           "wall_share_saved": saves, "keep_if_saves": KEEP_IF_SAVES,
           "keep_server": saves > KEEP_IF_SAVES, "machine_cpus": os.cpu_count()}
    BENCH_DIR.mkdir(parents=True, exist_ok=True)
    path = BENCH_DIR / "kernels.json"
    path.write_text(json.dumps(out, indent=2))
    print(f"median wall: forked {med[True]['wall_s']:.1f} s, usual {med[False]['wall_s']:.1f} s: "
          f"the server saves {100 * saves:.1f} % (keep above {100 * KEEP_IF_SAVES:.0f} %); "
          f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
