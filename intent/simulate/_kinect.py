"""Planar poses -> Azure Kinect Body Tracking JSON (the offline_processor sample's format).

A simple articulated body (metres, robot frame, z up from the floor) is built around each
track row: pelvis 0.95 m high at the torso position, spine and neck above it, shoulders 0.4 m
apart at 1.45 m across the torso yaw, hips 0.2 m apart, arms hanging, legs straight; the head
(1.65 m) carries its own yaw: nose 0.10 m forward of it, eyes, ears 0.15 m apart across the
head yaw. Joints are mapped to the depth camera frame (+x right, +y down, +z forward, mm) with
the inverse of :meth:`intent.SensorPose.camera_to_robot`.

``joint_orientations`` are quaternions [w, x, y, z] of a simplified convention: the rotation
from the depth camera frame to the body frame of the joint's segment (x forward, y left, z up:
the torso frame for body joints, the head frame for HEAD, NOSE, EYE_*, EAR_*). The real SDK
uses per-joint axis conventions; the loader of this project uses positions only.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..schema import KINECT_JOINTS, SensorPose

J = {name: i for i, name in enumerate(KINECT_JOINTS)}

# Joint positions in the torso frame (forward, left, up), metres.
_BODY = {
    "PELVIS": (0.0, 0.0, 0.95), "SPINE_NAVEL": (0.0, 0.0, 1.12),
    "SPINE_CHEST": (0.0, 0.0, 1.32), "NECK": (0.0, 0.0, 1.50),
    "CLAVICLE_LEFT": (0.0, 0.05, 1.46), "SHOULDER_LEFT": (0.0, 0.20, 1.45),
    "ELBOW_LEFT": (0.0, 0.23, 1.17), "WRIST_LEFT": (0.04, 0.23, 0.92),
    "HAND_LEFT": (0.05, 0.23, 0.85), "HANDTIP_LEFT": (0.06, 0.23, 0.77),
    "THUMB_LEFT": (0.09, 0.21, 0.84),
    "CLAVICLE_RIGHT": (0.0, -0.05, 1.46), "SHOULDER_RIGHT": (0.0, -0.20, 1.45),
    "ELBOW_RIGHT": (0.0, -0.23, 1.17), "WRIST_RIGHT": (0.04, -0.23, 0.92),
    "HAND_RIGHT": (0.05, -0.23, 0.85), "HANDTIP_RIGHT": (0.06, -0.23, 0.77),
    "THUMB_RIGHT": (0.09, -0.21, 0.84),
    "HIP_LEFT": (0.0, 0.10, 0.92), "KNEE_LEFT": (0.02, 0.10, 0.50),
    "ANKLE_LEFT": (0.0, 0.10, 0.08), "FOOT_LEFT": (0.13, 0.10, 0.02),
    "HIP_RIGHT": (0.0, -0.10, 0.92), "KNEE_RIGHT": (0.02, -0.10, 0.50),
    "ANKLE_RIGHT": (0.0, -0.10, 0.08), "FOOT_RIGHT": (0.13, -0.10, 0.02),
}
# Face joints in the head frame (forward, left, up) relative to the HEAD joint at 1.65 m.
HEAD_HEIGHT_M = 1.65
_FACE = {
    "HEAD": (0.0, 0.0, 0.0), "NOSE": (0.10, 0.0, -0.02),
    "EYE_LEFT": (0.08, 0.032, 0.02), "EAR_LEFT": (-0.01, 0.075, 0.0),
    "EYE_RIGHT": (0.08, -0.032, 0.02), "EAR_RIGHT": (-0.01, -0.075, 0.0),
}

# Parent -> child bones of the Azure Kinect skeleton (k4abt documentation).
BONE_LIST = [
    ("SPINE_CHEST", "SPINE_NAVEL"), ("SPINE_NAVEL", "PELVIS"), ("SPINE_CHEST", "NECK"),
    ("NECK", "HEAD"), ("HEAD", "NOSE"), ("SPINE_CHEST", "CLAVICLE_LEFT"),
    ("CLAVICLE_LEFT", "SHOULDER_LEFT"), ("SHOULDER_LEFT", "ELBOW_LEFT"),
    ("ELBOW_LEFT", "WRIST_LEFT"), ("WRIST_LEFT", "HAND_LEFT"), ("HAND_LEFT", "HANDTIP_LEFT"),
    ("WRIST_LEFT", "THUMB_LEFT"), ("PELVIS", "HIP_LEFT"), ("HIP_LEFT", "KNEE_LEFT"),
    ("KNEE_LEFT", "ANKLE_LEFT"), ("ANKLE_LEFT", "FOOT_LEFT"), ("NOSE", "EYE_LEFT"),
    ("EYE_LEFT", "EAR_LEFT"), ("SPINE_CHEST", "CLAVICLE_RIGHT"),
    ("CLAVICLE_RIGHT", "SHOULDER_RIGHT"), ("SHOULDER_RIGHT", "ELBOW_RIGHT"),
    ("ELBOW_RIGHT", "WRIST_RIGHT"), ("WRIST_RIGHT", "HAND_RIGHT"),
    ("HAND_RIGHT", "HANDTIP_RIGHT"), ("WRIST_RIGHT", "THUMB_RIGHT"), ("PELVIS", "HIP_RIGHT"),
    ("HIP_RIGHT", "KNEE_RIGHT"), ("KNEE_RIGHT", "ANKLE_RIGHT"), ("ANKLE_RIGHT", "FOOT_RIGHT"),
    ("NOSE", "EYE_RIGHT"), ("EYE_RIGHT", "EAR_RIGHT"),
]


def skeleton_robot(x, y, torso_yaw, head_yaw) -> np.ndarray:
    """(n, 32, 3) joint positions in the robot frame (m, z up) of the articulated body."""
    x, y, th, hh = (np.asarray(a, float) for a in (x, y, torso_yaw, head_yaw))
    n = len(x)
    out = np.zeros((n, 32, 3))
    ct, st, ch, sh = np.cos(th), np.sin(th), np.cos(hh), np.sin(hh)
    for name, (f, l, z) in _BODY.items():
        j = J[name]
        out[:, j, 0] = x + f * ct - l * st
        out[:, j, 1] = y + f * st + l * ct
        out[:, j, 2] = z
    for name, (f, l, z) in _FACE.items():
        j = J[name]
        out[:, j, 0] = x + f * ch - l * sh
        out[:, j, 1] = y + f * sh + l * ch
        out[:, j, 2] = HEAD_HEIGHT_M + z
    return out


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices -> (n, 4) quaternions [w, x, y, z] (w >= 0)."""
    m = R
    w = np.sqrt(np.maximum(0.0, 1 + m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2])) / 2
    x = np.sqrt(np.maximum(0.0, 1 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2])) / 2
    y = np.sqrt(np.maximum(0.0, 1 - m[:, 0, 0] + m[:, 1, 1] - m[:, 2, 2])) / 2
    z = np.sqrt(np.maximum(0.0, 1 - m[:, 0, 0] - m[:, 1, 1] + m[:, 2, 2])) / 2
    x = np.copysign(x, m[:, 2, 1] - m[:, 1, 2])
    y = np.copysign(y, m[:, 0, 2] - m[:, 2, 0])
    z = np.copysign(z, m[:, 1, 0] - m[:, 0, 1])
    q = np.column_stack([w, x, y, z])
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _orientations(yaw: np.ndarray, pose: SensorPose) -> np.ndarray:
    """Quaternions of a body frame with ``yaw`` (robot frame), expressed in the camera frame."""
    c, s = np.cos(yaw), np.sin(yaw)
    Rb = np.zeros((len(yaw), 3, 3))
    Rb[:, 0, 0], Rb[:, 0, 1], Rb[:, 1, 0], Rb[:, 1, 1], Rb[:, 2, 2] = c, -s, s, c, 1.0
    Rc = pose._rotation()                    # robot_vec = Rc @ camera_vec
    return _quat_from_matrix(np.einsum("ji,njk->nik", Rc, Rb))


