"""A place's recording, read into the place's robot frame, segmented within its social
radius and labelled by its rule (:func:`load_place`; combined places pool their parts)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..label import LabelledData, label_by_distance, label_by_events
from ..load import read_ucy
from ..config import SHARED_DATA_DIR
from ..segment import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, segment
from .errors import PlaceError
from .events import track_end_events
from .framerate import recording_fps
from .sidecar import CombinedPlace, Place, get_place

def obsmat_path(place: Place, data_dir=None) -> Path:
    """The ``obsmat.txt`` of the place's recording; FileNotFoundError naming it and the fix."""
    root = Path(data_dir if data_dir is not None else SHARED_DATA_DIR)
    path = root / place.recording
    path = path if path.suffix == ".txt" else path / "obsmat.txt"
    if not path.exists():
        raise FileNotFoundError(
            f"place {place.name!r}: the recording {path} is missing. The real recordings live "
            f"in ../shared/data next to the checkout (looked in {root}); copy "
            f"{place.recording}/ there or set INTENT_SHARED_DATA=/path/to/shared/data.")
    return path


def place_tracks(place, data_dir=None) -> pd.DataFrame:
    """The place's recording as a track table in its robot frame (metres, seconds).

    Columns ``track_id, t, x, y`` plus ``recording`` and ``place`` (pass-through); no yaw
    columns (the annotations are positions only); ``t = frame / fps`` with the recording's
    frame rate (:func:`recording_fps`). ``.attrs["load_report"]`` as usual.
    """
    place = get_place(place)
    tracks = read_ucy(obsmat_path(place, data_dir), origin_xy=place.origin_xy_m,
                      facing_rad=place.heading_rad, fps=recording_fps(place, data_dir),
                      world_right_handed=place.world_right_handed)
    report = tracks.attrs.get("load_report", {})
    tracks["recording"] = place.recording
    tracks["place"] = place.name
    tracks.attrs["load_report"] = report
    tracks.attrs["source"] = f"{place.recording} ({place.name})"
    return tracks


def load_place(name, rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None,
               max_gap_s: float = DEFAULT_MAX_GAP_S,
               segment_radius_m: float | None = None) -> tuple[LabelledData, dict]:
    """Self-labelled sequences of one place, in its robot frame.

    Parameters
    ----------
    name : a shipped place name (see :func:`list_places`) or a :class:`Place`.
    rate_hz : resampling rate of the sequences, Hz (the annotations are 2.5 Hz).
    data_dir : the shared data directory (default: ``../shared/data``, see intent.config).
    max_gap_s : a track unseen for longer than this (s) ends the sequence.
    segment_radius_m : segment within this radius (m) instead of the place's social radius
        (e.g. its ``visible_radius_m``); the labels follow the same rule on the same tracks.

    Returns
    -------
    ``(data, info)``: the :class:`LabelledData` (``samples`` and ``sequences`` carry the
    pass-through columns ``recording`` and ``place``; ``report`` merges the load, segment and
    label counts) and a dict with the :class:`Place` (``"place"``), the robot-frame track
    table (``"tracks"``), the events of a door rule (``"events"``, else None) and the
    separate ``load_report``, ``segment_report`` and ``label_report``.
    """
    place = get_place(name)
    if isinstance(place, CombinedPlace):
        return _load_combined(place, rate_hz, data_dir=data_dir, max_gap_s=max_gap_s,
                              segment_radius_m=segment_radius_m)
    tracks = place_tracks(place, data_dir)
    load_report = dict(tracks.attrs["load_report"])
    # place_tracks has validated the table (read_ucy): not again
    radius = place.social_radius_m if segment_radius_m is None else float(segment_radius_m)
    if not radius > place.radius_m:
        raise PlaceError(f"place {place.name!r}: segment_radius_m={segment_radius_m!r} m must be "
                         f"a number of metres above the interaction radius {place.radius_m:g} m "
                         f"(the place's social radius is {place.social_radius_m:g} m, its "
                         f"visible radius {place.visible_radius_m:g} m)")
    seqs = segment(tracks, social_radius_m=radius, max_gap_s=max_gap_s,
                   rate_hz=rate_hz, check_input=False)
    segment_report = dict(seqs.attrs["segment_report"])
    source = (f"REAL recording {place.recording}, place {place.name} "
              f"({place.rule}, radius {place.radius_m:g} m)")
    events = None
    if place.rule == "track_end_within":
        events = track_end_events(tracks, place.radius_m, fragment_gap_s=place.fragment_gap_s,
                                  fragment_radius_m=place.fragment_radius_m)
        # The event is the last annotated sample; the resampled sequence ends at most one
        # resampling step before it.
        data = label_by_events(seqs, events, window_s=place.window_s,
                               max_delay_s=max(1.0 / rate_hz, 1e-6) + 1e-6, source=source)
    else:
        data = label_by_distance(seqs, radius_m=place.radius_m, dwell_s=place.dwell_s,
                                 window_s=place.window_s, source=source)
    label_report = dict(data.report)
    if events is not None:
        label_report.update(track_ends_within=events.attrs["ends_within"],
                            events_fragments_dropped=events.attrs["fragments_dropped"])
    data.report = {**{f"load_{k}": v for k, v in load_report.items()}, **label_report}
    info = {"place": place, "tracks": tracks, "events": events, "load_report": load_report,
            "segment_report": segment_report, "label_report": label_report}
    return data, info


