"""intent.study.worlds: report 00's table of the simulator's assumptions, with the real
recordings' statistic computed in the run beside the assumption it bears on."""
from __future__ import annotations

import numpy as np
import pandas as pd

from intent.simulate.assumptions import ASSUMPTIONS
from intent.study import worlds


def _walkers(speed_mps: float) -> pd.DataFrame:
    t = np.arange(0.0, 10.0, 0.4)
    return pd.concat([pd.DataFrame({"track_id": k, "t": t, "x": speed_mps * t, "y": float(k)})
                      for k in range(3)], ignore_index=True)


def test_the_table_shows_the_recordings_statistic_beside_its_assumption():
    tab = worlds.assumptions_table({"here": _walkers(1.0), "there": _walkers(1.5)})
    assert list(tab.index) == [a.name for a in ASSUMPTIONS]
    speed = tab.loc["coffee_walking_speed"]
    assert speed["real recordings"].startswith("1.25 m/s pooled; here 1.00, there 1.50")
    assert speed["range"] == "1.1-1.45" and speed["default"] == 1.35
    assert tab.loc["coffee_mingler_min_d", "set with claims in view"] == "15, 1, 4"
    assert tab.loc["coffee_mingler_min_d", "sets"] == "coffee.mingle_d[min]"
    # without recordings the statistic is said to be absent, not invented
    empty = worlds.assumptions_table({})
    assert empty.loc["coffee_walking_speed", "real recordings"] == "recordings absent"
