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


def test_a_person_lies_in_the_slice_of_their_first_sequence():
    """Five sequences in time order, one slice each; person a is seen in the first slice and
    again in the last: every sequence of a's is in slice 0 for the split, whatever its own."""
    data = labelled_data(n_seq=5, seed=1, kind="approach")
    ids = data.sequences.sort_values("t_start")["sequence_id"].to_numpy()
    who = dict(zip(ids, ["a", "b", "c", "d", "a"]))
    for df in (data.samples, data.sequences):
        df["person"] = df["sequence_id"].map(who)
    day = placedays.person_days(data, 5)
    assert day[ids[4]] == 0 and ev.day_groups(data, 5)[ids[4]] == 4
    assert [int(day[i]) for i in ids[:4]] == [0, 1, 2, 3]


def test_the_days_split_keeps_the_test_people_out_of_every_training_day():
    """The test people (first seen in the last two slices) are scored on all of their
    sequences; after d days only sequences recorded in the first d slices train; a person
    first seen before the test days whose later sequence falls in them is left out of both
    sides, and counted."""
    data = _with_persons(labelled_data(n_seq=60, seed=1, kind="approach"), per_person=1)
    ids = data.sequences.sort_values("t_start")["sequence_id"].to_numpy()
    data.sequences.loc[data.sequences["sequence_id"] == ids[-1], "person"] = "p0"
    data.samples.loc[data.samples["sequence_id"] == ids[-1], "person"] = "p0"
    test, have, unused = placedays.day_splits(data, 3, 2)
    own = ev.day_groups(data, 5)
    person = data.sequences.set_index("sequence_id")["person"]
    assert unused == 1 and ids[-1] not in set(test)
    assert not set(person[test]) & set(person[have[-1]])
    assert len(have) == 4 and len(have[0]) == 0
    for d, got in enumerate(have):
        assert (own[got] < d).all() and set(got) == set(own.index[own < d])
    assert set(own[test]) <= {3, 4}


def test_days_at_place_trains_on_the_collected_days_and_scores_the_test_days(monkeypatch):
    """What each retrained anticipator is fitted on and scored on: the test days' people
    only ever on the scored side; the days grow; from elsewhere the other place's data."""
    from types import SimpleNamespace

    a = _with_persons(labelled_data(n_seq=50, seed=1, kind="approach"), per_person=1)
    b = _with_persons(labelled_data(n_seq=40, seed=2, kind="approach"), per_person=1)
    calls = []

    def fake_fit_predict(model, train, test, fs, *, seed=0):
        calls.append((model, fs, train, test))
        return ev.predictions_frame(test, np.zeros(len(test.samples)))

    monkeypatch.setattr(placedays.ev, "fit_predict", fake_fit_predict)
    run = SimpleNamespace(model=lambda m: m, setting={"n_boot": 0, "n_folds": 2}.get)
    measured = {p: {"data": SimpleNamespace(labelled=d)} for p, d in (("a", a), ("b", b))}
    out = placedays.days_at_place(run, measured, [("b", "a"), ("a", "b")], seed=0)
    test_ids, have, _ = placedays.day_splits(a, 3, 2)
    mine = [c for c in calls if set(c[3].sequences["sequence_id"]) == set(test_ids)]
    # per place: day 0 from elsewhere only, then 3 days x the 3 models
    assert len(mine) == 1 + 3 * 3
    test_people = set(a.sequences.set_index("sequence_id")["person"][test_ids])
    for model, fs, train, test in mine:
        here = train.sequences[train.sequences["part"] == "a"]
        assert not test_people & set(here["person"])
        assert set(here["part_sequence_id"]) <= set(have[-1])
    pooled = [c for c in mine if (c[2].sequences["part"] == "b").any()]
    assert {c[1] for c in pooled} == {"fa"}            # from elsewhere: the cues only
    names = {r["predictor"] for r in out["a"]["measurement"]["records"]}
    assert placedays.day_name("hgb", "fa", True, 0) in names
    assert placedays.day_name("hgb", "f3a", False, 3) in names
    assert [out["a"]["collected"][d]["people"] for d in range(4)] == \
        [len(set(a.sequences.set_index("sequence_id")["person"][h])) for h in have]


