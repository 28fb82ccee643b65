"""The door rule's events: a person whose track ends within the radius went through it."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..config import near_robot


def track_end_events(tracks: pd.DataFrame, radius_m: float, *,
                     fragment_gap_s: float | None = None,
                     fragment_radius_m: float | None = None) -> pd.DataFrame:
    """Events ``track_id, t`` (s) at the last sample of every track that ends within
    ``radius_m`` (m) of the origin: the person went through the door there.

    With ``fragment_gap_s`` and ``fragment_radius_m`` (an automatic tracker), an end followed
    by the first sample of another track within that many seconds after it and metres from it
    is a break of the tracker, not an exit: it is no event. ``.attrs``: ``ends_within`` (track
    ends within the radius) and ``fragments_dropped`` (None when not checked)."""
    g = tracks.groupby("track_id", sort=True)[["t", "x", "y"]]
    last = g.last().reset_index()
    near = last[near_robot(last["x"], last["y"], radius_m)].reset_index(drop=True)
    broken = np.zeros(len(near), bool)
    if fragment_gap_s is not None and fragment_radius_m is not None and len(near):
        first = g.first().reset_index()
        ft, fx, fy = (first[c].to_numpy(float) for c in ("t", "x", "y"))
        for i, e in enumerate(near.itertuples(index=False)):
            dt = ft - e.t
            broken[i] = bool(np.any((dt > 0) & (dt <= fragment_gap_s)
                                    & (np.hypot(fx - e.x, fy - e.y) <= fragment_radius_m)
                                    & (first["track_id"].to_numpy() != e.track_id)))
    events = near.loc[~broken, ["track_id", "t"]].reset_index(drop=True)
    checked = fragment_gap_s is not None and fragment_radius_m is not None
    events.attrs.update(ends_within=int(len(near)),
                        fragments_dropped=int(broken.sum()) if checked else None)
    return events


__all__ = ["track_end_events"]
