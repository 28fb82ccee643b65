"""Places of the real recordings (intent.places): sidecars, frame, labels and counts."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import intent
from intent import places
from intent.config import SHARED_DATA_DIR

SHIPPED = ("edin_01Jul_staircase", "edin_24Aug_staircase", "edin_staircase", "eth_hotel_bench",
           "eth_hotel_tram_side", "eth_hotel_waiting", "students01_stand", "zara01_door",
           "zara02_door", "zara_door")
#: the shipped places with at least 30 positive sequences (three places, three recordings)
STUDIED = ["edin_staircase", "students01_stand", "zara_door"]
RECORDINGS = ("ucy_zara", "eth_hotel", "ucy_students01", "edinburgh_forum")


@pytest.fixture(scope="module")
def shared():
    missing = [r for r in RECORDINGS if not (SHARED_DATA_DIR / r).exists()]
    if missing:
        pytest.skip(f"real-data test needs {', '.join(missing)} in {SHARED_DATA_DIR} "
                    "(../shared/data is absent; set INTENT_SHARED_DATA)")
    return SHARED_DATA_DIR


@pytest.fixture(scope="module")
def counts(shared):
    return places.place_counts().set_index("place")


def _door(**kw):
    doc = {"name": "d", "recording": "ucy_zara/zara01", "origin_xy_m": [2.0, 5.0],
           "heading_rad": 0.5, "world_right_handed": True, "rule": "track_end_within",
           "radius_m": 1.0, "social_radius_m": 4.0, "reasoning": "test"}
    doc.update(kw)
    return doc


def test_every_sidecar_loads_and_validates():
    assert tuple(places.list_places()) == SHIPPED
    for name in SHIPPED:
        p = places.get_place(name)
        assert p.name == name and p.reasoning.strip()
        if isinstance(p, places.CombinedPlace):
            assert [q.name for q in p.parts] == {
                "zara_door": ["zara01_door", "zara02_door"],
                "edin_staircase": ["edin_01Jul_staircase", "edin_24Aug_staircase"]}[name]
            continue
        assert p.rule in places.RULES
        assert p.radius_m == 1.0 and p.social_radius_m == 4.0 and p.window_s == 10.0
        assert p.fps == 25.0
        assert (p.dwell_s == 5.0) == (p.rule == "dwell")
        assert -np.pi <= p.heading_rad <= np.pi
        assert (p.path.parent / f"{name}.json") == p.path
    with pytest.raises(KeyError, match="unknown place 'nowhere'; shipped places"):
        places.get_place("nowhere")


@pytest.mark.parametrize("change, message", [
    ({"rule": "touch"}, r"unknown rule 'touch'; use one of \['track_end_within', 'dwell'\]"),
    ({"radius_m": -1.0}, "'radius_m' must be positive"),
    ({"radius_m": 5.0}, "must be smaller than social_radius_m=4.0"),
    ({"origin_xy_m": [1.0]}, r"'origin_xy_m' must be a list of two finite numbers"),
    ({"heading_rad": "north"}, "'heading_rad' must be a finite number"),
    ({"world_right_handed": "yes"}, "'world_right_handed' must be true or false"),
    ({"rule": "dwell"}, "rule 'dwell' needs 'dwell_s'"),
    ({"dwell_s": 5.0}, "'dwell_s' is only used by rule 'dwell'"),
])
def test_malformed_sidecar_fails_naming_the_key(change, message):
    with pytest.raises(places.PlaceError, match=message):
        places.place_from_dict(_door(**change), source="bad.json")


def test_malformed_sidecar_files(tmp_path):
    doc = _door(name="x")
    del doc["heading_rad"]
    (tmp_path / "x.json").write_text(json.dumps(doc))
    with pytest.raises(places.PlaceError, match=r"x.json: missing key\(s\) \['heading_rad'\]"):
        places.read_place(tmp_path / "x.json")
    (tmp_path / "y.json").write_text(json.dumps(_door(name="x")))
    with pytest.raises(places.PlaceError, match="'name' is 'x' but the file is y.json"):
        places.read_place(tmp_path / "y.json")
    (tmp_path / "z.json").write_text("{not json")
    with pytest.raises(places.PlaceError, match="z.json: invalid JSON"):
        places.read_place(tmp_path / "z.json")
    with pytest.raises(places.PlaceError, match="'combine' must list at least two place names"):
        places.place_from_dict({"name": "p", "combine": ["zara01_door"], "reasoning": "r"})
    with pytest.raises(places.PlaceError, match="differ in 'rule'"):
        places.place_from_dict({"name": "p", "combine": ["zara01_door", "eth_hotel_bench"],
                                "reasoning": "r"})


@pytest.mark.parametrize("right_handed", [True, False])
@pytest.mark.parametrize("heading", [0.0, 0.7, 2.19, -2.5])
def test_frame_transform_known_answers(heading, right_handed):
    p = places.place_from_dict(_door(origin_xy_m=[3.0, -1.0], heading_rad=heading,
                                     world_right_handed=right_handed))
    c, s = np.cos(heading), np.sin(heading)
    # 2 m along the heading -> (2, 0); the origin -> (0, 0)
    x, y = p.to_robot(3.0 + 2 * c, -1.0 + 2 * s)
    assert (x, y) == pytest.approx((2.0, 0.0), abs=1e-12)
    assert p.to_robot(3.0, -1.0) == pytest.approx((0.0, 0.0), abs=1e-12)
    # 1.5 m at +90 deg from the heading in world terms: the robot's left in a right-handed
    # world, its right in a mirrored one
    x, y = p.to_robot(3.0 - 1.5 * s, -1.0 + 1.5 * c)
    assert x == pytest.approx(0.0, abs=1e-12)
    assert y == pytest.approx(1.5 if right_handed else -1.5)


def test_missing_recording_names_the_path_and_the_fix(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"zara01/obsmat.txt is missing.*INTENT_SHARED_DATA"):
        places.load_place("zara01_door", data_dir=tmp_path)


def test_track_end_events_known_answer():
    tracks = pd.DataFrame({"track_id": [1, 1, 2, 2, 3], "t": [0.0, 0.4, 0.0, 0.4, 1.0],
                           "x": [3.0, 0.5, 0.2, 3.0, 0.99], "y": [0.0, 0.5, 0.0, 0.0, 0.0]})
    ev = places.track_end_events(tracks, radius_m=1.0)
    assert ev.to_dict("list") == {"track_id": [1, 3], "t": [0.4, 1.0]}


def test_sidecar_frames_agree_with_the_homography_and_the_data(shared):
    """world_right_handed from the sign of H's Jacobian; heading_rad = heading_from_data."""
    for name in SHIPPED:
        p = places.get_place(name)
        if isinstance(p, places.CombinedPlace):
            continue
        H = places.read_homography(p)
        assert places.world_is_right_handed(H, p.origin_xy_m) is p.world_right_handed, name
        col, row = places.world_to_image(H, [p.origin_xy_m[0]], [p.origin_xy_m[1]],
                                         p.homography_world_offset_m)
        w, h = places.image_size(p)
        assert 0 <= col[0] < w and 0 <= row[0] < h, name          # on the reference frame
        assert places.heading_from_data(p) == pytest.approx(p.heading_rad, abs=0.006), name


