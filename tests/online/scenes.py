"""The synthetic multi-person scene and the small LSTM fits shared by the online tests (and
tests/models/test_operating.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

import intent
from intent.models import make_model

ROOT = Path(__file__).resolve().parents[2]
TOL = 1e-5


def wrap(a):
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def scene(n_people=16, seed=0, rate=30.0, span_s=40.0, walk_s=14.0):
    """People on one shared 30 Hz clock (jittered frames), a third of them approaching."""
    rng = np.random.default_rng(seed)
    clock = np.arange(0, span_s + walk_s, 1 / rate) + rng.normal(0, 0.003, int(
        np.ceil((span_s + walk_s) * rate)))[: len(np.arange(0, span_s + walk_s, 1 / rate))]
    clock = np.sort(clock)
    rows = []
    for p in range(n_people):
        t0 = rng.uniform(0, span_s)
        m = (clock >= t0) & (clock < t0 + walk_s)
        t = clock[m]
        ang = rng.uniform(-np.pi, np.pi)
        start = 5.0 * np.array([np.cos(ang), np.sin(ang)])
        end = rng.normal(0, 0.3, 2) if p % 3 == 0 else -start + rng.normal(0, 1.5, 2)
        s = np.clip((t - t0) / (0.7 * walk_s), 0, 1)[:, None]
        pos = start + s * (end - start) + 0.05 * np.sin(3 * (t - t0))[:, None]
        vel = np.gradient(pos, axis=0)
        ty = np.arctan2(vel[:, 1], vel[:, 0]) + rng.normal(0, 0.05, len(t))
        hy = ty + 0.5 * np.sin(t - t0) + rng.normal(0, 0.05, len(t))
        rows.append(pd.DataFrame({"track_id": p, "t": t, "x": pos[:, 0], "y": pos[:, 1],
                                  "torso_yaw": wrap(ty), "head_yaw": wrap(hy)}))
    return pd.concat(rows, ignore_index=True)


def fit_lstm(tracks, fs, seed=0):
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg, drop_early_positive=False)
    X = intent.feature_matrix(lab.samples, fs)
    est = make_model("lstm", seed=seed, max_epochs=2).fit(
        X, lab.samples["interacts"].to_numpy(), lab.samples["sequence_id"].to_numpy())
    return est
