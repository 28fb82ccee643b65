"""The claims table: every rule on constructed numbers where it must hold, where it must fail,
and where a control passes too (then the claim is not informative)."""
from __future__ import annotations

import copy

import pytest

from conftest import claim_headlines, real_headlines
from intent.study import claims, paper


def _verdicts(heads):
    return {c["id"]: c for c in claims.evaluate_claims(heads)}


def _set(heads, path, value):
    h = copy.deepcopy(heads)
    d = h
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return h


def test_every_claim_holds_when_its_rule_holds_and_every_control_fails():
    rows = _verdicts(claim_headlines())
    assert len(rows) >= 16
    bad = {k: (c["verdict"], c["measured_text"], c["why"]) for k, c in rows.items()
           if c["verdict"] != "holds"}
    assert not bad
    for c in rows.values():
        assert c["controls"], f"claim {c['id']} has no control"
        assert all(x["rule_holds"] is False for x in c["controls"] if x["rule_holds"] is not None)
        assert c["paper_text"] and c["rule"]
        for key in ("id", "claim", "paper_text", "paper_value", "measured", "measured_text",
                    "ci", "difference", "paper_in_ci", "rule", "tolerance", "controls",
                    "verdict"):
            assert key in c


@pytest.mark.parametrize("cid, path, value", [
    # the sequence score is a max over the sequence: random scores beat 0.5 when lengths differ
    ("6", ("04-sequence-level", "controls", "random", "sequence_auroc_ci"), [0.52, 0.56]),
    # a later first crossing for a higher threshold: the advance falls for random scores too
    ("7", ("04-sequence-level", "controls", "random", "mean_advance_s"), [7.0, 5.0, 1.0]),
    # distance alone transfers as well as the model
    ("10", ("06-robot-scenarios", "transfer_controls", "lstm_f1", "auroc"), 1.0),
    # an LSTM on distance alone also reaches the paper's waiter days
    ("9", ("06-robot-scenarios", "waiter_controls", "lstm_f1"),
     {"0": 0.5, "1": 0.86, "2": 0.92, "3": 0.94}),
    # the positive control is near chance too: the rule cannot tell
    ("1", ("03-per-bin-auroc", "per_bin_mean", "lc", "f5"), 0.52),
    # the positive control is "equivalent" too: the test has no power to see a gain
    ("13", ("03-per-bin-auroc", "velocity_test", "mlp", "equivalence"),
     {"margin": 0.02, "low": -0.015, "high": 0.012, "p": 0.03, "level": 0.9}),
    ("15", ("01-labeling", "label_quality", "reach_1m"), {"precision": 0.9, "recall": 0.95}),
    ("12", ("06-robot-scenarios", "transfer_controls", "random", "at_threshold",
            "advance_time_s"), 6.0),
    # "already there": time within 1 m so far ranks the transferred sequences as well
    ("10", ("06-robot-scenarios", "transfer_controls", "dwell_so_far", "auroc"), 0.99),
    ("6", ("04-sequence-level", "controls", "still_near", "sequence_auroc_ci"), [0.9, 0.99]),
    ("6", ("04-sequence-level", "controls", "closest_approach", "sequence_auroc_ci"),
     [0.97, 1.0]),
    # presence alone, in place of the rich sets, beats f1 and f3 by the margin in every model
    ("2b", ("03-per-bin-auroc", "per_bin_mean", "dwell_so_far", "control"), 0.9),
    # the length cue: the sequence's duration alone
    ("6", ("04-sequence-level", "controls", "elapsed", "sequence_auroc_ci"), [0.6, 0.7]),
    ("16b", ("06-robot-scenarios", "transfer_sequence", "elapsed", "auroc"), 0.99),
    ("16a", ("06-robot-scenarios", "waiter_sequence", "random", "auroc"), 0.9),
])
def test_a_passing_control_makes_the_claim_not_informative(cid, path, value):
    assert _verdicts(claim_headlines())[cid]["verdict"] == "holds"
    c = _verdicts(_set(claim_headlines(), path, value))[cid]
    assert c["verdict"] == "not informative", (c["measured_text"], c["controls"])
    assert c["holds"] is None and c["why"].startswith("the rule also holds for")