def test_obsmat_time_base_is_frame_over_25_for_zara_and_eth(shared):
    """The file's own velocities match dx/dt only with t = frame / 25 s (2.5 Hz, 0.4 s)."""
    for rec in ("ucy_zara/zara01", "ucy_zara/zara02", "eth_hotel"):
        tracks = intent.read_ucy(shared / rec / "obsmat.txt")
        raw = places.read_obsmat(shared / rec / "obsmat.txt")
        step = tracks["t"].diff().where(tracks["track_id"].diff() == 0)
        assert step.median() == pytest.approx(0.4), rec
        errs = []
        for tid in np.unique(raw[:, 1])[:80]:
            r = raw[raw[:, 1] == tid]
            r = r[np.argsort(r[:, 0])]
            if len(r) < 3:
                continue
            dt = np.diff(r[:, 0]) / intent.load.OBSMAT_FPS
            errs.append(np.median(np.abs(np.diff(r[:, 2]) / dt - r[:-1, 5])))
        assert np.median(errs) < 0.1, rec                      # m/s


def test_bad_obsmat_files_are_refused(tmp_path):
    (tmp_path / "six.txt").write_text("1 2 3\n4 5 6\n")
    with pytest.raises(intent.TrackTableError, match="six.txt: expected 8 columns"):
        intent.read_ucy(tmp_path / "six.txt")
    (tmp_path / "text.txt").write_text("1 2 a 4 5 6 7 8\n")
    with pytest.raises(intent.TrackTableError, match="text.txt: not a whitespace-separated table"):
        intent.read_ucy(tmp_path / "text.txt")


