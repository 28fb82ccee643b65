"""The front door: a short README whose findings agree with the committed reports, the
generator that keeps them so, the licence and the citation. Fast: no study is run."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GENERATE = ROOT / "docs" / "generate.py"
START, END = "<!-- facts:start -->", "<!-- facts:end -->"
#: what the generator reads and writes, relative to the root
INPUTS = ("reports/claims.json", "reports/03-per-bin-auroc.json", "reports/09-anticipation.json",
          "reports/10-worlds.json", "reports/run.json")
OUTPUTS = ("README.md", "docs/results.md", "docs/benchmarks.md")


def generate(*args, root: Path | None = None):
    cmd = [sys.executable, str(GENERATE), *args]
    if root is not None:
        cmd += ["--root", str(root)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def copy_checkout(tmp_path: Path) -> Path:
    """The generator's inputs and outputs, copied into ``tmp_path``."""
    for rel in INPUTS + OUTPUTS:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / rel, tmp_path / rel)
    (tmp_path / "benchmarks" / "results").mkdir(parents=True)
    for f in (ROOT / "benchmarks" / "results").glob("*.json"):
        shutil.copy(f, tmp_path / "benchmarks" / "results" / f.name)
    return tmp_path


def test_readme_is_at_most_150_lines():
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= 150, f"README.md has {n} lines; the limit is 150 (move the rest to docs/)"


def test_readme_links_point_to_files_that_exist():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    local = [link for link in links if "://" not in link]
    assert local, "the README links to no page"
    assert [link for link in local if not (ROOT / link).exists()] == []


def test_generated_docs_agree_with_the_committed_reports():
    out = generate("--check")
    assert out.returncode == 0, out.stderr


def test_check_catches_a_hand_edited_facts_block(tmp_path):
    root = copy_checkout(tmp_path)
    assert generate("--check", root=root).returncode == 0
    readme = root / "README.md"
    text = readme.read_text(encoding="utf-8")
    block = text[text.index(START):text.index(END)]
    edited = re.sub(r"protocol: holds (\d+)", lambda m: f"protocol: holds {int(m[1]) + 1}",
                    block, count=1)
    assert edited != block
    readme.write_text(text.replace(block, edited), encoding="utf-8")
    out = generate("--check", root=root)
    assert out.returncode == 1
    assert "README.md" in out.stderr
    assert readme.read_text(encoding="utf-8") != text          # --check wrote nothing
    # running it mends the block, and then --check passes
    assert generate(root=root).returncode == 0
    assert readme.read_text(encoding="utf-8") == text
    assert generate("--check", root=root).returncode == 0


def test_check_catches_reports_that_moved(tmp_path):
    root = copy_checkout(tmp_path)
    claims = root / "reports" / "claims.json"
    c = json.loads(claims.read_text())
    c["verdicts"]["holds"] += 1
    claims.write_text(json.dumps(c))
    out = generate("--check", root=root)
    assert out.returncode == 1
    assert "README.md" in out.stderr and "docs/results.md" in out.stderr


def test_a_missing_key_is_named_with_its_file(tmp_path):
    root = copy_checkout(tmp_path)
    claims = root / "reports" / "claims.json"
    c = json.loads(claims.read_text())
    del c["verdicts_anticipation"]
    claims.write_text(json.dumps(c))
    out = generate("--check", root=root)
    assert out.returncode == 2
    assert "reports/claims.json" in out.stderr and "verdicts_anticipation" in out.stderr

    real = root / "reports" / "09-anticipation.json"
    h = json.loads(real.read_text())
    del h["headline"]["anticipation"][0]["auroc_ci"]
    real.write_text(json.dumps(h))
    claims.write_text((ROOT / "reports" / "claims.json").read_text())
    out = generate("--check", root=root)
    assert out.returncode == 2
    assert "reports/09-anticipation.json" in out.stderr
    assert "headline.anticipation[0].auroc_ci" in out.stderr


