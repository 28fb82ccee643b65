"""Loaders and validation: known bodies, known files, every bad input named."""
import json

import numpy as np
import pandas as pd
import pytest

import intent
from intent.schema import J, N_KINECT_JOINTS


def body_joints(x, y, torso_yaw, head_yaw):
    """A simple 32-joint standing body in the robot frame (metres, z up)."""
    P = np.zeros((N_KINECT_JOINTS, 3))
    fwd = np.array([np.cos(torso_yaw), np.sin(torso_yaw)])
    left = np.array([-np.sin(torso_yaw), np.cos(torso_yaw)])
    hfwd = np.array([np.cos(head_yaw), np.sin(head_yaw)])
    hleft = np.array([-np.sin(head_yaw), np.cos(head_yaw)])
    c = np.array([x, y])
    P[:] = [x, y, 0.95]
    P[J["SPINE_NAVEL"]] = [x, y, 1.10]
    P[J["SPINE_CHEST"]] = [x, y, 1.30]
    P[J["NECK"]] = [x, y, 1.50]
    P[J["SHOULDER_LEFT"]] = [*(c + 0.2 * left), 1.45]
    P[J["SHOULDER_RIGHT"]] = [*(c - 0.2 * left), 1.45]
    P[J["HIP_LEFT"]] = [*(c + 0.1 * left), 0.95]
    P[J["HIP_RIGHT"]] = [*(c - 0.1 * left), 0.95]
    P[J["HEAD"]] = [x, y, 1.65]
    P[J["EAR_LEFT"]] = [*(c + 0.08 * hleft), 1.65]
    P[J["EAR_RIGHT"]] = [*(c - 0.08 * hleft), 1.65]
    P[J["NOSE"]] = [*(c + 0.1 * hfwd), 1.62]
    return P


def kinect_doc(bodies_per_frame, pose, t0_usec=1_000_000, rate_hz=30.0):
    frames = []
    for k, bodies in enumerate(bodies_per_frame):
        fr = {"timestamp_usec": int(t0_usec + k * 1e6 / rate_hz), "frame_id": k, "bodies": []}
        for bid, P in bodies:
            cam_mm = pose.robot_to_camera(P) * 1000.0
            fr["bodies"].append({"body_id": bid, "joint_positions": cam_mm.tolist(),
                                 "joint_orientations": [[1.0, 0.0, 0.0, 0.0]] * 32})
        frames.append(fr)
    return {"frames": frames, "joint_names": list(intent.KINECT_JOINTS)}


@pytest.mark.parametrize("pose", [intent.SensorPose(height_m=1.3),
                                  intent.SensorPose(height_m=2.2, pitch_rad=0.35),
                                  intent.SensorPose(height_m=1.8, pitch_rad=0.2, x_m=0.1,
                                                    y_m=-0.2, yaw_rad=0.3)])
def test_kinect_body_round_trips_to_robot_frame(tmp_path, pose):
    truth = [(2.0, 0.0, np.pi, np.pi), (1.5, 0.8, 2.5, -2.9), (3.0, -1.0, np.pi / 2, 2.0)]
    frames = [[(7, body_joints(*truth[0])), (9, body_joints(*truth[1]))],
              [(7, body_joints(*truth[0])), (9, body_joints(*truth[2]))]]
    path = tmp_path / "rec.json"
    path.write_text(json.dumps(kinect_doc(frames, pose)))
    df = intent.read_tracks(path, sensor_pose=pose)
    assert list(df["track_id"]) == [7, 7, 9, 9]
    np.testing.assert_allclose(df["t"], [1.0, 1.0 + 1 / 30, 1.0, 1.0 + 1 / 30], atol=1e-6)
    first = df.iloc[0]
    assert first["x"] == pytest.approx(2.00, abs=0.02) and first["y"] == pytest.approx(0, abs=0.02)
    for row, (x, y, ty, hy) in zip(df.iloc[[0, 2, 3]].itertuples(), truth):
        assert (row.x, row.y) == pytest.approx((x, y), abs=0.02)
        assert intent.wrap_angle(row.torso_yaw - ty) == pytest.approx(0, abs=0.02)
        assert intent.wrap_angle(row.head_yaw - hy) == pytest.approx(0, abs=0.02)