def test_load_place_robot_frame_and_reports(shared):
    data, info = places.load_place("zara01_door")
    p, tracks = info["place"], info["tracks"]
    assert "torso_yaw" not in data.samples.columns and "head_yaw" not in data.samples.columns
    assert set(data.samples["recording"]) == {"ucy_zara/zara01"}
    # robot frame: the data's positives end within 1 m of the origin, at the track end
    pos = data.sequences[data.sequences["label"] == 1]
    ends = data.samples.groupby("sequence_id").last().loc[pos["sequence_id"]]
    assert (np.hypot(ends["x"], ends["y"]) <= p.radius_m + 0.15).all()
    assert info["events"]["track_id"].isin(pos["track_id"]).all()
    # every dropped thing counted: rows in = rows used + rows outside the social space
    seg = info["segment_report"]
    assert seg["rows_in"] == info["load_report"]["rows_out"] == len(tracks)
    assert data.report["load_rows_in"] == 5024 and data.report["events_unmatched"] == 0
    assert data.report["sequences"] == seg["sequences"] == data.n_sequences
    # people arrive from the robot's front: positive sequences start at x > 0
    starts = data.samples.groupby("sequence_id").first().loc[pos["sequence_id"]]
    assert (starts["x"] > 0).mean() >= 0.8
    # a dwell place: every positive stayed >= 5 s within 1 m before its interaction
    bench, binfo = places.load_place("eth_hotel_bench")
    assert binfo["events"] is None and bench.report["labeller"].startswith("distance (radius 1.0 m, dwell 5.0 s")
    for sid in bench.sequences.loc[bench.sequences["label"] == 1, "sequence_id"]:
        s = bench.samples[bench.samples["sequence_id"] == sid]
        assert np.hypot(s["x"].iloc[-1], s["y"].iloc[-1]) <= 1.0


def test_place_counts_table_and_the_qualifying_place(shared, counts):
    assert list(counts.index) == list(SHIPPED)
    assert list(counts.columns) == list(places.COUNT_COLUMNS[1:])
    assert (counts["positives"] + counts["negatives"] == counts["sequences"]).all()
    assert counts.loc[counts["qualifies"]].index.tolist() == STUDIED
    for name, row in counts.iterrows():
        side = places.get_place(name).counts
        assert {k: row[k] for k in side} == side, f"{name}: sidecar counts are stale"
        if not row["qualifies"]:
            assert row["positives"] < places.MIN_POSITIVES
            assert row["status"] == f"left out: {row['positives']} positive sequences < 30"
    # the pooled door is the sum of its two clips
    z = counts.loc[["zara01_door", "zara02_door"]].sum()
    for col in ("sequences", "positives", "negatives", "samples"):
        assert counts.loc["zara_door", col] == z[col]


@pytest.mark.slow
def test_qualifying_places_have_enough_positives_and_both_classes(shared):
    for name in places.qualifying_places():
        data, info = places.load_place(name)
        assert data.sequences["label"].sum() >= places.MIN_POSITIVES
        assert set(data.samples["interacts"]) == {0, 1}
        assert data.sequences["sequence_id"].is_unique
        assert data.samples.groupby("sequence_id")["track_id"].nunique().max() == 1
        for fs in ("f1", "f3"):
            assert np.isfinite(intent.feature_matrix(data.samples, fs)).all()
    zara, info = places.load_place("zara_door")
    assert set(zara.sequences["recording"]) == {"ucy_zara/zara01", "ucy_zara/zara02"}
    assert zara.sequences["track_id"].str.match(r"ucy_zara/zara0[12]:\d+$").all()
    assert len(info["parts"]) == 2
