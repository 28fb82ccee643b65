"""Online prediction, reaction policy, model files, crash-safe store and self-supervised loop."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import intent
from intent.evaluate import predictions_frame, sequence_metrics
from intent.models.bundle import (FeatureMismatchError, ModelBundle, ModelFileError, load_model,
                            read_metadata, save_model)
from intent.models import make_model
from intent.online import (IntentionPredictor, OnlineInputError, ReactionPolicy,
                           SelfSupervisedCollector, SequenceStore, StoreWarning, replay)

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-5


def wrap(a):
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def scene(n_people=16, seed=0, rate=30.0, span_s=40.0, walk_s=14.0):
    """People on one shared 30 Hz clock (jittered frames), a third of them approaching."""
    rng = np.random.default_rng(seed)
    clock = np.arange(0, span_s + walk_s, 1 / rate) + rng.normal(0, 0.003, int(
        np.ceil((span_s + walk_s) * rate)))[: len(np.arange(0, span_s + walk_s, 1 / rate))]
    clock = np.sort(clock)
    rows = []
    for p in range(n_people):
        t0 = rng.uniform(0, span_s)
        m = (clock >= t0) & (clock < t0 + walk_s)
        t = clock[m]
        ang = rng.uniform(-np.pi, np.pi)
        start = 5.0 * np.array([np.cos(ang), np.sin(ang)])
        end = rng.normal(0, 0.3, 2) if p % 3 == 0 else -start + rng.normal(0, 1.5, 2)
        s = np.clip((t - t0) / (0.7 * walk_s), 0, 1)[:, None]
        pos = start + s * (end - start) + 0.05 * np.sin(3 * (t - t0))[:, None]
        vel = np.gradient(pos, axis=0)
        ty = np.arctan2(vel[:, 1], vel[:, 0]) + rng.normal(0, 0.05, len(t))
        hy = ty + 0.5 * np.sin(t - t0) + rng.normal(0, 0.05, len(t))
        rows.append(pd.DataFrame({"track_id": p, "t": t, "x": pos[:, 0], "y": pos[:, 1],
                                  "torso_yaw": wrap(ty), "head_yaw": wrap(hy)}))
    return pd.concat(rows, ignore_index=True)


def fit_lstm(tracks, fs, seed=0):
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg, drop_early_positive=False)
    X = intent.feature_matrix(lab.samples, fs)
    est = make_model("lstm", seed=seed, max_epochs=2).fit(
        X, lab.samples["interacts"].to_numpy(), lab.samples["sequence_id"].to_numpy())
    return est


@pytest.fixture(scope="module")
def tracks():
    return scene()


@pytest.fixture(scope="module")
def lstm_f5(tracks):
    return fit_lstm(tracks, "f5")


@pytest.fixture(scope="module")
def lstm_f6(tracks):
    return fit_lstm(tracks, "f6", seed=1)


def offline_vs_online(tracks, est, fs, **kw):
    """Max |p_online - p_offline| over all offline samples, and the number compared."""
    seg = intent.segment(tracks, **{k: v for k, v in kw.items() if k in ("max_gap_s",)})
    X = intent.feature_matrix(seg, fs)
    p_off = est.predict_proba(X, seg["sequence_id"].to_numpy())[:, 1]
    pred = IntentionPredictor(est, feature_set=fs, record_steps=True, **kw)
    replay(tracks, pred)
    st = pred.steps()
    first = st.groupby("sequence_key").agg(track_id=("track_id", "first"), t0=("t", "first"))
    off = seg.assign(p=p_off)
    ofirst = off.groupby("sequence_id").agg(track_id=("track_id", "first"), t0=("t", "first"))
    key_of = {}
    for sid, r in ofirst.iterrows():
        hit = first[(first.track_id == r.track_id) & (np.abs(first.t0 - r.t0) < 1e-9)]
        assert len(hit) == 1, f"offline sequence {sid} has no online twin"
        key_of[sid] = hit.index[0]
    off["sequence_key"] = off["sequence_id"].map(key_of)
    j = off.merge(st, on=["sequence_key"], suffixes=("", "_on"))
    j = j[np.abs(j["t"] - j["t_on"]) < 1e-9]
    assert len(j) == len(off), "every offline sample has an online step at the same time"
    return float(np.abs(j["p"] - j["probability"]).max()), len(j), pred


def test_predictor_matches_offline_f5_multi_person_frames(tracks, lstm_f5):
    frames = tracks.groupby("t").size()
    assert frames.max() >= 3, "the scene has several people per frame"
    err, n, pred = offline_vs_online(tracks, lstm_f5, "f5")
    assert n > 1000 and err < TOL
    assert pred.stats["sequences_started"] >= tracks["track_id"].nunique()


def test_predictor_matches_offline_f6_velocity(tracks, lstm_f6):
    err, n, _ = offline_vs_online(tracks, lstm_f6, "f6")
    assert err < TOL


def test_predictor_float64_engine(tracks, lstm_f5):
    err, _, _ = offline_vs_online(tracks.iloc[::2], lstm_f5, "f5", dtype=np.float64)
    assert err < TOL


def test_low_rate_input_several_steps_per_frame(tracks, lstm_f5):
    # 2.5 Hz input (annotation rate): each frame makes up to 4 model steps at 10 Hz
    slow = tracks[(np.round(tracks["t"] * 30).astype(int) % 12) == 0]
    err, n, pred = offline_vs_online(slow, lstm_f5, "f5")
    assert err < TOL and pred.stats["model_steps"] > 2 * pred.stats["person_observations"]


def test_gap_reappear_leave_and_id_reuse(lstm_f5):
    t = np.arange(0, 12, 1 / 30)
    x = np.linspace(3.5, 0.8, len(t))
    base = pd.DataFrame({"track_id": 7, "t": t, "x": x, "y": 0.3, "torso_yaw": np.pi,
                         "head_yaw": np.pi - 0.2})
    gap = base[(base.t < 4) | (base.t > 5.5)]                 # lost 1.5 s > max_gap 1 s
    short = base[(base.t < 7) | (base.t > 7.5)]               # lost 0.5 s: bridged
    out = base.copy()
    out.loc[(out.t > 2) & (out.t < 3.5), "x"] = 4.5            # outside the social space 1.5 s
    reuse = pd.concat([base[base.t < 3], base[base.t > 6].assign(x=2.0)])   # id reused later
    for df, n_expected in ((gap, 2), (short, 1), (out, 2), (reuse, 2)):
        seg = intent.segment(df)
        assert seg["sequence_id"].nunique() == n_expected
        err, _, pred = offline_vs_online(df, lstm_f5, "f5")
        assert err < TOL
        assert pred.stats["sequences_started"] == n_expected
    # during a short dropout the track keeps its last probability in the output
    pred = IntentionPredictor(lstm_f5, feature_set="f5")
    row = base.iloc[0]
    pred.update(0.0, [row.to_dict()])
    assert 7 in pred.update(0.5, [])
    assert 7 not in pred.update(1.6, [])                      # > max_gap_s: ended
    assert pred.ended[-1].reason == "gap"


def test_nan_and_duplicate_persons_skipped_and_counted(lstm_f5):
    pred = IntentionPredictor(lstm_f5, feature_set="f5")
    persons = {"track_id": [1, 2, 3, 3], "x": [1.0, np.nan, 2.0, 2.5], "y": [0.0, 0.0, 1.0, 1.0],
               "torso_yaw": [0.0, 0.0, np.nan, 0.1], "head_yaw": [0.0, 0.0, 0.0, 0.0]}
    out = pred.update(0.0, persons)
    assert set(out) == {1}
    assert pred.stats["persons_skipped_invalid"] == 3         # NaN x, NaN yaw, duplicate id
    assert pred.stats["persons_skipped_duplicate_id"] == 1
    # list-of-dicts input, yaw key missing for one person
    out = pred.update(0.1, [{"track_id": 1, "x": 1.0, "y": 0.0, "torso_yaw": 0.0,
                             "head_yaw": 0.0}, {"track_id": 4, "x": 1.0, "y": 1.0}])
    assert set(out) == {1}
    assert pred.stats["persons_skipped_invalid"] == 4


def test_time_backwards_and_duplicate_frames(lstm_f5):
    pred = IntentionPredictor(lstm_f5, feature_set="f5")
    p = {"track_id": [1], "x": [1.0], "y": [0.0], "torso_yaw": [0.0], "head_yaw": [0.0]}
    a = pred.update(1.0, p)
    assert pred.update(1.0, p) == a                            # duplicate: dropped
    assert pred.update(0.5, p) == a                            # backwards: dropped
    assert pred.stats["frames_dropped_duplicate_time"] == 1
    assert pred.stats["frames_dropped_time_backwards"] == 1
    assert pred.stats["model_steps"] == 1
    strict = IntentionPredictor(lstm_f5, feature_set="f5", on_bad_time="raise")
    strict.update(1.0, p)
    with pytest.raises(OnlineInputError, match="not after the previous frame"):
        strict.update(0.9, p)


def test_position_only_tracker(tracks):
    pos = tracks.drop(columns=["torso_yaw", "head_yaw"])
    est = fit_lstm(pos, "f3")
    err, _, _ = offline_vs_online(pos, est, "f3")
    assert err < TOL
    f5 = fit_lstm(tracks.iloc[::3], "f5")
    pred = IntentionPredictor(f5, feature_set="f5")
    with pytest.raises(OnlineInputError, match="needs torso_yaw.*positions only"):
        pred.update(0.0, {"track_id": [1], "x": [1.0], "y": [0.0]})


def test_static_model_online(tracks):
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg)
    X = intent.feature_matrix(lab.samples, "f4")
    est = make_model("lc").fit(X, lab.samples["interacts"].to_numpy())
    err, _, _ = offline_vs_online(tracks, est, "f4")
    assert err < TOL


# ---------------------------------------------------------------------------------------------
# reaction policy
# ---------------------------------------------------------------------------------------------

def test_policy_closest_hysteresis_hold_and_switch():
    pol = ReactionPolicy(0.8, release_threshold=0.6, min_hold_s=1.0, switch_margin_m=0.2,
                         release_dwell_s=0.0)
    ev = pol.update(0.0, {"a": 0.9, "b": 0.95, "c": 0.5}, {"a": 2.0, "b": 3.0, "c": 0.5})
    assert [(e.kind, e.track_id) for e in ev] == [("engage", "a")]   # closest above threshold
    assert pol.update(0.5, {"a": 0.65, "b": 0.95}, {"a": 2.0, "b": 3.0}) == []   # hysteresis
    assert pol.update(0.7, {"a": 0.3, "b": 0.95}, {"a": 2.0, "b": 3.0}) == []    # hold time
    ev = pol.update(1.1, {"a": 0.3, "b": 0.95}, {"a": 2.0, "b": 3.0})
    assert [(e.kind, e.track_id, e.reason) for e in ev] == [
        ("release", "a", "probability_dropped"), ("engage", "b", "closest_above_threshold")]
    # a closer candidate takes over only after the hold time and beyond the margin
    assert pol.update(1.5, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 1.0}) == []
    ev = pol.update(2.2, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 2.9})
    assert ev == []                                                 # within the margin
    ev = pol.update(2.3, {"b": 0.95, "d": 0.9}, {"b": 3.0, "d": 1.0})
    assert [(e.kind, e.track_id) for e in ev] == [("release", "b"), ("engage", "d")]
    ev = pol.update(2.4, {"b": 0.95}, {"b": 3.0})                   # d's sequence ended
    assert [(e.kind, e.track_id, e.reason) for e in ev][0] == ("release", "d", "sequence_ended")
    assert pol.engaged == "b"
    with pytest.raises(ValueError):
        ReactionPolicy(1.5)
    with pytest.raises(ValueError):
        ReactionPolicy(0.5, release_threshold=0.7)


def test_policy_release_needs_the_drop_to_last():
    """A calibrated probability jumping 0.71 -> 0.56 -> 0.71 (isotonic plateaus, the coffee
    replay's person 116) must not release and re-engage the same person."""
    pol = ReactionPolicy(0.7, min_hold_s=1.0, release_dwell_s=1.0)      # release below 0.6
    assert [e.kind for e in pol.update(0.0, {"p": 0.71}, {"p": 0.8})] == ["engage"]
    assert pol.update(1.03, {"p": 0.56}, {"p": 0.5}) == []       # dip: below only now
    assert pol.update(1.33, {"p": 0.56}, {"p": 0.5}) == []
    assert pol.update(1.63, {"p": 0.71}, {"p": 0.5}) == []       # back: still engaged
    assert pol.engaged == "p"
    assert pol.update(2.0, {"p": 0.52}, {"p": 0.9}) == []        # a lasting drop starts
    assert pol.update(2.9, {"p": 0.52}, {"p": 0.9}) == []        # 0.9 s below
    ev = pol.update(3.0, {"p": 0.52}, {"p": 0.9})                # 1.0 s below: released
    assert [(e.kind, e.reason) for e in ev] == [("release", "probability_dropped")]
    # without the dwell the same dip releases and re-engages: the toggling it prevents
    old = ReactionPolicy(0.7, min_hold_s=1.0, release_dwell_s=0.0)
    kinds = [e.kind for t, p in ((0.0, 0.71), (1.03, 0.56), (1.63, 0.71))
             for e in old.update(t, {"p": p}, {"p": 0.8})]
    assert kinds == ["engage", "release", "engage"]
    with pytest.raises(ValueError, match="release_dwell_s"):
        ReactionPolicy(0.7, release_dwell_s=-1)


def test_irreversible_policy_matches_sequence_metrics(tracks, lstm_f5):
    seg = intent.segment(tracks)
    data = intent.label_by_distance(seg, drop_early_positive=False)
    p = lstm_f5.predict_proba(intent.feature_matrix(data.samples, "f5"),
                              data.samples["sequence_id"].to_numpy())[:, 1]
    pred_df = predictions_frame(data, p)
    # feed exactly the labelled samples (one track per sequence) through predictor + policy
    as_tracks = data.samples.assign(track_id=data.samples["sequence_id"])[
        ["track_id", "t", "x", "y", "torso_yaw", "head_yaw"]]
    for h in (float(np.quantile(p, 0.6)), float(np.quantile(p, 0.9))):
        sm = sequence_metrics(pred_df, data.sequences, thresholds=[h]).curve.iloc[0]
        pol = ReactionPolicy(h, irreversible=True)
        _, events = replay(as_tracks, IntentionPredictor(lstm_f5, feature_set="f5"), pol)
        eng = events[events.kind == "engage"]
        assert eng["track_id"].is_unique
        labels = data.sequences.set_index("sequence_id")["label"]
        tp = int(labels.reindex(eng.track_id).sum())
        assert (tp, len(eng) - tp) == (int(sm.tp), int(sm.fp))
        ti = data.sequences.set_index("sequence_id")["t_interaction"]
        adv = (ti.reindex(eng.track_id).to_numpy() - eng.t.to_numpy())
        if tp:
            assert np.nanmean(adv) == pytest.approx(sm.advance_time_s, abs=1e-6)
        assert (events.kind == "release").sum() == len(eng)      # only at sequence ends


# ---------------------------------------------------------------------------------------------
# model files
# ---------------------------------------------------------------------------------------------

def test_model_file_roundtrip_and_errors(tmp_path, tracks, lstm_f5):
    seg = intent.segment(tracks)
    data = intent.label_by_distance(seg)
    path = save_model(lstm_f5, tmp_path / "m.pt", feature_set="f5", rate_hz=10.0,
                      training_data=data, metrics={"auroc": 0.7}, model_name="lstm")
    meta = read_metadata(path)
    assert meta["feature_set"] == "f5" and meta["rate_hz"] == 10.0
    assert meta["training_data"]["n_sequences"] == len(data.sequences)
    assert len(meta["scaler"]["mean"]) == 6 and meta["versions"]["intent"]
    b = load_model(path, feature_set="f5")
    X = intent.feature_matrix(data.samples, "f5")
    g = data.samples["sequence_id"].to_numpy()
    assert np.allclose(b.predict_proba(data.samples), lstm_f5.predict_proba(X, g)[:, 1])
    with pytest.raises(FeatureMismatchError, match="trained on feature set 'f5'"):
        load_model(path, feature_set="f3")
    with pytest.raises(FeatureMismatchError, match="needs torso_yaw, head_yaw"):
        b.check_data(seg.drop(columns=["torso_yaw", "head_yaw"]), source="this recording")
    with pytest.raises(FeatureMismatchError):
        IntentionPredictor(b, feature_set="f4")
    raw = path.read_bytes()
    bad = bytearray(raw)
    bad[-100] ^= 0xFF
    (tmp_path / "corrupt.pt").write_bytes(bytes(bad))
    with pytest.raises(ModelFileError, match="corrupt"):
        load_model(tmp_path / "corrupt.pt")
    (tmp_path / "short.pt").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ModelFileError, match="truncated"):
        load_model(tmp_path / "short.pt")
    (tmp_path / "other.pt").write_bytes(b"PK\x03\x04 not a model")
    with pytest.raises(ModelFileError, match="not an intent model file"):
        load_model(tmp_path / "other.pt")
    with pytest.raises(ModelFileError, match="does not exist"):
        load_model(tmp_path / "missing.pt")
    # the predictor takes a path, and uses the file's rate and feature set
    pred = IntentionPredictor(path)
    assert pred.feature_set.name == "f5" and pred.rate_hz == 10.0


