"""ROS 2 bags with ROS4HRI topics -> the track table (see :mod:`intent.schema`).

A ROS 2 bag is a folder holding ``metadata.yaml`` and the storage files (``.db3`` for the
sqlite3 plugin, ``.mcap``); it is read with the pure-Python ``rosbags`` package, no ROS needed.
The people come from the tf frames of REP 155 ("Conventions, Topics, Interfaces for Perception
in Human-Robot Interaction"):

* ``face_<faceID>`` (on ``/tf``, parent: the camera that saw it): origin at the sellion (between
  the eyes), **x axis out of the face**, z axis towards the scalp. Its origin gives the position
  and its x axis the head yaw.
* ``body_<bodyID>`` where a skeleton tracker publishes one: origin mid-hips, x axis out of the
  body, z up. Where present (at most ``max_tf_gap_s`` from the face sample), it gives the
  position (torso, over the feet) and ``torso_yaw``.
* the person owning a face / body: ``/humans/persons/<personID>/face_id`` and ``body_id``
  (``std_msgs/String``). A face no person claims is an anonymous track named after its frame.

Each face sample is expressed in the user's ``frame`` (default ``camera_link``, REP 103: x
forward, y left, z up) by chaining ``/tf_static`` and ``/tf`` transforms (a dynamic link is
taken at the sample nearest in time, up to ``max_tf_gap_s``), then projected on the floor plane:
``x, y`` are the origin's horizontal coordinates (metres) and a yaw is the direction of the
frame's x axis in the horizontal plane (radians, counter-clockwise from +x). ``frame`` must be
level (z up) for this projection to mean "on the floor".

Transforms the bag lacks can be supplied: :data:`DEFAULT_TRANSFORMS` holds the one the
ROS4HRI ``hri_engagement`` test published, ``camera_link -> camera_color_optical_frame`` with
rotation (x, y, z, w) = (-0.5, 0.5, -0.5, 0.5) (the optical-frame convention: z forward, x
right, y down). A supplied transform is used only for a child frame that has no parent in the
bag; the load report says which ones were used.
"""
from __future__ import annotations

import copy
import functools
import json
import logging
import math
from pathlib import Path

import pandas as pd

from .config import SHARED_DATA_DIR
from .schema import validate_tracks, wrap_angle
from .tf_tree import RosbagError, StaticTransform, Link, transform_matrix, TfTree, planar_pose

log = logging.getLogger("intent")

#: ``hri_msgs/msg/IdsList`` (not in the ROS 2 typestores of ``rosbags``): registered on read.
IDS_LIST_MSG = "std_msgs/Header header\nstring[] ids\n"
STORAGE_SUFFIXES = {"sqlite3": ".db3", "mcap": ".mcap"}
#: ROS4HRI engagement levels (``hri_msgs/EngagementLevel``).
ENGAGEMENT_LEVELS = {0: "UNKNOWN", 1: "DISENGAGED", 2: "ENGAGING", 3: "ENGAGED", 4: "DISENGAGING"}
ROS4HRI_ENGAGEMENT_DIR = SHARED_DATA_DIR / "ros4hri_engagement"
#: a face/body x axis closer than this to vertical (horizontal part < this, of a unit vector)
#: has no meaningful yaw: the sample is dropped and counted.
MIN_HORIZONTAL_AXIS = 0.2

#: What the ROS4HRI ``hri_engagement`` test published (see the module docstring).
DEFAULT_TRANSFORMS: tuple[StaticTransform, ...] = (
    StaticTransform("camera_link", "camera_color_optical_frame", (0.0, 0.0, 0.0),
                    (-0.5, 0.5, -0.5, 0.5)),
)


