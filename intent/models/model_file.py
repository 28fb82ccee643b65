"""Reading a model file (the layout is in :mod:`intent.models.bundle`): the header and its
checks, then the estimator.

A model file is refused with a `ModelFileError` naming the file, the field and the fix when it
cannot mean what it says: not a model file, truncated, corrupted, a header without the feature
set or the sample rate, a calibration table that is not a monotone map of probabilities, a
stored threshold outside [0, 1], or a feature set whose columns have changed since the file was
written. A file written by another version of this package that passes every check loads with
a `ModelVersionWarning` naming both versions.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pickle
import warnings
from pathlib import Path
from typing import Any, Mapping

from ..features import FEATURE_SETS
from .bundle import FORMAT_VERSION, MAGIC, ModelBundle, ModelFileError, package_versions
from .calibration import check_calibration_table

__all__ = ["read_metadata", "load_model", "check_header", "model_path_problem", "ModelVersionWarning"]

_RETRAIN = "retrain with `python -m intent train ... --out model.pt` (or intent.save_model)"


class ModelVersionWarning(UserWarning):
    """A model file written by another version of this package, which passes every check."""


def model_path_problem(path: str | os.PathLike) -> str | None:
    """What keeps ``path`` from being a model file to open, to follow its name in a message
    (``"is a directory: ..."``, ``"does not exist"``), or None. The command line names its
    option before it (``--model PATH ...``), :func:`load_model` the path alone."""
    path = Path(path)
    if path.is_dir():
        return ("is a directory: give the model file itself (the .pt that "
                "`python -m intent train --out` wrote)")
    if not path.is_file():
        return "does not exist (no model file there)"
    return None


def _model_path(path: str | os.PathLike) -> Path:
    problem = model_path_problem(path)
    if problem:
        raise ModelFileError(f"{path} {problem}")
    return Path(path)


def _read_header(fh: Any, path: Path) -> dict[str, Any]:
    magic = fh.read(len(MAGIC))
    if magic != MAGIC:
        raise ModelFileError(
            f"{path} is not an intent model file (it does not start with {MAGIC!r}); "
            "make one with `python -m intent train ... --out model.pt` or intent.save_model"
        )
    try:
        version = int(fh.readline().strip())
        n = int(fh.readline().strip())
        header = fh.read(n)
        if len(header) != n:
            raise EOFError
        meta = json.loads(header.decode("utf-8"))
    except (ValueError, EOFError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path}: the model file header is corrupt or truncated") from exc
    if version > FORMAT_VERSION:
        raise ModelFileError(
            f"{path} has model-file format {version}; this version of intent reads up to "
            f"{FORMAT_VERSION}: upgrade the package"
        )
    if not isinstance(meta, dict):
        raise ModelFileError(f"{path}: the model file header is {type(meta).__name__}, not a "
                             f"JSON object; {_RETRAIN}")
    return meta


def _number(v: Any) -> float | None:
    try:
        out = float(v)
    except (TypeError, ValueError):
        return None
    return out if math.isfinite(out) else None


def check_header(meta: Mapping[str, Any], path: str | os.PathLike = "the model file") -> None:
    """Raise `ModelFileError` naming ``path``, the field and the fix when the header ``meta``
    lacks what a model needs or holds what no model file of this package writes; warn
    (`ModelVersionWarning`) when it was written by another version of this package."""
    fs = meta.get("feature_set")
    if fs is None:
        raise ModelFileError(f"{path}: the header has no `feature_set` (the feature set the "
                             f"model was trained on, f1 .. f6); {_RETRAIN}")
    if fs not in FEATURE_SETS:
        raise ModelFileError(f"{path}: header `feature_set` is {fs!r}, not one of "
                             f"{', '.join(sorted(FEATURE_SETS))}; {_RETRAIN}")
    rate = _number(meta.get("rate_hz"))
    if rate is None or rate <= 0:
        what = "no `rate_hz`" if "rate_hz" not in meta else f"`rate_hz` {meta['rate_hz']!r}"
        raise ModelFileError(f"{path}: the header has {what} (the sample rate of the training "
                             f"sequences, a positive number of Hz); {_RETRAIN}")
    written = meta.get("versions", {}).get("intent") if isinstance(meta.get("versions"), Mapping) else None
    now = package_versions()["intent"]
    cols = meta.get("feature_columns")
    if cols is not None and tuple(cols) != tuple(FEATURE_SETS[fs].columns):
        raise ModelFileError(
            f"{path} was trained on feature set {fs} = ({', '.join(map(str, cols))}), written by "
            f"intent {written or 'of unknown version'}; in intent {now} {fs} is "
            f"({', '.join(FEATURE_SETS[fs].columns)}): its inputs no longer mean the same; "
            f"{_RETRAIN}")
    if meta.get("calibration"):
        try:
            check_calibration_table(meta["calibration"])
        except ValueError as exc:
            raise ModelFileError(f"{path}: header {exc}; {_RETRAIN} (or save it without "
                                 "a calibration)") from None
    op = meta.get("operating_point")
    if isinstance(op, Mapping) and op.get("threshold") is not None:
        thr = _number(op["threshold"])
        if thr is None or not 0 <= thr <= 1:
            raise ModelFileError(f"{path}: header `operating_point.threshold` is "
                                 f"{op['threshold']!r}, not a probability in [0, 1]; give "
                                 f"--threshold, or {_RETRAIN}")
    if written != now:
        warnings.warn(f"{path} was written by intent {written or '(version not recorded)'}; "
                      f"this is intent {now}. It passes every check (same file format "
                      f"{FORMAT_VERSION}, same columns of {fs}), so it loads; retrain to "
                      "silence this", ModelVersionWarning, stacklevel=3)


def read_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """The JSON metadata of a model file, without unpickling the estimator (not checked: use
    :func:`check_header` or :func:`load_model`)."""
    path = _model_path(path)
    with open(path, "rb") as fh:
        return _read_header(fh, path)


def load_model(path: str | os.PathLike, *, feature_set: str | None = None) -> ModelBundle:
    """Load a model file written by `save_model` and check it (:func:`check_header`).

    Parameters
    ----------
    path : the model file.
    feature_set : when given, the feature set the caller intends to use; a model trained on
        another one raises `FeatureMismatchError`.

    Raises
    ------
    ModelFileError : missing, truncated or corrupted file, not a model file, or a header that
        fails :func:`check_header`.
    FeatureMismatchError : trained on another feature set than ``feature_set``.
    """
    path = _model_path(path)
    with open(path, "rb") as fh:
        meta = _read_header(fh, path)
        payload = fh.read()
    want = meta.get("payload_bytes")
    if want is not None and len(payload) != int(want):
        raise ModelFileError(
            f"{path} is truncated: the estimator should be {want} bytes, found {len(payload)}"
        )
    if hashlib.sha256(payload).hexdigest() != meta.get("payload_sha256"):
        raise ModelFileError(f"{path} is corrupt: the estimator's checksum does not match")
    check_header(meta, path)
    try:
        estimator = pickle.loads(payload)
    except Exception as exc:  # pragma: no cover - checksum matched but classes changed
        raise ModelFileError(
            f"{path}: the estimator could not be unpickled ({exc}); it was written by "
            f"intent {meta.get('versions', {}).get('intent')}: {_RETRAIN}"
        ) from exc
    bundle = ModelBundle(
        estimator=estimator,
        feature_set=str(meta["feature_set"]),
        rate_hz=float(meta["rate_hz"]),
        social_radius_m=float(meta.get("social_radius_m", 4.0)),
        max_gap_s=float(meta.get("max_gap_s", 1.0)),
        metadata=meta,
    )
    bundle.check_feature_set(feature_set)
    return bundle
