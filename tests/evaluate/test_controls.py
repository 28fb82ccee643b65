"""The controls: a fixed-sign cue score, the refusal of scores that cannot rank sequences, and
the presence cues scored by the same protocol as the models."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent import evaluate as ev
from intent.evaluate.controls import CueScore, sequence_score_degeneracy

from .synthetic import labelled_data


def test_cue_score_keeps_its_sign_whatever_the_labels_say():
    x = np.arange(10, dtype=float)[:, None]
    y = (x[:, 0] < 5).astype(int)                 # short cues are the positives here
    p = CueScore().fit(x, y).predict_proba(x)[:, 1]
    assert np.all(np.diff(p) > 0)                 # still increasing: the sign is not learnt
    assert p[0] == 0.0 and p[5] == pytest.approx(5 / 15)
    np.testing.assert_allclose(CueScore().fit(x, y).predict_proba(x).sum(axis=1), 1.0)
    # it learns nothing: other training rows give the same scores
    q = CueScore().fit(x[:3] * 7, 1 - y[:3]).predict_proba(x)[:, 1]
    np.testing.assert_array_equal(p, q)
    assert CueScore(scale_s=1.0).fit(x, y).predict_proba([[1.0]])[0, 1] == 0.5


def test_cue_score_refuses_negative_cues_and_bad_scales():
    with pytest.raises(ValueError, match=">= 0"):
        CueScore().fit(np.array([[-1.0], [2.0]]), [0, 1])
    with pytest.raises(ValueError, match="column 1"):
        CueScore(column=1).fit(np.ones((3, 1)), [0, 1, 0])
    with pytest.raises(ValueError, match="scale_s"):
        CueScore(scale_s=0.0).fit(np.ones((3, 1)), [0, 1, 0])


def _pred(scores_by_seq, fold_by_seq=None):
    rows = []
    for sid, scores in scores_by_seq.items():
        for k, p in enumerate(scores):
            rows.append({"sequence_id": sid, "t": k / 10, "proba": p,
                         **({"fold": fold_by_seq[sid]} if fold_by_seq else {})})
    return pd.DataFrame(rows)


def test_constant_sequence_scores_are_degenerate():
    why = sequence_score_degeneracy(_pred({0: [0.3, 0.2], 1: [0.3, 0.1], 2: [0.1, 0.3]}))
    assert why is not None and "3 sequence scores are all equal" in why


def test_one_value_per_fold_is_degenerate_and_a_ranking_is_not():
    scores = {0: [0.4, 0.1], 1: [0.4, 0.2], 2: [0.6, 0.3], 3: [0.6, 0.5]}
    folds = {0: 0, 1: 0, 2: 1, 3: 1}
    why = sequence_score_degeneracy(_pred(scores, folds))
    assert why is not None and "one value per fold" in why
    scores[3] = [0.6, 0.7]                        # one fold now ranks its sequences
    assert sequence_score_degeneracy(_pred(scores, folds)) is None
    assert sequence_score_degeneracy(_pred({0: [0.1], 1: [0.2]})) is None


@pytest.mark.slow
def test_every_control_runs_through_the_protocol_and_the_learnt_time_is_refused_there():
    data = labelled_data(n_seq=45, seed=1, kind="approach")
    out = {}
    for name, (m, fs) in ev.CONTROLS.items():
        p = ev.cross_val_predict_sequences(m, data, fs, n_folds=3, seed=0, cache=False)
        assert len(p) == len(data.samples) and p["proba"].between(0, 1).all(), name
        out[name] = (ev.sequence_metrics(p, data.sequences).auroc, sequence_score_degeneracy(p))
    # the positives walk in to 0.6 m: the presence and closest-approach cues see it
    for name in ("dwell_so_far", "closest_approach"):
        assert out[name][0] > 0.9 and out[name][1] is None, (name, out[name])
    assert out["elapsed"][1] is None
    # elapsed ranks sequences exactly as their durations do; dwell_so_far as their time within 1 m
    from sklearn.metrics import roc_auc_score
    g = data.samples.groupby("sequence_id")
    lab = data.sequences.set_index("sequence_id")["label"]
    dur = g["t"].max() - g["t"].min()
    y = lab.reindex(dur.index)
    # (the protocol stores probabilities as float32, as it stores every model's)
    assert out["elapsed"][0] == pytest.approx(
        roc_auc_score(y, (dur / (dur + 10.0)).astype(np.float32)))
    # (the same as the durations' own AUROC, up to ties that float rounding splits or merges)
    assert out["elapsed"][0] == pytest.approx(roc_auc_score(y, dur.round(6)), abs=0.01)
    assert set(ev.SEQUENCE_CONTROLS) <= set(ev.CONTROLS) and \
        set(ev.SAMPLE_CONTROLS) <= set(ev.CONTROLS)
    assert "time_since_start" not in ev.SEQUENCE_CONTROLS
