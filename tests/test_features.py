"""Feature sets: exact columns, causal velocity, clear errors."""
import numpy as np
import pandas as pd
import pytest

import intent
from conftest import passer, walker


@pytest.fixture
def samples():
    tracks = pd.concat([walker(track_id=1, yaw=2.0), passer(track_id=2, t0=0.5)])
    return intent.label_by_distance(intent.segment(tracks)).samples


def test_f1_is_the_distance(samples):
    np.testing.assert_allclose(intent.feature_matrix(samples, "f1")[:, 0],
                               np.hypot(samples["x"], samples["y"]))


def test_sin_cos_columns_match(samples):
    X = intent.feature_matrix(samples, "f5")
    assert X.shape[1] == 6
    np.testing.assert_allclose(X[:, :2], samples[["x", "y"]].to_numpy())
    np.testing.assert_allclose(X[:, 2], np.sin(samples["torso_yaw"]))
    np.testing.assert_allclose(X[:, 3], np.cos(samples["torso_yaw"]))
    np.testing.assert_allclose(X[:, 4], np.sin(samples["head_yaw"]))
    np.testing.assert_allclose(X[:, 5], np.cos(samples["head_yaw"]))
    np.testing.assert_allclose(intent.feature_matrix(samples, "f2")[:, 0], samples["torso_yaw"])


@pytest.mark.parametrize("name, k", [("f1", 1), ("f2", 1), ("f3", 2), ("f4", 4), ("f5", 6), ("f6", 8)])
def test_feature_set_widths(samples, name, k):
    assert intent.feature_matrix(samples, name).shape == (len(samples), k)


def test_causal_velocity_of_a_walker_after_warm_up():
    tr = passer(speed=1.2, lateral=2.0)
    seqs = intent.segment(tr, rate_hz=10.0)
    X = intent.feature_matrix(seqs, "f6")
    t = seqs["t"].to_numpy() - seqs["t"].iloc[0]
    warm = t > 2.0
    np.testing.assert_allclose(X[warm, 7], 1.2, atol=0.05)
    np.testing.assert_allclose(X[warm, 6], 0.0, atol=0.05)
    assert X[0, 6] == 0 and X[0, 7] == 0


def test_velocity_is_causal_and_matches_the_one_step_filter():
    rng = np.random.default_rng(1)
    t = np.arange(50) * 0.1
    x, y = np.cumsum(rng.normal(size=50)) * 0.05, np.cumsum(rng.normal(size=50)) * 0.05
    vx, vy = intent.causal_velocity(t, x, y)
    vx_prefix, _ = intent.causal_velocity(t[:20], x[:20], y[:20])
    np.testing.assert_allclose(vx[:20], vx_prefix)
    f = intent.VelocityFilter()
    step = np.array([f.update(*a) for a in zip(t, x, y)])
    np.testing.assert_allclose(step[:, 0], vx, atol=1e-12)
    np.testing.assert_allclose(step[:, 1], vy, atol=1e-12)
    # Irregular sampling uses the same recursion.
    t2 = np.cumsum(rng.uniform(0.05, 0.15, 50))
    f = intent.VelocityFilter()
    step = np.array([f.update(*a) for a in zip(t2, x, y)])
    np.testing.assert_allclose(intent.causal_velocity(t2, x, y)[0], step[:, 0])


def test_unknown_feature_set_lists_the_valid_ones(samples):
    with pytest.raises(ValueError, match="unknown feature set 'f7'; valid feature sets are f1, f2, f3, f4, f5, f6"):
        intent.feature_matrix(samples, "f7")


def test_yaw_sets_on_position_only_data_name_the_fix(samples):
    pos = samples.drop(columns=["torso_yaw", "head_yaw"])
    for name in ("f2", "f4", "f5", "f6"):
        with pytest.raises(ValueError, match=f"{name} needs torso_yaw.*only positions; use f1 or f3"):
            intent.feature_matrix(pos, name)
    no_head = samples.drop(columns=["head_yaw"])
    with pytest.raises(ValueError, match="f5 needs head_yaw; this recording has no head_yaw; use f1 or f2 or f3 or f4"):
        intent.feature_matrix(no_head, "f5")


def test_nan_features_are_refused_naming_the_sequence(samples):
    s = samples.copy()
    s.loc[s.index[3], "head_yaw"] = np.nan
    with pytest.raises(ValueError, match=r"1 samples have NaN.*sequences \[0\]"):
        intent.feature_matrix(s, "f5")