def _load_combined(place: CombinedPlace, rate_hz: float, *, data_dir, max_gap_s,
                   segment_radius_m=None):
    """Pool the parts: sequence ids renumbered part after part, track ids made
    ``"<recording>:<id>"`` (the recordings reuse ids), counts summed."""
    datas, infos = zip(*(load_place(p, rate_hz, data_dir=data_dir, max_gap_s=max_gap_s,
                                    segment_radius_m=segment_radius_m)
                         for p in place.parts))
    samples, sequences, offset = [], [], 0
    for d, p in zip(datas, place.parts):
        smp, seq = d.samples.copy(), d.sequences.copy()
        for df in (smp, seq):
            df["sequence_id"] = df["sequence_id"] + offset
            df["track_id"] = p.recording + ":" + df["track_id"].astype(str)
            df["place"] = place.name
        offset = int(seq["sequence_id"].max()) + 1
        samples.append(smp)
        sequences.append(seq)
    report = {}
    for d in datas:
        for k, v in d.report.items():
            if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
                report[k] = report.get(k, 0) + int(v)
            else:
                report.setdefault(k, v)
    data = LabelledData(pd.concat(samples, ignore_index=True),
                        pd.concat(sequences, ignore_index=True), report, datas[0].rate_hz,
                        f"REAL recordings {place.recording}, pooled place {place.name}")

    def pooled(key):
        out = {}
        for info in infos:
            for k, v in info[key].items():
                if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
                    out[k] = out.get(k, 0) + int(v)
                else:
                    out.setdefault(k, v)
        return out

    events = [i["events"].assign(track_id=p.recording + ":" + i["events"]["track_id"].astype(str))
              for i, p in zip(infos, place.parts) if i["events"] is not None]
    tracks = pd.concat([i["tracks"].assign(track_id=p.recording + ":" +
                                           i["tracks"]["track_id"].astype(str))
                        for i, p in zip(infos, place.parts)], ignore_index=True)
    info = {"place": place, "tracks": tracks,
            "events": pd.concat(events, ignore_index=True) if events else None,
            "load_report": pooled("load_report"), "segment_report": pooled("segment_report"),
            "label_report": pooled("label_report"), "parts": list(infos)}
    return data, info


def place_parts(place) -> tuple:
    """The recordings' places a place is made of: its ``parts`` for a pooled
    (:class:`CombinedPlace`), else the place itself."""
    return place.parts if isinstance(place, CombinedPlace) else (place,)
