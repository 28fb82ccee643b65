"""DATA strings -> labelled data: recordings with and without sidecars."""
import json

import pandas as pd
import pytest

import intent
from conftest import passer, walker


@pytest.fixture
def recording(tmp_path):
    tracks = pd.concat([walker(track_id=1), passer(track_id=2, t0=2.0)])
    return intent.write_tracks(tracks, tmp_path / "hall.csv")


def test_recording_without_events_is_labelled_by_distance(recording):
    ds = intent.load_dataset(str(recording))
    assert not ds.simulated and ds.simulation is None and ds.name == "hall"
    assert ds.data.sequences.set_index("track_id")["label"].to_dict() == {1: 1, 2: 0}
    assert "distance heuristic" in ds.data.source
    assert ds.data.report["rows_in"] == len(ds.tracks)


def test_events_sidecar_switches_to_event_labels(recording):
    pd.DataFrame({"track_id": [2], "t": [5.0]}).to_csv(
        recording.with_name("hall.events.csv"), index=False)
    ds = intent.load_dataset(str(recording))
    assert ds.data.sequences.set_index("track_id")["label"].to_dict() == {1: 0, 2: 1}
    assert "events" in ds.data.source


def test_kinect_recording_needs_the_sensor_pose_sidecar(tmp_path):
    path = tmp_path / "k.json"
    path.write_text(json.dumps({"frames": []}))
    with pytest.raises(FileNotFoundError, match=r"k.sensor.json.*height_m"):
        intent.load_dataset(str(path))


def test_unknown_data_names_the_choices():
    with pytest.raises(FileNotFoundError, match="neither a simulator scenario .coffee, waiter, info."):
        intent.load_dataset("cofee")
