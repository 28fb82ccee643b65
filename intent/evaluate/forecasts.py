"""The anticipation controls: scores a robot gets without learning intention, per sample and
causally (each uses the samples up to its own time only).

``random``
    uniformly random scores, seeded: sees nothing.
``elapsed``
    the time since the person was first seen (s).
``closest_fixed``
    minus the smallest distance to the robot so far (m): closer scores higher, a fixed sign
    (the paper-protocol ``closest_approach`` control learns its sign on the training folds).
``cv_min_distance``
    minus the constant-velocity predicted minimum distance to the robot (m): with position p
    and velocity v, the distance at ``tau* = max(0, -p.v / |v|^2)``; ties (a person standing,
    or moving away: tau* = 0, the distance now) are broken by the time to that minimum, sooner
    higher (at most 10 s of it, scaled by 1e-3 m/s: at most 0.01 m).
``heading``
    the cosine between the velocity and the direction from the person to the robot (1: walking
    straight at it; 0 for a person slower than :data:`intent.features.STANDING_MPS`).
``entry_position``
    a place prior: the distance (m) and bearing (rad) where the track first appears, through a
    logistic regression fitted on the training folds' people (:func:`entry_position_scores`).

The geometry is that of the look-ahead feature set (:func:`intent.features.cue_columns`, on
the causal velocity of :func:`intent.features.add_velocity`: backward differences through a
first-order low-pass filter, ``tau_s`` seconds).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..features import VELOCITY_TAU_S, lookahead_cues

#: the training-free anticipation controls, in the order of the records
FORECASTS = ("random", "elapsed", "closest_fixed", "cv_min_distance", "heading")
#: every anticipation control (the training-free ones and the fitted place prior)
ANTICIPATION_CONTROLS = FORECASTS + ("entry_position",)


def _sorted(samples: pd.DataFrame) -> pd.DataFrame:
    """``samples`` if each sequence's rows are contiguous and in time order (as
    :func:`intent.segment` returns them), else a ValueError."""
    codes = pd.factorize(samples["sequence_id"])[0]
    t = samples["t"].to_numpy(float)
    same = codes[1:] == codes[:-1]
    if len(codes) and (np.any(np.diff(codes) < 0) or np.any(np.diff(t)[same] <= 0)):
        raise ValueError("forecasts: samples must be sorted by (sequence_id, t), each sequence's "
                         "rows together and in time order (as intent.segment returns them)")
    return samples


def forecast_scores(samples: pd.DataFrame, *, seed: int = 0,
                    tau_s: float = VELOCITY_TAU_S) -> dict[str, np.ndarray]:
    """The training-free controls of :data:`FORECASTS` (name -> one score per row of
    ``samples``, sorted by sequence and time; higher: more likely to interact)."""
    cues = lookahead_cues(_sorted(samples), tau_s=tau_s)
    sid = samples["sequence_id"].to_numpy()
    t = samples["t"].to_numpy(float)
    first_t = pd.Series(t).groupby(sid).transform("min").to_numpy()
    closest = pd.Series(cues["d"].to_numpy()).groupby(sid).cummin().to_numpy()
    rng = np.random.default_rng(seed)
    return {"random": rng.random(len(samples)),
            "elapsed": t - first_t,
            "closest_fixed": -closest,
            "cv_min_distance": -cues["cv_min_distance_m"].to_numpy()
                               - 1e-3 * np.minimum(cues["cv_time_to_min_uncapped_s"].to_numpy(),
                                                   10.0),
            "heading": cues["heading_cos"].to_numpy()}


def entry_features(samples: pd.DataFrame) -> pd.DataFrame:
    """Per sequence: ``entry_distance_m`` and the bearing's ``entry_cos``, ``entry_sin`` where
    its track first appears (robot frame, bearing counter-clockwise from x forward)."""
    first = _sorted(samples).groupby("sequence_id", sort=True)[["x", "y"]].first()
    bearing = np.arctan2(first["y"], first["x"])
    return pd.DataFrame({"entry_distance_m": np.hypot(first["x"], first["y"]),
                         "entry_cos": np.cos(bearing), "entry_sin": np.sin(bearing)},
                        index=first.index)


def entry_position_scores(samples: pd.DataFrame, sequences: pd.DataFrame,
                          fold: pd.Series) -> np.ndarray:
    """The ``entry_position`` control, out of fold: for each fold, a logistic regression of
    the people's outcome (``sequences.label``) on :func:`entry_features`, fitted on the other
    folds' people, scores that fold's people; every sample carries its person's score.
    ``fold``: sequence id -> fold (:func:`intent.evaluate.fold_assignment`)."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    feats = entry_features(samples)
    y = sequences.set_index("sequence_id")["label"].reindex(feats.index).to_numpy()
    f = fold.reindex(feats.index).to_numpy()
    if np.isnan(y.astype(float)).any() or pd.isna(f).any():
        raise ValueError("entry_position: every sequence of the samples needs a label and a fold")
    score = np.full(len(feats), np.nan)
    for k in np.unique(f):
        tr = f != k
        if len(np.unique(y[tr])) < 2:
            score[~tr] = float(np.mean(y[tr]))
            continue
        m = make_pipeline(StandardScaler(), LogisticRegression()).fit(feats.to_numpy()[tr], y[tr])
        score[~tr] = m.predict_proba(feats.to_numpy()[~tr])[:, 1]
    return pd.Series(score, index=feats.index).reindex(samples["sequence_id"]).to_numpy()


__all__ = ["FORECASTS", "ANTICIPATION_CONTROLS", "forecast_scores", "entry_features",
           "entry_position_scores"]
