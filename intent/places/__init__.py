"""Places of the real recordings that play the robot, and their self-labelled data.

The public pedestrian recordings in ``../shared/data`` (UCY Zara 01/02, ETH BIWI Hotel;
positions only, 2.5 Hz) have no robot. A *place* of the scene takes its role: a shop door, a
bench, a tram stop. Each place is a small JSON sidecar shipped with the package
(``intent/places/<name>.json``)::

    {"name": "zara01_door", "recording": "ucy_zara/zara01",
     "fps": 25.0,                    # frame numbers per second: t = frame / fps (optional)
     "origin_xy_m": [x, y],          # the place, in the recording's world frame, metres
     "heading_rad": h,               # robot x axis in the world frame (toward where people
                                     # come from), radians from world +x toward world +y
     "world_right_handed": false,    # is the world frame right-handed seen from above?
     "rule": "track_end_within",     # or "dwell"
     "radius_m": 1.0, "dwell_s": null, "window_s": 10.0, "social_radius_m": 4.0,
     "reasoning": "...", "counts": {...}}

``fps`` is the rate of the recording's frame numbers (frames per second); without it, the rate
its ``PROVENANCE.md`` states, else 25 fps (:func:`recording_fps`).

Labelling rules (paper, sec. 3.1, made position-only):

* ``"track_end_within"`` (a door): a person whose track ends within ``radius_m`` of the
  place went through it; the interaction is an event at the track end
  (:func:`intent.label_by_events`).
* ``"dwell"`` (a bench, a waiting spot): the paper's heuristic, an uninterrupted stay of
  ``dwell_s`` within ``radius_m`` (:func:`intent.label_by_distance`).

:func:`load_place` reads the recording, moves it into the place's robot frame (x forward =
``heading_rad``, y left, metres), segments it within ``social_radius_m`` and labels it.
:func:`place_counts` tells which places have enough positive sequences to be studied.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..label import LabelledData, label_by_distance, label_by_events
from ..load import read_obsmat, read_ucy, world_to_robot
from ..config import SHARED_DATA_DIR
from ..segment import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, segment
from .errors import PlaceError
from .events import track_end_events
from .framerate import DEFAULT_FPS, recording_fps

PLACES_DIR = Path(__file__).resolve().parent
RULES = ("track_end_within", "dwell")
#: A place is studied only with at least this many positive sequences.
MIN_POSITIVES = 30
REQUIRED_KEYS = ("name", "recording", "origin_xy_m", "heading_rad", "world_right_handed",
                 "rule", "radius_m", "social_radius_m", "reasoning")
#: Keys of a pooled place: the same spot seen in several recordings (sessions, "days").
COMBINED_KEYS = ("name", "combine", "reasoning")
#: the radius (m) of the area a robot at the place would see, where its anticipation is
#: measured (a person is followed from where they first come that close); the paper's
#: protocol keeps the 4 m social radius
DEFAULT_VISIBLE_RADIUS_M = 8.0


@dataclass(frozen=True)
class Place:
    """One place of a recording that plays the robot (see the module docstring).

    ``origin_xy_m`` (m) and ``heading_rad`` (rad) are in the recording's world frame (the
    ``obsmat.txt`` ``pos_x, pos_y``); ``radius_m`` (m) and ``dwell_s`` (s) parametrise the
    rule; ``window_s`` (s) is the positive window before the interaction;
    ``social_radius_m`` (m) is the segmentation radius. ``fps`` is the rate of the
    recording's frame numbers (frames per second, ``t = frame / fps`` s); None: the rate its
    PROVENANCE.md states, else :data:`DEFAULT_FPS` (:func:`recording_fps`). ``counts`` are
    the numbers last measured with :func:`place_counts` (documentation; the code always
    recomputes them). ``visible_radius_m`` (m, default :data:`DEFAULT_VISIBLE_RADIUS_M`): the
    area the robot would see, where anticipation is measured (:func:`load_place`'s
    ``segment_radius_m``).
    """

    name: str
    recording: str
    origin_xy_m: tuple[float, float]
    heading_rad: float
    world_right_handed: bool
    rule: str
    radius_m: float
    social_radius_m: float
    reasoning: str
    dwell_s: float | None = None
    window_s: float = 10.0
    homography_world_offset_m: tuple[float, float] = (0.0, 0.0)
    counts: dict = field(default_factory=dict)
    path: Path | None = None
    # rule "track_end_within" of an automatic tracker: a track end followed, within
    # ``fragment_gap_s`` (s) and ``fragment_radius_m`` (m), by a new track is a break of the
    # tracker, not an exit (not an event; counted)
    fragment_gap_s: float | None = None
    fragment_radius_m: float | None = None
    chosen_by: str = ""        # how the point was chosen (e.g. a search for the most positives)
    fps: float | None = None
    visible_radius_m: float = DEFAULT_VISIBLE_RADIUS_M

    def to_robot(self, wx, wy):
        """World points (m) -> this place's robot frame (x forward, y left), metres."""
        return world_to_robot(wx, wy, origin_xy=self.origin_xy_m, facing_rad=self.heading_rad,
                              world_right_handed=self.world_right_handed)

    def recording_dir(self, data_dir=None) -> Path:
        """The recording's directory under the shared data directory (``../shared/data``); a
        ``recording`` given as an absolute path (one's own recording) is that directory, or
        the directory of that ``.txt`` file."""
        path = Path(data_dir if data_dir is not None else SHARED_DATA_DIR) / self.recording
        return path.parent if path.suffix == ".txt" else path


