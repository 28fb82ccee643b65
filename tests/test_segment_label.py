"""Segmentation and self-labelling on hand-built tracks with known answers."""
import numpy as np
import pandas as pd
import pytest

import intent
from conftest import passer, walker


def test_walker_who_stays_is_one_positive_sequence_labelled_in_the_last_10_s():
    tracks = walker(speed=1.2, x0=7.0, x_stop=0.5, stand_s=6.0)
    seqs = intent.segment(tracks, rate_hz=10.0)
    assert seqs["sequence_id"].nunique() == 1
    data = intent.label_by_distance(seqs, early_positive="drop")
    (seq,) = data.sequences.itertuples()
    t_enter_1m = (7.0 - 1.0) / 1.2                      # when d first <= 1 m
    assert seq.label == 1
    assert seq.t_interaction == pytest.approx(t_enter_1m + 5.0, abs=0.11)
    assert seq.t_end == pytest.approx(seq.t_interaction, abs=1e-9)   # ends at the interaction
    s = data.samples
    assert (s["interacts"] == 1).all()
    assert s["t"].min() > seq.t_interaction - 10.0                   # only the last 10 s
    assert s["t"].max() == pytest.approx(seq.t_interaction)
    # Entered the social space (4 m) at 2.5 s, only 7.5 s before: nothing is early.
    assert s["t"].min() == pytest.approx((7.0 - 4.0) / 1.2, abs=0.11)
    assert data.report["samples_early_positive_dropped"] == 0
    t_track_end = (7.0 - 0.5) / 1.2 + 6.0                  # stood 6 s at 0.5 m
    assert data.report["samples_after_interaction_dropped"] == pytest.approx(
        (t_track_end - seq.t_interaction) * 10, abs=1.5)


def test_slow_approach_drops_samples_earlier_than_the_window_and_counts_them():
    seqs = intent.segment(walker(speed=0.4, x0=4.5, stand_s=6.0), rate_hz=10.0)
    data = intent.label_by_distance(seqs, early_positive="drop")
    t_int = data.sequences["t_interaction"].iloc[0]
    t_enter = (4.5 - 4.0) / 0.4
    assert t_int == pytest.approx((4.5 - 1.0) / 0.4 + 5.0, abs=0.11)
    assert data.report["samples_early_positive_dropped"] == pytest.approx(
        (t_int - 10.0 - t_enter) * 10, abs=1.5)
    assert data.samples["t"].min() > t_int - 10.0
    assert data.samples["scored"].all()


def test_by_default_early_samples_are_history_kept_from_the_real_start_but_not_scored():
    seqs = intent.segment(walker(speed=0.4, x0=4.5, stand_s=6.0), rate_hz=10.0)
    data = intent.label_by_distance(seqs)
    s = data.samples
    t_int = data.sequences["t_interaction"].iloc[0]
    t_enter = (4.5 - 4.0) / 0.4                             # entered the 4 m space at 1.25 s
    assert s["t"].min() == pytest.approx(t_enter, abs=0.11)  # fed from its real start
    assert data.sequences["t_start"].iloc[0] == pytest.approx(t_enter, abs=0.11)
    early = s["t"] <= t_int - 10.0 + 1e-9
    assert not s.loc[early, "scored"].any() and s.loc[~early, "scored"].all()
    assert set(s.loc[early, "interacts"]) == {0} and set(s.loc[~early, "interacts"]) == {1}
    n_hist = data.report["samples_early_positive_kept_as_history"]
    assert n_hist == int(early.sum()) == pytest.approx((t_int - 10.0 - t_enter) * 10, abs=1.5)
    assert data.report["scored_samples"] == int((~early).sum())
    with pytest.raises(ValueError, match="early_positive"):
        intent.label_by_distance(seqs, early_positive="keep")


def test_keeping_early_samples_labels_them_zero():
    seqs = intent.segment(walker(speed=0.4, x0=4.5), rate_hz=10.0)
    data = intent.label_by_distance(seqs, drop_early_positive=False)
    s = data.samples
    t_int = data.sequences["t_interaction"].iloc[0]
    assert set(s.loc[s["t"] <= t_int - 10.0, "interacts"]) == {0}
    assert data.report["samples_early_positive_kept_as_0"] > 0


def test_passer_by_at_3_m_is_one_negative_sequence():
    data = intent.label_by_distance(intent.segment(passer(lateral=3.0)))
    assert len(data.sequences) == 1
    assert data.sequences["label"].iloc[0] == 0
    assert np.isnan(data.sequences["t_interaction"].iloc[0])
    assert (data.samples["interacts"] == 0).all()


