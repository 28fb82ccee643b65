"""One entry point from a ``DATA`` string (notebook parameter, CLI argument) to labelled data.

``DATA`` is either a simulator scenario name (``"coffee"``, ``"waiter"``, ``"info"``) or the
path of a recording (``.csv`` / ``.parquet`` track table, or Azure Kinect ``.json``).

A recording may carry a ``person`` column (who is who, e.g. from re-identification): it passes
through to the sequences, and folds and bootstrap intervals then group by person.

Sidecar files next to a recording ``rec.<ext>``, all optional:

* ``rec.events.csv``: interaction moments (``track_id, t``) -> :func:`intent.label_by_events`;
  without it the paper's distance heuristic labels the data.
* ``rec.sensor.json``: the :class:`intent.SensorPose` of a Kinect recording, e.g.
  ``{"height_m": 1.3, "pitch_rad": 0.0}`` (required for ``.json`` unless passed in code).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .config import DEFAULT_RATE_HZ, SCENARIOS, is_scenario
from .label import LabelledData, label_by_distance, label_by_events
from .load import read_events, read_tracks
from .schema import SensorPose
from .segment import segment
from .simulate import scenario_noise, simulate



@dataclass
class Dataset:
    """Labelled data plus what is known about where it came from.

    ``simulation`` is the :class:`intent.Simulation` when the data are simulated (it holds the
    ground truth ``truth`` for auditing the labels), else None. ``tracks`` is the raw track
    table before segmentation.
    """

    name: str
    data: LabelledData
    tracks: pd.DataFrame
    simulated: bool
    simulation: object | None = None
    path: Path | None = None

    @property
    def description(self) -> str:
        return self.data.source


def read_sensor_pose(path) -> SensorPose:
    """The :class:`intent.SensorPose` in a ``rec.sensor.json`` sidecar (``height_m``,
    ``pitch_rad``, optional ``x_m, y_m, yaw_rad``; metres, radians); a file that is not such
    an object raises ValueError naming it and the keys."""
    path = Path(path)
    keys = "height_m, pitch_rad (and optionally x_m, y_m, yaw_rad)"
    try:
        doc = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not JSON ({exc}); write e.g. "
                         '{"height_m": 1.3, "pitch_rad": 0.0}') from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: a {type(doc).__name__}, not an object with {keys}")
    try:
        return SensorPose(**doc)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}; the sensor pose has keys {keys}") from None


def attach_person(data: LabelledData, person_of_track: pd.Series) -> LabelledData:
    """Add the ``person`` column (who is who, e.g. the simulator's ``person_id``) to the samples
    and sequences of ``data``, from a track_id -> person mapping. Folds can then group by person
    and bootstrap intervals resample persons (:func:`intent.evaluate.fold_assignment`). Tracks
    missing from the mapping are their own person (counted in the report)."""
    seqs = data.sequences
    person = seqs["track_id"].map(person_of_track)
    missing = person.isna()
    person = person.astype(object).where(~missing, "track-" + seqs["track_id"].astype(str))
    data.sequences = seqs.assign(person=person.astype(str).to_numpy())
    data.samples = data.samples.assign(person=data.samples["sequence_id"].map(
        data.sequences.set_index("sequence_id")["person"]).to_numpy())
    data.report["persons"] = int(data.sequences["person"].nunique())
    data.report["sequences_without_person"] = int(missing.sum())
    return data


def sidecar_path(path, suffix: str) -> Path:
    """The sidecar ``rec<suffix>`` (``.events.csv``, ``.sensor.json``) next to the recording
    ``rec.<ext>``."""
    path = Path(path)
    return path.with_name(path.name[: -len(path.suffix)] + suffix)


def label_simulation(sim, rate_hz: float = DEFAULT_RATE_HZ, **kw) -> LabelledData:
    """Segment and self-label a :class:`intent.simulate.Simulation`'s tracks the way the
    scenario's robot would.

    coffee: :func:`intent.label_by_distance` (1 m / 5 s / 10 s); waiter and info:
    :func:`intent.label_by_events` with the simulation's ``events``. ``rate_hz`` is the sample
    rate of the sequences (Hz); ``social_radius_m``, ``max_gap_s``, ``min_duration_s`` go to
    :func:`intent.segment`, everything else to the labeller. Returns
    :class:`intent.LabelledData` with ``.source`` naming the simulation.
    """
    seg_kw = {k: kw.pop(k) for k in ("social_radius_m", "max_gap_s", "min_duration_s")
              if k in kw}
    seqs = segment(sim.tracks, rate_hz=rate_hz, **seg_kw)
    if sim.scenario == "coffee":
        data = label_by_distance(seqs, **kw)
    else:
        data = label_by_events(seqs, sim.events, **kw)
    data.source = sim.source
    return data


def load_dataset(data: str, *, seed: int = 0, n_sequences: int | None = None,
                 rate_hz: float = DEFAULT_RATE_HZ, sensor_pose: SensorPose | None = None,
                 worlds: dict | None = None, **label_kw) -> Dataset:
    """Resolve ``data`` (a scenario name or a recording path) to a :class:`Dataset`.

    Scenarios are simulated with ``seed`` and ``n_sequences`` (None = the paper's size) and
    labelled by their own signal; recordings are read, segmented at ``rate_hz`` and labelled by
    events (when a ``.events.csv`` sidecar exists) or by the distance heuristic.
    ``worlds``: scenarios only, the simulated world (``{"coffee": CoffeeWorld, "waiter": ...,
    "info": ..., "tracker": TrackerNoise}``, as :func:`intent.simulate.assumptions.worlds_with`
    builds it; default the simulator's defaults); the robots' tracker follows
    :func:`intent.simulate.scenario_noise`.
    """
    if worlds is not None and not is_scenario(data):
        raise ValueError(f"worlds= sets a simulated world; {data!r} is a recording, not one of "
                         f"the scenarios ({', '.join(SCENARIOS)})")
    if is_scenario(data):
        world = noise = None
        if worlds is not None:
            world = worlds.get(str(data))
            noise = scenario_noise(str(data), worlds.get("tracker"))
        sim = simulate(str(data), seed=seed, n_sequences=n_sequences, world=world, noise=noise)
        labelled = attach_person(label_simulation(sim, rate_hz=rate_hz, **label_kw),
                                 sim.truth.set_index("track_id")["person_id"])
        return Dataset(str(data), labelled, sim.tracks, True, sim)
    path = Path(data)
    if not path.exists():
        raise FileNotFoundError(
            f"DATA={data!r} is neither a simulator scenario ({', '.join(SCENARIOS)}) nor an "
            "existing recording file (.csv, .parquet, or Azure Kinect .json)")
    if path.suffix.lower() == ".json" and sensor_pose is None:
        side = sidecar_path(path, ".sensor.json")
        if not side.exists():
            raise FileNotFoundError(
                f"{path}: a Kinect recording needs the sensor's pose: write {side.name} next to "
                'it, e.g. {"height_m": 1.3, "pitch_rad": 0.0}, or pass sensor_pose=')
        sensor_pose = read_sensor_pose(side)
    tracks = read_tracks(path, sensor_pose=sensor_pose)
    seqs = segment(tracks, rate_hz=rate_hz)
    events_path = sidecar_path(path, ".events.csv")
    source = f"recording {path.name}"
    if events_path.exists():
        events = read_events(events_path, tracks)
        labelled = label_by_events(seqs, events, source=source + f" (events: {events_path.name})",
                                   **label_kw)
        labelled.report.update(events.attrs["events_report"])
    else:
        labelled = label_by_distance(seqs, source=source + " (distance heuristic labels)",
                                     **label_kw)
    labelled.report = {**tracks.attrs.get("load_report", {}), **labelled.report}
    return Dataset(path.stem, labelled, tracks, False, None, path)


__all__ = ["Dataset", "load_dataset", "attach_person", "label_simulation", "sidecar_path",
           "read_sensor_pose"]