def _number(doc: dict, key: str, source, *, positive: bool = True) -> float:
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PlaceError(f"{source}: '{key}' must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise PlaceError(f"{source}: '{key}' must be positive, got {value!r}")
    return float(value)


def _pair(doc: dict, key: str, source) -> tuple[float, float]:
    value = doc[key]
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       and math.isfinite(v) for v in value)):
        raise PlaceError(f"{source}: '{key}' must be a list of two finite numbers [x, y] "
                         f"(metres), got {value!r}")
    return float(value[0]), float(value[1])


@dataclass(frozen=True)
class CombinedPlace:
    """One spot seen in several recordings (e.g. the Zara door in zara01 and zara02): the
    sequences of its ``parts`` (places, one per recording, same rule and radii) pooled, each
    recording a session ("day") of its own."""

    name: str
    parts: tuple[Place, ...]
    reasoning: str
    counts: dict = field(default_factory=dict)
    path: Path | None = None

    @property
    def recording(self) -> str:
        return "+".join(p.recording for p in self.parts)

    @property
    def rule(self) -> str:
        return self.parts[0].rule

    @property
    def radius_m(self) -> float:
        return self.parts[0].radius_m

    @property
    def social_radius_m(self) -> float:
        return self.parts[0].social_radius_m

    @property
    def visible_radius_m(self) -> float:
        return self.parts[0].visible_radius_m


def _combined_from_dict(doc: dict, source, path) -> CombinedPlace:
    missing = [k for k in COMBINED_KEYS if k not in doc]
    if missing:
        raise PlaceError(f"{source}: missing key(s) {missing}; a pooled place needs "
                         f"{list(COMBINED_KEYS)}")
    names = doc["combine"]
    if not isinstance(names, list) or len(names) < 2 or not all(isinstance(n, str) for n in names):
        raise PlaceError(f"{source}: 'combine' must list at least two place names, got {names!r}")
    if doc["name"] in names:
        raise PlaceError(f"{source}: a pooled place cannot combine itself")
    parts = tuple(get_place(n) for n in names)
    if any(isinstance(p, CombinedPlace) for p in parts):
        raise PlaceError(f"{source}: 'combine' must name single-recording places")
    for key in ("rule", "radius_m", "dwell_s", "window_s", "social_radius_m", "visible_radius_m"):
        values = {getattr(p, key) for p in parts}
        if len(values) > 1:
            raise PlaceError(f"{source}: the combined places differ in '{key}' ({sorted(map(str, values))}); "
                             "pool only places labelled by the same rule")
    if len({p.recording for p in parts}) < len(parts):
        raise PlaceError(f"{source}: the combined places must come from different recordings")
    return CombinedPlace(doc["name"], parts, doc["reasoning"], dict(doc.get("counts") or {}), path)


def place_from_dict(doc: dict, *, source="<place>", path: Path | None = None):
    """Validate a sidecar's content and build the :class:`Place` (or the
    :class:`CombinedPlace` of a sidecar with ``combine``); :class:`PlaceError` names the
    source, the key and the fix."""
    if not isinstance(doc, dict):
        raise PlaceError(f"{source}: a place sidecar is a JSON object, got {type(doc).__name__}")
    if "combine" in doc:
        return _combined_from_dict(doc, source, path)
    missing = [k for k in REQUIRED_KEYS if k not in doc]
    if missing:
        raise PlaceError(f"{source}: missing key(s) {missing}; a place needs "
                         f"{list(REQUIRED_KEYS)} (see intent.places)")
    rule = doc["rule"]
    if rule not in RULES:
        raise PlaceError(f"{source}: unknown rule {rule!r}; use one of {list(RULES)} "
                         "('track_end_within' for a door, 'dwell' for a bench)")
    dwell_s = doc.get("dwell_s")
    if rule == "dwell":
        if dwell_s is None:
            raise PlaceError(f"{source}: rule 'dwell' needs 'dwell_s' (seconds, paper: 5.0)")
        dwell_s = _number(doc, "dwell_s", source)
    elif dwell_s is not None:
        raise PlaceError(f"{source}: 'dwell_s' is only used by rule 'dwell'; set it to null "
                         f"for rule {rule!r}")
    if not isinstance(doc["world_right_handed"], bool):
        raise PlaceError(f"{source}: 'world_right_handed' must be true or false, got "
                         f"{doc['world_right_handed']!r}")
    for key in ("name", "recording", "reasoning"):
        if not isinstance(doc[key], str) or not doc[key].strip():
            raise PlaceError(f"{source}: '{key}' must be a non-empty string")
    radius = _number(doc, "radius_m", source)
    social = _number(doc, "social_radius_m", source)
    fragment = _fragment(doc, rule, source)
    if radius >= social:
        raise PlaceError(f"{source}: radius_m={radius} m must be smaller than "
                         f"social_radius_m={social} m (the interaction happens inside the "
                         "social space)")
    return Place(
        name=doc["name"], recording=doc["recording"], origin_xy_m=_pair(doc, "origin_xy_m", source),
        heading_rad=_number(doc, "heading_rad", source, positive=False),
        world_right_handed=doc["world_right_handed"], rule=rule, radius_m=radius,
        social_radius_m=social, reasoning=doc["reasoning"], dwell_s=dwell_s,
        window_s=_number(doc, "window_s", source) if "window_s" in doc else 10.0,
        homography_world_offset_m=(_pair(doc, "homography_world_offset_m", source)
                                   if "homography_world_offset_m" in doc else (0.0, 0.0)),
        counts=dict(doc.get("counts") or {}), path=path, chosen_by=str(doc.get("chosen_by") or ""),
        fragment_gap_s=fragment[0], fragment_radius_m=fragment[1],
        fps=_number(doc, "fps", source) if doc.get("fps") is not None else None,
        visible_radius_m=_visible(doc, social, source))


