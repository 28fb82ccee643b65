"""The anticipation view on hand-built predictions with known arrivals: what is kept, what is
left out and counted, and the lead-time readings."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent.evaluate import anticipation as an


def _seq(sid, d, p, label, t_interaction=None):
    n = len(d)
    return pd.DataFrame({"sequence_id": sid, "t": np.arange(n) / 10.0, "d": d, "proba": p,
                         "interacts": label, "scored": True}), \
        {"sequence_id": sid, "label": label,
         "t_interaction": (n - 1) / 10.0 if label and t_interaction is None else t_interaction}


def _data(rows):
    preds, seqs = zip(*rows)
    return pd.concat(preds, ignore_index=True), pd.DataFrame(list(seqs))


def _approach(n_far, n_near):
    """n_far samples walking in from 3 m, then n_near samples within 1 m."""
    return np.r_[np.linspace(3.0, 1.1, n_far), np.full(n_near, 0.5)]


def test_arrival_is_the_first_sample_within_1_m_or_the_interaction():
    pred, seqs = _data([
        _seq(0, _approach(30, 50), np.zeros(80), 1),                  # arrives at 3.0 s
        _seq(1, np.full(40, 2.0), np.zeros(40), 1, t_interaction=2.5),  # a touch from 2 m
        _seq(2, np.full(40, 2.5), np.zeros(40), 0),                   # never arrives
        _seq(3, _approach(10, 5), np.zeros(15), 0)])                  # a negative arriving at 1 s
    arr = an.arrival_times(pred, seqs)
    assert arr[0] == pytest.approx(3.0) and arr[1] == pytest.approx(2.5)
    assert np.isnan(arr[2]) and arr[3] == pytest.approx(1.0)


def test_the_view_keeps_only_samples_before_arrival_minus_the_lead_and_counts_the_rest():
    pred, seqs = _data([
        _seq(0, _approach(30, 50), np.zeros(80), 1),                  # 3 s before arrival
        _seq(1, _approach(1, 60), np.zeros(61), 1),                   # starts at the machine
        _seq(2, np.full(40, 2.5), np.zeros(40), 0),
        _seq(3, np.full(20, 0.6), np.zeros(20), 0)])                  # a negative already there
    view, c = an.anticipation_view(pred, seqs)
    assert view.groupby("sequence_id")["t"].max().to_dict() == pytest.approx({0: 2.9, 1: 0.0,
                                                                              2: 3.9})
    assert (c["n_positive"], c["n_positive_left_out"]) == (2, 0)
    assert (c["n_negative"], c["n_negative_left_out"]) == (1, 1)
    view, c = an.anticipation_view(pred, seqs, lead_s=2.0)
    assert view.loc[view.sequence_id == 0, "t"].max() == pytest.approx(0.9)
    assert (c["n_positive"], c["n_positive_left_out"]) == (1, 1)   # seq 1 has no 2 s of track
    assert view.loc[view.sequence_id == 2, "t"].max() == pytest.approx(3.9)  # never arrives
    with pytest.raises(ValueError, match="lead_s"):
        an.anticipation_view(pred, seqs, lead_s=-1)


def test_a_score_that_rises_only_at_the_machine_detects_nothing_before_arrival():
    """The paper's protocol credits "already there"; the view does not."""
    rows = []
    for i in range(12):
        d = _approach(40, 50)
        rows.append(_seq(i, d, np.where(d < 1.0, 0.9, 0.1), 1))        # knows presence only
        rows.append(_seq(100 + i, np.full(60, 2.0 + 0.05 * i), np.full(60, 0.1), 0))
    pred, seqs = _data(rows)
    r = an.view_reading(pred, seqs, threshold=0.5)
    assert r["auroc"] == 0.5 and r["recall"] == 0.0 and r["enough"]
    # a score that rises 2 s before arrival is detected at h = 0 and 1, not at h = 3
    rows2 = [(_seq(i, _approach(40, 50), np.r_[np.full(20, 0.1), np.full(70, 0.9)], 1))
             for i in range(12)] + rows[1::2]
    pred2, seqs2 = _data(rows2)
    curve = {r["lead_s"]: r for r in an.lead_time_curve({"m": pred2}, seqs2,
                                                        thresholds={"m": 0.5})}
    assert curve[0.0]["recall"] == 1.0 and curve[1.0]["recall"] == 1.0
    assert curve[3.0]["recall"] == 0.0 and curve[3.0]["auroc"] == 0.5
    assert curve[5.0]["n_positive"] == 0 and curve[5.0]["auroc"] is None
    assert not curve[5.0]["enough"] and curve[5.0]["n_positive_left_out"] == 12


def test_points_with_few_positives_are_marked():
    rows = [_seq(i, _approach(40, 20), np.linspace(0, 1, 60), 1) for i in range(4)] + \
        [_seq(10 + i, np.full(50, 2.0), np.full(50, 0.2), 0) for i in range(6)]
    pred, seqs = _data(rows)
    r = an.view_reading(pred, seqs, threshold=0.3)
    assert r["n_positive"] == 4 and r["enough"] is False and r["auroc"] == 1.0


def test_arrival_decisions_count_the_interactions_decided_before_arrival():
    # 0: arrives at 3.0 s, crosses 0.5 at 2.0 s (1 s before, at 3 - 20 * 1.9 / 29 m);
    # 1: arrives at 3.0 s, crosses only at 4.0 s (after arriving, at 0.5 m);
    # 2: never crosses; 3: a negative crossing (not an interaction)
    p0 = np.where(np.arange(80) >= 20, 0.9, 0.1)
    p1 = np.where(np.arange(80) >= 40, 0.9, 0.1)
    pred, seqs = _data([_seq(0, _approach(30, 50), p0, 1), _seq(1, _approach(30, 50), p1, 1),
                        _seq(2, _approach(30, 50), np.full(80, 0.1), 1),
                        _seq(3, np.full(40, 2.5), np.full(40, 0.9), 0)])
    r = an.arrival_decisions(pred, seqs, 0.5)
    assert (r["n_interactions"], r["n_decided"], r["n_decided_before_arrival"]) == (3, 2, 1)
    assert r["share_decided_before_arrival"] == pytest.approx(1 / 3)    # of all interactions
    d0 = 3.0 - 20 * 1.9 / 29
    assert r["median_distance_at_decision_m"] == pytest.approx((d0 + 0.5) / 2)
    assert r["distance_at_decision_range_m"] == pytest.approx([0.5, d0])
    assert r["median_advance_before_arrival_s"] == pytest.approx((1.0 - 1.0) / 2)
    # above every score: nothing decided, no distance
    none = an.arrival_decisions(pred, seqs, 0.95)
    assert none["n_decided"] == 0 and none["share_decided_before_arrival"] == 0.0
    assert none["median_distance_at_decision_m"] is None
