"""The notebooks' side of the study: protocol sizes and the data wrapper."""
from __future__ import annotations

import pandas as pd

from intent.config import FULL_SETTINGS, QUICK_SETTINGS
from intent.dataset import Dataset
from intent.label import LabelledData
from intent.study import StudyData, paper


def test_full_settings_are_the_papers_protocol():
    # config may not import the study: its literals must agree with intent.study.paper
    assert FULL_SETTINGS["n_days"] == paper.SSL_N_DAYS == 10
    assert FULL_SETTINGS["n_runs"] == paper.SSL_N_RUNS == 20
    assert FULL_SETTINGS["waiter_days"] == max(paper.WAITER_DAY_AUROC) == 3
    assert set(QUICK_SETTINGS) == set(FULL_SETTINGS)
    assert all(QUICK_SETTINGS[k] <= FULL_SETTINGS[k] for k in FULL_SETTINGS)


def test_study_data_is_a_dataset_with_spec_truth_and_events():
    seqs = pd.DataFrame({"sequence_id": [0, 1], "label": [1, 0], "day": [0, 1]})
    samples = pd.DataFrame({"sequence_id": [0, 1], "head_yaw": [float("nan")] * 2})
    lab = LabelledData(samples=samples, sequences=seqs, rate_hz=10.0, source="recording r.csv",
                       report={"labeller": "distance heuristic"})
    ds = Dataset("r", lab, pd.DataFrame(), False)
    sd = StudyData.of(ds, "/data/r.csv")
    assert isinstance(sd, Dataset) and sd.labelled is lab and sd.spec == "/data/r.csv"
    assert sd.description == "recording r.csv" and sd.labeller == "distance heuristic"
    # a recording has no truth and no events unless given; an all-NaN head yaw is no head yaw
    assert sd.truth is None and sd.events is None and sd.n_days == 2
    assert sd.lacks("truth", "events", "head_yaw") == ["truth", "events", "head_yaw"]
    ev = pd.DataFrame({"track_id": [1], "t": [2.0]})
    assert StudyData.of(ds, "r", events=ev).lacks("events") == []


def test_a_report_counts_its_own_run(tmp_path, monkeypatch):
    """Each report's cache line and census count the work since its study.start
    (the counters are per process), every fit included (those of intent.models.fit_cache:
    deployment models, online retraining), with the kernel's CPU seconds and its workers'."""
    import json

    import numpy as np

    from intent import study
    from intent.evaluate import census
    from intent.models import fit_cache, make_model

    monkeypatch.setenv(study.ENV_OUT, str(tmp_path))
    monkeypatch.setenv(study.ENV_RUN_ID, "r1")
    census._CACHE_STATS["fits_run"] += 5            # an earlier notebook in this process
    fit_cache.fit_in_place(make_model("lc"), np.random.default_rng(0).random((40, 2)),
                           np.arange(40) % 2)       # ... and its fit: not this report's
    run = study.start("99-census", {}, reads=("00-data",))
    X, y = np.random.default_rng(1).random((60, 2)), np.arange(60) % 2
    with fit_cache.census_step("deployment model"):
        fit_cache.fit_in_place(make_model("lc"), X, y)
    census.add_worker_cpu(2.5)
    run.finish({"x": 1})
    doc = json.loads((tmp_path / "99-census.json").read_text())
    assert doc["reads"] == ["00-data"]
    assert doc["cache"]["fits_run"] == 0 and doc["cache"]["model_fits_run"] == 1
    assert [(f["step"], f["model"], f["fits"]) for f in doc["fits"]] == [
        ("deployment model", "StaticClassifier", 1)]
    cpu = doc["cpu_seconds"]
    assert cpu["workers"] == 2.5 and cpu["kernel"] >= 0
    assert cpu["total"] == round(cpu["kernel"] + 2.5, 1)
