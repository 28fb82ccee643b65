"""intent.realdata: the study on the real places -- bins adapted to a place's range, the
transfer pairs, the days as consecutive time slices, the skip where the recordings are absent."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent import evaluate, study
from intent.study import realdata
from intent.config import SHARED_DATA_DIR


def _samples(d_pos, d_neg):
    d = np.r_[d_pos, d_neg]
    return pd.DataFrame({"x": d, "y": 0.0, "interacts": np.r_[np.ones(len(d_pos), int),
                                                               np.zeros(len(d_neg), int)],
                         "scored": True})


def test_paper_bins_kept_when_every_bin_has_both_classes():
    mids = [0.5, 0.9, 1.1, 1.5, 2.2, 2.7, 3.5]
    bins, note = realdata.adapt_bins(_samples(mids, mids))
    assert bins == evaluate.PAPER_BINS and "unchanged" in note


def test_bins_without_a_class_are_merged_with_their_neighbour():
    # no positive beyond 2.5 m (the last two bins); no negative below 0.75 m
    pos = [0.5, 0.9, 1.1, 1.5, 2.2]
    neg = [0.9, 1.1, 1.5, 2.2, 2.7, 3.5]
    bins, note = realdata.adapt_bins(_samples(pos, neg))
    assert bins == ((0.0, 1.0), (1.0, 1.25), (1.25, 2.0), (2.0, np.inf))
    assert "0-0.75 m + 0.75-1 m" in note and "4 bins instead of 7" in note
    # unscored (history) samples do not count
    s = _samples(pos + [3.5], neg)
    s.loc[len(pos), "scored"] = False
    assert realdata.adapt_bins(s)[0] == bins


class _Stub:
    def __init__(self, place):
        self.info = {"place": place}


def test_transfer_pairs():
    from intent import places

    door = places.get_place("zara_door")
    studies = {"zara_door": _Stub(door)}
    assert realdata.transfer_pairs(studies) == [("zara01_door", "zara02_door"),
                                                ("zara02_door", "zara01_door")]
    two = {"zara_door": _Stub(door), "eth_hotel_bench": _Stub(places.get_place("eth_hotel_bench"))}
    assert realdata.transfer_pairs(two) == [("zara_door", "eth_hotel_bench"),
                                           ("eth_hotel_bench", "zara_door")]
    # places sharing a recording are not a transfer: the first pooled place's parts are
    same = {"zara_door": _Stub(door), "zara01_door": _Stub(places.get_place("zara01_door"))}
    assert realdata.transfer_pairs(same) == realdata.transfer_pairs(studies)
    assert realdata.transfer_pairs({"zara01_door": same["zara01_door"]}) == []
    assert realdata.transfer_pairs({}) == []


def test_absent_recordings_skip_with_a_clear_message(tmp_path):
    msg = realdata.missing_data_message(tmp_path)
    assert "ucy_zara/zara01" in msg and "eth_hotel" in msg and str(tmp_path) in msg
    assert "INTENT_SHARED_DATA" in msg
    run = study.start("08-real-recordings", {"SEED": 0, "QUICK": True})
    assert realdata.study_places(run, data_dir=tmp_path) == {}
    assert run.notes == [msg]
    assert "note" in realdata.counts_table(tmp_path).columns
    h = realdata.headline({}, None, {}, msg)
    assert h["skipped"] == msg and h["places"] == {} and h["summary"] == {"skipped": msg}


@pytest.mark.skipif(not (SHARED_DATA_DIR / "ucy_zara" / "zara01" / "obsmat.txt").exists(),
                    reason="needs ../shared/data")
def test_place_days_are_consecutive_slices_recording_after_recording():
    sd, _ = realdata.place_data("zara_door")
    seqs = sd.labelled.sequences
    assert dict(seqs.groupby("recording")["day"].first()) == {"ucy_zara/zara01": 0,
                                                             "ucy_zara/zara02": 1}
    days = evaluate.day_groups(sd.labelled, 4).reindex(seqs["sequence_id"]).to_numpy()
    s = seqs.assign(group=days).sort_values(["day", "t_start"])
    assert (np.diff(s["group"].to_numpy()) >= 0).all()       # slices in recording/time order
    assert s.loc[s["recording"] == "ucy_zara/zara01", "group"].max() <= 1   # 63 of 157 first
    assert realdata.missing_data_message() is None


class _Run:
    def __init__(self, quick):
        self.params, self.notes = {"QUICK": quick}, []

    def note(self, text):
        self.notes.append(text)


def test_quick_mode_studies_the_quick_places_and_says_which_it_leaves():
    from intent.config import QUICK_PLACES

    names = ["edin_staircase", "students01_stand", "zara_door"]
    counts = pd.DataFrame({"status": "used"}, index=names)
    run = _Run(quick=True)
    kept = realdata._quick_places(run, names, counts)
    assert kept == [n for n in names if n in QUICK_PLACES] == ["edin_staircase",
                                                             "students01_stand"]
    assert counts.loc["zara_door", "status"].endswith("full run only (quick mode)")
    assert (counts.loc[kept, "status"] == "used").all()
    assert len(run.notes) == 1 and "zara_door only in the full run" in run.notes[0]
    # none of the quick places qualifies (other recordings): the first ones, noted
    run = _Run(quick=True)
    assert realdata._quick_places(run, ["a", "b", "c"], None) == ["a", "b"]
    assert "c only in the full run" in run.notes[0]
    # nothing to leave: no note
    run = _Run(quick=True)
    assert realdata._quick_places(run, ["students01_stand"], None) == ["students01_stand"]
    assert run.notes == []


def test_the_neighbour_rings_of_each_mode(monkeypatch):
    from intent import places
    from intent.study import realplaces

    asked = []

    def counts(place, steps_m):
        asked.append(tuple(steps_m))
        return pd.DataFrame({"step_m": [0.0, *steps_m], "positives": 1})

    monkeypatch.setattr(places, "neighbour_counts", counts)
    studies = {"zara_door": _Stub(places.get_place("zara_door"))}
    full = realplaces.neighbours_table(studies)
    quick = realplaces.neighbours_table(studies, quick=True)
    assert asked == [realplaces.NEIGHBOUR_STEPS_M, realplaces.QUICK_NEIGHBOUR_STEPS_M]
    assert [c for c in full.columns if "away" in c] == [
        "0.25 m away: least / median / most", "0.5 m away: least / median / most"]
    assert [c for c in quick.columns if "away" in c] == ["0.5 m away: least / median / most"]