def test_level_sensor_body_two_metres_ahead_is_at_x_2(tmp_path):
    pose = intent.SensorPose(height_m=1.0)
    # Straight in front of a level camera 2 m along its optical axis (+z), mm, camera frame.
    cam = pose.robot_to_camera(body_joints(2.0, 0.0, np.pi, np.pi))
    assert cam[J["PELVIS"]][2] == pytest.approx(2.0)
    path = tmp_path / "one.json"
    path.write_text(json.dumps(kinect_doc([[(1, body_joints(2.0, 0.0, np.pi, np.pi))]], pose)))
    df = intent.read_tracks(path, sensor_pose=pose)
    assert df.loc[0, "x"] == pytest.approx(2.0, abs=0.02)
    assert df.loc[0, "y"] == pytest.approx(0.0, abs=0.02)


@pytest.mark.parametrize("doc, where", [
    ({"no_frames": []}, "missing key 'frames' at top level"),
    ({"frames": [{"frame_id": 0, "bodies": []}]}, "frames[0]"),
    ({"frames": [{"timestamp_usec": 0, "bodies": [{"body_id": 1}]}]}, "frames[0].bodies[0]"),
    ({"frames": [{"timestamp_usec": 0, "bodies": [{"body_id": 1, "joint_positions": [[0, 0, 0]]}]}]},
     "joint_positions"),
])
def test_kinect_schema_errors_name_the_key_path(tmp_path, doc, where):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(intent.TrackTableError, match=rf"bad.json.*{where.replace('[', '.').replace(']', '.')}"):
        intent.read_tracks(path, sensor_pose=intent.SensorPose(1.0))


def test_kinect_json_needs_a_sensor_pose(tmp_path):
    path = tmp_path / "a.json"
    path.write_text(json.dumps({"frames": []}))
    with pytest.raises(intent.TrackTableError, match="sensor_pose"):
        intent.read_tracks(path)


def good_table():
    return pd.DataFrame({"track_id": [1, 1, 1], "t": [0.0, 0.1, 0.2], "x": [2.0, 1.9, 1.8],
                         "y": [0.0, 0.0, 0.0], "torso_yaw": [3.0, 3.0, 3.0],
                         "head_yaw": [3.0, 3.0, 3.1]})


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_csv_and_parquet_round_trip(tmp_path, suffix):
    df = good_table().assign(day=2)
    path = intent.write_tracks(df, tmp_path / f"rec{suffix}")
    back = intent.read_tracks(path)
    pd.testing.assert_frame_equal(back, df, check_dtype=False)
    assert back.attrs["load_report"]["rows_out"] == 3


def _write(tmp_path, df, name="rec.csv"):
    path = tmp_path / name
    df.to_csv(path, index=False)
    return path


def test_missing_column_is_named(tmp_path):
    path = _write(tmp_path, good_table().drop(columns="y"))
    with pytest.raises(intent.TrackTableError, match=r"rec.csv: missing required column.*'y'"):
        intent.read_tracks(path)


def test_non_numeric_value_names_column_and_row(tmp_path):
    df = good_table().astype({"x": object})
    df.loc[1, "x"] = "1,9"
    with pytest.raises(intent.TrackTableError,
                       match=r"column 'x' has non-numeric.*line 3 of the file.*'1,9'"):
        intent.read_tracks(_write(tmp_path, df))


def test_millimetres_are_refused_with_the_fix(tmp_path):
    df = good_table()
    df["x"] *= 1000
    with pytest.raises(intent.TrackTableError, match="millimetres.*divide x and y by 1000"):
        intent.read_tracks(_write(tmp_path, df))


def test_degrees_are_refused_with_the_fix(tmp_path):
    df = good_table()
    df["head_yaw"] = [170.0, 175.0, 180.0]
    with pytest.raises(intent.TrackTableError, match="head_yaw.*degrees.*deg2rad"):
        intent.read_tracks(_write(tmp_path, df))


def test_unsorted_timestamps_are_sorted_and_counted(tmp_path):
    df = good_table().iloc[[2, 0, 1]]
    out = intent.read_tracks(_write(tmp_path, df))
    assert list(out["t"]) == [0.0, 0.1, 0.2]
    assert out.attrs["load_report"]["rows_resorted"] == 3


