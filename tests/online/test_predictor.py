"""The online predictor against the offline pipeline: multi-person frames, velocity, low
rates, gaps and id reuse, bad input, position-only trackers, static models, model files."""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

import intent
from intent.models.bundle import FeatureMismatchError, ModelFileError, save_model
from intent.models.model_file import ModelVersionWarning, check_header, load_model, read_metadata
from intent.models import make_model
from intent.online import IntentionPredictor, OnlineInputError, replay
from online.scenes import TOL, fit_lstm, scene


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


@pytest.mark.slow
def test_predictor_matches_offline_lookahead_cues(tracks):
    """The look-ahead cues stream: the online predictor's f3a (position + cues) gives the
    offline probabilities, for the LSTM and for a static model on the same cues."""
    err, n, _ = offline_vs_online(tracks, fit_lstm(tracks, "f3a", seed=2), "f3a")
    assert n > 1000 and err < TOL
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg, drop_early_positive=False)
    lc = make_model("lc").fit(intent.feature_matrix(lab.samples, "fa"),
                              lab.samples["interacts"].to_numpy())
    err, _, _ = offline_vs_online(tracks, lc, "fa")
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


@pytest.mark.slow
def test_static_model_online(tracks):
    seg = intent.segment(tracks)
    lab = intent.label_by_distance(seg)
    X = intent.feature_matrix(lab.samples, "f4")
    est = make_model("lc").fit(X, lab.samples["interacts"].to_numpy())
    err, _, _ = offline_vs_online(tracks, est, "f4")
    assert err < TOL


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
    # the estimators' groups= argument: the same rows under other ids give the same numbers;
    # one id for all rows runs them as one sequence (another state, other numbers)
    np.testing.assert_array_equal(b.predict_proba(data.samples, groups=g + 100),
                                  b.predict_proba(data.samples))
    assert not np.allclose(b.predict_proba(data.samples, groups=np.zeros(len(g), int)),
                           b.predict_proba(data.samples))
    with pytest.raises(ValueError, match="one sequence id per row"):
        b.predict_proba(data.samples, groups=g[:-1])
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


def test_yaw_in_degrees_is_refused_not_guessed(lstm_f5):
    """A head yaw of 170 (degrees) is refused with the conversion, not read as 170 rad; a yaw
    within +/-2 pi passes (radians are what the predictor takes)."""
    pred = IntentionPredictor(lstm_f5, feature_set="f5")
    ok = {"track_id": [1], "x": [2.0], "y": [0.0], "torso_yaw": [3.1], "head_yaw": [-3.1]}
    assert set(pred.update(0.0, ok)) == {1}
    bad = {"track_id": [1, 9], "x": [2.0, 1.5], "y": [0.0, 0.0], "torso_yaw": [3.1, 3.0],
           "head_yaw": [3.1, 170.0]}
    with pytest.raises(OnlineInputError,
                       match=r"head_yaw of track 9 is 170, beyond 2\*pi.*numpy.deg2rad"):
        pred.update(0.1, bad)


def _rewrite_header(src, dst, change):
    """``dst``: the model file ``src`` with its JSON header passed through ``change(meta)``
    (the payload and its checksum kept)."""
    from intent.models.bundle import _file_bytes
    raw = src.read_bytes()
    meta = read_metadata(src)
    payload = raw[len(raw) - meta["payload_bytes"]:]
    change(meta)
    dst.write_bytes(_file_bytes(meta, payload))
    return dst


@pytest.mark.parametrize("change, match", [
    (lambda m: m.pop("feature_set"), r"no `feature_set`.*python -m intent train"),
    (lambda m: m.update(feature_set="f9"), r"`feature_set` is 'f9', not one of f1, f2"),
    (lambda m: m.pop("rate_hz"), r"no `rate_hz`.*positive number of Hz"),
    (lambda m: m.update(rate_hz="ten"), r"`rate_hz` 'ten'"),
    (lambda m: m.update(calibration={"method": "isotonic", "x": [0.1, 0.5, 0.9], "y": [0.0, 1.0]}),
     r"calibration.x and .y have 3 and 2 values"),
    (lambda m: m.update(calibration={"method": "isotonic", "x": [0.9, 0.1], "y": [0.0, 1.0]}),
     r"calibration.x decreases"),
    (lambda m: m.update(calibration={"method": "isotonic", "x": [0.1, 0.9], "y": [0.0, 7.0]}),
     r"calibration.y spans 0 to 7"),
    (lambda m: m.update(calibration={"method": "platt", "a": None, "b": 1}),
     r"calibration.a, .b are None, 1"),
    (lambda m: m.update(calibration={"method": "spline"}), r"calibration.method is 'spline'"),
    (lambda m: m.update(operating_point={"threshold": 86}), r"operating_point.threshold` is 86"),
    (lambda m: m.update(feature_columns=["d", "v"]),
     r"trained on feature set f5 = \(d, v\).*no longer mean the same"),
])
def test_model_file_header_refused_with_field_and_fix(tmp_path, lstm_f5, change, match):
    """A header lacking the feature set or rate, or with a ragged calibration table, is refused
    with the file, the field and the fix (not a KeyError or numpy's "fp and xp are not of the
    same length")."""
    path = save_model(lstm_f5, tmp_path / "m.pt", feature_set="f5", rate_hz=10.0)
    bad = _rewrite_header(path, tmp_path / "bad.pt", change)
    with pytest.raises(ModelFileError, match=match) as err:
        load_model(bad)
    assert str(bad) in str(err.value)


def test_model_file_of_another_version_warns_or_is_refused(tmp_path, lstm_f5):
    """A file of an older version does not load without a word. Compatible: it loads with a
    warning naming both versions; the same file with changed feature columns: refused."""
    path = save_model(lstm_f5, tmp_path / "m.pt", feature_set="f5", rate_hz=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_model(path)                    # this version's own file: no warning
    now = read_metadata(path)["versions"]["intent"]
    old = _rewrite_header(path, tmp_path / "old.pt",
                          lambda m: m["versions"].update(intent="0.0.1"))
    with pytest.warns(ModelVersionWarning, match=rf"written by intent 0\.0\.1; this is intent {now}"):
        b = load_model(old)
    assert b.feature_set == "f5"
    gone = _rewrite_header(old, tmp_path / "gone.pt",
                           lambda m: m.update(feature_columns=m["feature_columns"][:-1]))
    with pytest.raises(ModelFileError, match=rf"written by intent 0\.0\.1; in intent {now} f5 is"):
        load_model(gone)
    # check_header works on a header alone (read_metadata does not check)
    meta = read_metadata(path)
    check_header(meta, path)
    del meta["rate_hz"]
    with pytest.raises(ModelFileError, match="no `rate_hz`"):
        check_header(meta, path)