# ---------------------------------------------------------------------------------------------
# store and collector
# ---------------------------------------------------------------------------------------------

def test_store_ignores_half_written_and_corrupt(tmp_path, tracks):
    data = intent.label_by_distance(intent.segment(tracks))
    store = SequenceStore(tmp_path)
    one = data.subset(data.sequences.sequence_id[:3])
    store.append(one.samples, one.sequences)
    store.append(one.samples, one.sequences)
    (store.dir / ".r-deadbeef.abc.tmp").write_bytes(b"INTENT-SEQ\n{\"id\": half")
    rec = sorted(store.dir.glob("r*.seq"))[1]
    blob = bytearray(rec.read_bytes())
    blob[-10] ^= 0xFF
    (store.dir / "r000000009-0123456789abcdef0123456789abcdef.seq").write_bytes(bytes(blob))
    with pytest.warns(StoreWarning) as w:
        loaded = SequenceStore(tmp_path).load()
    msgs = " ".join(str(x.message) for x in w)
    assert "half-written" in msgs and "corrupt" in msgs
    assert len(loaded.sequences) == 6 and loaded.sequences.sequence_id.is_unique
    assert len(loaded.samples) == 2 * len(one.samples)


def test_collector_labels_stores_and_retrains(tmp_path, tracks):
    col = SelfSupervisedCollector(tmp_path / "robot", "distance", model="lstm",
                                  feature_set="f5", model_params={"max_epochs": 2},
                                  min_sequences=4)
    half = tracks[tracks.t < tracks.t.median()]
    rest = tracks[tracks.t >= tracks.t.median()]
    outs = []
    from intent.online import frames_of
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