@pytest.mark.parametrize("cid, path, value", [
    ("9", ("06-robot-scenarios", "waiter_auroc_by_day", "1"), 0.70),     # two-sided, day 1
    ("9", ("06-robot-scenarios", "waiter_auroc_by_day", "3"), 1.0),      # above the paper too
    ("11", ("06-robot-scenarios", "transfer_at_threshold", "precision"), 0.97),
    ("10", ("06-robot-scenarios", "transfer_auroc"), 0.90),
    ("2", ("03-per-bin-auroc", "per_bin_auroc", "lc", "f6"), [0.53] + [0.9] * 6),
    ("4", ("03-per-bin-auroc", "per_bin_auroc", "rf", "f5"), [1.0, 1.0, .5, .5, .5, 0., 0.]),
    ("5", ("02-feature-ablation", "pooled_auroc"),
     {m: {f: 0.8 for f in paper.PAPER_FEATURE_SETS} for m in paper.PAPER_MODELS}),
    ("8", ("05-ssl-days", "median_by_day"), [0.5, 0.7, 0.701, 0.702, 0.703, 0.704, 0.705,
                                             0.706, 0.707, 0.71]),
    ("12", ("06-robot-scenarios", "transfer_at_threshold", "advance_time_s"), 2.0),
    # an interval wider than the margin: no equivalence shown (a low-powered test does not pass)
    ("13", ("03-per-bin-auroc", "velocity_test", "lstm", "equivalence", "high"), 0.025),
    ("13", ("03-per-bin-auroc", "velocity_test", "lstm", "equivalence", "low"), -0.03),
    # the LSTM on f1 beats chance, but no more than a static model on f1: no history shown
    ("3", ("03-per-bin-auroc", "per_bin_mean", "rf", "f1"), 0.6),
    # one margin for every "better than": a rich set ahead by 0.03 is not ahead
    ("2b", ("03-per-bin-auroc", "per_bin_mean", "mlp", "f4"), 0.55 + 0.03),
    ("2", ("03-per-bin-auroc", "per_bin_auroc", "mlp", "f4"),
     [0.64, 0.66, 0.69, 0.74, 0.79, 0.84, 0.58]),
    ("14", ("03-per-bin-auroc", "per_bin_auroc", "mlp", "f5"), [0.95] * 7),
    ("15", ("01-labeling", "label_quality", "heuristic"), {"precision": 0.46, "recall": 0.98}),
    ("16a", ("06-robot-scenarios", "waiter_sequence", "lstm_f1", "auroc"), 0.93),
    # a rule on presence alone is a distance-only score: it beats the model
    ("16b", ("06-robot-scenarios", "transfer_sequence", "dwell_so_far", "auroc"), 0.99),
    ("16b", ("06-robot-scenarios", "transfer_sequence", "still_near", "auroc"), 0.95),
    ("16a", ("06-robot-scenarios", "waiter_sequence", "closest_approach", "auroc"), 0.92),
    ("17", ("06-robot-scenarios", "transfer_operating", "advance_time_s"), 2.0),
])
def test_the_rule_fails_on_the_studys_numbers(cid, path, value):
    c = _verdicts(_set(claim_headlines(), path, value))[cid]
    assert c["verdict"] == "fails", (c["measured_text"], c["rule"])
    assert c["holds"] is False


def test_sequence_claims_read_the_presence_and_length_controls_not_the_learnt_time():
    rows = _verdicts(claim_headlines())
    for cid in ("6", "7"):
        names = [x["name"] for x in rows[cid]["controls"]]
        assert names == ["random", "elapsed", "closest_approach", "dwell_so_far",
                         "still_near"], (cid, names)
    for cid in ("10", "11", "12"):
        names = [x["name"] for x in rows[cid]["controls"]]
        assert names == ["lstm_f1", "random", "elapsed", "closest_approach", "dwell_so_far",
                         "still_near"], (cid, names)
    assert [x["name"] for x in rows["17"]["controls"]] == \
        ["random", "elapsed", "closest_approach", "dwell_so_far", "still_near"]
    assert "dwell_so_far" in rows["16b"]["rule"] and "still near" in rows["16b"]["measured_text"]
    # the sample-level claims read the presence controls beside the learnt-sign time
    assert [x["name"] for x in rows["5"]["controls"]] == \
        ["random", "time_since_start", "dwell_so_far", "still_near"]


