"""What the "your own recording" notebook (report 11) needs beyond the package's public calls:
its input (a shared recording at a place, the user's own, or a stand-in without ../shared),
the place's labelling rule, and a split of a recording by time."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import places as _places
from ..config import DEFAULT_RATE_HZ
from ..label import label_by_distance, label_by_events
from .realdata import missing_data_message

#: the stand-in place when ../shared is absent: the robot at the world origin facing +x, the
#: paper's 1 m / 5 s stay
STAND_IN_PLACE = {"name": "simulated_stand", "recording": "simulated", "origin_xy_m": [0.0, 0.0],
                  "heading_rad": 0.0, "world_right_handed": True, "rule": "dwell",
                  "radius_m": 1.0, "dwell_s": 5.0, "window_s": 10.0, "social_radius_m": 4.0,
                  "fps": 10.0, "reasoning": "a stand-in for the tutorial without ../shared"}


def tutorial_input(place_name: str, recording=None, fps=None, *, workdir, seed: int = 0):
    """``(raw file, place, frame rate, note)``: ``recording`` (a file of the user's) at
    ``place_name``; without one, the place's recording in ../shared/data; when that is absent,
    a simulated coffee recording written as a position-only CSV, at :data:`STAND_IN_PLACE`,
    with a ``note`` saying so (None otherwise)."""
    if recording is not None or not missing_data_message():
        place = _places.get_place(place_name)
        raw = Path(recording) if recording is not None else _places.obsmat_path(place)
        return raw, place, fps or _places.recording_fps(place), None
    from ..simulate import simulate

    sim = simulate("coffee", n_sequences=120, seed=seed)
    raw = Path(workdir) / "simulated_positions.csv"
    sim.tracks[["track_id", "t", "x", "y"]].to_csv(raw, index=False)
    note = (f"{missing_data_message()} A simulated coffee recording (positions only) stands in "
            f"for {place_name}'s: every step below runs on it.")
    return raw, _places.place_from_dict(STAND_IN_PLACE), None, note


def place_labels(seqs, tracks, place, rate_hz: float = DEFAULT_RATE_HZ):
    """The place's rule on the sequences (as :func:`intent.places.load_place`): a door
    (``track_end_within``) labels by the events at the track ends within its radius, a stand
    (``dwell``) by the stay."""
    if place.rule == "track_end_within":
        events = _places.track_end_events(tracks, place.radius_m,
                                          fragment_gap_s=place.fragment_gap_s,
                                          fragment_radius_m=place.fragment_radius_m)
        return label_by_events(seqs, events, window_s=place.window_s,
                               max_delay_s=1.0 / rate_hz + 1e-6, source=f"place {place.name}")
    return label_by_distance(seqs, radius_m=place.radius_m, dwell_s=place.dwell_s,
                             window_s=place.window_s, source=f"place {place.name}")


def split_by_time(data, share: float = 0.6) -> tuple:
    """``(earlier, later)`` :class:`intent.LabelledData`: the sequences that start in the first
    ``share`` of the span of the sequences' start times, and the rest (a robot trains on the
    people it met before and meets new ones). Refuses a split that leaves either side without
    both an interacting person and a passer-by."""
    if not 0 < share < 1:
        raise ValueError(f"share must lie in (0, 1); got {share!r}")
    seqs = data.sequences
    t0, t1 = float(seqs["t_start"].min()), float(seqs["t_start"].max())
    cut = t0 + share * (t1 - t0)
    early = seqs["t_start"].to_numpy(float) <= cut
    ids = seqs["sequence_id"].to_numpy()
    for side, mask in (("earlier", early), ("later", ~early)):
        labels = set(np.unique(seqs["label"].to_numpy()[mask]))
        if labels != {0, 1}:
            raise ValueError(f"split_by_time: the {side} {mask.sum()} sequences hold "
                             f"{'no' if not labels else 'one class of'} people only; move "
                             f"share (now {share:g}) or use a longer recording")
    return data.subset(ids[early]), data.subset(ids[~early])


__all__ = ["STAND_IN_PLACE", "tutorial_input", "place_labels", "split_by_time"]
