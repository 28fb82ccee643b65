"""The oneDNN benchmark's children: each runs under the pinned settings but the one forced."""
import importlib.util
from pathlib import Path

from intent import arithmetic

SPEC = importlib.util.spec_from_file_location(
    "bench_lstm_kernels", Path(__file__).resolve().parents[1] / "benchmarks" /
    "bench_lstm_kernels.py")
bench = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(bench)


def test_a_child_keeps_the_pinned_settings_but_the_forced_one(monkeypatch):
    monkeypatch.setenv("MKL_ENABLE_INSTRUCTIONS", "AVX2")      # inherited: not kept
    monkeypatch.setenv("ONEDNN_MAX_CPU_ISA", "SSE41")          # inherited: pinned over
    env = bench.child_env(True)
    assert env["ONEDNN_MAX_CPU_ISA"] == "AVX2" and env["MKL_CBWR"] == "COMPATIBLE"
    assert "MKL_ENABLE_INSTRUCTIONS" not in env and env[bench.ENV_ONEDNN] == "1"
    # native: a forced variable is left as it is by the child's `import intent`
    assert env[arithmetic.ENV_MODE] == "native"
    forced = bench.child_env(False, {"ONEDNN_MAX_CPU_ISA": "AVX512_CORE"})
    assert forced["ONEDNN_MAX_CPU_ISA"] == "AVX512_CORE" and forced[bench.ENV_ONEDNN] == "0"
    assert forced["ATEN_CPU_CAPABILITY"] == "avx2"
    automatic = bench.child_env(False, bench.FORCED["MKL automatic"])
    assert "MKL_CBWR" not in automatic and automatic["OPENBLAS_CORETYPE"] == "Haswell"


def test_every_forced_choice_is_one_variable_the_pin_sets_or_mkls_instructions():
    for name, forced in bench.FORCED.items():
        assert len(forced) <= 1, name
        assert set(forced) <= set(arithmetic.PINNED_VARIABLES) | {"MKL_ENABLE_INSTRUCTIONS"}
