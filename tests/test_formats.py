"""Standard trajectory formats in (intent.formats, `python -m intent convert`): each format's
time base and columns, the frame rate from the file or the flag, the robot frame, the errors."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import intent
from intent import places
from intent.cli import main
from intent.formats import detect_format, read_trajectories, to_robot_frame
from intent.schema import TrackTableError


def _frames4(path, step=10):
    rows = [(k * step, pid, 1.0 + 0.4 * k + pid, 2.0) for pid in (1, 2) for k in range(6)]
    path.write_text("\n".join(" ".join(str(v) for v in r) for r in rows) + "\n")
    return path


def test_frames4_times_are_frames_over_the_frame_rate(tmp_path):
    p = _frames4(tmp_path / "students.txt")
    assert detect_format(p) == "frames4"
    t = read_trajectories(p, fps=25.0)
    assert list(t.columns) == ["track_id", "t", "x", "y"] and t.attrs["fps"] == 25.0
    np.testing.assert_allclose(np.diff(t[t.track_id == 1]["t"]), 0.4)
    with pytest.raises(TrackTableError, match=r"give its frame rate \(fps=, --fps"):
        read_trajectories(p)


def test_trajnetpp_reads_the_frame_rate_from_its_scenes(tmp_path):
    p = tmp_path / "biwi_hotel.ndjson"
    lines = [{"scene": {"id": 0, "p": 7, "s": 100, "e": 150, "fps": 2.5, "tag": 1}}]
    lines += [{"track": {"f": 100 + 10 * k, "p": 7, "x": 0.5 * k, "y": 1.0}} for k in range(6)]
    p.write_text("\n".join(json.dumps(d) for d in lines) + "\n")
    assert detect_format(p) == "trajnetpp"
    t = read_trajectories(p)
    # rows every 10 video frames at 2.5 rows/s: 25 frames/s, so frame 100 is t = 4 s
    assert t.attrs["fps"] == 25.0 and t["t"].iloc[0] == pytest.approx(4.0)
    np.testing.assert_allclose(np.diff(t["t"]), 0.4)
    # two tracks on offset frames (each every 10 frames): the rate is still 25
    off = tmp_path / "offset.ndjson"
    rows = lines[:1] + [{"track": {"f": 100 + 10 * k + 5 * p, "p": p, "x": 0.5 * k, "y": 1.0}}
                        for p in (1, 2) for k in range(6)]
    off.write_text("\n".join(json.dumps(d) for d in rows) + "\n")
    assert read_trajectories(off).attrs["fps"] == 25.0
    bare = tmp_path / "bare.ndjson"
    bare.write_text("\n".join(json.dumps(d) for d in lines[1:]) + "\n")
    with pytest.raises(TrackTableError, match="give its frame rate"):
        read_trajectories(bare)
    assert read_trajectories(bare, fps=25.0)["t"].iloc[0] == pytest.approx(4.0)
    bad = tmp_path / "bad.ndjson"
    bad.write_text('{"track": {"f": 1, "p": 1, "x": 0}}\n')
    with pytest.raises(TrackTableError, match=r"bad.ndjson, line 1: a track row needs"):
        read_trajectories(bad)


def test_csv_with_times_or_frames_and_its_missing_columns_named(tmp_path):
    p = tmp_path / "tracks.csv"
    pd.DataFrame({"Ped": [1, 1, 2], "Time": [0.0, 0.5, 0.2], "X": [0, 1, 2], "Y": [0, 0, 1]}
                 ).to_csv(p, index=False)
    assert detect_format(p) == "csv"
    t = read_trajectories(p)
    assert t["t"].tolist() == [0.0, 0.5, 0.2] and t.attrs["fps"] is None
    f = tmp_path / "frames.csv"
    pd.DataFrame({"id": [1, 1], "frame": [0, 6], "x": [0, 1], "y": [0, 0]}).to_csv(f, index=False)
    assert read_trajectories(f, fps=15.0)["t"].tolist() == [0.0, 0.4]
    with pytest.raises(TrackTableError, match="numbers frames"):
        read_trajectories(f)
    g = tmp_path / "nox.csv"
    pd.DataFrame({"id": [1], "t": [0.0], "y": [0.0]}).to_csv(g, index=False)
    with pytest.raises(TrackTableError, match=r"missing x \(columns found: id, t, y\)"):
        read_trajectories(g)


def test_an_ambiguous_file_asks_for_the_format(tmp_path):
    p = tmp_path / "five.txt"
    p.write_text("1 2 3 4 5\n")
    with pytest.raises(TrackTableError, match="give the format"):
        detect_format(p)
    b = tmp_path / "rec.gz"
    b.write_bytes(b"\x1f\x8b\x08\x00\xff\xfe\xfa")
    with pytest.raises(TrackTableError, match="rec.gz: not a text file"):
        detect_format(b)
    with pytest.raises(ValueError, match="unknown trajectory format 'kitti'"):
        read_trajectories(p, format="kitti")


def test_the_robot_frame_is_x_forward_y_left(tmp_path):
    w = pd.DataFrame({"track_id": [1, 1], "t": [0.0, 0.4], "x": [1.0, 0.0], "y": [3.0, 2.0]})
    r = to_robot_frame(w, robot_xy=(1.0, 2.0), robot_yaw_rad=np.pi / 2)
    # the robot at (1, 2) facing world +y: (1, 3) is 1 m ahead, (0, 2) 1 m to its left
    np.testing.assert_allclose(r[["x", "y"]].to_numpy(), [[1.0, 0.0], [0.0, 1.0]], atol=1e-12)
    m = to_robot_frame(w, robot_xy=(1.0, 2.0), robot_yaw_rad=np.pi / 2, world_right_handed=False)
    np.testing.assert_allclose(m["y"].to_numpy(), [0.0, -1.0], atol=1e-12)


def test_convert_a_shared_recording_at_a_place_gives_the_places_tracks(ucy_dir, tmp_path,
                                                                         capsys):
    out = tmp_path / "zara01.csv"
    src = ucy_dir / "zara01" / "obsmat.txt"
    assert main(["convert", str(src), str(out), "--place", "zara01_door"]) == 0
    text = capsys.readouterr().out
    assert "as obsmat at 25 frames/s" in text and "place zara01_door" in text
    got = intent.read_tracks(out).sort_values(["track_id", "t"]).reset_index(drop=True)
    want = places.place_tracks("zara01_door").sort_values(["track_id", "t"]).reset_index(drop=True)
    np.testing.assert_allclose(got[["t", "x", "y"]].to_numpy(), want[["t", "x", "y"]].to_numpy(),
                               atol=1e-9)


def test_convert_needs_the_robots_pose(tmp_path, capsys):
    p = _frames4(tmp_path / "s.txt")
    assert main(["convert", str(p), str(tmp_path / "o.csv"), "--fps", "25"]) == 1
    assert "--robot X Y YAW" in capsys.readouterr().err
    with pytest.raises(SystemExit):                            # two numbers: a usage error
        main(["convert", str(p), str(tmp_path / "o.csv"), "--robot", "1", "2"])
    assert main(["convert", str(p), str(tmp_path / "o.csv"), "--fps", "25", "--robot",
                 "-1.5", "2", "0"]) == 0                        # negative numbers parse
    t = intent.read_tracks(tmp_path / "o.csv")
    assert t["track_id"].nunique() == 2 and t["x"].min() == pytest.approx(3.5)
    capsys.readouterr()
    assert main(["convert", str(p), str(tmp_path / "o.csv"), "--fps", "25", "--place",
                 "zara_door"]) == 1
    assert "pools several recordings" in capsys.readouterr().err
