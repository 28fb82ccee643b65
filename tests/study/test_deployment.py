"""Report 07's package side (intent.study.deployment): sizes, the day split, the labeller rule, the
crowded waiter scene and the SSL loop's shared store, with real numbers."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from intent.study import deployment as deploy
from intent.dataset import load_dataset
from intent.online import SequenceStore, engagement_summary


def test_settings_caps_quick_sizes_and_keeps_full_ones():
    full = deploy.settings(False, n_sequences=None, max_epochs=100, n_ssl_runs=3)
    assert full == {"n_sequences": None, "max_epochs": 100, "n_ssl_runs": 3}
    q = deploy.settings(True, n_sequences=None, max_epochs=100, n_ssl_runs=3, n_ssl_days=None)
    assert q == {"n_sequences": 100, "max_epochs": 4, "n_ssl_runs": 2, "n_ssl_days": 4}
    # the quick run's own data sizes: report 07 reads what reports 00 and 06 built
    from intent.config import QUICK_N_SEQUENCES
    assert deploy.settings(True, n_sequences=None, waiter_sequences=None) == {
        "n_sequences": QUICK_N_SEQUENCES["coffee"], "waiter_sequences": QUICK_N_SEQUENCES["waiter"]}
    # a smaller value given by papermill survives the quick cap
    assert deploy.settings(True, n_ssl_runs=1)["n_ssl_runs"] == 1
    with pytest.raises(ValueError, match="unknown report-07 size"):
        deploy.settings(True, n_epochs=3)


@pytest.fixture(scope="module")
def coffee():
    return load_dataset("coffee", seed=0, n_sequences=200)


@pytest.mark.slow
def test_split_days_first_half_trains_rest_replays(coffee):
    train, later, td, ld = deploy.split_days(coffee.data)
    days = sorted(coffee.data.sequences["day"].unique())
    assert td == days[: len(days) // 2] and ld == days[len(days) // 2:]
    assert set(train.sequences["day"]) == set(td) and set(later.sequences["day"]) == set(ld)
    assert len(train.sequences) + len(later.sequences) == len(coffee.data.sequences)
    # one day only: train and replay on the same data, said by equal day lists
    one = coffee.data.subset(coffee.data.sequences.loc[coffee.data.sequences["day"] == days[0],
                                                       "sequence_id"].to_numpy())
    a, b, d1, d2 = deploy.split_days(one)
    assert a is b and d1 == d2 == [days[0]]


@pytest.mark.slow
def test_ssl_labeller_rule(coffee):
    assert deploy.ssl_labeller(coffee) == "distance"
    info = load_dataset("info", seed=0)
    lab = deploy.ssl_labeller(info)
    assert callable(lab)
    from intent.segment import segment

    tid = info.data.sequences["track_id"].iloc[0]
    seg = segment(info.tracks[info.tracks["track_id"] == tid])
    out = lab(seg, pd.DataFrame(columns=["track_id", "t"]))
    want = info.data.sequences[info.data.sequences["track_id"] == tid]["label"].max()
    assert out.sequences["label"].max() == want      # the simulator's own signal


@pytest.mark.slow
def test_ssl_runs_share_the_store_and_match_a_single_run(tmp_path, coffee):
    tracks = deploy.ssl_tracks(coffee.tracks, 3)
    assert sorted(tracks["day"].unique()) == sorted(coffee.tracks["day"].unique())[:3]
    kw = dict(labeller="distance", model_params={"max_epochs": 2}, min_sequences=10)
    runs = deploy.ssl_runs(tracks, tmp_path / "shared", seeds=(0, 1), **kw)
    assert list(runs["run"]) == [0, 0, 0, 1, 1, 1] and list(runs["day"][:3]) == [0, 1, 2]
    # labelled and stored once, one model folder per seed
    assert (tmp_path / "shared" / "models-seed0").is_dir()
    assert len(list((tmp_path / "shared" / "models-seed1").glob("v*.model"))) == 3
    n_rec = len(list((tmp_path / "shared" / "sequences").glob("*.seq")))
    assert 0 < n_rec <= runs["n_sequences"].iloc[2]       # one record a track, written once
    # seed 1 alone in its own store gives the same numbers
    from intent.study.deployment import ssl_over_days

    alone = ssl_over_days(tracks, tmp_path / "alone", seed=1, **kw)
    r1 = runs[runs["run"] == 1].reset_index(drop=True)
    np.testing.assert_allclose(r1["mean_bin_auroc_on_day"], alone["mean_bin_auroc_on_day"])
    np.testing.assert_array_equal(r1["n_sequences"], alone["n_sequences"])
    assert r1["mean_bin_auroc_on_day"].iloc[0] == 0.5          # day 0: no model
    assert not SequenceStore._parsed or all(
        not k[0].startswith(str(tmp_path / "shared")) for k in SequenceStore._parsed)
    spread = deploy.ssl_spread(runs)
    assert list(spread["runs"]) == [2, 2, 2]
    assert (spread["min"] <= spread["median"]).all() and (spread["median"] <= spread["max"]).all()


def test_crowded_waiter_has_three_people_at_once_and_the_choice_rule():
    data, tracks = deploy.crowded_waiter(0, 60)
    inside = tracks[np.hypot(tracks["x"], tracks["y"]) <= 4.0]
    together = inside.groupby(inside["t"].round(1))["track_id"].nunique().max()
    assert together >= 3 and len(data.sequences) == 60
    fr = pd.DataFrame({"t": [1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0],
                       "track_id": ["a", "b", "c", "a", "b", "c", "d"],
                       "probability": [0.9, 0.2, 0.1, 0.9, 0.95, 0.91, 0.1],
                       "distance_m": [1.0, 2.0, 3.0, 0.8, 1.5, 2.5, 3.5]})
    ev = pd.DataFrame({"t": [1.0, 2.0], "kind": ["engage", "engage"], "track_id": ["a", "a"],
                       "probability": [0.9, 0.9], "distance_m": [1.0, 0.8],
                       "reason": ["closest_above_threshold"] * 2})
    pick = deploy.choose_crowded_engagement(fr, ev, 0.9)
    assert pick["t"] == 2.0 and pick["n_tracked"] == 4
    assert pick["others_above"] == "b p=0.95 at 1.5 m; c p=0.91 at 2.5 m"
    with pytest.raises(ValueError, match="at least 5 people"):
        deploy.choose_crowded_engagement(fr, ev, 0.9, min_people=5)


def test_engagement_after_the_interaction_is_counted_apart():
    seqs = pd.DataFrame({"sequence_id": [0], "track_id": [1], "t_start": [0.0],
                         "t_end": [8.0], "t_interaction": [8.0], "label": [1]})
    ev = pd.DataFrame({"t": [5.0, 20.0, 30.0], "kind": "engage", "track_id": [1, 1, 7]})
    s = engagement_summary(ev, seqs)
    # 20 s: person 1 still at the machine after their interaction; 30 s: nobody's sequence
    assert s["unmatched_engagements"] == 2 and s["engaged_after_interaction"] == 1
    assert s["anticipated"] == 1 and s["n_engagements"] == 3
    # the interaction before the scored window is found among ``earlier`` sequences
    s2 = engagement_summary(ev[ev["t"] > 10], seqs.iloc[:0], earlier=seqs)
    assert s2["unmatched_engagements"] == 2 and s2["engaged_after_interaction"] == 1
    assert engagement_summary(ev[ev["t"] > 10], seqs.iloc[:0])["engaged_after_interaction"] == 0


@pytest.mark.slow
def test_ingest_batch_stores_the_sequences_ingest_stores(tmp_path, coffee):
    from intent.online import SelfSupervisedCollector

    days = sorted(coffee.tracks["day"].unique())[:2]
    tr = coffee.tracks[coffee.tracks["day"].isin(days)]
    one, many = (SelfSupervisedCollector(tmp_path / n, "distance") for n in ("batch", "each"))
    for d in days:
        one.ingest_batch(tr[tr["day"] == d])
        many.ingest(tr[tr["day"] == d])
    assert one.stats["records_written"] == 2                      # one record a day
    assert many.stats["records_written"] == one.stats["tracks_ended"] == tr["track_id"].nunique()
    a, b = many.data(), one.data()
    drop = ["record", "record_id"]
    pd.testing.assert_frame_equal(a.samples.drop(columns=drop),
                                  b.samples.drop(columns=drop)[a.samples.columns.drop(drop)])
    pd.testing.assert_frame_equal(a.sequences.drop(columns=drop),
                                  b.sequences.drop(columns=drop)[a.sequences.columns.drop(drop)])
    assert len(a.sequences) == 41 and int(a.sequences["label"].sum()) == 4


@pytest.mark.slow
def test_report_07_tables_have_named_columns_and_window_times(coffee):
    """Report 07's tables name every column and give times from the window's start (no dict,
    Series footer or clock times like 36026.601695)."""
    from intent.online import ReactionPolicy
    from intent.study import deployment_tables as tables

    cfg = deploy.settings(True, n_sequences=None, max_epochs=100)
    st = tables.settings_table(cfg, coffee)
    assert st.loc["coffee sequences", "value"] == 100 and st.loc["LSTM epoch bound", "value"] == 4
    assert st.loc["sequences (positive)", "value"].startswith("200 (")
    att = pd.DataFrame({"t": [36026.601695, 36031.4], "kind": ["engage", "release"],
                        "track_id": [4, 4], "probability": [0.938202, 0.0],
                        "distance_m": [1.245212, 1.430874], "reason": ["a", "b"],
                        "n_tracked": [1, 2], "others_above": ["", ""]})
    view = tables.attention_view(att, t0=36020.0)
    assert view["t from window start (s)"].tolist() == [6.6, 11.4]
    assert view["distance (m)"].tolist() == [1.25, 1.43] and "t" not in view
    summary = {"n_engagements": 2, "precision": 1.0, "mean_advance_s": 2.9671128998161294,
               "recall": float("nan")}
    sc = {"policy": ReactionPolicy(threshold=0.9), "t0": 10.0, "t1": 40.0, "summary": summary,
          "window": pd.DataFrame({"track_id": [1, 1, 2]}), "note": "one outside"}
    tab = tables.scene_summary_table(sc, {"most people tracked at once": 3})
    assert tab.loc["window", "value"] == "30 s" and tab.loc["people in the window", "value"] == 2
    assert tab.loc["mean advance time of the anticipated (s)", "value"] == 2.967
    assert tab.loc["recall (interactions engaged at or before their start)", "value"] == "n/a"
    assert tab.loc["note", "value"] == "one outside" and tab.loc["most people tracked at once", "value"] == 3
    auc = tables.auroc_table(pd.Series({"baseline": 0.7612}, name="AUROC, ENGAGED above DISENGAGED"))
    assert list(auc.columns) == ["AUROC, ENGAGED above DISENGAGED"] and auc.iloc[0, 0] == 0.761
