"""A place a user adds for their own recording (README, "A place of your own"), and the survey
of a place (intent.places.survey): tracker breaks, what the camera sees, how people enter, the
time base, the counts around the point. Every recording here is built in the test."""
from __future__ import annotations

import json

import numpy as np
import pytest

from intent import places


def _write_obsmat(path, tracks, fps: float = 25.0):
    """``tracks``: {id: [(t s, x m, y m), ...]} -> an obsmat.txt (frame = t * fps)."""
    rows = [[t * fps, tid, x, 0.0, y, 0.0, 0.0, 0.0]
            for tid, pts in tracks.items() for t, x, y in pts]
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, np.array(rows))
    return path


def _walk(start, end, t0: float, speed: float = 1.0, hz: float = 2.5):
    start, end = np.asarray(start, float), np.asarray(end, float)
    n = max(2, int(np.linalg.norm(end - start) / speed * hz) + 1)
    return [(t0 + i / hz, *(start + (end - start) * i / (n - 1))) for i in range(n)]


def _recording(root):
    """Three people walk 6 m straight to a door at (10, 10) and go through it; three walk
    past it 2.5 m away; one more walks to the door, breaks 1 s there and goes on as track 8."""
    door = np.array([10.0, 10.0])
    tracks = {}
    for k in range(3):
        tracks[k + 1] = _walk(door + [6.0, 0.2 * k], door + [0.3, 0.0], t0=10.0 * k)
        tracks[k + 4] = _walk(door + [-6.0, 2.5], door + [6.0, 2.5], t0=5.0 + 10.0 * k)
    tracks[7] = _walk(door + [0.0, 6.0], door + [0.2, 0.4], t0=40.0)
    tracks[8] = _walk(door + [0.5, 0.5], door + [6.0, 6.0], t0=tracks[7][-1][0] + 1.0)
    return _write_obsmat(root / "my_recording" / "obsmat.txt", tracks)


def _door(root, **kw):
    doc = {"name": "my_door", "recording": str(root / "my_recording"),
           "origin_xy_m": [10.0, 10.0], "heading_rad": 0.0, "world_right_handed": True,
           "rule": "track_end_within", "radius_m": 1.0, "social_radius_m": 4.0,
           "reasoning": "the door of my lab"}
    doc.update(kw)
    return doc


def test_a_place_of_ones_own_recording_loads_and_counts(tmp_path):
    """The README's recipe: a sidecar dict with an absolute recording path -> labelled data."""
    _recording(tmp_path)
    place = places.place_from_dict(_door(tmp_path))
    data, info = places.load_place(place)
    c = places.counts_of(data, info)
    assert (c["sequences"], c["positives"], c["events"]) == (8, 4, 4)
    assert c["fragments_dropped"] is None              # no break check unless asked
    # the same place as a sidecar file, by its path
    side = tmp_path / "my_door.json"
    side.write_text(json.dumps(_door(tmp_path)))
    again, _ = places.load_place(str(side))
    assert again.sequences["label"].tolist() == data.sequences["label"].tolist()
    # a file path to the obsmat works as the recording too
    p2 = places.place_from_dict(_door(tmp_path, recording=str(tmp_path / "my_recording" /
                                                              "obsmat.txt")))
    assert places.counts_of(*places.load_place(p2))["positives"] == 4


def test_tracker_breaks_are_not_exits_and_are_counted(tmp_path):
    """Track 7 ends 0.45 m from the door and track 8 starts 1 s later 0.3 m from that end:
    with the break check it is no event (3 exits left), and the count says so."""
    _recording(tmp_path)
    place = places.place_from_dict(_door(tmp_path, fragment_gap_s=3.0, fragment_radius_m=2.0))
    data, info = places.load_place(place)
    c = places.counts_of(data, info)
    assert (c["positives"], c["events"], c["fragments_dropped"]) == (3, 3, 1)
    assert data.report["track_ends_within"] == 4
    # a shorter gap than the break (0.5 s < 1 s) keeps it an exit
    tight = places.place_from_dict(_door(tmp_path, fragment_gap_s=0.5, fragment_radius_m=2.0))
    assert places.counts_of(*places.load_place(tight))["fragments_dropped"] == 0


