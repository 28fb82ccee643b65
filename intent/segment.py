"""Segmentation: raw tracks -> sequences on a uniform time grid.

A *sequence* (paper, sec. 2.3) is one person inside the robot's social space: it starts when a
track is first seen within ``social_radius_m`` of the robot and ends when the person leaves it
or the track is lost for longer than ``max_gap_s`` (the labellers of :mod:`intent.label` end
it at the interaction). Each sequence is resampled to ``rate_hz`` by linear interpolation;
angles are unwrapped before interpolating and wrapped to (-pi, pi] after.
"""
from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from .config import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M
from .schema import REQUIRED_COLUMNS, YAW_COLUMNS, validate_tracks, wrap_angle

log = logging.getLogger("intent")


def _interp_angle(tg: np.ndarray, t: np.ndarray, a: np.ndarray) -> np.ndarray:
    ok = np.isfinite(a)
    if ok.sum() == 0:
        return np.full(len(tg), np.nan)
    if ok.sum() == 1:
        return np.full(len(tg), a[ok][0])
    return wrap_angle(np.interp(tg, t[ok], np.unwrap(a[ok])))


#: the highest resampling rate accepted (Hz): well above any people tracker's
MAX_RATE_HZ = 1000.0


def uniform_grid(t_start: float, t_end: float, rate_hz: float) -> np.ndarray:
    """Times ``t_start + k / rate_hz`` (s) for every k with the time <= ``t_end``."""
    n = int(np.floor((t_end - t_start) * rate_hz + 1e-9)) + 1
    return t_start + np.arange(n) / rate_hz


def _track_pieces(tr: dict, track_id, yaws: list, passthrough: list, report: dict,
                  inside: np.ndarray, *, max_gap_s: float, rate_hz: float,
                  min_duration_s: float) -> list[dict]:
    """The sequences of one track (columns ``tr``, time ordered; ``inside``: its rows within
    the social space): its runs inside split at gaps longer than ``max_gap_s`` (s), resampled
    to ``rate_hz``; short runs are counted in ``report``."""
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
        piece = {"track_id": np.repeat(track_id, len(tg)), "t": tg,
                 "x": np.interp(tg, ts, x[run]), "y": np.interp(tg, ts, y[run])}
        for c in yaws:
            piece[c] = _interp_angle(tg, ts, tr[c][run])
        if yaws and np.isnan(piece[yaws[0]]).all():
            report["sequences_without_yaw"] += 1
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
        seconds, ends the sequence; a shorter gap is bridged by interpolation.
    rate_hz : output sample rate, Hz. Input at any rate works (2.5 Hz annotations, 9 Hz
        trackers, 30 Hz Kinect with jitter): the output is on ``t0 + k / rate_hz``.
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
              "sequences_without_yaw": 0}
    pieces = []
    tid_codes, tid_values = pd.factorize(df["track_id"])
    bounds = np.flatnonzero(np.diff(tid_codes)) + 1
    cols = {c: df[c].to_numpy() for c in ("t", "x", "y", *yaws, *passthrough)}
    inside = np.hypot(cols["x"], cols["y"]) <= social_radius_m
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
