"""The pinned arithmetic, end to end: the same short LSTM and MLP fits, run in child processes
that stand for two machines (the kernels each library would choose there, forced through the
libraries' own variables), differ unpinned and give the same bits once pinned.

The two "machines": one without AVX2 (torch DEFAULT, oneDNN SSE4.1, MKL SSE4.2, OpenBLAS
Nehalem, numpy without its AVX2 and AVX-512 loops) and one with AVX2 (torch avx2, oneDNN AVX2,
MKL AVX2, OpenBLAS Haswell). Forcing a kernel needs the machine to have it: on a machine without
AVX2 the test says so and skips.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from intent import arithmetic

CHILD = Path(__file__).with_name("fit_child.py")

#: what each library would choose by itself on the two machines
MACHINES = {
    "no-avx2": {"ATEN_CPU_CAPABILITY": "default", "ONEDNN_MAX_CPU_ISA": "SSE41",
                "MKL_ENABLE_INSTRUCTIONS": "SSE4_2", "OPENBLAS_CORETYPE": "Nehalem",
                "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"},
    "avx2": {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "AVX2",
             "MKL_ENABLE_INSTRUCTIONS": "AVX2", "OPENBLAS_CORETYPE": "Haswell"},
}
_SCRUB = set(arithmetic.PINNED_ENV) | {"MKL_ENABLE_INSTRUCTIONS", arithmetic.ENV_MODE}


def _env(machine: str, mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _SCRUB}
    env.update(MACHINES[machine])
    env["OMP_NUM_THREADS"] = env["MKL_NUM_THREADS"] = env["OPENBLAS_NUM_THREADS"] = "2"
    if mode == "native":
        env[arithmetic.ENV_MODE] = "native"
    return env


def _start(machine: str, mode: str, launcher: bool = False) -> subprocess.Popen:
    cmd = [sys.executable, str(CHILD)]
    if launcher:   # as make test / make reproduce / a Dask worker start their processes
        cmd = [sys.executable, "-m", "intent.arithmetic", "--", *cmd]
    return subprocess.Popen(cmd, env=_env(machine, mode), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _result(proc: subprocess.Popen) -> dict:
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, f"child failed ({proc.args}):\n{err[-3000:]}"
    return json.loads(out.strip().splitlines()[-1])


def _run_pairs(*specs) -> list[dict]:
    """Run the children two at a time (the machine's two cores)."""
    results = []
    for i in range(0, len(specs), 2):
        procs = [_start(*s) for s in specs[i:i + 2]]
        results += [_result(p) for p in procs]
    return results


@pytest.fixture(scope="module")
def runs():
    if arithmetic.machine_capability() not in ("AVX2", "AVX512"):
        pytest.skip(f"this machine ({arithmetic.machine()['cpu']}, capability "
                    f"{arithmetic.machine_capability()}) has no AVX2: it cannot run the avx2 "
                    f"kernels, so neither the difference nor the pinned bits can be shown here")
    native_a, native_b, pinned_a, pinned_b = _run_pairs(
        ("no-avx2", "native"), ("avx2", "native"),
        ("no-avx2", "pinned", True), ("avx2", "pinned", False))
    return {"native": (native_a, native_b), "pinned": (pinned_a, pinned_b)}


def test_the_two_machines_run_other_kernels_unpinned(runs):
    a, b = runs["native"]
    assert a["mode"] == b["mode"] == "native"
    assert a["effective"]["torch_capability"] == "DEFAULT"
    assert b["effective"]["torch_capability"] == "AVX2"
    assert a["effective"]["openblas"] == ["Nehalem"] and b["effective"]["openblas"] == ["Haswell"]
    assert a["effective"]["max_threads"] == 2


def test_pinned_fits_give_the_same_bits_on_both_machines(runs):
    a, b = runs["pinned"]
    for r in (a, b):
        assert r["mode"] == "pinned" and r["in_effect"], r
        assert r["effective"] == {"torch_capability": "AVX2", "numpy_avx512": False,
                                  "openblas": ["Haswell"], "max_threads": 1}
    assert a["lstm"] == b["lstm"], "pinned LSTM fits differ between the two machines"
    assert a["mlp"] == b["mlp"], "pinned MLP fits differ between the two machines"


def test_unpinned_fits_differ_between_the_machines(runs):
    """The check can fail: unpinned, the same seeds give other bits on the two machines (else
    the pinned equality above would prove nothing)."""
    a, b = runs["native"]
    same = [m for m in ("lstm", "mlp") if a[m] == b[m]]
    if same:
        pytest.skip(f"on this machine the unpinned {same} fits agree under both kernel sets: "
                    f"the difference the pin removes cannot be shown here")
    assert a["lstm"] != b["lstm"] and a["mlp"] != b["mlp"]
    # and pinning is not a no-op: the pinned bits are not the no-AVX2 machine's own
    assert runs["pinned"][0]["lstm"] != a["lstm"]
