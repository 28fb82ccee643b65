"""What the ``train`` and ``replay`` commands share: the input error, the data loader, number
formatting."""
from __future__ import annotations

import math
from pathlib import Path

from ..config import SCENARIOS, is_scenario
from ..dataset import load_dataset
from ..models import MODEL_NAMES
from ..schema import SensorPose

MODELS = tuple(m for m in MODEL_NAMES if m != "random")   # the control is no product
MAX_LISTED = 15   # engagements printed by replay (all are written to --out)


class CLIError(Exception):
    """An input problem reported as ``intent: error: <message>`` with exit status 1."""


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


def _f(v, nd: int = 3) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.{nd}f}"
