"""make verify's comparison: leaves read off report folders, compared bit for bit, the machine
recorded in the ledger (one row per machine, libraries, arithmetic and reference)."""
import json

import pytest

from intent.report import verify


def _reports(folder, headline, verdict="holds"):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "03-per-bin-auroc.json").write_text(json.dumps({"headline": headline}))
    (folder / "claims.json").write_text(json.dumps(
        {"claims": [{"id": "3", "verdict": verdict, "anticipation": {"verdict": "fails"}}]}))
    return folder


HEADLINE = {"summary": "LSTM f5 0.822", "auroc": [0.8221, 0.5], "n": 12,
            "nested": {"nan": float("nan"), "flag": True}}


def test_leaves_flatten_every_headline_and_the_verdicts(tmp_path):
    leaves = verify.headline_leaves(_reports(tmp_path / "a", HEADLINE))
    assert leaves["03-per-bin-auroc/auroc[0]"] == 0.8221
    assert leaves["03-per-bin-auroc/nested/flag"] is True
    assert leaves["claims/3/verdict"] == "holds"
    assert leaves["claims/3/anticipation"] == "fails"
    assert len(leaves) == 8


def test_identical_runs_differ_in_no_leaf_nan_included(tmp_path):
    a = verify.headline_leaves(_reports(tmp_path / "a", HEADLINE))
    b = verify.headline_leaves(_reports(tmp_path / "b", HEADLINE))
    res = verify.compare(a, b)
    assert (res["differing"], res["leaves"]) == (0, 8)
    assert verify.describe(res).startswith("0 of 8 headline leaves differ")


def test_one_ulp_a_verdict_and_a_missing_leaf_each_count(tmp_path):
    a = verify.headline_leaves(_reports(tmp_path / "a", HEADLINE))
    moved = {**HEADLINE, "auroc": [0.8221 + 1e-16, 0.5], "n": 12.0}
    del moved["nested"]
    b = verify.headline_leaves(_reports(tmp_path / "b", {**moved, "extra": 1}, verdict="fails"))
    res = verify.compare(a, b)
    # auroc[0] by one ulp, n as a float (12 == 12.0 but not the same JSON), the verdict,
    # two leaves missing and one new
    assert res["differing"] == 6
    assert res["missing"] == ["03-per-bin-auroc/nested/flag", "03-per-bin-auroc/nested/nan"]
    assert res["new"] == ["03-per-bin-auroc/extra"]
    # the verdict (not a number) comes first, then the float by its gap
    assert res["largest"][0]["leaf"] == "claims/3/verdict"
    ulp = [d for d in res["largest"] if d["leaf"] == "03-per-bin-auroc/auroc[0]"][0]
    assert 0 < ulp["gap"] < 1e-15
    text = verify.describe(res)
    assert text.startswith("6 of 9 headline leaves differ")
    assert "2 leaves missing here" in text


def test_a_folder_without_reports_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match=str(tmp_path)):
        verify.headline_leaves(tmp_path)


def test_the_ledger_keeps_one_row_per_machine_and_reference(tmp_path):
    ledger = tmp_path / "machines.json"
    res = {"leaves": 7, "differing": 0}
    row = verify.machine_row("verify", res, "abc1234", 12.3)
    assert row["cpu_vendor"] and row["libraries"]["numpy"]
    assert row["differing_leaves"] == 0 and row["leaves"] == 7
    verify.record(row, ledger)
    verify.record({**row, "differing_leaves": 3}, ledger)          # same machine: replaced
    rows = verify.record({**row, "reference_commit": "def5678"}, ledger)   # new reference
    assert [r["differing_leaves"] for r in rows] == [3, 0]
    assert json.loads(ledger.read_text())["machines"] == rows


