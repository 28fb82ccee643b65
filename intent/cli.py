"""Command line: ``python -m intent train ...`` and ``python -m intent replay ...``
(``intent/__main__.py`` calls :func:`main`).

train  DATA --model lstm --features f5 --out model.pt
    DATA is a simulator scenario (coffee, waiter, info) or a recording (.csv / .parquet track
    table, Azure Kinect .json with a .sensor.json sidecar or --sensor-height; optional
    .events.csv sidecar for event labels). Trains on all of it (or on all but --holdout of the
    sequences, reporting the held-out AUROC) and writes a model file with its metadata.

replay RECORDING --model model.pt [--threshold 0.86] [--out events.csv]
    Plays the recording frame by frame through the online predictor and the reaction policy,
    writes the reaction events (and, with --probabilities, the per-frame probabilities) and
    prints a summary: people seen, engagements and, when the recording holds interactions,
    the advance time of each engagement.

Errors in the arguments or the inputs print one line ``intent: error: ...`` and exit with
status 2 (usage) or 1 (bad input); no tracebacks.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from .config import SCENARIOS, is_scenario
from .dataset import load_dataset
from .evaluate import mean_bin_auroc, pooled_auroc, predictions_frame
from .features import FEATURE_SETS, feature_matrix
from .models import MODEL_NAMES, fit_on, make_model
from .models.bundle import (FeatureMismatchError, ModelBundle, ModelFileError, load_model,
                            save_model)
from .evaluate.operating import (OperatingRule, calibrate_and_choose, choose_operating_point,
                                 parse_rule, validation_split)
from .online import (IntentionPredictor, OnlineInputError, ReactionPolicy, engagement_summary,
                     replay)
from .progress import bar, progress_enabled
from .schema import SensorPose, TrackTableError

MODELS = tuple(m for m in MODEL_NAMES if m != "random")   # the control is no product
MAX_LISTED = 15   # engagements printed by replay (all are written to --out)


class CLIError(Exception):
    """An input problem reported as ``intent: error: <message>`` with exit status 1."""


def _number(ok, requirement: str):
    """An argparse type: a finite float for which ``ok(value)`` holds, else a usage error."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not (math.isfinite(v) and ok(v)):
            raise argparse.ArgumentTypeError(f"{text} {requirement}")
        return v
    return parse


_probability = _number(lambda v: 0.0 <= v <= 1.0, "is not a probability in [0, 1]")
_positive = _number(lambda v: v > 0, "must be a positive number")
_nonneg = _number(lambda v: v >= 0, "must be >= 0")


def _fraction(text: str) -> float:
    v = _nonneg(text)
    if v >= 0.9:
        raise argparse.ArgumentTypeError(f"{text} must be a fraction in [0, 0.9)")
    return v


def _pos_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text} must be a positive integer")
    return v