def _bag_dir(path) -> Path:
    """The bag folder for a folder, its metadata.yaml or one of its storage files."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such ROS 2 bag")
    bag = path if path.is_dir() else path.parent
    if not (bag / "metadata.yaml").is_file():
        storage = sorted(p.name for p in bag.iterdir() if p.suffix in (".db3", ".mcap"))
        raise RosbagError(
            f"{bag}: not a ROS 2 bag: no metadata.yaml in the folder (storage files found: "
            f"{storage or 'none'}). A ROS 2 bag is a folder with metadata.yaml and its .db3/.mcap "
            "files; if only the storage file is left, rebuild the metadata with "
            f"`ros2 bag reindex {bag}` (add `-s mcap` for .mcap files).")
    return bag


def _yaml_problem(exc: Exception) -> str:
    """What is wrong with a metadata.yaml, as a person reads it (line and column from 1, no
    reprs of the parser's objects)."""
    mark = getattr(exc, "problem_mark", None)
    if mark is not None:
        return f"{getattr(exc, 'problem', None) or 'invalid YAML'} at line {mark.line + 1}, column {mark.column + 1}"
    if isinstance(exc, UnicodeDecodeError):
        return f"byte offset {exc.start} is not UTF-8 text"
    if isinstance(exc, KeyError):
        return f"no key {exc.args[0]!r}"
    return "the document is not a mapping with that key"


def _check_metadata(bag: Path) -> dict:
    import yaml
    try:
        meta = yaml.safe_load((bag / "metadata.yaml").read_text())
        info = meta["rosbag2_bagfile_information"]
        if not isinstance(info, dict):
            raise TypeError
    except (yaml.YAMLError, KeyError, TypeError, UnicodeDecodeError) as exc:
        raise RosbagError(f"{bag}/metadata.yaml: not ROS 2 bag metadata ({_yaml_problem(exc)}): "
                          "expected a 'rosbag2_bagfile_information' mapping; rebuild it with "
                          f"`ros2 bag reindex {bag}`.") from exc
    storage = info.get("storage_identifier")
    if storage not in STORAGE_SUFFIXES:
        raise RosbagError(
            f"{bag}: storage '{storage}' is not supported (supported: "
            f"{sorted(STORAGE_SUFFIXES)}). Convert the bag with `ros2 bag convert` to sqlite3 "
            "or mcap storage.")
    return info


def _open_reader(bag: Path):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(IDS_LIST_MSG, "hri_msgs/msg/IdsList"))
    return AnyReader([bag], default_typestore=store)


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _owner(claims: dict[str, dict[str, int]], report_key: str, report: dict) -> dict[str, str]:
    """part id -> the person who claimed it most often (ties: first by name), counting parts
    claimed by more than one person."""
    out = {}
    for part, persons in claims.items():
        if not part:
            continue
        best = sorted(persons.items(), key=lambda kv: (-kv[1], kv[0]))
        out[part] = best[0][0]
        if len(best) > 1:
            report[report_key] = report.get(report_key, 0) + 1
    return out


def read_ros4hri_bag(path, frame: str = "camera_link", *,
                     transforms: tuple[StaticTransform, ...] | list = DEFAULT_TRANSFORMS,
                     max_tf_gap_s: float = 0.5, torso_from_head: bool = False) -> pd.DataFrame:
    """Read a ROS 2 bag with ROS4HRI tf frames into the track table.

    Parameters
    ----------
    path : the bag folder, its ``metadata.yaml`` or one of its ``.db3`` / ``.mcap`` files.
    frame : the robot frame the table is expressed in (a tf frame of the bag, or the parent
        of one of ``transforms``); must be level, x forward, y left, z up (REP 103).
    transforms : fixed transforms to add where the bag gives a child frame no parent
        (default: :data:`DEFAULT_TRANSFORMS`); ``()`` to use the bag's tf only.
    max_tf_gap_s : a dynamic tf link (or a body frame) is used at its sample nearest the face
        sample only if it is at most this far in time, seconds; else the sample is dropped
        (counted) or, for a body, the face gives the position.
    torso_from_head : where no body frame gives the torso, set ``torso_yaw = head_yaw``
        (for models whose features need a torso yaw; off by default: no invented data).

    Returns
    -------
    The track table, one row per face sample: ``track_id`` (the person id of
    ``/humans/persons/<id>/face_id``, or the face frame name for an anonymous face), ``t``
    (s since the bag start, from the face transform's header stamp), ``x, y`` (m), ``head_yaw``
    and, where body frames or ``torso_from_head`` give one, ``torso_yaw`` (rad); plus ``bag``
    (folder name) and ``person_id`` (the person id, "" for an anonymous face).
    ``.attrs["load_report"]`` counts samples read and dropped and lists the tf chain used.

    Raises
    ------
    RosbagError
        no metadata.yaml; unsupported storage; no ``/tf`` topic; no ``face_<id>`` frame;
        ``frame`` not in the bag's tf tree (lists the frames present); a face not connected
        to ``frame``; every sample dropped.
    """
    bag = _bag_dir(path)
    transforms = tuple(transforms)
    try:
        hash(transforms)
        hashable = True
    except TypeError:           # transforms with list fields: read without the cache
        hashable = False
    rows, report, t0 = (
        _face_rows_of_version(str(bag.resolve()), _bag_version(bag), frame, transforms,
                              float(max_tf_gap_s)) if hashable
        else _face_rows_of(bag, frame, transforms, max_tf_gap_s))
    out = _track_table(list(rows), bag, torso_from_head, copy.deepcopy(report))
    out.attrs["t0_unix_s"] = t0
    dropped = report["rows_tf_gap_dropped"] + report["rows_face_axis_vertical_dropped"]
    if dropped:
        log.warning("%s: dropped %d of %d face samples (%d: no tf link within %g s, %d: face "
                    "axis near vertical)", bag, dropped, report["face_samples"],
                    report["rows_tf_gap_dropped"], max_tf_gap_s,
                    report["rows_face_axis_vertical_dropped"])
    return out


