"""Project configuration: the paths, built from the project root so that code runs the same
from JupyterLab, papermill, pytest and the command line, whatever the working directory; the
simulator's scenarios (the one list every module uses); the study's protocol sizes, full and
quick; and the identity of the code (package version, git commit)."""
from __future__ import annotations

import os
import subprocess
from importlib.metadata import version
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS_DIR = ROOT / "notebooks"
REPORTS_DIR = ROOT / "reports"
#: fitted models, simulated data and executed notebooks; ``$INTENT_CACHE_DIR`` moves it (the
#: benchmark of a cold run points it at an empty directory)
CACHE_DIR = Path(os.environ.get("INTENT_CACHE_DIR") or ROOT / ".cache")

#: what the report runner tells each notebook's kernel (intent.report sets them, intent.study
#: reads them): where the reports go, the run's id, and that no one watches (headless)
ENV_OUT = "INTENT_REPORT_DIR"
ENV_RUN_ID = "INTENT_RUN_ID"
ENV_HEADLESS = "INTENT_HEADLESS"
#: notebooks the runner does not execute (explored by hand in JupyterLab; the index links them)
INTERACTIVE_NOTEBOOKS = ("12-explore",)
BENCH_DIR = ROOT / "benchmarks" / "results"
#: the run's parameters every report of one run shares (a notebook's own parameters may
#: differ): a report of another run stands in for a notebook left out of a run (``--only``)
#: only when it has the same values (:func:`same_run_params`)
RUN_PARAMS = ("DATA", "SEED", "QUICK")


def same_run_params(theirs: dict, ours: dict) -> bool:
    """Were two reports' parameters (``params`` of their JSON) those of one run: equal in each
    of :data:`RUN_PARAMS`?"""
    return all(theirs.get(k) == ours.get(k) for k in RUN_PARAMS)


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
#: The interaction radius (the paper's 1 m), metres: the distance to the robot within which a
#: person is at the robot. Arrival, near-counting and the labels use
#: ``d <= INTERACTION_RADIUS_M`` (:func:`within`).
INTERACTION_RADIUS_M = 1.0
#: The paper's labelling rule (sec. 3.2): a person who stays within the interaction radius for
#: ``STAY_S`` seconds interacts, and the positive samples are the ``WINDOW_S`` seconds before.
STAY_S = 5.0
WINDOW_S = 10.0
#: The stop speed, metres per second: slower than this a person stands (the presence cues'
#: "still", the recordings' stop durations, the data figures' "standing").
STOP_SPEED_M_S = 0.2


def within(distance_m, radius_m: float = INTERACTION_RADIUS_M):
    """True where ``distance_m`` (metres to the robot) is inside ``radius_m`` (metres, default
    the interaction radius), the boundary included (``distance_m <= radius_m``): the one test of
    "at the robot" that arrival, the labels, the events and the presence cues share. An array
    gives a bool array, a Series a bool Series on its index."""
    return np.less_equal(distance_m, radius_m)


def near_robot(x_m, y_m, radius_m: float = INTERACTION_RADIUS_M):
    """:func:`within` of the distance ``hypot(x_m, y_m)`` (metres, robot frame): True where a
    position is at most ``radius_m`` from the robot. Arrays give a bool array, Series a bool
    Series."""
    return within(np.hypot(x_m, y_m), radius_m)

#: The simulator's scenarios (paper, sec. 4): a DATA argument naming one of these is simulated,
#: anything else is the path of a recording.
SCENARIOS: tuple[str, ...] = ("coffee", "waiter", "info")


def is_scenario(data) -> bool:
    """True when ``data`` names a simulator scenario rather than a recording path."""
    return str(data) in SCENARIOS


#: protocol sizes of a full run: the paper's (5 folds; sec. 4.1.3: 10 SSL days, 20 runs; sec.
#: 4.2.1: 3 waiter days, i.e. ``intent.study.paper.SSL_N_DAYS``, ``SSL_N_RUNS`` and
#: ``max(WAITER_DAY_AUROC)``, a test checks they agree) and this study's bootstrap replicates
FULL_SETTINGS = {"n_folds": 5, "n_boot": 200, "n_boot_seq": 1000, "n_days": 10, "n_runs": 20,
                 "waiter_days": 3, "sensitivity_sequences": 1200}
#: the quick-mode sizes (make reproduce QUICK=1). n_boot: replicates of the ablation's
#: intervals (every model x feature set; none in quick mode, where they cost more than the
#: fits); n_boot_seq: sequence-level intervals and the paired test (cheap)
QUICK_SETTINGS = {"n_folds": 2, "n_boot": 0, "n_boot_seq": 50, "n_days": 6, "n_runs": 1,
                  "waiter_days": 3, "sensitivity_sequences": 100}
