"""What the data and the scene say about a place, beyond its counts: where people come from
(the heading), how the count changes when the point moves (a point chosen by a search for the
most positives must show it), which part of its social circle the camera sees, how people
enter that circle, and the recording's time base (report 08's "places" section).

Units: metres, seconds, radians; world frame = the recording's (``obsmat.txt``), robot frame =
the place's (x toward where people come from, y left).
"""
from __future__ import annotations

import contextlib
from dataclasses import replace

import numpy as np
import pandas as pd

from ..label import LabelledData
from ..progress import quiet_log
from ..segment import DEFAULT_RATE_HZ
from .errors import PlaceError
from .loading import load_place, place_parts, place_tracks
from .sidecar import MIN_POSITIVES, CombinedPlace, get_place, list_places
from .image import image_size, read_homography, world_to_image

#: a sequence whose first sample is this far inside the social circle did not enter through
#: its edge where the camera saw it (m): at 10 Hz a walker crosses the edge within 0.15 m
ENTRY_MARGIN_M = 0.5
#: a first sample this close to the image border (pixels) entered from outside the image
BORDER_PX = 12
#: a track first seen this soon after the recording starts (s) was there before it
START_S = 1.0
#: compass names of the neighbour offsets, world frame (counter-clockwise from world +x)
DIRECTIONS = ("+x", "+x+y", "+y", "-x+y", "-x", "-x-y", "-y", "+x-y")


COUNT_COLUMNS = ("place", "recording", "rule", "sequences", "positives", "negatives",
                 "samples", "positive_samples", "duration_s", "tracks", "events",
                 "events_unmatched", "fragments_dropped", "qualifies", "status")


def counts_of(data: LabelledData, info: dict, *, min_positives: int = MIN_POSITIVES) -> dict:
    """One row of :func:`place_counts` from a loaded place."""
    place, seqs = info["place"], data.sequences
    pos = int(seqs["label"].sum())
    events = info["events"]
    qualifies = bool(pos >= min_positives and pos < len(seqs))
    return {
        "place": place.name, "recording": place.recording, "rule": place.rule,
        "sequences": int(len(seqs)), "positives": pos, "negatives": int(len(seqs) - pos),
        "samples": int(len(data.samples)), "positive_samples": int(data.samples["interacts"].sum()),
        "duration_s": round(float((seqs["t_end"] - seqs["t_start"]).sum()
                                  + len(seqs) / data.rate_hz), 1),
        "tracks": int(info["load_report"]["tracks"]),
        "events": None if events is None else int(len(events)),
        "events_unmatched": data.report.get("events_unmatched"),
        "fragments_dropped": data.report.get("events_fragments_dropped"),
        "qualifies": qualifies,
        "status": "used" if qualifies else
                  f"left out: {pos} positive sequences < {min_positives}",
    }


def place_counts(names=None, rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None,
                 min_positives: int = MIN_POSITIVES, extra=None) -> pd.DataFrame:
    """Per place: sequences, positives, negatives, samples, duration (s of sequences) and
    whether it qualifies (at least ``min_positives`` positive sequences and some negatives).

    ``names`` defaults to every shipped place. Places that do not qualify stay in the table
    with their counts and ``status`` "left out: ...". ``extra(data) -> dict``: more columns
    computed on each place's `LabelledData` (e.g. the anticipation view's counts,
    :func:`intent.study.realdata.view_counts`). A recording's load messages are shown once
    (a place pooling recordings already loaded loads quietly)."""
    rows, seen = [], set()
    for name in (list_places() if names is None else names):
        parts = {p.recording for p in place_parts(get_place(name))}
        with (quiet_loads() if parts <= seen else contextlib.nullcontext()):
            data, info = load_place(name, rate_hz, data_dir=data_dir)
        seen |= parts
        rows.append({**counts_of(data, info, min_positives=min_positives),
                     **(extra(data) if extra is not None else {})})
    cols = list(COUNT_COLUMNS) + [c for c in (rows[0] if rows else {}) if c not in COUNT_COLUMNS]
    return pd.DataFrame(rows, columns=cols)


def quiet_loads():
    """Reload recordings already loaded and reported on without repeating their load messages
    (rows re-sorted, ...; the load report still counts them): :func:`intent.progress.quiet_log`."""
    return quiet_log()