def _visible(doc: dict, social: float, source) -> float:
    """The sidecar's ``visible_radius_m`` (default :data:`DEFAULT_VISIBLE_RADIUS_M`), at least
    the social radius."""
    if doc.get("visible_radius_m") is None:
        return max(DEFAULT_VISIBLE_RADIUS_M, social)
    v = _number(doc, "visible_radius_m", source)
    if v < social:
        raise PlaceError(f"{source}: visible_radius_m={v} m must be at least "
                         f"social_radius_m={social} m (the robot sees its social space)")
    return v


def _fragment(doc: dict, rule: str, source) -> tuple[float | None, float | None]:
    """The optional tracker-break check of a door rule: both keys or neither."""
    keys = ("fragment_gap_s", "fragment_radius_m")
    given = [k for k in keys if doc.get(k) is not None]
    if not given:
        return None, None
    if len(given) == 1:
        raise PlaceError(f"{source}: '{given[0]}' needs '{(set(keys) - set(given)).pop()}' too "
                         "(a track end followed within that many seconds and metres by a new "
                         "track is a tracker break)")
    if rule != "track_end_within":
        raise PlaceError(f"{source}: 'fragment_gap_s' / 'fragment_radius_m' apply to rule "
                         f"'track_end_within' only; set them to null for rule {rule!r}")
    return _number(doc, keys[0], source), _number(doc, keys[1], source)


def read_place(path) -> Place:
    """Read and validate one place sidecar (a JSON file)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such place sidecar; see intent.places.list_places()")
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise PlaceError(f"{path}: invalid JSON ({exc})") from exc
    place = place_from_dict(doc, source=path, path=path)
    if place.name != path.stem:
        raise PlaceError(f"{path}: 'name' is {place.name!r} but the file is {path.name}; "
                         "name the file <name>.json")
    return place


def list_places() -> list[str]:
    """Names of the shipped places (sidecars in ``intent/places/``), sorted."""
    return sorted(p.stem for p in PLACES_DIR.glob("*.json"))


def get_place(name):
    """The shipped place ``name``, a sidecar file (a path ending in ``.json``: one's own
    place), or a :class:`Place` / :class:`CombinedPlace` passed through; else a clear error."""
    if isinstance(name, (Place, CombinedPlace)):
        return name
    if str(name).endswith(".json"):
        return read_place(name)
    path = PLACES_DIR / f"{name}.json"
    if not path.exists():
        raise KeyError(f"unknown place {name!r}; shipped places: {list_places()}")
    return read_place(path)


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


def qualifying_places(rate_hz: float = DEFAULT_RATE_HZ, *, data_dir=None) -> list[str]:
    """Names of the shipped places with enough positives to be studied."""
    table = place_counts(rate_hz=rate_hz, data_dir=data_dir)
    return table.loc[table["qualifies"], "place"].tolist()


# the reference image (homography), the recording's quirks: at the end, they use the above
from .image import image_size, read_homography, world_is_right_handed, world_to_image  # noqa: E402
from .survey import (COUNT_COLUMNS, counts_of, entries_table, heading_from_data,  # noqa: E402
                     neighbour_counts, place_counts, quiet_loads, recording_quirks,
                     visible_share)

__all__ = ["Place", "CombinedPlace", "COMBINED_KEYS", "PlaceError", "RULES", "MIN_POSITIVES", "REQUIRED_KEYS", "PLACES_DIR",
           "place_from_dict", "read_place", "list_places", "get_place", "obsmat_path", "quiet_loads",
           "DEFAULT_FPS", "recording_fps",
           "place_tracks", "track_end_events", "load_place", "counts_of", "place_counts", "place_parts",
           "qualifying_places", "heading_from_data", "read_homography", "world_to_image",
           "world_is_right_handed", "image_size", "entries_table", "neighbour_counts",
           "recording_quirks", "visible_share",
           "read_obsmat", "COUNT_COLUMNS"]
