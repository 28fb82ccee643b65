"""Loaders: recordings on disk -> the track table (see :mod:`intent.schema`).

Supported formats, chosen by file suffix:

* ``.csv`` / ``.parquet``: a track table as written by :func:`write_tracks`.
* ``.json``: the Azure Kinect Body Tracking SDK ``offline_processor`` output, mapped to the
  robot frame with a :class:`SensorPose`.
* UCY / ETH ``obsmat.txt`` annotations via :func:`read_ucy` (positions only).
* ROS 2 bags with ROS4HRI (REP 155) tf frames: a folder holding ``metadata.yaml``, or that
  file, or one of its ``.db3`` / ``.mcap`` files; see :mod:`intent.rosbag`.
"""
from __future__ import annotations

import functools

import json
import logging
from itertools import chain
from pathlib import Path

import numpy as np
import pandas as pd

from .rosbag import is_ros2_bag, read_ros4hri_bag
from .schema import (J, KINECT_JOINTS, N_KINECT_JOINTS, TIME_UNITS, SensorPose,
                     TrackTableError, _id_text, id_kind, separator_hint, validate_tracks,
                     wrap_angle)

log = logging.getLogger("intent")

def _planar_yaw_from_left(left_xy: np.ndarray) -> np.ndarray:
    """Facing direction (rad) of a body whose left-pointing vector is ``left_xy`` (..., 2):
    the facing is the left vector turned 90 degrees clockwise."""
    return np.arctan2(-left_xy[..., 0], left_xy[..., 1])


def skeleton_to_pose(joints_robot_m: np.ndarray) -> dict[str, np.ndarray]:
    """Planar pose from 32-joint skeletons already in the robot frame.

    ``joints_robot_m`` is (n, 32, 3) in metres (x forward, y left, z up). Returns arrays
    ``x, y`` (m) and ``torso_yaw, head_yaw`` (rad):

    * position: mean of PELVIS and SPINE_NAVEL projected on the floor (drop z). These two
      joints are the most stable of the Kinect skeleton (they move least with arm gestures and
      head turns) and sit over the feet of a standing person.
    * torso yaw: perpendicular of the shoulder line (SHOULDER_RIGHT -> SHOULDER_LEFT) plus the
      hip line (HIP_RIGHT -> HIP_LEFT) at half weight: the chest direction, steadied by the
      hips where the shoulders are noisy. A left/right swap of the tracker flips it by 180
      degrees, as on a real Kinect.
    * head yaw: perpendicular of the ear line (EAR_RIGHT -> EAR_LEFT) plus the direction from
      the mid-ear point to the NOSE: ears give the head's axis, the nose resolves front/back.
    """
    P = np.asarray(joints_robot_m, dtype=float)
    xy = 0.5 * (P[:, J["PELVIS"], :2] + P[:, J["SPINE_NAVEL"], :2])
    left_torso = (P[:, J["SHOULDER_LEFT"], :2] - P[:, J["SHOULDER_RIGHT"], :2]) + 0.5 * (
        P[:, J["HIP_LEFT"], :2] - P[:, J["HIP_RIGHT"], :2])
    torso = _planar_yaw_from_left(left_torso)
    ear_left = P[:, J["EAR_LEFT"], :2] - P[:, J["EAR_RIGHT"], :2]
    ear_dir = np.column_stack([ear_left[:, 1], -ear_left[:, 0]])
    ear_dir /= np.maximum(np.linalg.norm(ear_dir, axis=1, keepdims=True), 1e-9)
    nose = P[:, J["NOSE"], :2] - 0.5 * (P[:, J["EAR_LEFT"], :2] + P[:, J["EAR_RIGHT"], :2])
    nose /= np.maximum(np.linalg.norm(nose, axis=1, keepdims=True), 1e-9)
    head_vec = ear_dir + nose
    head = np.arctan2(head_vec[:, 1], head_vec[:, 0])
    return {"x": xy[:, 0], "y": xy[:, 1], "torso_yaw": wrap_angle(torso),
            "head_yaw": wrap_angle(head)}