def _bag_version(bag: Path) -> tuple:
    """What identifies the bag's contents: each file's name, modification time and size."""
    return tuple((f.name, f.stat().st_mtime_ns, f.stat().st_size)
                 for f in sorted(bag.iterdir()) if f.is_file())


@functools.lru_cache(maxsize=64)
def _face_rows_of_version(bag: str, version: tuple, frame: str, transforms: tuple,
                          max_tf_gap_s: float) -> tuple[tuple, dict, float]:
    """:func:`_face_rows_of`, kept per bag version and arguments: a process that reads a bag
    twice (report 07: without and with ``torso_from_head``, applied after) parses it once.
    The caller copies the report before it adds to it."""
    rows, report, t0 = _face_rows_of(Path(bag), frame, transforms, max_tf_gap_s)
    return tuple(rows), report, t0


def _face_rows_of(bag: Path, frame: str, transforms, max_tf_gap_s: float
                  ) -> tuple[list, dict, float]:
    """The bag's face rows (:func:`_face_rows`), its load report so far and its start time
    (s since the epoch)."""
    info = _check_metadata(bag)
    t0 = info["starting_time"]["nanoseconds_since_epoch"] * 1e-9
    tree = TfTree(str(bag))
    report: dict = {"bag": bag.name, "frame": frame}
    face_claims, body_claims = _read_tf_and_ids(bag, tree)
    faces = _complete_tree(tree, bag, frame, transforms, report)
    face_owner = _owner(face_claims, "faces_claimed_by_several_persons", report)
    body_owner = _owner(body_claims, "bodies_claimed_by_several_persons", report)
    person_body = {}
    for body_id, person in body_owner.items():
        if f"body_{body_id}" in tree.links:
            person_body.setdefault(person, f"body_{body_id}")
    rows = _face_rows(tree, faces, frame, face_owner, person_body, max_tf_gap_s, t0, report)
    if not rows:
        raise RosbagError(f"{bag}: every face sample was dropped ({report}); check the tf "
                          f"links to '{frame}' are recorded, or raise max_tf_gap_s.")
    report["body_frames_without_face"] = sorted(
        set(f for f in tree.links if f.startswith("body_")) - set(person_body.values()))
    return rows, report, t0


