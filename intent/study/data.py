"""The data a notebook works on (:class:`StudyData`): a scenario simulated or a recording read
through :func:`intent.dataset.load_dataset`, cached on disk by its arguments and the code."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import joblib

from .. import cores, evaluate
from ..cache import code_key, memory
from ..config import (CACHE_DIR, DEFAULT_RATE_HZ, QUICK_N_SEQUENCES, SCENARIOS,
                      is_scenario)
from ..dataset import Dataset, load_dataset
from ..segment import segment


def describe_data(data: str) -> str:
    """One line for the report header: SIMULATED scenario, or which recording."""
    if is_scenario(data):
        return (f"SIMULATED data: scenario '{data}' of intent.simulate (the paper's recordings "
                f"were never published; every number here comes from the simulator)")
    p = Path(str(data))
    return f"RECORDED data: {p.name} ({p.resolve() if p.exists() else p}, missing!)" \
        if not p.exists() else f"RECORDED data: {p.resolve()}"


# --------------------------------------------------------------------------------------------
# data loading, shared by the notebooks (cached on disk: simulating the coffee day takes ~30 s)
# --------------------------------------------------------------------------------------------
def _code_hash() -> str:
    """The key of the code that builds a data set (:func:`intent.cache.code_key` of
    :func:`intent.dataset.load_dataset`: every module it imports, directly or not, the
    libraries' versions and the arithmetic), so the on-disk cache follows code changes and
    native runs do not share pinned runs' data."""
    return code_key(load_dataset)


def _file_hash(path: Path) -> str:
    """Identity of a recording and its sidecars (path, size, modification time)."""
    h = hashlib.sha1()
    for f in sorted(path.parent.glob(path.name.rsplit(".", 1)[0] + "*")):
        st = f.stat()
        h.update(f"{f.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


@dataclass
class StudyData(Dataset):
    """A :class:`intent.dataset.Dataset` as the notebooks use it: the labelled data
    (``labelled``, the dataset's ``data``), the ``spec`` it was loaded from (a scenario name or
    a recording's absolute path) and, for simulated data, the simulator's ground truth
    (``truth``) and interaction events (``events``; a recording's own events may be given)."""

    spec: str = ""
    events: Any = None               # interaction events (simulator, or a recording's sidecar)

    def __post_init__(self):
        if self.events is None and self.simulation is not None:
            self.events = getattr(self.simulation, "events", None)

    @classmethod
    def of(cls, ds: Dataset, spec: str, **extra) -> "StudyData":
        """``ds`` (a :class:`intent.dataset.Dataset`) loaded from ``spec``."""
        return cls(**{f.name: getattr(ds, f.name) for f in fields(Dataset)}, spec=str(spec),
                   **extra)

    @property
    def labelled(self):
        """The :class:`intent.label.LabelledData` (samples, sequences, labelling report)."""
        return self.data

    @property
    def truth(self):
        """Per-track ground truth of the simulator; None for a recording."""
        return getattr(self.simulation, "truth", None) if self.simulation is not None else None

    @property
    def labeller(self) -> str:
        return str(self.labelled.report.get("labeller", "")) if self.labelled.report else ""

    @property
    def has_head_yaw(self) -> bool:
        s = self.labelled.samples
        return "head_yaw" in s.columns and bool(s["head_yaw"].notna().any())

    @property
    def has_torso_yaw(self) -> bool:
        s = self.labelled.samples
        return "torso_yaw" in s.columns and bool(s["torso_yaw"].notna().any())

    @property
    def has_truth(self) -> bool:
        return self.truth is not None

    @property
    def n_days(self) -> int:
        seqs = self.labelled.sequences
        return int(seqs["day"].nunique()) if "day" in seqs.columns else 0

    def segments(self):
        """The segmented sequences *before* labelling (positive ones not yet cut at the
        interaction), at the labelled data's rate: what the labelling heuristics look at."""
        return segment(self.tracks, rate_hz=self.labelled.rate_hz)

    def lacks(self, *needs: str) -> list[str]:
        """Names among ``needs`` (``torso_yaw``, ``head_yaw``, ``truth``, ``events``) the data lack."""
        have = {"torso_yaw": self.has_torso_yaw, "head_yaw": self.has_head_yaw,
                "truth": self.has_truth, "events": self.events is not None}
        return [n for n in needs if not have.get(n, False)]


def _load_dataset(spec: str, seed: int, n_sequences, rate_hz: float, key: str):
    return load_dataset(spec, seed=seed, n_sequences=n_sequences, rate_hz=rate_hz)


def _load_world_dataset(spec: str, seed: int, n_sequences, rate_hz: float, key: str, worlds):
    # a function of its own, so the default world's cache entries stay what they were
    return load_dataset(spec, seed=seed, n_sequences=n_sequences, rate_hz=rate_hz, worlds=worlds)


def resolve_n_sequences(spec: str, n_sequences: int | None, quick: bool) -> int | None:
    """``n_sequences`` if given, else the quick-mode size (quick) or the scenario's default."""
    if n_sequences is not None:
        return int(n_sequences)
    return QUICK_N_SEQUENCES.get(str(spec)) if quick else None


def load_data(spec: str, *, seed: int = 0, n_sequences: int | None = None,
              rate_hz: float = DEFAULT_RATE_HZ, cache: bool = True, worlds: dict | None = None) -> StudyData:
    """The simulated scenario ``spec`` (``coffee``, ``waiter``, ``info``) labelled by its own
    signal, or a recording (see :func:`intent.dataset.load_dataset`: ``.parquet``/``.csv``
    track table or Kinect ``.json``, optional ``.events.csv`` / ``.sensor.json`` sidecars).
    ``worlds``: a simulated world other than the default (scenarios only; see
    :func:`intent.dataset.load_dataset`). Cached on disk, keyed by the arguments (the world's
    every field included), the recording's files and the data modules' code."""
    if is_scenario(spec):
        key = _code_hash()
    else:
        path = Path(str(spec))
        if not path.exists():
            raise FileNotFoundError(
                f"DATA={spec!r} is neither a simulator scenario {SCENARIOS} nor an existing file")
        spec = str(path.resolve())
        key = _code_hash() + _file_hash(path)
    load, args = _load_dataset, (str(spec), int(seed), n_sequences, float(rate_hz), key)
    if worlds is not None:
        if not is_scenario(spec):
            raise ValueError(f"worlds= sets a simulated world; DATA={spec!r} is a recording")
        load, args = _load_world_dataset, args + (dict(worlds),)
    if not cache:
        _DATA_STATS["data_built"] += 1
        return StudyData.of(load(*args), spec)
    fn = _memory().cache(load)
    # one builder per data set across the notebooks of a scheduled run: a second waits here
    # (its core lent meanwhile), then reads what the first built
    with cores.building(CACHE_DIR / "locks", "data-" + joblib.hash((load.__name__, args))):
        hit = bool(fn.check_call_in_cache(*args))
        _DATA_STATS["data_cached" if hit else "data_built"] += 1
        ds = fn(*args)
    return StudyData.of(ds, spec)


#: data sets this process loaded from the cache / built (see :func:`cache_stats`)
_DATA_STATS = {"data_cached": 0, "data_built": 0}


def _memory():
    return memory("report-data", CACHE_DIR)     # this module's CACHE_DIR: a test may move it


def data_cache_stats() -> dict:
    """``data_cached`` / ``data_built``: the data sets of :func:`load_data` this process took
    from the disk cache and those it built."""
    return dict(_DATA_STATS)


def cache_stats() -> dict:
    """What this process took from the on-disk caches: ``fits_cached`` / ``fits_run`` (the
    cross-validation fits of :mod:`intent.evaluate`, looked up before they run) and
    ``data_cached`` / ``data_built`` (the data sets of :func:`load_data`)."""
    return {**evaluate.cache_stats(), **_DATA_STATS}
