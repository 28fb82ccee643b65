"""The self-supervised days (report 05) on the sample-level controls: what the SSL protocol
gives a score that learns nothing or knows only distance."""
from __future__ import annotations

from .. import evaluate as ev
from .before_arrival import VIEW_METRIC


def ssl_controls(data, *, n_days: int, n_runs: int, seed: int, bins=ev.PAPER_BINS) -> dict:
    """The SSL-over-days protocol (:func:`intent.evaluate.ssl_days`, distance ``bins`` in
    metres) on the sample-level controls (:data:`intent.evaluate.controls.SAMPLE_CONTROLS`):
    ``{name: {median_by_day, median_by_day_anticipation, table}}`` (the second as the robot
    meets people: :data:`VIEW_METRIC`)."""
    out = {}
    for name in ev.controls.SAMPLE_CONTROLS:
        m, fs = ev.CONTROLS[name]
        tab = ev.ssl_days(data, m, fs, n_days=n_days, n_runs=n_runs, seed=seed, bins=bins)
        out[name] = {"median_by_day": ev.ssl_summary(tab)["median"].tolist(),
                     "median_by_day_anticipation": ev.ssl_summary(
                         tab, VIEW_METRIC)["median"].tolist(), "table": tab}
    return out


__all__ = ["ssl_controls"]
