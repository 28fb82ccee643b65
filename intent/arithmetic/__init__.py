"""Pinned arithmetic: the same floating-point bits on the x86-64 machines with AVX2 of one CPU
vendor (measured: AMD EPYCs of two generations; an Intel Xeon gives other LSTM bits, see
"Across CPU vendors" below).

Which kernels the numerical libraries run is chosen at run time by the instruction set of the
machine: torch's ATen picks its vectorised CPU kernels (DEFAULT, AVX2, AVX512), oneDNN (torch's
LSTM) and MKL (torch's matrix products) pick theirs, OpenBLAS (numpy's and scipy's matrix
products, hence scikit-learn's MLP) picks a core type, numpy dispatches its own loops (``exp``
and ``log`` have AVX-512 versions), and every threaded library splits its sums by the number of
threads. Each choice changes the rounding, so the same seed gives other LSTM numbers on another
machine. :func:`pinned_settings` (:data:`PINNED_ENV` and numpy's variable) fixes every one of these
choices through the environment variables the libraries read when they load:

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
``NPY_DISABLE_CPU_FEATURES``  ``X86_V4``  numpy's AVX-512 loops (the AVX2 ones are kept):
                          ...             the AVX-512 targets this CPU has (X86_V4,
                                          AVX512_ICL, AVX512_SPR), none on a CPU without
                                          AVX-512 (numpy warns about naming one it lacks)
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

Across CPU vendors: under this same pin, a cold full run on an AMD EPYC (AVX2) gives other
LSTM numbers than one on an Intel Xeon (AVX-512):
1,950 of 30,266 headline leaves, every one downstream of an LSTM fit (pooled AUROC LSTM f5
0.93566 on Intel, 0.93586 on AMD); the simulator, the MLP, the SVM and every other model give the
same bits. oneDNN's verbose log names the LSTM's kernels (reference RNN with its AVX2 sgemm for
training, ``brgemm:avx2`` for inference); which of them, or MKL, rounds otherwise across
vendors is not known. torch's own LSTM (oneDNN off) depends only on MKL's pinned branch, but
trains at a quarter to a fifth of the rate (``benchmarks/bench_lstm_kernels.py``), so oneDNN
is kept. So the fingerprint (the caches' key, and what :func:`check_workers` compares) names
the vendor: the machines of one vendor share their caches, another vendor's are kept apart.

What the pin cannot fix: a machine without AVX2 (the pinned kernels are then unavailable; its
status says so), other versions of the libraries (``environment/requirements.txt`` pins them)
and other architectures (aarch64 has other kernels altogether).
"""
from __future__ import annotations

import functools
import os
import platform
import sys
import warnings
from pathlib import Path

#: the environment variable that turns the pin off (value ``native``)
ENV_MODE = "INTENT_ARITHMETIC"

#: the pinned settings that are the same on every machine (see the module docstring); numpy's
#: is machine-dependent (:func:`pinned_settings`)
PINNED_ENV: dict[str, str] = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
    "DNNL_MAX_CPU_ISA": "AVX2",
    "MKL_CBWR": "COMPATIBLE",
    "OPENBLAS_CORETYPE": "Haswell",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}
#: numpy's variable: the dispatch targets it must not use
ENV_NUMPY = "NPY_DISABLE_CPU_FEATURES"
#: numpy 2.x's AVX-512 dispatch targets and the Linux CPU flags each needs: only those the CPU
#: has may be named (numpy warns at every import about a feature the machine lacks)
NUMPY_AVX512_TARGETS = (
    ("X86_V4", frozenset({"avx512f", "avx512cd", "avx512vl", "avx512bw", "avx512dq"})),
    ("AVX512_ICL", frozenset({"avx512f", "avx512vbmi", "avx512_vbmi2", "avx512_vnni",
                              "avx512_bitalg", "avx512_vpopcntdq", "avx512ifma"})),
    ("AVX512_SPR", frozenset({"avx512f", "avx512_fp16"})),
)
#: every variable the pin sets (or, for numpy on a machine without AVX-512, removes)
PINNED_VARIABLES = (*PINNED_ENV, ENV_NUMPY)

