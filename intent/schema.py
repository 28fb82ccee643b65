"""The track table: the one data model every stage reads.

One row per tracked person per frame, as a pandas DataFrame (Parquet or CSV on disk):

=============  ========  ======================================================================
column         unit      meaning
=============  ========  ======================================================================
``track_id``   --        tracker identity of the person (int or str); one person may get
                         several ids (ID switches), one id may be reused after a track ended
``t``          s         timestamp of the frame (any origin; increasing within a track)
``x``          m         torso position, robot frame: x forward (away from the robot)
``y``          m         torso position, robot frame: y to the robot's left
``torso_yaw``  rad       OPTIONAL. direction the chest points, counter-clockwise from +x
``head_yaw``   rad       OPTIONAL. direction the face points, counter-clockwise from +x
=============  ========  ======================================================================

The origin is the robot (or the coffee machine): ``hypot(x, y)`` is the distance to it. Yaw
angles are wrapped to (-pi, pi]. Position-only trackers (2D lidar leg trackers, overhead
cameras, ETH/UCY annotations) have no yaw columns: such data loads and works with the feature
sets that do not need them (f1, f3). Any other column (``scenario``, ``day``, ``participant``,
...) passes through every stage; it is taken as constant per track.

:func:`validate_tracks` is the single gate every loader and stage goes through: it raises
:class:`TrackTableError` naming the source, column and row and the likely fix, and it counts
whatever it changes (sorted rows, dropped rows) in a report, never silently.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

log = logging.getLogger("intent")

REQUIRED_COLUMNS: tuple[str, ...] = ("track_id", "t", "x", "y")
YAW_COLUMNS: tuple[str, ...] = ("torso_yaw", "head_yaw")
NUMERIC_COLUMNS: tuple[str, ...] = ("t", "x", "y", *YAW_COLUMNS)
COLUMN_UNITS: dict[str, str] = {
    "track_id": "-", "t": "s", "x": "m", "y": "m", "torso_yaw": "rad", "head_yaw": "rad",
}
#: |x| or |y| above this (metres) means the positions are almost surely millimetres.
MAX_ABS_POSITION_M = 50.0
#: |yaw| above this (radians) means the angles are almost surely degrees.
MAX_ABS_YAW_RAD = 2 * np.pi + 0.1


# Azure Kinect Body Tracking joint order (k4abt_joint_id_t).
KINECT_JOINTS: tuple[str, ...] = (
    "PELVIS", "SPINE_NAVEL", "SPINE_CHEST", "NECK", "CLAVICLE_LEFT", "SHOULDER_LEFT",
    "ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT", "HANDTIP_LEFT", "THUMB_LEFT", "CLAVICLE_RIGHT",
    "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT", "HANDTIP_RIGHT",
    "THUMB_RIGHT", "HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT", "HIP_RIGHT",
    "KNEE_RIGHT", "ANKLE_RIGHT", "FOOT_RIGHT", "HEAD", "NOSE", "EYE_LEFT", "EAR_LEFT",
    "EYE_RIGHT", "EAR_RIGHT",
)
J = {name: i for i, name in enumerate(KINECT_JOINTS)}
N_KINECT_JOINTS = len(KINECT_JOINTS)


@dataclass(frozen=True)
class SensorPose:
    """Where the depth sensor sits in the robot frame and how it is tilted.

    Parameters
    ----------
    height_m : height of the sensor's optical centre above the floor, metres.
    pitch_rad : downward tilt of the optical axis, radians (positive = looking down).
    x_m, y_m : position of the sensor in the robot frame, metres (x forward, y left).
    yaw_rad : direction of the optical axis in the robot frame, radians, counter-clockwise
        from +x (0 = the sensor looks along the robot's x axis).

    The Kinect depth camera frame is +x right, +y down, +z forward (the optical axis).
    :meth:`camera_to_robot` maps camera points (metres) to robot-frame points
    (x forward, y left, z up from the floor); :meth:`robot_to_camera` is its inverse.
    """

    height_m: float
    pitch_rad: float = 0.0
    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def __post_init__(self):
        for name in ("height_m", "pitch_rad", "x_m", "y_m", "yaw_rad"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"SensorPose.{name} must be a finite number")
        if not 0.0 <= self.height_m <= 10.0:
            raise ValueError(f"SensorPose.height_m = {self.height_m} m: expected 0-10 m "
                             "(metres above the floor; millimetres? divide by 1000)")
        if abs(self.pitch_rad) > np.pi / 2:
            raise ValueError(f"SensorPose.pitch_rad = {self.pitch_rad}: expected radians in "
                             "[-pi/2, pi/2] (degrees? use numpy.deg2rad)")

    def _rotation(self) -> np.ndarray:
        """3x3 matrix R with robot_vector = R @ camera_vector."""
        p, c, s = self.pitch_rad, np.cos(self.pitch_rad), np.sin(self.pitch_rad)
        del p
        # Camera axes expressed in the level sensor frame (forward, left, up).
        x_cam = np.array([0.0, -1.0, 0.0])          # right
        y_cam = np.array([-s, 0.0, -c])             # down, tilted back by the pitch
        z_cam = np.array([c, 0.0, -s])              # optical axis, tilted down by the pitch
        level = np.column_stack([x_cam, y_cam, z_cam])
        cy, sy = np.cos(self.yaw_rad), np.sin(self.yaw_rad)
        yaw = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        return yaw @ level

    def camera_to_robot(self, points_m: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) in metres -> robot frame (x fwd, y left, z up), m."""
        pts = np.asarray(points_m, dtype=float)
        out = pts @ self._rotation().T
        out = out + np.array([self.x_m, self.y_m, self.height_m])
        return out

    def robot_to_camera(self, points_m: np.ndarray) -> np.ndarray:
        """Robot-frame points (..., 3) in metres (z up from the floor) -> camera frame, m."""
        pts = np.asarray(points_m, dtype=float) - np.array([self.x_m, self.y_m, self.height_m])
        return pts @ self._rotation()


class TrackTableError(ValueError):
    """A track table (or recording) is malformed; the message names where and the fix."""


def wrap_angle(a):
    """Wrap angles (radians) to (-pi, pi]: the project's one wrap. A scalar stays a scalar
    (numpy float); a float array keeps its precision (the simulator computes in float32);
    anything else becomes a float64 array."""
    if not np.isscalar(a):
        a = np.asarray(a)
        if a.dtype.kind != "f":
            a = a.astype(np.float64)
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def _first_bad_row(mask: np.ndarray, index) -> object:
    return index[int(np.flatnonzero(mask)[0])]


class _Source(str):
    """The name of a table's source, which also says where a row is: in a file read with a
    header line (``line_offset`` 2), "line L of the file"; in a DataFrame, its 0-based row."""

    line_offset: int | None = None

    def __new__(cls, source, line_offset: int | None = None):
        out = super().__new__(cls, str(source))
        out.line_offset = getattr(source, "line_offset", None) if line_offset is None else line_offset
        return out

    def row(self, row) -> str:
        if self.line_offset is not None and isinstance(row, (int, np.integer)):
            return f"line {int(row) + self.line_offset} of the file"
        return f"row {row} (0-based)"


def _id_text(value) -> str:
    """A track id as a person reads it (``3``, not ``np.int64(3)`` or ``3.0``)."""
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return str(int(value))
    return str(value.item() if isinstance(value, np.generic) else value)


def id_kind(ids: pd.Series) -> str:
    """``"numbers"`` or ``"text"``: the kind of a ``track_id`` column. Ids of two kinds never
    match (the integer 3 is not the text "3"), and pandas refuses to merge on them."""
    return "numbers" if pd.api.types.is_numeric_dtype(ids) else "text"


def id_shown(value) -> str:
    """An id as an example in a message: numbers as a person reads them, text quoted."""
    return repr(str(value)) if isinstance(value, str) else _id_text(value)


#: the median step between a track's timestamps above which ``t`` is not in seconds
TIME_UNITS = ((5e6, "nanoseconds", "1e9"), (5e3, "microseconds", "1e6"),
              (5.0, "milliseconds", "1000"))
#: median distance to the robot (m) above which positions are centimetres, then millimetres
POSITION_UNITS = ((1000.0, "millimetres", 1000), (50.0, "centimetres", 100))


def validate_tracks(df: pd.DataFrame, *, source: str = "<DataFrame>",
                    line_offset: int | None = None, recording: bool = False,
                    frame_ordered: bool = False) -> pd.DataFrame:
    """Check a track table and return a clean copy sorted by (track_id, t).

    Parameters
    ----------
    df : DataFrame with at least ``track_id, t, x, y`` (see the module docstring).
    source : name of the file or object, used in every error message.
    line_offset : the file line of row 0 (2 for a CSV with a header line), for messages.
    recording : ``df`` is a whole recording (some track must have two rows).
    frame_ordered : the format lists rows frame by frame (Kinect JSON, obsmat), so re-sorting
        them by track is expected: counted in the load report, not logged as a warning.

    Returns
    -------
    DataFrame, sorted by track then time, with float columns, yaw wrapped to (-pi, pi], and
    ``.attrs["load_report"]``: a dict counting rows in, rows out, rows re-sorted, exact
    duplicate rows dropped and rows with NaN positions dropped.

    Raises
    ------
    TrackTableError
        empty table; missing required column; non-numeric values (names the first bad row);
        positions that look like millimetres (|x| or |y| > 50); yaw that looks like degrees
        (|yaw| > 2 pi); the same timestamp twice within a track with different values.
    """
    source = _Source(source, line_offset)
    _check_columns(df, source)
    df = df.copy()
    report = {"rows_in": int(len(df))}
    _coerce_numeric(df, source)
    _check_finite(df, source)
    _check_units(df, source)
    df = _drop_nan_positions(df, source, report)
    _count_nan_yaw(df, source, report)
    df = _sort_and_dedupe(df, source, report, frame_ordered)
    _check_time_base(df, source, recording)
    df = df.reset_index(drop=True)
    report["rows_out"] = int(len(df))
    report["tracks"] = int(df["track_id"].nunique())
    df.attrs["load_report"] = report
    return df


def separator_hint(columns) -> str | None:
    """When a CSV read with commas came out as one column whose name holds another separator
    (semicolons, tabs, bars): the sentence that says so and how to read it; else None."""
    if len(columns) != 1:
        return None
    sep = next((c for c in (";", "\t", "|") if c in str(columns[0])), None)
    if sep is None:
        return None
    name = {";": "semicolons", "\t": "tabs", "|": "bars"}[sep]
    return (f"the header is one column, {str(columns[0])!r}: the file is separated by {name}, "
            f"not commas. Save it comma-separated, or read it with "
            f"pandas.read_csv(path, sep={sep!r})")


def _check_columns(df, source: str) -> None:
    if df is None or len(df) == 0:
        raise TrackTableError(f"{source}: the track table is empty (no rows). "
                              "Check the file holds data and the right separator/format.")
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    hint = separator_hint(df.columns) if missing else None
    if hint:
        raise TrackTableError(f"{source}: {hint} and write it with intent.write_tracks.")
    if missing:
        raise TrackTableError(
            f"{source}: missing required column(s) {missing}; found {list(df.columns)}. "
            f"A track table needs {list(REQUIRED_COLUMNS)} (t in s, x/y in m, robot frame) and "
            f"optionally {list(YAW_COLUMNS)} (rad); rename your columns to these names.")


def _coerce_numeric(df: pd.DataFrame, source: str) -> None:
    """Numeric columns to float in place; a non-numeric value, an empty id or a NaN time is
    an error naming its first row."""
    for col in NUMERIC_COLUMNS:
        if col not in df.columns:
            continue
        values = pd.to_numeric(df[col], errors="coerce")
        bad = values.isna().to_numpy() & df[col].notna().to_numpy()
        if bad.any():
            row = _first_bad_row(bad, df.index)
            raise TrackTableError(
                f"{source}: column '{col}' has non-numeric values ({int(bad.sum())} rows), "
                f"first at {source.row(row)}: {df.loc[row, col]!r}. Expected numbers in "
                f"{COLUMN_UNITS[col]}; fix or remove these rows.")
        df[col] = values.astype(float)
    if df["track_id"].isna().any():
        row = _first_bad_row(df["track_id"].isna().to_numpy(), df.index)
        raise TrackTableError(f"{source}: column 'track_id' is empty at {source.row(row)}; "
                              "every row needs the id of the tracked person.")
    if df["t"].isna().any():
        row = _first_bad_row(df["t"].isna().to_numpy(), df.index)
        raise TrackTableError(f"{source}: column 't' is NaN at {source.row(row)}; every frame "
                              "needs a timestamp in seconds.")


def _check_finite(df: pd.DataFrame, source: str) -> None:
    """Infinite values (a tracker's "no detection" written as inf) are refused, naming the
    first row: NaN positions are dropped and counted, inf is not a position."""
    for col in [c for c in NUMERIC_COLUMNS if c in df.columns]:
        inf = np.isinf(df[col].to_numpy(float))
        if inf.any():
            row = _first_bad_row(inf, df.index)
            raise TrackTableError(
                f"{source}: column '{col}' is infinite in {int(inf.sum())} row(s), first at "
                f"{source.row(row)}: {float(df.loc[row, col]):g}. A missing detection is an empty "
                f"value (NaN: such rows are dropped and counted) or no row at all; write that, "
                "or remove these rows.")


def _check_units(df: pd.DataFrame, source: str) -> None:
    """Positions in metres and yaws in radians (wrapped in place), else an error naming the
    first row and the conversion."""
    d = np.hypot(df["x"].to_numpy(float), df["y"].to_numpy(float))
    for col in ("x", "y"):
        big = (df[col].abs() > MAX_ABS_POSITION_M).to_numpy()
        if big.any():
            row = _first_bad_row(big, df.index)
            median = float(np.nanmedian(d))
            unit = next(((u, k) for lim, u, k in POSITION_UNITS if median > lim), None)
            why = (f"positions look like {unit[0]} (median distance {median:g}). The track "
                   f"table is in metres: divide x and y by {unit[1]}." if unit else
                   f"the median distance is {median:g} m, so the table is in metres but this "
                   "row is beyond any tracker's range: fix or remove it.")
            raise TrackTableError(
                f"{source}: column '{col}' has |{col}| > {MAX_ABS_POSITION_M:g} at "
                f"{source.row(row)} ({df.loc[row, col]:g}): {why}")
    for col in YAW_COLUMNS:
        if col in df.columns:
            big = (df[col].abs() > MAX_ABS_YAW_RAD).to_numpy()
            if big.any():
                row = _first_bad_row(big, df.index)
                raise TrackTableError(
                    f"{source}: column '{col}' has |{col}| > 2*pi at {source.row(row)} "
                    f"({df.loc[row, col]:g}): angles look like degrees. The track table is in "
                    f"radians: apply numpy.deg2rad to {col}.")
            df[col] = wrap_angle(df[col].to_numpy())


def _drop_nan_positions(df: pd.DataFrame, source: str, report: dict) -> pd.DataFrame:
    """NaN positions: dropped and counted (a tracker may emit empty detections)."""
    nan_pos = df["x"].isna() | df["y"].isna()
    report["rows_nan_position_dropped"] = int(nan_pos.sum())
    if nan_pos.any():
        log.warning("%s: dropped %d rows with NaN x or y (first at %s)", source,
                    int(nan_pos.sum()), source.row(df.index[nan_pos.to_numpy()][0]))
        df = df.loc[~nan_pos]
        if len(df) == 0:
            raise TrackTableError(f"{source}: every row has NaN x or y; nothing to load.")
    return df


def _count_nan_yaw(df: pd.DataFrame, source: str, report: dict) -> None:
    """Rows with a position but no yaw: kept (the resampling holds the track's last finite
    yaw before them), counted (``rows_nan_<yaw column>``) and said."""
    for col in [c for c in YAW_COLUMNS if c in df.columns]:
        nan = df[col].isna().to_numpy()
        report[f"rows_nan_{col}"] = int(nan.sum())
        if nan.any() and not nan.all():
            log.warning("%s: %d rows have no %s (first at %s); the resampling holds the "
                        "track's last %s before them", source, int(nan.sum()), col,
                        source.row(df.index[nan][0]), col)


def _check_time_base(df: pd.DataFrame, source: str, recording: bool) -> None:
    """``t`` in seconds, and (a ``recording``: a whole file, not one frame) some track with two
    rows: else an error with the fix."""
    same = df["track_id"].to_numpy()[1:] == df["track_id"].to_numpy()[:-1]
    if recording and not same.any():
        raise TrackTableError(
            f"{source}: every track has a single row ({len(df)} rows, "
            f"{df['track_id'].nunique()} tracks): a sequence needs a track seen at two times "
            "or more. Is track_id the person's id (the same on every frame)?")
    if not same.any():
        return
    step = float(np.median(np.diff(df["t"].to_numpy(float))[same]))
    for limit, unit, k in TIME_UNITS:
        if step > limit:
            raise TrackTableError(
                f"{source}: column 't' steps by {step:g} between a track's rows (median): it "
                f"looks like {unit}. The track table is in seconds: divide t by {k}.")


def _sort_and_dedupe(df: pd.DataFrame, source: str, report: dict,
                     frame_ordered: bool = False) -> pd.DataFrame:
    """Sort by (track, time), counting rows that were out of order (a warning unless the
    format is ``frame_ordered``); drop exact duplicate rows (counted); two different rows of a
    track at one time are an error."""
    order = np.lexsort((df["t"].to_numpy(), pd.factorize(df["track_id"])[0]))
    report["rows_resorted"] = int((order != np.arange(len(order))).sum())
    if report["rows_resorted"] and not frame_ordered:
        log.warning("%s: %d rows were not sorted by (track_id, t); sorted them", source,
                    report["rows_resorted"])
    df = df.iloc[order]
    exact_dup = df.duplicated(keep="first")
    report["rows_duplicate_dropped"] = int(exact_dup.sum())
    if exact_dup.any():
        log.warning("%s: dropped %d exact duplicate rows", source, int(exact_dup.sum()))
        df = df.loc[~exact_dup]
    same_t = df.duplicated(subset=["track_id", "t"], keep=False)
    if same_t.any():
        row = df.index[same_t.to_numpy()][0]
        raise TrackTableError(
            f"{source}: track {_id_text(df.loc[row, 'track_id'])} has two different rows at "
            f"the same time t={df.loc[row, 't']:g} s ({source.row(row)}). Each track needs one "
            "row per timestamp: remove the duplicate frames or give the two people different ids.")
    return df


def yaw_columns_present(df: pd.DataFrame) -> tuple[str, ...]:
    """The yaw columns this table has with at least one value."""
    return tuple(c for c in YAW_COLUMNS if c in df.columns and df[c].notna().any())


__all__ = ["REQUIRED_COLUMNS", "YAW_COLUMNS", "COLUMN_UNITS", "TrackTableError",
           "validate_tracks", "wrap_angle", "yaw_columns_present", "separator_hint", "TIME_UNITS"]
