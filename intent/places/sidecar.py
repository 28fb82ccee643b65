"""A place's sidecar: the JSON file that says where a recording's robot stands, how it is
oriented and how it labels (:class:`Place`, :class:`CombinedPlace`; the rules and keys are
those of :mod:`intent.places`), read and checked with errors that name the file and key."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..config import SHARED_DATA_DIR, WINDOW_S
from ..load import world_to_robot
from .errors import PlaceError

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
    window_s: float = WINDOW_S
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
