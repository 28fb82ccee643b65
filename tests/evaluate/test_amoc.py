"""The robot's measurement of anticipation: AMOC read at a false-alarm budget, matched windows
whose chance level is 0.5, thresholds stored from the other folds, the training-free forecasts."""
import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from intent import features
from intent.evaluate import amoc, forecasts


def _walk(sid, label, t0, n, x0, y0, vx, vy, *, rate=10.0, person=None, fold=None):
    """One person walking at constant velocity (m/s) from (x0, y0) m, n samples at ``rate``."""
    t = t0 + np.arange(n) / rate
    x, y = x0 + vx * (t - t0), y0 + vy * (t - t0)
    out = pd.DataFrame({"sequence_id": sid, "t": t, "x": x, "y": y, "d": np.hypot(x, y),
                        "interacts": label, "scored": True})
    out["person"] = sid if person is None else person
    if fold is not None:
        out["fold"] = fold
    return out


def _frame(n_pos=30, n_neg=60, *, pos_len=60, neg_len=200, seed=0, fold=False):
    """Interacting people walk 6 m straight at the robot (arriving within 1 m at the end);
    passers-by walk past it, 2-3 m to the side, for ``neg_len`` samples."""
    rng = np.random.default_rng(seed)
    parts, seqs = [], []
    for i in range(n_pos + n_neg):
        pos = i < n_pos
        f = i % 5 if fold else None
        if pos:
            n = pos_len + int(rng.integers(0, 10))
            p = _walk(i, 1, 100.0 * i, n, 0.9 + 0.1 * n, 0.0, -1.0, 0.0, fold=f)
        else:
            p = _walk(i, 0, 100.0 * i, neg_len, -8.0, 2.0 + rng.random(), 0.8, 0.0, fold=f)
        parts.append(p)
        seqs.append({"sequence_id": i, "label": int(pos),
                     "t_interaction": float(p["t"].iloc[-1]) if pos else np.nan})
    return pd.concat(parts, ignore_index=True), pd.DataFrame(seqs)


@pytest.mark.slow
def test_random_scores_rank_matched_windows_at_one_half_and_the_cut_view_below():
    pred, seqs = _frame(n_pos=100, n_neg=200)
    people = amoc.People(pred, seqs)
    rng = np.random.default_rng(1)
    matched, cut = [], []
    for k in range(300):
        s = rng.random(len(pred))
        w = amoc.matched_windows(people, 2.0, window_s=2.0, seed=k)
        matched.append(amoc.matched_auroc(people, people.scores(pred.assign(s=s), "s"), w)[0])
        cut.append(amoc.cut_view_auroc(people, people.scores(pred.assign(s=s), "s"), 2.0))
    # every window holds 20 samples: the standard error of the mean of 300 draws is ~0.002, so
    # a window one sample longer on one side (0.512) would fail
    assert abs(np.mean(matched) - 0.5) < 0.006
    # every passer-by keeps a 20 s pass, every interacting person ~4 s before arrival - 2 s:
    # the maximum over more samples is larger, so the cut view ranks random scores low
    assert np.mean(cut) < 0.2


def test_every_matched_window_holds_the_same_number_of_samples():
    pred, seqs = _frame(n_pos=30, n_neg=60)
    people = amoc.People(pred, seqs)
    w = amoc.matched_windows(people, 1.0, window_s=2.0, seed=3)
    ones = people.segment_max(np.ones(len(pred)), np.where(w["use"], w["lo"], 0.0),
                              np.where(w["use"], w["hi"], -np.inf), open_lo=True)
    counts = np.add.reduceat(
        ((people.t > w["lo"][people.person_of_sample()] + 1e-6)
         & (people.t <= w["hi"][people.person_of_sample()] + 1e-6)).astype(int), people.start)
    assert set(counts[w["use"]]) == {20} and np.all(ones[w["use"]] == 1.0)


def test_matched_windows_leave_out_and_count_people_seen_too_briefly():
    pred, seqs = _frame(n_pos=12, n_neg=10, pos_len=40)
    people = amoc.People(pred, seqs)
    # interacting people are seen 3.9-4.8 s before arrival (40-49 samples at 10 Hz): with a 2 s
    # window every one fits at h = 1 s and none at h = 3 s
    w1 = amoc.matched_windows(people, 1.0, window_s=2.0)
    w3 = amoc.matched_windows(people, 3.0, window_s=2.0)
    assert (w1["n_interacting"], w1["n_interacting_left_out"]) == (12, 0)
    assert (w3["n_interacting"], w3["n_interacting_left_out"]) == (0, 12)
    assert w3["n_passers"] == 10
    ok = w1["use"]
    assert np.allclose((w1["hi"] - w1["lo"])[ok], 2.0)
    assert np.all(w1["lo"][ok] >= people.t_first[ok] - 1e-9)
    assert np.all(w1["hi"][ok] <= people.t_last[ok] + 1e-9)


