"""Tests of intent.evaluate.metrics with hand-computed answers."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from intent import evaluate
from intent.evaluate import per_bin_auroc, pooled_auroc, predictions_frame, sequence_metrics

from .synthetic import labelled_data

ROOT = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------------- per-bin metrics

def test_one_class_bin_is_nan_with_counts():
    pred = pd.DataFrame({"sequence_id": [0, 0, 1, 1, 2], "t": [0, .1, 0, .1, 0],
                         "d": [0.5, 0.6, 0.5, 3.2, 3.5], "interacts": [1, 1, 0, 0, 1],
                         "proba": [.9, .8, .2, .3, .7]})
    pb = per_bin_auroc(pred).set_index("bin")
    assert pb.loc["<0.75", "auroc"] == 1.0
    assert pb.loc[">=3", "auroc"] == 1.0
    assert np.isnan(pb.loc["1-1.25", "auroc"]) and pb.loc["1-1.25", "n_samples"] == 0
    assert pb.loc["mean", "auroc"] == 1.0 and pb.loc["mean", "n_samples"] == 5
    one = pred[pred["d"] < 1].assign(interacts=1)
    pb1 = per_bin_auroc(one).set_index("bin")
    assert np.isnan(pb1.loc["<0.75", "auroc"]) and pb1.loc["<0.75", "n_pos"] == 3
    assert np.isnan(pooled_auroc(one))


# ----------------------------------------------------------------------- sequence metrics

def _three_sequences():
    """Two positive sequences (interaction at their last sample) and one negative."""
    pred = pd.DataFrame({
        "sequence_id": [0, 0, 0, 0, 1, 1, 1, 2, 2, 2],
        "t": [0., 1., 2., 3., 10., 11., 12., 20., 21., 22.],
        "d": [3., 2., 1., .5, 3.5, 2.5, 1.5, 2., 1.8, 2.5],
        "interacts": [1, 1, 1, 1, 1, 1, 1, 0, 0, 0],
        "proba": [.2, .6, .9, .7, .1, .3, .4, .5, .7, .2]})
    seqs = pd.DataFrame({"sequence_id": [0, 1, 2], "label": [1, 1, 0],
                         "t_interaction": [3.0, 12.0, np.nan]})
    return pred, seqs


def test_three_hand_made_sequences_give_the_hand_computed_metrics():
    pred, seqs = _three_sequences()
    sm = sequence_metrics(pred, seqs, thresholds=[0.25, 0.5, 0.8, 0.95])
    c = sm.curve.set_index("threshold")
    # h = 0.25: seq0 crosses at t=1 (adv 2 s, 2 m), seq1 at t=11 (adv 1 s, 2.5 m), seq2 FP
    r = c.loc[0.25]
    assert (r.tp, r.fp, r.tn, r.fn) == (2, 1, 0, 0)
    assert r.tpr == 1 and r.fpr == 1 and r.precision == pytest.approx(2 / 3)
    assert r.advance_time_s == pytest.approx(1.5) and r.advance_distance_m == pytest.approx(2.25)
    # h = 0.5: p must *exceed* h: seq2 crosses at t=21 (0.7), not at 0.5; seq1 never
    r = c.loc[0.5]
    assert (r.tp, r.fp, r.tn, r.fn) == (1, 1, 0, 1)
    assert r.tpr == 0.5 and r.fpr == 1 and r.precision == 0.5
    assert r.advance_time_s == pytest.approx(2.0) and r.advance_distance_m == pytest.approx(2.0)
    # h = 0.8: seq0 at t=2 (adv 1 s, 1 m) only
    r = c.loc[0.8]
    assert (r.tp, r.fp, r.tn, r.fn) == (1, 0, 1, 1)
    assert r.precision == 1 and r.advance_time_s == pytest.approx(1.0)
    # h = 0.95: nothing crosses
    r = c.loc[0.95]
    assert (r.tp, r.fp) == (0, 0) and np.isnan(r.precision) and np.isnan(r.advance_time_s)
    # sequence AUROC over max scores: positives 0.9, 0.4 vs negative 0.7 -> 1/2
    assert sm.auroc == 0.5
    assert sm.recall1_threshold == 0.25 and sm.recall1["precision"] == pytest.approx(2 / 3)
    # default grid: recall 1 needs h < 0.4 -> 0.395
    sm2 = sequence_metrics(pred, seqs)
    assert sm2.recall1_threshold == pytest.approx(0.395)
    assert sm2.at(0.5)["tp"] == 1


def test_sequence_metrics_brute_force_agreement():
    rng = np.random.default_rng(0)
    data = labelled_data(n_seq=40, seed=3)
    pred = predictions_frame(data, rng.uniform(size=len(data.samples)))
    thr = np.linspace(0, 1, 21)
    sm = sequence_metrics(pred, data.sequences, thr)
    for h, row in zip(thr, sm.curve.itertuples()):
        tp = fp = 0
        adv = []
        for sid, g in pred.groupby("sequence_id"):
            over = np.flatnonzero(g["proba"].to_numpy() > h)
            lab = data.sequences.set_index("sequence_id").loc[sid, "label"]
            if len(over):
                if lab:
                    tp += 1
                    ti = data.sequences.set_index("sequence_id").loc[sid, "t_interaction"]
                    adv.append(ti - g["t"].to_numpy()[over[0]])
                else:
                    fp += 1
        assert (row.tp, row.fp) == (tp, fp)
        if adv:
            assert row.advance_time_s == pytest.approx(np.mean(adv))

def test_history_samples_are_out_of_every_sample_metric():
    pred = pd.DataFrame({"sequence_id": [0, 0, 0, 1, 1], "t": [0, 1, 2, 0, 1.0],
                         "d": [3.0, 2.0, 0.5, 3.0, 2.0], "interacts": [0, 1, 1, 0, 0],
                         "scored": [False, True, True, True, True],
                         "proba": [0.99, 0.9, 0.8, 0.1, 0.2]})
    # with the unscored history sample (label 0, score 0.99) the AUROC would be below 1
    assert pooled_auroc(pred) == 1.0
    assert pooled_auroc(pred.assign(scored=True)) < 1.0
    assert per_bin_auroc(pred)["n_samples"].iloc[-1] == 4
    # the sequence-level decision sees the whole sequence: the crossing at t=0 counts
    sm = sequence_metrics(pred, thresholds=[0.95])
    assert sm.curve["tp"].iloc[0] == 1 and sm.curve["advance_time_s"].iloc[0] == 2.0


def test_advance_before_entering_1_m():
    pred = pd.DataFrame({"sequence_id": [0] * 5, "t": [0.0, 1, 2, 3, 4],
                         "d": [3.0, 2.0, 0.9, 0.8, 0.7], "interacts": [1] * 5,
                         "proba": [0.1, 0.7, 0.8, 0.9, 0.95]})
    c = sequence_metrics(pred, thresholds=[0.5, 0.85]).curve.set_index("threshold")
    # first entry within 1 m at t = 2 s; the interaction (last sample) at t = 4 s
    assert c.loc[0.5, "advance_time_s"] == 3.0 and c.loc[0.5, "advance_before_entry_s"] == 1.0
    assert c.loc[0.5, "share_before_entry"] == 1.0
    assert c.loc[0.85, "advance_before_entry_s"] == -1.0 and c.loc[0.85, "share_before_entry"] == 0


@pytest.mark.slow
def test_metrics_load_without_the_fit_machinery():
    """The online runtime imports the metrics only: neither the models nor the fit runner."""
    code = ("import sys, intent.evaluate.metrics as m; "
            "print(sorted(k for k in ('intent.models', 'intent.evaluate.runner', "
            "'intent.evaluate.experiments', 'sklearn.ensemble') if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONPATH": str(ROOT)}).stdout
    assert out.strip() == "[]"
    # the package's public names still resolve, each from its module
    from intent import evaluate as ev
    assert ev.pooled_auroc is ev.metrics.pooled_auroc and ev.ssl_days.__module__ == \
        "intent.evaluate.experiments"
    assert all(getattr(ev, name) is not None for name in ev.__all__)
    with pytest.raises(AttributeError, match="no_such_metric"):
        ev.no_such_metric


def _sequence_table_by_groupby(pred, sequences=None, score="proba"):
    """The definition of sequence_table in pandas (its former implementation)."""
    g = pred.groupby("sequence_id", sort=True)
    tab = pd.DataFrame({"label": g["interacts"].max().astype(int), "max_proba": g[score].max(),
                        "t_last": g["t"].max()})
    if sequences is not None:
        s = sequences.set_index("sequence_id")
        tab["label"] = s["label"].reindex(tab.index).fillna(tab["label"]).astype(int)
        tab["t_interaction"] = (s["t_interaction"].reindex(tab.index)
                                if "t_interaction" in s else np.nan)
    else:
        tab["t_interaction"] = np.nan
    fill = tab["t_interaction"].isna() & (tab["label"] == 1)
    tab.loc[fill, "t_interaction"] = tab.loc[fill, "t_last"]
    tab.loc[tab["label"] == 0, "t_interaction"] = np.nan
    return tab.drop(columns="t_last").reset_index()


def test_sequence_table_equals_its_groupby_definition_bit_for_bit():
    """Unsorted and sorted ids, NaN scores (a whole sequence's too), an integer score, the
    sequences table with ids the samples lack, NaN labels and interaction times, an empty
    sequences table (every label from the samples)."""
    rng = np.random.default_rng(0)
    for case in range(60):
        n_seq = int(rng.integers(1, 20))
        ids = rng.choice(rng.permutation(100)[:n_seq], size=int(rng.integers(n_seq, 200)))
        ids = np.sort(ids) if case % 3 == 0 else ids
        n = len(ids)
        pred = pd.DataFrame({"sequence_id": ids, "t": rng.random(n) * 20,
                             "interacts": rng.integers(0, 2, n), "proba": rng.random(n)})
        if case % 5 == 0:
            pred.loc[rng.random(n) < 0.2, "proba"] = np.nan
            pred.loc[pred["sequence_id"] == ids[0], "proba"] = np.nan
        if case % 11 == 0:
            pred["proba"] = rng.integers(0, 3, n)
        seqs = None
        if case % 2 == 0:
            u = np.unique(ids)
            seqs = pd.DataFrame({"sequence_id": rng.permutation(np.r_[u[1:], [998, 999]])})
            seqs["label"] = rng.integers(0, 2, len(seqs)).astype(float)
            seqs.loc[rng.random(len(seqs)) < 0.1, "label"] = np.nan
            if case % 4 == 0:
                seqs["t_interaction"] = np.where(rng.random(len(seqs)) < 0.3, np.nan,
                                                 rng.random(len(seqs)) * 20)
        pd.testing.assert_frame_equal(evaluate.sequence_table(pred, seqs),
                                      _sequence_table_by_groupby(pred, seqs), check_exact=True)
        if case % 10 == 0:
            none = pd.DataFrame({"sequence_id": np.array([], int), "label": np.array([], float),
                                 "t_interaction": np.array([], float)})
            pd.testing.assert_frame_equal(evaluate.sequence_table(pred, none),
                                          _sequence_table_by_groupby(pred, none),
                                          check_exact=True)
