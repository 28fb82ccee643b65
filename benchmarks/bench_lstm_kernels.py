"""Benchmark: the LSTM without oneDNN, a candidate for the same bits on every CPU vendor.

torch's CPU LSTM runs on oneDNN, whose kernels are chosen at run time (instruction set, and
blocking from the CPU's cache sizes); with oneDNN switched off (``torch.backends.mkldnn``)
torch runs its own LSTM: matrix products through MKL (pinned to its reproducible branch,
``MKL_CBWR=COMPATIBLE``, which MKL documents as giving the same results on Intel and AMD) and
ATen's element-wise kernels (pinned to ``avx2``). This measures, on this machine:

1. **Which kernel choices move each path's bits**: the same short LSTM fit (``fit_child``
   below: 40 fixed synthetic sequences, 2 epochs) in child processes, each with the pinned
   settings but one variable forced to what another machine would choose (oneDNN's
   instruction set SSE4.1 or AVX-512; MKL's instructions SSE4.2 or AVX-512; MKL's automatic
   branch instead of ``COMPATIBLE``), with oneDNN on and off: the SHA-1 of the predicted
   probabilities. A variable whose forcing changes a path's bits is one that path depends on.
   A child pinned by ``import intent`` itself checks that the settings set by hand are the pin.
2. **What the path costs**: the study's LSTM fit on 80% of the quick coffee data (100
   sequences, f5, one thread: ``bench_arithmetic.TRAIN_ROWS``) with oneDNN on and off, alternating, ``--repeats`` times each:
   training samples (time steps) per second of epoch time, and batch inference
   (``predict_proba`` on the same rows) samples per second. The two paths round differently,
   so their epoch counts may differ: the rate is per sample-step. Streaming (``intent.online``)
   steps the LSTM in numpy from the trained weights, not in torch: its rate does not depend on
   the path (``bench_online.py``).

Results: ``benchmarks/results/lstm_kernels.json``.
Usage: ``python benchmarks/bench_lstm_kernels.py [--repeats 3]``.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_arithmetic import TRAIN_ROWS  # noqa: E402
from intent import arithmetic  # noqa: E402
from intent.config import BENCH_DIR, git_commit  # noqa: E402

OUT = BENCH_DIR / "lstm_kernels.json"
#: the child's switch: "1" oneDNN on (torch's default), "0" off
ENV_ONEDNN = "BENCH_ONEDNN"

#: part 1's child: a short fit on fixed synthetic sequences, its bits (one JSON line)
BITS_CHILD = r"""
import hashlib, json, os
import intent
import torch
torch.backends.mkldnn.enabled = os.environ["BENCH_ONEDNN"] == "1"
import numpy as np
from intent.models import make_model
rng = np.random.default_rng(7)
n_seq, steps = 40, 30
X = rng.normal(size=(n_seq * steps, 6))
groups = np.repeat(np.arange(n_seq), steps)
y = np.repeat(rng.random(n_seq) < 0.5, steps).astype(int)
X[y == 1, 0] += 0.4
m = make_model("lstm", seed=0, max_epochs=2, n_threads=1).fit(X, y, groups=groups)
p = np.ascontiguousarray(m.predict_proba(X, groups=groups)[:, 1], dtype=np.float64)
print(json.dumps({"bits": hashlib.sha1(p.tobytes()).hexdigest()[:16],
                  "onednn": torch.backends.mkldnn.enabled}))
"""

#: part 2's child: the study's LSTM fit on bench_arithmetic's training rows, its rates (one
#: JSON line)
RATE_CHILD = r"""
import json, os, time
import intent
import torch
torch.backends.mkldnn.enabled = os.environ["BENCH_ONEDNN"] == "1"
from intent.models import make_model
""" + TRAIN_ROWS + r"""
m = make_model("lstm", seed=0, n_threads=1)
m.fit(des.X[tr], des.y[tr], groups=des.g[tr])
epochs = len(m.history_); train_s = sum(h["seconds"] for h in m.history_)
t0 = time.perf_counter(); m.predict_proba(des.X[tr], groups=des.g[tr]); pred_s = time.perf_counter() - t0
print(json.dumps(dict(train_samples_per_second=m.n_train_samples_ * epochs / train_s,
                      predict_samples_per_second=len(tr) / pred_s, epochs=epochs,
                      onednn=torch.backends.mkldnn.enabled)))