def test_budget_threshold_lets_at_most_the_budget_of_passers_by_alarm():
    mx = np.arange(20, dtype=float)               # 20 passers-by, distinct maxima 0..19
    th = amoc.budget_threshold(mx, 0.10)
    assert th == 17.0 and np.sum(mx > th) == 2
    ties = np.r_[np.full(5, 9.0), np.arange(15.0)]
    th = amoc.budget_threshold(ties, 0.10)
    assert np.sum(ties > th) <= 2
    assert amoc.budget_threshold(np.array([]), 0.1) is None
    with pytest.raises(ValueError, match="budget"):
        amoc.budget_threshold(mx, 1.5)


def test_detection_and_lead_at_a_threshold():
    # one interacting person: score 0 until t = 5 s, then 1; arrives within 1 m at t = 8 s
    p = _walk(0, 1, 0.0, 81, 9.0, 0.0, -1.0, 0.0)
    q = _walk(1, 0, 0.0, 50, -5.0, 3.0, 1.0, 0.0)
    pred = pd.concat([p, q], ignore_index=True)
    seqs = pd.DataFrame({"sequence_id": [0, 1], "label": [1, 0], "t_interaction": [8.0, np.nan]})
    s = np.where((pred["sequence_id"] == 0) & (pred["t"] >= 5.0 - 1e-9), 1.0, 0.0)
    people = amoc.People(pred, seqs)
    assert people.t_arrival[0] == pytest.approx(8.0)
    s = people.scores(pred.assign(s=s), "s")
    at2 = amoc.detection_at_budget(people, s, 2.0, threshold=0.5, hours=2.0)
    assert at2["detected"] == 1.0 and at2["median_lead_s"] == pytest.approx(3.0)
    assert at2["false_alarms"] == 0 and at2["false_alarms_per_hour"] == 0.0
    at5 = amoc.detection_at_budget(people, s, 5.0, threshold=0.5)
    assert at5["detected"] == 0.0 and at5["n_detectable"] == 1       # seen 8 s ahead, alarm 3 s
    at9 = amoc.detection_at_budget(people, s, 9.0, threshold=0.5)
    assert at9["detected"] is None and at9["n_interacting_left_out"] == 1


def test_a_passer_by_who_comes_near_counts_its_alarm_there():
    # the passer-by's only high scores come when it walks within 1 m of the robot: a false alarm
    q = _walk(1, 0, 0.0, 100, -5.0, 0.5, 1.0, 0.0)
    p = _walk(0, 1, 0.0, 40, 4.9, 0.0, -1.0, 0.0)
    pred = pd.concat([p, q], ignore_index=True)
    seqs = pd.DataFrame({"sequence_id": [0, 1], "label": [1, 0], "t_interaction": [3.9, np.nan]})
    s = np.where(pred["d"] < 1.0, 1.0, 0.0)
    people = amoc.People(pred, seqs)
    r = amoc.detection_at_budget(people, people.scores(pred.assign(s=s), "s"), 0.0,
                                 threshold=0.5)
    assert r["false_alarms"] == 1 and r["false_alarm_share"] == 1.0


def test_amoc_curve_runs_from_no_alarm_to_every_alarm():
    pred, seqs = _frame(n_pos=15, n_neg=20)
    people = amoc.People(pred, seqs)
    s = people.scores(pred.assign(s=np.random.default_rng(0).random(len(pred))), "s")
    c = amoc.amoc_curve(people, s, 1.0)
    assert c["false_alarm_share"].iloc[0] == 0 and c["detected"].iloc[0] == 0
    assert c["false_alarm_share"].iloc[-1] == 1 and c["detected"].iloc[-1] == 1
    assert c["false_alarm_share"].is_monotonic_increasing and c["detected"].is_monotonic_increasing


def test_tie_ranks_equal_sklearn_weighted_auroc():
    rng = np.random.default_rng(3)
    y = rng.integers(0, 2, 300)
    m = np.round(rng.random(300), 1)              # many ties
    w = rng.integers(0, 4, 300).astype(float)
    assert amoc.TieRanks(y, m).auc(w) == pytest.approx(roc_auc_score(y, m, sample_weight=w),
                                                        abs=1e-12)


def test_stored_thresholds_come_from_the_other_folds_only():
    pred, seqs = _frame(fold=True)
    people = amoc.People(pred, seqs)
    s = people.scores(pred.assign(s=np.random.default_rng(0).random(len(pred))), "s")
    th = amoc.stored_thresholds(people, s)
    # raising every score of fold 0's people moves every fold's threshold but fold 0's own
    bumped = s + 5.0 * (people.fold[people.person_of_sample()] == 0)
    th2 = amoc.stored_thresholds(people, bumped)
    f0 = people.fold == 0
    assert np.array_equal(th[f0], th2[f0]) and not np.array_equal(th[~f0], th2[~f0])
    with pytest.raises(ValueError, match="fold"):
        amoc.stored_thresholds(amoc.People(pred.drop(columns="fold"), seqs), s)