#: quick mode only: a lighter training schedule (the LSTM stops after 3 epochs without a
#: validation-loss gain instead of 6, after 10 epochs at most instead of 100 (a quick fit
#: that reaches the bound is counted as such, as in a full run), and its schedule is not
#: stretched on the quick runs' tiny training sets (``min_updates`` 0: a 50-sequence fold
#: has 2 batches an epoch, which the full schedule would stretch tenfold); the MLP after 3
#: instead of 5, after 30 epochs at most instead of 300). Quick mode exercises every code
#: path; its numbers are not the study's
QUICK_MODEL_PARAMS = {"lstm": {"patience": 3, "min_updates": 0, "max_epochs": 10},
                      "mlp": {"n_iter_no_change": 3, "max_iter": 30}}
#: data sizes in quick mode (sequences; a scenario not named here keeps its full size)
QUICK_N_SEQUENCES = {"coffee": 100, "waiter": 120, "info": 72}
#: quick mode: a real place's sequences at most (every k-th in time order; report 08 says so)
QUICK_PLACE_SEQUENCES = 250
#: quick mode: the qualifying real places studied (report 08 says which it leaves to the full
#: run). Together they take every code path: a door (a track ends within 1 m) and a stand
#: (the 1 m / 5 s stay), a pooled place of two recordings and a single one, an automatic
#: tracker's breaks, a place subsampled to QUICK_PLACE_SEQUENCES, a transfer each way
QUICK_PLACES = ("edin_staircase", "students01_stand")


def mode_value(quick: bool, value, full_default, quick_default):
    """The value of a notebook parameter in the run's mode: in quick mode a value still at its
    full default becomes ``quick_default``; any other value (the user's) is kept."""
    return quick_default if quick and value == full_default else value


def protocol_sizes(quick: bool, **sizes):
    """The protocol sizes a notebook runs with: ``sizes`` maps settings of
    :data:`FULL_SETTINGS` (``n_folds=N_FOLDS``, ``n_days=N_DAYS``...) to the values of the
    notebook's parameters cell, which shows the full defaults. In quick mode a value still at
    its full default becomes the quick size (:data:`QUICK_SETTINGS`); any other value is kept.
    Returns the values in the order given (one value alone, not a tuple)."""
    unknown = sorted(set(sizes) - set(FULL_SETTINGS))
    if unknown:
        raise KeyError(f"protocol_sizes: no protocol setting {unknown}; the settings are "
                       f"{sorted(FULL_SETTINGS)}")
    values = tuple(mode_value(quick, v, FULL_SETTINGS[k], QUICK_SETTINGS[k])
                   for k, v in sizes.items())
    return values[0] if len(values) == 1 else values


def package_version() -> str:
    """The installed version of the ``intent`` distribution ("unknown" when not installed)."""
    try:
        return version("intent")
    except Exception:  # pragma: no cover - not installed (running from a source tree)
        return "unknown"


def git_head(short: bool = True) -> str | None:
    """``git rev-parse [--short] HEAD`` of the checkout, None outside git."""
    try:
        return subprocess.run(["git", "rev-parse", *(["--short"] if short else []), "HEAD"],
                              cwd=ROOT, text=True, capture_output=True, timeout=10,
                              check=True).stdout.strip()
    except Exception:
        return None


def git_commit() -> str:
    """Short commit hash of the working tree, with ``+dirty`` when tracked files are modified."""
    head = git_head()
    if head is None:
        return "unknown (not a git checkout)"
    try:
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               text=True, capture_output=True, timeout=10).stdout.strip()
    except Exception:
        dirty = ""
    return head + ("+dirty" if dirty else "")


__all__ = ["SCENARIOS", "is_scenario", "ROOT", "NOTEBOOKS_DIR", "REPORTS_DIR", "CACHE_DIR", "ENV_OUT", "ENV_RUN_ID", "ENV_HEADLESS", "INTERACTIVE_NOTEBOOKS", "BENCH_DIR",
           "RUN_PARAMS", "same_run_params", "SHARED_DATA_DIR",
           "INTERACTION_RADIUS_M", "STAY_S", "WINDOW_S", "STOP_SPEED_M_S", "within", "near_robot",
           "DEFAULT_RATE_HZ", "DEFAULT_MAX_GAP_S", "DEFAULT_SOCIAL_RADIUS_M",
           "FULL_SETTINGS", "QUICK_SETTINGS", "protocol_sizes", "QUICK_MODEL_PARAMS", "QUICK_N_SEQUENCES",
           "QUICK_PLACE_SEQUENCES", "QUICK_PLACES",
           "package_version", "git_head", "git_commit"]
