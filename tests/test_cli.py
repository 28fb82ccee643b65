"""`python -m intent train` / `replay`: end to end on simulated data and a Kinect JSON file."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

import intent
from intent.cli import main
from intent.models.model_file import read_metadata

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "intent", *args], capture_output=True,
                          text=True, env=env, cwd=ROOT)


@pytest.mark.slow
def test_help_documents_every_option():
    r = run_cli("--help")
    assert r.returncode == 0 and "train" in r.stdout and "replay" in r.stdout
    r = run_cli("replay", "--help")
    assert r.returncode == 0
    for opt in ("--model", "--threshold", "--out", "--probabilities", "--irreversible",
                "--min-hold-s", "--release-threshold", "--on-bad-time", "--seed"):
        assert opt in r.stdout
    r = run_cli("train", "--help")
    for opt in ("--model", "--features", "--out", "--rate-hz", "--holdout", "--n-sequences",
                "--sensor-height"):
        assert opt in r.stdout
    # DATA's help names every input the loader takes, ROS 2 bags included
    assert all(w in " ".join(r.stdout.split()) for w in
               ("ROS 2 bag", "Kinect .json", ".sensor.json", ".events.csv", ".parquet"))


@pytest.mark.parametrize("args, msg", [
    ((), "required"),
    (("train", "coffee"), "--out"),
    (("train", "coffee", "--out", "m.pt", "--model", "svm"), "invalid choice"),
    (("train", "coffee", "--out", "m.pt", "--features", "f9"), "invalid choice"),
    (("replay", "x.csv", "--model", "m.pt", "--threshold", "1.5"), "not a probability"),
    (("replay", "x.csv", "--model", "m.pt", "--threshold", "abc"), "not a number"),
    (("train", "coffee", "--out", "m.pt", "--n-sequences", "-3"), "positive integer"),
])
def test_usage_errors_are_not_tracebacks(args, msg, capsys):
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    err = capsys.readouterr().err
    assert exc.value.code == 2 and msg in err and "usage:" in err


@pytest.mark.slow
def test_usage_error_in_a_real_process():
    r = run_cli("replay", "x.csv", "--model", "m.pt", "--threshold", "1.5")
    assert r.returncode == 2 and "not a probability" in r.stderr
    assert "Traceback" not in r.stderr


def test_input_errors_are_one_line(tmp_path, capsys):
    assert main(["train", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "m.pt")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("intent: error:") and "neither a simulator scenario" in err
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"garbage")
    (tmp_path / "rec.csv").write_text("track_id,t,x,y\n1,0.0,1.0,0.0\n1,0.1,1.0,0.0\n")
    assert main(["replay", str(tmp_path / "rec.csv"), "--model", str(bad)]) == 1
    assert "not an intent model file" in capsys.readouterr().err


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    out = d / "model.pt"
    code = main(["train", "waiter", "--n-sequences", "40", "--model", "lstm", "--features",
                 "f5", "--max-epochs", "3", "--holdout", "0.25", "--out", str(out)])
    assert code == 0
    return d, out


def test_train_writes_model_with_metadata(trained, capsys):
    d, out = trained
    meta = read_metadata(out)
    assert meta["feature_set"] == "f5" and meta["model_name"] == "lstm"
    assert meta["training_data"]["n_sequences"] == 30          # 40 minus the 25 % held out
    # the stored held-out AUROC is the saved model's on the held-out sequences (known split:
    # seed 0's permutation of the sequence ids), recomputed here
    import numpy as np
    from intent.dataset import load_dataset
    from intent.evaluate import pooled_auroc, predictions_frame
    from intent.models.model_file import load_model

    data = load_dataset("waiter", seed=0, n_sequences=40).data
    ids = np.random.default_rng(0).permutation(data.sequences["sequence_id"].to_numpy())
    test = data.subset(ids[:10])
    p = load_model(out).predict_proba(test.samples)
    assert meta["metrics"]["holdout_pooled_auroc"] == pytest.approx(
        pooled_auroc(predictions_frame(test, p)), abs=1e-6)
    assert meta["metrics"]["holdout_pooled_auroc"] > 0.6


@pytest.mark.slow
def test_replay_simulated_kinect_json(trained, capsys):
    d, model = trained
    from intent.simulate import simulate, write_kinect_json

    sim = simulate("waiter", seed=5, n_sequences=6)
    rec = d / "walks.json"
    write_kinect_json(sim, rec)
    pose = sim.sensor.pose()
    (d / "walks.sensor.json").write_text(json.dumps(
        {"height_m": pose.height_m, "pitch_rad": pose.pitch_rad, "x_m": pose.x_m,
         "y_m": pose.y_m, "yaw_rad": pose.yaw_rad}))
    sim.events.to_csv(d / "walks.events.csv", index=False)
    capsys.readouterr()
    out = d / "events.csv"
    assert main(["replay", str(rec), "--model", str(model), "--threshold", "0.5",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "people seen:" in text and "engagements:" in text and "interactions in the " \
        "recording: 3" in text
    ev = pd.read_csv(out)
    assert list(ev.columns)[:3] == ["t", "kind", "track_id"] and "advance_s" in ev
    probs = pd.read_csv(d / "events.probabilities.csv")
    assert len(probs) > 100 and probs["probability"].between(0, 1).all()
    # a model on f5 refuses a position-only recording, clearly
    sim.tracks.drop(columns=["torso_yaw", "head_yaw"]).to_csv(d / "pos.csv", index=False)
    assert main(["replay", str(d / "pos.csv"), "--model", str(model)]) == 1
    assert "needs torso_yaw, head_yaw" in capsys.readouterr().err


@pytest.mark.slow
def test_train_stores_operating_point_and_replay_uses_it(trained, capsys):
    d, out = trained
    meta = read_metadata(out)
    op, cal = meta["operating_point"], meta["calibration"]
    assert op["rule"] == "highest threshold with sequence recall >= 0.95"
    assert op["recall"] >= 0.95 and 0 < op["threshold"] < 1
    assert op["n_sequences"] == meta["metrics"]["validation_sequences"] == 6
    assert meta["metrics"]["fit_sequences"] == 24
    assert cal["method"] == "isotonic" and cal["brier_after"] <= cal["brier_before"]
    # in arrival terms: the share is of all the validation interactions
    assert op["share_decided_before_arrival"] == pytest.approx(
        op["n_decided_before_arrival"] / op["n_positive"])
    lo, hi = op["distance_at_decision_range_m"]
    assert lo <= op["median_distance_at_decision_m"] <= hi <= 4.0 + 1e-9
    capsys.readouterr()
    assert main(["replay", "waiter", "--n-sequences", "12", "--seed", "3", "--model",
                 str(out)]) == 0
    text = capsys.readouterr().out
    assert "in arrival terms:" in text and "engaged before the person came within 1 m" in text
    assert f"threshold: {op['threshold']:.3f} from model file: highest threshold" in text
    assert "probabilities calibrated (isotonic)" in text
    assert "precision" in text and "recall" in text
    assert main(["replay", "waiter", "--n-sequences", "12", "--seed", "3", "--model",
                 str(out), "--threshold", "0.99"]) == 0
    assert "threshold: 0.990 from --threshold" in capsys.readouterr().out


def test_train_rules_and_refusals(tmp_path, capsys):
    out = tmp_path / "m.pt"
    assert main(["train", "waiter", "--n-sequences", "40", "--model", "lc", "--features", "f3",
                 "--operating-point", "fixed=0.86", "--calibration", "platt",
                 "--out", str(out)]) == 0
    meta = read_metadata(out)
    assert meta["operating_point"]["threshold"] == 0.86
    assert meta["calibration"]["method"] == "platt"
    assert main(["train", "waiter", "--n-sequences", "40", "--model", "lc", "--features", "f3",
                 "--operating-point", "f1=0.5", "--out", str(out)]) == 1
    assert "--operating-point" in capsys.readouterr().err
    assert main(["train", "waiter", "--n-sequences", "40", "--model", "lc", "--features", "f3",
                 "--validation", "0", "--out", str(out)]) == 0
    assert "no calibration and no threshold chosen" in capsys.readouterr().out
    assert "operating_point" not in read_metadata(out)


def test_train_chooses_the_threshold_for_a_false_alarm_budget(tmp_path, capsys):
    out = tmp_path / "m.pt"
    assert main(["train", "waiter", "--n-sequences", "60", "--model", "lc", "--features", "f3",
                 "--max-false-alarms", "0.1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    op = read_metadata(out)["operating_point"]
    assert op["rule_kind"] == "false_alarms" and op["rule_value"] == 0.1
    assert op["deployment"]["false_alarm_share"] <= 0.1
    assert "as the robot meets people:" in text and "passers-by" in text
    # 60 walks leave a validation split of about 12, too few positives to rest a threshold on
    assert "warning: the validation split holds" in text and "--validation" in text
    assert main(["train", "waiter", "--n-sequences", "60", "--model", "lc", "--features", "f3",
                 "--max-false-alarms", "0.1", "--operating-point", "fixed=0.5",
                 "--out", str(out)]) == 1
    assert "give one" in capsys.readouterr().err


def test_progress_only_in_a_terminal(monkeypatch):
    from intent.progress import bar, progress_enabled

    class Tty:
        def isatty(self):
            return True
    for k in ("TQDM_DISABLE", "CI", "INTENT_HEADLESS"):
        monkeypatch.delenv(k, raising=False)
    assert progress_enabled(Tty()) and not progress_enabled(open(os.devnull, "w"))
    monkeypatch.setenv("CI", "true")
    assert not progress_enabled(Tty())                    # CI logs
    monkeypatch.delenv("CI")
    monkeypatch.setenv("TQDM_DISABLE", "1")               # the report's notebook kernels
    assert not progress_enabled(Tty())
    assert bar(range(3)).disable                         # pytest: stderr is no terminal


@pytest.mark.slow
def test_train_prints_the_decision_in_arrival_terms(tmp_path, capsys):
    """The lines a robot's operator reads: how many validation interactions the stored
    threshold decides before the person arrives within 1 m, and at what distance."""
    out = tmp_path / "m.pt"
    assert main(["train", "coffee", "--n-sequences", "120", "--model", "lc", "--features",
                 "f3", "--holdout", "0.25", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    op = read_metadata(out)["operating_point"]
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("in arrival terms"))
    assert f"{op['n_decided_before_arrival']} of {op['n_positive']} interactions" in line
    assert f"median distance at the decision {op['median_distance_at_decision_m']:.2f} m" in line
    metrics = read_metadata(out)["metrics"]
    assert 0.0 <= metrics["holdout_share_decided_before_arrival"] <= 1.0
    assert sum("in arrival terms" in ln for ln in text.splitlines()) == 2   # validation, hold-out


@pytest.mark.slow
def test_train_with_the_window_at_arrival(tmp_path, capsys):
    out = tmp_path / "m.pt"
    assert main(["train", "coffee", "--n-sequences", "120", "--model", "lc", "--features",
                 "f3", "--window-anchor", "arrival", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "positive window ending at arrival within 1 m" in text
    meta = read_metadata(out)
    assert meta["window_anchor"] == "arrival"
    paper = tmp_path / "paper.pt"
    assert main(["train", "coffee", "--n-sequences", "120", "--model", "lc", "--features",
                 "f3", "--out", str(paper)]) == 0
    ref = read_metadata(paper)
    assert ref["window_anchor"] == "interaction"
    # fewer positive training samples than with the paper's window (the stay is left out),
    # the same sequences and interactions
    assert meta["training_data"]["n_positive_samples"] < ref["training_data"]["n_positive_samples"]
    assert meta["training_data"]["n_sequences"] == ref["training_data"]["n_sequences"]
    with pytest.raises(SystemExit):
        main(["train", "coffee", "--out", str(out), "--window-anchor", "entry"])


@pytest.mark.slow
def test_train_to_anticipate_with_gradient_boosting_on_the_cues(tmp_path, capsys):
    out = tmp_path / "m.pt"
    assert main(["train", "coffee", "--n-sequences", "120", "--model", "hgb", "--features",
                 "fa", "--ahead", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "interacting 2 s before arrival within 1 m" in text and "trained hgb on fa" in text
    meta = read_metadata(out)
    assert meta["ahead_s"] == 2.0 and meta["feature_set"] == "fa"
    with pytest.raises(SystemExit):
        main(["train", "coffee", "--out", str(out), "--ahead", "-1"])
    assert main(["train", "coffee", "--n-sequences", "60", "--model", "lc", "--features", "fa",
                 "--ahead", "2", "--window-anchor", "arrival", "--out", str(out)]) != 0
    assert "give one of them" in capsys.readouterr().err


def test_replay_refuses_a_directory_as_out_or_model_before_any_work(trained, tmp_path, capsys):
    """``replay --out <dir>`` is refused before any replay work, with the kind of file name to
    give; a directory as --model is named a directory, not "does not exist"."""
    d, model = trained
    assert main(["replay", "coffee", "--model", str(model), "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert f"--out {tmp_path} is a directory; give a file name like events.csv" in err
    assert "replaying" not in err.lower()
    assert main(["replay", "coffee", "--model", str(tmp_path)]) == 1
    assert f"--model {tmp_path} is a directory: give the model file itself" in \
        capsys.readouterr().err


def test_every_lazy_submodule_imports():
    """Every lazy submodule listed in ``intent._SUBMODULES`` imports; a name that is no submodule
    (``intent.modelio``) is an AttributeError."""
    for name in intent._SUBMODULES:
        assert getattr(intent, name) is not None, name
    with pytest.raises(AttributeError):
        intent.modelio


def test_segment_refuses_an_absurd_rate():
    tracks = pd.DataFrame({"track_id": [1, 1], "t": [0.0, 1.0], "x": [2.0, 1.0], "y": [0.0, 0.0]})
    with pytest.raises(ValueError, match=r"rate_hz=1e\+06 Hz.*at most 1000 Hz"):
        intent.segment(tracks, rate_hz=1e6)
    assert len(intent.segment(tracks, rate_hz=1000.0)) == 1001          # 1 s at 1000 Hz


def test_kinect_without_a_pose_names_the_cli_option(tmp_path, capsys):
    """From the command line the error names the option --sensor-height, not sensor_pose=."""
    rec = tmp_path / "k.json"
    rec.write_text('{"frames": []}')
    assert main(["train", str(rec), "--out", str(tmp_path / "m.pt")]) == 1
    err = capsys.readouterr().err
    assert "k.json: a Kinect recording needs the sensor's pose: give --sensor-height M" in err
    assert "k.sensor.json" in err and "sensor_pose=" not in err


def test_broken_sensor_sidecar_and_obsmat_are_named(tmp_path):
    rec = tmp_path / "k.json"
    rec.write_text('{"frames": []}')
    side = tmp_path / "k.sensor.json"
    for text, match in (('{"height": 1.3}', r"k.sensor.json: .*unexpected keyword.*height_m, "
                                            r"pitch_rad"),
                        ("[1.3, 0]", r"k.sensor.json: a list, not an object"),
                        ('{"height_m": 130}', r"k.sensor.json: SensorPose.height_m = 130"),
                        ("height 1.3", r"k.sensor.json: not JSON")):
        side.write_text(text)
        with pytest.raises(ValueError, match=match):
            intent.load_dataset(str(rec))
    obsmat = tmp_path / "obsmat.txt"
    obsmat.write_text("1 1 0 0 0 0 0 0\n")
    with pytest.raises(intent.TrackTableError, match=r"obsmat.txt: unknown format '.txt'.*"
                                                     r"intent.read_ucy\(path"):
        intent.read_tracks(obsmat)


def test_events_sidecar_with_text_ids_labels_like_numbers(tmp_path):
    """Ids written "2" for a recording whose ids are 2 label like the numbers they are; an
    events file in ms names itself and the divisor."""
    from conftest import passer, walker
    rec = intent.write_tracks(pd.concat([walker(track_id=1), passer(track_id=2, t0=2.0)]),
                              tmp_path / "hall.csv")
    (tmp_path / "hall.events.csv").write_text('track_id,t\n"2",5.0\n')
    ds = intent.load_dataset(str(rec))
    assert ds.data.sequences.set_index("track_id")["label"].to_dict() == {1: 0, 2: 1}
    assert ds.data.report["events_rows_in"] == 1 and ds.data.report["events_blank_dropped"] == 0
    (tmp_path / "hall.events.csv").write_text("track_id,t\n2,5000\n")
    with pytest.raises(intent.TrackTableError, match=r"hall.events.csv: .*'t' is in milliseconds"):
        intent.load_dataset(str(rec))