def test_records_carry_every_key_and_mark_too_few_interacting_people():
    pred, seqs = _frame(n_pos=8, n_neg=20)
    sc = forecasts.forecast_scores(pred)
    recs = amoc.anticipation_records({k: ("untrained", v, False) for k, v in sc.items()}, pred,
                                     seqs, place="synthetic", source="simulated",
                                     horizons=(0.0, 2.0), n_boot=20, n_random_draws=20)
    assert len(recs) == 2 * len(forecasts.FORECASTS)
    assert all(set(amoc.RECORD_KEYS) <= set(r) for r in recs)
    assert all(r["enough"] is False for r in recs)            # 8 < 10 interacting people
    h = {r["predictor"]: r for r in recs if r["horizon_s"] == 2.0}
    # walking straight at the robot against walking past it: the forecasts separate them
    assert h["heading"]["auroc_matched"] == 1.0 and h["cv_min_distance"]["auroc_matched"] == 1.0


def test_forecasts_read_the_geometry_and_only_the_past():
    at = _walk(0, 1, 0.0, 30, 5.0, 0.0, -1.0, 0.0)            # straight at the robot
    past = _walk(1, 0, 0.0, 30, -5.0, 2.0, 1.0, 0.0)          # 2 m to its side
    s = pd.concat([at, past], ignore_index=True)
    cues = features.lookahead_cues(s, tau_s=0.0)
    late_at = (s["sequence_id"] == 0) & (s["t"] > 1.0)
    late_past = (s["sequence_id"] == 1) & (s["t"] > 1.0)
    assert np.allclose(cues.loc[late_at, "heading_cos"], 1.0)
    assert np.allclose(cues.loc[late_at, "cv_min_distance_m"], 0.0, atol=1e-9)
    assert np.allclose(cues.loc[late_past, "cv_min_distance_m"], 2.0)
    assert np.allclose(cues.loc[late_at, "radial_mps"], 1.0)
    # changing the samples after t = 1.5 s changes no score at or before it
    changed = s.copy()
    later = changed["t"] > 1.5
    changed.loc[later, "x"] += 3.0
    a = forecasts.forecast_scores(s, seed=0)
    b = forecasts.forecast_scores(changed, seed=0)
    for k in a:
        assert np.array_equal(a[k][~later.to_numpy()], b[k][~later.to_numpy()]), k


def test_entry_position_is_fitted_out_of_fold():
    pred, seqs = _frame(fold=True)
    fold = pred.groupby("sequence_id")["fold"].first()
    sc = forecasts.entry_position_scores(pred, seqs, fold)
    per = pd.Series(sc).groupby(pred["sequence_id"].to_numpy()).nunique()
    assert (per == 1).all()                                   # one score per person
    # interacting people enter in front (x > 0), passers-by behind: the prior separates them
    first = pd.Series(sc).groupby(pred["sequence_id"].to_numpy()).first()
    assert roc_auc_score(seqs["label"], first) == 1.0
    # flipping the outcomes of fold 0's people changes every other fold's scores, not theirs
    flipped = seqs.copy()
    in0 = fold.reindex(seqs["sequence_id"]).to_numpy() == 0
    flipped.loc[in0, "label"] = 1 - flipped.loc[in0, "label"]
    sc2 = forecasts.entry_position_scores(pred, flipped, fold)
    rows0 = pred["fold"].to_numpy() == 0
    assert np.array_equal(sc[rows0], sc2[rows0]) and not np.allclose(sc[~rows0], sc2[~rows0])


def test_a_false_alarm_budget_chooses_the_stored_threshold():
    from intent.evaluate.operating import choose_operating_point, parse_rule

    pred, seqs = _frame(n_pos=20, n_neg=40)
    pred["proba"] = np.random.default_rng(4).random(len(pred))
    op = choose_operating_point(pred, seqs, "false_alarms=0.1")
    assert op["rule_kind"] == "false_alarms" and "at most 0.1 of the passers-by" in op["rule"]
    dep = op["deployment"]
    assert dep["false_alarms"] <= 4 and dep["n_passers"] == 40
    assert dep["false_alarm_share"] == dep["false_alarms"] / 40
    looser = choose_operating_point(pred, seqs, "false_alarms=0.5")
    assert looser["threshold"] < op["threshold"]
    assert looser["deployment"]["false_alarms"] > dep["false_alarms"]
    line = amoc.deployment_line(dep)
    assert f"false alarms on {dep['false_alarms']} of 40 passers-by" in line
    with pytest.raises(ValueError, match="false_alarms=F"):
        parse_rule("alarms=0.1")
