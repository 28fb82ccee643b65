"""Shared test helpers: hand-built tracks with known answers."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent.paths import SHARED_DATA_DIR


def walker(*, track_id=1, speed=1.2, x0=5.0, x_stop=0.5, stand_s=6.0, rate_hz=30.0, t0=0.0,
           y=0.0, yaw=np.pi):
    """A person walking straight at the robot along y = const, then standing at x_stop."""
    t1 = np.arange(0.0, (x0 - x_stop) / speed, 1.0 / rate_hz)
    x1 = x0 - speed * t1
    t2 = np.arange(t1[-1] + 1.0 / rate_hz, t1[-1] + stand_s, 1.0 / rate_hz)
    t = np.r_[t1, t2] + t0
    x = np.r_[x1, np.full(len(t2), x_stop)]
    return pd.DataFrame({"track_id": track_id, "t": t, "x": x, "y": y,
                         "torso_yaw": yaw, "head_yaw": yaw})


def passer(*, track_id=2, speed=1.3, lateral=3.0, rate_hz=30.0, t0=0.0, span=6.0):
    """A person crossing in front of the robot at x = lateral, walking along +y."""
    t = np.arange(0.0, 2 * span / speed, 1.0 / rate_hz)
    return pd.DataFrame({"track_id": track_id, "t": t + t0, "x": lateral, "y": -span + speed * t,
                         "torso_yaw": np.pi / 2, "head_yaw": np.pi / 2})


@pytest.fixture
def ucy_dir():
    d = SHARED_DATA_DIR / "ucy_zara"
    if not d.exists():
        pytest.skip(f"real-data test needs the UCY Zara data in {d} (../shared is absent)")
    return d
