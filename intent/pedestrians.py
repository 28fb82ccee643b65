"""Simulated people beside real ones: walking speed, path straightness and stops.

The simulator's people should walk like people. Real pedestrian tracks (position only) come
from two public data sets under :data:`intent.config.SHARED_DATA_DIR`: UCY "zara" (zara01,
zara02) and ETH BIWI "hotel", both annotated at 2.5 Hz (``obsmat.txt``, see each
``PROVENANCE.md``). To compare like with like every track - simulated (30 Hz) or real - is
resampled onto the same 0.4 s grid before the statistics are taken.

* walking speed (m/s): displacement over one 0.4 s step, for steps faster than
  ``walk_min_mps`` (standing still and shuffling excluded);
* path straightness (0-1): net displacement / path length of each track at least
  ``min_path_m`` long (1 = a straight line);
* stop durations (s): runs of steps slower than ``stop_mps`` lasting at least 0.8 s.

Units: metres, seconds, m/s.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .config import SHARED_DATA_DIR, STOP_SPEED_M_S
from .load import read_ucy

STEP_S = 0.4                  # the real data's annotation period (2.5 Hz), s
#: real data sets: name -> (obsmat path relative to SHARED_DATA_DIR, fps of the frame numbers)
REAL_SETS = {"UCY zara01": ("ucy_zara/zara01/obsmat.txt", 25.0),
             "UCY zara02": ("ucy_zara/zara02/obsmat.txt", 25.0),
             "ETH hotel": ("eth_hotel/obsmat.txt", 25.0)}
#: the simulator parameter that sets each quantity (CoffeeWorld unless said)
SIM_PARAMETERS = {
    "walking speed": "CoffeeWorld.speed_mean / speed_sd / speed_clip (preferred speed), "
                     "style_speed_var (per-leg variation); minglers stroll at 0.75 x",
    "path straightness": "CoffeeWorld.style_path_m (waypoint scatter), turn_y, corridor_x; "
                         "the engine's tau_v / a_max (how sharply a turn curves)",
    "stop duration": "CoffeeWorld.coffee_s, chat_s, mingle_s / mingle_moves, wait_s, tap_s, "
                     "counter_s, table_s, change_s (dwell of each stop leg)"}


def _resample(tracks: pd.DataFrame) -> pd.DataFrame:
    """Every track onto a 0.4 s grid (linear interpolation), columns track_id, t, x, y."""
    out = []
    for tid, g in tracks.groupby("track_id", sort=False):
        t = g["t"].to_numpy(float)
        if len(t) < 2 or t[-1] - t[0] < STEP_S:
            continue
        grid = np.arange(t[0], t[-1] + 1e-9, STEP_S)
        out.append(pd.DataFrame({"track_id": tid, "t": grid,
                                 "x": np.interp(grid, t, g["x"].to_numpy(float)),
                                 "y": np.interp(grid, t, g["y"].to_numpy(float))}))
    if not out:
        return pd.DataFrame(columns=["track_id", "t", "x", "y"])
    return pd.concat(out, ignore_index=True)


def walking_stats(tracks: pd.DataFrame, *, walk_min_mps: float = 0.5,
                  stop_mps: float = STOP_SPEED_M_S, min_path_m: float = 2.0) -> dict:
    """Walking speeds, path straightness and stop durations of a track table.

    ``tracks`` needs ``track_id, t, x, y`` (s, m). Returns a dict of numpy arrays:
    ``speed_mps`` (one per walking 0.4 s step), ``straightness`` (one per track of at least
    ``min_path_m`` path length), ``stop_s`` (one per stop) and the counts ``tracks`` and
    ``tracks_too_short`` (shorter than one step, not used).
    """
    missing = {"track_id", "t", "x", "y"} - set(tracks.columns)
    if missing:
        raise ValueError(f"walking_stats: the track table lacks columns {sorted(missing)}")
    r = _resample(tracks[["track_id", "t", "x", "y"]])
    n_tracks = int(tracks["track_id"].nunique())
    tid = r["track_id"].to_numpy()
    same = np.r_[False, tid[1:] == tid[:-1]]
    step = np.hypot(np.diff(r["x"].to_numpy(), prepend=np.nan),
                    np.diff(r["y"].to_numpy(), prepend=np.nan))
    step = np.where(same, step, np.nan)
    v = step / STEP_S
    speed = v[np.isfinite(v) & (v > walk_min_mps)]
    g = pd.DataFrame({"tid": tid, "x": r["x"], "y": r["y"], "step": step}).groupby("tid")
    length = g["step"].sum()
    net = np.hypot(g["x"].last() - g["x"].first(), g["y"].last() - g["y"].first())
    ok = length >= min_path_m
    straight = (net[ok] / length[ok]).clip(0, 1).to_numpy()
    # stops: runs of slow steps within a track
    slow = np.isfinite(v) & (v < stop_mps)
    run_start = slow & ~np.r_[False, slow[:-1] & same[1:]]
    rid = np.cumsum(run_start)
    steps_per_run = np.bincount(rid[slow], minlength=rid.max() + 1)[1:]
    stop_s = steps_per_run[steps_per_run >= 2] * STEP_S
    return {"speed_mps": speed, "straightness": straight, "stop_s": stop_s.astype(float),
            "tracks": n_tracks, "tracks_too_short": n_tracks - int(r["track_id"].nunique())}


def load_real(root: Path | None = None) -> dict:
    """The real pedestrian track tables found under ``root`` (default
    :data:`intent.config.SHARED_DATA_DIR`): name -> track table; sets that are absent are left
    out (an empty dict when none is there)."""
    root = Path(root) if root is not None else SHARED_DATA_DIR
    out = {}
    for name, (rel, fps) in REAL_SETS.items():
        p = root / rel
        if p.exists():
            out[name] = read_ucy(p, fps=fps)
    return out


def compare(sim_tracks: pd.DataFrame, real: dict, **kw) -> pd.DataFrame:
    """One row per source (the simulation, then each real set): median and 10-90 % range of
    walking speed, path straightness and stop duration, with the number of each."""
    sources = {"simulated": sim_tracks, **real}
    rows = []
    for name, tr in sources.items():
        st = walking_stats(tr, **kw)
        row = {"source": name, "tracks": st["tracks"]}
        for key, label in (("speed_mps", "walking speed (m/s)"),
                           ("straightness", "path straightness"),
                           ("stop_s", "stop duration (s)")):
            a = st[key]
            if len(a):
                p10, p50, p90 = np.percentile(a, [10, 50, 90])
                row[label] = f"{p50:.2f} [{p10:.2f}, {p90:.2f}]"
            else:
                row[label] = "n/a"
            row[f"n {key.split('_')[0]}"] = int(len(a))
        rows.append(row)
    return pd.DataFrame(rows).set_index("source")