def write_kinect_json(sim, path, sensor_pose: SensorPose | None = None, *,
                      fov_deg: float | None = None, max_range_m: float | None = None,
                      min_range_m: float | None = None) -> Path:
    """Write a simulation's tracks as Azure Kinect offline_processor JSON.

    Parameters
    ----------
    sim : a :class:`intent.Simulation` (or any object with a ``tracks`` track table; with
        a ``sensor`` attribute its field of view and range are the defaults).
    path : output ``.json`` path.
    sensor_pose : where the depth camera sits (default: the scenario's own sensor).
    fov_deg, min_range_m, max_range_m : horizontal field of view (degrees) and horizontal
        range (m) of the camera: only bodies whose pelvis is inside are written.

    Frames are the distinct timestamps of the tracks (``timestamp_usec`` = round(t * 1e6));
    ``body_id`` is the track id (integers; other ids are numbered in order of appearance).
    Reading the file back with ``intent.read_tracks(path, sensor_pose=...)`` gives the same
    ``x, y, torso_yaw, head_yaw`` to numerical precision.
    """
    tracks = sim.tracks
    sensor = getattr(sim, "sensor", None)
    if sensor_pose is None:
        if sensor is None:
            raise ValueError("write_kinect_json needs sensor_pose (an intent.SensorPose)")
        sensor_pose = sensor.pose()
    fov = fov_deg if fov_deg is not None else (sensor.fov_deg if sensor else 120.0)
    rmax = max_range_m if max_range_m is not None else (sensor.max_range_m if sensor else 6.0)
    rmin = min_range_m if min_range_m is not None else (sensor.min_range_m if sensor else 0.3)
    if not (0 < fov <= 180 and 0 <= rmin < rmax):
        raise ValueError(f"bad field of view {fov} deg or range [{rmin}, {rmax}] m")
    for c in ("track_id", "t", "x", "y", "torso_yaw", "head_yaw"):
        if c not in tracks.columns:
            raise ValueError(f"write_kinect_json needs column '{c}' in the tracks")
    x, y = tracks["x"].to_numpy(float), tracks["y"].to_numpy(float)
    joints = skeleton_robot(x, y, tracks["torso_yaw"].to_numpy(float),
                            tracks["head_yaw"].to_numpy(float))
    cam = sensor_pose.robot_to_camera(joints)           # metres
    pel = cam[:, J["PELVIS"]]
    ang = np.degrees(np.abs(np.arctan2(pel[:, 0], pel[:, 2])))
    rng_h = np.hypot(x - sensor_pose.x_m, y - sensor_pose.y_m)
    inside = (pel[:, 2] > 0) & (ang <= fov / 2) & (rng_h >= rmin) & (rng_h <= rmax)
    q_torso = _orientations(tracks["torso_yaw"].to_numpy(float), sensor_pose)
    q_head = _orientations(tracks["head_yaw"].to_numpy(float), sensor_pose)
    face = np.zeros(32, bool)
    face[[J[n] for n in _FACE]] = True
    tid = tracks["track_id"].to_numpy()
    if not np.issubdtype(tid.dtype, np.integer):
        _, tid = np.unique(tid, return_inverse=True)
    usec = np.round(tracks["t"].to_numpy(float) * 1e6).astype(np.int64)
    rows = np.flatnonzero(inside)
    rows = rows[np.argsort(usec[rows], kind="stable")]
    frames = []
    if len(rows):
        cuts = np.flatnonzero(np.diff(usec[rows])) + 1
        for fi, grp in enumerate(np.split(rows, cuts)):
            bodies = []
            for r in grp:
                q = np.where(face[:, None], q_head[r], q_torso[r])
                bodies.append({"body_id": int(tid[r]),
                               "joint_positions": np.round(cam[r] * 1e3, 3).tolist(),
                               "joint_orientations": np.round(q, 6).tolist()})
            frames.append({"frame_id": fi, "timestamp_usec": int(usec[grp[0]]),
                           "num_bodies": len(bodies), "bodies": bodies})
    doc = {"k4abt_sdk_version": "simulated (intent.simulate)",
           "source_file": f"simulated: {getattr(sim, 'source', 'intent.simulate')}",
           "depth_mode": "WFOV_2X2BINNED" if fov > 90 else "NFOV_UNBINNED",
           "joint_names": list(KINECT_JOINTS),
           "bone_list": [[a, b] for a, b in BONE_LIST],
           "frames": frames}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, separators=(",", ":")))
    return path
