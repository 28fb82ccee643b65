"""Project paths, built from the project root so that code runs the same from JupyterLab,
papermill, pytest and the command line, whatever the working directory."""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = ROOT / "notebooks"
REPORTS_DIR = ROOT / "reports"
CACHE_DIR = ROOT / ".cache"
BENCH_DIR = ROOT / "benchmarks" / "results"


def _shared_data_dir() -> Path:
    """``../shared/data`` next to the checkout (also for clones elsewhere: $INTENT_SHARED_DATA,
    then /work/shared/data). Tests that need it skip, saying why, where it is absent."""
    for cand in (os.environ.get("INTENT_SHARED_DATA"), ROOT.parent / "shared" / "data",
                 "/work/shared/data"):
        if cand and Path(cand).is_dir():
            return Path(cand)
    return ROOT.parent / "shared" / "data"


SHARED_DATA_DIR = _shared_data_dir()

__all__ = ["ROOT", "NOTEBOOKS_DIR", "REPORTS_DIR", "CACHE_DIR", "BENCH_DIR", "SHARED_DATA_DIR"]
