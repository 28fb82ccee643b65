"""A test that hangs fails, with its stack, instead of holding the suite (pytest-timeout)."""
from __future__ import annotations

import pytest

import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_a_hanging_test_fails_with_its_stack(tmp_path):
    (tmp_path / "test_hangs.py").write_text(
        "import time\n\ndef test_sleeps_forever():\n    time.sleep(600)\n")
    t = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          "-o", "timeout=3", str(tmp_path / "test_hangs.py")],
                         capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert out.returncode == 1, out.stdout[-2000:]
    assert "Timeout" in out.stdout and "time.sleep(600)" in out.stdout
    assert time.monotonic() - t < 60


def test_the_suite_has_a_limit_below_ci_s():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert 600 <= int(cfg["timeout"]) < 90 * 60
