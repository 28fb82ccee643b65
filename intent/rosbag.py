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

import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .config import SHARED_DATA_DIR
from .schema import TrackTableError, validate_tracks, wrap_angle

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


class RosbagError(TrackTableError):
    """A ROS 2 bag cannot be turned into a track table; the message names the bag and the fix."""


@dataclass(frozen=True)
class StaticTransform:
    """A fixed transform ``parent -> child`` (as on ``/tf_static``).

    translation_m : (x, y, z) of the child origin in the parent frame, metres.
    rotation_xyzw : unit quaternion (x, y, z, w) of the child axes in the parent frame.
    """

    parent: str
    child: str
    translation_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def matrix(self) -> np.ndarray:
        return _matrix(self.translation_m, self.rotation_xyzw)


#: What the ROS4HRI ``hri_engagement`` test published (see the module docstring).
DEFAULT_TRANSFORMS: tuple[StaticTransform, ...] = (
    StaticTransform("camera_link", "camera_color_optical_frame", (0.0, 0.0, 0.0),
                    (-0.5, 0.5, -0.5, 0.5)),
)


def _matrix(t, q) -> np.ndarray:
    """4x4 homogeneous transform from a translation (m) and a quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0:
        raise ValueError(f"zero quaternion {q}")
    x, y, z, w = x / n, y / n, z / n, w / n
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    m[:3, 3] = [float(v) for v in t]
    return m


def _inverse(m: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -m[:3, :3].T @ m[:3, 3]
    return out


def planar_pose(m: np.ndarray) -> tuple[float, float, float, float]:
    """``(x, y, yaw, horizontal)`` of a frame given as a 4x4 transform in a z-up frame:
    origin projected on the floor (m), direction of its x axis in the floor plane (rad, CCW
    from +x) and the length of that axis' horizontal part (1 = level, 0 = vertical)."""
    ax = m[:3, 0]
    return float(m[0, 3]), float(m[1, 3]), math.atan2(ax[1], ax[0]), math.hypot(ax[0], ax[1])


class _Link:
    """One tf edge parent -> child: static (one matrix) or dynamic (stamped matrices)."""

    def __init__(self, parent: str, static: np.ndarray | None = None, origin: str = "/tf"):
        self.parent = parent
        self.origin = origin                    # "/tf", "/tf_static" or "default"
        self.static = static
        self.stamps: list[float] = []
        self.mats: list[np.ndarray] = []

    def finish(self):
        if self.static is None:
            order = np.argsort(self.stamps, kind="stable")
            self.stamps = np.asarray(self.stamps, dtype=float)[order]
            self.mats = [self.mats[i] for i in order]

    def at(self, t: float, max_gap_s: float) -> np.ndarray | None:
        """The transform at time ``t`` (s): nearest dynamic sample, None if it is farther
        than ``max_gap_s``."""
        if self.static is not None:
            return self.static
        i = int(np.searchsorted(self.stamps, t))
        best = None
        for j in (i - 1, i):
            if 0 <= j < len(self.stamps) and (best is None or abs(self.stamps[j] - t)
                                              < abs(self.stamps[best] - t)):
                best = j
        if best is None or abs(self.stamps[best] - t) > max_gap_s:
            return None
        return self.mats[best]


class _TfTree:
    """The tf tree of a bag: each child frame with one parent link."""

    def __init__(self, bag: str):
        self.bag = bag
        self.links: dict[str, _Link] = {}
        self.conflicts: dict[str, list[str]] = {}

    def add(self, parent: str, child: str, stamp: float, m: np.ndarray, static: bool):
        link = self.links.get(child)
        if link is not None and link.parent != parent:
            # tf allows one parent per frame; keep the static one (the sensor's calibration),
            # else the first seen, and report the other.
            if static and link.origin != "/tf_static":
                self.conflicts.setdefault(child, []).append(link.parent)
                link = None
                self.links.pop(child)
            else:
                if parent not in self.conflicts.setdefault(child, []):
                    self.conflicts[child].append(parent)
                return
        if link is None:
            link = _Link(parent, m if static else None, "/tf_static" if static else "/tf")
            self.links[child] = link
        if not static:
            link.stamps.append(stamp)
            link.mats.append(m)

    def frames(self) -> set[str]:
        return set(self.links) | {lk.parent for lk in self.links.values()}

    def chain(self, frame: str) -> list[str]:
        """``frame``, its parent, ..., the root."""
        out = [frame]
        while out[-1] in self.links:
            nxt = self.links[out[-1]].parent
            if nxt in out:
                raise RosbagError(f"{self.bag}: the tf tree has a loop through {out + [nxt]}; "
                                  "a frame must have one parent. Fix the recording's tf.")
            out.append(nxt)
        return out

    def _to_ancestor(self, chain: list[str], ancestor: str, t: float,
                     max_gap_s: float) -> np.ndarray | None:
        """``ancestor_T_chain[0]`` at time t, None where a dynamic link has no sample near t."""
        out = np.eye(4)
        for f in chain[:chain.index(ancestor)]:
            m = self.links[f].at(t, max_gap_s)
            if m is None:
                return None
            out = m @ out
        return out

    def lookup(self, target: str, source: str, t: float, max_gap_s: float) -> np.ndarray | None:
        """``target_T_source`` at time t (None where a dynamic link has no sample near t)."""
        up_s, up_t = self.chain(source), self.chain(target)
        common = next((f for f in up_s if f in up_t), None)
        if common is None:
            raise RosbagError(self._not_connected(target, source))
        root_s = self._to_ancestor(up_s, common, t, max_gap_s)
        root_t = self._to_ancestor(up_t, common, t, max_gap_s)
        if root_s is None or root_t is None:
            return None
        return _inverse(root_t) @ root_s

    def _not_connected(self, target: str, source: str) -> str:
        return (f"{self.bag}: frame '{target}' is not connected to '{source}' by /tf or "
                f"/tf_static (chain of '{source}': {' <- '.join(self.chain(source))}; of "
                f"'{target}': {' <- '.join(self.chain(target))}). Pass the missing link as "
                "transforms=[intent.rosbag.StaticTransform(parent, child, translation_m, "
                "rotation_xyzw)] or choose a frame of the same tree.")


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