def _read_tf_and_ids(bag: Path, tree: "TfTree") -> tuple[dict, dict]:
    """Every /tf and /tf_static transform into ``tree``; per face (body) id the persons that
    claim it on ``/humans/persons/<id>/face_id`` (``body_id``), with message counts."""
    from rosbags.highlevel import AnyReaderError

    face_claims: dict[str, dict[str, int]] = {}
    body_claims: dict[str, dict[str, int]] = {}
    try:
        with _open_reader(bag) as reader:
            topics = {c.topic: c for c in reader.connections}
            if "/tf" not in topics:
                raise RosbagError(
                    f"{bag}: no /tf topic (topics: {sorted(topics)}). The face and body poses "
                    "of ROS4HRI (REP 155) are tf frames: record /tf and /tf_static with the "
                    "/humans/ topics (`ros2 bag record /tf /tf_static /humans/...`).")
            wanted = [c for c in reader.connections
                      if c.topic in ("/tf", "/tf_static")
                      or (c.topic.startswith("/humans/persons/")
                          and c.topic.rsplit("/", 1)[-1] in ("face_id", "body_id")
                          and c.msgtype == "std_msgs/msg/String")]
            for conn, _, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic in ("/tf", "/tf_static"):
                    for tr in msg.transforms:
                        v, q = tr.transform.translation, tr.transform.rotation
                        tree.add(tr.header.frame_id, tr.child_frame_id, _stamp(tr.header),
                                 transform_matrix((v.x, v.y, v.z), (q.x, q.y, q.z, q.w)),
                                 conn.topic == "/tf_static")
                else:
                    person, kind = conn.topic.split("/")[3], conn.topic.rsplit("/", 1)[-1]
                    claims = face_claims if kind == "face_id" else body_claims
                    d = claims.setdefault(msg.data, {})
                    d[person] = d.get(person, 0) + 1
    except AnyReaderError as exc:
        raise RosbagError(f"{bag}: the rosbags reader cannot read this bag: {exc}. Check the "
                          "storage files listed in metadata.yaml are complete.") from exc
    return face_claims, body_claims


def _complete_tree(tree: "TfTree", bag: Path, frame: str, transforms, report: dict) -> list:
    """Finish the tf links, add the default transforms where a child has no parent, check the
    target frame; returns the face frames (``face_<id>``)."""
    for lk in tree.links.values():
        lk.finish()
    faces = sorted(f for f in tree.links if f.startswith("face_"))
    if not faces:
        raise RosbagError(
            f"{bag}: no face frames (face_<id>) on /tf; child frames present: "
            f"{sorted(tree.links)}. Record the bag with a REP 155 head-pose estimator running "
            "(e.g. ROS4HRI hri_face_detect), which publishes one face_<faceID> frame per face.")
    used = []
    for st in transforms:
        if st.child not in tree.links:
            tree.links[st.child] = Link(st.parent, st.matrix(), "default")
            used.append(f"{st.parent} -> {st.child}")
    report["default_transforms_used"] = used
    if frame not in tree.frames():
        raise RosbagError(
            f"{bag}: unknown target frame '{frame}'; frames in the tf tree: "
            f"{sorted(tree.frames())}. Pass frame= one of them (a level, x-forward, z-up robot "
            "frame such as camera_link or base_link).")
    if tree.conflicts:
        report["tf_parent_conflicts"] = {c: [tree.links[c].parent, *p]
                                         for c, p in tree.conflicts.items()}
        log.warning("%s: frames with two parents in tf (kept the first listed): %s", bag,
                    report["tf_parent_conflicts"])
    return faces


