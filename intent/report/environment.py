"""The environment a report run gives its notebooks' kernels and fit workers, and its plan.

Set for the run only (restored afterwards): the pinned arithmetic first, so every kernel and
worker computes alike; where the notebooks write; the machine's cores as slots shared by the
kernels and their workers (:mod:`intent.cores`); how many notebooks and fit workers run at
once; and :data:`SINGLE_THREADED_IMPORTS`.
"""
from __future__ import annotations

import os
from pathlib import Path

#: the environment that keeps imports single-threaded: pandas loads pyarrow, whose allocator
#: (jemalloc, prefixed ``je_arrow_``) starts a background purging thread unless its options
#: say no; a run sets it for its notebooks' fork server, kernels and workers (a fork copies a
#: thread's locks, not the thread)
SINGLE_THREADED_IMPORTS = {"JE_ARROW_MALLOC_CONF": "background_thread:false"}

__all__ = ["SINGLE_THREADED_IMPORTS", "single_threaded_imports", "run_environment"]


def single_threaded_imports(environ=None) -> dict:
    """:data:`SINGLE_THREADED_IMPORTS` after the values already in ``environ`` (default
    ``os.environ``): jemalloc reads its options left to right and the last setting of an
    option wins, so the user's other options stay and the background thread stays off."""
    environ = os.environ if environ is None else environ
    out = {}
    for name, value in SINGLE_THREADED_IMPORTS.items():
        own = (environ.get(name) or "").strip().strip(",")
        out[name] = f"{own},{value}" if own and own != value else value
    return out


def run_environment(out_dir: Path, run_id: str, quick: bool, sequential: bool,
                    max_parallel: int | None) -> tuple[dict, dict]:
    """``(the environment a report run's kernels inherit, the run's plan)``: the pinned
    arithmetic, where the notebooks write (``out_dir``), the cores as slots shared by the
    kernels and their workers, how many notebooks and fit workers run at once."""
    from .. import arithmetic, cores
    from ..config import CACHE_DIR, ENV_HEADLESS, ENV_OUT, ENV_RUN_ID
    from ..cores import ENV_N_JOBS, default_n_jobs

    # set for the run only (restored afterwards), the pinned arithmetic first: every kernel
    # and worker computes alike
    kernel_env = {**{k: v for k, v in arithmetic.pinned_environment().items()
                     if k in arithmetic.PINNED_VARIABLES},
                  **single_threaded_imports(),
                  ENV_OUT: str(out_dir.resolve()), ENV_RUN_ID: run_id, ENV_HEADLESS: "1",
                  "TQDM_DISABLE": "1",  # no progress bars in executed notebooks
                  # inline figures (MPLBACKEND=Agg would silently drop them)
                  "MPLBACKEND": "module://matplotlib_inline.backend_inline",
                  "PYTHONWARNINGS": os.environ.get("PYTHONWARNINGS",
                                                   "ignore::DeprecationWarning")}
    # the machine's cores as slots shared by the kernels and their workers (intent.cores)
    n_slots = default_n_jobs()
    kernel_env[cores.ENV_SLOTS] = str(cores.create_slots(CACHE_DIR / "slots" / run_id, n_slots))
    if quick and not sequential and not os.environ.get(ENV_N_JOBS):
        # quick mode: a fit takes a second or two and a pool of fit workers about as long to
        # start (each imports torch and scikit-learn): every notebook fits in its own kernel,
        # and the notebooks side by side keep the cores busy (the same numbers: every fit is
        # seeded and single-threaded wherever it runs)
        kernel_env[ENV_N_JOBS] = "1"
    plan = {"mode": "sequential" if sequential else "scheduled", "slots": n_slots,
            "max_parallel": 1 if sequential else int(max_parallel or n_slots),
            "fit_jobs_per_notebook": int(kernel_env.get(ENV_N_JOBS) or n_slots)}
    return kernel_env, plan