def heading_from_data(place, rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None,
                      min_positives: int = 5) -> float:
    """Where people come from, in the world frame (rad): the direction from the place to the
    mean of the first samples (where people enter the social space) of its positive
    sequences, or of all its sequences when it has fewer than ``min_positives`` positives.
    The sidecars' ``heading_rad`` is this value, rounded to 0.01 rad."""
    place = get_place(place)
    if isinstance(place, CombinedPlace):
        raise PlaceError(f"{place.name}: a pooled place has one heading per part")
    world = replace(place, heading_rad=0.0, world_right_handed=True)
    data, _ = load_place(world, rate_hz, data_dir=data_dir)
    first = data.samples.groupby("sequence_id", sort=True)[["x", "y"]].first()
    labels = data.sequences.set_index("sequence_id")["label"].reindex(first.index)
    if int(labels.sum()) >= min_positives:
        first = first[labels.to_numpy() == 1]
    dx, dy = first["x"].mean(), first["y"].mean()
    return float(np.arctan2(dy, dx))


def _moved(place, dx: float, dy: float):
    """The place with its origin moved by (dx, dy) world metres (every part of a pooled one)."""
    if isinstance(place, CombinedPlace):
        return replace(place, parts=tuple(_moved(p, dx, dy) for p in place.parts))
    x, y = place.origin_xy_m
    return replace(place, origin_xy_m=(x + dx, y + dy))


def neighbour_counts(place, steps_m=(0.25, 0.5), rate_hz: float = DEFAULT_RATE_HZ, *,
                     data_dir=None) -> pd.DataFrame:
    """The place's positive and total sequences at its point and at the 8 compass neighbours
    ``steps_m`` (m) away (world frame; every part of a pooled place moved together), the rest
    of the sidecar unchanged: how much a count owes to the exact point. One row per point:
    ``step_m, direction, dx_m, dy_m, sequences, positives``."""
    place = get_place(place)
    rows = []
    offsets = [(0.0, "point", 0.0, 0.0)] + [
        (float(r), name, r * np.cos(a), r * np.sin(a)) for r in steps_m
        for name, a in zip(DIRECTIONS, np.arange(8) * np.pi / 4)]
    for r, name, dx, dy in offsets:
        with quiet_loads():
            data, _ = load_place(_moved(place, dx, dy), rate_hz, data_dir=data_dir)
        seqs = data.sequences
        rows.append({"step_m": r, "direction": name, "dx_m": round(float(dx), 3),
                     "dy_m": round(float(dy), 3), "sequences": int(len(seqs)),
                     "positives": int(seqs["label"].sum())})
    return pd.DataFrame(rows)


def _inside_image(place, wx, wy, data_dir=None, margin_px: float = 0.0) -> np.ndarray:
    """Whether world points (m) fall inside the recording's reference frame (``margin_px``
    from its border)."""
    col, row = world_to_image(read_homography(place, data_dir), wx, wy,
                              place.homography_world_offset_m)
    w, h = image_size(place, data_dir)
    return ((col >= margin_px) & (col < w - margin_px) & (row >= margin_px)
            & (row < h - margin_px))


def visible_share(place, data_dir=None, n: int = 181) -> pd.DataFrame:
    """Per part of the place (recording): the share of its social circle's area and of its
    edge, and of the interaction circle's area (``radius_m``), that the camera sees (inside
    the reference frame, through the homography). What is outside is not observed: people
    there are not tracked, and who enters from there appears inside the circle."""
    rows = []
    for p in place_parts(get_place(place)):
        x0, y0 = p.origin_xy_m
        th = np.linspace(0, 2 * np.pi, 4 * n, endpoint=False)
        rr = np.sqrt((np.arange(n) + 0.5) / n)              # equal-area rings
        out = {"place": p.name, "recording": p.recording}
        for key, rad in (("social", p.social_radius_m), ("interaction", p.radius_m)):
            R, T = np.meshgrid(rr * rad, th)
            out[f"{key}_area_seen"] = float(_inside_image(
                p, x0 + R * np.cos(T), y0 + R * np.sin(T), data_dir).mean())
        out["social_edge_seen"] = float(_inside_image(
            p, x0 + p.social_radius_m * np.cos(th), y0 + p.social_radius_m * np.sin(th),
            data_dir).mean())
        rows.append(out)
    return pd.DataFrame(rows).set_index("place")


def _robot_to_world(p, x, y):
    """Inverse of :meth:`intent.places.Place.to_robot`: robot-frame points (m) -> world (m)."""
    c, s = np.cos(p.heading_rad), np.sin(p.heading_rad)
    u = np.asarray(y, float) * (1.0 if p.world_right_handed else -1.0)
    x = np.asarray(x, float)
    return p.origin_xy_m[0] + c * x - s * u, p.origin_xy_m[1] + s * x + c * u


