"""Project configuration: the paths, built from the project root so that code runs the same
from JupyterLab, papermill, pytest and the command line, whatever the working directory; and
the simulator's scenarios (the one list every module uses)."""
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

#: Segmentation defaults (paper, sec. 3.1): the sample rate of the sequences (Hz), the longest
#: gap a track may have inside one sequence (seconds), and the social radius (metres) within
#: which a tracked person is in a sequence.
DEFAULT_RATE_HZ = 10.0
DEFAULT_MAX_GAP_S = 1.0
DEFAULT_SOCIAL_RADIUS_M = 4.0

#: The simulator's scenarios (paper, sec. 4): a DATA argument naming one of these is simulated,
#: anything else is the path of a recording.
SCENARIOS: tuple[str, ...] = ("coffee", "waiter", "info")


def is_scenario(data) -> bool:
    """True when ``data`` names a simulator scenario rather than a recording path."""
    return str(data) in SCENARIOS


__all__ = ["SCENARIOS", "is_scenario", "ROOT", "NOTEBOOKS_DIR", "REPORTS_DIR", "CACHE_DIR", "BENCH_DIR", "SHARED_DATA_DIR"]