ZYGOTE = textwrap.dedent("""
    # Imports once, then forks one writer process per run (a fresh interpreter per run costs
    # ~2 s of imports on this machine). Each writer appends records forever, printing the id
    # of every record whose append() returned; the test SIGKILLs it at a random moment.
    import os, sys, numpy as np, pandas as pd
    from intent.online import SequenceStore
    root = sys.argv[1]
    for line in sys.stdin:
        run = int(line)
        pid = os.fork()
        if pid == 0:
            store = SequenceStore(root)
            for j in range(100000):
                n = 50 + (j % 7) * 30
                s = pd.DataFrame({"sequence_id": 0, "track_id": f"{run}-{j}",
                                  "t": np.arange(n) / 10, "x": np.linspace(3, 1, n), "y": 0.0,
                                  "interacts": j % 2})
                q = pd.DataFrame({"sequence_id": [0], "track_id": [f"{run}-{j}"],
                                  "t_start": [0.0], "t_end": [(n - 1) / 10],
                                  "t_interaction": [np.nan], "label": [j % 2],
                                  "n_samples": [n]})
                store.append(s, q, {"run": run, "j": j})
                print(f"done {run}-{j}", flush=True)
        print(f"pid {pid}", flush=True)
        os.waitpid(pid, 0)
        print(f"reaped {run}", flush=True)
""")


