"""Replaying a recording through the online predictor, and scoring what the robot did.

* :func:`frames_of` / :func:`replay` -- a track table fed frame by frame through an
  `IntentionPredictor` (and a `ReactionPolicy`).
* :func:`engagement_table` / :func:`engagement_summary` -- the engagements scored against the
  true interactions of the recording.
* :func:`busy_window` -- a window (s) ending at an interaction with the most people.

Units: seconds, metres.
"""
from __future__ import annotations

from typing import Iterable

import numpy as np
import pandas as pd

from ..config import DEFAULT_SOCIAL_RADIUS_M, near_robot
from ..progress import bar
from .frames import FIELDS, FrameResult
from .policy import ReactionPolicy
from .predictor import IntentionPredictor

__all__ = ["frames_of", "replay", "engagement_table", "engagement_summary", "busy_window"]


def frames_of(tracks: pd.DataFrame) -> Iterable[tuple[float, pd.DataFrame]]:
    """Split a track table into frames: ``(t, rows of that time)`` in time order.

    Rows with exactly the same ``t`` form one frame (a Kinect body-tracking frame, a row of a
    simulator's output); trackers with per-person timestamps give one frame per timestamp.
    """
    df = tracks.sort_values("t", kind="stable")
    t = df["t"].to_numpy(float)
    cols = {c: df[c].to_numpy() for c in ("track_id", *FIELDS) if c in df.columns}
    bounds = np.r_[0, np.flatnonzero(np.diff(t)) + 1, len(t)]
    for a, b in zip(bounds[:-1], bounds[1:]):
        yield float(t[a]), {c: v[a:b] for c, v in cols.items()}


