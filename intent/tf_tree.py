"""A tf tree (REP 105 frames) read from a recording: static and timed links, lookups of the
transform between two frames at a time stamp, and the planar pose (x, y in metres, yaw in
radians, CCW from +x) of a frame's x axis. Used by :mod:`intent.rosbag`."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .schema import TrackTableError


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
        return transform_matrix(self.translation_m, self.rotation_xyzw)



def transform_matrix(t, q) -> np.ndarray:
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


class Link:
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
        """The transform at time ``t`` (s), causally: the latest dynamic sample stamped at
        or before ``t`` (what the robot had received by then); None when there is none, or
        when it is older than ``max_gap_s``."""
        if self.static is not None:
            return self.static
        j = int(np.searchsorted(self.stamps, t + 1e-9, side="right")) - 1
        if j < 0 or t - self.stamps[j] > max_gap_s:
            return None
        return self.mats[j]


class TfTree:
    """The tf tree of a bag: each child frame with one parent link."""

    def __init__(self, bag: str):
        self.bag = bag
        self.links: dict[str, Link] = {}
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
            link = Link(parent, m if static else None, "/tf_static" if static else "/tf")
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
