"""Standard pedestrian-trajectory formats in: positions in a world frame -> track tables.

:func:`read_trajectories` reads, by ``format`` (or detected from the file where that is
unambiguous, :func:`detect_format`):

``obsmat``
    ETH BIWI / UCY ``obsmat.txt`` (OpenTraj's layout, that of every recording in
    ``../shared/data``): 8 whitespace-separated columns ``frame, id, pos_x, pos_z, pos_y, v_x,
    v_z, v_y`` (metres); ``t = frame / fps``.
``frames4``
    the 4-column ETH / UCY text ``frame id x y`` (e.g. OpenTraj's ``students001.txt``, TrajNet's
    ``.txt``); ``t = frame / fps``.
``trajnetpp``
    TrajNet++ ``.ndjson``: one JSON object per line, ``{"scene": {"id", "p", "s", "e"[, "fps"]}}``
    or ``{"track": {"f", "p", "x", "y"}}``. Its frame numbers are the source video's, kept, and
    rows come about 2.5 times a second; the scenes' ``fps`` (when written) is that row rate, so
    the frame rate is ``fps`` times the median frame step. ``t = frame / frame rate``.
``csv``
    a plain CSV with a header: an id column (``track_id``, ``id``, ``ped``, ``pedestrian``,
    ``p``), ``x``, ``y`` (metres) and a time column ``t`` / ``time`` (s) or a frame column
    ``frame`` / ``f`` (then ``fps`` is needed).

Every reader returns the world-frame table ``track_id, t, x, y`` (s, m) with ``.attrs`` ``format``,
``fps`` (None where the times are given) and ``source``; :func:`to_robot_frame` puts the robot
at a world pose (x forward, y left). The frame rate is the recording's: given by ``fps`` or
read from the file (TrajNet++ scenes), 25 for obsmat (the ETH / UCY video's); any other
frame-numbered file without one is refused, naming the flag.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .load import read_obsmat, world_to_robot
from .schema import TrackTableError, validate_tracks

FORMATS = ("obsmat", "frames4", "trajnetpp", "csv")
_ID_NAMES = ("track_id", "id", "ped", "ped_id", "pedestrian", "pedestrian_id", "p", "agent_id")
_TIME_NAMES = ("t", "time", "timestamp", "t_s")
_FRAME_NAMES = ("frame", "frame_id", "frame_number", "f")


def detect_format(path) -> str:
    """The format of ``path`` from its suffix and first line: ``.ndjson`` -> trajnetpp; a
    header line with letters -> csv; 8 / 4 whitespace-separated numbers -> obsmat / frames4.
    Anything else is an error asking for ``format``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such trajectory file")
    if path.suffix.lower() in (".ndjson", ".jsonl"):
        return "trajnetpp"
    try:
        with open(path) as fh:
            first = next((ln for ln in fh if ln.strip()), "")
    except UnicodeDecodeError:
        raise TrackTableError(f"{path}: not a text file (a binary or compressed file?); give a "
                              f"trajectory file of one of {', '.join(FORMATS)}") from None
    if first.lstrip().startswith("{"):
        return "trajnetpp"
    fields = first.replace(",", " ").split()
    if "," in first and any(c.isalpha() for c in first):
        return "csv"
    try:
        [float(v) for v in fields]
    except ValueError:
        raise TrackTableError(f"{path}: cannot tell the format from its first line "
                              f"{first.strip()[:60]!r} (a CSV needs a header and commas); give "
                              f"the format (format=, --format: one of {', '.join(FORMATS)})"
                              ) from None
    if len(fields) == 8:
        return "obsmat"
    if len(fields) == 4:
        return "frames4"
    raise TrackTableError(f"{path}: {len(fields)} numbers a line is neither obsmat (8 columns) "
                          f"nor frame-id-x-y (4); give the format (format=, --format: one of "
                          f"{', '.join(FORMATS)})")


def _need_fps(path, fps, fmt: str) -> float:
    if fps is None:
        raise TrackTableError(f"{path}: a {fmt} file numbers frames, not seconds: give its "
                              "frame rate (fps=, --fps; ETH BIWI and UCY: 25)")
    if not (np.isfinite(fps) and fps > 0):
        raise TrackTableError(f"{path}: fps must be a positive number of frames per second, "
                              f"got {fps!r}")
    return float(fps)


def _table(path, fmt: str, fps, tid, t, x, y) -> pd.DataFrame:
    df = pd.DataFrame({"track_id": tid, "t": np.asarray(t, float), "x": np.asarray(x, float),
                       "y": np.asarray(y, float)})
    df = df.sort_values(["track_id", "t"], kind="mergesort").reset_index(drop=True)
    df.attrs.update(format=fmt, fps=fps, source=str(path))
    return df


def _read_frames4(path, fps) -> pd.DataFrame:
    try:
        raw = np.loadtxt(path, ndmin=2)
    except ValueError as exc:
        raise TrackTableError(f"{path}: not a table of numbers ({exc}); expected 4 columns "
                              "frame, id, x, y") from exc
    if raw.shape[1] != 4:
        raise TrackTableError(f"{path}: expected 4 columns (frame, id, x, y), found "
                              f"{raw.shape[1]}")
    fps = _need_fps(path, fps, "frames4")
    return _table(path, "frames4", fps, raw[:, 1].astype(int), raw[:, 0] / fps, raw[:, 2],
                  raw[:, 3])


