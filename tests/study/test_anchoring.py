"""intent.study.anchoring: the positive window at the interaction (the paper's) or at arrival,
trained on the same folds and scored against the same (paper's) labels."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent import evaluate as ev
from intent.dataset import load_dataset
from intent.label import anchor_window
from intent.study import anchoring as an


@pytest.fixture(scope="module")
def coffee():
    return load_dataset("coffee", seed=0, n_sequences=120).data


@pytest.mark.slow
def test_both_anchorings_are_scored_against_the_papers_labels(coffee, tmp_path, monkeypatch):
    monkeypatch.setenv("INTENT_CACHE_DIR", str(tmp_path))
    configs = {"lc_f3": ("lc", "f3"), "elapsed": ev.CONTROLS["elapsed"],
               "random": ev.CONTROLS["random"]}
    res = an.anchoring_comparison(coffee, configs, n_folds=3, seed=0)
    rows = {(r["config"], r["anchoring"]): r for r in res["rows"]}
    # a control that learns nothing runs once; a model runs under each anchoring
    assert set(rows) == {("lc_f3", "interaction"), ("lc_f3", "arrival"),
                         ("elapsed", "either (learns nothing)"),
                         ("random", "either (learns nothing)")}
    # the paper's anchoring row is the paper's protocol itself
    p = ev.cross_val_predict_sequences("lc", coffee, "f3", n_folds=3, seed=0)
    assert rows[("lc_f3", "interaction")]["mean_bin_auroc"] == pytest.approx(ev.mean_bin_auroc(p))
    # the arrival row: trained on the re-anchored labels, scored on the paper's
    arr = anchor_window(coffee, "arrival")
    q = ev.cross_val_predict_sequences("lc", arr, "f3", n_folds=3, seed=0)
    assert not np.allclose(p["proba"], q["proba"])                 # other labels, other fit
    q = q.assign(interacts=coffee.samples["interacts"].to_numpy(),
                 scored=coffee.samples["scored"].to_numpy())
    r = rows[("lc_f3", "arrival")]
    assert r["mean_bin_auroc"] == pytest.approx(ev.mean_bin_auroc(q))
    assert r["sequence_auroc"] == pytest.approx(ev.sequence_metrics(q, coffee.sequences).auroc)
    dec = ev.arrival_decisions(q, coffee.sequences, r["operating_threshold"])
    assert r["share_decided_before_arrival"] == pytest.approx(dec["share_decided_before_arrival"])
    # the lead-time records name both anchorings, the controls once
    names = {x["config"] for x in res["lead_time"]}
    assert names == {"lc_f3 (interaction)", "lc_f3 (arrival)", "elapsed", "random"}
    assert res["labels"]["window_anchor"] == "arrival"
    tab = an.anchoring_table(res)
    assert "lc f3 (arrival)" in tab.index and "elapsed" in tab.index
    assert "share decided before arrival" in tab.columns


@pytest.mark.slow
def test_predictions_on_other_rows_are_refused(coffee):
    pred = pd.DataFrame({"sequence_id": [0, 1], "proba": [0.1, 0.2]})
    with pytest.raises(ValueError, match="not the data's samples"):
        an._paper_labelled(pred, coffee)


def test_configs_hold_the_model_on_distance_alone_and_the_sequence_controls():
    cfg = an.anchoring_configs("lstm", "f5", name="lstm")
    assert list(cfg)[:2] == ["lstm_f5", "lstm_f1"]
    assert set(ev.SEQUENCE_CONTROLS) <= set(cfg)
    assert an.learns_nothing(cfg["elapsed"][0]) and an.learns_nothing("random")
    assert not an.learns_nothing(cfg["closest_approach"][0])
