"""The robot's self-supervised data loop (paper, sec. 2.3 and 4.1.3).

:class:`SelfSupervisedCollector` labels each finished track (distance heuristic, external
events, or your own labeller), appends it to a crash-safe `SequenceStore`, and ``retrain()``
trains a new model version from scratch on everything stored, with its metrics.

Units: seconds, metres, radians.
"""
from __future__ import annotations

import math
import os
import re
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from ..config import DEFAULT_MAX_GAP_S, DEFAULT_RATE_HZ, DEFAULT_SOCIAL_RADIUS_M
from ..evaluate.metrics import average_precision, mean_bin_auroc, pooled_auroc, predictions_frame
from ..features import get_feature_set
from ..label import label_by_distance, label_by_events
from ..models import fit_on, make_model
from ..models.bundle import ModelBundle, ModelFileError, save_model, training_summary
from ..models.model_file import load_model, read_metadata
from ..segment import segment
from .frames import FIELDS, persons_columns
from .predictor import IntentionPredictor
from .replay import frames_of
from .store import SequenceStore, StoreWarning

__all__ = ["SelfSupervisedCollector", "RetrainResult"]


@dataclass
class RetrainResult:
    """A new model version: number, file, training-set size and metrics."""

    version: int
    path: Path
    n_sequences: int
    n_positive: int
    metrics: dict = field(default_factory=dict)


_MODEL_RE = re.compile(r"^v(\d{4,})\.model$")


