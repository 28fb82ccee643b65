"""Segmentation: raw tracks -> sequences on a uniform time grid.

A *sequence* (paper, sec. 2.3) is one person inside the robot's social space: it starts when a
track is first seen within ``social_radius_m`` of the robot and ends when the person leaves it
or the track is lost for longer than ``max_gap_s`` (the labellers of :mod:`intent.label` end
it at the interaction). Each sequence is resampled to ``rate_hz`` causally, by zero-order
hold: the sample at grid time ``tg`` (s) is the last row at or before ``tg`` (x, y; each yaw
column the last finite yaw at or before ``tg``, NaN before the first), so no sample uses an
observation the robot could not yet have had at ``tg``.
"""
from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from .config import (DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M,
                     near_robot)
from .schema import REQUIRED_COLUMNS, YAW_COLUMNS, validate_tracks

log = logging.getLogger("intent")


#: the highest resampling rate accepted (Hz): well above any people tracker's
MAX_RATE_HZ = 1000.0


#: slack of the grid, in grid steps: a time within it of grid time ``k`` counts as at ``k``
#: (``t_start + k / rate_hz`` and a recording's clock round differently)
GRID_EPS = 1e-9


def uniform_grid(t_start: float, t_end: float, rate_hz: float) -> np.ndarray:
    """Times ``t_start + k / rate_hz`` (s) for every k with the time <= ``t_end``."""
    n = int(np.floor((t_end - t_start) * rate_hz + GRID_EPS)) + 1
    return t_start + np.arange(n) / rate_hz


def _last_at_or_before(t: np.ndarray, t_start: float, n: int, rate_hz: float) -> np.ndarray:
    """For each grid time ``t_start + k / rate_hz`` (k = 0..n-1), the index of the last of the
    ascending times ``t`` (s) at or before it (within :data:`GRID_EPS` steps); -1 where none
    is."""
    steps = (t - t_start) * rate_hz
    return np.searchsorted(steps, np.arange(n) + GRID_EPS, side="right") - 1


def _held_yaw(t: np.ndarray, a: np.ndarray, t_start: float, n: int,
              rate_hz: float) -> np.ndarray:
    """Yaw (rad) ``a`` at times ``t`` (s) held onto the grid: at each grid time the last
    finite yaw at or before it, NaN before the first."""
    ok = np.isfinite(a)
    if not ok.any():
        return np.full(n, np.nan)
    j = _last_at_or_before(t[ok], t_start, n, rate_hz)
    return np.where(j >= 0, a[ok][j], np.nan)


def _track_pieces(tr: dict, track_id, yaws: list, passthrough: list, report: dict,
                  inside: np.ndarray, *, max_gap_s: float, rate_hz: float,
                  min_duration_s: float) -> list[dict]:
    """The sequences of one track (columns ``tr``, time ordered; ``inside``: its rows within
    the social space): its runs inside split at gaps longer than ``max_gap_s`` (s), resampled
    to ``rate_hz`` by holding the last row at or before each grid time; short runs are
    counted in ``report``."""
    t, x, y = tr["t"], tr["x"], tr["y"]
    idx = np.flatnonzero(inside)
    if len(idx) == 0:
        return []
    cut = np.flatnonzero(np.diff(t[idx]) > max_gap_s) + 1
    report["sequences_split_by_gap"] += len(cut)
    pieces = []
    for run in np.split(idx, cut):
        ts = t[run]
        if ts[-1] - ts[0] < min_duration_s:
            report["sequences_dropped_short"] += 1
            report["samples_dropped_short"] += len(run)
            continue
        # Samples outside the social space inside a bridged gap are not used.
        tg = uniform_grid(ts[0], ts[-1], rate_hz)
        held = run[_last_at_or_before(ts, ts[0], len(tg), rate_hz)]
        piece = {"track_id": np.repeat(track_id, len(tg)), "t": tg,
                 "x": x[held], "y": y[held]}
        for c in yaws:
            piece[c] = _held_yaw(ts, tr[c][run], ts[0], len(tg), rate_hz)
        if yaws and np.isnan(piece[yaws[0]]).all():
            report["sequences_without_yaw"] += 1
        elif yaws:
            report["samples_before_first_yaw"] += int(np.isnan(piece[yaws[0]]).sum())
        for c in passthrough:
            piece[c] = np.repeat(tr[c][run[0]], len(tg))
        pieces.append(piece)
    return pieces