@pytest.mark.parametrize("change, message", [
    ({"fragment_gap_s": 3.0}, "'fragment_gap_s' needs 'fragment_radius_m' too"),
    ({"fragment_gap_s": -1.0, "fragment_radius_m": 2.0}, "'fragment_gap_s' must be positive"),
    ({"rule": "dwell", "dwell_s": 5.0, "fragment_gap_s": 3.0, "fragment_radius_m": 2.0},
     "apply to rule 'track_end_within' only"),
])
def test_a_bad_break_check_is_refused_naming_the_key(tmp_path, change, message):
    with pytest.raises(places.PlaceError, match=message):
        places.place_from_dict(_door(tmp_path, **change), source="my_door.json")


def test_neighbour_counts_move_the_point(tmp_path):
    """Moved 1 m toward -x, (9, 10), every end is more than 1 m away (the three straight exits
    at (10.3, 10) 1.3 m, track 7's at (10.2, 10.4) 1.26 m); moved toward +x, (11, 10), all four
    are within 1 m (0.7 m and 0.89 m)."""
    _recording(tmp_path)
    place = places.place_from_dict(_door(tmp_path))
    nb = places.neighbour_counts(place, steps_m=(1.0,))
    at = nb.set_index("direction")
    assert at.loc["point", "positives"] == 4
    assert at.loc["-x", "positives"] == 0          # every end is >= 1.2 m from (9, 10)
    assert at.loc["+x", "positives"] == 4          # (11, 10): the ends at x 10.3 are 0.7 m away
    assert list(nb["step_m"]) == [0.0] + [1.0] * 8


def _camera(root, width=200, height=200, px_per_m=10.0):
    """A top-down camera: H maps image (row, col, 1) to world (x = col / 10, y = 20 - row / 10)
    metres, and a blank reference frame of ``width`` x ``height`` pixels (20 m x 20 m)."""
    import matplotlib.image as mpimg

    s = 1.0 / px_per_m
    H = np.array([[0.0, s, 0.0], [-s, 0.0, height * s], [0.0, 0.0, 1.0]])
    np.savetxt(root / "my_recording" / "H.txt", H)
    mpimg.imsave(root / "my_recording" / "reference.png", np.zeros((height, width, 3)))


def test_visible_share_of_the_social_circle(tmp_path):
    """A 20 m x 20 m frame: a place at its centre (10, 10) sees its 4 m circle whole; at the
    top border (10, 20) half of it."""
    _recording(tmp_path)
    _camera(tmp_path)
    centre = places.place_from_dict(_door(tmp_path))
    border = places.place_from_dict(_door(tmp_path, origin_xy_m=[10.0, 20.0]))
    assert places.image_size(centre) == (200, 200)
    v = places.visible_share(centre).iloc[0]
    assert v["social_area_seen"] == 1.0 and v["social_edge_seen"] == 1.0
    b = places.visible_share(border).iloc[0]
    assert b["social_area_seen"] == pytest.approx(0.5, abs=0.01)
    assert b["social_edge_seen"] == pytest.approx(0.5, abs=0.01)
    assert b["interaction_area_seen"] == pytest.approx(0.5, abs=0.01)