def _add_data_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("data")
    g.add_argument("--seed", type=int, default=0,
                   help="simulator seed when DATA is a scenario (default 0)")
    g.add_argument("--n-sequences", type=_pos_int, default=None, metavar="N",
                   help="simulate N sequences instead of the scenario's paper size")
    g.add_argument("--sensor-height", type=_positive, default=None, metavar="M",
                   help="Kinect .json only: sensor height above the floor, metres (instead of "
                        "a .sensor.json sidecar)")
    g.add_argument("--sensor-pitch", type=float, default=0.0, metavar="RAD",
                   help="Kinect .json only: sensor pitch, radians, positive looking down "
                        "(default 0)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m intent",
        description="Predict the intention to interact with a service robot "
                    "(Abbate et al. 2023): train a model, replay a recording online.",
        epilog="Units: metres, seconds, radians. Run `python -m intent COMMAND --help` for "
               "the options of each command.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _add_train_parser(sub)
    _add_replay_parser(sub)
    return parser


def _add_train_parser(sub) -> None:
    """The ``train`` command and its options."""
    tr = sub.add_parser(
        "train", help="train a classifier on a scenario or a recording; write a model file",
        description="Train a classifier on DATA and write a model file with its metadata "
                    "(feature set, sample rate, scaler, training data summary, versions).")
    tr.add_argument("data", metavar="DATA",
                    help=f"simulator scenario ({', '.join(SCENARIOS)}) or recording path "
                         "(.csv, .parquet, Kinect .json)")
    tr.add_argument("--model", choices=MODELS, default="lstm",
                    help="classifier (default lstm: 2 LSTM layers, hidden size 10)")
    tr.add_argument("--features", choices=tuple(FEATURE_SETS), default="f5",
                    help="feature set (default f5: position, torso and head yaw)")
    tr.add_argument("--out", required=True, type=Path, metavar="PATH",
                    help="model file to write (e.g. model.pt)")
    tr.add_argument("--rate-hz", type=_positive, default=10.0, metavar="HZ",
                    help="sample rate of the resampled sequences, Hz (default 10)")
    tr.add_argument("--holdout", type=_fraction, default=0.0, metavar="F",
                    help="hold out this fraction of the sequences (chosen with --seed), train "
                         "on the rest and report/store the held-out AUROC (default 0: train "
                         "on everything)")
    tr.add_argument("--max-epochs", type=_pos_int, default=None, metavar="N",
                    help="LSTM only: maximum training epochs (default: the model's)")
    op = tr.add_argument_group("operating point and calibration (chosen on held-out "
                               "training sequences, stored in the model file)")
    op.add_argument("--validation", type=_fraction, default=0.2, metavar="F",
                    help="fraction of the training sequences (by person when the data have a "
                         "person column) held out to calibrate and choose the threshold; the "
                         "model is fitted on the rest (default 0.2; 0: fit on everything, no "
                         "calibration, threshold only with --operating-point fixed=T)")
    op.add_argument("--operating-point", default="recall=0.95", metavar="RULE",
                    help="how the engagement threshold is chosen on the validation sequences: "
                         "recall=R (highest threshold with sequence recall >= R; default "
                         "recall=0.95), precision=P (lowest threshold with sequence precision "
                         ">= P) or fixed=T (e.g. fixed=0.86, the paper's)")
    op.add_argument("--calibration", choices=("isotonic", "platt", "none"), default="isotonic",
                    help="calibrate the probabilities on the validation sequences (default "
                         "isotonic; platt: logistic on the logit; none: raw probabilities)")
    _add_data_options(tr)


def _add_replay_parser(sub) -> None:
    """The ``replay`` command and its options."""
    rp = sub.add_parser(
        "replay", help="replay a recording through the online predictor and reaction policy",
        description="Replay RECORDING frame by frame through the online predictor and the "
                    "reaction policy; write the events, print a summary.")
    rp.add_argument("recording", metavar="RECORDING",
                    help=f"recording path (.csv, .parquet, Kinect .json) or a simulator "
                         f"scenario ({', '.join(SCENARIOS)}) to simulate and replay")
    rp.add_argument("--model", required=True, type=Path, metavar="PATH",
                    help="model file written by `python -m intent train`")
    rp.add_argument("--threshold", type=_probability, default=None, metavar="P",
                    help="probability at or above which the robot engages (default: the "
                         "operating point stored in the model file at training time; 0.86, "
                         "the paper's, for a model file without one)")
    rp.add_argument("--release-threshold", type=_probability, default=None, metavar="P",
                    help="hysteresis: stay engaged while p >= this (default threshold - 0.1)")
    rp.add_argument("--min-hold-s", type=_nonneg, default=1.0, metavar="S",
                    help="minimum time engaged before releasing or switching, s (default 1)")
    rp.add_argument("--irreversible", action="store_true",
                    help="irreversible decisions per sequence (as the paper's sequence-level "
                         "evaluation) instead of attend/release")
    rp.add_argument("--out", type=Path, default=None, metavar="CSV",
                    help="write the reaction events here (t, kind, track_id, probability, "
                         "distance_m, reason, advance_s)")
    rp.add_argument("--probabilities", type=Path, default=None, metavar="CSV",
                    help="write the per-frame probabilities here (t, track_id, sequence_key, "
                         "probability, distance_m); default: next to --out as "
                         "<out>.probabilities.csv")
    rp.add_argument("--on-bad-time", choices=("drop", "raise"), default="drop",
                    help="frames whose time does not increase: drop and count (default) or "
                         "stop with an error")
    _add_data_options(rp)


def _sensor_pose(args):
    if args.sensor_height is None:
        return None
    return SensorPose(height_m=args.sensor_height, pitch_rad=args.sensor_pitch)


def _load(data: str, args, rate_hz: float = 10.0):
    if not is_scenario(data) and not Path(data).exists():
        raise CLIError(f"{data!r} is neither a simulator scenario ({', '.join(SCENARIOS)}) nor "
                       "an existing recording file")
    return load_dataset(data, seed=args.seed, n_sequences=args.n_sequences, rate_hz=rate_hz,
                        sensor_pose=_sensor_pose(args))


def _train_data(args):
    """The loaded data set and its ``(train, test)`` split by --holdout (test None)."""
    t0 = time.perf_counter()
    ds = _load(args.data, args, args.rate_hz)
    data = ds.data
    try:
        feature_matrix(data.samples.head(1), args.features)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    seqs = data.sequences
    print(f"data: {data.source or ds.name}: {len(seqs)} sequences "
          f"({int(seqs['label'].sum())} positive), {len(data.samples)} samples at "
          f"{data.rate_hz:g} Hz ({time.perf_counter() - t0:.1f} s)")
    train, test = data, None
    if args.holdout > 0:
        rng = np.random.default_rng(args.seed)
        ids = seqs["sequence_id"].to_numpy()
        perm = rng.permutation(ids)
        n_test = max(1, int(round(args.holdout * len(ids))))
        test, train = data.subset(perm[:n_test]), data.subset(perm[n_test:])
    if train.sequences["label"].nunique() < 2:
        raise CLIError("the training data hold only one class: nothing to learn "
                       f"({len(train.sequences)} sequences)")
    return data, train, test


def _validation_data(args, train, rule):
    """``(fit_data, val)``: the training sequences the model is fitted on and those held out
    by --validation to calibrate and choose the threshold (val None: --validation 0)."""
    if args.validation <= 0:
        if rule.kind != "fixed":
            print("validation: none (--validation 0): no calibration and no threshold chosen; "
                  "replay will use the paper's 0.86 unless given --threshold")
        return train, None
    fit_ids, val_ids, unit = validation_split(train, args.validation, seed=args.seed)
    val = train.subset(val_ids)
    if val.sequences["label"].nunique() < 2:
        raise CLIError(f"the validation split ({len(val_ids)} sequences) holds only one "
                       "class: too few sequences to choose a threshold; give more data or "
                       "--validation 0 --operating-point fixed=0.86")
    print(f"validation: {len(val.sequences)} of {len(train.sequences)} training sequences "
          f"held out by {unit} ({int(val.sequences['label'].sum())} positive) to "
          f"calibrate and choose the threshold")
    return train.subset(fit_ids), val


def _choose_operating_point(args, bundle, val, rule) -> None:
    """Calibrate and choose the threshold on ``val`` (stored in ``bundle.metadata``); with
    --validation 0 and a fixed rule, store that threshold unvalidated."""
    if val is not None:
        try:
            calibrate_and_choose(bundle, val, rule, args.calibration)
        except ValueError as exc:
            raise CLIError(f"--calibration {args.calibration}: {exc}") from None
        cal = bundle.calibration
        if cal is not None:
            print(f"calibration: {cal.method} on {cal.n_samples} scored samples of "
                  f"{cal.n_sequences} sequences; Brier score {cal.brier_before:.4f} raw -> "
                  f"{cal.brier_after:.4f} calibrated (on those same samples)")
    elif rule.kind == "fixed":
        bundle.metadata["operating_point"] = {"threshold": rule.value, "rule": str(rule),
                                              "rule_kind": "fixed", "rule_value": rule.value,
                                              "n_sequences": 0}


def _holdout_metrics(args, bundle, test) -> dict:
    """AUROCs on the --holdout sequences, and the precision, recall, FPR and advance time
    (s) at the stored threshold."""
    pred = predictions_frame(test, bundle.predict_proba(test.samples))
    metrics = dict(holdout_fraction=args.holdout, holdout_sequences=len(test.sequences),
                   holdout_pooled_auroc=pooled_auroc(pred),
                   holdout_mean_bin_auroc=mean_bin_auroc(pred))
    op = bundle.metadata.get("operating_point")
    if op is not None:
        at = choose_operating_point(pred, test.sequences, OperatingRule("fixed", op["threshold"]))
        metrics.update({f"holdout_{k}": at[k] for k in
                        ("precision", "recall", "fpr", "advance_time_s")})
    return metrics


def _print_train_summary(args, op, metrics, test) -> None:
    """The operating point and the held-out scores, one line each."""
    if op is not None:
        if op.get("n_sequences"):
            print(f"operating point: threshold {op['threshold']:.3f} ({op['rule']}"
                  f"{'' if op.get('target_met', True) else '; target NOT reached, highest precision taken'}"
                  f"); on the {op['n_sequences']} validation sequences: precision "
                  f"{_f(op['precision'])}, recall {_f(op['recall'])}, FPR {_f(op['fpr'])}, "
                  f"advance {_f(op['advance_time_s'], 2)} s")
        else:
            print(f"operating point: threshold {op['threshold']:.3f} ({op['rule']}; not "
                  "validated)")
    if test is not None:
        print(f"held-out ({len(test.sequences)} sequences): pooled AUROC "
              f"{metrics['holdout_pooled_auroc']:.3f}, mean per-bin AUROC "
              f"{metrics['holdout_mean_bin_auroc']:.3f}"
              + (f"; at the threshold: precision {_f(metrics['holdout_precision'])}, recall "
                 f"{_f(metrics['holdout_recall'])}" if "holdout_recall" in metrics else ""))


def cmd_train(args) -> int:
    """``train``: fit (:func:`intent.models.fit_on`), calibrate, choose the threshold, score
    the hold-out, write the model file."""
    if args.out.exists() and args.out.is_dir():
        raise CLIError(f"--out {args.out} is a directory; give a file name like model.pt")
    data, train, test = _train_data(args)
    params = {}
    if args.max_epochs is not None:
        if args.model != "lstm":
            raise CLIError("--max-epochs applies to --model lstm only")
        params["max_epochs"] = args.max_epochs
    try:
        rule = parse_rule(args.operating_point)
    except ValueError as exc:
        raise CLIError(f"--operating-point: {exc}") from None
    fit_data, val = _validation_data(args, train, rule)
    est = make_model(args.model, seed=args.seed, **params)
    t1 = time.perf_counter()
    with _epoch_bar(est):
        fit_on(est, fit_data, args.features)   # history samples: out of the loss
    fit_s = time.perf_counter() - t1
    metrics = {"fit_seconds": fit_s}
    bundle = ModelBundle(est, args.features, data.rate_hz, metadata={})
    _choose_operating_point(args, bundle, val, rule)
    if test is not None:
        metrics.update(_holdout_metrics(args, bundle, test))
    metrics.update(fit_sequences=len(fit_data.sequences),
                   validation_sequences=0 if val is None else len(val.sequences))
    save_model(bundle, args.out, training_data=train, metrics=metrics, model_name=args.model,
               extra={"data": str(args.data), "seed": args.seed})
    print(f"trained {args.model} on {args.features} ({len(fit_data.sequences)} sequences, "
          f"{len(fit_data.samples)} samples) in {fit_s:.1f} s")
    _print_train_summary(args, bundle.metadata.get("operating_point"), metrics, test)
    print(f"wrote {args.out}")
    return 0


def _f(v, nd: int = 3) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.{nd}f}"


