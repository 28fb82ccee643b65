"""Model files: a fitted classifier together with everything needed to run it again.

A model file holds the fitted estimator *and* the facts without which its numbers mean nothing:
the feature set it was trained on, the sample rate of the sequences (Hz), the segmentation
parameters (social radius in m, maximum gap in s), the fitted input scaler, a summary of the
training data (sequences, positives, samples, where they came from), the metrics measured when
it was made, and the versions of this package, numpy, scikit-learn and torch.

File layout (one file, written atomically)::

    b"INTENT-MODEL\\n"                magic, 13 bytes
    b"1\\n"                           format version
    <header length, decimal> b"\\n"
    <header: UTF-8 JSON>             the metadata, incl. "payload_sha256" and "payload_bytes"
    <payload>                        pickle (protocol 5) of the fitted estimator

The header is plain JSON so that ``python -m json.tool`` style inspection (and `read_metadata`)
works without unpickling anything.  The payload checksum detects truncated or corrupted files,
which raise `ModelFileError` instead of an obscure unpickling error.

Security note: the payload is a pickle.  Load only model files you (or your robot) wrote.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import importlib.metadata
import io
import json
import os
import pickle
import platform
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .. import arithmetic
from ..config import DEFAULT_MAX_GAP_S, DEFAULT_SOCIAL_RADIUS_M
from ..features import FEATURE_SETS, feature_matrix
from .calibration import PAPER_THRESHOLD, Calibration

__all__ = [
    "MAGIC", "FORMAT_VERSION", "ModelFileError", "FeatureMismatchError", "ModelBundle",
    "save_model", "training_summary", "package_versions",
    "jsonable", "fsync_dir", "atomic_write_bytes",
]

MAGIC = b"INTENT-MODEL\n"
FORMAT_VERSION = 1


class ModelFileError(ValueError):
    """A model file is missing, truncated, corrupted or not a model file of this package."""


class FeatureMismatchError(ValueError):
    """A model is asked to run with another feature set, or on data lacking its features."""


def package_versions() -> dict[str, str]:
    """Versions of this package and of the libraries a model file depends on (strings)."""
    out = {"python": platform.python_version(), "numpy": np.__version__}
    try:
        out["intent"] = importlib.metadata.version("intent")
    except Exception:  # pragma: no cover - not installed (running from a source tree)
        out["intent"] = "unknown"
    for mod in ("sklearn", "torch", "pandas"):
        try:
            m = __import__(mod)
            out[mod] = str(m.__version__)
        except Exception:  # pragma: no cover
            pass
    return out


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars / arrays / paths / tuples into JSON-friendly Python objects."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        v = float(obj)
        return None if not np.isfinite(v) else v
    if isinstance(obj, float):
        return None if not np.isfinite(obj) else obj
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    if isinstance(obj, Path):
        return str(obj)
    return repr(obj)


def training_summary(data: Any) -> dict[str, Any]:
    """Summary of a `intent.label.LabelledData` (or any object with ``.samples``/``.sequences``).

    Returns counts of sequences, positive sequences, samples, the sample rate (Hz), the data
    source text, the days present (when a ``day`` column exists) and the report of the labeller.
    """
    seqs = getattr(data, "sequences", None)
    samples = getattr(data, "samples", None)
    out: dict[str, Any] = {}
    if seqs is not None:
        out["n_sequences"] = int(len(seqs))
        if "label" in seqs:
            out["n_positive"] = int(np.asarray(seqs["label"]).sum())
        if "day" in seqs:
            out["days"] = sorted(jsonable(np.unique(np.asarray(seqs["day"])).tolist()))
        if "scenario" in seqs:
            out["scenarios"] = sorted(str(s) for s in np.unique(np.asarray(seqs["scenario"])))
    if samples is not None:
        out["n_samples"] = int(len(samples))
        if "interacts" in samples:
            out["n_positive_samples"] = int(np.asarray(samples["interacts"]).sum())
    for attr in ("rate_hz", "source"):
        if getattr(data, attr, None) is not None:
            out[attr] = jsonable(getattr(data, attr))
    rep = getattr(data, "report", None)
    if isinstance(rep, Mapping):
        out["label_report"] = jsonable(rep)
    return out


@dataclass
class ModelBundle:
    """A fitted estimator plus the metadata needed to use it correctly.

    Attributes
    ----------
    estimator : fitted classifier with ``predict_proba(X, groups=None)``.
    feature_set : name of the feature set (``"f1"`` .. ``"f6"``) the estimator was trained on.
    rate_hz : sample rate (Hz) of the resampled sequences it was trained on.
    social_radius_m, max_gap_s : segmentation parameters (m, s) of its training data.
    metadata : everything else (model name, params, scaler, training summary, metrics, versions;
        ``calibration`` and ``operating_point`` when chosen at training time, see
        `intent.models.calibration`, `intent.evaluate.operating`).
    """

    estimator: Any
    feature_set: str
    rate_hz: float
    social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M
    max_gap_s: float = DEFAULT_MAX_GAP_S
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def feature_columns(self) -> tuple[str, ...]:
        """The feature columns, in the order the estimator expects them."""
        cols = self.metadata.get("feature_columns")
        if cols:
            return tuple(cols)
        return tuple(FEATURE_SETS[self.feature_set].columns)

    @property
    def needs(self) -> tuple[str, ...]:
        """Optional track-table columns (e.g. ``head_yaw``) the feature set requires."""
        needs = self.metadata.get("feature_needs")
        if needs is not None:
            return tuple(needs)
        return tuple(FEATURE_SETS[self.feature_set].needs)

    @property
    def is_sequence_model(self) -> bool:
        """Whether the estimator consumes whole sequences (needs ``groups``)."""
        return bool(getattr(self.estimator, "is_sequence_model", False))

    def check_feature_set(self, feature_set: str | None) -> None:
        """Raise `FeatureMismatchError` when ``feature_set`` is given and differs from the model's."""
        if feature_set is not None and str(feature_set) != self.feature_set:
            raise FeatureMismatchError(
                f"this model was trained on feature set {self.feature_set!r} "
                f"({', '.join(self.feature_columns)}) but {feature_set!r} was asked for; "
                f"use --features {self.feature_set} or train a new model on {feature_set}"
            )

    def check_data(self, columns: Any, *, source: str = "the data") -> None:
        """Raise `FeatureMismatchError` when ``columns`` lacks a column the feature set needs.

        ``columns`` is a DataFrame, a mapping or an iterable of column names.
        """
        if hasattr(columns, "columns"):
            names = set(map(str, columns.columns))
        elif isinstance(columns, Mapping):
            names = set(map(str, columns.keys()))
        else:
            names = set(map(str, columns))
        missing = [c for c in ("x", "y", *self.needs) if c not in names]
        if missing:
            have = ", ".join(sorted(names & {"x", "y", "torso_yaw", "head_yaw"})) or "none"
            raise FeatureMismatchError(
                f"this model uses feature set {self.feature_set} which needs "
                f"{', '.join(missing)}; {source} has only {have} of the pose columns. "
                f"Train a model on a feature set the data supports (f1 or f3 need positions only)"
            )

    @property
    def calibration(self):
        """The `intent.models.calibration.Calibration` stored in the model file (None: raw
        probabilities)."""
        return Calibration.from_dict(self.metadata.get("calibration"))

    @property
    def operating_point(self) -> dict | None:
        """The operating point chosen at training time (``threshold``, ``rule``, validation
        ``precision, recall, fpr, advance_time_s`` ...), or None for a model without one."""
        op = self.metadata.get("operating_point")
        return dict(op) if op else None

    def threshold(self, given: float | None = None) -> tuple[float, str]:
        """``(threshold, where it came from)``: ``given`` when not None, else the stored
        operating point, else the paper's 0.86."""
        if given is not None:
            return float(given), "given by the caller"
        op = self.operating_point
        if op and op.get("threshold") is not None:
            return float(op["threshold"]), (
                f"model file: {op.get('rule', 'stored operating point')} on "
                f"{op.get('n_sequences', '?')} held-out training sequences")
        return PAPER_THRESHOLD, ("the paper's operating point (the model file stores none; "
                                 "retrain with `python -m intent train` to choose one)")

    def calibrate(self, p: Any) -> np.ndarray:
        """Apply the stored calibration to raw probabilities ``p`` (identity without one)."""
        cal = self.calibration
        return np.asarray(p, float) if cal is None else cal(p)

    def predict_proba(self, samples: Any, groups: Any = None, *,
                      calibrated: bool = True) -> np.ndarray:
        """Probability of interaction (n,) for a segmented sample table (rows of `segment`).

        Checks that ``samples`` holds the needed columns, builds the feature matrix and passes
        the sequence of every row to sequence models: ``groups`` (one id per row, as the
        estimators take it) or else ``samples["sequence_id"]``. With ``calibrated`` (default)
        the stored calibration, if any, is applied.
        """
        self.check_data(samples)
        X = feature_matrix(samples, self.feature_set)
        if groups is not None:
            groups = np.asarray(groups)
            if groups.shape != (len(X),):
                raise ValueError(f"predict_proba: groups holds {groups.size} ids for "
                                 f"{len(X)} samples; give one sequence id per row")
        elif "sequence_id" in samples:
            groups = np.asarray(samples["sequence_id"])
        if self.is_sequence_model:
            p = self.estimator.predict_proba(X, groups=groups)
        else:
            try:
                p = self.estimator.predict_proba(X, groups=groups)
            except TypeError:
                p = self.estimator.predict_proba(X)
        p = np.asarray(p)[:, 1]
        return self.calibrate(p) if calibrated else p