def test_store_survives_sigkill_20_runs(tmp_path):
    """SIGKILL the writer at random moments in 20 runs; after each, check what survived."""
    script = tmp_path / "zygote.py"
    script.write_text(ZYGOTE)
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1")
    zyg = subprocess.Popen([sys.executable, str(script), str(tmp_path / "store")],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, text=True)
    rng = random.Random(0)
    done: list[str] = []
    half = 0
    try:
        for run in range(20):
            zyg.stdin.write(f"{run}\n")
            zyg.stdin.flush()
            lines = []
            pid = None
            while pid is None or not lines:                   # forked, and one write done
                line = zyg.stdout.readline()
                assert line, "the writer process died"
                if line.startswith("pid "):
                    pid = int(line.split()[1])
                else:
                    lines.append(line)
            time.sleep(rng.uniform(0.0, 0.3))
            os.kill(pid, signal.SIGKILL)
            while not (line := zyg.stdout.readline()).startswith("reaped"):
                assert line, "the writer process died"
                lines.append(line)
            done += [x.split()[1] for x in lines if x.startswith("done ")]
            with warnings.catch_warnings(record=True) as w:
                warnings.simplefilter("always")
                t_load = time.perf_counter()
                data = SequenceStore(tmp_path / "store").load()
                t_load = time.perf_counter() - t_load
            half += sum("half-written" in str(x.message) for x in w)
            ids = data.sequences["track_id"].astype(str)
            assert ids.is_unique, "nothing duplicated"
            assert set(done) <= set(ids), "every completed write is there"
            # beyond those, at most the one write in flight per kill made it to disk
            assert len(set(ids) - set(done)) <= run + 1
            assert len(data.samples) == int(data.sequences["n_samples"].sum())
    finally:
        zyg.stdin.close()
        zyg.kill()
        zyg.wait()
    assert len(done) >= 20
    print(f"\nSIGKILL fault test: 20 kills, {len(done)} completed appends all present, "
          f"{len(data.sequences)} records in the store, {len(data.sequences) - len(done)} "
          f"extra (write completed but unreported at the kill), no duplicates; "
          f"{len(list((tmp_path / 'store' / 'sequences').glob('*.tmp')))} half-written temporary "
          f"files left by kills, each reported with a warning and never read "
          f"({half} warnings over the 20 loads); last load {t_load:.2f} s")
