"""Pinned arithmetic: the same floating-point bits on any x86-64 machine with AVX2.

Which kernels the numerical libraries run is chosen at run time by the instruction set of the
machine: torch's ATen picks its vectorised CPU kernels (DEFAULT, AVX2, AVX512), oneDNN (torch's
LSTM) and MKL (torch's matrix products) pick theirs, OpenBLAS (numpy's and scipy's matrix
products, hence scikit-learn's MLP) picks a core type, numpy dispatches its own loops (``exp``
and ``log`` have AVX-512 versions), and every threaded library splits its sums by the number of
threads. Each choice changes the rounding, so the same seed gives other LSTM numbers on another
machine. :data:`PINNED_ENV` fixes every one of these choices through the environment variables
the libraries read when they load:

========================  ==============  ==================================================
variable                  pinned to       what it fixes
========================  ==============  ==================================================
``ATEN_CPU_CAPABILITY``   ``avx2``        torch's vectorised kernels (sigmoid, tanh, Adam...)
``ONEDNN_MAX_CPU_ISA``    ``AVX2``        oneDNN's kernels (torch's CPU LSTM runs on oneDNN);
``DNNL_MAX_CPU_ISA``      ``AVX2``        the same for oneDNN releases before 2.x's rename
``MKL_CBWR``              ``COMPATIBLE``  MKL's code branch (conditional numerical
                                          reproducibility). ``AVX2`` would be faster, but
                                          MKL honours it on Intel CPUs only and falls back to
                                          its automatic dispatch elsewhere (AMD): the SSE2
                                          branch gives the same bits on Intel and AMD
``OPENBLAS_CORETYPE``     ``Haswell``     OpenBLAS's kernels (AVX2; SkylakeX, Zen... differ)
``NPY_DISABLE_CPU_FEATURES``  ``X86_V4``  numpy's AVX-512 loops (the AVX2 ones are kept);
                          ``AVX512_ICL``  features a machine lacks are ignored
                          ``AVX512_SPR``
``OMP_NUM_THREADS``,      ``1``           the thread count of OpenMP, MKL and OpenBLAS:
``MKL_NUM_THREADS``,                      every process computes on one thread (the study's
``OPENBLAS_NUM_THREADS``                  parallelism is by processes, one fit each)
========================  ==============  ==================================================

They must be in the environment *before* numpy and torch load, so they are set

* by ``import intent`` (:func:`pin`, the first thing the package does, before it imports
  numpy): the command line (``python -m intent train``), the notebooks (their first cell
  imports intent) and any script that imports intent first;
* for the processes the package starts: the report runner's kernels, joblib's worker processes
  and every child inherit the pinned ``os.environ``;
* by the launcher ``python -m intent.arithmetic -- COMMAND ...`` (``make test`` runs pytest
  through it, and Dask workers are started with it: ``python -m intent.arithmetic -- dask
  worker host:8786``). :func:`check_workers` refuses a Dask cluster whose workers are not
  pinned.

``INTENT_ARITHMETIC=native`` turns the pin off (each library chooses for the machine, the
fastest and not reproducible across machines); the benchmark of the pin's cost uses it.
:func:`status` says what is in effect in this process, read off the libraries themselves where
they tell (torch's capability, OpenBLAS's core type and threads through threadpoolctl, numpy's
enabled features), and what the machine itself has; every report's header shows it.

What the pin cannot fix: a machine without AVX2 (the pinned kernels are then unavailable; its
status says so), other versions of the libraries (``environment/requirements.txt`` pins them)
and other architectures (aarch64 has other kernels altogether).
"""
from __future__ import annotations

import os
import platform
import sys
import warnings
from pathlib import Path

#: the environment variable that turns the pin off (value ``native``)
ENV_MODE = "INTENT_ARITHMETIC"

#: the pinned settings (see the module docstring for what each fixes)
PINNED_ENV: dict[str, str] = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
    "DNNL_MAX_CPU_ISA": "AVX2",
    "MKL_CBWR": "COMPATIBLE",
    "OPENBLAS_CORETYPE": "Haswell",
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}