def _scaler_summary(estimator: Any) -> dict[str, Any] | None:
    """Mean and scale of the estimator's fitted StandardScaler, wherever it lives."""
    scaler = getattr(estimator, "scaler_", None)
    if scaler is None and hasattr(estimator, "named_steps"):
        for step in estimator.named_steps.values():
            if hasattr(step, "mean_") and hasattr(step, "scale_"):
                scaler = step
                break
    if scaler is None or not hasattr(scaler, "mean_"):
        return None
    return {
        "type": type(scaler).__name__,
        "mean": jsonable(np.asarray(scaler.mean_, float)),
        "scale": jsonable(np.asarray(scaler.scale_, float)),
    }


def fsync_dir(path: Path) -> None:
    """fsync the directory ``path`` (a rename in it survives a crash); a no-op where the
    platform has no directory file descriptors."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` crash-safely: temporary file in the same folder, fsync, rename.

    A reader never sees a half-written ``path``: either the old file (or none) or the new one.
    Leftover temporaries are named ``.<name>.<random>.tmp``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    fsync_dir(path.parent)
    return path


def _check_save_args(estimator: Any, feature_set: str | None, rate_hz: float | None) -> float:
    """Refuse a model file without a known feature set, a positive rate (Hz) or a classifier;
    returns the rate as float."""
    if feature_set is None or rate_hz is None:
        raise ValueError("save_model needs feature_set= and rate_hz= (or a ModelBundle)")
    if feature_set not in FEATURE_SETS:
        raise ValueError(
            f"unknown feature set {feature_set!r}; valid: {', '.join(sorted(FEATURE_SETS))}"
        )
    rate_hz = float(rate_hz)
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise ValueError(f"rate_hz must be a positive number of Hz, got {rate_hz}")
    if not hasattr(estimator, "predict_proba"):
        raise TypeError(f"{type(estimator).__name__} has no predict_proba: not a classifier")
    return rate_hz


def _file_bytes(meta: Mapping[str, Any], payload: bytes) -> bytes:
    """The model file: magic, format version, header length, JSON header, pickle payload."""
    header = json.dumps(jsonable(meta), sort_keys=True).encode("utf-8")
    buf = io.BytesIO()
    buf.write(MAGIC)
    buf.write(f"{FORMAT_VERSION}\n".encode())
    buf.write(f"{len(header)}\n".encode())
    buf.write(header)
    buf.write(payload)
    return buf.getvalue()


def save_model(
    model: Any,
    path: str | os.PathLike,
    *,
    feature_set: str | None = None,
    rate_hz: float | None = None,
    social_radius_m: float | None = None,
    max_gap_s: float | None = None,
    training_data: Any = None,
    metrics: Mapping[str, Any] | None = None,
    model_name: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> Path:
    """Save a fitted model with its metadata to ``path`` (atomically); returns the path.

    Parameters
    ----------
    model : a fitted estimator, or a `ModelBundle` (whose fields are the defaults).
    feature_set : feature set name it was trained on (required unless ``model`` is a bundle).
    rate_hz : sample rate (Hz) of its training sequences (required unless a bundle).
    social_radius_m, max_gap_s : segmentation parameters of its training data (m, s).
    training_data : the `LabelledData` it was trained on; summarised (counts, source, days).
    metrics : numbers measured for this model (e.g. held-out AUROC), stored as JSON.
    model_name : short name (``"lstm"``...) given to `intent.models.make_model`.
    extra : any further JSON-able metadata.
    """
    if isinstance(model, ModelBundle):
        bundle = model
        estimator = bundle.estimator
        feature_set = feature_set or bundle.feature_set
        rate_hz = rate_hz if rate_hz is not None else bundle.rate_hz
        social_radius_m = social_radius_m if social_radius_m is not None else bundle.social_radius_m
        max_gap_s = max_gap_s if max_gap_s is not None else bundle.max_gap_s
        base = dict(bundle.metadata)
    else:
        estimator = model
        base = {}
    rate_hz = _check_save_args(estimator, feature_set, rate_hz)
    fs = FEATURE_SETS[feature_set]
    params: dict[str, Any] = {}
    if hasattr(estimator, "get_params"):
        try:
            params = jsonable(estimator.get_params(deep=False))
        except Exception:  # pragma: no cover
            params = {}
    payload = pickle.dumps(estimator, protocol=5)
    meta: dict[str, Any] = dict(base)
    meta.update(
        {
            "feature_set": feature_set,
            "feature_columns": list(fs.columns),
            "feature_needs": list(fs.needs),
            "rate_hz": rate_hz,
            "social_radius_m": float(4.0 if social_radius_m is None else social_radius_m),
            "max_gap_s": float(1.0 if max_gap_s is None else max_gap_s),
            "model_name": model_name or base.get("model_name") or type(estimator).__name__,
            "estimator_class": f"{type(estimator).__module__}.{type(estimator).__qualname__}",
            "is_sequence_model": bool(getattr(estimator, "is_sequence_model", False)),
            "params": params,
            "scaler": _scaler_summary(estimator),
            "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "versions": package_versions(),
            # the kernels it was fitted with (intent.arithmetic): pinned, or this machine's own
            "arithmetic": arithmetic.describe(),
            "payload_sha256": hashlib.sha256(payload).hexdigest(),
            "payload_bytes": len(payload),
        }
    )
    if training_data is not None:
        meta["training_data"] = training_summary(training_data)
    if metrics is not None:
        meta["metrics"] = jsonable(dict(metrics))
    if extra:
        meta.update(jsonable(dict(extra)))
    return atomic_write_bytes(path, _file_bytes(meta, payload))
