"""intent.arithmetic's parts: the mode, the pinned environment, the late-pin warning, what the
status reads off the libraries, the Dask workers' check and the cache keys."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from intent import arithmetic
from intent.cache import code_key
from intent.models import make_model


def test_mode_reads_the_variable_and_refuses_a_typo():
    assert arithmetic.mode({}) == "pinned"
    assert arithmetic.mode({"INTENT_ARITHMETIC": "native"}) == "native"
    with pytest.raises(ValueError, match="INTENT_ARITHMETIC='nativ'.*'pinned'.*'native'"):
        arithmetic.mode({"INTENT_ARITHMETIC": "nativ"})


def test_pinned_environment_overrides_the_inherited_kernels_and_native_keeps_them():
    base = {"ATEN_CPU_CAPABILITY": "default", "OMP_NUM_THREADS": "8", "HOME": "/h"}
    env = arithmetic.pinned_environment(base)
    assert env["ATEN_CPU_CAPABILITY"] == "avx2" and env["OMP_NUM_THREADS"] == "1"
    assert env["MKL_CBWR"] == "COMPATIBLE" and env["HOME"] == "/h"
    native = arithmetic.pinned_environment({**base, "INTENT_ARITHMETIC": "native"})
    assert native["ATEN_CPU_CAPABILITY"] == "default" and "MKL_CBWR" not in native


def test_pin_after_numpy_loaded_warns_names_the_fix_and_is_a_problem(monkeypatch):
    monkeypatch.setattr(arithmetic, "_PIN_STATE", {"changed": {}, "late": []})
    assert arithmetic.status()["in_effect"]
    monkeypatch.setenv("OPENBLAS_CORETYPE", "SkylakeX")      # numpy is loaded in this process
    with pytest.warns(RuntimeWarning, match=r"numpy.*loaded before intent.*intent\.arithmetic"):
        late = arithmetic.pin()
    assert "numpy" in late
    st = arithmetic.status()   # the variables are pinned now, but numpy loaded before
    assert not st["in_effect"] and not st["reproducible"]
    assert any("loaded before the pin, with OPENBLAS_CORETYPE='SkylakeX'" in p
               for p in st["problems"])
    assert st["fingerprint"] != arithmetic._fingerprint({**st, "reproducible": True})


def test_numpy_is_told_only_the_avx512_targets_the_cpu_has():
    skylake = {"avx2", "fma", "avx512f", "avx512cd", "avx512vl", "avx512bw", "avx512dq"}
    icelake = skylake | {"avx512vbmi", "avx512_vbmi2", "avx512_vnni", "avx512_bitalg",
                         "avx512_vpopcntdq", "avx512ifma"}
    assert arithmetic.numpy_disabled_features({"avx2", "fma"}) == ""
    assert arithmetic.numpy_disabled_features(skylake) == "X86_V4"
    assert arithmetic.numpy_disabled_features(icelake) == "X86_V4 AVX512_ICL"
    assert arithmetic.numpy_disabled_features(icelake | {"avx512_fp16"}) == \
        "X86_V4 AVX512_ICL AVX512_SPR"
    # without AVX-512 the variable is removed, not set to a list numpy would warn about
    env = arithmetic.pinned_environment({"NPY_DISABLE_CPU_FEATURES": "X86_V4"})
    if arithmetic.numpy_disabled_features() == "":
        assert "NPY_DISABLE_CPU_FEATURES" not in env


def test_status_sees_a_setting_that_is_not_pinned(monkeypatch):
    st = arithmetic.status()
    assert st["mode"] == "pinned" and st["settings"] == arithmetic.pinned_settings()
    monkeypatch.setenv("MKL_CBWR", "AUTO")
    st = arithmetic.status()
    assert not st["in_effect"] and not st["reproducible"]
    assert any("MKL_CBWR='AUTO'" in p for p in st["problems"])
    assert "NOT in effect" in arithmetic.describe(st)


@pytest.mark.slow
def test_status_reads_the_kernels_off_the_loaded_libraries():
    """In a fresh process pinned from the start, torch, OpenBLAS and numpy report the pinned
    kernels; the same process started with native mode reports the machine's own."""
    code = ("import intent, torch, json; from intent import arithmetic; "
            "torch.zeros(3).sigmoid(); print(json.dumps(arithmetic.status()))")
    import json
    pinned = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                       text=True, check=True).stdout)
    assert pinned["in_effect"], pinned["problems"]
    assert pinned["effective"]["torch_capability"] == "AVX2"
    assert pinned["effective"]["openblas"] == ["Haswell"]
    env = {k: v for k, v in __import__("os").environ.items()
           if k not in arithmetic.PINNED_VARIABLES}
    env["INTENT_ARITHMETIC"] = "native"
    native = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                       text=True, check=True, env=env).stdout)
    assert native["mode"] == "native" and native["inherited"] == []
    assert native["effective"]["torch_capability"] == arithmetic.machine_capability()
    assert native["fingerprint"].startswith("native:") and native["fingerprint"] != \
        pinned["fingerprint"]
    # native over an inherited pinned value: computed pinned, and it says so
    env["ATEN_CPU_CAPABILITY"] = "avx2"
    mixed = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                      text=True, check=True, env=env).stdout)
    assert mixed["inherited"] == ["ATEN_CPU_CAPABILITY=avx2"]
    assert "inherited from the environment: ATEN_CPU_CAPABILITY=avx2" in \
        arithmetic.describe(mixed)