#: libraries that read the variables when they load: pinning after them is too late
_LOAD_TIME_MODULES = ("numpy", "torch", "scipy", "sklearn")


def mode(environ=None) -> str:
    """``"pinned"`` (the default) or ``"native"`` (``$INTENT_ARITHMETIC=native``)."""
    value = (environ if environ is not None else os.environ).get(ENV_MODE, "").strip().lower()
    if value in ("", "pinned", "pin"):
        return "pinned"
    if value == "native":
        return "native"
    raise ValueError(f"${ENV_MODE}={value!r}: use 'pinned' (the default, the same bits on any "
                     f"x86-64 machine with AVX2) or 'native' (each library's own choice)")


def pinned_environment(base=None) -> dict[str, str]:
    """A copy of ``base`` (default ``os.environ``) with :data:`PINNED_ENV` applied over it, or
    unchanged in native mode: the environment to give a child process."""
    env = dict(os.environ if base is None else base)
    if mode(env) == "pinned":
        env.update(PINNED_ENV)
    return env


def pin() -> list[str]:
    """Apply :data:`PINNED_ENV` to ``os.environ`` (nothing in native mode). Returns the
    libraries that had already loaded with other settings, which the pin cannot reach (a
    warning names them and the fix)."""
    if mode() != "pinned":
        return []
    differing = {k: os.environ.get(k) for k, v in PINNED_ENV.items() if os.environ.get(k) != v}
    os.environ.update(PINNED_ENV)
    late = [m for m in _LOAD_TIME_MODULES if m in sys.modules] if differing else []
    if late:
        warnings.warn(
            f"intent pins the arithmetic ({', '.join(sorted(differing))}) but "
            f"{', '.join(late)} loaded before intent: their kernels stay the machine's own, so "
            f"the numbers may differ from the committed reports'. Import intent first, or run "
            f"through `python -m intent.arithmetic -- <command>`", RuntimeWarning, stacklevel=3)
    return late


# --------------------------------------------------------------------------------------------
# what the machine has and what is in effect
# --------------------------------------------------------------------------------------------

def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine_capability(flags: set[str] | None = None) -> str:
    """The vector capability torch would choose on this machine by itself: ``AVX512`` (AVX-512
    F, BW, VL, DQ and FMA), ``AVX2`` (AVX2 and FMA), ``DEFAULT`` otherwise, or ``unknown``
    (no ``/proc/cpuinfo``: not Linux on x86-64)."""
    flags = _cpu_flags() if flags is None else set(flags)
    if not flags or platform.machine().lower() not in ("x86_64", "amd64"):
        return "unknown"
    if {"avx512f", "avx512bw", "avx512vl", "avx512dq", "fma"} <= flags:
        return "AVX512"
    if {"avx2", "fma"} <= flags:
        return "AVX2"
    return "DEFAULT"


def machine() -> dict:
    """The CPU: model name, architecture, core count and :func:`machine_capability`."""
    return {"cpu": _cpu_model(), "arch": platform.machine(), "cores": os.cpu_count(),
            "capability": machine_capability()}


def _effective() -> dict:
    """What the loaded libraries report of themselves (only those already imported: reading
    them must not load them)."""
    out: dict = {}
    if "torch" in sys.modules:
        torch = sys.modules["torch"]
        out["torch_capability"] = torch.backends.cpu.get_cpu_capability()
    if "numpy" in sys.modules:
        try:
            from numpy._core._multiarray_umath import __cpu_features__ as feats
            out["numpy_avx512"] = bool(feats.get("X86_V4") or feats.get("AVX512_SKX"))
        except ImportError:   # pragma: no cover - another numpy layout
            pass
        try:
            from threadpoolctl import threadpool_info
            libs = threadpool_info()
            out["openblas"] = sorted({f"{d.get('architecture')}" for d in libs
                                      if d.get("internal_api") == "openblas"})
            out["max_threads"] = max((int(d.get("num_threads") or 0) for d in libs), default=0)
        except Exception:   # pragma: no cover - threadpoolctl is pinned in requirements
            pass
    return out