def test_the_best_learned_anticipator_is_preferred_to_the_papers_models(tmp_path):
    # without any anticipator (hgb_*, lstm_fa*) the best of the paper's models stands in,
    # marked; an anticipator's record at h = 2 s takes the row
    root = copy_checkout(tmp_path)
    real = root / "reports" / "09-anticipation.json"
    h = json.loads(real.read_text())
    recs = [r for r in h["headline"]["anticipation"]
            if not r["predictor"].startswith(("hgb_", "lstm_fa"))]
    h["headline"]["anticipation"] = recs
    real.write_text(json.dumps(h))
    place = recs[0]["place"]

    def row():
        assert generate(root=root).returncode == 0
        text = (root / "README.md").read_text(encoding="utf-8")
        return next(line for line in text.splitlines() if line.startswith(f"| `{place}` |"))

    assert "†" in row()
    fake = dict(next(r for r in recs if r["place"] == place and r["horizon_s"] == 2.0),
                predictor="hgb_fa_2s", setting="in_place", auroc_matched=0.999,
                detected_at_fa10=0.654321, enough=True)
    recs.append(fake)
    real.write_text(json.dumps(h))
    r = row()
    assert "`hgb_fa_2s` 1.00 / 0.65" in r and "†" not in r


def test_licence_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License")
    assert "Copyright (c) 2026 the intent authors" in text
    assert "WITHOUT WARRANTY OF ANY KIND" in text


def test_citation_cites_the_paper():
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["cff-version"] == "1.2.0"
    assert cff["title"] and cff["message"] and cff["authors"]
    refs = list(cff.get("references") or []) + (
        [cff["preferred-citation"]] if cff.get("preferred-citation") else [])
    paper = [r for r in refs if r.get("title") == "Self-Supervised Prediction of the Intention "
                                                  "to Interact with a Service Robot"]
    assert paper, "CITATION.cff does not cite the paper"
    assert paper[0]["year"] == 2023
    assert [a["family-names"] for a in paper[0]["authors"]] == [
        "Abbate", "Giusti", "Schmuck", "Celiktutan", "Paolillo"]


def test_the_pooled_sentence_says_which_anticipator_beats_the_controls():
    gen = _generator()
    rows = [{"predictor": "hgb_fa_2s from the other places", "kind": "anticipator",
             "difference": 0.05, "interval": [0.01, 0.09], "holds": True},
            {"predictor": "lstm_fa_2s from the other places", "kind": "anticipator",
             "difference": -0.02, "interval": [-0.05, 0.01], "holds": False},
            {"predictor": "random", "kind": "control", "difference": -0.4, "interval": None,
             "holds": False}]
    line = gen.pooled_line({"level": 0.9, "rows": rows})
    assert "`hgb_fa_2s` +0.050 [+0.010, +0.090]" in line and line.endswith("hgb_fa_2s beats them.")
    assert "random" not in line
    assert gen.pooled_line({"rows": rows[1:]}).endswith("none beats them.")
    assert gen.pooled_line(None) is None


def test_a_report_10_without_its_counts_is_named(tmp_path):
    root = copy_checkout(tmp_path)
    worlds = root / "reports" / "10-worlds.json"
    h = json.loads(worlds.read_text())
    cid = next(iter(h["headline"]["claims"]))
    del h["headline"]["claims"][cid]["worlds"]
    worlds.write_text(json.dumps(h))
    out = generate("--check", root=root)
    assert out.returncode == 2
    assert "reports/10-worlds.json" in out.stderr and f"headline.claims.{cid}" in out.stderr


def test_the_readme_gives_each_claim_its_verdicts_world_0_and_worlds(tmp_path):
    """One row per claim: the main run's verdicts, world 0 over its seeds and k of N worlds
    with the interval, read off report 10 (a claim the family does not run says so)."""
    root = copy_checkout(tmp_path)
    worlds = root / "reports" / "10-worlds.json"
    h = json.loads(worlds.read_text())
    claims = h["headline"]["claims"]
    cid = next(c for c, e in claims.items() if not e.get("not_computed"))
    e = claims[cid]
    e["default_world"]["holds"], e["default_world"]["n"] = 3, 7
    e["worlds"].update(holds=11, n=24, holds_ci=[0.25, 0.67])
    e.setdefault("family_protocol", {})["valid"] = False
    e["seed_noise"] = {"half_range": 0.02, "holds": 1, "fails": 2, "within seed noise": 3}
    skipped = next(c for c in claims if c != cid)
    claims[skipped]["not_computed"] = "not run here"
    worlds.write_text(json.dumps(h))
    assert generate(root=root).returncode == 0
    rows = {r.split("|")[1].strip(): [c.strip() for c in r.split("|")[2:-1]]
            for r in (root / "README.md").read_text(encoding="utf-8").splitlines()
            if r.startswith("| ") and r.count("|") == 6}
    assert rows[cid][2:] == ["3 of 7 seeds", "11 of 24 [0.25, 0.67] (not judged); clear of "
                                             "seed noise: 1 hold, 2 fail (3 within)"]
    assert rows[skipped][2:] == ["—", "not run in the family"]