#: libraries that read the variables when they load: pinning after them is too late
_LOAD_TIME_MODULES = ("numpy", "torch", "scipy", "sklearn")

#: what :func:`pin` found in this process: the variables it changed (their values before) and
#: the libraries that had loaded already (their kernels stay the old settings')
_PIN_STATE: dict = {"changed": {}, "late": []}


def mode(environ=None) -> str:
    """``"pinned"`` (the default) or ``"native"`` (``$INTENT_ARITHMETIC=native``)."""
    value = (environ if environ is not None else os.environ).get(ENV_MODE, "").strip().lower()
    if value in ("", "pinned", "pin"):
        return "pinned"
    if value == "native":
        return "native"
    raise ValueError(f"${ENV_MODE}={value!r}: use 'pinned' (the default, the same bits on the "
                     f"x86-64 machines with AVX2 of one CPU vendor) or 'native' (each "
                     f"library's own choice)")


def numpy_disabled_features(flags=None) -> str:
    """The value of ``NPY_DISABLE_CPU_FEATURES`` for a CPU with these flags (default: this
    machine's): its AVX-512 targets that the CPU has, so that numpy runs its AVX2 loops; ""
    on a CPU without AVX-512 (numpy then has no AVX-512 loop to leave out)."""
    flags = _cpu_flags() if flags is None else set(flags)
    return " ".join(name for name, need in NUMPY_AVX512_TARGETS if need <= flags)


def pinned_settings(flags=None) -> dict[str, str | None]:
    """Every pinned variable and its value on this machine (None: the variable is removed)."""
    return {**PINNED_ENV, ENV_NUMPY: numpy_disabled_features(flags) or None}


def _apply(env, settings: dict) -> None:
    for k, v in settings.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v


def pinned_environment(base=None) -> dict[str, str]:
    """A copy of ``base`` (default ``os.environ``) with :func:`pinned_settings` applied over
    it, or unchanged in native mode: the environment to give a child process."""
    env = dict(os.environ if base is None else base)
    if mode(env) == "pinned":
        _apply(env, pinned_settings())
    return env


def pin() -> list[str]:
    """Apply :func:`pinned_settings` to ``os.environ`` (nothing in native mode). Returns the
    libraries that had already loaded with other settings, which the pin cannot reach: a
    warning names them and the fix, and :func:`status` reports them as a problem."""
    if mode() != "pinned":
        return []
    settings = pinned_settings()
    changed = {k: os.environ.get(k) for k, v in settings.items() if os.environ.get(k) != v}
    _apply(os.environ, settings)
    late = [m for m in _LOAD_TIME_MODULES if m in sys.modules] if changed else []
    _PIN_STATE["changed"].update(changed)
    _PIN_STATE["late"] = sorted(set(_PIN_STATE["late"]) | set(late))
    if late:
        warnings.warn(
            f"intent pins the arithmetic ({', '.join(sorted(changed))}) but "
            f"{', '.join(late)} loaded before intent: their kernels stay the machine's own, so "
            f"the numbers may differ from the committed reports'. Import intent first, or run "
            f"through `python -m intent.arithmetic -- <command>`", RuntimeWarning, stacklevel=3)
    return late


# --------------------------------------------------------------------------------------------
# what the machine has and what is in effect
# --------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _cpu_flags() -> frozenset[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        if line.startswith("flags"):
            return frozenset(line.split(":", 1)[1].split())
    return frozenset()


def _cpuinfo_field(name: str) -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.split(":", 1)[0].strip() == name:
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


@functools.lru_cache(maxsize=1)
def _cpu_model() -> str:
    return _cpuinfo_field("model name") or platform.processor() or platform.machine() or "unknown"


@functools.lru_cache(maxsize=1)
def _cpu_vendor() -> str:
    """The CPU's vendor as the CPU names itself (``GenuineIntel``, ``AuthenticAMD``), or
    ``unknown`` (no ``/proc/cpuinfo``)."""
    return _cpuinfo_field("vendor_id") or "unknown"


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


def cpu_flags() -> frozenset[str]:
    """The instruction-set flags the CPU reports in ``/proc/cpuinfo`` (empty elsewhere)."""
    return _cpu_flags()


