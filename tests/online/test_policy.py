"""The reaction policy: closest person, hysteresis, hold, switch, release dwell, and the
irreversible decision of intent.evaluate.sequence_metrics."""
from __future__ import annotations

import numpy as np
import pytest

import intent
from intent.evaluate import predictions_frame, sequence_metrics
from intent.online import IntentionPredictor, ReactionPolicy, replay


def test_policy_closest_hysteresis_hold_and_switch():
    pol = ReactionPolicy(0.8, release_threshold=0.6, min_hold_s=1.0, switch_margin_m=0.2,
                         release_dwell_s=0.0)
    ev = pol.update(0.0, {"a": 0.9, "b": 0.95, "c": 0.5}, {"a": 2.0, "b": 3.0, "c": 0.5})
    assert [(e.kind, e.track_id) for e in ev] == [("engage", "a")]   # closest above threshold
    assert pol.update(0.5, {"a": 0.65, "b": 0.95}, {"a": 2.0, "b": 3.0}) == []   # hysteresis
    assert pol.update(0.7, {"a": 0.3, "b": 0.95}, {"a": 2.0, "b": 3.0}) == []    # hold time
    ev = pol.update(1.1, {"a": 0.3, "b": 0.95}, {"a": 2.0, "b": 3.0})
    assert [(e.kind, e.track_id, e.reason) for e in ev] == [
        ("release", "a", "probability_dropped"), ("engage", "b", "closest_above_threshold")]
    # a closer candidate takes over only after the hold time and beyond the margin
    assert pol.update(1.5, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 1.0}) == []
    ev = pol.update(2.2, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 2.9})
    assert ev == []                                                 # within the margin
    ev = pol.update(2.3, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 1.0})
    assert [(e.kind, e.track_id) for e in ev] == [("release", "b"), ("engage", "d")]
    ev = pol.update(2.4, {"b": 0.95}, {"b": 3.0})                   # d's sequence ended
    assert [(e.kind, e.track_id, e.reason) for e in ev][0] == ("release", "d", "sequence_ended")
    assert pol.engaged == "b"
    with pytest.raises(ValueError):
        ReactionPolicy(1.5)
    with pytest.raises(ValueError):
        ReactionPolicy(0.5, release_threshold=0.7)


def test_policy_release_needs_the_drop_to_last():
    """A calibrated probability jumping 0.71 -> 0.56 -> 0.71 (isotonic plateaus, the coffee
    replay's person 116) must not release and re-engage the same person."""
    pol = ReactionPolicy(0.7, min_hold_s=1.0, release_dwell_s=1.0)      # release below 0.6
    assert [e.kind for e in pol.update(0.0, {"p": 0.71}, {"p": 0.8})] == ["engage"]
    assert pol.update(1.03, {"p": 0.56}, {"p": 0.5}) == []       # dip: below only now
    assert pol.update(1.33, {"p": 0.56}, {"p": 0.5}) == []
    assert pol.update(1.63, {"p": 0.71}, {"p": 0.5}) == []       # back: still engaged
    assert pol.engaged == "p"
    assert pol.update(2.0, {"p": 0.52}, {"p": 0.9}) == []        # a lasting drop starts
    assert pol.update(2.9, {"p": 0.52}, {"p": 0.9}) == []        # 0.9 s below
    ev = pol.update(3.0, {"p": 0.52}, {"p": 0.9})                # 1.0 s below: released
    assert [(e.kind, e.reason) for e in ev] == [("release", "probability_dropped")]
    # without the dwell the same dip releases and re-engages: the toggling it prevents
    old = ReactionPolicy(0.7, min_hold_s=1.0, release_dwell_s=0.0)
    kinds = [e.kind for t, p in ((0.0, 0.71), (1.03, 0.56), (1.63, 0.71))
             for e in old.update(t, {"p": p}, {"p": 0.8})]
    assert kinds == ["engage", "release", "engage"]
    with pytest.raises(ValueError, match="release_dwell_s"):
        ReactionPolicy(0.7, release_dwell_s=-1)


@pytest.mark.slow
def test_irreversible_policy_matches_sequence_metrics(tracks, lstm_f5):
    seg = intent.segment(tracks)
    data = intent.label_by_distance(seg, drop_early_positive=False)
    p = lstm_f5.predict_proba(intent.feature_matrix(data.samples, "f5"),
                              data.samples["sequence_id"].to_numpy())[:, 1]
    pred_df = predictions_frame(data, p)
    # feed exactly the labelled samples (one track per sequence) through predictor + policy
    as_tracks = data.samples.assign(track_id=data.samples["sequence_id"])[
        ["track_id", "t", "x", "y", "torso_yaw", "head_yaw"]]
    for h in (float(np.quantile(p, 0.6)), float(np.quantile(p, 0.9))):
        sm = sequence_metrics(pred_df, data.sequences, thresholds=[h]).curve.iloc[0]
        pol = ReactionPolicy(h, irreversible=True)
        _, events = replay(as_tracks, IntentionPredictor(lstm_f5, feature_set="f5"), pol)
        eng = events[events.kind == "engage"]
        assert eng["track_id"].is_unique
        labels = data.sequences.set_index("sequence_id")["label"]
        tp = int(labels.reindex(eng.track_id).sum())
        assert (tp, len(eng) - tp) == (int(sm.tp), int(sm.fp))
        ti = data.sequences.set_index("sequence_id")["t_interaction"]
        adv = (ti.reindex(eng.track_id).to_numpy() - eng.t.to_numpy())
        if tp:
            assert np.nanmean(adv) == pytest.approx(sm.advance_time_s, abs=1e-6)
        assert (events.kind == "release").sum() == len(eng)      # only at sequence ends
