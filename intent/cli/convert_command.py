"""``python -m intent convert``: a trajectory file of a standard format (ETH/UCY obsmat,
frame-id-x-y text, TrajNet++ ndjson, plain CSV) -> a track table in a robot's frame."""
from __future__ import annotations

import numpy as np

from ..formats import read_trajectories, to_robot_frame
from ..load import write_tracks
from .common import CLIError


def _robot_pose(args) -> tuple[tuple[float, float], float, bool, float | None, str]:
    """``(robot_xy m, yaw rad, world right-handed, the place's fps or None, what)`` from
    --robot x,y,yaw or --place NAME."""
    if (args.robot is None) == (args.place is None):
        raise CLIError("give the robot's pose in the recording's world frame: --robot X Y YAW "
                       "(metres, metres, radians) or --place NAME (a place sidecar)")
    if args.place is not None:
        from ..places import get_place, recording_fps
        try:
            place = get_place(args.place)
        except (KeyError, ValueError) as exc:
            raise CLIError(f"--place {args.place}: {exc}") from None
        parts = getattr(place, "parts", None)
        if parts is not None:
            raise CLIError(f"--place {args.place} pools several recordings, each with its own "
                           f"pose: give the part of this recording ({', '.join(p.name for p in parts)})")
        return (tuple(place.origin_xy_m), float(place.heading_rad), bool(place.world_right_handed),
                recording_fps(place), f"place {place.name}")
    x, y, yaw = args.robot
    return (x, y), yaw, not args.world_left_handed, None, f"robot at ({x:g}, {y:g}) m, yaw {yaw:g} rad"


def cmd_convert(args) -> int:
    """``convert``: read, move into the robot's frame, write, say what was written."""
    xy, yaw, right, place_fps, what = _robot_pose(args)
    fps = args.fps if args.fps is not None else place_fps
    traj = read_trajectories(args.input, format=args.format, fps=fps)
    tracks = to_robot_frame(traj, robot_xy=xy, robot_yaw_rad=yaw, world_right_handed=right)
    out = write_tracks(tracks, args.output)
    d = np.hypot(tracks["x"].to_numpy(), tracks["y"].to_numpy())
    near = tracks.loc[d <= args.report_radius, "track_id"].nunique()
    dur = float(tracks["t"].max() - tracks["t"].min()) if len(tracks) else 0.0
    rate = traj.attrs.get("fps")
    print(f"read {args.input} as {traj.attrs['format']}"
          + (f" at {rate:g} frames/s" if rate else " (times in seconds)")
          + f": {tracks['track_id'].nunique()} tracks, {len(tracks)} rows over {dur:.1f} s")
    print(f"robot frame: {what} (x forward, y left); {near} tracks come within "
          f"{args.report_radius:g} m of the robot")
    print(f"wrote {out}: train or replay it with `python -m intent train {out} ...`")
    return 0


__all__ = ["cmd_convert"]