class _epoch_bar:
    """Context: a tqdm bar over the LSTM's epochs (terminal only), via its epoch_callback."""

    def __init__(self, est):
        self.est = est
        self.bar = None

    def __enter__(self):
        if hasattr(self.est, "max_epochs") and progress_enabled():
            self.bar = bar(total=None, desc="train", unit="epoch")

            def cb(epoch, limit, tr_loss, va_loss):
                self.bar.total = limit
                self.bar.set_postfix(loss=f"{tr_loss:.4f}", val=f"{va_loss:.4f}")
                self.bar.update(1)
            self.est.epoch_callback = cb
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
            del self.est.epoch_callback      # not pickled into the model file
        return False


def _advance_times(events, sequences, tracks_ids_dtype=None):
    """Advance time (s) of each engage event whose sequence ends in an interaction."""
    adv = np.full(len(events), np.nan)
    if sequences is None or not len(events) or "t_interaction" not in sequences:
        return adv
    pos = sequences[np.isfinite(sequences["t_interaction"])]
    by_track: dict = {}
    for r in pos.itertuples(index=False):
        by_track.setdefault(str(r.track_id), []).append((r.t_start, r.t_interaction))
    for i, e in enumerate(events.itertuples(index=False)):
        if e.kind != "engage":
            continue
        for ts, ti in by_track.get(str(e.track_id), []):
            if ts - 1e-9 <= e.t <= ti + 1e-9:
                adv[i] = ti - e.t
                break
    return adv