def test_claim_17_is_not_informative_when_presence_alone_decides_3_s_ahead_everywhere():
    h = claim_headlines()
    for nb, key in (("04-sequence-level", "controls"), ("06-robot-scenarios", "waiter_sequence"),
                    ("06-robot-scenarios", "transfer_controls")):
        h[nb][key]["dwell_so_far"]["operating"]["advance_time_s"] = 4.5
    c = _verdicts(h)["17"]
    assert c["verdict"] == "not informative" and "dwell_so_far" in c["why"]
    h["04-sequence-level"]["controls"]["dwell_so_far"]["operating"]["advance_time_s"] = 2.9
    assert _verdicts(h)["17"]["verdict"] == "holds"


@pytest.mark.parametrize("cid, path", [
    ("6", ("04-sequence-level", "controls", "elapsed")),
    ("10", ("06-robot-scenarios", "transfer_controls", "elapsed")),
    ("16b", ("06-robot-scenarios", "transfer_sequence", "dwell_so_far")),
    ("17", ("06-robot-scenarios", "transfer_controls", "random")),
])
def test_a_control_that_cannot_rank_sequences_is_refused_by_name(cid, path):
    h = claim_headlines()
    block = h
    for k in path:
        block = block[k]
    block["degenerate"] = "its 72 sequence scores are all equal (0.5)"
    c = _verdicts(h)[cid]
    assert c["verdict"] == "not available" and c["holds"] is None
    assert c["why"].startswith("refused control ") and "72 sequence scores" in c["why"]
    assert path[-1] in c["why"] and c["refused_controls"]
    assert path[-1] not in [x["name"] for x in c["controls"]]
    # a degenerate control the claim does not read changes nothing
    h = claim_headlines()
    h["04-sequence-level"]["controls"]["time_since_start"]["degenerate"] = "one value per fold"
    assert _verdicts(h)["6"]["verdict"] == "holds"


def test_about_is_two_sided_and_reports_difference_and_ci():
    c = _verdicts(_set(claim_headlines(), ("06-robot-scenarios", "transfer_auroc"), 0.96))["10"]
    assert c["verdict"] == "holds"
    assert c["paper_value"] == paper.TRANSFER_SEQUENCE_AUROC
    assert c["difference"] == pytest.approx(0.96 - 0.99)
    assert c["ci"] == [0.95, 1.0] and c["paper_in_ci"] is True
    c = _verdicts(_set(claim_headlines(), ("06-robot-scenarios", "transfer_auroc_ci"),
                       [0.9, 0.95]))["10"]
    assert c["paper_in_ci"] is False


def test_missing_numbers_or_controls_are_not_available():
    rows = claims.evaluate_claims({})
    assert rows and all(c["verdict"] == "not available" for c in rows)
    h = claim_headlines()
    del h["02-feature-ablation"]["pooled_auroc_ci"]            # quick mode: no intervals
    assert _verdicts(h)["5b"]["verdict"] == "not available"
    h = claim_headlines()
    h["04-sequence-level"]["controls"] = {}                    # no control computed
    assert _verdicts(h)["6"]["verdict"] == "not available"
    h = claim_headlines()
    del h["01-labeling"]["label_quality"]["heuristic"]         # a recording: no ground truth
    assert _verdicts(h)["15"]["verdict"] == "not available"


def test_table2_cells_count_the_paper_inside_our_interval():
    c = _verdicts(claim_headlines())["5b"]
    assert c["measured"] == 1.0 and "24 of 24" in c["measured_text"]
    h = claim_headlines()
    for m in paper.PAPER_MODELS[:3]:                            # 18 of 24 cells off
        h["02-feature-ablation"]["pooled_auroc_ci"][m] = {f: [0.2, 0.3]
                                                          for f in paper.PAPER_FEATURE_SETS}
    c = _verdicts(h)["5b"]
    assert c["verdict"] == "fails" and "6 of 24" in c["measured_text"]


def test_ssl_knee_is_found_where_the_curve_bends():
    c = _verdicts(claim_headlines())["8b"]
    assert c["measured"] == 4 * 340 and c["verdict"] == "holds"
    late = [0.5, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.75, 0.75]     # bends at day 8
    c = _verdicts(_set(claim_headlines(), ("05-ssl-days", "median_by_day"), late))["8b"]
    assert c["measured"] == 7 * 340 and c["verdict"] == "fails"