def status() -> dict:
    """The arithmetic of this process: ``mode``, the ``settings`` (the variables of
    :data:`PINNED_ENV` as set now), the ``machine`` (:func:`machine`), what the loaded
    libraries report (``effective``), ``in_effect`` (False when a loaded library reports other
    kernels than the pinned ones) and ``reproducible`` (pinned, in effect and the machine has
    AVX2: the numbers equal those of any such machine)."""
    env = os.environ
    settings = {k: env.get(k) for k in PINNED_ENV}
    eff = _effective()
    m = mode()
    problems = []
    if m == "pinned":
        problems += [f"{k}={settings[k]!r} (pinned: {v!r})" for k, v in PINNED_ENV.items()
                     if settings[k] != v]
        if eff.get("torch_capability") not in (None, "AVX2"):
            problems.append(f"torch runs {eff['torch_capability']} kernels")
        if any(a not in ("Haswell", "None") for a in eff.get("openblas", [])):
            problems.append(f"OpenBLAS runs {eff['openblas']} kernels")
        if eff.get("numpy_avx512"):
            problems.append("numpy runs its AVX-512 loops")
        if eff.get("max_threads", 1) > 1:
            problems.append(f"a library computes on {eff['max_threads']} threads")
    mach = machine()
    has_avx2 = mach["capability"] in ("AVX2", "AVX512")
    return {"mode": m, "settings": settings, "machine": mach, "effective": eff,
            "in_effect": m == "pinned" and not problems, "problems": problems,
            "reproducible": m == "pinned" and not problems and has_avx2}


def fingerprint() -> str:
    """What the cached results of this process depend on, for the cache keys: the pinned
    settings (the same on every machine, so caches are shared by all AVX2 machines), or in
    native mode the machine's CPU and capability."""
    if mode() == "pinned":
        return "pinned:" + ",".join(f"{k}={v}" for k, v in sorted(PINNED_ENV.items()))
    mach = machine()
    return f"native:{mach['cpu']}:{mach['capability']}"


def describe(st: dict | None = None) -> str:
    """One line for a report's header: what is pinned and the machine's own capability."""
    st = status() if st is None else st
    mach = st["machine"]
    where = f"machine: {mach['cpu']}, its own capability {mach['capability']}"
    if st["mode"] != "pinned":
        return (f"arithmetic NATIVE (${ENV_MODE}=native): each library chose the kernels of "
                f"this machine, so the numbers are this machine's only; {where}")
    kernels = (f"torch {st['settings']['ATEN_CPU_CAPABILITY']}, oneDNN "
               f"{st['settings']['ONEDNN_MAX_CPU_ISA']}, MKL_CBWR={st['settings']['MKL_CBWR']}, "
               f"OpenBLAS {st['settings']['OPENBLAS_CORETYPE']}, numpy without "
               f"{st['settings']['NPY_DISABLE_CPU_FEATURES']}, 1 thread per process")
    if st["reproducible"]:
        verdict = "the same bits on any x86-64 machine with AVX2"
    elif st["problems"]:
        verdict = "NOT in effect: " + "; ".join(st["problems"])
    else:
        verdict = "this machine has no AVX2: the numbers are this machine's only"
    return f"arithmetic pinned ({kernels}): {verdict}; {where}"


def check_workers(client) -> dict:
    """The :func:`status` of every worker of a ``distributed.Client``; raises RuntimeError
    naming the workers whose arithmetic differs from this process's mode or is not in effect,
    with the command that starts a pinned worker."""
    statuses = client.run(status)
    want = mode()
    bad = {w: s for w, s in statuses.items()
           if s["mode"] != want or (want == "pinned" and not s["in_effect"])}
    if bad:
        lines = "; ".join(f"{w}: mode {s['mode']}" + (f", {', '.join(s['problems'])}"
                                                       if s["problems"] else "")
                          for w, s in sorted(bad.items()))
        raise RuntimeError(
            f"{len(bad)} of {len(statuses)} Dask worker(s) do not run the {want} arithmetic of "
            f"this run ({lines}): their fits would give other numbers. Start each worker with "
            f"`python -m intent.arithmetic -- dask worker <scheduler>` (or set ${ENV_MODE} "
            f"alike on both sides)")
    return statuses