def test_entries_say_where_people_came_into_the_circle(tmp_path):
    """The walkers enter at the circle's edge; track 8 starts 0.7 m from the door, in view
    (inside); with the door at the frame's top border (10, 20), track 8 starts outside the
    frame (image border)."""
    _recording(tmp_path)
    _camera(tmp_path)
    data, info = places.load_place(places.place_from_dict(_door(tmp_path)))
    e = places.entries_table(data, info).set_index("sequence_id")
    by_track = dict(zip(data.sequences["track_id"].astype(int), data.sequences["sequence_id"]))
    assert e.loc[by_track[8], "entry"] == "inside"
    assert e.loc[by_track[1], "entry"] in ("edge", "recording start")
    assert e.loc[by_track[2], "entry"] == "edge"
    assert set(e["entry"]) <= {"edge", "inside", "recording start", "image border"}
    # the same people with the frame moved 10 m down: y = 10.5 is above its top row
    import matplotlib.image as mpimg
    H = np.loadtxt(tmp_path / "my_recording" / "H.txt")
    H[1, 2] -= 10.0
    np.savetxt(tmp_path / "my_recording" / "H.txt", H)
    assert mpimg.imread(tmp_path / "my_recording" / "reference.png").shape[:2] == (200, 200)
    e2 = places.entries_table(data, info).set_index("sequence_id")
    assert e2.loc[by_track[8], "entry"] == "image border"


def test_time_base_reads_the_walking_speed(tmp_path):
    """Walkers at 1 m/s annotated at 2.5 Hz: interval 0.4 s, speed 1.0 m/s; the same file read
    with a clock twice too fast (frames at 50 per s) shows 0.5 m/s."""
    _recording(tmp_path)
    q = places.recording_quirks(places.place_from_dict(_door(tmp_path))).iloc[0]
    assert q["median_interval_s"] == pytest.approx(0.4)
    assert q["median_walking_speed_mps"] == pytest.approx(1.0, abs=0.05)
    fast = tmp_path / "fast"
    tracks = {1: _walk([0, 0], [8, 0], 0.0), 2: _walk([0, 1], [8, 1], 3.0)}
    _write_obsmat(fast / "my_recording" / "obsmat.txt", tracks, fps=50.0)
    q2 = places.recording_quirks(places.place_from_dict(_door(fast))).iloc[0]
    assert q2["median_walking_speed_mps"] == pytest.approx(0.5, abs=0.03)


def _annotated(path, every: int = 6):
    """Two walkers annotated every ``every`` video frames (6: 2.5 Hz at 15 fps): an
    obsmat.txt with integer frame numbers; returns its rows (frame, id, x, 0, y, 0, 0, 0)."""
    rows = [[every * i + f0, tid, 8.0 + 0.3 * i, 0.0, 10.0 + tid, 0.0, 0.0, 0.0]
            for tid, f0 in ((1, 0), (2, 9)) for i in range(12)]
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, np.array(rows), fmt="%g")
    return np.array(rows)


def _place_at(recording, **kw):
    doc = {"name": "my_stand", "recording": recording, "origin_xy_m": [10.0, 10.0],
           "heading_rad": 0.0, "world_right_handed": True, "rule": "dwell", "dwell_s": 5.0,
           "radius_m": 1.0, "social_radius_m": 4.0, "reasoning": "a stand in my lab"}
    doc.update(kw)
    return doc


def _steps_s(tracks):
    return tracks.groupby("track_id")["t"].diff().dropna().to_numpy()


def test_the_frame_rate_is_the_recordings_fps_key(tmp_path):
    rows = _annotated(tmp_path / "rec15" / "obsmat.txt")
    place = places.place_from_dict(_place_at("rec15", fps=15))
    assert place.fps == 15.0
    tracks = places.place_tracks(place, data_dir=tmp_path)
    np.testing.assert_array_equal(np.sort(tracks["t"].to_numpy()), np.sort(rows[:, 0] / 15.0))
    np.testing.assert_allclose(_steps_s(tracks), 0.4, rtol=0, atol=1e-12)
    as_25 = places.place_tracks(places.place_from_dict(_place_at("rec15", fps=25.0)),
                                data_dir=tmp_path)
    np.testing.assert_allclose(_steps_s(as_25), 0.24, rtol=0, atol=1e-12)