def test_conflicting_duplicate_timestamps_are_refused(tmp_path):
    df = good_table()
    df.loc[2, "t"] = 0.1
    with pytest.raises(intent.TrackTableError, match=r"same time t=0.1 s.*row"):
        intent.read_tracks(_write(tmp_path, df))


def test_exact_duplicate_rows_are_dropped_and_counted(tmp_path):
    df = pd.concat([good_table(), good_table().iloc[[1]]])
    out = intent.read_tracks(_write(tmp_path, df))
    assert len(out) == 3 and out.attrs["load_report"]["rows_duplicate_dropped"] == 1


def test_nan_positions_are_dropped_and_counted(tmp_path, caplog):
    df = good_table()
    df.loc[1, "x"] = np.nan
    out = intent.read_tracks(_write(tmp_path, df))
    assert len(out) == 2 and out.attrs["load_report"]["rows_nan_position_dropped"] == 1
    assert "dropped 1 rows with NaN" in caplog.text


def test_empty_files_are_refused(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(intent.TrackTableError, match="empty"):
        intent.read_tracks(tmp_path / "empty.csv")
    (tmp_path / "header.csv").write_text("track_id,t,x,y\n")
    with pytest.raises(intent.TrackTableError, match="empty"):
        intent.read_tracks(tmp_path / "header.csv")


def test_unknown_format_and_missing_file(tmp_path):
    (tmp_path / "a.xlsx").write_text("x")
    with pytest.raises(intent.TrackTableError, match="unknown format"):
        intent.read_tracks(tmp_path / "a.xlsx")
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        intent.read_tracks(tmp_path / "nope.csv")


def test_position_only_table_loads(tmp_path):
    out = intent.read_tracks(_write(tmp_path, good_table()[["track_id", "t", "x", "y"]]))
    assert intent.available_feature_sets(out) == ["f1", "f3", "fa", "f3a"]


def test_sensor_pose_refuses_degrees_and_millimetres():
    with pytest.raises(ValueError, match="deg2rad"):
        intent.SensorPose(1.2, pitch_rad=20.0)
    with pytest.raises(ValueError, match="millimetres"):
        intent.SensorPose(1200.0)


# ------------------------------------------------------------------ bad CSV inputs

def test_centimetres_get_their_own_fix_and_millimetres_keep_theirs(tmp_path):
    df = good_table()
    df[["x", "y"]] *= 100
    with pytest.raises(intent.TrackTableError, match="centimetres.*divide x and y by 100\\b"):
        intent.read_tracks(_write(tmp_path, df))
    df[["x", "y"]] *= 10
    with pytest.raises(intent.TrackTableError, match="millimetres.*divide x and y by 1000"):
        intent.read_tracks(_write(tmp_path, df))


def test_infinite_positions_are_refused_naming_the_line(tmp_path):
    df = good_table()
    df.loc[1, "x"] = np.inf
    with pytest.raises(intent.TrackTableError,
                       match=r"rec.csv: column 'x' is infinite in 1 row\(s\), first at line 3 "
                             r"of the file: inf\. .*NaN"):
        intent.read_tracks(_write(tmp_path, df))


@pytest.mark.parametrize("factor, unit, text", [(1e3, "milliseconds", "1000"),
                                                (1e6, "microseconds", "1e6"),
                                                (1e9, "nanoseconds", "1e9")])
def test_time_not_in_seconds_is_refused_with_the_divisor(tmp_path, factor, unit, text):
    df = good_table()
    df["t"] *= factor
    with pytest.raises(intent.TrackTableError, match=rf"rec.csv: column 't' steps by .*{unit}"
                                                     rf".*divide t by {text}\."):
        intent.read_tracks(_write(tmp_path, df))


def test_a_table_of_single_rows_is_refused(tmp_path):
    with pytest.raises(intent.TrackTableError, match=r"rec.csv: every track has a single row "
                                                     r"\(1 rows, 1 tracks\)"):
        intent.read_tracks(_write(tmp_path, good_table().iloc[:1]))


def test_a_binary_file_named_csv_is_refused(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"PAR1\xba\xff\x00\x15binary")
    with pytest.raises(intent.TrackTableError, match=r"rec.csv: not a text CSV.*Parquet"):
        intent.read_tracks(path)


@pytest.mark.parametrize("sep, name", [(";", "semicolons"), ("\t", "tabs")])
def test_a_csv_with_another_separator_names_it(tmp_path, sep, name):
    path = tmp_path / "rec.csv"
    good_table().to_csv(path, index=False, sep=sep)
    with pytest.raises(intent.TrackTableError, match=rf"separated by {name}.*sep="):
        intent.read_tracks(path)


def test_scattered_nan_yaw_is_kept_and_counted(tmp_path, caplog):
    df = good_table()
    df.loc[1, "head_yaw"] = np.nan
    with caplog.at_level("WARNING", logger="intent"):
        out = intent.read_tracks(_write(tmp_path, df))
    assert out.attrs["load_report"]["rows_nan_head_yaw"] == 1
    assert out.attrs["load_report"]["rows_nan_torso_yaw"] == 0
    assert "1 rows have no head_yaw (first at line 3 of the file)" in caplog.text


def test_conflicting_timestamps_name_the_track_as_written_and_the_line(tmp_path):
    df = good_table()
    df.loc[2, "t"] = 0.1
    with pytest.raises(intent.TrackTableError) as err:
        intent.read_tracks(_write(tmp_path, df))
    msg = str(err.value)
    assert "np.int64" not in msg and "track 1 has two different rows" in msg
    assert "line 3 of the file" in msg or "line 4 of the file" in msg


def test_a_dataframe_names_its_0_based_row():
    df = good_table().astype({"x": object})
    df.loc[1, "x"] = "oops"
    with pytest.raises(intent.TrackTableError, match=r"row 1 \(0-based\)"):
        intent.validate_tracks(df)


def _one_body_doc(joints, t_usec=1_000_000):
    return {"frames": [{"timestamp_usec": t_usec, "frame_id": 0,
                        "bodies": [{"body_id": 1, "joint_positions": joints}]}]}


_GOOD_MM = (intent.SensorPose(1.0).robot_to_camera(body_joints(2.0, 0.0, np.pi, np.pi))
            * 1000.0).tolist()


@pytest.mark.parametrize("doc, match", [
    ({"frames": [1, 2]}, r"frames\[0\]: a frame is int 1, not an object|a frame is int 1, not an object at frames\[0\]"),
    ({"frames": [{"timestamp_usec": 0, "bodies": 3}]}, r"'bodies' is not a list at frames\[0\]"),
    ({"frames": [{"timestamp_usec": 0, "bodies": ["me"]}]}, r"a body is str, not an object at frames\[0\].bodies\[0\]"),
    ({"frames": [{"timestamp_usec": "soon", "bodies": []}]},
     r"'timestamp_usec' is 'soon', not a number at frames\[0\]"),
    (_one_body_doc([[1, 2, 3]] * 31 + [[1, 2]]),
     r"joint 31 has 2 values, not 3 \(\[x, y, z\] in mm\) at frames\[0\].bodies\[0\].joint_positions"),
    (_one_body_doc([["1", "2", "x"]] * 32),
     r"joint 0 holds '1' \(str\), not a number at frames\[0\].bodies\[0\].joint_positions"),
    (_one_body_doc([[1, 2, 3]] * 31 + [5]), r"joint 31 is int 5, not \[x, y, z\]"),
])
def test_kinect_json_of_the_wrong_shape_names_the_place(tmp_path, doc, match):
    """``frames: [1, 2]``, ragged joints and strings for numbers are refused with the file and
    the key path (not a TypeError, numpy's "inhomogeneous shape" or "could not convert string
    to float")."""
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(intent.TrackTableError, match=match) as err:
        intent.read_tracks(path, sensor_pose=intent.SensorPose(1.0))
    assert "bad.json: not Azure Kinect offline_processor JSON" in str(err.value)


def test_kinect_joints_in_metres_are_refused_millimetres_load(tmp_path):
    """Joints in metres (everyone at the sensor) do not load silently. A body 2 m ahead in
    millimetres loads at x = 2; the same body in metres is refused with the factor."""
    pose = intent.SensorPose(1.0)
    mm = tmp_path / "mm.json"
    mm.write_text(json.dumps(_one_body_doc(_GOOD_MM)))
    assert intent.read_tracks(mm, sensor_pose=pose).loc[0, "x"] == pytest.approx(2.0, abs=0.02)
    metres = tmp_path / "m.json"
    metres.write_text(json.dumps(_one_body_doc((np.asarray(_GOOD_MM) / 1000).tolist())))
    with pytest.raises(intent.TrackTableError,
                       match=r"m.json: joint_positions lie 2.\d+ from the camera.*no nearer than "
                             r"250 mm.*metres.*multiply every joint_positions value by 1000"):
        intent.read_tracks(metres, sensor_pose=pose)


def test_frame_ordered_formats_count_the_resort_without_a_warning(tmp_path, caplog):
    """Kinect JSON lists bodies frame by frame, so sorting by track is expected:
    the re-sort is in the load report, and the "not sorted" warning is for track tables."""
    pose = intent.SensorPose(1.0)
    frames = [[(7, body_joints(2.0, 0.0, np.pi, np.pi)), (9, body_joints(3.0, 1.0, np.pi, np.pi))]] * 3
    path = tmp_path / "rec.json"
    path.write_text(json.dumps(kinect_doc(frames, pose)))
    with caplog.at_level("WARNING", logger="intent"):
        df = intent.read_tracks(path, sensor_pose=pose)
    assert df.attrs["load_report"]["rows_resorted"] == 4
    assert "not sorted" not in caplog.text
    _write(tmp_path, df.iloc[::-1], "rev.csv")
    with caplog.at_level("WARNING", logger="intent"):
        intent.read_tracks(tmp_path / "rev.csv")
    assert "not sorted by (track_id, t); sorted them" in caplog.text


def _events(tmp_path, text, name="rec.events.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text, match", [
    ("person,time\n1,3.0\n", r"needs columns track_id and t \(s\); \['track_id', 't'\] missing, "
                             r"found \['person', 'time'\]"),
    ("track_id;t\n1;3.0\n", r"separated by semicolons.*sep=';'"),
    ("track_id,t\n1,3.0\n1,soon\n", r"t 'soon' on line 3 is not a finite number of seconds"),
    ("track_id,t\nseven,3.0\n", r"track_id 'seven' on line 2 is not a number.*track ids are numbers"),
    ("track_id,t\n1,100100\n", r"'t' is in milliseconds, divide it by 1000"),
    ("track_id,t\n1,100100000000\n", r"'t' is in nanoseconds, divide it by 1e9"),
    ("track_id,t\n1,5000\n", r"none of the 1 events.*same clock"),
])
def test_events_sidecar_bad_input_is_named(tmp_path, text, match):
    """Wrong columns, text ids, non-numeric t and t in ms or ns are refused with the file, the
    line or column and the fix (not pandas' merge error, a TypeError or "only one class")."""
    tracks = good_table().assign(t=lambda d: d["t"] + 100.0)      # 100.0 - 100.2 s
    path = _events(tmp_path, text)
    with pytest.raises(intent.TrackTableError, match=match) as err:
        intent.read_events(path, tracks)
    assert "rec.events.csv" in str(err.value)


def test_events_ids_as_text_are_converted_and_blank_rows_counted(tmp_path, caplog):
    tracks = good_table()
    path = _events(tmp_path, "track_id,t\n\"1\",1.5\n,2.0\n2,\n")
    with caplog.at_level("WARNING", logger="intent"):
        ev = intent.read_events(path, tracks)
    assert ev["track_id"].tolist() == [1] and ev["t"].tolist() == [1.5]
    assert ev.attrs["events_report"] == {"events_rows_in": 3, "events_blank_dropped": 2}
    assert "dropped 2 events with an empty track_id or t (first on line 3)" in caplog.text
    # string track ids in the recording: numeric event ids become the same strings
    named = tracks.assign(track_id=tracks["track_id"].map({1: "1", 2: "2"}))
    ev2 = intent.read_events(_events(tmp_path, "track_id,t\n2,1.0\n", "b.csv"), named)
    assert ev2["track_id"].tolist() == ["2"]


def test_label_by_events_refuses_ids_of_another_kind():
    from conftest import walker
    seqs = intent.segment(walker(track_id=1))
    with pytest.raises(ValueError, match=r"events' track_id are text \(e.g. '1'\) but the "
                                         r"sequences' are numbers \(e.g. 1\).*intent.read_events"):
        intent.label_by_events(seqs, pd.DataFrame({"track_id": ["1"], "t": [1.0]}))