"""

#: part 1's kernel choices: one variable forced over the pinned settings (None: as pinned;
#: ``MKL_CBWR`` None in "MKL automatic": the variable removed)
FORCED = {
    "as pinned": {},
    "oneDNN SSE4.1": {"ONEDNN_MAX_CPU_ISA": "SSE41"},
    "oneDNN AVX-512": {"ONEDNN_MAX_CPU_ISA": "AVX512_CORE"},
    "MKL SSE4.2": {"MKL_ENABLE_INSTRUCTIONS": "SSE4_2"},
    "MKL AVX-512": {"MKL_ENABLE_INSTRUCTIONS": "AVX512"},
    "MKL automatic": {"MKL_CBWR": None},
}


def child_env(onednn: bool, forced: dict | None = None) -> dict:
    """The pinned settings set by hand, with the mode ``native`` so that the pin leaves a
    forced variable as it is; ``forced`` overrides (a None value removes the variable)."""
    env = {k: v for k, v in os.environ.items()
           if k not in arithmetic.PINNED_VARIABLES and k != "MKL_ENABLE_INSTRUCTIONS"}
    env.pop("DASK_SCHEDULER", None)
    env = arithmetic.pinned_environment(env)
    env[arithmetic.ENV_MODE] = "native"
    for k, v in (forced or {}).items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    env[ENV_ONEDNN] = "1" if onednn else "0"
    return env


def _run(code: str, env: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def bits_under_forced_kernels() -> dict:
    """Part 1: path -> forced choice -> bits, and per path the choices that moved its bits."""
    out: dict = {}
    for path, onednn in (("oneDNN", True), ("without oneDNN", False)):
        bits = {name: _run(BITS_CHILD, child_env(onednn, f))["bits"]
                for name, f in FORCED.items()}
        # the settings set by hand are the pin: a child pinned by `import intent` agrees
        pinned = {k: v for k, v in child_env(onednn).items() if k != arithmetic.ENV_MODE}
        by_pin = _run(BITS_CHILD, pinned)["bits"]
        out[path] = {"bits": bits, "pinned_by_import": by_pin,
                     "by_hand_is_the_pin": by_pin == bits["as pinned"],
                     "moved_by": [n for n, b in bits.items() if b != bits["as pinned"]]}
        print(f"  {path:15s} bits moved by: {', '.join(out[path]['moved_by']) or 'nothing'}",
              flush=True)
    return out


def rates(repeats: int) -> dict:
    """Part 2: per path the runs and their medians, and without over with oneDNN."""
    subprocess.run([sys.executable, "-c", "import intent; from intent.study.data import "
                    "load_data; load_data('coffee', seed=0, n_sequences=100)"],
                   env=child_env(True), cwd=ROOT, check=True)   # no timed child simulates
    runs = {"oneDNN": [], "without oneDNN": []}
    for i in range(repeats):
        for path in (list(runs) if i % 2 == 0 else list(runs)[::-1]):
            r = _run(RATE_CHILD, child_env(path == "oneDNN"))
            runs[path].append(r)
            print(f"  {path:15s} train {r['train_samples_per_second']:8.0f} samples/s "
                  f"({r['epochs']} epochs), predict {r['predict_samples_per_second']:9.0f} "
                  f"samples/s", flush=True)
    keys = ("train_samples_per_second", "predict_samples_per_second")
    med = {p: {k: statistics.median(r[k] for r in rs) for k in keys} for p, rs in runs.items()}
    train = med["without oneDNN"]["train_samples_per_second"] / med["oneDNN"][
        "train_samples_per_second"]
    return {"repeats": repeats, "median": med,
            "without_over_with_train_samples_per_second": round(train, 3),
            "training_time_factor": round(1.0 / train, 2),
            "without_over_with_predict_samples_per_second": round(
                med["without oneDNN"]["predict_samples_per_second"]
                / med["oneDNN"]["predict_samples_per_second"], 3),
            "runs": runs}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print("== the LSTM's bits under other kernel choices, oneDNN on and off", flush=True)
    result = {"machine": arithmetic.machine(), "cpu_generation": arithmetic.cpu_generation(),
              "commit": git_commit(),
              "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
              "forced": {k: v for k, v in FORCED.items()},
              "bits": bits_under_forced_kernels()}
    print("== the LSTM's training and inference rates, oneDNN on and off", flush=True)
    result["rates"] = rates(args.repeats)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=1) + "\n")
    r = result["rates"]
    print(f"without oneDNN the LSTM trains {r['without_over_with_train_samples_per_second']}x "
          f"as many samples per second (training takes {r['training_time_factor']}x the "
          f"time); batch inference {r['without_over_with_predict_samples_per_second']}x")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
