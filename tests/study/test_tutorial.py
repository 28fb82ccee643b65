"""The tutorial's steps (report 11): its input with and without ../shared, the place's rule,
the split by time."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import intent
from intent import places
from intent.study import tutorial

from evaluate.synthetic import labelled_data


@pytest.mark.slow
def test_without_shared_data_a_simulated_recording_stands_in(tmp_path, monkeypatch):
    monkeypatch.setattr(tutorial, "missing_data_message", lambda: "the recordings are absent.")
    raw, place, fps, note = tutorial.tutorial_input("students01_stand", workdir=tmp_path)
    assert raw.suffix == ".csv" and place.name == "simulated_stand" and fps is None
    assert "stands in for students01_stand" in note
    tracks = intent.to_robot_frame(intent.read_trajectories(raw), robot_xy=place.origin_xy_m,
                                   robot_yaw_rad=place.heading_rad)
    data = tutorial.place_labels(intent.segment(tracks, social_radius_m=place.visible_radius_m),
                                 tracks, place)
    assert set(data.sequences["label"]) == {0, 1}
    # with a recording of the user's, that file at the named place, and no note
    raw2, place2, fps2, note2 = tutorial.tutorial_input("zara01_door", recording=raw, fps=12.0,
                                                        workdir=tmp_path)
    assert (raw2, place2.name, fps2, note2) == (raw, "zara01_door", 12.0, None)


def test_a_door_labels_by_its_track_ends_and_a_stand_by_the_stay():
    t = np.arange(0, 6.0, 0.4)
    walk_in = pd.DataFrame({"track_id": 1, "t": t, "x": 6.0 - t, "y": 0.0})      # ends at 0 m
    stay = pd.DataFrame({"track_id": 2, "t": 20 + np.arange(0, 8.0, 0.4), "x": 0.5, "y": 0.5})
    tracks = pd.concat([walk_in, stay], ignore_index=True)
    seqs = intent.segment(tracks, social_radius_m=8.0)
    door = places.place_from_dict({"name": "d", "recording": "r", "origin_xy_m": [0, 0],
                                   "heading_rad": 0, "world_right_handed": True,
                                   "rule": "track_end_within", "radius_m": 1.0,
                                   "social_radius_m": 4.0, "reasoning": "x"})
    stand = places.place_from_dict({**tutorial.STAND_IN_PLACE})
    by_door = tutorial.place_labels(seqs, tracks, door).sequences.set_index("track_id")["label"]
    by_stand = tutorial.place_labels(seqs, tracks, stand).sequences.set_index("track_id")["label"]
    assert by_door.to_dict() == {1: 1, 2: 1}          # both tracks end within 1 m
    assert by_stand.to_dict() == {1: 0, 2: 1}         # only the second stays 5 s


def test_split_by_time_keeps_both_classes_on_each_side():
    data = labelled_data(n_seq=60, seed=1)
    earlier, later = tutorial.split_by_time(data, 0.6)
    assert earlier.sequences["t_start"].max() < later.sequences["t_start"].min()
    assert len(earlier.sequences) + len(later.sequences) == 60
    with pytest.raises(ValueError, match="share must lie in"):
        tutorial.split_by_time(data, 1.0)
    one = data.subset(data.sequences.loc[data.sequences["label"] == 0, "sequence_id"])
    with pytest.raises(ValueError, match="one class of people only"):
        tutorial.split_by_time(one, 0.5)
