"""Hand-built labelled data with known answers for the tests of intent.evaluate."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from intent.evaluate import PAPER_BINS
from intent.label import LabelledData

RATE = 10.0


def labelled_data(n_seq=60, seed=0, kind="approach", min_len=10, max_len=40) -> LabelledData:
    """Hand-built labelled data at 10 Hz.

    kind:
      "approach"  positives walk towards the robot looking at it, negatives walk across
                  looking ahead (learnable from position, yaw and motion);
      "noise"     every feature is noise, labels random;
      "separable" positives at x in [0.5, 1], negatives at x in [2, 3] (f3 separates);
      "distance"  the sample's distance bin depends on the class, but within a bin the
                  distance is uniform for both classes: only distance separates, and only
                  across bins.
    """
    rng = np.random.default_rng(seed)
    rows, seqs = [], []
    t0 = 0.0
    for i in range(n_seq):
        lab = int(i % 3 == 0)
        n = int(rng.integers(min_len, max_len))
        t = t0 + np.arange(n) / RATE
        if kind == "approach":
            if lab:
                d = np.linspace(rng.uniform(2.5, 4.0), 0.6, n)
                ang = rng.uniform(-0.5, 0.5)
                x, y = d * np.cos(ang), d * np.sin(ang)
                torso = np.arctan2(-y, -x)
                head = torso + rng.normal(0, 0.1, n)
            else:
                x = np.full(n, rng.uniform(0.8, 3.5))
                y = np.linspace(-2.0, 2.0, n) * rng.choice([-1, 1])
                torso = np.full(n, math.pi / 2 * np.sign(y[-1] - y[0]))
                head = torso + rng.normal(0, 0.3, n)
            x = x + rng.normal(0, 0.05, n)
        elif kind == "noise":
            lab = int(rng.integers(0, 2))
            x, y = rng.uniform(0.3, 4, n), rng.uniform(-2, 2, n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        elif kind == "separable":
            x = rng.uniform(0.5, 1.0, n) if lab else rng.uniform(2.0, 3.0, n)
            y = np.zeros(n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        elif kind == "distance":
            edges = np.r_[[lo for lo, _ in PAPER_BINS], 4.0]
            w = np.array([6, 5, 4, 3, 2, 1.5, 1.0])
            prob = w / w.sum() if lab else w[::-1] / w.sum()
            b = rng.choice(7, size=n, p=prob)
            x = rng.uniform(edges[b], edges[b + 1])
            y = np.zeros(n)
            torso, head = rng.uniform(-math.pi, math.pi, (2, n))
        else:
            raise ValueError(kind)
        rows.append(pd.DataFrame({"sequence_id": i, "track_id": 100 + i, "t": t, "x": x,
                                  "y": y, "torso_yaw": np.angle(np.exp(1j * torso)),
                                  "head_yaw": np.angle(np.exp(1j * head)),
                                  "interacts": lab}))
        seqs.append(dict(sequence_id=i, track_id=100 + i, t_start=t[0], t_end=t[-1],
                         t_interaction=t[-1] if lab else np.nan, label=lab, n_samples=n))
        t0 = t[-1] + 0.5
    samples = pd.concat(rows, ignore_index=True)
    return LabelledData(samples, pd.DataFrame(seqs), {}, RATE, f"test data ({kind})")


class CountingScore:
    """A slow classifier that appends a line to the file ``log`` at every fit (which process
    built a cache entry, and how often), for the build-lock test of ``test_runner.py``."""

    def __init__(self, log: str = "", seconds: float = 1.0):
        self.log, self.seconds = log, seconds

    def get_params(self, deep=True):
        return {"log": self.log, "seconds": self.seconds}

    def set_params(self, **p):
        for k, v in p.items():
            setattr(self, k, v)
        return self

    def fit(self, X, y, groups=None, sample_weight=None):
        import os
        import time
        with open(self.log, "a") as f:
            f.write(f"{os.getpid()}\n")
        time.sleep(self.seconds)
        self.mean_ = float(np.mean(y))
        return self

    def predict_proba(self, X, groups=None):
        p = np.full(len(X), self.mean_)
        return np.column_stack([1 - p, p])
