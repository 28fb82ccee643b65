"""Project paths, built from the project root so that code runs the same from JupyterLab,
papermill, pytest and the command line, whatever the working directory."""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = ROOT / "notebooks"
REPORTS_DIR = ROOT / "reports"
CACHE_DIR = ROOT / ".cache"
BENCH_DIR = ROOT / "benchmarks" / "results"
SHARED_DATA_DIR = ROOT.parent / "shared" / "data"

__all__ = ["ROOT", "NOTEBOOKS_DIR", "REPORTS_DIR", "CACHE_DIR", "BENCH_DIR", "SHARED_DATA_DIR"]