@pytest.mark.parametrize("curve", ["log", "1-1/k", "1-exp(-k/2)", "k^0.3", "line"])
def test_ssl_knee_rule_fails_on_smooth_curves_and_a_line(curve):
    import math
    f = {"log": math.log, "1-1/k": lambda k: 1 - 1 / k, "1-exp(-k/2)": lambda k: 1 - math.exp(-k / 2),
         "k^0.3": lambda k: k ** 0.3, "line": lambda k: k}[curve]
    raw = [f(k) for k in range(1, 10)]
    # scaled to a gain of 0.2 above day 1's 0.6, as an SSL curve would be
    med = [0.5] + [0.6 + 0.2 * (v - raw[0]) / (raw[-1] - raw[0]) for v in raw]
    c = _verdicts(_set(claim_headlines(), ("05-ssl-days", "median_by_day"), med))["8b"]
    assert c["verdict"] == "fails", (curve, c["measured_text"])
    # the old rule (the first day reaching 75% of the gain, within 50% of 1500) held for the
    # four smooth curves: the day they reach it lies within 750-2250 sequences
    if curve != "line":
        day = next(k for k, v in enumerate(med) if k and v >= 0.6 + 0.75 * 0.2)
        assert 750 <= 340 * day <= 2250


def test_ssl_knee_rule_holds_on_noisy_bends_near_1500_sequences():
    import numpy as np
    rng = np.random.default_rng(0)
    for knee in (4, 5):
        k = np.arange(1, 10)
        med = 0.6 + 0.04 * np.minimum(k, knee) + 0.004 * np.maximum(k - knee, 0)
        med = [0.5] + (med + rng.normal(0, 0.002, 9)).tolist()
        c = _verdicts(_set(claim_headlines(), ("05-ssl-days", "median_by_day"), med))["8b"]
        assert c["verdict"] == "holds" and c["measured"] == knee * 340, c["measured_text"]


def test_claim_3_needs_the_lstm_ahead_of_the_static_models_and_of_the_presence_cue():
    h = claim_headlines()
    h["03-per-bin-auroc"]["per_bin_mean"]["dwell_so_far"]["control"] = 0.62
    h["03-per-bin-auroc"]["per_bin_mean_ci"]["dwell_so_far"]["control"] = [0.6, 0.64]
    c = _verdicts(h)["3"]
    assert c["verdict"] == "not informative" and "dwell_so_far" in c["why"]


def test_verdict_counts_and_paper_numbers():
    rows = claims.evaluate_claims(claim_headlines())
    counts = claims.verdict_counts(rows)
    assert counts["holds"] == len(rows) and sum(counts.values()) == len(rows)
    nums = claims.paper_numbers(claim_headlines())
    assert len(nums) == 24 + 3 + 1
    assert all(n["inside"] for n in nums if n["what"].startswith("Table 2"))
    day1 = next(n for n in nums if n["what"] == "waiter day 1 AUROC")
    assert day1["inside"] is True and day1["difference"] == pytest.approx(0.86 - 0.871)


# ------------------------------------------------------------------ position-only claims
def _real(heads):
    return {c["id"]: c for c in claims.evaluate_claims(heads, claims.REAL_CLAIMS)}


def test_real_claims_read_positions_only():
    rows = _real(real_headlines())
    assert list(rows) == ["1", "3", "18a", "18b", "7", "8"]
    assert all(c["verdict"] == "holds" for c in rows.values()), \
        {k: (c["verdict"], c["measured_text"]) for k, c in rows.items()}
    # claim 1's positive control is f3 here; the simulated claim keeps f5
    assert "on f3" in rows["1"]["controls"][0]["name"]
    sim = {c["id"]: c for c in claims.evaluate_claims(claim_headlines())}
    assert "on f5" in sim["1"]["controls"][0]["name"] and sim["1"]["verdict"] == "holds"
    assert rows["18a"]["measured"] == pytest.approx(0.15)
    assert rows["18b"]["measured"] == pytest.approx(0.15)


def test_claim_1_on_positions_needs_f3_away_from_chance():
    # the same numbers: with f5 as positive control claim 1 holds, with f3 (near chance) it
    # cannot tell
    heads = claim_headlines()                       # f3 = 0.55 for every model
    assert claims.c_static_distance_chance(heads)["verdict"] == "holds"
    c = claims.c_static_distance_chance(heads, rich="f3")
    assert c["verdict"] == "not informative" and "f3" in c["why"]