def _read_trajnetpp(path, fps) -> pd.DataFrame:
    rows, scene_fps = [], set()
    with open(path) as fh:
        for i, line in enumerate(fh, start=1):
            if not line.strip():
                continue
            try:
                doc = json.loads(line)
            except json.JSONDecodeError as exc:
                raise TrackTableError(f"{path}, line {i}: not JSON ({exc.msg}); a TrajNet++ "
                                      "file holds one JSON object a line") from None
            if "track" in doc:
                tr = doc["track"]
                try:
                    rows.append((tr["p"], float(tr["f"]), float(tr["x"]), float(tr["y"])))
                except (KeyError, TypeError, ValueError):
                    raise TrackTableError(f"{path}, line {i}: a track row needs numbers f, p, "
                                          f"x, y; got {tr!r}") from None
            elif "scene" in doc and doc["scene"].get("fps") is not None:
                scene_fps.add(float(doc["scene"]["fps"]))
    if not rows:
        raise TrackTableError(f"{path}: no {{\"track\": ...}} rows")
    tid, f, x, y = (np.array(c) for c in zip(*rows))
    if fps is None and scene_fps:
        if len(scene_fps) > 1:
            raise TrackTableError(f"{path}: its scenes state several rates "
                                  f"{sorted(scene_fps)}; give the frame rate (fps=, --fps)")
        order = np.lexsort((f, tid))           # each track's own frame steps
        same = tid[order][1:] == tid[order][:-1]
        steps = np.diff(f[order])[same]
        step = float(np.median(steps)) if len(steps) else 1.0
        fps = scene_fps.pop() * step
    fps = _need_fps(path, fps, "trajnetpp")
    return _table(path, "trajnetpp", fps, tid, f / fps, x, y)


def _pick(cols: dict, names):
    for n in names:
        if n in cols:
            return cols[n]
    return None


def _read_csv(path, fps) -> pd.DataFrame:
    df = pd.read_csv(path)
    cols = {c.strip().lower(): c for c in df.columns}
    idc, tc, fc = (_pick(cols, n) for n in (_ID_NAMES, _TIME_NAMES, _FRAME_NAMES))
    missing = [w for w, c in (("an id column (" + ", ".join(_ID_NAMES) + ")", idc),
                              ("x", cols.get("x")), ("y", cols.get("y"))) if c is None]
    if tc is None and fc is None:
        missing.append("a time column (" + ", ".join(_TIME_NAMES) + ") or a frame column ("
                       + ", ".join(_FRAME_NAMES) + ")")
    if missing:
        raise TrackTableError(f"{path}: missing {'; '.join(missing)} (columns found: "
                              f"{', '.join(map(str, df.columns))})")
    if tc is not None:
        t, fps = df[tc].to_numpy(float), None
    else:
        fps = _need_fps(path, fps, "csv with frame numbers")
        t = df[fc].to_numpy(float) / fps
    return _table(path, "csv", fps, df[idc].to_numpy(), t, df[cols["x"]], df[cols["y"]])


def read_trajectories(path, *, format: str | None = None, fps: float | None = None
                      ) -> pd.DataFrame:
    """The world-frame trajectories of ``path`` (module docstring): columns ``track_id, t, x,
    y`` (s, m), sorted by track and time; ``format`` None detects it; ``fps`` the frame rate of
    frame-numbered files (obsmat default 25, the ETH / UCY video's)."""
    fmt = detect_format(path) if format is None else str(format).lower()
    if fmt not in FORMATS:
        raise ValueError(f"unknown trajectory format {format!r}; valid: {', '.join(FORMATS)}")
    if fmt == "obsmat":
        raw = read_obsmat(path)
        fps = _need_fps(path, 25.0 if fps is None else fps, "obsmat")
        return _table(path, fmt, fps, raw[:, 1].astype(int), raw[:, 0] / fps, raw[:, 2],
                      raw[:, 4])
    return {"frames4": _read_frames4, "trajnetpp": _read_trajnetpp, "csv": _read_csv}[fmt](
        Path(path), fps)


def to_robot_frame(traj: pd.DataFrame, *, robot_xy: tuple[float, float], robot_yaw_rad: float,
                   world_right_handed: bool = True) -> pd.DataFrame:
    """The track table of ``traj`` (world frame, :func:`read_trajectories`) in the frame of a
    robot at world position ``robot_xy`` (m) facing ``robot_yaw_rad`` (rad from world +x toward
    +y): x forward, y left (:func:`intent.world_to_robot`), validated."""
    x, y = world_to_robot(traj["x"].to_numpy(float), traj["y"].to_numpy(float),
                          origin_xy=tuple(robot_xy), facing_rad=float(robot_yaw_rad),
                          world_right_handed=world_right_handed)
    out = traj.assign(x=x, y=y)
    out = validate_tracks(out, source=traj.attrs.get("source", "<trajectories>"))
    out.attrs.update(traj.attrs)
    return out


__all__ = ["FORMATS", "detect_format", "read_trajectories", "to_robot_frame"]