def segment(tracks: pd.DataFrame, *, social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M,
            max_gap_s: float = DEFAULT_MAX_GAP_S, rate_hz: float = DEFAULT_RATE_HZ,
            min_duration_s: float = 0.5, check_input: bool = True) -> pd.DataFrame:
    """Cut tracks into sequences inside the social space and resample them.

    Parameters
    ----------
    tracks : the track table (see :mod:`intent.schema`); validated first.
    social_radius_m : radius of the robot's social space, metres (paper: 4 m).
    max_gap_s : a track unseen (lost, or outside the social space) for longer than this, in
        seconds, ends the sequence; a shorter gap is bridged by holding the last position
        (and yaw) seen before it.
    rate_hz : output sample rate, Hz. Input at any rate works (2.5 Hz annotations, 9 Hz
        trackers, 30 Hz Kinect with jitter): the output is on ``t0 + k / rate_hz`` (``t0``
        the sequence's first row; the grid ends at or before its last row), each sample the
        last row at or before its time (zero-order hold: causal, as the robot sees it).
    min_duration_s : sequences shorter than this (s) are tracker blips: dropped and counted.
    check_input : validate ``tracks`` first (:func:`intent.schema.validate_tracks`). ``False``
        for a table just returned by it and not changed since (as scikit-learn's
        ``check_input``): the caller vouches for it, and saves a second pass.

    Returns
    -------
    DataFrame sorted by ``(sequence_id, t)``: ``sequence_id`` (0..S-1, numbered by start time),
    ``track_id``, ``t`` (s), ``x``, ``y`` (m), the yaw columns present in the input (rad), and
    every pass-through column (its first value in the sequence).
    ``.attrs["segment_report"]`` counts what was kept and dropped.
    """
    if not (rate_hz > 0 and np.isfinite(rate_hz)):
        raise ValueError(f"rate_hz must be a positive number of Hz, got {rate_hz}")
    if rate_hz > MAX_RATE_HZ:
        raise ValueError(f"rate_hz={rate_hz:g} Hz would resample every second of track into "
                         f"{rate_hz:g} samples; trackers run at 2.5-30 Hz and the study at "
                         f"{DEFAULT_RATE_HZ:g} Hz: use at most {MAX_RATE_HZ:g} Hz")
    if not social_radius_m > 0:
        raise ValueError(f"social_radius_m must be positive (metres), got {social_radius_m}")
    if not max_gap_s > 0:
        raise ValueError(f"max_gap_s must be positive (seconds), got {max_gap_s}")
    df = (validate_tracks(tracks, source=tracks.attrs.get("source", "<tracks>"))
          if check_input else tracks)
    yaws = [c for c in YAW_COLUMNS if c in df.columns]
    passthrough = [c for c in df.columns if c not in REQUIRED_COLUMNS and c not in yaws]
    report = {"tracks_in": int(df["track_id"].nunique()), "rows_in": int(len(df)),
              "rows_outside_social_space": 0, "sequences_split_by_gap": 0,
              "sequences_dropped_short": 0, "samples_dropped_short": 0,
              "sequences_without_yaw": 0, "samples_before_first_yaw": 0}
    pieces = []
    tid_codes, tid_values = pd.factorize(df["track_id"])
    bounds = np.flatnonzero(np.diff(tid_codes)) + 1
    cols = {c: df[c].to_numpy() for c in ("t", "x", "y", *yaws, *passthrough)}
    inside = near_robot(cols["x"], cols["y"], social_radius_m)
    report["rows_outside_social_space"] = int((~inside).sum())
    starts, ends = np.r_[0, bounds], np.r_[bounds, len(df)]
    near = np.add.reduceat(inside, starts) > 0   # a track never inside has no sequence
    for s0, s1 in zip(starts[near], ends[near]):
        pieces += _track_pieces({c: v[s0:s1] for c, v in cols.items()},
                                tid_values[tid_codes[s0]], yaws, passthrough, report,
                                inside[s0:s1], max_gap_s=max_gap_s, rate_hz=rate_hz,
                                min_duration_s=min_duration_s)
    if not pieces:
        raise ValueError(
            f"segment: no track comes within social_radius_m={social_radius_m} m of the robot "
            f"for at least {min_duration_s} s ({report['tracks_in']} tracks, "
            f"{report['rows_in']} rows). Is the origin of x, y at the robot?")
    pieces.sort(key=lambda p: (p["t"][0], str(p["track_id"][0])))
    out = pd.DataFrame({k: np.concatenate([p[k] for p in pieces]) for k in pieces[0]})
    lengths = [len(p["t"]) for p in pieces]
    out.insert(0, "sequence_id", np.repeat(np.arange(len(pieces)), lengths))
    report.update(sequences=len(pieces), samples_out=int(len(out)), rate_hz=float(rate_hz))
    if report["sequences_dropped_short"]:
        log.info("segment: dropped %d sequences shorter than %.2f s (%d raw samples)",
                 report["sequences_dropped_short"], min_duration_s,
                 report["samples_dropped_short"])
    out.attrs["segment_report"] = report
    return out


__all__ = ["segment", "uniform_grid", "DEFAULT_RATE_HZ", "DEFAULT_MAX_GAP_S",
           "DEFAULT_SOCIAL_RADIUS_M"]