@pytest.mark.parametrize("flags, want", [
    ({"sse2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512dq"}, "AVX512"),
    ({"sse2", "avx", "avx2", "fma", "avx512f"}, "AVX2"),       # AVX-512 F alone: not enough
    ({"sse2", "avx", "avx2", "fma"}, "AVX2"),
    ({"sse2", "sse4_2", "avx"}, "DEFAULT"),
])
def test_machine_capability_follows_torchs_rule(flags, want):
    if arithmetic.machine_capability() == "unknown":
        pytest.skip("not Linux on x86-64: no CPU flags to read")
    assert arithmetic.machine_capability(flags) == want


class _FakeClient:
    def __init__(self, statuses):
        self.statuses = statuses

    def run(self, fn):
        return self.statuses


def test_check_workers_refuses_workers_with_other_arithmetic_and_names_them():
    good = arithmetic.status()
    native = {**good, "mode": "native", "in_effect": False, "problems": [],
              "fingerprint": "native:cpu:AVX512:"}
    late = {**good, "in_effect": False, "problems": ["numpy loaded before the pin"],
            "fingerprint": "pinned-late"}
    assert set(arithmetic.check_workers(_FakeClient({"tcp://a:1": good}))) == {"tcp://a:1"}
    with pytest.raises(RuntimeError, match=r"1 of 2 Dask worker.*tcp://b:2: mode native.*"
                                           r"python -m intent.arithmetic -- dask worker"):
        arithmetic.check_workers(_FakeClient({"tcp://a:1": good, "tcp://b:2": native}))
    with pytest.raises(RuntimeError, match=r"tcp://c:3: mode pinned.*numpy loaded before"):
        arithmetic.check_workers(_FakeClient({"tcp://c:3": late}))


def _pinned_on(cpu: str, vendor: str) -> dict:
    st = arithmetic.status()
    assert st["reproducible"], st["problems"]
    return {**st, "machine": {**st["machine"], "cpu": cpu, "vendor": vendor}}


def test_the_pinned_fingerprint_keeps_cpu_vendors_apart_and_one_vendors_models_together():
    """Pinned, an Intel Xeon and an AMD EPYC gave other LSTM bits (the module docstring): the
    caches' key follows the vendor, the boundary measured; two models of one vendor share it."""
    xeon_20 = _pinned_on("Intel(R) Xeon(R) Processor @ 2.00GHz", "GenuineIntel")
    xeon_28 = _pinned_on("Intel(R) Xeon(R) Processor @ 2.80GHz", "GenuineIntel")
    epyc = _pinned_on("AMD EPYC", "AuthenticAMD")
    assert arithmetic._fingerprint(xeon_20) == arithmetic._fingerprint(xeon_28)
    assert arithmetic._fingerprint(xeon_20) != arithmetic._fingerprint(epyc)
    assert arithmetic._fingerprint(epyc).startswith("pinned:AuthenticAMD:")
    # the vendor as /proc/cpuinfo states it, read here without the package's parser
    info = Path("/proc/cpuinfo")
    text = info.read_text() if info.is_file() else ""
    found = re.search(r"^vendor_id\s*:\s*(\S+)", text, re.M)
    assert arithmetic.machine()["vendor"] == (found.group(1) if found else "unknown")