def cmd_replay(args) -> int:
    """``replay``: the recording frame by frame through the predictor and the policy."""
    bundle = load_model(args.model)
    ds = _load(args.recording, args, bundle.rate_hz)
    tracks = ds.tracks
    bundle.check_data(tracks, source=f"recording {args.recording}")
    threshold, source = bundle.threshold(args.threshold)
    if args.threshold is not None:
        source = "--threshold"
    if args.release_threshold is not None and args.release_threshold > threshold:
        raise CLIError(f"--release-threshold {args.release_threshold} is above the threshold "
                       f"{threshold} ({source})")
    pred = IntentionPredictor(bundle, on_bad_time=args.on_bad_time, threshold=threshold)
    pred.threshold_source = source
    policy = ReactionPolicy(release_threshold=args.release_threshold, model=pred,
                            min_hold_s=args.min_hold_s, irreversible=args.irreversible)
    t0 = time.perf_counter()
    frames, events = replay(tracks, pred, policy, progress=True)
    wall = time.perf_counter() - t0
    events = events.copy()
    events["advance_s"] = _advance_times(events, ds.data.sequences)
    _print_replay_header(args, bundle, tracks, pred, policy, source, wall)
    _print_engagements(ds.data.sequences, frames, events, policy)
    _write_replay(args, frames, events)
    return 0