@pytest.mark.parametrize("kw, cid, verdict", [
    (dict(f3=0.58), "18a", "fails"),                      # +0.03 < margin 0.05
    (dict(f1=0.44), "18a", "not informative"),            # random beats f1 by 0.06 too
    (dict(static_f3=0.52), "18b", "fails"),               # LC, RF, MLP gain only 0.02
    (dict(static_f1=0.56), "1", "fails"),                 # distance alone off chance
    (dict(f1=0.52), "3", "fails"),                        # CI 0.49-0.55 reaches 0.5
])
def test_real_claims_fail_or_are_not_informative(kw, cid, verdict):
    assert _real(real_headlines(**kw))[cid]["verdict"] == verdict


def test_side_by_side_pairs_each_place_with_the_simulated_verdict():
    rows = claims.side_by_side(claim_headlines(), {"door": real_headlines(),
                                                   "bench": real_headlines(f3=0.58)})
    by = {r["id"]: r for r in rows}
    assert list(by) == ["1", "3", "18a", "18b", "7", "8"]
    assert by["18a"]["places"]["door"]["verdict"] == "holds"
    assert by["18a"]["places"]["bench"]["verdict"] == "fails"
    # simulated side: claim 1 with f5 (holds); 18a on the simulated numbers (f3 0.55 below
    # the LSTM's f1 0.62: fails)
    assert by["1"]["simulated"]["verdict"] == "holds"
    assert by["18a"]["simulated"]["verdict"] == "fails"
    # no simulated run: the real verdicts still stand
    none = claims.side_by_side({}, {"door": real_headlines()})
    assert {r["simulated"]["verdict"] for r in none} == {"not available"}
    assert all(r["places"]["door"]["verdict"] == "holds" for r in none)


def test_claim_11_decides_at_the_papers_threshold_and_shows_the_recall_1_reading_beside():
    h = claim_headlines()
    h["06-robot-scenarios"]["transfer_sequence"]["lstm_f5"]["recall1"] = {
        "threshold": 0.975, "tpr": 1.0, "precision": 0.947, "advance_time_s": 1.2}
    c = _verdicts(h)["11"]
    assert c["verdict"] == "holds" and "not deciding: at 0.975" in c["measured_text"]
    assert "precision 0.947" in c["measured_text"]
    # a recall-1 reading at the paper's precision does not rescue a miss at 0.86
    h["06-robot-scenarios"]["transfer_at_threshold"]["precision"] = 0.65
    assert _verdicts(h)["11"]["verdict"] == "fails"


def test_claim_17_says_where_a_scenario_cannot_reach_3_s_at_all():
    h = claim_headlines()
    c = _verdicts(h)["17"]
    assert "at most 8.00 s at threshold 0" in c["measured_text"]
    assert "cannot reach" not in c["measured_text"]
    h["06-robot-scenarios"]["waiter_sequence"]["lstm_f5"]["mean_advance_s"] = [2.8, 2.0, 1.0]
    h["06-robot-scenarios"]["waiter_sequence"]["lstm_f5"]["operating"]["advance_time_s"] = 2.5
    c = _verdicts(h)["17"]
    assert c["verdict"] == "fails"
    assert "waiter 2.50 s" in c["measured_text"] and "cannot reach 3 s at all" in c["measured_text"]


# --------------------------------------------------------------------- the anticipation view

def test_every_claim_is_judged_twice_and_the_view_moves_only_its_own_verdict():
    h = claim_headlines()
    h["06-robot-scenarios"]["anticipation_view"]["transfer_auroc"] = 0.85
    c = _verdicts(h)["10"]
    assert c["verdict"] == "holds" and c["anticipation"]["verdict"] == "fails"
    assert c["anticipation"]["measured"] == 0.85 and c["measured"] == 0.98
    # the presence controls are zero before arrival: named, not counted as failing controls
    assert c["anticipation"]["zero_by_construction"] == ["dwell_so_far", "still_near"]
    names = [x["name"] for x in c["anticipation"]["controls"]]
    assert "dwell_so_far" not in names and "elapsed" in names
    # and a control that passes only on the view makes only that reading not informative
    h = claim_headlines()
    h["04-sequence-level"]["anticipation_view"]["controls"]["closest_approach"][
        "sequence_auroc_ci"] = [0.7, 0.8]
    c = _verdicts(h)["6"]
    assert c["verdict"] == "holds" and c["anticipation"]["verdict"] == "not informative"


