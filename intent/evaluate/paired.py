"""Two predictors on the same people: the paired person-bootstrap difference of their matched
AUROC (:mod:`intent.evaluate.amoc`), on one place or pooled over several.

Both predictors are scored on the same matched windows (the same people, the same window per
person), so a replicate resamples the persons of every place once (with replacement, each
place by itself) and reads both AUROCs on that resample: the difference's interval is that of
the pairing, narrower than two separate intervals when the predictors agree on who is hard.
Pooled over places, a replicate's difference is the mean over the places of their
differences (every place weighs the same, whatever its size). A replicate in which a place's
resample holds one class only is dropped and counted.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .amoc import TieRanks, window_maxima
from .bootstrap import sorted_quantile
from .roc import roc_auc


def _aligned(name: str, a: dict, b: dict) -> None:
    if len(a["unit"]) != len(b["unit"]) or not np.array_equal(a["unit"], b["unit"]) \
            or not np.array_equal(a["label"], b["label"]):
        raise ValueError(f"paired difference at {name}: the two predictors were not scored on "
                         f"the same people ({len(a['unit'])} and {len(b['unit'])} persons): "
                         "score both on the same matched windows")


def paired_difference(places: dict[str, tuple[dict, dict]], *, n_boot: int = 1000,
                      seed: int = 0, level: float = 0.90) -> dict:
    """The matched AUROC of predictor A minus that of B, per place and pooled (the mean over
    places), with the ``level`` percentile interval of the pooled difference over ``n_boot``
    paired person-bootstrap replicates. ``places``: place -> (A's, B's :func:`window_maxima`
    on the same windows). Keys: ``difference`` (pooled, point), ``interval``, ``level``,
    ``per_place`` (place -> {``a``, ``b``, ``difference``}), ``n_boot``, ``replicates`` (those
    with both classes in every place), ``dropped``."""
    if not places:
        raise ValueError("paired difference: no place given")
    per, ranks = {}, {}
    for name, (a, b) in places.items():
        _aligned(name, a, b)
        y = a["label"]
        if not (0 < y.sum() < len(y)):
            raise ValueError(f"paired difference at {name}: its {len(y)} persons hold one "
                             "class only; leave the place out")
        aa, bb = float(roc_auc(y, a["max"])), float(roc_auc(y, b["max"]))
        per[name] = {"a": aa, "b": bb, "difference": aa - bb}
        codes, units = pd.factorize(a["unit"])
        ranks[name] = (codes, len(units), TieRanks(y, a["max"]), TieRanks(y, b["max"]))
    point = float(np.mean([v["difference"] for v in per.values()]))
    rng = np.random.default_rng(seed)
    reps = []
    for _ in range(int(n_boot)):
        diffs = []
        for codes, n_units, ra, rb in ranks.values():
            w = np.bincount(rng.integers(0, n_units, n_units), minlength=n_units)[codes]
            x, z = ra.auc(w.astype(float)), rb.auc(w.astype(float))
            if x is None or z is None:
                break
            diffs.append(x - z)
        else:
            reps.append(float(np.mean(diffs)))
    interval = None
    if reps:
        lo, hi = sorted_quantile(np.sort(np.asarray(reps)), [(1 - level) / 2, (1 + level) / 2])
        interval = [float(lo), float(hi)]
    return {"difference": point, "interval": interval, "level": float(level),
            "per_place": per, "n_boot": int(n_boot), "replicates": len(reps),
            "dropped": int(n_boot) - len(reps)}


__all__ = ["paired_difference"]