def test_short_stay_within_1_m_is_not_an_interaction():
    data = intent.label_by_distance(intent.segment(walker(stand_s=3.0)))
    assert data.sequences["label"].tolist() == [0]


def test_track_that_leaves_and_comes_back_gives_two_sequences():
    out = passer(lateral=3.0)                   # crosses: in the social space ~5.3 s
    back = passer(lateral=3.0, t0=out["t"].max() + 5.0)
    back["y"] = -back["y"]
    tracks = pd.concat([out, back], ignore_index=True).assign(track_id=5)
    seqs = intent.segment(tracks)
    assert seqs["sequence_id"].nunique() == 2
    assert seqs.attrs["segment_report"]["sequences_split_by_gap"] == 1
    assert set(seqs["track_id"]) == {5}


def test_lost_track_longer_than_max_gap_splits_shorter_gap_bridges():
    tr = passer(lateral=2.0)
    hole = (tr["t"] > 3.0) & (tr["t"] < 3.5)
    assert intent.segment(tr[~hole], max_gap_s=1.0)["sequence_id"].nunique() == 1
    hole = (tr["t"] > 3.0) & (tr["t"] < 5.0)
    assert intent.segment(tr[~hole], max_gap_s=1.0)["sequence_id"].nunique() == 2


@pytest.mark.parametrize("rate_in, jitter", [(2.5, 0.0), (9.0, 0.0), (30.0, 0.004)])
def test_resampling_is_uniform_for_any_input_rate(rate_in, jitter):
    tr = passer(lateral=2.0, rate_hz=rate_in)
    rng = np.random.default_rng(0)
    tr["t"] = tr["t"] + rng.uniform(-jitter, jitter, len(tr))
    seqs = intent.segment(tr, rate_hz=10.0, max_gap_s=1.0)
    assert seqs["sequence_id"].nunique() == 1
    np.testing.assert_allclose(np.diff(seqs["t"]), 0.1, atol=1e-9)
    t_in, y_in = tr["t"].to_numpy(), tr["y"].to_numpy()
    last_at_or_before = np.searchsorted(t_in, seqs["t"].to_numpy() + 1e-10, side="right") - 1
    np.testing.assert_array_equal(seqs["y"], y_in[last_at_or_before])