class SelfSupervisedCollector:
    """The robot's self-supervised data loop (paper, sec. 2.3 and 4.1.3).

    Feed it every frame with `step` (or `observe`). When a track ends -- unseen for longer
    than ``max_gap_s`` -- its raw observations are segmented (`intent.segment`) and labelled
    by ``labeller``, and the labelled sequences are appended to a crash-safe
    `SequenceStore` under ``store_dir``. `retrain` trains a new model *from scratch* on
    everything stored (the paper's choice), scores the previous version on the sequences that
    arrived since it was trained (a prospective, out-of-sample test), and saves the new
    version as ``store_dir/models/vNNNN.model`` with its metrics. Before the first model exists
    `step` returns no probabilities: the robot does not react.

    Parameters
    ----------
    store_dir : directory of the store (created; reopened with its data and models).
    labeller : ``"distance"`` (the paper's 1 m / 5 s / 10 s heuristic), ``"events"`` (the
        interaction moments given to `record_event`: a touch, a button, a camera), or a
        callable ``labeller(segmented, events) -> LabelledData`` (``segmented`` is the output
        of `intent.segment` for one track, ``events`` a DataFrame of ``track_id, t``).
    model : model name for `intent.models.make_model` (default ``"lstm"``).
    feature_set : feature set of the models (default ``"f5"``).
    rate_hz, social_radius_m, max_gap_s : segmentation parameters (Hz, m, s).
    seed : model seed.
    model_params : extra hyper-parameters for `make_model`.
    label_params : extra keyword arguments for the labeller (e.g. ``radius_m``).
    min_sequences : `retrain` needs at least this many stored sequences, of both classes.
    models_subdir : folder of the store holding this collector's model versions (several
        collectors with other model seeds can train on one store, each in its own folder;
        only one of them may write data).
    """

    def __init__(self, store_dir: str | os.PathLike, labeller: Any = "distance", *,
                 model: str = "lstm", feature_set: str = "f5",
                 rate_hz: float = DEFAULT_RATE_HZ,
                 social_radius_m: float = DEFAULT_SOCIAL_RADIUS_M,
                 max_gap_s: float = DEFAULT_MAX_GAP_S, seed: int = 0,
                 model_params: Mapping[str, Any] | None = None,
                 label_params: Mapping[str, Any] | None = None, min_sequences: int = 10,
                 models_subdir: str = "models"):
        if not (labeller in ("distance", "events") or callable(labeller)):
            raise ValueError("labeller must be 'distance', 'events' or a callable "
                             "labeller(segmented, events) -> LabelledData")
        get_feature_set(feature_set)
        self.store = SequenceStore(store_dir)
        self.store.remove_temporaries()      # this collector is the store's only writer
        self.root = self.store.root
        self.models_dir = self.root / models_subdir
        self.models_dir.mkdir(parents=True, exist_ok=True)
        self.labeller = labeller
        self.model_name = model
        self.feature_set = feature_set
        self.rate_hz = float(rate_hz)
        self.social_radius_m = float(social_radius_m)
        self.max_gap_s = float(max_gap_s)
        self.seed = int(seed)
        self.model_params = dict(model_params or {})
        self.label_params = dict(label_params or {})
        self.min_sequences = int(min_sequences)
        self._buf: dict = {}          # track_id -> list of row dicts (raw observations)
        self._last_seen: dict = {}    # track_id -> last time seen (s)
        self._events: list[tuple] = []
        self._last_t: float | None = None
        self.stats = {"tracks_ended": 0, "tracks_without_sequence": 0, "records_written": 0,
                      "frames_dropped_time": 0}
        self.bundle = None
        self.version = 0
        self.predictor: IntentionPredictor | None = None
        self._load_latest_model()

    # -- models ------------------------------------------------------------------------------
    def _model_files(self) -> list[tuple[int, Path]]:
        out = []
        for name in os.listdir(self.models_dir):
            m = _MODEL_RE.match(name)
            if m:
                out.append((int(m.group(1)), self.models_dir / name))
            elif name.endswith(".tmp"):
                warnings.warn(f"{self.models_dir}: {name} is a half-written model file; "
                              "ignored", StoreWarning, stacklevel=3)
        return sorted(out)

    def _load_latest_model(self) -> None:
        for version, path in reversed(self._model_files()):
            try:
                bundle = load_model(path, feature_set=self.feature_set)
            except ModelFileError as exc:
                warnings.warn(f"{path}: {exc}; trying the previous version", StoreWarning,
                              stacklevel=3)
                continue
            self._set_model(bundle, version)
            return

    def _set_model(self, bundle, version: int) -> None:
        self.bundle = bundle
        self.version = version
        self.predictor = IntentionPredictor(bundle, social_radius_m=self.social_radius_m,
                                            max_gap_s=self.max_gap_s)
        self._warm_start()

    def _warm_start(self) -> None:
        """Bring the new predictor up to date on the tracks in progress (replays their rows)."""
        rows = [r for tid, buf in self._buf.items() for r in buf]
        if not rows or self.predictor is None:
            return
        df = pd.DataFrame(rows)
        for t, persons in frames_of(df):
            self.predictor.update(t, persons)

    def versions(self) -> pd.DataFrame:
        """One row per saved model version: version, file, training size and metrics."""
        rows = []
        for version, path in self._model_files():
            try:
                meta = read_metadata(path)
            except ModelFileError:
                continue
            td = meta.get("training_data", {})
            row = {"version": version, "file": path.name,
                   "n_sequences": td.get("n_sequences"), "n_positive": td.get("n_positive"),
                   "created_utc": meta.get("created_utc")}
            row.update(meta.get("metrics", {}) or {})
            rows.append(row)
        return pd.DataFrame(rows)

    # -- data --------------------------------------------------------------------------------
    def record_event(self, track_id: Any, t: float) -> None:
        """An external interaction signal (touch, button, camera) for ``track_id`` at ``t`` (s)."""
        self._events.append((track_id, float(t)))

    def observe(self, t: float, persons: Any) -> list[str]:
        """Buffer one frame of raw observations; end and store tracks unseen > max_gap_s.

        Returns the ids of the records written during this call.
        """
        t = float(t)
        if self._last_t is not None and t <= self._last_t:
            self.stats["frames_dropped_time"] += 1
            return []
        self._last_t = t
        ids, cols = persons_columns(persons)
        for i, tid in enumerate(ids):
            row = {"track_id": tid, "t": t}
            for f in FIELDS:
                if cols[f] is not None:
                    row[f] = float(cols[f][i])
            if not (math.isfinite(row.get("x", np.nan)) and math.isfinite(row.get("y", np.nan))):
                continue
            last = self._last_seen.get(tid)
            if last is not None and t - last > self.max_gap_s:
                # the same id after a long gap: the old track is over (a new sequence)
                self._flush(tid)
            self._buf.setdefault(tid, []).append(row)
            self._last_seen[tid] = t
        written = []
        for tid in [k for k, v in self._last_seen.items() if t - v > self.max_gap_s]:
            written.extend(self._flush(tid))
        return written

    def ingest(self, tracks: pd.DataFrame) -> list[str]:
        """Label and store every track of a recorded track table at once (one record a track).

        The same path as tracks ending during `observe`: `segment` + the labeller + append.
        """
        written = []
        for tid, g in tracks.groupby("track_id", sort=False):
            cols = [c for c in ("track_id", "t", *FIELDS) if c in g.columns]
            rows = g[cols].sort_values("t").to_dict("records")
            self._buf[tid] = rows
            written.extend(self._flush(tid))
        return written

    def ingest_batch(self, tracks: pd.DataFrame) -> list[str]:
        """Label every track of a recorded track table at once and store them as ONE record
        (a day's recording read back at the end of the day): the same segmentation and
        labeller as `ingest`, applied to all tracks together (both work per track, so the
        labelled sequences are those of `ingest`, in the same order), without a parquet file
        and two fsyncs per track. Returns the record id (empty list when no track gave a
        sequence). The counters in ``stats`` count tracks as `ingest` does."""
        cols = [c for c in ("track_id", "t", *FIELDS) if c in tracks.columns]
        order = pd.unique(tracks["track_id"])             # first-seen order, as ingest
        n_tracks = len(order)
        self.stats["tracks_ended"] += n_tracks
        if not n_tracks:
            return []
        tab = tracks[cols].copy()
        tab["_order"] = pd.Categorical(tab["track_id"], categories=order).codes
        tab = tab.sort_values(["_order", "t"], kind="stable").drop(columns="_order")
        tab = tab.reset_index(drop=True)
        tab.attrs["source"] = f"collector batch of {n_tracks} tracks"
        try:
            seg = segment(tab, social_radius_m=self.social_radius_m,
                          max_gap_s=self.max_gap_s, rate_hz=self.rate_hz)
        except ValueError:
            self.stats["tracks_without_sequence"] += n_tracks
            return []
        data = self._apply_labeller(seg, pd.DataFrame(self._events, columns=["track_id", "t"]))
        t_last = float(tab["t"].max())
        self._events = [e for e in self._events if e[1] > t_last + self.max_gap_s]
        n_with = int(data.sequences["track_id"].nunique()) if len(data.sequences) else 0
        self.stats["tracks_without_sequence"] += n_tracks - n_with
        if not len(data.sequences):
            return []
        # sequences in the track order of ``ingest`` (one track after the other)
        q = data.sequences.assign(_o=pd.Categorical(data.sequences["track_id"],
                                                    categories=order).codes)
        q = q.sort_values(["_o", "t_start"], kind="stable").drop(columns="_o")
        rank = pd.Series(np.arange(len(q)), index=q["sequence_id"].to_numpy())
        smp = data.samples.assign(_r=rank.reindex(data.samples["sequence_id"]).to_numpy())
        smp = smp.sort_values(["_r", "t"], kind="stable").drop(columns="_r")
        rec = self.store.append(smp.reset_index(drop=True), q.reset_index(drop=True),
                                {"track_id": None, "n_tracks": n_with,
                                 "rate_hz": self.rate_hz, "model_version": self.version,
                                 "report": data.report})
        self.stats["records_written"] += 1
        return [rec]

    def step(self, t: float, persons: Any) -> dict:
        """`observe` the frame, then predict with the current model: ``{track_id: p}``.

        Returns an empty dict while no model exists (the robot does not react).
        """
        self.observe(t, persons)
        if self.predictor is None:
            return {}
        return self.predictor.update(t, persons)

    def close(self) -> list[str]:
        """End every buffered track and store it (shutdown, end of a day)."""
        written = []
        for tid in list(self._buf):
            written.extend(self._flush(tid))
        if self.predictor is not None:
            self.predictor.close()
        return written

    def _label(self, tid, rows: list[dict]):
        tracks = pd.DataFrame(rows)
        tracks.attrs["source"] = f"collector track {tid!r}"
        try:
            seg = segment(tracks, social_radius_m=self.social_radius_m,
                          max_gap_s=self.max_gap_s, rate_hz=self.rate_hz)
        except ValueError:
            return None                         # never inside the social space long enough
        ev = pd.DataFrame([e for e in self._events if e[0] == tid], columns=["track_id", "t"])
        return self._apply_labeller(seg, ev)

    def _apply_labeller(self, seg, events: pd.DataFrame):
        """``labeller`` on segmented tracks ``seg`` with the interaction ``events``
        (``track_id, t`` s): `LabelledData`."""
        if self.labeller == "distance":
            return label_by_distance(seg, **self.label_params)
        if self.labeller == "events":
            return label_by_events(seg, events, **self.label_params)
        return self.labeller(seg, events)

    def _flush(self, tid) -> list[str]:
        rows = self._buf.pop(tid, None)
        self._last_seen.pop(tid, None)
        if not rows:
            return []
        self.stats["tracks_ended"] += 1
        data = self._label(tid, rows)
        self._events = [e for e in self._events if e[0] != tid or e[1] > rows[-1]["t"]
                        + self.max_gap_s]
        if data is None or len(data.sequences) == 0:
            self.stats["tracks_without_sequence"] += 1
            return []
        rec = self.store.append(data.samples, data.sequences,
                                {"track_id": tid, "rate_hz": self.rate_hz,
                                 "model_version": self.version, "report": data.report})
        self.stats["records_written"] += 1
        return [rec]

    def data(self):
        """Everything stored so far as `LabelledData` (None when empty)."""
        return self.store.load(rate_hz=self.rate_hz)

    # -- retraining --------------------------------------------------------------------------
    def retrain(self, *, extra_metrics: Mapping[str, Any] | None = None) -> RetrainResult:
        """Train a new model from scratch on every stored sequence; save it as a new version.

        Metrics saved with the version: the training-set size, and -- when a previous version
        exists -- that version's pooled and mean per-bin AUROC on the sequences stored since it
        was trained (``prev_*``: what the robot actually achieved on new people).
        Raises ValueError when there are fewer than ``min_sequences`` sequences or one class.
        """
        data = self.data()
        if data is None or len(data.sequences) < self.min_sequences:
            n = 0 if data is None else len(data.sequences)
            raise ValueError(f"retrain needs at least {self.min_sequences} stored sequences; "
                             f"the store holds {n}")
        labels = data.sequences["label"].to_numpy()
        if len(np.unique(labels)) < 2:
            raise ValueError(f"retrain needs both classes; all {len(labels)} stored sequences "
                             f"have label {labels[0]}")
        metrics: dict[str, Any] = {}
        if self.bundle is not None:
            trained_on = int((self.bundle.metadata.get("training_data") or {})
                             .get("n_records", -1))
            new_ids = data.sequences.loc[data.sequences["record"] >= trained_on, "sequence_id"]
            if trained_on >= 0 and len(new_ids):
                new = data.subset(new_ids.to_numpy())
                metrics.update(self._score(self.bundle, new, prefix="prev_"))
                metrics["prev_version"] = self.version
        t0 = time.perf_counter()
        # the one fit recipe, cached on disk by the training data and parameters:
        # re-rendering a report, or the same store retrained again, loads the model instead
        # of training it anew; history samples (scored False) are fed but out of the loss
        est = fit_on(make_model(self.model_name, seed=self.seed, **self.model_params), data,
                     self.feature_set, cache=True)
        metrics["fit_seconds"] = float(getattr(est, "fit_seconds_", time.perf_counter() - t0))
        metrics["n_records"] = int(data.sequences["record"].max()) + 1
        if extra_metrics:
            metrics.update(dict(extra_metrics))
        version = (self._model_files()[-1][0] + 1) if self._model_files() else 1
        path = self.models_dir / f"v{version:04d}.model"
        summary = training_summary(data)
        summary["n_records"] = metrics["n_records"]
        bundle = ModelBundle(est, self.feature_set, self.rate_hz, self.social_radius_m,
                             self.max_gap_s, {"training_data": summary})
        save_model(bundle, path, model_name=self.model_name, metrics=metrics,
                   extra={"version": version})
        self._set_model(load_model(path, feature_set=self.feature_set), version)
        return RetrainResult(version, path, int(len(data.sequences)),
                             int(labels.sum()), metrics)

    @staticmethod
    def _score(bundle, data, prefix: str = "") -> dict:
        """Pooled AUROC, mean per-bin AUROC and AP of ``bundle`` on ``data`` (NaN if 1 class)."""
        pred = predictions_frame(data, bundle.predict_proba(data.samples))
        return {f"{prefix}n_sequences": int(len(data.sequences)),
                f"{prefix}n_positive": int(data.sequences["label"].sum()),
                f"{prefix}pooled_auroc": pooled_auroc(pred),
                f"{prefix}mean_bin_auroc": mean_bin_auroc(pred),
                f"{prefix}average_precision": average_precision(pred)}
