"""Operating point and calibration chosen at training time (intent.models.calibration, intent.evaluate.operating), stored in the
model file and used by the batch predictor, the online predictor and the reaction policy."""
from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import intent
from intent.models.bundle import ModelBundle, save_model
from intent.models.model_file import load_model
from intent.models import make_model
from intent.online import IntentionPredictor, ReactionPolicy, engagement_summary, replay
from intent.evaluate.operating import (OperatingRule, choose_operating_point, parse_rule,
                                       validation_split)
from intent.models.calibration import Calibration, brier_score, fit_calibration, reliability_table


def toy(max_p: dict, pos: set):
    """One sequence per key; its probability rises linearly to max_p over 11 samples; the
    positives interact at t = 10 s (after their last sample)."""
    rows, seqs = [], []
    for sid, mp in max_p.items():
        t = np.arange(11.0)
        rows.append(pd.DataFrame({"sequence_id": sid, "t": t, "d": 4.0 - 0.3 * t,
                                  "interacts": int(sid in pos), "scored": True,
                                  "proba": mp * t / 10}))
        seqs.append({"sequence_id": sid, "label": int(sid in pos),
                     "t_interaction": 10.0 if sid in pos else np.nan})
    return pd.concat(rows, ignore_index=True), pd.DataFrame(seqs)


def test_rules_pick_the_known_thresholds():
    pred, seqs = toy({0: 0.9, 1: 0.7, 2: 0.8, 3: 0.3}, pos={0, 1})
    op = choose_operating_point(pred, seqs, "recall=0.95")
    # highest grid threshold both positives (max 0.9, 0.7) exceed: 0.695; the negative with
    # max 0.8 exceeds it too -> precision 2/3, FPR 1/2
    assert op["threshold"] == pytest.approx(0.695)
    assert (op["recall"], op["precision"], op["fpr"]) == pytest.approx((1.0, 2 / 3, 0.5))
    # advance: crossing 0.695 at t = 0.695/0.09 -> 7.72 s (seq 0) and at t = 9.93 s (seq 1)
    assert op["advance_time_s"] == pytest.approx(np.mean([10 - 7.8, 10 - 10.0]), abs=0.25)
    op = choose_operating_point(pred, seqs, OperatingRule("precision", 1.0))
    assert op["threshold"] == pytest.approx(0.8) and op["precision"] == 1.0
    assert op["recall"] == 0.5 and op["target_met"]
    op = choose_operating_point(pred, seqs, "fixed=0.86")
    assert op["threshold"] == 0.86 and op["recall"] == 0.5 and op["fpr"] == 0.0
    # a precision nobody reaches: the rule says so instead of pretending
    pred, seqs = toy({0: 0.5, 1: 0.4, 2: 0.95, 3: 0.3}, pos={0, 1})
    op = choose_operating_point(pred, seqs, "precision=0.99")
    assert not op["target_met"] and op["precision"] < 0.99


@pytest.mark.parametrize("text", ["recall", "f1=0.5", "recall=abc", "fixed=1.5"])
def test_bad_rule_is_refused_with_the_fix(text):
    with pytest.raises(ValueError, match="recall=|not a number|not in"):
        parse_rule(text)