def test_check_workers_refuses_a_pinned_worker_of_another_cpu_vendor():
    here = arithmetic.status()
    vendor = here["machine"]["vendor"]
    other = "AuthenticAMD" if vendor != "AuthenticAMD" else "GenuineIntel"
    same = _pinned_on("another model", vendor)
    same["fingerprint"] = arithmetic._fingerprint(same)
    foreign = _pinned_on("another vendor's model", other)
    foreign["fingerprint"] = arithmetic._fingerprint(foreign)
    assert set(arithmetic.check_workers(_FakeClient({"tcp://a:1": same}))) == {"tcp://a:1"}
    with pytest.raises(RuntimeError, match=rf"tcp://d:4: mode pinned, machine {other}.*"
                                           rf"tcp://d:4 run on another CPU vendor.*{vendor}"):
        arithmetic.check_workers(_FakeClient({"tcp://a:1": same, "tcp://d:4": foreign}))


def test_native_fits_do_not_share_the_pinned_cache(monkeypatch):
    pinned = code_key(make_model)
    monkeypatch.setenv("INTENT_ARITHMETIC", "native")
    assert code_key(make_model) != pinned
    assert arithmetic.fingerprint().startswith("native:")


@pytest.mark.slow
def test_launcher_runs_a_command_under_the_pinned_environment():
    out = subprocess.run([sys.executable, "-m", "intent.arithmetic", "--", sys.executable, "-c",
                          "import os; print(os.environ['ATEN_CPU_CAPABILITY'], "
                          "os.environ['OPENBLAS_NUM_THREADS'])"],
                         capture_output=True, text=True, check=True,
                         env={"PATH": "/usr/bin:/bin", "ATEN_CPU_CAPABILITY": "default"})
    assert out.stdout.split() == ["avx2", "1"]
    bad = subprocess.run([sys.executable, "-m", "intent.arithmetic", "--", "no-such-command-x"],
                         capture_output=True, text=True)
    assert bad.returncode == 127 and "command not found: no-such-command-x" in bad.stderr
    denied = subprocess.run([sys.executable, "-m", "intent.arithmetic", "--", "/etc"],
                            capture_output=True, text=True)
    assert denied.returncode == 126 and "cannot run /etc" in denied.stderr


def test_every_report_header_names_the_kernels_and_the_machine():
    from intent.report.execute import _arithmetic_html

    line = _arithmetic_html({"arithmetic": arithmetic.status()})
    assert "arithmetic pinned (torch avx2, oneDNN AVX2, MKL_CBWR=COMPATIBLE" in line
    assert f"its own capability {arithmetic.machine_capability()}" in line
    assert _arithmetic_html({}) == ""   # a report of an older run: no line, not a guess


def test_cpu_generation_reads_the_data_and_unified_caches(tmp_path):
    for i, (level, kind, size) in enumerate([("1", "Data", "48K"), ("1", "Instruction", "32K"),
                                             ("2", "Unified", "1024K"), ("3", "Unified", "32M")]):
        d = tmp_path / f"index{i}"
        d.mkdir()
        for name, value in (("level", level), ("type", kind), ("size", size)):
            (d / name).write_text(value + "\n")
    gen = arithmetic.cpu_generation(tmp_path)
    assert gen["caches_kib"] == {"L1d": 48, "L2": 1024, "L3": 32768}
    assert set(gen) == {"family", "model", "caches_kib"}
    assert arithmetic.cpu_generation(tmp_path / "absent")["caches_kib"] == {}
