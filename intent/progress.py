"""Progress bars (tqdm) for long work, shown only to a person watching a terminal.

A bar is drawn when stderr is a terminal and none of these holds: ``TQDM_DISABLE`` set (the
report runner sets it for its notebook kernels), ``CI`` set (CI logs), running under papermill /
a Jupyter kernel (stderr is then not a terminal), ``INTENT_HEADLESS`` set. Otherwise
:func:`bar` returns a disabled bar that prints nothing, so callers never branch.
"""
from __future__ import annotations

import contextlib
import logging
import os
import sys
from typing import Any, Iterable

__all__ = ["progress_enabled", "bar", "quiet_log"]


@contextlib.contextmanager
def quiet_log(level: int = logging.ERROR):
    """Run a block with the ``intent`` logger below ``level`` silenced (errors still shown):
    for work whose messages the caller has already shown or states itself (a recording
    reloaded, the two-person ROS4HRI bags' tf said in report 07); what is dropped or sorted
    is still counted in the load reports."""
    log = logging.getLogger("intent")
    old = log.level
    log.setLevel(level)
    try:
        yield
    finally:
        log.setLevel(old)


def progress_enabled(stream: Any = None) -> bool:
    """Whether a progress bar would be shown on ``stream`` (default stderr)."""
    stream = sys.stderr if stream is None else stream
    if any(os.environ.get(k) for k in ("TQDM_DISABLE", "CI", "INTENT_HEADLESS")):
        return False
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def bar(iterable: Iterable | None = None, *, total: int | None = None, desc: str = "",
        unit: str = "it", enabled: bool = True, **kw):
    """A `tqdm.tqdm` bar on stderr, disabled unless ``enabled`` and :func:`progress_enabled`."""
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, unit=unit, leave=False, file=sys.stderr,
                disable=not (enabled and progress_enabled()), dynamic_ncols=True, **kw)