def _stay_table():
    """One sequence at 10 Hz: 1 s walking in from 2 m, 2 s standing at 0.5 m, 1 s walking at
    0.9 m (within 1 m but moving at 0.4 m/s), then 1 s away at 1.5 m."""
    t = np.arange(50) / 10.0
    x = np.r_[np.linspace(2.0, 1.1, 10), np.full(20, 0.5), 0.5 + 0.04 * np.arange(1, 11),
              np.full(10, 1.5)]
    return pd.DataFrame({"sequence_id": 0, "t": t, "x": x, "y": 0.0})


def test_time_near_so_far_counts_the_seconds_within_1_m_causally():
    s = _stay_table()
    dwell = intent.features.time_near_so_far(s)
    assert dwell[9] == 0.0                              # still at 1.1 m
    assert dwell[10] == pytest.approx(0.1)              # the first sample within 1 m
    assert dwell[29] == pytest.approx(2.0)              # after the 2 s stay
    assert dwell[39] == pytest.approx(3.0)              # walking within 1 m counts too
    assert dwell[-1] == pytest.approx(3.0)              # and it never decreases
    assert np.all(np.diff(dwell) >= 0)
    # causal: the past does not change when the future is cut off
    np.testing.assert_array_equal(intent.features.time_near_so_far(s.iloc[:25]), dwell[:25])


def test_still_near_counts_only_slow_samples_within_1_m():
    s = _stay_table()
    still = intent.features.time_near_so_far(s, still=True)
    dwell = intent.features.time_near_so_far(s)
    assert still[-1] < dwell[-1]
    # the 1 s walk at 0.4 m/s within 1 m is not "standing still" once the velocity has risen
    assert still[39] - still[31] < 0.5
    assert 0.5 < still[29] < 2.0                        # the stay, once the filter has slowed
    np.testing.assert_allclose(intent.feature_matrix(s.assign(**{"torso_yaw": 0.0}),
                                                     "c_still")[:, 0], still)
    np.testing.assert_allclose(intent.feature_matrix(s, "c_dwell")[:, 0], dwell)


def test_time_near_so_far_restarts_with_every_sequence():
    a, b = _stay_table(), _stay_table().assign(sequence_id=1, t=lambda d: d["t"] + 100.0)
    both = pd.concat([a, b], ignore_index=True)
    d = intent.features.time_near_so_far(both)
    np.testing.assert_allclose(d[50:], d[:50])
    with pytest.raises(ValueError, match="sequence_id"):
        intent.features.time_near_so_far(a.drop(columns="sequence_id"))


def test_a_sample_at_exactly_the_interaction_radius_counts_as_near():
    s = pd.DataFrame({"sequence_id": 0, "t": [0.0, 0.1, 0.2, 0.3],
                      "x": [1.5, 1.0, 0.0, 1.0 + 1e-12], "y": [0.0, 0.0, -1.0, 0.0]})
    assert intent.config.INTERACTION_RADIUS_M == intent.features.NEAR_RADIUS_M == 1.0
    assert intent.evaluate.anticipation.ARRIVAL_RADIUS_M == intent.config.INTERACTION_RADIUS_M
    np.testing.assert_allclose(intent.features.time_near_so_far(s), [0.0, 0.1, 0.2, 0.2])


def test_lookahead_cues_read_where_a_person_is_going():
    """Walking straight at the robot from 5 m at 1 m/s: heading 1, radial speed 1 m/s, no
    tangential speed, closest approach 0 m in 5 s, 4 s to the 1 m radius. Walking past 2 m to
    its side: closest approach 2 m. Standing: heading 0, times capped."""
    c = intent.features.cue_columns([5.0, 0.0, 3.0], [0.0, 2.0, 0.0], [-1.0, 1.0, 0.0],
                                    [0.0, 0.0, 0.0])
    np.testing.assert_allclose(c["heading_cos"], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(c["radial_mps"], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(c["tangential_mps"], [0.0, -1.0, 0.0])
    np.testing.assert_allclose(c["cv_min_distance_m"], [0.0, 2.0, 3.0])
    np.testing.assert_allclose(c["cv_time_to_min_s"], [5.0, 0.0, 0.0])
    cap = intent.features.CUE_TIME_CAP_S
    np.testing.assert_allclose(c["time_to_radius_s"], [4.0, cap, cap])


def test_lookahead_feature_sets_need_positions_only():
    t = np.arange(20) / 10.0
    s = pd.DataFrame({"sequence_id": 0, "t": t, "x": 5.0 - t, "y": 0.0})
    assert {"fa", "f3a"} <= set(intent.features.available_feature_sets(s))
    X = intent.feature_matrix(s, "f3a")
    assert X.shape == (20, 2 + len(intent.features.LOOKAHEAD_COLUMNS))
    assert np.all(np.isfinite(X))
    with pytest.raises(ValueError, match="only positions"):
        intent.feature_matrix(s, "f5a")
