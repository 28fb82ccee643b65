"""The self-supervised collector: label, store, retrain, reopen; the event labeller."""
from __future__ import annotations

import numpy as np
import pytest

import intent
from intent.online import SelfSupervisedCollector, frames_of


def test_collector_labels_stores_and_retrains(tmp_path, tracks):
    col = SelfSupervisedCollector(tmp_path / "robot", "distance", model="lstm",
                                  feature_set="f5", model_params={"max_epochs": 2},
                                  min_sequences=4)
    half = tracks[tracks.t < tracks.t.median()]
    rest = tracks[tracks.t >= tracks.t.median()]
    outs = []
    for t, persons in frames_of(half):
        outs.append(col.step(t, persons))
    assert all(o == {} for o in outs), "no model yet: the robot does not react"
    col.close()
    stored = col.data()
    # the stored sequences are exactly the offline pipeline's on the same tracks
    offline = intent.label_by_distance(intent.segment(half))
    assert len(stored.sequences) == len(offline.sequences)
    assert sorted(stored.sequences.n_samples) == sorted(offline.sequences.n_samples)
    assert stored.sequences.label.sum() == offline.sequences.label.sum()
    r1 = col.retrain()
    assert r1.version == 1 and r1.path.exists() and "prev_pooled_auroc" not in r1.metrics
    probs = [col.step(t, p) for t, p in frames_of(rest)]
    assert any(probs), "with a model the robot predicts"
    col.close()
    r2 = col.retrain()
    assert r2.version == 2 and r2.n_sequences > r1.n_sequences
    assert r2.metrics["prev_version"] == 1 and r2.metrics["prev_n_sequences"] > 0
    v = col.versions()
    assert list(v.version) == [1, 2]
    # reopening the directory finds the data and the latest model
    again = SelfSupervisedCollector(tmp_path / "robot", "distance", feature_set="f5")
    assert again.version == 2 and len(again.data().sequences) == r2.n_sequences


def test_collector_event_labeller(tmp_path):
    col = SelfSupervisedCollector(tmp_path, "events", feature_set="f3")
    t = np.arange(0, 6, 0.1)
    for tk in t:
        col.observe(tk, {"track_id": [5], "x": [3.0 - 0.4 * tk], "y": [0.0]})
    col.record_event(5, 5.0)                                  # the robot's head was touched
    col.observe(8.0, [])                                      # 2.1 s later: the track ended
    data = col.data()
    assert list(data.sequences.label) == [1]
    assert data.sequences.t_interaction.iloc[0] == pytest.approx(5.0)