def test_yaw_is_held_from_the_last_finite_annotation_across_the_pi_wrap():
    tr = pd.DataFrame({"track_id": 1, "t": [0.0, 1.0, 2.0], "x": 2.0, "y": [0.0, 0.1, 0.2],
                       "torso_yaw": [np.nan, np.pi - 0.1, -np.pi + 0.1], "head_yaw": 0.0})
    seqs = intent.segment(tr, rate_hz=2.0)
    np.testing.assert_allclose(seqs["torso_yaw"],
                               [np.nan, np.nan, np.pi - 0.1, np.pi - 0.1, -np.pi + 0.1],
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(seqs["y"], [0.0, 0.0, 0.1, 0.1, 0.2])


def _irregular_annotations(seed: int = 0) -> pd.DataFrame:
    """Two people annotated about every 0.4 s (2.5 Hz, each interval 0.3-0.5 s), walking
    within 3 m of the robot, with yaw (some yaws missing)."""
    rng = np.random.default_rng(seed)
    rows = []
    for tid, t_first in ((1, 0.05), (2, 1.37)):
        t = t_first + np.cumsum(np.r_[0.0, rng.uniform(0.3, 0.5, 24)])
        s = (t - t_first) / (t[-1] - t_first)
        torso = np.pi - 0.2 + 0.4 * s + rng.normal(0, 0.05, len(t))
        torso[[3, 4, 11]] = np.nan
        rows.append(pd.DataFrame({"track_id": tid, "t": t, "x": 2.5 - 1.5 * s,
                                  "y": -1.5 + 3.0 * s + rng.normal(0, 0.02, len(t)),
                                  "torso_yaw": intent.schema.wrap_angle(torso),
                                  "head_yaw": intent.schema.wrap_angle(torso + 0.3 * s)}))
    return pd.concat(rows, ignore_index=True)


def test_resampling_is_causal_later_annotations_change_no_earlier_sample():
    tracks = _irregular_annotations()
    seqs = intent.segment(tracks, rate_hz=10.0)
    wrap = intent.schema.wrap_angle
    t_ann = np.sort(tracks["t"].to_numpy())
    for t0 in t_ann[2:-2:5] + 0.15:
        later = tracks["t"].to_numpy() > t0
        changed = tracks.copy()
        changed.loc[later, "x"] += 0.3
        changed.loc[later, "y"] -= 0.2
        changed.loc[later, "torso_yaw"] = wrap(changed.loc[later, "torso_yaw"] + 1.0)
        changed.loc[later, "head_yaw"] = wrap(changed.loc[later, "head_yaw"] - 1.0)
        again = intent.segment(changed, rate_hz=10.0)
        before, before_again = seqs[seqs["t"] <= t0], again[again["t"] <= t0]
        assert len(before) > 0
        pd.testing.assert_frame_equal(before.reset_index(drop=True),
                                      before_again.reset_index(drop=True), check_exact=True)
        interpolation_changes = False
        for tid, one in before.groupby("track_id"):
            src, alt = tracks[tracks["track_id"] == tid], changed[changed["track_id"] == tid]
            tg = one["t"].to_numpy()
            interpolation_changes |= bool(np.any(
                np.interp(tg, src["t"], src["x"]) != np.interp(tg, alt["t"], alt["x"])))
        assert interpolation_changes


def test_passthrough_columns_survive_to_the_sequence_table():
    tracks = pd.concat([walker(track_id=1).assign(day=3, participant="p1"),
                        passer(track_id=2).assign(day=4, participant="p2")])
    data = intent.label_by_distance(intent.segment(tracks))
    assert data.sequences.set_index("track_id")["day"].to_dict() == {1: 3, 2: 4}
    assert "participant" in data.samples.columns


def test_label_by_events_marks_the_last_window_before_each_event():
    tracks = pd.concat([walker(track_id=1, x0=7.0, stand_s=2.0), passer(track_id=2)])
    seqs = intent.segment(tracks)
    t_touch = seqs.loc[seqs["track_id"] == 1, "t"].max() - 0.5
    events = pd.DataFrame({"track_id": [1, 99], "t": [t_touch, 3.0]})
    data = intent.label_by_events(seqs, events)
    seq = data.sequences.set_index("track_id")
    assert seq.loc[1, "label"] == 1 and seq.loc[2, "label"] == 0
    assert seq.loc[1, "t_interaction"] == pytest.approx(t_touch)
    assert data.report["events_unmatched"] == 1
    pos = data.samples[data.samples["track_id"] == 1]
    assert pos["t"].max() <= t_touch and (pos["interacts"] == 1).all()


def test_subset_keeps_ids():
    tracks = pd.concat([walker(track_id=1), passer(track_id=2, t0=1.0)])
    data = intent.label_by_distance(intent.segment(tracks))
    sub = data.subset([1])
    assert sub.sequences["sequence_id"].tolist() == [1]
    assert set(sub.samples["sequence_id"]) == {1}


def test_segment_rejects_bad_parameters_and_far_data():
    with pytest.raises(ValueError, match="rate_hz"):
        intent.segment(passer(), rate_hz=0)
    with pytest.raises(ValueError, match="origin of x, y at the robot"):
        intent.segment(passer(lateral=30.0))


def test_ucy_zara_real_data_through_the_pipeline(ucy_dir):
    """Real pedestrians (2.5 Hz, positions only): load, segment, label, f1/f3, with counts."""
    raw = np.loadtxt(ucy_dir / "zara01" / "obsmat.txt")
    # Point of interest: the median of where tracks end (people leave through there).
    ends = pd.DataFrame(raw[:, [1, 2, 4]], columns=["id", "x", "y"]).groupby("id").last()
    origin = (float(ends["x"].median()), float(ends["y"].median()))
    tracks = intent.read_ucy(ucy_dir / "zara01" / "obsmat.txt", origin_xy=origin)
    assert tracks.attrs["load_report"]["tracks"] == 148
    assert tracks["t"].diff().where(tracks["track_id"].diff() == 0).median() == pytest.approx(0.4)
    seqs = intent.segment(tracks, rate_hz=10.0, max_gap_s=1.0)
    rep = seqs.attrs["segment_report"]
    assert rep["sequences"] > 20
    assert rep["rows_in"] == rep["rows_outside_social_space"] + (
        rep["rows_in"] - rep["rows_outside_social_space"])
    data = intent.label_by_distance(seqs)
    assert data.report["sequences"] == rep["sequences"]
    for name in ("f1", "f3"):
        X = intent.feature_matrix(data.samples, name)
        assert X.shape == (len(data.samples), len(intent.FEATURE_SETS[name].columns))
        assert np.isfinite(X).all()
    with pytest.raises(ValueError, match="f5 needs torso_yaw and head_yaw; this recording has "
                                         "only positions; use f1 or f3"):
        intent.feature_matrix(data.samples, "f5")
    # Walking speed of real pedestrians, from the causal velocity: a sanity range.
    v = np.hypot(*intent.add_velocity(data.samples)[["vx", "vy"]].to_numpy().T)
    assert 0.5 < np.median(v) < 1.6


def test_wrap_angle_keeps_float_precision_and_scalars():
    from intent.schema import wrap_angle

    a32 = np.array([3.5, -3.5, 7.0], dtype=np.float32)
    out = wrap_angle(a32)
    assert out.dtype == np.float32          # the simulator's float32 yaws stay float32
    np.testing.assert_allclose(out, [3.5 - 2 * np.pi, 2 * np.pi - 3.5, 7.0 - 2 * np.pi],
                               rtol=1e-6)
    assert wrap_angle([0, 4]).dtype == np.float64   # ints and lists become float64
    assert np.isscalar(wrap_angle(4.0)) and abs(wrap_angle(4.0) - (4.0 - 2 * np.pi)) < 1e-12
    assert wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi   # (-pi, pi]


def test_window_anchored_at_arrival_ends_where_the_person_first_comes_within_1_m():
    """The walker enters 1 m at (7 - 1) / 1.2 = 5 s and the interaction is 5 s later: with the
    window at arrival, the positives are the 10 s before 5 s, the stay trains nothing, and the
    event (the sequence's label and interaction time) is the paper's."""
    seqs = intent.segment(walker(speed=1.2, x0=7.0, x_stop=0.5, stand_s=6.0), rate_hz=10.0)
    paper = intent.label_by_distance(seqs)
    ahead = intent.label_by_distance(seqs, anchor="arrival")
    t_arrive = (7.0 - 1.0) / 1.2
    s = ahead.samples
    pos = s[s["interacts"] == 1]
    assert pos["t"].max() < t_arrive and pos["t"].max() == pytest.approx(t_arrive, abs=0.11)
    stay = s["t"] >= t_arrive - 1e-9
    assert not s.loc[stay, "scored"].any() and (s.loc[stay, "interacts"] == 0).all()
    assert ahead.report["samples_after_arrival_kept_unscored"] == int(stay.sum()) == \
        pytest.approx(5.0 * 10, abs=1.5)
    pd.testing.assert_frame_equal(ahead.sequences, paper.sequences)       # the same event
    assert len(s) == len(paper.samples)
    # re-anchoring labelled data gives the same labels as labelling with the option
    again = intent.anchor_window(paper, "arrival")
    assert (again.samples["interacts"] == s["interacts"]).all()
    assert (again.samples["scored"] == s["scored"]).all()
    # the paper's anchoring is the default and anchor_window("interaction") leaves it as is
    same = intent.anchor_window(paper, "interaction")
    assert (same.samples["interacts"] == paper.samples["interacts"]).all()
    with pytest.raises(ValueError, match="anchor="):
        intent.label_by_distance(seqs, anchor="entry")
    with pytest.raises(ValueError, match="early_positive='drop' removed"):
        intent.anchor_window(intent.label_by_distance(seqs, early_positive="drop"))


def test_window_at_arrival_for_event_labels_and_a_person_who_starts_at_the_robot():
    # a toucher who walks in to 0.5 m and touches 1.5 s after arriving; one who is already
    # within 1 m when first seen has no sample before arrival: positive, but no window
    tracks = pd.concat([walker(track_id=1, x0=5.0, x_stop=0.5, stand_s=3.0),
                        walker(track_id=2, x0=0.9, x_stop=0.5, speed=0.2, stand_s=3.0)])
    seqs = intent.segment(tracks)
    t_touch = {1: (5.0 - 1.0) / 1.2 + 1.5, 2: 3.0}
    events = pd.DataFrame({"track_id": [1, 2], "t": [t_touch[1], t_touch[2]]})
    data = intent.label_by_events(seqs, events, anchor="arrival")
    s = data.samples
    one = s[s["track_id"] == 1]
    assert one.loc[one["interacts"] == 1, "t"].max() < (5.0 - 1.0) / 1.2
    assert (s.loc[s["track_id"] == 2, "interacts"] == 0).all()
    assert not s.loc[s["track_id"] == 2, "scored"].any()
    assert data.report["positive_sequences_arriving_at_start"] == 1
    assert data.sequences["label"].tolist() == [1, 1]


def test_check_input_false_skips_validation_of_a_validated_table_only():
    """``check_input=False`` gives the same sequences for a table fresh from
    ``validate_tracks``; given a raw table (out of time order), the default validates it and
    the caller who waived the check gets what it vouched for: unsorted rows, another cut."""
    raw = pd.concat([walker(track_id=1), walker(track_id=2, t0=3.0)], ignore_index=True)
    raw = raw.sample(frac=1.0, random_state=0).reset_index(drop=True)     # rows shuffled
    clean = intent.validate_tracks(raw)
    checked = intent.segment(raw)
    pd.testing.assert_frame_equal(intent.segment(clean, check_input=False), checked,
                                  check_exact=True)
    waived = intent.segment(raw, check_input=False)
    assert not waived.equals(checked)


# ------------------------------------------------------------------ the horizon target
def _walker_and_passer():
    tracks = pd.concat([walker(speed=1.2, x0=7.0, x_stop=0.5, stand_s=6.0),
                        passer(lateral=3.0)], ignore_index=True)
    return intent.label_by_distance(intent.segment(tracks, rate_hz=10.0))


def test_horizon_target_labels_samples_before_arrival_minus_h_and_keeps_the_rest_as_history():
    from intent.label import horizon_target
    data = _walker_and_passer()
    pos = data.sequences.loc[data.sequences["label"] == 1, "sequence_id"].iloc[0]
    tg = horizon_target(data, 2.0)
    s = tg.samples
    w = s[s["sequence_id"] == pos]
    t_arrival = (7.0 - 1.0) / 1.2                 # first sample within 1 m, s
    early = w["t"] <= t_arrival - 2.0 + 1e-9
    # enters 4 m at 2.5 s: positive from there to 3.0 s, history after
    assert w.loc[early, "t"].min() == pytest.approx(2.5, abs=0.11)
    assert w.loc[early, "t"].max() == pytest.approx(3.0, abs=0.11)
    assert (w.loc[early, "interacts"] == 1).all() and w.loc[early, "scored"].all()
    assert (w.loc[~early, "interacts"] == 0).all() and not w.loc[~early, "scored"].any()
    neg = s[s["sequence_id"] != pos]
    assert (neg["interacts"] == 0).all() and neg["scored"].all()
    assert tg.report["positive_samples"] == int(early.sum())
    assert tg.report["samples_within_horizon_kept_unscored"] == int((~early).sum())
    assert tg.report["positive_sequences_without_early_sample"] == 0
    # the same rows and sequences; the input is untouched
    assert len(s) == len(data.samples) and tg.sequences.equals(data.sequences)
    assert data.samples["interacts"].sum() != tg.samples["interacts"].sum()
    # 4 s ahead is before the walker entered the social space: nothing to train on, counted
    far = horizon_target(data, 4.0)
    assert far.report["positive_sequences_without_early_sample"] == 1
    assert far.samples.loc[far.samples["sequence_id"] == pos, "interacts"].sum() == 0
    with pytest.raises(ValueError, match="horizon_s"):
        horizon_target(data, -1.0)


def test_concat_labelled_keeps_every_row_under_distinct_ids_and_refuses_mixed_rates():
    from dataclasses import replace
    from intent.label import concat_labelled
    a = _walker_and_passer()
    both = concat_labelled({"zara": a, "hotel": a})
    assert len(both.samples) == 2 * len(a.samples)
    assert both.sequences["sequence_id"].nunique() == 2 * a.sequences["sequence_id"].nunique()
    assert set(both.samples["part"]) == {"zara", "hotel"}
    first = both.samples[both.samples["part"] == "zara"]
    np.testing.assert_array_equal(first["part_sequence_id"], a.samples["sequence_id"])
    assert not set(first["sequence_id"]) & set(both.samples.loc[both.samples["part"] == "hotel",
                                                                "sequence_id"])
    assert both.samples["sequence_id"].is_monotonic_increasing
    # rows of one sequence stay contiguous and time ordered
    for _, g in both.samples.groupby("sequence_id", sort=False):
        assert np.all(np.diff(g.index) == 1) and g["t"].is_monotonic_increasing
    with pytest.raises(ValueError, match="sample rates"):
        concat_labelled({"a": a, "b": replace(a, rate_hz=5.0)})
    with pytest.raises(ValueError, match="no data sets"):
        concat_labelled({})