def test_the_ssl_curve_is_judged_before_arrival_too():
    h = claim_headlines()
    flat = [0.5, 0.55, 0.56, 0.57, 0.58, 0.585, 0.59, 0.595, 0.6, 0.6]
    h["05-ssl-days"]["anticipation_view"]["median_by_day"] = flat   # learns little before arrival
    rows = _verdicts(h)
    assert rows["8"]["verdict"] == "holds" and rows["8"]["anticipation"]["verdict"] == "holds"
    assert rows["8b"]["verdict"] == "holds"
    # the same curve shape but a straight line before arrival: no knee there
    h["05-ssl-days"]["anticipation_view"]["median_by_day"] = [0.5] + [
        0.5 + 0.03 * k for k in range(1, 10)]
    rows = _verdicts(h)
    assert rows["8b"]["verdict"] == "holds" and rows["8b"]["anticipation"]["verdict"] == "fails"
    names = [x["name"] for x in rows["8"]["anticipation"]["controls"]]
    assert "dwell_so_far" not in names and "random" in names


def test_a_claim_without_a_reading_before_arrival_says_why():
    rows = _verdicts(claim_headlines())
    for cid in ("4", "5b", "15"):
        assert rows[cid]["anticipation"] is None and rows[cid]["anticipation_why"]
    assert "below 1 m" in rows["4"]["anticipation_why"]
    h = claim_headlines()
    del h["03-per-bin-auroc"]["anticipation_view"]
    c = _verdicts(h)["3"]
    assert c["anticipation"] is None and "03-per-bin-auroc" in c["anticipation_why"]
    counts = claims.verdict_counts(list(_verdicts(h).values()), anticipation=True)
    assert counts["none"] >= 4 and sum(counts.values()) == len(_verdicts(h))


def _rec(h, nb, predictor, place=None, horizon=3.0):
    return next(r for r in h[nb]["anticipation"] if r["predictor"] == predictor
                and r["horizon_s"] == horizon and (place is None or r["place"] == place))


def test_detected_3_s_before_arrival_needs_interacting_people_that_far_out():
    h = claim_headlines()
    for r in h["06-robot-scenarios"]["anticipation"]:
        if r["place"] == "waiter" and r["horizon_s"] == 3.0:
            r.update(n_interacting=4, n_interacting_left_out=56, enough=False)
    c = _verdicts(h)["19b"]
    assert c["verdict"] == "not available" and "only 4 interacting people" in c["why"]
    assert "not the model" in c["why"]
    assert _verdicts(h)["19c"]["verdict"] == "holds"            # the info robot is untouched


@pytest.mark.parametrize("predictor, key, value, verdict", [
    ("closest_fixed", "auroc_matched", 0.77, "fails"),   # distance so far within the margin
    ("heading", "detected_at_fa10", 0.47, "fails"),      # a forecast detects nearly as many
    ("lstm_f1", "auroc_matched", 0.79, "fails"),
    ("lstm_f5", "detected_at_fa10", 0.28, "fails"),
    ("cv_min_distance", "auroc_matched", 0.9, "fails"),
])
def test_detected_3_s_before_arrival_beats_every_control_on_both_figures(predictor, key,
                                                                         value, verdict):
    h = claim_headlines()
    assert _verdicts(h)["19a"]["verdict"] == "holds"
    _rec(h, "04-sequence-level", predictor)[key] = value
    c = _verdicts(h)["19a"]
    assert c["verdict"] == verdict, c["measured_text"]
    assert c["anticipation"] is None and "defined on the anticipation view" in \
        c["anticipation_why"]


def test_a_chance_like_control_ahead_of_the_others_makes_the_claim_not_informative():
    h = claim_headlines()
    _rec(h, "04-sequence-level", "elapsed").update(auroc_matched=0.74, detected_at_fa10=0.37)
    c = _verdicts(h)["19a"]
    assert c["verdict"] == "not informative" and "elapsed" in c["why"]
    # a forecast ahead of the other controls is a rival the model beat, not a bias
    h = claim_headlines()
    _rec(h, "04-sequence-level", "heading").update(auroc_matched=0.72, detected_at_fa10=0.36)
    assert _verdicts(h)["19a"]["verdict"] == "holds"