def replay(tracks: pd.DataFrame, predictor: IntentionPredictor,
           policy: ReactionPolicy | None = None, *, keep_frames: bool = True,
           progress: bool = False) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Feed a recording frame by frame through ``predictor`` (and ``policy``).

    Returns ``(frames, events)``: ``frames`` has one row per (frame, active track):
    ``t, track_id, sequence_key, probability, distance_m`` (empty when ``keep_frames`` is
    False); ``events`` is the policy's event table (empty without a policy). ``progress``: a
    tqdm bar over the frames when stderr is a terminal (`intent.progress`).
    """
    rows_t, rows_id, rows_key, rows_p, rows_d = [], [], [], [], []
    n_frames = int(tracks["t"].nunique()) if progress else None
    for t, persons in bar(frames_of(tracks), total=n_frames, desc="replay", unit="frame",
                          enabled=progress):
        predictor.update(t, persons)
        fr = predictor.last_frame
        if policy is not None:
            policy.step(fr)
        if keep_frames and fr.track_ids:
            n = len(fr.track_ids)
            rows_t.append(np.full(n, t))
            rows_id.extend(fr.track_ids)
            rows_key.append(fr.sequence_keys)
            rows_p.append(fr.probabilities)
            rows_d.append(fr.distances_m)
    last_t = predictor.last_frame_t
    ends = predictor.close()
    if policy is not None and last_t is not None:
        policy.step(FrameResult.empty(last_t, ended=ends))
    frames = pd.DataFrame({
        "t": np.concatenate(rows_t) if rows_t else np.zeros(0),
        "track_id": rows_id,
        "sequence_key": np.concatenate(rows_key) if rows_key else np.zeros(0, np.int64),
        "probability": np.concatenate(rows_p) if rows_p else np.zeros(0),
        "distance_m": np.concatenate(rows_d) if rows_d else np.zeros(0),
    })
    events = policy.events_frame() if policy is not None else ReactionPolicy.empty_events()
    return frames, events


def engagement_table(events: pd.DataFrame, sequences: pd.DataFrame,
                     tol_s: float = 0.5, *, earlier: pd.DataFrame | None = None,
                     arrival: pd.Series | None = None) -> pd.DataFrame:
    """Per sequence of ``sequences`` (a `LabelledData.sequences`): was it engaged, when, and
    was that before the interaction.

    Each ``engage`` event of ``events`` (from `replay`) is matched to the sequence of the same
    track whose span ``[t_start - tol_s, t_end + tol_s]`` holds it. Columns: ``sequence_id,
    track_id, label, t_start, t_interaction, n_engagements, t_first_engage`` (s, NaN if never),
    ``engaged`` (bool), ``in_advance`` (engaged at or before the interaction), ``advance_s``
    (``t_interaction - t_first_engage``, s). ``.attrs["unmatched_engagements"]`` counts engage
    events no sequence holds (online segmentation starting a sequence the offline one cut);
    ``.attrs["unmatched_after_interaction"]`` those of a person whose interaction had already
    happened (an offline sequence ends at its interaction; online the person is still seen,
    e.g. standing at the coffee machine, and can be engaged then); ``earlier``: more
    sequences (e.g. all of the recording's) searched for that interaction only.
    """
    seqs = sequences
    eng = events[events["kind"] == "engage"] if len(events) else events
    first = np.full(len(seqs), np.nan)
    d_first = np.full(len(seqs), np.nan)
    count = np.zeros(len(seqs), dtype=int)
    by_track: dict = {}
    for i, (tid, a, b) in enumerate(zip(seqs["track_id"].astype(str), seqs["t_start"],
                                         seqs["t_end"])):
        by_track.setdefault(tid, []).append((a - tol_s, b + tol_s, i))
    unmatched = after = 0
    hist = seqs if earlier is None else earlier
    done: dict = {}                      # track -> interaction times (s)
    if "t_interaction" in hist:
        for tid, ti in zip(hist["track_id"].astype(str), hist["t_interaction"].to_numpy(float)):
            if np.isfinite(ti):
                done.setdefault(tid, []).append(ti)
    dist = (eng["distance_m"].to_numpy(float) if len(eng) and "distance_m" in eng
            else np.full(len(eng), np.nan))
    for tid, t, d in zip(eng["track_id"].astype(str) if len(eng) else [],
                         eng["t"].to_numpy(float) if len(eng) else [], dist):
        hit = [i for a, b, i in by_track.get(tid, []) if a <= t <= b]
        if not hit:
            unmatched += 1
            # a labelled sequence ends at its interaction: a person still at the robot
            # after it (using the machine) is engaged outside every sequence
            if any(ti <= t for ti in done.get(tid, [])):
                after += 1
            continue
        i = hit[0]
        count[i] += 1
        if not np.isfinite(first[i]) or t < first[i]:
            first[i], d_first[i] = t, d
    t_int = (seqs["t_interaction"].to_numpy(float) if "t_interaction" in seqs
             else np.full(len(seqs), np.nan))
    out = pd.DataFrame({
        "sequence_id": seqs["sequence_id"].to_numpy(), "track_id": seqs["track_id"].to_numpy(),
        "label": seqs["label"].to_numpy(int), "t_start": seqs["t_start"].to_numpy(float),
        "t_interaction": t_int, "n_engagements": count, "t_first_engage": first,
        "engaged": count > 0,
        "in_advance": (count > 0) & np.isfinite(t_int) & (first <= t_int + 1e-9),
        "advance_s": t_int - first,
    })
    if arrival is not None:
        t_arr = arrival.reindex(out["sequence_id"].to_numpy()).to_numpy(float)
        out["t_arrival"] = t_arr
        out["before_arrival"] = out["engaged"].to_numpy() & (first < t_arr)
        out["d_first_engage"] = d_first
    out.attrs["unmatched_engagements"] = unmatched
    out.attrs["unmatched_after_interaction"] = after
    return out


def engagement_summary(events: pd.DataFrame, sequences: pd.DataFrame, *,
                       earlier: pd.DataFrame | None = None,
                       arrival: pd.Series | None = None) -> dict:
    """The robot's engagements scored against the true interactions of a recording.

    From :func:`engagement_table`: ``n_engagements`` (engage events), ``engaged_sequences``,
    ``engaged_interacting`` (engaged sequences ending in an interaction), ``precision`` (their
    share of the engaged sequences), ``interactions``, ``anticipated`` (interactions engaged at
    or before their start), ``recall`` (anticipated / interactions), ``late`` (engaged only
    after the interaction started), ``mean_advance_s`` (over the anticipated), and
    ``unmatched_engagements``. Precision/recall are NaN when undefined. With ``arrival``
    (:func:`engagement_table`), in arrival terms: ``before_arrival`` (interactions first
    engaged before the person came within 1 m), ``share_before_arrival`` (of all
    interactions), ``median_distance_m`` and ``distance_range_m`` (at the first engagement of
    the anticipated interactions, metres; NaN / None without any).
    """
    tab = engagement_table(events, sequences, earlier=earlier, arrival=arrival)
    eng = tab[tab["engaged"]]
    pos = tab[tab["label"] == 1]
    n_eng_pos = int((eng["label"] == 1).sum())
    ant = pos[pos["in_advance"]]
    extra = {}
    if arrival is not None:
        d = ant["d_first_engage"].to_numpy(float)
        d = d[np.isfinite(d)]
        extra = {"before_arrival": int(pos["before_arrival"].sum()),
                 "share_before_arrival": (float(pos["before_arrival"].mean()) if len(pos)
                                          else float("nan")),
                 "median_distance_m": float(np.median(d)) if len(d) else float("nan"),
                 "distance_range_m": [float(d.min()), float(d.max())] if len(d) else None}
    return {
        "n_engagements": int(tab["n_engagements"].sum() + tab.attrs["unmatched_engagements"]),
        "engaged_sequences": int(len(eng)), "engaged_interacting": n_eng_pos,
        "precision": n_eng_pos / len(eng) if len(eng) else float("nan"),
        "interactions": int(len(pos)), "anticipated": int(len(ant)),
        "recall": len(ant) / len(pos) if len(pos) else float("nan"),
        "late": int((pos["engaged"] & ~pos["in_advance"]).sum()),
        "mean_advance_s": float(ant["advance_s"].mean()) if len(ant) else float("nan"),
        "unmatched_engagements": int(tab.attrs["unmatched_engagements"]),
        "engaged_after_interaction": int(tab.attrs["unmatched_after_interaction"]),
        **extra,
    }


def busy_window(tracks: pd.DataFrame, data, *, length_s: float = 20.0,
                social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M) -> tuple[float, float]:
    """A ``length_s`` window (s) that ends at an interaction and holds the most other people.

    ``data`` is the `LabelledData` of ``tracks`` (its ``t_interaction`` marks the
    interactions). Returns ``(t_start, t_end)`` in seconds.
    """
    pos = data.sequences[np.isfinite(data.sequences["t_interaction"])]
    if not len(pos):
        raise ValueError("the data hold no interaction to show")
    inside = tracks[near_robot(tracks["x"], tracks["y"], social_radius_m)]
    best, best_n = None, -1
    t_all = inside["t"].to_numpy()
    ids = inside["track_id"].to_numpy()
    for ti in pos["t_interaction"].to_numpy():
        a, b = ti - length_s + 1.0, ti + 1.0
        m = (t_all >= a) & (t_all <= b)
        n = len(np.unique(ids[m]))
        if n > best_n:
            best, best_n = (float(a), float(b)), n
    return best
