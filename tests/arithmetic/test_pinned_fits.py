"""The pinned arithmetic, end to end: the same short LSTM and MLP fits, run in child processes
that stand for other machines (the kernels each library would choose there, forced through the
libraries' own variables), differ unpinned and give the same bits once pinned, whether the pin
comes from the launcher or from `import intent` over the inherited settings.

The "machines": one without AVX2 (torch DEFAULT, oneDNN SSE4.1, MKL SSE4.2, OpenBLAS Nehalem,
numpy without its AVX2 and AVX-512 loops), one with AVX2 (torch avx2, oneDNN AVX2, MKL AVX2,
OpenBLAS Haswell) and this machine as it is (AVX-512 here). Forcing a kernel needs the machine
to have it: on a machine without AVX2 the test says so and skips.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from intent import arithmetic

#: child processes that train under each machine's kernel choices (about a minute)
pytestmark = pytest.mark.slow

CHILD = Path(__file__).with_name("fit_child.py")

#: what each library would choose by itself on the two machines ("this machine": nothing
#: forced, its own choices, AVX-512 here)
MACHINES = {
    "no-avx2": {"ATEN_CPU_CAPABILITY": "default", "ONEDNN_MAX_CPU_ISA": "SSE41",
                "MKL_ENABLE_INSTRUCTIONS": "SSE4_2", "OPENBLAS_CORETYPE": "Nehalem",
                "NPY_DISABLE_CPU_FEATURES": ("X86_V3 "
                                             + arithmetic.numpy_disabled_features()).strip()},
    "avx2": {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "AVX2",
             "MKL_ENABLE_INSTRUCTIONS": "AVX2", "OPENBLAS_CORETYPE": "Haswell"},
    "this machine": {},
}
_SCRUB = set(arithmetic.PINNED_VARIABLES) | {"MKL_ENABLE_INSTRUCTIONS", arithmetic.ENV_MODE}


def _env(machine: str, mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _SCRUB}
    env.update({k: v for k, v in MACHINES[machine].items() if v})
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
    return {**json.loads(out.strip().splitlines()[-1]), "stderr": err}


def _run_pairs(specs: dict) -> dict:
    """Run the children two at a time (the machine's two cores)."""
    names, results = list(specs), {}
    for i in range(0, len(names), 2):
        procs = {n: _start(*specs[n]) for n in names[i:i + 2]}
        results.update({n: _result(p) for n, p in procs.items()})
    return results


@pytest.fixture(scope="module")
def runs():
    if arithmetic.machine_capability() not in ("AVX2", "AVX512"):
        pytest.skip(f"this machine ({arithmetic.machine()['cpu']}, capability "
                    f"{arithmetic.machine_capability()}) has no AVX2: it cannot run the avx2 "
                    f"kernels, so neither the difference nor the pinned bits can be shown here")
    return _run_pairs({
        "native no-avx2": ("no-avx2", "native"), "native avx2": ("avx2", "native"),
        "native this machine": ("this machine", "native"),
        # pinned by the launcher, and by `import intent` alone over the inherited settings
        "pinned no-avx2 launcher": ("no-avx2", "pinned", True),
        "pinned no-avx2 import": ("no-avx2", "pinned"),
        "pinned avx2 import": ("avx2", "pinned"),
        "pinned this machine import": ("this machine", "pinned")})


@pytest.mark.slow
def test_the_machines_run_other_kernels_unpinned(runs):
    a, b = runs["native no-avx2"], runs["native avx2"]
    assert a["mode"] == b["mode"] == "native"
    assert a["effective"]["torch_capability"] == "DEFAULT"
    assert b["effective"]["torch_capability"] == "AVX2"
    assert a["effective"]["openblas"] == ["Nehalem"] and b["effective"]["openblas"] == ["Haswell"]
    assert a["effective"]["max_threads"] == 2
    assert (runs["native this machine"]["effective"]["torch_capability"]
            == arithmetic.machine_capability())


def test_pinned_fits_give_the_same_bits_on_every_machine(runs):
    pinned = {k: r for k, r in runs.items() if k.startswith("pinned")}
    for name, r in pinned.items():
        assert r["mode"] == "pinned" and r["in_effect"], (name, r)
        assert r["effective"] == {"torch_capability": "AVX2", "numpy_avx512": False,
                                  "openblas": ["Haswell"], "max_threads": 1}, name
        assert "NPY_DISABLE" not in r["stderr"], r["stderr"]     # no numpy warning
    for model in ("lstm", "mlp"):
        bits = {name: r[model] for name, r in pinned.items()}
        assert len(set(bits.values())) == 1, f"pinned {model} fits differ: {bits}"


def test_unpinned_fits_differ_between_the_machines(runs):
    """The check can fail: unpinned, the same seeds give other bits on the machines (else the
    pinned equality above would prove nothing), and the pinned bits are not simply one
    machine's own."""
    a, b, c = runs["native no-avx2"], runs["native avx2"], runs["native this machine"]
    assert a["lstm"] != b["lstm"], "the LSTM fits agree under DEFAULT and AVX2 kernels"
    assert a["mlp"] != b["mlp"], "the MLP fits agree under Nehalem and Haswell OpenBLAS"
    pinned = runs["pinned no-avx2 launcher"]
    assert pinned["lstm"] != a["lstm"]
    if arithmetic.machine_capability() == "AVX512":   # this machine's own kernels differ too
        assert c["lstm"] not in (a["lstm"], b["lstm"], pinned["lstm"])