def _print_replay_header(args, bundle, tracks, pred, policy, source: str, wall: float) -> None:
    """What was replayed, with which model and threshold, whom it saw and what it skipped."""
    n_frames = pred.stats["frames"]
    duration = float(tracks["t"].max() - tracks["t"].min()) if len(tracks) else 0.0
    print(f"replayed {args.recording}: {n_frames} frames over {duration:.1f} s of recording in "
          f"{wall:.2f} s ({pred.stats['person_observations'] / max(wall, 1e-9):,.0f} "
          "person-updates/s)")
    cal = bundle.calibration
    print(f"model: {bundle.metadata.get('model_name')} on {bundle.feature_set} at "
          f"{bundle.rate_hz:g} Hz; probabilities "
          f"{'calibrated (' + cal.method + ')' if cal is not None else 'raw (no calibration stored)'}")
    print(f"threshold: {policy.threshold:.3f} from {source}"
          f"{' (irreversible)' if args.irreversible else ''}")
    print(f"people seen: {tracks['track_id'].nunique()} tracks, "
          f"{pred.stats['sequences_started']} sequences in the social space "
          f"({pred.social_radius_m:g} m)")
    skipped = {k: v for k, v in pred.stats.items()
               if (k.startswith("frames_dropped") or k.startswith("persons_skipped")) and v}
    if skipped:
        print("skipped: " + ", ".join(f"{k} {v}" for k, v in skipped.items()))