def test_a_record_without_a_figure_is_not_judged():
    h = claim_headlines()
    _rec(h, "04-sequence-level", "heading")["detected_at_fa10"] = None
    c = _verdicts(h)["19a"]
    assert c["verdict"] == "not available" and "heading's detected_at_fa10" in c["why"]


def test_detected_3_s_before_arrival_must_beat_chance_too():
    """Controls below 0.5 do not lift a model near chance."""
    h = claim_headlines()
    for p in ("lstm_f5", "lstm_f1", "random", "elapsed", "closest_fixed", "cv_min_distance",
              "heading", "entry_position"):
        _rec(h, "04-sequence-level", p)["auroc_matched"] = 0.3
    _rec(h, "04-sequence-level", "lstm_f5")["auroc_matched"] = 0.54
    c = _verdicts(h)["19a"]
    assert c["verdict"] == "fails" and c["measured"] == pytest.approx(0.04)


def test_the_ahead_claims_read_the_place_of_their_scenario():
    h = claim_headlines()
    _rec(h, "06-robot-scenarios", "lstm_f5", place="info")["auroc_matched"] = 0.6
    v = _verdicts(h)
    assert v["19b"]["verdict"] == "holds" and v["19c"]["verdict"] == "fails"




def _record(predictor, auroc, ci, enough=True, h=0.0, place="coffee"):
    return {"place": place, "source": "simulated", "predictor": predictor, "setting": "in_place",
            "horizon_s": h, "auroc_matched": auroc, "auroc_ci": ci, "enough": enough}


def test_the_sequence_claims_read_the_matched_view_with_the_forecasts_as_controls():
    """The before-arrival column of claim 6 reads the matched windows (chance 0.5): the
    model's matched AUROC, with the six anticipation controls and the model on distance as
    controls; a forecast that also clears chance makes that reading not informative, one
    record with too few people decides nothing."""
    from intent.study.headlines import matched_view
    h = claim_headlines()
    cut = h["04-sequence-level"]["anticipation_view"]
    recs = [_record("lstm_f5", 0.80, [0.75, 0.85]), _record("random", 0.50, [0.45, 0.55]),
            _record("heading", 0.52, [0.47, 0.57]), _record("lstm_f1", 0.51, [0.46, 0.56]),
            _record("lstm_f5", 0.10, [0.0, 0.2], h=2.0)]
    view = matched_view(cut, recs, "lstm_f5")
    assert view["sequence_auroc"] == 0.80 and view["sequence_auroc_ci"] == [0.75, 0.85]
    assert view["cut_view"]["sequence_auroc"] == cut["sequence_auroc"]
    # a control absent from the measurement keeps no AUROC (no cut-view number mixed in)
    assert view["controls"]["closest_approach"]["sequence_auroc"] is None
    h["04-sequence-level"]["anticipation_view"] = view
    c = _verdicts(h)["6"]["anticipation"]
    assert c["verdict"] == "holds" and c["measured"] == 0.80
    assert {"heading", "random", "lstm_f1"} <= {x["name"] for x in c["controls"]}
    recs[2] = _record("heading", 0.70, [0.65, 0.75])
    h["04-sequence-level"]["anticipation_view"] = matched_view(cut, recs, "lstm_f5")
    assert _verdicts(h)["6"]["anticipation"]["verdict"] == "not informative"
    recs[0] = _record("lstm_f5", 0.80, [0.75, 0.85], enough=False)
    h["04-sequence-level"]["anticipation_view"] = matched_view(cut, recs, "lstm_f5")
    assert _verdicts(h)["6"]["anticipation"]["verdict"] == "not available"


def test_claim_7_on_a_constant_advance_has_no_trend_and_no_warning():
    """A control whose advance is the same at every threshold has no ranks: its rho is NaN
    (its rule cannot hold), and no ConstantInputWarning reaches the report's output."""
    import warnings

    h = _set(claim_headlines(), ("04-sequence-level", "controls", "random", "mean_advance_s"),
             [4.0, 4.0, 4.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = _verdicts(h)["7"]
    random = next(x for x in c["controls"] if x["name"] == "random")
    assert random["measured"] != random["measured"] and random["rule_holds"] is False
    assert c["verdict"] == "holds"        # the other controls still fail on these numbers