def _check_metadata(bag: Path) -> dict:
    import yaml
    try:
        meta = yaml.safe_load((bag / "metadata.yaml").read_text())
        info = meta["rosbag2_bagfile_information"]
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        raise RosbagError(f"{bag}/metadata.yaml: not ROS 2 bag metadata ({exc!r}): expected "
                          "a 'rosbag2_bagfile_information' mapping; rebuild it with "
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
    info = _check_metadata(bag)
    t0 = info["starting_time"]["nanoseconds_since_epoch"] * 1e-9
    from rosbags.highlevel import AnyReaderError
    tree = _TfTree(str(bag))
    face_claims: dict[str, dict[str, int]] = {}
    body_claims: dict[str, dict[str, int]] = {}
    report: dict = {"bag": bag.name, "frame": frame}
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
                                 _matrix((v.x, v.y, v.z), (q.x, q.y, q.z, q.w)),
                                 conn.topic == "/tf_static")
                else:
                    person, kind = conn.topic.split("/")[3], conn.topic.rsplit("/", 1)[-1]
                    claims = face_claims if kind == "face_id" else body_claims
                    d = claims.setdefault(msg.data, {})
                    d[person] = d.get(person, 0) + 1
    except AnyReaderError as exc:
        raise RosbagError(f"{bag}: the rosbags reader cannot read this bag: {exc}. Check the "
                          "storage files listed in metadata.yaml are complete.") from exc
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
            tree.links[st.child] = _Link(st.parent, st.matrix(), "default")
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
    face_owner = _owner(face_claims, "faces_claimed_by_several_persons", report)
    body_owner = _owner(body_claims, "bodies_claimed_by_several_persons", report)
    person_body = {}
    for body_id, person in body_owner.items():
        if f"body_{body_id}" in tree.links:
            person_body.setdefault(person, f"body_{body_id}")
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
    if not rows:
        raise RosbagError(f"{bag}: every face sample was dropped ({report}); check the tf "
                          f"links to '{frame}' are recorded, or raise max_tf_gap_s.")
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
    report["body_frames_without_face"] = sorted(
        set(f for f in tree.links if f.startswith("body_")) - set(person_body.values()))
    out = validate_tracks(df, source=str(bag))
    out["head_yaw"] = wrap_angle(out["head_yaw"].to_numpy())
    out.attrs["load_report"] = {**report, **out.attrs["load_report"]}
    out.attrs["t0_unix_s"] = t0
    dropped = report["rows_tf_gap_dropped"] + report["rows_face_axis_vertical_dropped"]
    if dropped:
        log.warning("%s: dropped %d of %d face samples (%d: no tf link within %g s, %d: face "
                    "axis near vertical)", bag, dropped, report["face_samples"],
                    report["rows_tf_gap_dropped"], max_tf_gap_s,
                    report["rows_face_axis_vertical_dropped"])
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


