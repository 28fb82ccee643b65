"""ROS 2 / ROS4HRI bags -> track table: known-answer bags written here, the 16 real
ROS4HRI engagement bags of ../shared, and bad bags that must fail with a clear message."""
from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import mannwhitneyu

import intent
from intent.rosbag import (DEFAULT_TRANSFORMS, RosbagError, StaticTransform, read_ros4hri_bag,
                           ros4hri_expected_levels)
from intent.study.ros4hri import ros4hri_engagement_table, ros4hri_ranking_auroc
from intent.schema import wrap_angle

T0_NS = 1_000_000_000_000_000_000
# camera_link -> optical frame rotation, independent of the package (scipy, (x, y, z, w))
R_LINK_OPT = Rotation.from_quat([-0.5, 0.5, -0.5, 0.5])


# ---------------------------------------------------------------------------------------------
# bags written here, with known answers
# ---------------------------------------------------------------------------------------------

def _write_bag(path, *, tf=(), tf_static=(), strings=(), with_tf_topic=True):
    """A ROS 2 sqlite3 bag. tf / tf_static: lists of (t_ns, parent, child, xyz, Rotation);
    strings: (topic, t_ns, text)."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    def tmsg(t_ns, parent, child, xyz, rot):
        x, y, z, w = rot.as_quat()
        return T["geometry_msgs/msg/TransformStamped"](
            header=T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
                frame_id=parent),
            child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
                rotation=T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)))
    with Writer(path, version=9) as w:
        conns = {}
        def conn(topic, typ):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=ts)
            return conns[topic]
        events = []
        for topic, items in (("/tf_static", tf_static), ("/tf", tf if with_tf_topic else ())):
            for t_ns, *rest in items:
                events.append((t_ns, topic, "tf2_msgs/msg/TFMessage",
                               T["tf2_msgs/msg/TFMessage"](transforms=[tmsg(t_ns, *rest)])))
        for topic, t_ns, text in strings:
            events.append((t_ns, topic, "std_msgs/msg/String", T["std_msgs/msg/String"](data=text)))
        for t_ns, topic, typ, msg in sorted(events, key=lambda e: (e[0], e[1])):
            w.write(conn(topic, typ), t_ns, ts.serialize_cdr(msg, typ))
    return path


def _scene(tmp_path, name="scene"):
    """alice (face f1 + body b1) 2 m ahead, 0.5 m left, head turned 20 deg from facing the
    camera, torso facing it; an anonymous face f2 3 m ahead walking past (facing +y)."""
    n = 10
    stamps = [T0_NS + 10**9 + k * 10**8 for k in range(n)]
    face_link = np.array([2.0, 0.5, 0.3])
    head = math.atan2(-0.5, -2.0) + math.radians(20)
    torso = math.atan2(-0.5, -2.1)
    tf = []
    for k, t in enumerate(stamps):
        # the face in the optical frame: p_opt = R^T p_link, R_opt_face = R^T Rz(head)
        p = R_LINK_OPT.inv().apply(face_link + [0.0, 0.01 * k, 0.0])
        tf.append((t, "camera_color_optical_frame", "face_f1", p,
                   R_LINK_OPT.inv() * Rotation.from_euler("z", head)))
        tf.append((t, "camera_link", "body_b1", (2.1, 0.5 + 0.01 * k, -0.6),
                   Rotation.from_euler("z", torso)))
        p2 = R_LINK_OPT.inv().apply([3.0, -1.0 + 0.1 * k, 0.2])
        tf.append((t + 1000, "camera_color_optical_frame", "face_f2", p2,
                   R_LINK_OPT.inv() * Rotation.from_euler("z", math.pi / 2)))
    strings = [("/humans/persons/alice/face_id", t, "f1") for t in stamps[::3]]
    strings += [("/humans/persons/alice/body_id", t, "b1") for t in stamps[::3]]
    static = [(T0_NS, "camera_link", "camera_depth_frame", (0, 0, 0), Rotation.identity())]
    bag = _write_bag(tmp_path / name, tf=tf, tf_static=static, strings=strings)
    return bag, dict(head=head, torso=torso, n=n)


def test_known_scene_positions_yaws_and_ids(tmp_path):
    bag, truth = _scene(tmp_path)
    df = intent.read_tracks(bag)                     # dispatch on the folder
    rep = df.attrs["load_report"]
    assert sorted(df["track_id"].unique()) == ["alice", "face_f2"]
    a = df[df["track_id"] == "alice"].reset_index(drop=True)
    b = df[df["track_id"] == "face_f2"].reset_index(drop=True)
    assert len(a) == len(b) == truth["n"]
    # alice: position and torso from the body frame, head yaw from the face frame
    np.testing.assert_allclose(a["x"], 2.1, atol=1e-9)
    np.testing.assert_allclose(a["y"], 0.5 + 0.01 * np.arange(10), atol=1e-9)
    np.testing.assert_allclose(a["torso_yaw"], truth["torso"], atol=1e-9)
    np.testing.assert_allclose(a["head_yaw"], truth["head"], atol=1e-9)
    np.testing.assert_allclose(a["t"], 1.0 + 0.1 * np.arange(10), atol=1e-6)
    # the anonymous face: its own position, x axis along +y, no torso
    np.testing.assert_allclose(b["x"], 3.0, atol=1e-9)
    np.testing.assert_allclose(b["y"], -1.0 + 0.1 * np.arange(10), atol=1e-9)
    np.testing.assert_allclose(b["head_yaw"], math.pi / 2, atol=1e-9)
    assert b["torso_yaw"].isna().all()
    assert (a["person_id"] == "alice").all() and (b["person_id"] == "").all()
    assert rep["default_transforms_used"] == ["camera_link -> camera_color_optical_frame"]
    assert rep["rows_with_body"] == 10 and rep["faces_anonymous"] == 1
    assert rep["rows_tf_gap_dropped"] == 0 and rep["rows_out"] == 20
    # torso_from_head fills only the rows without a body
    filled = read_ros4hri_bag(bag, torso_from_head=True)
    f2 = filled[filled["track_id"] == "face_f2"]
    np.testing.assert_allclose(f2["torso_yaw"], f2["head_yaw"])
    # the same table from the metadata.yaml or the .db3 path
    for p in (bag / "metadata.yaml", next(bag.glob("*.db3"))):
        pd.testing.assert_frame_equal(intent.read_tracks(p), df)


def test_known_scene_without_the_default_transform_names_the_missing_link(tmp_path):
    bag, _ = _scene(tmp_path)
    with pytest.raises(RosbagError, match="not connected.*camera_color_optical_frame.*"
                                          "StaticTransform"):
        read_ros4hri_bag(bag, transforms=())
    # a user-given mounting: the camera 1 m ahead of base_link, turned 90 deg left
    mount = StaticTransform("base_link", "camera_link", (1.0, 0.0, 0.0),
                            tuple(Rotation.from_euler("z", math.pi / 2).as_quat()))
    df = read_ros4hri_bag(bag, "base_link", transforms=(*DEFAULT_TRANSFORMS, mount))
    a = df[df["track_id"] == "face_f2"]
    np.testing.assert_allclose(a["x"], 1.0 - (-1.0 + 0.1 * np.arange(10)), atol=1e-9)
    np.testing.assert_allclose(a["y"], 3.0, atol=1e-9)
    np.testing.assert_allclose(wrap_angle(a["head_yaw"]), math.pi, atol=1e-9)


def test_stale_dynamic_link_drops_and_counts(tmp_path):
    """A dynamic camera mount published once, 5 s before the faces: every sample beyond
    max_tf_gap_s is dropped and counted; a larger gap keeps them."""
    t = T0_NS + 10**9
    tf = [(t - 5 * 10**9, "base_link", "camera_link", (0, 0, 0), Rotation.identity())]
    tf += [(t + k * 10**8, "camera_link", "face_a", (1.0, 0.0, 0.0),
            Rotation.from_euler("z", math.pi)) for k in range(5)]
    bag = _write_bag(tmp_path / "stale", tf=tf)
    with pytest.raises(RosbagError, match="every face sample was dropped"):
        read_ros4hri_bag(bag, "base_link", max_tf_gap_s=0.5)
    df = read_ros4hri_bag(bag, "base_link", max_tf_gap_s=10.0)
    assert len(df) == 5 and df.attrs["load_report"]["rows_tf_gap_dropped"] == 0


def test_bag_without_tf_or_faces_is_refused(tmp_path):
    no_tf = _write_bag(tmp_path / "no_tf", strings=[("/humans/persons/p/face_id", T0_NS, "f")])
    with pytest.raises(RosbagError, match=r"no_tf: no /tf topic.*ros2 bag record /tf"):
        intent.read_tracks(no_tf)
    no_face = _write_bag(tmp_path / "no_face", tf=[
        (T0_NS, "map", "camera_link", (0, 0, 0), Rotation.identity())])
    with pytest.raises(RosbagError, match=r"no face frames.*\['camera_link'\].*face_<faceID>"):
        intent.read_tracks(no_face)


# ---------------------------------------------------------------------------------------------
# the real ROS4HRI engagement bags
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ros4hri_bags():
    d = intent.config.SHARED_DATA_DIR / "ros4hri_engagement"
    if not d.exists():
        pytest.skip(f"real-data test needs the ROS4HRI engagement bags in {d} "
                    "(../shared is absent)")
    return d


@pytest.fixture(scope="module")
def engagement_table(ros4hri_bags):
    return ros4hri_engagement_table(ros4hri_bags)


def _bags(d):
    return sorted(p for p in d.iterdir() if (p / "metadata.yaml").is_file())


@pytest.mark.slow
def test_every_real_bag_reads_with_plausible_people(ros4hri_bags):
    expected = ros4hri_expected_levels(ros4hri_bags)
    bags = _bags(ros4hri_bags)
    assert len(bags) == 16
    for bag in bags:
        df = intent.read_tracks(bag)
        rep = df.attrs["load_report"]
        listed = sorted(expected.loc[expected["bag"] == bag.name, "person_id"])
        assert sorted(df["track_id"].unique()) == listed, bag.name
        d = np.hypot(df["x"], df["y"])
        assert d.between(0.3, 5.0).all(), (bag.name, d.min(), d.max())
        assert (df["x"] > 0).all(), bag.name                # people in front of the camera
        assert df["head_yaw"].notna().all() and "torso_yaw" not in df   # no body frames
        # nothing dropped, the bag's own tf used (no default transform needed)
        assert rep["rows_out"] == rep["face_samples"] > 100, bag.name
        assert rep["default_transforms_used"] == [], bag.name
        # the 2-person bags also carry the test's camera_link -> optical link on /tf: tf allows
        # one parent, the camera driver's static calibration is kept and the clash reported
        chain = rep["tf_chains"][next(iter(rep["tf_chains"]))]
        want = "camera_color_optical_frame <- camera_color_frame <- camera_link"
        assert chain.startswith("face_") and want in chain, chain
        assert ("tf_parent_conflicts" in rep) == bag.name.startswith("2p"), bag.name
        assert json.loads(json.dumps(rep))["rows_out"] == len(df)     # report is plain JSON
        assert 0.0 <= df["t"].min() < 1.0 and df["t"].max() < 30.0


@pytest.mark.slow
def test_head_of_engaged_person_points_back_at_the_camera(ros4hri_bags):
    """REP 155: the face frame's x axis points out of the face. A person facing the camera
    has head_yaw ~ atan2(-y, -x). Mean |error| over the frames of each engaged single-person
    bag < 30 deg (half the 60 deg field of view of the engagement score); with the axis read
    backwards (into the head) the same error would be > 150 deg."""
    expected = ros4hri_expected_levels(ros4hri_bags)
    engaged = expected[(expected["expected_level"] == 3) & (expected["group"] == "single_person")]
    errs = []
    for bag in engaged["bag"]:
        df = read_ros4hri_bag(ros4hri_bags / bag)
        back = np.arctan2(-df["y"], -df["x"])
        err = np.degrees(np.abs(wrap_angle(df["head_yaw"] - back))).mean()
        flipped = np.degrees(np.abs(wrap_angle(df["head_yaw"] + np.pi - back))).mean()
        errs.append(err)
        assert err < 30.0, (bag, err)
        assert flipped > 150.0, (bag, flipped)
    assert np.mean(errs) < 20.0


def test_engagement_baseline_ranks_engaged_above_disengaged(engagement_table):
    """The key result: per person, the mean Webb-Lemaignan engagement score over the bag ranks
    the ROS4HRI ENGAGED recordings above the DISENGAGED ones. Rule fixed in advance: one-sided
    exact Mann-Whitney p < 0.05 over the 20 persons (10 engaged, 10 disengaged; note they are
    5 people recorded several times, so the persons are not independent)."""
    t = engagement_table
    assert len(t) == 20 and set(t["expected_level"]) == {1, 3}
    assert (t["n_frames"] > 200).all() and t["duration_s"].between(7.0, 27.0).all()
    assert t["mean_score"].between(0, 1).all() and (t["max_score"] >= t["mean_score"]).all()
    auc = ros4hri_ranking_auroc(t, "mean_score")
    eng = t.loc[t["expected_level"] == 3, "mean_score"]
    dis = t.loc[t["expected_level"] == 1, "mean_score"]
    p = mannwhitneyu(eng, dis, alternative="greater", method="exact").pvalue
    print(f"\nROS4HRI ranking AUROC (mean score, 20 persons) = {auc:.3f}, one-sided p = {p:.4f}")
    assert auc > 0.5 and p < 0.05
    single = t[t["bag"].str.startswith("1p")]
    print(f"single-person bags: AUROC = {ros4hri_ranking_auroc(single):.3f}; max score over "
          f"the bag: AUROC = {ros4hri_ranking_auroc(t, 'max_score'):.3f} (peaks do not rank)")


def test_bad_copies_of_a_real_bag_fail_clearly(ros4hri_bags, tmp_path):
    src = ros4hri_bags / "1p_AA_eng_1"
    bag = tmp_path / "1p_AA_eng_1"
    shutil.copytree(src, bag)
    for p in bag.iterdir():
        p.chmod(0o644)
    bag.chmod(0o755)
    with pytest.raises(RosbagError, match=r"unknown target frame 'base_link'.*'camera_link'.*"
                                          r"'face_959e0'"):
        intent.read_tracks(bag, frame="base_link")
    meta = bag / "metadata.yaml"
    text = meta.read_text()
    meta.write_text(text.replace("storage_identifier: sqlite3", "storage_identifier: foo"))
    with pytest.raises(RosbagError, match=r"storage 'foo' is not supported.*ros2 bag convert"):
        intent.read_tracks(bag)
    meta.unlink()
    with pytest.raises(RosbagError, match=r"1p_AA_eng_1: not a ROS 2 bag: no metadata.yaml.*"
                                          r"1p_AA_eng_1.db3.*ros2 bag reindex"):
        intent.read_tracks(bag / "1p_AA_eng_1.db3")
    with pytest.raises(RosbagError, match="no metadata.yaml"):
        intent.read_tracks(bag)


@pytest.mark.slow
def test_trained_model_ranks_engaged_above_disengaged(tmp_path):
    """A model trained by `python -m intent train info --features f5` (defaults, seed 0) on the
    simulated information robot, replayed online over the 16 real bags (torso yaw taken from
    the head: the bags hold no body frames). Measured: AUROC of the mean probability 0.86 over
    the 20 persons (baseline engagement score: 0.76); the maximum probability ranks at chance
    (0.50): the model is confident on everyone at some point."""
    from intent.__main__ import main
    from intent.study.ros4hri import ros4hri_model_table

    out = tmp_path / "info.pt"
    assert main(["train", "info", "--features", "f5", "--out", str(out)]) == 0
    tab = ros4hri_model_table(out)
    assert len(tab) == 20 and (tab["n_steps"] > 0).all()
    assert set(tab["expected"]) == {"ENGAGED", "DISENGAGED"}
    auc = ros4hri_ranking_auroc(tab, "mean_proba")
    assert auc > 0.75, auc
    assert ros4hri_ranking_auroc(tab, "max_proba") < 0.65     # honest: max does not rank


@pytest.mark.parametrize("text, match", [
    ("rosbag2_bagfile_information: {version: 5, [unclosed\n",
     r"metadata.yaml: not ROS 2 bag metadata \(.* at line \d+, column \d+\).*ros2 bag reindex"),
    ("just a string\n", r"not ROS 2 bag metadata \(the document is not a mapping"),
    ("other_key: 1\n", r"not ROS 2 bag metadata \(no key 'rosbag2_bagfile_information'\)"),
])
def test_broken_metadata_yaml_is_named_without_parser_reprs(tmp_path, text, match):
    """A broken metadata.yaml is named by its line and column, or the missing key, and the fix,
    never by a parser repr like ``<yaml.error.Mark object at 0x...>``."""
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text(text)
    (bag / "bag_0.db3").write_bytes(b"")
    with pytest.raises(RosbagError, match=match) as err:
        intent.read_tracks(bag)
    assert "object at 0x" not in str(err.value) and "Mark" not in str(err.value)


def test_a_bag_read_again_is_parsed_once_until_it_changes(tmp_path, monkeypatch):
    """Within a process a bag is parsed once per version (its files' times and sizes) and
    arguments; ``torso_from_head`` is applied after, so both readings share the parse; the
    reports are copies; a bag written again is parsed again."""
    import intent.rosbag as rb

    bag, _ = _scene(tmp_path)
    parsed = []
    real = rb._read_tf_and_ids
    monkeypatch.setattr(rb, "_read_tf_and_ids", lambda b, t: parsed.append(b) or real(b, t))
    plain = read_ros4hri_bag(bag)
    filled = read_ros4hri_bag(bag, torso_from_head=True)
    again = read_ros4hri_bag(bag)
    assert len(parsed) == 1
    pd.testing.assert_frame_equal(again, plain, check_exact=True)
    assert plain["torso_yaw"].isna().any() and not filled["torso_yaw"].isna().any()
    again.attrs["load_report"]["rows_out"] = -1           # a copy: the next reading keeps 20
    assert read_ros4hri_bag(bag).attrs["load_report"]["rows_out"] == 20
    read_ros4hri_bag(bag, max_tf_gap_s=0.25)              # other arguments: parsed again
    assert len(parsed) == 2
    _scene(tmp_path / "other")                            # another bag, then this one rewritten
    import shutil
    shutil.rmtree(bag)
    shutil.copytree(tmp_path / "other" / "scene", bag)
    read_ros4hri_bag(bag)
    assert len(parsed) == 3


def test_the_engagement_table_is_built_once_per_version_of_the_bags(ros4hri_bags, tmp_path,
                                                                    monkeypatch):
    """Reports 07 and 08 both show the table: the second call (another process in a run)
    reads the disk cache; a bag written again, or ``cache=False``, builds it again."""
    import shutil

    import intent.study.ros4hri as r4

    monkeypatch.setattr(r4, "CACHE_DIR", tmp_path / "cache")
    data = tmp_path / "bags"
    data.mkdir()
    for b in _bags(ros4hri_bags)[:2]:
        shutil.copytree(b, data / b.name)
    shutil.copy(ros4hri_bags / "list_of_bags.json", data)
    built = []
    real = r4._engagement_table
    monkeypatch.setattr(r4, "_engagement_table", lambda *a: built.append(a) or real(*a))
    first = r4.ros4hri_engagement_table(data)
    again = r4.ros4hri_engagement_table(data)
    assert len(built) == 1 and len(first) >= 2
    pd.testing.assert_frame_equal(again, first, check_exact=True)
    pd.testing.assert_frame_equal(r4.ros4hri_engagement_table(data, cache=False), first,
                                  check_exact=True)
    assert len(built) == 2
    bag = next(p for p in data.iterdir() if (p / "metadata.yaml").is_file())
    (bag / "metadata.yaml").write_text((bag / "metadata.yaml").read_text() + "\n")
    r4.ros4hri_engagement_table(data)
    assert len(built) == 3


def test_tf_lookup_is_causal_it_takes_the_latest_transform_at_or_before_t():
    """A transform stamped after t was not known at t, however near: the lookup takes the
    latest one at or before t, and none before the first or beyond the allowed gap."""
    from intent.tf_tree import Link

    link = Link("map")
    for stamp, x in ((0.0, 1.0), (1.0, 2.0)):
        m = np.eye(4)
        m[0, 3] = x
        link.stamps.append(stamp)
        link.mats.append(m)
    link.finish()
    assert link.at(0.9, max_gap_s=2.0)[0, 3] == 1.0        # nearer to 1.0 s, but later
    assert link.at(1.0, max_gap_s=2.0)[0, 3] == 2.0
    assert link.at(-0.1, max_gap_s=2.0) is None             # nothing received yet
    assert link.at(0.9, max_gap_s=0.5) is None              # the last one is too old
