"""One set of constants: "at the robot" is one test (``config.within``, boundary included), and
the defaults across the package read the constants instead of repeating their values."""
from __future__ import annotations

import re

import numpy as np
import pandas as pd

from intent import config, features, label
from intent.config import INTERACTION_RADIUS_M, near_robot, within

PKG = config.ROOT / "intent"


def test_within_includes_the_boundary_and_keeps_the_shape():
    d = np.array([0.0, 0.5, 1.0, np.nextafter(1.0, 2.0), 4.0, np.nan])
    assert within(d).tolist() == [True, True, True, False, False, False]
    assert within(d, 4.0).tolist() == [True, True, True, True, True, False]
    s = pd.Series([1.0, 1.5], index=[7, 9])
    out = within(s)
    assert isinstance(out, pd.Series) and out.index.tolist() == [7, 9]
    assert out.tolist() == [True, False]


def test_near_robot_is_within_of_the_distance_to_the_origin():
    # hypot(3, 4) is exactly 5: on the boundary, inside; a position the robot's frame puts
    # behind or to the right counts the same
    x = np.array([3.0, -3.0, 0.6, 0.8, 0.0])
    y = np.array([4.0, -4.0, 0.8, 0.61, -1.0])
    assert near_robot(x, y, 5.0).tolist() == [True, True, True, True, True]
    assert near_robot(x, y).tolist() == [False, False, True, False, True]
    rows = pd.DataFrame({"x": x, "y": y}, index=[5, 6, 7, 8, 9])
    out = near_robot(rows["x"], rows["y"])
    assert isinstance(out, pd.Series) and out[out].index.tolist() == [7, 9]


def test_a_stay_exactly_on_the_radius_counts_as_at_the_robot():
    """A person standing at exactly 1 m for the stay is labelled by the distance rule, and the
    presence cue counts that time: both use ``within``."""
    rate = 10.0
    t = np.arange(0, 12.0, 1 / rate)
    x = np.where(t < 4.0, 4.0 - t * 0.75, INTERACTION_RADIUS_M)   # walks in, then stands at 1 m
    seqs = pd.DataFrame({"sequence_id": 0, "track_id": 0, "t": t, "x": x, "y": 0.0})
    lab = label.label_by_distance(seqs)
    assert int(lab.sequences["label"].iloc[0]) == 1
    near = features.time_near_so_far(seqs)
    assert near[-1] > 7.0


def test_no_default_repeats_a_constant_as_a_literal():
    """A function default of 1 m radius, 10 Hz, 5 s stay, 10 s window or 0.2 m/s stop speed is
    the constant's name, not its number (a later change to the constant reaches every use)."""
    literal = re.compile(r"\b(radius_m|rate_hz|dwell_s|window_s|stop_mps|still_mps)"
                         r"(: float)? ?= ?(1\.0|10\.0|5\.0|0\.2)\s*(,|\)|$)")
    found = []
    for path in sorted(PKG.rglob("*.py")):
        if "simulate" in path.parts:      # the simulator's own world parameters
            continue
        for i, line in enumerate(path.read_text().splitlines(), 1):
            if literal.search(line):
                found.append(f"{path.relative_to(PKG)}:{i}: {line.strip()}")
    assert found == []