def ros4hri_engagement_table(data_dir=ROS4HRI_ENGAGEMENT_DIR, frame: str = "camera_link", *,
                             max_distance_m: float = 4.0,
                             field_of_view_deg: float = 60.0) -> pd.DataFrame:
    """Per bag and person: the ROS4HRI expected level beside our engagement baseline.

    Reads every bag folder of ``data_dir`` with :func:`read_ros4hri_bag` and scores every
    sample with :func:`intent.models.engagement_score` (Webb-Lemaignan visual social
    engagement, from x, y, head_yaw). Columns: ``bag, person_id, expected_level, expected``
    (from ``list_of_bags.json``; NaN/"" for a person it does not list), ``mean_score,
    max_score, final_score`` (mean over the last second), ``n_frames``, ``duration_s``,
    ``mean_distance_m``.
    """
    from .models import engagement_score
    data_dir = Path(data_dir)
    expected = ros4hri_expected_levels(data_dir).set_index(["bag", "person_id"])
    rows = []
    for bag in sorted(p for p in data_dir.iterdir() if is_ros2_bag(p)):
        df = read_ros4hri_bag(bag, frame)
        df["score"] = engagement_score(df["x"], df["y"], df["head_yaw"],
                                       max_distance_m=max_distance_m,
                                       field_of_view_rad=math.radians(field_of_view_deg))
        for tid, g in df.groupby("track_id", sort=True):
            key = (bag.name, g["person_id"].iloc[0])
            exp = expected.loc[key] if key in expected.index else None
            last = g[g["t"] >= g["t"].max() - 1.0]
            rows.append({
                "bag": bag.name, "person_id": key[1] or tid,
                "expected_level": exp["expected_level"] if exp is not None else np.nan,
                "expected": exp["expected"] if exp is not None else "",
                "mean_score": float(g["score"].mean()), "max_score": float(g["score"].max()),
                "final_score": float(last["score"].mean()), "n_frames": int(len(g)),
                "duration_s": float(g["t"].max() - g["t"].min()),
                "mean_distance_m": float(np.hypot(g["x"], g["y"]).mean()),
            })
    return pd.DataFrame(rows)


def ros4hri_model_table(model, data_dir=ROS4HRI_ENGAGEMENT_DIR, frame: str = "camera_link",
                        ) -> pd.DataFrame:
    """Per bag and person: the ROS4HRI expected level beside a TRAINED model's probabilities.

    ``model`` is a `ModelBundle` or model file. Every bag is read with
    :func:`read_ros4hri_bag` (``torso_from_head=True`` when the model's features need a torso
    yaw, since these bags hold no body frames) and replayed frame by frame through
    `intent.online.IntentionPredictor` (its sequences, its calibration). Columns: ``bag,
    person_id, expected_level, expected, mean_proba, max_proba, final_proba`` (mean over the
    last second), ``n_steps`` (model steps; 0 when the person never came within the social
    radius: then the probabilities are NaN, counted, never dropped).
    """
    from .models.bundle import load_model
    from .online import IntentionPredictor, replay

    bundle = model if hasattr(model, "feature_set") else load_model(model)
    data_dir = Path(data_dir)
    expected = ros4hri_expected_levels(data_dir).set_index(["bag", "person_id"])
    rows = []
    for bag in sorted(p for p in data_dir.iterdir() if is_ros2_bag(p)):
        df = read_ros4hri_bag(bag, frame, torso_from_head="torso_yaw" in bundle.needs)
        bundle.check_data(df, source=f"bag {bag.name}")
        frames, _ = replay(df, IntentionPredictor(bundle))
        for tid, g in df.groupby("track_id", sort=True):
            key = (bag.name, g["person_id"].iloc[0])
            exp = expected.loc[key] if key in expected.index else None
            f = frames[frames["track_id"].astype(str) == str(tid)]
            last = f[f["t"] >= f["t"].max() - 1.0] if len(f) else f
            rows.append({
                "bag": bag.name, "person_id": key[1] or tid,
                "expected_level": exp["expected_level"] if exp is not None else np.nan,
                "expected": exp["expected"] if exp is not None else "",
                "mean_proba": float(f["probability"].mean()) if len(f) else np.nan,
                "max_proba": float(f["probability"].max()) if len(f) else np.nan,
                "final_proba": float(last["probability"].mean()) if len(f) else np.nan,
                "n_steps": int(len(f)),
            })
    return pd.DataFrame(rows)


def ros4hri_ranking_auroc(table: pd.DataFrame, score: str = "mean_score") -> float:
    """AUROC of ``score`` ranking ENGAGED (level 3) above DISENGAGED (level 1) persons of
    :func:`ros4hri_engagement_table` (persons with another or no expected level left out)."""
    from .evaluate import auroc
    t = table[table["expected_level"].isin([1, 3])]
    return auroc((t["expected_level"] == 3).astype(int), t[score])


__all__ = ["RosbagError", "StaticTransform", "DEFAULT_TRANSFORMS", "read_ros4hri_bag",
           "is_ros2_bag", "planar_pose", "ros4hri_expected_levels", "ros4hri_engagement_table",
           "ros4hri_ranking_auroc", "ros4hri_model_table", "ENGAGEMENT_LEVELS", "ROS4HRI_ENGAGEMENT_DIR"]