def test_calibration_recovers_a_known_distortion():
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 1, 20000)
    y = (rng.uniform(0, 1, len(p)) < p ** 3).astype(int)          # true probability p^3
    pred = pd.DataFrame({"sequence_id": np.arange(len(p)) // 50, "interacts": y, "proba": p})
    for method in ("isotonic", "platt"):
        cal = fit_calibration(pred, method)
        assert cal.brier_after < cal.brier_before - 0.02
        assert cal(np.array([0.5]))[0] == pytest.approx(0.125, abs=0.06 if method == "platt"
                                                       else 0.03)
        again = Calibration.from_dict(cal.to_dict())             # JSON round trip
        assert np.allclose(again(p[:100]), cal(p[:100]))
    rel = reliability_table(pred.assign(proba=fit_calibration(pred)(p)))
    full = rel[rel["n"] > 500]
    assert np.abs(full["mean_predicted"] - full["observed_rate"]).max() < 0.03
    assert brier_score([0, 1], [0.0, 1.0]) == 0.0 and brier_score([1], [0.0]) == 1.0
    with pytest.raises(ValueError, match="both classes"):
        fit_calibration(pred.assign(interacts=0))


def test_validation_split_keeps_persons_whole():
    data = intent.load_dataset("waiter", seed=0, n_sequences=40).data
    seqs = data.sequences.copy()
    seqs["person"] = seqs["sequence_id"] // 4          # 4 sequences per person
    data = dataclasses.replace(data, sequences=seqs)
    fit, val, unit = validation_split(data, 0.25, seed=3)
    assert unit == "person" and set(fit).isdisjoint(val) and len(fit) + len(val) == 40
    pf = set(seqs.set_index("sequence_id").loc[fit, "person"])
    pv = set(seqs.set_index("sequence_id").loc[val, "person"])
    assert pf.isdisjoint(pv)
    assert seqs.set_index("sequence_id").loc[val, "label"].nunique() == 2


@pytest.mark.slow
def test_stored_calibration_and_threshold_used_batch_and_online(tmp_path):
    from online.scenes import scene          # same synthetic scene as the online tests

    tracks = scene()
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg)
    X = intent.feature_matrix(lab.samples, "f4")
    est = make_model("lc").fit(X, lab.samples["interacts"].to_numpy())
    cal = Calibration("isotonic", (0.0, 0.2, 0.6, 1.0), (0.0, 0.05, 0.5, 0.9))
    meta = {"calibration": cal.to_dict(),
            "operating_point": {"threshold": 0.42, "rule": "fixed threshold 0.42",
                                "n_sequences": 7}}
    save_model(ModelBundle(est, "f4", 10.0, metadata=meta), tmp_path / "m.pt")
    b = load_model(tmp_path / "m.pt")
    raw = b.predict_proba(lab.samples, calibrated=False)
    assert np.allclose(b.predict_proba(lab.samples), np.interp(raw, cal.x, cal.y))
    pred = IntentionPredictor(b, record_steps=True)
    assert pred.threshold == 0.42 and "model file" in pred.threshold_source
    replay(tracks, pred)
    st = pred.steps()
    assert st["probability"].max() <= 0.9 + 1e-9          # the calibration's ceiling
    # online and batch agree once calibrated (same sequences, same grid)
    assert np.sort(st["probability"].to_numpy())[-50:] == pytest.approx(
        np.sort(b.predict_proba(seg))[-50:], abs=1e-6)
    pol = ReactionPolicy(model=b)
    assert pol.threshold == 0.42 and "model file" in pol.describe()
    assert ReactionPolicy(0.7, model=b).threshold_source == "given by the caller"
    assert ReactionPolicy().threshold == 0.86 and "paper" in ReactionPolicy().threshold_source
    assert IntentionPredictor(b, threshold=0.3).threshold_source == "given by the caller"
    # a model file without operating point: the paper's, said so
    save_model(ModelBundle(est, "f4", 10.0), tmp_path / "old.pt")
    thr, src = load_model(tmp_path / "old.pt").threshold()
    assert thr == 0.86 and "stores none" in src


def test_engagement_summary_counts():
    seqs = pd.DataFrame({"sequence_id": [0, 1, 2, 3], "track_id": [1, 2, 3, 4],
                         "t_start": [0.0, 0.0, 10.0, 20.0], "t_end": [9.0, 9.0, 19.0, 29.0],
                         "t_interaction": [8.0, np.nan, 15.0, 25.0], "label": [1, 0, 1, 1]})
    ev = pd.DataFrame({"t": [5.0, 6.0, 16.0, 40.0], "kind": "engage",
                       "track_id": [1, 2, 3, 9]})
    s = engagement_summary(ev, seqs)
    assert s["engaged_sequences"] == 3 and s["precision"] == pytest.approx(2 / 3)
    assert s["anticipated"] == 1 and s["late"] == 1 and s["recall"] == pytest.approx(1 / 3)
    assert s["mean_advance_s"] == 3.0 and s["unmatched_engagements"] == 1