def test_the_data_that_would_clear_an_interval():
    # the lower end 0.07 below a difference of 0.05 with 20 people: 20 * (0.07 / 0.05)^2 = 39.2
    assert placedays.needed_people(0.05, [-0.02, 0.12], 20) == 40
    # an interval that reaches further up does not matter, only its lower end: (0.03/0.02)^2
    assert placedays.needed_people(0.02, [-0.01, 0.20], 10) == 23
    assert placedays.needed_people(0.0, [-0.05, 0.05], 20) is None
    assert placedays.needed_people(-0.03, [-0.1, 0.04], 20) is None
    assert placedays.needed_people(0.05, None, 20) is None


def _pooled(inplace_diff, inplace_iv):
    lab = np.array([1] * 12 + [0] * 30)
    maxima = {"heading": {"label": lab, "unit": np.arange(42), "max": np.zeros(42)}}
    rows = [{"predictor": "hgb_fa_2s from the other places", "kind": "anticipator",
             "per_place": {"p": {"difference": -0.08, "interval": [-0.12, -0.03],
                                 "vs": "heading"}}},
            {"predictor": "lstm_fa_2s from the other places", "kind": "anticipator",
             "per_place": {"p": {"difference": +0.30, "interval": [0.2, 0.4],
                                 "vs": "heading"}}},
            {"predictor": "hgb_f3a_2s", "kind": "anticipator (in place)",
             "per_place": {"p": {"difference": inplace_diff, "interval": inplace_iv,
                                 "vs": "heading"}}}]
    return ({"places": ["p"], "rows": rows},
            {"p": {"measurement": {"maxima": maxima}}})


@pytest.mark.parametrize("diff, iv, says", [
    (0.06, [0.01, 0.11], "the place's own recordings close the gap"),
    (0.02, [-0.03, 0.07], "about 75 interacting people in the 2 s windows (here 12"),
    (0.02, None, "no interval"),
    (-0.01, [-0.06, 0.04], "more people to score would narrow the interval")])
def test_the_closing_sentence_follows_the_interval(diff, iv, says):
    import pandas as pd
    pooled, measured = _pooled(diff, iv)
    lines = placedays.closing_lines(pooled, pd.DataFrame({"note": ["none"]}), measured,
                                    n_folds=5)
    # the predictors named in advance are read, not the best of the table (lstm here)
    assert len(lines) == 1 and "hgb_fa_2s from the other places is -0.080 [-0.120, -0.030] " \
        "against heading" in lines[0] and "lstm" not in lines[0]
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
    # the rival: the training-free control with the highest matched AUROC on these people
    at2 = {r["predictor"]: r["auroc_matched"] for r in m["records"] if r["horizon_s"] == 2.0}
    best = max(placedays.DAY_RIVALS, key=lambda c: at2[c])
    assert o["vs"] == best and "entry_position" not in placedays.DAY_RIVALS
    if at2[best] == 1.0:                 # a perfect rival: the oracle ties it, the rule fails
        assert o["difference"] == 0 and o["above 0"] is False
    monkeypatch.setattr(placedays, "DAY_RIVALS", ("elapsed", "closest_fixed"))
    t = placedays.days_table(days, n_boot=200, seed=0).loc["p"]
    o = t.loc[placedays.day_name("oracle", "fa", False, 2)]
    n = t.loc[placedays.day_name("noise", "fa", True, 0)]
    assert o["vs"] in ("elapsed", "closest_fixed") and o["difference"] > 0
    assert o["above 0"] is True and n["above 0"] is False and n["difference"] < 0
    assert np.isnan(t.loc[o["vs"], "difference"])