def test_without_the_fps_key_the_provenance_rate_else_25_fps(tmp_path):
    _annotated(tmp_path / "rec15" / "obsmat.txt")
    place = places.place_from_dict(_place_at("rec15"))
    assert place.fps is None and places.DEFAULT_FPS == 25.0
    assert places.recording_fps(place, data_dir=tmp_path) == 25.0
    np.testing.assert_allclose(_steps_s(places.place_tracks(place, data_dir=tmp_path)), 0.24,
                               rtol=0, atol=1e-12)
    (tmp_path / "PROVENANCE.md").write_text("- the video runs at 15 fps, annotated every 6 "
                                            "frames (2.5 Hz): t = frame / 15 s.\n")
    assert places.recording_fps(place, data_dir=tmp_path) == 15.0
    np.testing.assert_allclose(_steps_s(places.place_tracks(place, data_dir=tmp_path)), 0.4,
                               rtol=0, atol=1e-12)
    (tmp_path / "rec15" / "PROVENANCE.md").write_text(
        "frames in 25-fps units so that `t = frame / 25` holds; originally t = frame / 9 s\n")
    with pytest.raises(places.PlaceError, match=r"states the frame rates 9, 25 fps.*set 'fps'"):
        places.place_tracks(place, data_dir=tmp_path)
    assert places.recording_fps(places.place_from_dict(_place_at("rec15", fps=15)),
                                data_dir=tmp_path) == 15.0


def test_each_part_of_a_pooled_place_has_its_own_frame_rate(tmp_path):
    _annotated(tmp_path / "rec15" / "obsmat.txt")
    _annotated(tmp_path / "rec25" / "obsmat.txt", every=10)
    for name, rec, fps in (("stand15", "rec15", 15), ("stand25", "rec25", 25)):
        doc = _place_at(str(tmp_path / rec), name=name, fps=fps)
        (tmp_path / f"{name}.json").write_text(json.dumps(doc))
    pooled = places.place_from_dict({"name": "stands", "reasoning": "one stand, two rates",
                                     "combine": [str(tmp_path / "stand15.json"),
                                                 str(tmp_path / "stand25.json")]})
    assert [p.fps for p in pooled.parts] == [15.0, 25.0]
    for part in pooled.parts:
        np.testing.assert_allclose(_steps_s(places.place_tracks(part)), 0.4, rtol=0,
                                   atol=1e-12)


@pytest.mark.parametrize("fps", [0, -15.0, "15", True, [15]])
def test_a_bad_fps_is_refused_naming_the_key(fps):
    with pytest.raises(places.PlaceError,
                       match=r"my_stand.json: 'fps' must be (positive|a finite number)"):
        places.place_from_dict(_place_at("rec15", fps=fps), source="my_stand.json")


def test_the_visible_radius_follows_a_person_from_further_out(tmp_path):
    """Segmented within the 8 m visible radius, a person walking 6 m to the door is seen from
    6 m out instead of 4 m, and the labels are the same people's."""
    _recording(tmp_path)
    place = places.place_from_dict(_door(tmp_path))
    assert place.visible_radius_m == places.DEFAULT_VISIBLE_RADIUS_M == 8.0
    near, _ = places.load_place(place, data_dir=tmp_path)
    far, _ = places.load_place(place, data_dir=tmp_path,
                               segment_radius_m=place.visible_radius_m)

    def first_d(d):
        s = d.samples.groupby("sequence_id")[["x", "y"]].first()
        return pd_hypot(s).max()
    assert first_d(near) <= 4.0 + 1e-9 and first_d(far) > 5.5
    by_track = {str(k): v for k, v in near.sequences.groupby("track_id")["label"].max().items()}
    assert {str(k): v for k, v in far.sequences.groupby("track_id")["label"].max().items()} \
        == by_track


def pd_hypot(s):
    return np.hypot(s["x"].to_numpy(), s["y"].to_numpy())


@pytest.mark.parametrize("value, message", [
    (3.0, r"my_door.json: visible_radius_m=3.0 m must be at least social_radius_m=4.0 m"),
    (0, r"my_door.json: 'visible_radius_m' must be positive")])
def test_a_bad_visible_radius_is_refused_naming_the_key(tmp_path, value, message):
    with pytest.raises(places.PlaceError, match=message):
        places.place_from_dict(_door(tmp_path, visible_radius_m=value), source="my_door.json")