def entries_table(data, info, data_dir=None) -> pd.DataFrame:
    """How each sequence of a loaded place (:func:`intent.places.load_place`) enters the
    social circle: ``edge`` (its first sample within :data:`ENTRY_MARGIN_M` of the circle's
    edge: the entry was seen), else ``recording start`` (first seen within :data:`START_S`
    of the recording's start), ``image border`` (first seen within :data:`BORDER_PX` of the
    frame's border: it came from the unobserved part), ``inside`` (the track began in view
    inside the circle: a tracker start or break). One row per sequence: ``sequence_id,
    recording, label, first_distance_m, entry``."""
    place = info["place"]
    parts = {p.recording: p for p in place_parts(place)}
    seqs = data.sequences.set_index("sequence_id")
    first = data.samples.groupby("sequence_id", sort=True)[["t", "x", "y"]].first()
    rec = (seqs["recording"].reindex(first.index) if "recording" in seqs
           else pd.Series(next(iter(parts)), index=first.index))
    t0 = info["tracks"].groupby("recording")["t"].min()
    d = np.hypot(first["x"], first["y"]).to_numpy()
    entry = np.where(d >= place.social_radius_m - ENTRY_MARGIN_M, "edge", "inside").astype(object)
    for r, p in parts.items():
        m = (rec == r).to_numpy() & (entry != "edge")
        if not m.any():
            continue
        wx, wy = _robot_to_world(p, first["x"].to_numpy()[m], first["y"].to_numpy()[m])
        border = ~_inside_image(p, wx, wy, data_dir, margin_px=BORDER_PX)
        start = first["t"].to_numpy()[m] - float(t0.get(r, np.nan)) <= START_S
        entry[m] = np.where(start, "recording start", np.where(border, "image border", "inside"))
    return pd.DataFrame({"sequence_id": first.index, "recording": rec.to_numpy(),
                         "label": seqs["label"].reindex(first.index).to_numpy(),
                         "first_distance_m": d.round(3), "entry": entry})


def recording_quirks(place, data_dir=None, moving_mps: float = 0.5) -> pd.DataFrame:
    """Per recording of the place, its time base as the data show it: the median interval
    between a track's annotations (s), the median 1-s walking speed of moving people (m/s,
    speeds above ``moving_mps``; people walk at about 1.3-1.4 m/s, so a clearly different
    value means the recording's clock is off by that factor), and the tracks, with the share
    seen for less than 2 s (broken tracks of an automatic tracker)."""
    rows = []
    for p in place_parts(get_place(place)):
        with quiet_loads():
            tr = place_tracks(p, data_dir).sort_values(["track_id", "t"])
        code = pd.factorize(tr["track_id"])[0].astype(float)
        t, x, y = (tr[c].to_numpy(float) for c in ("t", "x", "y"))
        key = code * (t.max() - t.min() + 10.0) + (t - t.min())
        j = np.searchsorted(key, key + 1.0)                 # the sample 1 s later, same track
        ok = (j < len(t)) & (code[np.minimum(j, len(t) - 1)] == code)
        j = j[ok]
        speed = np.hypot(x[j] - x[ok], y[j] - y[ok]) / (t[j] - t[ok])
        same = code[1:] == code[:-1]
        dt = np.diff(t)[same]
        span = tr.groupby("track_id")["t"].agg(lambda v: v.max() - v.min())
        moving = speed[speed > moving_mps]
        rows.append({"place": p.name, "recording": p.recording, "tracks": int(len(span)),
                     "median_interval_s": float(np.median(dt[dt > 0])) if (dt > 0).any()
                     else np.nan,
                     "median_walking_speed_mps": float(np.median(moving)) if len(moving)
                     else np.nan,
                     "tracks_under_2s": float((span < 2.0).mean())})
    return pd.DataFrame(rows).set_index("place")


def qualifying_places(rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None) -> list[str]:
    """Names of the shipped places with enough positives to be studied."""
    table = place_counts(rate_hz=rate_hz, data_dir=data_dir)
    return table.loc[table["qualifies"], "place"].tolist()


__all__ = ["COUNT_COLUMNS", "counts_of", "place_counts", "quiet_loads", "heading_from_data", "neighbour_counts", "visible_share", "entries_table",
           "recording_quirks", "ENTRY_MARGIN_M", "BORDER_PX", "START_S", "qualifying_places"]