def _kinect_error(path, where: str, what: str) -> TrackTableError:
    return TrackTableError(
        f"{path}: not Azure Kinect offline_processor JSON: {what} at {where}. Expected "
        "top-level 'frames', each with 'timestamp_usec', 'frame_id', 'bodies'; each body "
        "'body_id' and 'joint_positions' (32 x [x, y, z] mm, depth camera frame).")


#: nearest distance (mm) at which the Azure Kinect depth camera measures (wide field of view,
#: 0.25 m; Azure Kinect DK hardware specification, "Depth camera supported operating modes"):
#: joints whose median distance from the camera is below it are not millimetres
KINECT_MIN_RANGE_MM = 250.0


def _kinect_number(path, where: str, value, what: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise _kinect_error(path, where, f"{what} is {value!r}, not a number") from None
    if not np.isfinite(out):
        raise _kinect_error(path, where, f"{what} is {value!r}, not a finite number")
    return out


def _kinect_joint_problem(value) -> str:
    """What keeps ``joint_positions`` from being 32 x [x, y, z] numbers: the first joint that
    is not a list of 3 numbers, by index."""
    if not isinstance(value, list):
        return f"it is {type(value).__name__}, not a list of 32 joints"
    for i, j in enumerate(value):
        if not isinstance(j, list):
            return f"joint {i} is {type(j).__name__} {j!r:.30}, not [x, y, z]"
        if len(j) != 3:
            return f"joint {i} has {len(j)} values, not 3 ([x, y, z] in mm)"
        bad = next((v for v in j if isinstance(v, (str, bool)) or not isinstance(v, (int, float))), None)
        if bad is not None:
            return f"joint {i} holds {bad!r} ({type(bad).__name__}), not a number"
    return "its values are not numbers"


def _holds_text_or_bool(value: list) -> bool:
    """Whether a joint list holds a JSON string or boolean (numpy would read "1" or true as a
    number): the set of the values' types, built in C (half the time of a loop over the 96
    values, which was most of reading a body)."""
    if set(map(type, value)) == {list}:
        kinds = set(map(type, chain.from_iterable(value)))
    else:
        kinds = set(map(type, chain.from_iterable(r if isinstance(r, list) else (r,)
                                                  for r in value)))
    return bool(kinds & {str, bool})


def _kinect_joints(path, where: str, value) -> np.ndarray:
    """One body's ``joint_positions`` as a (32, 3) float array, or the error naming it."""
    try:
        jp = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise _kinect_error(path, where, _kinect_joint_problem(value)) from None
    if _holds_text_or_bool(value):                                   # "1" would pass numpy
        raise _kinect_error(path, where, _kinect_joint_problem(value))
    if jp.shape != (N_KINECT_JOINTS, 3):
        raise _kinect_error(path, where, f"shape {jp.shape}, expected (32, 3)")
    if not np.isfinite(jp).all():
        raise _kinect_error(path, where, "a joint coordinate is not finite")
    return jp


def _kinect_bodies(path, frames: list):
    """``(body ids, times in s, joints (n, 32, 3) mm)`` of every body of every frame, each
    frame and body checked to be the object the format says."""
    ids, ts, joints = [], [], []
    for fi, frame in enumerate(frames):
        where = f"frames[{fi}]"
        if not isinstance(frame, dict):
            raise _kinect_error(path, where, f"a frame is {type(frame).__name__} {frame!r:.40}, "
                                "not an object")
        for key in ("timestamp_usec", "bodies"):
            if key not in frame:
                raise _kinect_error(path, where, f"missing key '{key}'")
        t = _kinect_number(path, where, frame["timestamp_usec"], "'timestamp_usec'") * 1e-6
        if not isinstance(frame["bodies"], list):
            raise _kinect_error(path, where, "'bodies' is not a list")
        for bi, body in enumerate(frame["bodies"]):
            bwhere = f"{where}.bodies[{bi}]"
            if not isinstance(body, dict):
                raise _kinect_error(path, bwhere, f"a body is {type(body).__name__}, not an object")
            for key in ("body_id", "joint_positions"):
                if key not in body:
                    raise _kinect_error(path, bwhere, f"missing key '{key}'")
            joints.append(_kinect_joints(path, bwhere + ".joint_positions",
                                         body["joint_positions"]))
            ids.append(body["body_id"])
            ts.append(t)
    return ids, ts, joints


def read_kinect_json(path, sensor_pose: SensorPose) -> pd.DataFrame:
    """Read Azure Kinect Body Tracking JSON into the track table (robot frame).

    ``joint_positions`` are millimetres in the depth camera frame; ``sensor_pose`` says where
    the camera sits in the robot frame. See :func:`skeleton_to_pose` for which joints give
    position, torso yaw and head yaw. ``t`` is ``timestamp_usec * 1e-6`` seconds. Joints
    whose median distance from the camera is below the camera's nearest range
    (:data:`KINECT_MIN_RANGE_MM`) are refused: they are metres, not the format's millimetres.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise TrackTableError(f"{path}: invalid JSON ({exc}); is the file complete?") from exc
    except UnicodeDecodeError as exc:
        raise TrackTableError(f"{path}: not a text JSON file (byte offset {exc.start} is not "
                              "UTF-8): is it another format renamed .json?") from exc
    if not isinstance(doc, dict) or "frames" not in doc:
        raise _kinect_error(path, "top level", "missing key 'frames'")
    frames = doc["frames"]
    if not isinstance(frames, list):
        raise _kinect_error(path, "frames", "'frames' is not a list")
    ids, ts, joints = _kinect_bodies(path, frames)
    if not joints:
        raise TrackTableError(f"{path}: the Kinect recording has {len(frames)} frames but no "
                              "bodies; nothing to load.")
    mm = np.stack(joints)
    depth = float(np.median(np.linalg.norm(mm, axis=2)))
    if depth < KINECT_MIN_RANGE_MM:
        raise TrackTableError(
            f"{path}: joint_positions lie {depth:.3f} from the camera (median, in the file's unit): the Azure Kinect "
            f"measures no nearer than {KINECT_MIN_RANGE_MM:g} mm, so these look like metres. "
            "The offline_processor format is millimetres: multiply every joint_positions "
            "value by 1000.")
    cam = mm * 1e-3                                  # mm -> m
    robot = sensor_pose.camera_to_robot(cam)
    pose = skeleton_to_pose(robot)
    df = pd.DataFrame({"track_id": np.asarray(ids), "t": np.asarray(ts), **pose})
    # frame-ordered by nature: the re-sort into (track, time) is counted, not announced
    return validate_tracks(df, source=str(path), frame_ordered=True)


def read_csv_file(path) -> pd.DataFrame:
    """``pandas.read_csv(path)``, its failures as a `TrackTableError` naming the file: empty,
    binary (another format renamed .csv), or not well-formed."""
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError as exc:
        raise TrackTableError(f"{path}: the CSV file has no header or rows") from exc
    except UnicodeDecodeError as exc:
        raise TrackTableError(
            f"{path}: not a text CSV (byte {exc.object[exc.start:exc.start + 1]!r} at "
            f"offset {exc.start} is not UTF-8 text): is it another format renamed .csv "
            "(Parquet: rename it .parquet; a spreadsheet: export it as CSV)?") from exc
    except pd.errors.ParserError as exc:
        raise TrackTableError(f"{path}: not a well-formed CSV ({exc}); every line needs "
                              "the header's columns, comma-separated") from exc


def read_tracks(path, *, sensor_pose: SensorPose | None = None,
                frame: str = "camera_link") -> pd.DataFrame:
    """Read a recording into the track table (see :mod:`intent.schema`).

    ``.csv`` and ``.parquet`` hold the track table itself (metres, seconds, radians, robot
    frame); ``.json`` is Azure Kinect Body Tracking output and needs ``sensor_pose``; a ROS 2
    bag (folder with ``metadata.yaml``, that file, or a ``.db3`` / ``.mcap`` file) is read with
    :func:`intent.rosbag.read_ros4hri_bag` in the tf frame ``frame`` (ROS 2 bags only).
    The result has ``.attrs["load_report"]`` counting what was sorted or dropped.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such recording")
    if is_ros2_bag(path):
        return read_ros4hri_bag(path, frame)
    if path.is_dir():
        raise TrackTableError(f"{path}: a folder without metadata.yaml is not a recording; "
                              "pass a track table file, a Kinect JSON or a ROS 2 bag folder")
    if path.stat().st_size == 0:
        raise TrackTableError(f"{path}: the file is empty (0 bytes)")
    suffix = path.suffix.lower()
    if suffix == ".json":
        if sensor_pose is None:
            raise TrackTableError(
                f"{path}: Kinect JSON needs sensor_pose=intent.SensorPose(height_m=..., "
                "pitch_rad=...) to map skeletons from the camera to the robot frame")
        return read_kinect_json(path, sensor_pose)
    if suffix == ".csv":
        # line 1 is the header; a whole recording must show someone at two times
        return validate_tracks(read_csv_file(path), source=str(path), line_offset=2,
                               recording=True)
    if suffix in (".parquet", ".pq"):
        return validate_tracks(pd.read_parquet(path), source=str(path), recording=True)
    ucy = (" UCY / ETH obsmat.txt annotations: read them with intent.read_ucy(path, "
           "origin_xy=...) and save the table with intent.write_tracks(df, 'rec.csv')."
           if suffix in (".txt", ".vsp") else "")
    raise TrackTableError(f"{path}: unknown format '{suffix}'; use .csv, .parquet "
                          "(a track table), .json (Azure Kinect body tracking) or a ROS 2 "
                          "bag folder (metadata.yaml + .db3/.mcap)." + ucy)


#: events this many seconds outside a recording's time span still count as on its clock (an
#: interaction is matched up to `label_by_events`'s max_delay_s, 1 s, after a track ends)
EVENT_CLOCK_SLACK_S = 2.0


def _event_ids(ev: pd.DataFrame, tracks: pd.DataFrame, path) -> pd.Series:
    """The events' ``track_id`` in the dtype of the recording's (ids written as "3" for a
    recording whose ids are the integer 3 are the same person); an id that cannot be one of
    the recording's kind is an error naming its line."""
    ids, want = ev["track_id"], tracks["track_id"]
    if id_kind(ids) == id_kind(want):
        return ids
    if id_kind(want) == "numbers":
        num = pd.to_numeric(ids, errors="coerce")
        bad = num.isna().to_numpy()
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise TrackTableError(
                f"{path}: track_id {ids.iloc[i]!r} on line {i + 2} is not a number, but the "
                f"recording's track ids are numbers (e.g. {_id_text(want.iloc[0])}): write the "
                "id the tracker gave the person, as in the track table.")
        return num
    return ids.map(_id_text)                  # numbers where the recording's ids are text


def _check_event_clock(t: np.ndarray, tracks: pd.DataFrame, path) -> None:
    """Refuse events none of which falls within the recording's time span (give or take
    :data:`EVENT_CLOCK_SLACK_S`), naming the unit they look like when ``t`` divided by a
    power of ten falls inside it."""
    if not len(t) or not len(tracks):
        return
    t0, t1 = float(tracks["t"].min()), float(tracks["t"].max())
    lo, hi = t0 - EVENT_CLOCK_SLACK_S, t1 + EVENT_CLOCK_SLACK_S
    if ((t >= lo) & (t <= hi)).any():
        return
    for _, unit, k in reversed(TIME_UNITS):          # milliseconds first
        scaled = t / float(k)
        if ((scaled >= lo) & (scaled <= hi)).all():
            raise TrackTableError(
                f"{path}: none of the {len(t)} events (t from {t.min():g} to {t.max():g}) falls "
                f"within the recording's time span ({t0:g} to {t1:g} s); divided by {k} they "
                f"all would: if 't' is in {unit}, divide it by {k} (events are in seconds, on "
                "the recording's clock).")
    raise TrackTableError(
        f"{path}: none of the {len(t)} events (t from {t.min():g} to {t.max():g}) falls within "
        f"the recording's time span ({t0:g} to {t1:g} s): are they on the same clock as the "
        "track table, and in seconds? An events file belongs to one recording.")


def read_events(path, tracks: pd.DataFrame | None = None) -> pd.DataFrame:
    """Read an events sidecar (``rec.events.csv``: ``track_id, t``, one row per interaction,
    ``t`` in seconds on the recording's clock) for :func:`intent.label_by_events`.

    Checked, each failure a `TrackTableError` naming the file, the column or line and the
    fix: the two columns (other separators named), ``t`` numeric and finite. Given the
    recording's ``tracks``: ids written as text for numeric track ids (or the reverse) are
    converted, and events none of which lies on the recording's clock are refused (with the
    unit they look like: milliseconds, microseconds, nanoseconds). Rows with an empty id or
    time are dropped and counted in ``.attrs["events_report"]``.
    """
    path = Path(path)
    ev = read_csv_file(path)
    missing = [c for c in ("track_id", "t") if c not in ev.columns]
    if missing:
        hint = separator_hint(ev.columns)
        raise TrackTableError(
            f"{path}: " + (hint + "." if hint else
                           f"an events file needs columns track_id and t (s); {missing} "
                           f"missing, found {list(map(str, ev.columns))}: rename them."))
    ev = ev[["track_id", "t"]]
    blank = ev.isna().any(axis=1).to_numpy()
    if blank.any():
        log.warning("%s: dropped %d events with an empty track_id or t (first on line %d)",
                    path, int(blank.sum()), int(np.flatnonzero(blank)[0]) + 2)
    report = {"events_rows_in": int(len(ev)), "events_blank_dropped": int(blank.sum())}
    line = pd.Series(np.arange(len(ev)) + 2)[~blank].to_numpy()
    ev = ev.loc[~blank].reset_index(drop=True)
    t = pd.to_numeric(ev["t"], errors="coerce").to_numpy(float)
    bad = ~np.isfinite(t)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise TrackTableError(f"{path}: t {ev['t'].iloc[i]!r} on line {line[i]} is not a finite "
                              "number of seconds; fix or remove that line.")
    ev = ev.assign(t=t)
    if tracks is not None:
        ev = ev.assign(track_id=_event_ids(ev, tracks, path).to_numpy())
        _check_event_clock(t, tracks, path)
    ev.attrs["events_report"] = report
    return ev


def write_tracks(df: pd.DataFrame, path) -> Path:
    """Write a track table to ``.csv`` or ``.parquet`` (chosen by suffix); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        df.to_csv(path, index=False)
    elif suffix in (".parquet", ".pq"):
        df.to_parquet(path, index=False)
    else:
        raise ValueError(f"{path}: write_tracks writes .csv or .parquet, not '{suffix}'")
    return path


def world_to_robot(wx, wy, *, origin_xy: tuple[float, float] = (0.0, 0.0),
                   facing_rad: float = 0.0, world_right_handed: bool = True):
    """World ground-plane points (metres) -> the robot frame of a point of interest, metres.

    The robot sits at ``origin_xy`` (world metres) with its x axis along ``facing_rad``
    (radians in the world frame, from world +x toward world +y). Robot x is forward, y is to
    the robot's left seen from above. ``world_right_handed=False`` is for world frames that
    are mirrored seen from above (world +y is clockwise from +x, as in the UCY Zara
    annotations): their "+90 degrees" is the robot's right, so robot y changes sign.
    A point ``d`` metres along the facing maps to ``(d, 0)`` in either case.
    """
    dx = np.asarray(wx, dtype=float) - origin_xy[0]
    dy = np.asarray(wy, dtype=float) - origin_xy[1]
    c, s = np.cos(facing_rad), np.sin(facing_rad)
    side = 1.0 if world_right_handed else -1.0
    return c * dx + s * dy, side * (-s * dx + c * dy)


#: Frame step and rate of the UCY and ETH BIWI annotations: 25 fps video, every 10th frame.
OBSMAT_FPS = 25.0


def read_obsmat(path) -> np.ndarray:
    """The raw rows of a UCY/ETH ``obsmat.txt``: (n, 8) floats, columns ``frame,
    pedestrian_id, pos_x, pos_z, pos_y, v_x, v_z, v_y`` (metres, m/s, world ground plane)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such obsmat file")
    st = path.stat()
    # a place's neighbours re-read the same recording (intent.places.survey): parsed once
    return _parsed_obsmat(str(path), str(path.resolve()), st.st_mtime_ns, st.st_size).copy()


@functools.lru_cache(maxsize=8)
def _parsed_obsmat(shown: str, resolved: str, mtime_ns: int, size: int) -> np.ndarray:
    """The parse of :func:`read_obsmat`, kept per file version (its path, modification time
    and size): the caller gets a copy."""
    path = Path(shown)
    try:
        raw = np.loadtxt(resolved, ndmin=2)
    except ValueError as exc:
        raise TrackTableError(f"{path}: not a whitespace-separated table of numbers ({exc}); "
                              "expected the 8 obsmat columns (frame, id, x, z, y, vx, vz, vy)"
                              ) from exc
    if raw.size == 0:
        raise TrackTableError(f"{path}: the obsmat file has no rows")
    if raw.shape[1] != 8:
        raise TrackTableError(f"{path}: expected 8 columns (frame, id, x, z, y, vx, vz, vy), "
                              f"found {raw.shape[1]}")
    return raw


def read_ucy(path, *, origin_xy: tuple[float, float] = (0.0, 0.0),
             facing_rad: float = 0.0, fps: float = OBSMAT_FPS,
             world_right_handed: bool = True) -> pd.DataFrame:
    """Read a UCY/ETH ``obsmat.txt`` (positions only) into the track table.

    The file has 8 whitespace-separated columns ``frame, pedestrian_id, pos_x, pos_z, pos_y,
    v_x, v_z, v_y`` in metres in a world ground plane; ``t = frame / fps`` seconds. UCY Zara
    and ETH BIWI (Hotel) share this layout and time base: 25 fps video annotated every 10
    frames (2.5 Hz), frame numbers count video frames. The robot frame is put at
    ``origin_xy`` (world metres) with its x axis along ``facing_rad`` (world radians), so a
    point of interest of the scene plays the robot (see :func:`world_to_robot`, also for
    ``world_right_handed``). No yaw columns.
    """
    raw = read_obsmat(path)
    x, y = world_to_robot(raw[:, 2], raw[:, 4], origin_xy=origin_xy, facing_rad=facing_rad,
                          world_right_handed=world_right_handed)
    df = pd.DataFrame({"track_id": raw[:, 1].astype(int), "t": raw[:, 0] / fps, "x": x, "y": y})
    return validate_tracks(df, source=str(path), frame_ordered=True)


__all__ = ["skeleton_to_pose", "read_kinect_json", "read_events", "read_csv_file",
           "KINECT_MIN_RANGE_MM", "EVENT_CLOCK_SLACK_S",
           "read_tracks", "write_tracks", "read_ucy", "read_obsmat",
           "world_to_robot", "OBSMAT_FPS"]