def _generator():
    import importlib.util
    spec = importlib.util.spec_from_file_location("docs_generate", GENERATE)
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


def test_the_ledger_sentence_gives_each_machine_once_with_its_worst_check():
    gen = _generator()
    amd = dict(cpu_model="AMD EPYC", cpu_vendor="AuthenticAMD", capability="AVX2",
               arithmetic="pinned", libraries={"torch": "2.13.0+cpu"})
    rows = [dict(amd, kind="verify-update", date="2026-12-24", leaves=100, differing_leaves=0),
            dict(amd, kind="verify", date="2026-12-25", leaves=120, differing_leaves=0),
            dict(amd, cpu_model="Intel Xeon", cpu_vendor="GenuineIntel", capability="AVX-512",
                 kind="verify", date="2026-12-26", leaves=120, differing_leaves=7)]
    line = gen.machines_line([("machines.json", {"machines": rows})])
    assert line.count("AMD EPYC") == 1 and line.count("Intel Xeon") == 1
    assert ("AMD EPYC (AuthenticAMD, AVX2, pinned): 2 checks (1 `verify-update`, 1 `verify`, "
            "2026-12-24 to 2026-12-25), 0 differing leaves in each, the last 0 of 120") in line
    assert "Intel Xeon (GenuineIntel, AVX-512, pinned): 1 check (" in line
    assert "at most 7 differing leaves, the last 7 of 120" in line
    # a generation the ledger names is told apart, with its family and L2
    zen = dict(amd, kind="verify", date="2026-12-27", leaves=120, differing_leaves=0,
               cpu_generation={"family": 26, "model": 2, "caches_kib": {"L2": 1024}})
    line = gen.machines_line([("machines.json", {"machines": rows + [zen]})])
    assert line.count("AMD EPYC") == 2
    assert "AMD EPYC (AuthenticAMD, family 26, AVX2, L2 1,024 KiB, pinned): 1 check (" in line
    # other library versions make another machine: its numbers need not agree
    rows[1]["libraries"] = {"torch": "2.14.1+cpu"}
    assert gen.machines_line([("machines.json", {"machines": rows})]).count("AMD EPYC") == 2
    assert gen.machines_line([("machines.json", {"machines": []})]) is None


def test_the_seed_range_sentence_reads_the_lstm_rows_of_report_03():
    gen = _generator()
    summary = [dict(model="lstm", feature_set="f5", metric="pooled_auroc", range=0.0026911),
               dict(model="lstm", feature_set="f6", metric="pooled_auroc", range=0.0051883),
               dict(model="lstm", feature_set="f5", metric="sequence_auroc", range=4.925e-05),
               dict(model="mlp", feature_set="f5", metric="pooled_auroc", range=0.0048)]
    line = gen.seed_range_line({"summary": summary, "seeds": [0, 1, 2]})
    assert "(seeds 0, 1, 2," in line
    assert "pooled AUROC f5 0.0027, f6 0.0052; sequence AUROC f5 0.000049." in line
    assert "0.0048" not in line                             # the MLP is not the LSTM
    assert gen.seed_range_line({"summary": summary[3:]}) is None
    assert gen.seed_range_line(None) is None


def test_the_run_sentence_names_each_kept_reports_commit():
    gen = _generator()
    assert gen.kept_phrase({"notebooks": [{"notebook": "00-data"}]}) == ""
    one = {"notebooks": [{"notebook": "00-data"}],
           "kept": {"01-labeling": {"commit": "aaa1111"}, "02-features": {"commit": "aaa1111"}}}
    assert gen.kept_phrase(one) == (" for 00-data only; the other 2 reports are kept from "
                                    "commit aaa1111")
    two = {"notebooks": [{"notebook": "00-data"}, {"notebook": "03-per-bin-auroc"}],
           "kept": {"10-worlds": {"commit": "bbb2222"}, "01-labeling": {"commit": "aaa1111"},
                    "02-features": {"commit": "aaa1111"}}}
    assert gen.kept_phrase(two) == (" for 00-data, 03-per-bin-auroc only; the other 3 reports "
                                    "are kept from earlier commits (01, 02 from aaa1111; 10 "
                                    "from bbb2222)")