def _face_rows(tree: "TfTree", faces: list, frame: str, face_owner: dict, person_body: dict,
               max_tf_gap_s: float, t0: float, report: dict) -> list[tuple]:
    """One row per usable face sample: (track, t s, x m, y m, torso yaw, head yaw rad,
    person); the position and torso from the person's body frame where it is level. Samples
    without a tf link within ``max_tf_gap_s`` or with a near-vertical face axis are counted
    in ``report`` and dropped."""
    report.update(face_frames=len(faces), face_samples=0, rows_tf_gap_dropped=0,
                  rows_face_axis_vertical_dropped=0, rows_with_body=0, rows_same_time_dropped=0,
                  faces_anonymous=0, tf_chains={})
    rows = []
    for face in faces:
        person = face_owner.get(face[len("face_"):], "")
        report["faces_anonymous"] += person == ""
        body = person_body.get(person)
        report["tf_chains"][face] = " <- ".join(tree.chain(face))
        link = tree.links[face]
        for stamp, m_face in zip(link.stamps, link.mats):
            report["face_samples"] += 1
            parent_t = tree.lookup(frame, link.parent, stamp, max_tf_gap_s)
            if parent_t is None:
                report["rows_tf_gap_dropped"] += 1
                continue
            x, y, head, horiz = planar_pose(parent_t @ m_face)
            if horiz < MIN_HORIZONTAL_AXIS:
                report["rows_face_axis_vertical_dropped"] += 1
                continue
            torso = math.nan
            if body is not None:
                m_body = tree.lookup(frame, body, stamp, max_tf_gap_s)
                if m_body is not None:
                    bx, by, byaw, bh = planar_pose(m_body)
                    if bh >= MIN_HORIZONTAL_AXIS:
                        x, y, torso = bx, by, byaw
                        report["rows_with_body"] += 1
            rows.append((person or face, stamp - t0, x, y, torso, head, person))
    return rows


def _track_table(rows: list, bag: Path, torso_from_head: bool, report: dict) -> pd.DataFrame:
    """The validated track table of the face rows (one sample per person and instant: the
    first face's; counted), with the load report in ``attrs``."""
    df = pd.DataFrame(rows, columns=["track_id", "t", "x", "y", "torso_yaw", "head_yaw",
                                     "person_id"])
    if torso_from_head:
        df["torso_yaw"] = df["torso_yaw"].fillna(df["head_yaw"])
    if df["torso_yaw"].isna().all():
        df = df.drop(columns="torso_yaw")
    df.insert(0, "bag", bag.name)
    # one person seen through two faces at the same instant: keep the first face's sample.
    same_t = df.duplicated(subset=["track_id", "t"], keep="first")
    report["rows_same_time_dropped"] = int(same_t.sum())
    df = df.loc[~same_t]
    out = validate_tracks(df, source=str(bag), frame_ordered=True)   # tf: time-ordered
    out["head_yaw"] = wrap_angle(out["head_yaw"].to_numpy())
    out.attrs["load_report"] = {**report, **out.attrs["load_report"]}
    return out


def is_ros2_bag(path) -> bool:
    """True for a folder holding metadata.yaml or .db3/.mcap files, a metadata.yaml, or a
    .db3/.mcap file (a bag missing its metadata is then refused with the fix)."""
    path = Path(path)
    if path.is_dir():
        return (path / "metadata.yaml").is_file() or any(
            p.suffix.lower() in (".db3", ".mcap") for p in path.iterdir())
    return path.name == "metadata.yaml" or path.suffix.lower() in (".db3", ".mcap")


# ---------------------------------------------------------------------------------------------
# The ROS4HRI engagement recordings (../shared/data/ros4hri_engagement)
# ---------------------------------------------------------------------------------------------

def ros4hri_expected_levels(data_dir=ROS4HRI_ENGAGEMENT_DIR) -> pd.DataFrame:
    """``list_of_bags.json`` as a table: one row per (bag, person_id) with the engagement level
    the ROS4HRI test expected at the end (3 = ENGAGED, 1 = DISENGAGED)."""
    path = Path(data_dir) / "list_of_bags.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no list_of_bags.json (ROS4HRI engagement test data)")
    doc = json.loads(path.read_text())
    rows = []
    for group, by_state in doc.items():
        for state, entry in by_state.items():
            level = int(entry["expected_result"])
            for bag, persons in zip(entry["rosbag"], entry["person_id"], strict=True):
                for person in ([persons] if isinstance(persons, str) else persons):
                    rows.append({"bag": Path(bag).stem, "person_id": person, "group": group,
                                 "expected_level": level,
                                 "expected": ENGAGEMENT_LEVELS.get(level, str(level))})
    return pd.DataFrame(rows)


__all__ = ["RosbagError", "StaticTransform", "DEFAULT_TRANSFORMS", "read_ros4hri_bag",
           "is_ros2_bag", "planar_pose", "ros4hri_expected_levels", "ENGAGEMENT_LEVELS",
           "ROS4HRI_ENGAGEMENT_DIR"]
