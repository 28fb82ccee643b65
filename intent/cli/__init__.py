"""Command line: ``python -m intent train ...`` and ``python -m intent replay ...``
(``intent/__main__.py`` calls :func:`main`).

train  DATA --model lstm --features f5 --out model.pt
    DATA is a simulator scenario (coffee, waiter, info) or a recording (.csv / .parquet track
    table, Azure Kinect .json with a .sensor.json sidecar or --sensor-height, or a ROS 2 bag
    folder; optional .events.csv sidecar for event labels). Trains on all of it (or on all but --holdout of the
    sequences, reporting the held-out AUROC) and writes a model file with its metadata.

convert IN OUT (--robot X Y YAW | --place NAME) [--format obsmat|frames4|trajnetpp|csv]
    Reads a trajectory file of a standard format into a track table in the robot's frame.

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
from pathlib import Path

from ..config import DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M, SCENARIOS
from ..features import FEATURE_SETS
from ..label import WINDOW_ANCHORS
from ..models.bundle import FeatureMismatchError, ModelFileError
from ..online import OnlineInputError
from ..schema import TrackTableError
from .common import MODELS, CLIError
from ..formats import FORMATS
from .convert_command import cmd_convert
from .replay_command import cmd_replay
from .train_command import cmd_train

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
    _add_convert_parser(sub)
    return parser


def _add_convert_parser(sub) -> None:
    """The ``convert`` command and its options."""
    cv = sub.add_parser(
        "convert", help="convert a trajectory file (ETH/UCY obsmat, TrajNet++ ndjson, CSV) "
                        "into a track table in a robot's frame",
        description="Read IN (positions in a world frame), put the robot at --robot X Y YAW "
                    "or at a --place, write the track table OUT (.csv or .parquet) that "
                    "train and replay read.")
    cv.add_argument("input", metavar="IN", help="trajectory file")
    cv.add_argument("output", metavar="OUT", help="track table to write (.csv / .parquet)")
    cv.add_argument("--format", choices=FORMATS, default=None,
                    help="the file's format (default: detected from the suffix and first line)")
    cv.add_argument("--fps", type=_positive, default=None, metavar="F",
                    help="frames per second of the file's frame numbers (obsmat default 25; "
                         "TrajNet++ read from its scenes; needed for frame-numbered CSV)")
    cv.add_argument("--robot", default=None, nargs=3, type=float, metavar=("X", "Y", "YAW"),
                    help="the robot's position (m) and heading (rad from world +x toward +y) "
                         "in the file's world frame, e.g. --robot -2.4 5.8 1.57")
    cv.add_argument("--place", default=None, metavar="NAME",
                    help="a shipped place (intent/places) or a place sidecar: its origin, "
                         "heading, handedness and frame rate")
    cv.add_argument("--world-left-handed", action="store_true",
                    help="the world frame is mirrored seen from above (UCY Zara): robot y "
                         "changes sign")
    cv.add_argument("--report-radius", type=_positive, default=DEFAULT_SOCIAL_RADIUS_M, metavar="M",
                    help="count the tracks that come within this many metres (default 4)")


def _add_train_parser(sub) -> None:
    """The ``train`` command and its options."""
    tr = sub.add_parser(
        "train", help="train a classifier on a scenario or a recording; write a model file",
        description="Train a classifier on DATA and write a model file with its metadata "
                    "(feature set, sample rate, scaler, training data summary, versions).")
    tr.add_argument("data", metavar="DATA",
                    help=f"simulator scenario ({', '.join(SCENARIOS)}) or recording path: "
                         ".csv / .parquet track table, Kinect .json (with a .sensor.json "
                         "sidecar or --sensor-height), or a ROS 2 bag folder (ROS4HRI tf "
                         "frames); a rec.events.csv sidecar (track_id, t in s) gives event "
                         "labels")
    tr.add_argument("--model", choices=MODELS, default="lstm",
                    help="classifier (default lstm: 2 LSTM layers, hidden size 10)")
    tr.add_argument("--features", choices=tuple(FEATURE_SETS), default="f5",
                    help="feature set (default f5: position, torso and head yaw)")
    tr.add_argument("--out", required=True, type=Path, metavar="PATH",
                    help="model file to write (e.g. model.pt)")
    tr.add_argument("--rate-hz", type=_positive, default=DEFAULT_RATE_HZ, metavar="HZ",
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
    op.add_argument("--operating-point", default=None, metavar="RULE",
                    help="how the engagement threshold is chosen on the validation sequences: "
                         "recall=R (highest threshold with sequence recall >= R; default "
                         "recall=0.95), precision=P (lowest threshold with sequence precision "
                         ">= P), false_alarms=F (at most that share of passers-by alarmed) or "
                         "fixed=T (e.g. fixed=0.86, the paper's)")
    op.add_argument("--max-false-alarms", type=_probability, default=None, metavar="F",
                    help="choose the lowest threshold at which at most this share of the "
                         "validation passers-by get an alarm (any sample above it), e.g. 0.1; "
                         "in place of --operating-point")
    op.add_argument("--calibration", choices=("isotonic", "platt", "none"), default="isotonic",
                    help="calibrate the probabilities on the validation sequences (default "
                         "isotonic; platt: logistic on the logit; none: raw probabilities)")
    tr.add_argument("--window-anchor", choices=WINDOW_ANCHORS, default="interaction",
                    help="where the 10 s positive window of an interacting sequence ends: "
                         "interaction (default, the paper's: for the coffee heuristic the end "
                         "of the 5 s stay within 1 m) or arrival (the person's first sample "
                         "within 1 m; the samples after it train nothing). The event, each "
                         "sequence's label, stays the labeller's, so the threshold and its "
                         "sequence-level figures mean the same under both")
    tr.add_argument("--ahead", type=_nonneg, default=None, metavar="S",
                    help="train to anticipate by S seconds: an interacting person's samples up "
                         "to S s before their arrival within 1 m are positive, the later ones "
                         "train nothing, every passer-by's are negative (e.g. --model hgb "
                         "--features fa --ahead 2); in place of the 10 s window")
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


def main(argv=None) -> int:
    """Run ``argv`` (default ``sys.argv[1:]``): exit status 0 done, 1 bad input."""
    args = build_parser().parse_args(argv)
    try:
        return {"train": cmd_train, "replay": cmd_replay, "convert": cmd_convert}[
            args.command](args)
    except (CLIError, ModelFileError, FeatureMismatchError, TrackTableError, OnlineInputError,
            FileNotFoundError, IsADirectoryError, PermissionError, ValueError) as exc:
        print(f"intent: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # pragma: no cover
        print("intent: interrupted", file=sys.stderr)
        return 130


from .._lazy import moved_modules  # noqa: E402

__getattr__ = moved_modules(__name__, {"train": "train_command",
                                           "replay": "replay_command",
                                           "convert": "convert_command"})