def test_a_cpu_of_another_instruction_set_is_another_row(tmp_path):
    """One model name ("AMD EPYC") covers CPUs with and without AVX-512: each keeps its row."""
    ledger = tmp_path / "machines.json"
    row = {**verify.machine_row("verify", {"leaves": 7, "differing": 0}, "abc1234", 1.0),
           "cpu_model": "AMD EPYC", "capability": "AVX2", "isa_flags": ["avx", "avx2"]}
    verify.record(row, ledger)
    wide = {**row, "capability": "AVX512", "isa_flags": ["avx", "avx2", "avx512f"]}
    rows = verify.record(wide, ledger)
    assert [r["capability"] for r in rows] == ["AVX2", "AVX512"]
    rows = verify.record({**wide, "differing_leaves": 2}, ledger)   # the same CPU again
    assert [(r["capability"], r["differing_leaves"]) for r in rows] == [("AVX2", 0),
                                                                        ("AVX512", 2)]
    newer = {**wide, "cpu_generation": {"family": 26, "model": 2, "caches_kib": {"L2": 1024}}}
    assert len(verify.record(newer, ledger)) == 3                    # another generation


def test_the_command_exits_1_on_a_difference_and_never_rewrites_the_reference(tmp_path):
    ref_dir = _reports(tmp_path / "ref", HEADLINE)
    reference, ledger = tmp_path / "quick-reference.json", tmp_path / "machines.json"
    assert verify.main(["--update", "--reports", str(ref_dir), "--reference", str(reference),
                        "--ledger", str(ledger)]) == 0
    written = reference.read_text()
    assert verify.main(["--reports", str(ref_dir), "--reference", str(reference),
                        "--ledger", str(ledger)]) == 0
    other = _reports(tmp_path / "other", {**HEADLINE, "n": 13})
    assert verify.main(["--reports", str(other), "--reference", str(reference),
                        "--ledger", str(ledger)]) == 1
    assert reference.read_text() == written
    kinds = [(r["kind"], r["differing_leaves"]) for r in json.loads(ledger.read_text())["machines"]]
    assert kinds == [("verify-update", 0), ("verify", 1)]


def test_no_reference_is_a_clear_error(tmp_path, capsys):
    assert verify.main(["--reports", str(tmp_path), "--reference",
                        str(tmp_path / "none.json")]) == 2
    assert "make verify-update" in capsys.readouterr().err


def test_wall_clock_durations_are_counted_not_compared(tmp_path):
    timed = {**HEADLINE, "seconds": 91.9, "summary2": {"family run time (s)": 91.9},
             "median_lead_s": 4.0}
    a = verify.headline_leaves(_reports(tmp_path / "a", timed))
    b = verify.headline_leaves(_reports(tmp_path / "b", {**timed, "seconds": 144.0,
                                                         "summary2": {"family run time (s)": 1.0},
                                                         "median_lead_s": 4.5}))
    res = verify.compare(a, b)
    # the two durations are left out; a lead in seconds is a result and is compared
    assert (res["differing"], res["timings"]) == (1, 2)
    assert res["largest"][0]["leaf"] == "03-per-bin-auroc/median_lead_s"
    assert "2 durations (wall clock, CPU cost) not compared" in verify.describe(res)


def test_cpu_costs_are_durations_too():
    got = [k for k in ("10-worlds/cost/cpu_seconds_cold", "10-worlds/cost/within_budget",
                       "10-worlds/summary/family cost from an empty cache (CPU s)",
                       "10-worlds/claims/5/statistic", "10-worlds/costs[0]")
           if verify.TIMING_LEAF.search(k)]
    assert got == ["10-worlds/cost/cpu_seconds_cold", "10-worlds/cost/within_budget",
                   "10-worlds/summary/family cost from an empty cache (CPU s)"]


def test_the_ledger_and_reference_live_where_the_readme_says():
    from intent.config import ROOT
    assert verify.LEDGER == ROOT / "benchmarks" / "results" / "machines.json"
    assert verify.REFERENCE == ROOT / "reports" / "quick-reference.json"
