"""What the ``train`` and ``replay`` commands share: the input error, the data loader, number
formatting."""
from __future__ import annotations

import math
from pathlib import Path

from ..config import DEFAULT_RATE_HZ, SCENARIOS, is_scenario
from ..dataset import load_dataset, sidecar_path
from ..models import MODEL_NAMES
from ..schema import SensorPose

MODELS = tuple(m for m in MODEL_NAMES if m != "random")   # the control is no product
MAX_LISTED = 15   # engagements printed by replay (all are written to --out)
#: positive validation sequences below which replay warns that a stored threshold is rough
MIN_VALIDATION_POSITIVES = 20


class CLIError(Exception):
    """An input problem reported as ``intent: error: <message>`` with exit status 1."""


def _sensor_pose(args):
    if args.sensor_height is None:
        return None
    return SensorPose(height_m=args.sensor_height, pitch_rad=args.sensor_pitch)


def load_data_arg(data: str, args, rate_hz: float = DEFAULT_RATE_HZ):
    if not is_scenario(data) and not Path(data).exists():
        raise CLIError(f"{data!r} is neither a simulator scenario ({', '.join(SCENARIOS)}) nor "
                       "an existing recording file")
    side = sidecar_path(data, ".sensor.json")
    if (not is_scenario(data) and Path(data).suffix.lower() == ".json"
            and args.sensor_height is None and not side.exists()):
        raise CLIError(f"{data}: a Kinect recording needs the sensor's pose: give "
                       "--sensor-height M (and --sensor-pitch RAD, the downward tilt), or write "
                       f'{side.name} next to it, e.g. {{"height_m": 1.3, "pitch_rad": 0.0}}')
    return load_dataset(data, seed=args.seed, n_sequences=args.n_sequences, rate_hz=rate_hz,
                        sensor_pose=_sensor_pose(args))


def fmt_number(v, nd: int = 3) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.{nd}f}"
