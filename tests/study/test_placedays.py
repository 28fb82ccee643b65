"""A robot arriving at a new place, day by day: the slices in time order with every person on
one side, the days table's paired comparison with the best control of the test days, and the
closing sentences with what data would close a gap."""
from __future__ import annotations

import numpy as np
import pytest

from intent import evaluate as ev
from intent.study import meeting, placedays

from evaluate.synthetic import labelled_data


def _with_persons(data, per_person: int = 2):
    ids = np.sort(data.sequences["sequence_id"].unique())
    who = {s: f"p{i // per_person}" for i, s in enumerate(ids)}
    for df in (data.samples, data.sequences):
        df["person"] = df["sequence_id"].map(who)
    return data


def test_each_person_lies_in_the_slice_of_their_first_sequence():
    data = _with_persons(labelled_data(n_seq=40, seed=1, kind="approach"))
    day = placedays.person_days(data, 5)
    seqs = data.sequences.set_index("sequence_id")
    per = day.groupby(seqs["person"].reindex(day.index).to_numpy())
    assert (per.nunique() == 1).all()                     # nobody on both sides
    plain = ev.day_groups(data, 5)
    first = plain.groupby(seqs["person"].reindex(plain.index).to_numpy()).min()
    assert (per.first() == first).all() and set(day) <= set(range(5))
    # slices follow time: a later slice never starts before an earlier one's first person
    t0 = seqs["t_start"].reindex(day.index).groupby(day.to_numpy()).min()
    assert t0.is_monotonic_increasing


def test_the_data_that_would_clear_an_interval():
    # half width 0.07 at a difference of 0.05 with 20 people: 20 * (0.07 / 0.05)^2 = 39.2
    assert placedays.needed_people(0.05, [-0.02, 0.12], 20) == 40
    assert placedays.needed_people(0.0, [-0.05, 0.05], 20) is None
    assert placedays.needed_people(-0.03, [-0.1, 0.04], 20) is None
    assert placedays.needed_people(0.05, None, 20) is None


def _pooled(inplace_diff, inplace_iv):
    lab = np.array([1] * 12 + [0] * 30)
    maxima = {"heading": {"label": lab, "unit": np.arange(42), "max": np.zeros(42)}}
    rows = [{"predictor": "hgb_fa_2s from the other places", "kind": "anticipator",
             "per_place": {"p": {"difference": -0.08, "interval": [-0.12, -0.03],
                                 "vs": "heading"}}},
            {"predictor": "hgb_fa_2s", "kind": "anticipator (in place)",
             "per_place": {"p": {"difference": inplace_diff, "interval": inplace_iv,
                                 "vs": "heading"}}}]
    return ({"places": ["p"], "rows": rows},
            {"p": {"measurement": {"maxima": maxima}}})


@pytest.mark.parametrize("diff, iv, says", [
    (0.06, [0.01, 0.11], "the place's own recordings close the gap"),
    (0.02, [-0.03, 0.07], "about 75 interacting people in the 2 s windows (here 12)"),
    (-0.01, [-0.06, 0.04], "cues the predictor does not have are needed")])
def test_the_closing_sentence_follows_the_interval(diff, iv, says):
    import pandas as pd
    pooled, measured = _pooled(diff, iv)
    lines = placedays.closing_lines(pooled, pd.DataFrame({"note": ["none"]}), measured,
                                    n_folds=5)
    assert len(lines) == 1 and "-0.080 [-0.120, -0.030] against heading" in lines[0]
    assert "on 4 in 5 of the place's people" in lines[0] and says in lines[0]


def test_no_place_says_so():
    import pandas as pd
    assert "No place" in placedays.closing_lines({"places": [], "rows": []},
                                                 pd.DataFrame(), {}, n_folds=5)[0]


def test_the_days_table_pairs_each_day_with_the_best_control_of_the_test_days(monkeypatch):
    """An oracle retrained after 2 days beats the test days' best control (interval above 0)
    and random scores do not; the control row itself has no difference. (The forecasts rank
    these synthetic walkers perfectly, so the rivals are the two that do not: against a
    perfect rival the oracle's difference is 0 and the rule fails, as it must.)"""
    from intent.study import realmeeting

    data = _with_persons(labelled_data(n_seq=80, seed=2, kind="approach", min_len=60,
                                       max_len=90), per_person=1)
    base = ev.predictions_frame(data, np.zeros(len(data.samples)))
    oracle = base.assign(proba=data.samples["interacts"].to_numpy(float) * 0.5 + 0.25)
    noise = base.assign(proba=np.random.default_rng(0).random(len(base)))
    preds = {placedays.day_name("oracle", "fa", False, 2): oracle,
             placedays.day_name("noise", "fa", True, 0): noise}
    m = meeting.measure(data, preds, place="p", source="simulated", setting="days", n_boot=0,
                        n_folds=3, horizons=(2.0,))
    days = {"p": {"measurement": m, "collected": {0: {"interacting": 0, "people": 0},
                                                  2: {"interacting": 9, "people": 30}}}}
    t = placedays.days_table(days, n_boot=200, seed=0).loc["p"]
    o = t.loc[placedays.day_name("oracle", "fa", False, 2)]
    n = t.loc[placedays.day_name("noise", "fa", True, 0)]
    assert o["days here"] == 2 and o["interacting collected"] == 9 and o["enough"]
    assert o["vs"] == "cv_min_distance" and o["difference"] == 0 and o["above 0"] is False
    monkeypatch.setattr(realmeeting, "RIVALS", ("elapsed", "closest_fixed"))
    t = placedays.days_table(days, n_boot=200, seed=0).loc["p"]
    o = t.loc[placedays.day_name("oracle", "fa", False, 2)]
    n = t.loc[placedays.day_name("noise", "fa", True, 0)]
    assert o["vs"] in ("elapsed", "closest_fixed") and o["difference"] > 0
    assert o["above 0"] is True and n["above 0"] is False and n["difference"] < 0
    assert np.isnan(t.loc[o["vs"], "difference"])
