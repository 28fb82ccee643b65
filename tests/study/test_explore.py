"""intent.explore (the logic behind notebooks/12-explore): the decision at a threshold and the
per-bin AUROC grid for chosen bins, on hand-built predictions whose answers are counted by hand."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from intent.study import explore as ex

T = [0.0, 2.0, 4.0, 6.0, 8.0]        # s
D = [4.0, 3.0, 2.0, 1.5, 1.2]        # m: the first two samples beyond 2.5 m, three within
PROBA = {1: [0.2, 0.4, 0.6, 0.8, 0.9],    # interacts at t = 10 s
         2: [0.1, 0.2, 0.3, 0.55, 0.7],   # interacts at t = 10 s
         3: [0.1, 0.3, 0.45, 0.3, 0.2],   # passes (max 0.45)
         4: [0.1, 0.2, 0.65, 0.4, 0.3]}   # passes (max 0.65)
LABEL = {1: 1, 2: 1, 3: 0, 4: 0}


def _preds():
    rows = [dict(sequence_id=s, t=t, d=d, interacts=LABEL[s], scored=True, proba=p)
            for s, ps in PROBA.items() for t, d, p in zip(T, D, ps)]
    lstm = pd.DataFrame(rows)
    flat = lstm.assign(proba=0.5)
    seqs = pd.DataFrame({"sequence_id": list(LABEL), "label": list(LABEL.values()),
                         "t_interaction": [10.0, 10.0, np.nan, np.nan]})
    return {("lstm", "f5"): lstm, ("lc", "f1"): flat}, seqs


def test_decision_at_threshold():
    preds, seqs = _preds()
    # 0.5: sequence 1 crosses at t = 4 s (advance 6 s), 2 at t = 6 s (4 s), 4 is a false alarm
    r = ex.explore(preds, seqs, threshold=0.5, edges_m=(2.5,))
    assert (r.at["tp"], r.at["fp"], r.at["fn"], r.at["tn"]) == (2, 1, 0, 1)
    assert r.at["tpr"] == 1.0 and r.at["precision"] == pytest.approx(2 / 3)
    assert r.at["advance_time_s"] == pytest.approx(5.0)
    assert r.at["advance_distance_m"] == pytest.approx((2.0 + 1.5) / 2)
    # 0.75: only sequence 1 crosses (at t = 6 s); the false alarm is gone, so is sequence 2
    r = ex.explore(preds, seqs, threshold=0.75, edges_m=(2.5,))
    assert (r.at["tp"], r.at["fp"], r.at["fn"]) == (1, 0, 1)
    assert r.at["tpr"] == 0.5 and r.at["precision"] == 1.0
    assert r.at["advance_time_s"] == pytest.approx(4.0)
    # the curve covers the grid and agrees with the exact threshold
    row = r.curve.loc[np.isclose(r.curve["threshold"], 0.75)].iloc[0]
    assert row["tp"] == 1 and row["fp"] == 0


def test_per_bin_grid_for_chosen_bins():
    preds, seqs = _preds()
    r = ex.explore(preds, seqs, threshold=0.5, edges_m=(2.5,))
    assert r.bins == ((0.0, 2.5), (2.5, math.inf))
    g = r.grid
    assert list(g.columns) == ["0-2.5", ">=2.5", "mean"]
    # within 2.5 m: 30 of the 36 positive-negative pairs ordered right (ties count half)
    assert g.loc[("lstm", "f5"), "0-2.5"] == pytest.approx(30 / 36)
    # beyond: 10 of 16
    assert g.loc[("lstm", "f5"), ">=2.5"] == pytest.approx(10 / 16)
    assert g.loc[("lstm", "f5"), "mean"] == pytest.approx((30 / 36 + 10 / 16) / 2)
    assert (g.loc[("lc", "f1")] == 0.5).all()          # a constant score is at chance
    near = r.per_bin[(r.per_bin["model"] == "lstm") & (r.per_bin["bin"] == "0-2.5")].iloc[0]
    assert (near["n_samples"], near["n_pos"], near["n_neg"], near["n_sequences"]) == (12, 6, 6, 4)
    # the paper's seven bins: samples at 1.2 and 1.5 m fall in 1-1.25 and 1.25-2
    r7 = ex.explore(preds, seqs, threshold=0.5)
    assert len(r7.bins) == 7 and r7.grid.shape == (2, 8)


def test_bad_choices_are_refused():
    preds, seqs = _preds()
    with pytest.raises(ValueError, match="increase strictly"):
        ex.bins_from_edges([2.0, 1.0])
    with pytest.raises(ValueError, match="> 0 m"):
        ex.bins_from_edges([0.0, 1.0])
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        ex.explore(preds, seqs, threshold=1.5)
    with pytest.raises(KeyError, match="lstm/f5"):
        ex.explore(preds, seqs, config=("rf", "f6"))
    with pytest.raises(ValueError, match="valid"):
        ex.bin_edges([1.0], mode="log")


def test_bin_edges():
    d = np.arange(1.0, 9.0)                               # 1 ... 8 m
    assert ex.bin_edges(d, "equal counts", 4) == (2.75, 4.5, 6.25)
    assert ex.bin_edges(d, "equal width", 4, max_m=3.0) == (1.0, 2.0, 3.0)
    assert ex.bin_edges(d, "paper") == (0.75, 1.0, 1.25, 2.0, 2.5, 3.0)


def test_anticipation_view_judges_only_decisions_before_arrival():
    preds, seqs = _preds()
    for cfg in preds:            # sequence 1 arrives within 1 m at t = 6 s (d 0.8 m)
        p = preds[cfg]
        p.loc[(p["sequence_id"] == 1) & (p["t"] == 6.0), "d"] = 0.8
    # at 0.75 sequence 1 crosses at 6 s, exactly on arrival: a TP of the paper's protocol,
    # nothing before arrival (its samples before 6 s reach 0.6)
    paper = ex.explore(preds, seqs, threshold=0.75, edges_m=(2.5,))
    ahead = ex.explore(preds, seqs, threshold=0.75, edges_m=(2.5,), view="anticipation")
    assert paper.at["tp"] == 1 and ahead.at["tp"] == 0
    assert paper.at["share_decided_before_arrival"] == 0.0
    # at 0.5 both interactions are decided before arriving (1 at 4 s < 6 s, 2 at 6 s < 10 s)
    r = ex.explore(preds, seqs, threshold=0.5, edges_m=(2.5,), view="anticipation")
    assert r.at["tp"] == 2 and r.at["share_decided_before_arrival"] == 1.0
    # 3 s ahead: 1 keeps t < 3 s (max 0.4), 2 keeps t < 7 s (0.55): one of two
    r3 = ex.explore(preds, seqs, threshold=0.5, edges_m=(2.5,), view="anticipation",
                    lead_s=3.0)
    assert r3.at["tp"] == 1 and r3.at["tpr"] == 0.5
    assert r3.counts["n_positive"] == 2 and r3.counts["n_positive_left_out"] == 0
    tab = ex.decision_table(paper, r3)
    assert list(tab.index) == ["paper's protocol", "3 s before arrival"]
    assert tab.loc["3 s before arrival", "positives (left out)"] == "2 (0)"
    with pytest.raises(ValueError, match="view="):
        ex.explore(preds, seqs, view="ahead")
    with pytest.raises(ValueError, match="lead_s"):
        ex.explore(preds, seqs, view="anticipation", lead_s=-1.0)