def _print_engagements(sequences, frames, events, policy) -> None:
    """Engagements against the recording's interactions (precision, recall, advance times in
    s), the first engagement of each track (up to ``MAX_LISTED``)."""
    eng = events[events["kind"] == "engage"]
    n_int = int(np.isfinite(sequences["t_interaction"]).sum()) \
        if "t_interaction" in sequences else 0
    print(f"engagements: {len(eng)}; interactions in the recording: {n_int}")
    if n_int and "label" in sequences:
        es = engagement_summary(events, sequences)
        print(f"  precision {_f(es['precision'])} ({es['engaged_interacting']} of "
              f"{es['engaged_sequences']} engaged sequences end in an interaction); recall "
              f"{_f(es['recall'])} ({es['anticipated']} of {es['interactions']} interactions "
              f"engaged at or before their start; {es['late']} only after)"
              + (f"; {es['unmatched_engagements']} engagements outside every offline sequence"
                 if es["unmatched_engagements"] else ""))
    elif not len(eng):
        print(f"  no probability reached the threshold {policy.threshold:.3f}: highest "
              f"{_f(float(frames['probability'].max()) if len(frames) else float('nan'))}")
    show = eng.drop_duplicates("track_id") if len(eng) else eng   # first per track
    for e in show.head(MAX_LISTED).itertuples(index=False):
        adv = "" if not np.isfinite(e.advance_s) else f", {e.advance_s:.1f} s before the " \
                                                     "interaction"
        print(f"  t={e.t:9.2f} s engage {e.track_id!s:>8} p={e.probability:.2f} "
              f"at {e.distance_m:.2f} m{adv}")
    if len(eng) > min(len(show), MAX_LISTED):
        print(f"  ... {len(eng) - min(len(show), MAX_LISTED)} more engagements (first of each "
              f"track listed; all in --out)")
    adv = eng.drop_duplicates("track_id")["advance_s"].to_numpy(float) if len(eng) else []
    if np.isfinite(adv).any():
        print(f"advance time (first engagement of each interacting track, "
              f"{int(np.isfinite(adv).sum())} tracks): mean {np.nanmean(adv):.2f} s, min "
              f"{np.nanmin(adv):.2f} s")


def _write_replay(args, frames, events) -> None:
    """The events to --out, the per-frame probabilities to --probabilities (default: next to
    --out)."""
    prob_path = args.probabilities
    if prob_path is None and args.out is not None:
        prob_path = args.out.with_name(args.out.stem + ".probabilities.csv")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        events.to_csv(args.out, index=False)
        print(f"wrote {args.out} ({len(events)} events)")
    if prob_path is not None:
        prob_path.parent.mkdir(parents=True, exist_ok=True)
        frames.to_csv(prob_path, index=False)
        print(f"wrote {prob_path} ({len(frames)} rows)")


def main(argv=None) -> int:
    """Run ``argv`` (default ``sys.argv[1:]``): exit status 0 done, 1 bad input."""
    args = build_parser().parse_args(argv)
    try:
        return cmd_train(args) if args.command == "train" else cmd_replay(args)
    except (CLIError, ModelFileError, FeatureMismatchError, TrackTableError, OnlineInputError,
            FileNotFoundError, IsADirectoryError, PermissionError, ValueError) as exc:
        print(f"intent: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # pragma: no cover
        print("intent: interrupted", file=sys.stderr)
        return 130