def cpu_generation(sysfs: Path | str = "/sys/devices/system/cpu/cpu0/cache") -> dict:
    """What tells two CPUs of one model name apart (a virtual machine's "AMD EPYC" covers
    several generations): ``family`` and ``model`` numbers of ``/proc/cpuinfo`` and the first
    core's data and unified cache sizes in KiB (``L1d``, ``L2``, ``L3``: oneDNN chooses its
    blocking from them); None or empty where the system does not say."""
    def number(field):
        v = _cpuinfo_field(field)
        return int(v) if v is not None and v.isdigit() else None
    caches = {}
    for d in sorted(Path(sysfs).glob("index*")):
        try:
            level, kind, size = ((d / f).read_text().strip() for f in ("level", "type", "size"))
        except OSError:
            continue
        if kind in ("Data", "Unified") and size[:-1].isdigit():
            kib = int(size[:-1]) * {"K": 1, "M": 1024}.get(size[-1], 0)
            caches["L1d" if level == "1" else f"L{level}"] = kib
    return {"family": number("cpu family"), "model": number("model"), "caches_kib": caches}


def machine() -> dict:
    """The CPU: model name, vendor, architecture, core count and :func:`machine_capability`."""
    return {"cpu": _cpu_model(), "vendor": _cpu_vendor(), "arch": platform.machine(),
            "cores": os.cpu_count(),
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
            from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
            # an AVX-512 dispatch target numpy will use (X86_V4, AVX512_ICL, AVX512_SPR...)
            out["numpy_avx512"] = any(__cpu_features__.get(t) for t in __cpu_dispatch__
                                      if t == "X86_V4" or t.startswith("AVX512"))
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
    """The arithmetic of this process: ``mode``, the ``settings`` (every pinned variable as set
    now), the ``machine`` (:func:`machine`), what the loaded libraries report (``effective``),
    the ``problems`` (a variable that is not pinned, a library that loaded before the pin or
    reports other kernels), ``in_effect`` (pinned without problems), ``reproducible`` (in
    effect on a machine with AVX2: the numbers equal those of any such machine of its CPU
    vendor), in native mode
    the pinned values the process ``inherited`` anyway, and the cache ``fingerprint``."""
    env = os.environ
    settings = {k: env.get(k) for k in PINNED_VARIABLES}
    eff = _effective()
    m = mode()
    problems, inherited = [], []
    if m == "pinned":
        want = pinned_settings()
        problems += [f"{k}={settings[k]!r} (pinned: {want[k]!r})" for k in PINNED_VARIABLES
                     if settings[k] != want[k]]
        if _PIN_STATE["late"]:
            problems.append(f"{', '.join(_PIN_STATE['late'])} loaded before the pin, with "
                            + ", ".join(f"{k}={v!r}" for k, v in
                                        sorted(_PIN_STATE["changed"].items())))
        if eff.get("torch_capability") not in (None, "AVX2"):
            problems.append(f"torch runs {eff['torch_capability']} kernels")
        if any(a not in ("Haswell", "None") for a in eff.get("openblas", [])):
            problems.append(f"OpenBLAS runs {eff['openblas']} kernels")
        if eff.get("numpy_avx512"):
            problems.append("numpy runs its AVX-512 loops")
        if eff.get("max_threads", 1) > 1:
            problems.append(f"a library computes on {eff['max_threads']} threads")
    else:
        inherited = [f"{k}={v}" for k, v in PINNED_ENV.items() if settings[k] == v]
    mach = machine()
    has_avx2 = mach["capability"] in ("AVX2", "AVX512")
    st = {"mode": m, "settings": settings, "machine": mach, "effective": eff,
          "in_effect": m == "pinned" and not problems, "problems": problems,
          "reproducible": m == "pinned" and not problems and has_avx2, "inherited": inherited}
    st["fingerprint"] = _fingerprint(st)
    return st


#: numpy's setting in its machine-independent form (every AVX-512 target of numpy off), for the
#: fingerprint of a pinned process
_CANONICAL_NUMPY = "X86_V4 AVX512_ICL AVX512_SPR"


def _fingerprint(st: dict) -> str:
    if st["reproducible"]:
        # the same on every AVX2 machine of one CPU vendor: caches are shared by them, and
        # kept apart between vendors, whose LSTM bits differ (the module docstring)
        canonical = {**PINNED_ENV, ENV_NUMPY: _CANONICAL_NUMPY}
        return (f"pinned:{st['machine'].get('vendor', 'unknown')}:"
                + ",".join(f"{k}={v}" for k, v in sorted(canonical.items())))
    mach = st["machine"]
    env = ",".join(f"{k}={v}" for k, v in sorted(st["settings"].items()) if v is not None)
    return f"{st['mode']}:{mach['cpu']}:{mach['capability']}:{env}"


def fingerprint() -> str:
    """What the cached results of this process depend on, for the cache keys: when the pin is
    in effect on an AVX2 machine, its CPU vendor and the pinned settings (the same on every such
    machine of that vendor, so their caches are shared); otherwise (native mode, a late pin, no AVX2) this machine's CPU, capability and
    settings, so that its results are cached apart."""
    return status()["fingerprint"]


def describe(st: dict | None = None) -> str:
    """One line for a report's header: what is pinned and the machine's own capability."""
    st = status() if st is None else st
    mach = st["machine"]
    where = f"machine: {mach['cpu']}, its own capability {mach['capability']}"
    if st["mode"] != "pinned":
        inh = st.get("inherited")
        return (f"arithmetic NATIVE (${ENV_MODE}=native): each library chose the kernels of "
                f"this machine, so the numbers are this machine's only"
                + (f" (settings inherited from the environment: {', '.join(inh)})" if inh else "")
                + f"; {where}")
    kernels = (f"torch {st['settings']['ATEN_CPU_CAPABILITY']}, oneDNN "
               f"{st['settings']['ONEDNN_MAX_CPU_ISA']}, MKL_CBWR={st['settings']['MKL_CBWR']}, "
               f"OpenBLAS {st['settings']['OPENBLAS_CORETYPE']}, numpy "
               + (f"without {st['settings'][ENV_NUMPY]}" if st['settings'].get(ENV_NUMPY)
                  else "with no AVX-512 loop to leave out") + ", 1 thread per process")
    if st["reproducible"]:
        verdict = ("the same bits on the x86-64 machines with AVX2 of one CPU vendor (the "
                   "LSTM's differ between Intel and AMD)")
    elif st["problems"]:
        verdict = "NOT in effect: " + "; ".join(st["problems"])
    else:
        verdict = "this machine has no AVX2: the numbers are this machine's only"
    return f"arithmetic pinned ({kernels}): {verdict}; {where}"


def check_workers(client) -> dict:
    """The :func:`status` of every worker of a ``distributed.Client``; raises RuntimeError
    naming the workers whose arithmetic differs from this process's (another mode, a pin not in
    effect, other kernels: another :func:`fingerprint`), with the command that starts a pinned
    worker; a pinned worker on a CPU of another vendor is refused too, with the fix for that.
    Their fits would give other numbers and be cached under this process's keys."""
    statuses = client.run(status)
    here = status()
    vendor = here["machine"].get("vendor")
    bad = {w: s for w, s in statuses.items()
           if s["fingerprint"] != here["fingerprint"] or s["in_effect"] != here["in_effect"]}
    if bad:
        lines = "; ".join(f"{w}: mode {s['mode']}, machine {s['machine'].get('vendor')} "
                          f"capability {s['machine']['capability']}"
                          + (f", {', '.join(s['problems'])}" if s["problems"] else "")
                          for w, s in sorted(bad.items()))
        other_vendor = sorted(w for w, s in bad.items() if s["machine"].get("vendor") != vendor)
        raise RuntimeError(
            f"{len(bad)} of {len(statuses)} Dask worker(s) do not compute with the arithmetic "
            f"of this run ({here['mode']}, {'in effect' if here['in_effect'] else 'not in effect'}"
            f", {vendor}; {lines}): their fits would give other numbers. Start each worker with "
            f"`python -m intent.arithmetic -- dask worker <scheduler>` (and set ${ENV_MODE} "
            f"alike on both sides)"
            + (f"; {', '.join(other_vendor)} run on another CPU vendor, whose LSTM bits differ "
               f"even pinned: use workers of this machine's vendor ({vendor})"
               if other_vendor else ""))
    return statuses
