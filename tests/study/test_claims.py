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
    # a static model on f1 beats chance too: the LSTM's win is not evidence of history
    ("3", ("03-per-bin-auroc", "per_bin_mean_ci", "lc", "f1"), [0.55, 0.60]),
    # the positive control is near chance too: the rule cannot tell
    ("1", ("03-per-bin-auroc", "per_bin_mean", "lc", "f5"), 0.52),
    ("13", ("03-per-bin-auroc", "velocity_test", "mlp", "low"), -0.01),
    ("15", ("01-labeling", "label_quality", "reach_1m"), {"precision": 0.9, "recall": 0.95}),
    ("12", ("06-robot-scenarios", "transfer_controls", "random", "at_threshold",
            "advance_time_s"), 6.0),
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
    ("13", ("03-per-bin-auroc", "velocity_test", "lstm", "low"), 0.01),
    ("14", ("03-per-bin-auroc", "per_bin_auroc", "mlp", "f5"), [0.95] * 7),
    ("15", ("01-labeling", "label_quality", "heuristic"), {"precision": 0.46, "recall": 0.98}),
    ("16a", ("06-robot-scenarios", "waiter_sequence", "lstm_f1", "auroc"), 0.93),
    ("17", ("06-robot-scenarios", "transfer_operating", "advance_time_s"), 2.0),
])
def test_the_rule_fails_on_the_studys_numbers(cid, path, value):
    c = _verdicts(_set(claim_headlines(), path, value))[cid]
    assert c["verdict"] == "fails", (c["measured_text"], c["rule"])
    assert c["holds"] is False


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
    assert c["measured"] == 8 * 340 and c["verdict"] == "fails"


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
