"""Every notebook, executed with papermill in quick mode through ``intent.report`` as
``make reproduce QUICK=1`` does, into the same directory (``reports/quick/``: ``make reproduce
QUICK=1`` after ``make test`` finds this tree's run there and runs nothing): each HTML report
exists, holds figures and tables, has no error output, the headline JSON and the claims table were
computed; the index page is rendered in headless Chromium and its links resolve. The notebook
sources (jupytext percent scripts ``notebooks/NN-topic.py``) show their defaults as literals."""
from __future__ import annotations

import ast
import json
import math
import re
import subprocess
from pathlib import Path
from urllib.parse import unquote, urlparse

import pandas as pd
import pytest

from intent import config, evaluate, features, report, study
from intent.config import NOTEBOOKS_DIR, QUICK_PLACE_SEQUENCES, QUICK_PLACES
from intent.evaluate.forecasts import ANTICIPATION_CONTROLS
from intent.study import claims, family_claims

from conftest import chromium, page_requests

pytestmark = pytest.mark.slow
NOTEBOOKS = [p.stem for p in report.notebooks()]
#: the study's notebooks whose every figure is numbered and captioned by plots.figure
STUDY = ("00-data", "01-labeling", "02-feature-ablation", "03-per-bin-auroc",
         "04-sequence-level", "05-ssl-days", "06-robot-scenarios", "07-deployment",
         "08-real-recordings", "09-anticipation", "10-worlds")
#: the notebooks on recordings of real people, whatever DATA is
REAL = ("08-real-recordings", "09-anticipation")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                  "--disable-background-networking"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    if not NOTEBOOKS:
        pytest.skip("no notebooks in notebooks/")
    out = report.QUICK_REPORTS_DIR
    res = report.run_all("coffee", 0, True, out_dir=out, echo=None)
    return res, out


def _sources():
    return {p.stem: report.read_notebook(p) for p in sorted(NOTEBOOKS_DIR.glob("[0-9][0-9]-*.py"))}


def test_notebooks_have_a_parameters_cell():
    sources = _sources()
    assert set(NOTEBOOKS) | set(report.INTERACTIVE_NOTEBOOKS) == set(sources)
    for name, nb in sources.items():
        tagged = [i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", [])]
        assert tagged == [1], f"{name}: cell 2 must be the one tagged 'parameters'"
        params = nb.cells[1].source
        for p in ("DATA", "SEED", "QUICK"):
            assert re.search(rf"^{p}\s*=", params, re.M), f"{name}: parameter {p} missing"


def parameter_problems(source: str) -> list[str]:
    """What keeps a parameters cell from showing plain defaults: each statement must assign a
    literal (number, string, list, None...) to one UPPER_CASE name."""
    problems = []
    for node in ast.parse(source).body:
        target = node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1 \
            else None
        if not (isinstance(target, ast.Name) and target.id.isupper()):
            problems.append(f"line {node.lineno}: not NAME = literal")
            continue
        try:
            ast.literal_eval(node.value)
        except ValueError:
            problems.append(f"line {node.lineno}: {target.id} is not a literal "
                            f"({ast.unparse(node.value)})")
    return problems


def parameter_values(source: str) -> dict:
    return {n.targets[0].id: ast.literal_eval(n.value) for n in ast.parse(source).body}


def protocol_sizes_calls(source: str) -> dict:
    """``study.protocol_sizes(QUICK, n_folds=N_FOLDS, ...)`` in a cell -> {setting: name}."""
    return {kw.arg: kw.value.id for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "protocol_sizes"
            for kw in node.keywords}


def test_parameter_check_flags_computed_defaults():
    assert parameter_problems('N_FOLDS = 5\nMODELS = ["lc", "rf"]\nPLACES = None') == []
    assert parameter_problems("N_DAYS = paper.SSL_N_DAYS") == \
        ["line 1: N_DAYS is not a literal (paper.SSL_N_DAYS)"]
    assert parameter_problems("N_FOLDS = 2 if QUICK else 5\nimport intent") == \
        ["line 1: N_FOLDS is not a literal (2 if QUICK else 5)", "line 2: not NAME = literal"]


def test_parameters_are_literals_and_the_protocol_defaults():
    """Every parameter is a literal; those the next cell passes to study.protocol_sizes are
    the full run's protocol sizes, and quick mode turns them into exactly QUICK_SETTINGS."""
    full = config.FULL_SETTINGS
    sized = set()
    for name, nb in _sources().items():
        params = nb.cells[1].source
        assert parameter_problems(params) == [], (name, parameter_problems(params))
        values = parameter_values(params)
        calls = protocol_sizes_calls(nb.cells[2].source)
        for setting, param in calls.items():
            assert values[param] == full[setting], f"{name}: {param} = {values[param]!r}"
        if calls:
            sizes = {k: values[p] for k, p in calls.items()}
            quick = study.protocol_sizes(True, **sizes)
            assert list(quick if len(sizes) > 1 else [quick]) == \
                [config.QUICK_SETTINGS[k] for k in sizes]
            sized |= set(calls)
    assert {"n_folds", "n_boot", "n_boot_seq", "n_days", "n_runs", "waiter_days",
            "sensitivity_sequences"} == sized


def test_worlds_notebook_shows_the_family_protocol_defaults():
    """Report 10's parameters are the full family protocol's sizes (quick mode turns them into
    the quick family's, see study.family_protocol)."""
    values = parameter_values(_sources()["10-worlds"].cells[1].source)
    full = study.FAMILY_PROTOCOL[False]
    assert (values["N_WORLDS"], values["COFFEE_SEQUENCES"], values["N_FOLDS"],
            values["N_BOOT"], values["N_BOOT_SEQ"]) == \
        (full.n_worlds, full.coffee_sequences, full.n_folds, full.n_boot, full.n_boot_seq)
    assert values["N_NOISE_DRAWS"] == family_claims.NOISE_DRAWS[False]
    assert study.family_protocol(True, n_worlds=values["N_WORLDS"], n_folds=values["N_FOLDS"],
                                 coffee_sequences=values["COFFEE_SEQUENCES"],
                                 n_boot=values["N_BOOT"], n_boot_seq=values["N_BOOT_SEQ"]) == \
        study.FAMILY_PROTOCOL[True]


def test_worlds_report_counts_every_claim_over_its_worlds(quick_run):
    """Report 10 judged every claim in each world of the quick family, on both views; the
    counts reach claims.json and the index; its fits are in the run's census."""
    res, out = quick_run
    table = json.loads((out / "claims.json").read_text())
    assert table["schema_version"] >= 4
    head = json.loads((out / "10-worlds.json").read_text())
    h = head["headline"]
    n = study.FAMILY_PROTOCOL[True].n_worlds
    k = study.FAMILY_PROTOCOL[True].reference_seeds
    assert h["n_worlds"] == n and len(h["design"]) == n
    # world 0 once per training seed, then the N worlds
    assert [w["world"] for w in h["worlds"]] == [0] * k + list(range(1, n + 1))
    assert [w["train seed"] for w in h["worlds"][:k]] == list(range(k))
    # every reading of every world is exported for the audit
    assert {(r["world"], r["train_seed"]) for r in h["per_world"]} == \
        {(w["world"], w["train seed"]) for w in h["worlds"]}
    rows = {c["id"]: c for c in table["claims"]}
    assert set(h["claims"]) == set(rows)
    for cid, c in rows.items():
        w = c["worlds"]
        assert w["n"] == n and sum(w[k] for k in ("holds", "not informative", "fails",
                                                  "not available")) == n, cid
        assert w["decided_by"] == "none"          # 2 worlds cannot decide anything
        assert len(w["holds_ci"]) == 2 and w["holds_ci"][0] <= w["holds"] / n <= w["holds_ci"][1]
        assert h["claims"][cid]["default_world"]["n"] == k, cid
        if c["anticipation"] is not None:
            assert c["anticipation"]["worlds"]["n"] == n, cid
    for cid in study.NOT_IN_FAMILY:
        assert rows[cid]["worlds"]["not available"] == n and rows[cid]["worlds_not_computed"]
    index = (out / "index.html").read_text()
    assert index.count(f"of {n} worlds") >= len(rows) and 'id="worlds-paragraph"' in index
    steps = {f["step"] for f in head["fits"]}
    assert {"family ablation fits", "family waiter fits"} <= steps
    # the training-seed spread is report 03's, counted in its census
    h03 = json.loads((out / "03-per-bin-auroc.json").read_text())
    spread = pd.DataFrame(h03["headline"]["training_seed_spread"]["rows"])
    assert set(spread["seed"]) == {0, 1} and len(spread) == 2 * len(study.SPREAD_CONFIGS)
    assert any(f["step"].startswith("spread ") for f in h03["fits"])


def test_protocol_sizes():
    assert study.protocol_sizes(False, n_days=10, n_runs=20) == (10, 20)
    assert study.protocol_sizes(True, n_days=10, n_runs=20) == (6, 1)
    assert study.protocol_sizes(True, n_folds=3) == 3          # set by hand: kept
    assert study.protocol_sizes(True, n_boot=200) == 0
    with pytest.raises(KeyError, match="n_fold.*the settings are"):
        study.protocol_sizes(False, n_fold=5)


def test_every_notebook_ran(quick_run):
    res, out = quick_run
    failed = [r.error for r in res.results if not r.ok]
    assert not failed, "\n".join(failed)
    assert [r.name for r in res.results] == NOTEBOOKS
    assert set(STUDY) <= set(NOTEBOOKS)


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_report_html(quick_run, name):
    res, out = quick_run
    html_path = out / f"{name}.html"
    assert html_path.exists(), f"{name}.html was not written"
    html = html_path.read_text()
    assert html_path.stat().st_size < report.MAX_REPORT_BYTES
    n_fig = html.count('class="jp-RenderedImage') + html.count('<figure class="intent-figure"')
    n_tab = html.count("<table")
    assert n_fig >= 1, f"{name}: no figure in the report"
    if name in STUDY:
        assert n_tab >= 1, f"{name}: no table in the report"
        # every figure numbered, captioned and described (plots.figure), none left bare
        nums = [int(n) for n in re.findall(r"<figcaption><b>Figure (\d+)\.</b>", html)]
        assert nums and nums == list(range(1, len(nums) + 1)), f"{name}: figure numbers {nums}"
        assert "No description has been provided" not in html, f"{name}: image without alt"
        assert 'class="jp-RenderedImage' not in html, f"{name}: a figure not via plots.figure"
        assert len(re.findall(r'<img[^>]*\balt="Figure \d+\. ', html)) == len(nums)
    assert "data:image/png;base64," in html          # figures embedded (readable offline)
    assert "Traceback" not in html and 'data-mime-type="application/vnd.jupyter.stderr"' \
        not in html, f"{name}: error output in the report"
    if name in REAL and "<b>RECORDED</b> data" in html:
        assert "SIMULATED data:" not in html      # the header names the real recordings
    else:
        assert "SIMULATED" in html
    assert "git commit" in html and "SEED=0" in html
    assert "import intent" not in html                # code cells hidden
    for stray in ("PosixPath(", "&lt;Figure size", "&lt;Axes"):  # no stray reprs
        assert stray not in html, f"{name}: stray output {stray!r}"


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_headline_json(quick_run, name):
    res, out = quick_run
    head = json.loads((out / f"{name}.json").read_text())
    assert head["run_id"] == res.run_id and head["params"]["QUICK"] is True
    assert isinstance(head["headline"], dict) and head["headline"]
    for key in claims.HEADLINE_KEYS.get(name, ()):
        assert key in head["headline"], f"{name}: headline lacks {key!r} (read by the claims)"


def test_claims_table_computed(quick_run):
    res, out = quick_run
    table = json.loads((out / "claims.json").read_text())
    assert table["complete"] is True and table["run_id"] == res.run_id
    rows = {c["id"]: c for c in table["claims"]}
    assert len(rows) >= 16 and "?" not in rows, [c["measured_text"] for c in rows.values()]
    assert sum(table["verdicts"].values()) == len(rows)
    heads = {p.stem: json.loads(p.read_text())["headline"] for p in out.glob("[0-9][0-9]-*.json")}
    for c in rows.values():
        assert c["verdict"] in claims.VERDICTS and c["paper_text"] and c["rule"]
        assert c["controls"] or c["verdict"] == "not available", f"claim {c['id']}: no control"
        # no claim whose control passes may be reported as holding
        if any(x["rule_holds"] for x in c["controls"]):
            assert c["verdict"] != "holds", c
        if c["verdict"] in ("holds", "not informative"):
            assert c["measured"] is not None, c
        if c["verdict"] != "not available":
            assert c["measured_text"] not in ("", "not measured"), c
    # every claim is judged twice; the reading before arrival reads the notebooks' view blocks
    assert table["schema_version"] >= 3 and set(table["verdicts_anticipation"]) >= {"none"}
    for c in rows.values():
        assert "anticipation" in c and (c["anticipation"] is not None or c["anticipation_why"])
    view04 = heads["04-sequence-level"]["anticipation_view"]
    assert rows["6"]["anticipation"]["measured"] == view04["sequence_auroc"]
    assert rows["10"]["anticipation"]["measured"] == \
        heads["06-robot-scenarios"]["anticipation_view"]["transfer_auroc"]
    assert view04["zero_by_construction"] == ["dwell_so_far", "still_near"]
    assert "dwell_so_far" not in view04["controls"] and "lstm_f1" in view04["controls"]
    assert {"19a", "19b", "19c"} <= set(rows)
    # the claims read the very numbers the notebooks wrote
    assert rows["6"]["measured"] == heads["04-sequence-level"]["sequence_auroc"]
    assert rows["10"]["measured"] == heads["06-robot-scenarios"]["transfer_auroc"]
    lstm_f1 = heads["03-per-bin-auroc"]["per_bin_mean"]["lstm"]["f1"]
    assert rows["3"]["measured"] == lstm_f1
    # controls are what they say: random scores are at chance on the samples; at sequence level
    # `elapsed` is the length cue (its sequence AUROC is that of the sequences' durations, read
    # off the data here) and `dwell_so_far` the presence cue (that of each sequence's time within
    # 1 m); the claims read them, and never the learnt-sign time control, which 04 lists with
    # its reason when its sequence scores cannot rank sequences
    pooled = heads["02-feature-ablation"]["pooled_auroc"]
    assert abs(pooled["random"]["control"] - 0.5) < 0.03
    assert abs(heads["03-per-bin-auroc"]["per_bin_mean"]["random"]["control"] - 0.5) < 0.05
    ctl = heads["04-sequence-level"]["controls"]
    assert set(ctl) == set(evaluate.CONTROLS)
    import numpy as np
    from sklearn.metrics import roc_auc_score
    src = json.loads((out / "04-sequence-level.json").read_text())["sources"][0]
    lab = study.load_data(src["spec"], seed=src["seed"],
                          n_sequences=src["n_sequences_requested"]).labelled
    s = lab.samples
    y = lab.sequences.set_index("sequence_id")["label"]
    dur = s.groupby("sequence_id")["t"].max() - s.groupby("sequence_id")["t"].min()
    near = s.assign(w=features.time_near_so_far(s)).groupby("sequence_id")["w"].max()
    for name, cue in (("elapsed", dur), ("dwell_so_far", near)):
        p = (cue / (cue + 10.0)).astype(np.float32)
        assert ctl[name]["auroc"] == pytest.approx(roc_auc_score(y.reindex(p.index), p)), name
    for cid in ("6", "7"):
        names = [x["name"] for x in rows[cid]["controls"]]
        assert "time_since_start" not in names and {"elapsed", "dwell_so_far"} <= set(names)
    why = ctl["time_since_start"]["degenerate"]
    assert why is None or "sequence scores" in why
    # self-labels: simulated data carry ground truth, so the quality claim is evaluated
    q = heads["01-labeling"]["label_quality"]["heuristic"]
    assert 0 < q["precision"] <= 1 and 0 < q["recall"] <= 1
    assert rows["15"]["verdict"] != "not available"
    index = (out / "index.html").read_text()
    assert index.count("<tr>") >= len(rows) + 2 and 'id="disagreement"' in index
    assert "THIS RUN FAILED" not in index


def test_real_recordings_report(quick_run):
    """08 on the shipped recordings (DATA=coffee does not matter): quick mode studies two of
    the three qualifying places (QUICK_PLACES) and says so; their counts on both views, f1/f3
    only, the left-out places, the transfer between every ordered pair, the ROS4HRI bags
    beside them, and the second claims table."""
    res, out = quick_run
    head = json.loads((out / "08-real-recordings.json").read_text())["headline"]
    if head.get("skipped"):
        assert "not available" in head["skipped"]
        pytest.skip(head["skipped"])
    assert set(head["places"]) == set(QUICK_PLACES) == {"students01_stand", "edin_staircase"}
    z = head["places"]["students01_stand"]
    assert z["counts"]["sequences"] == 177 and z["counts"]["positives"] == 34
    assert z["counts"]["positives_before_arrival"] == 32
    # quick mode studies every k-th of the staircase's 1239 sequences (at most
    # QUICK_PLACE_SEQUENCES of them), and says so
    k = math.ceil(1239 / QUICK_PLACE_SEQUENCES)
    e = head["places"]["edin_staircase"]["counts"]
    assert (e["sequences"], e["fragments_dropped"]) == (math.ceil(1239 / k), 4)
    notes = json.loads((out / "08-real-recordings.json").read_text())["notes"]
    assert any(f"{math.ceil(1239 / k)} of 1239 sequences (every {k}th" in n for n in notes)
    assert any("quick mode studies 2 of the 3 qualifying places" in n
               and "zara_door only in the full run" in n for n in notes)
    assert set(z["numbers"]["pooled_auroc"]["lc"]) == {"f1", "f3"}
    assert "engagement" not in z["numbers"]["pooled_auroc"]
    assert set(z["claims"]) == {"1", "3", "18a", "18b", "7", "8"}
    assert all(c["verdict"] in claims.VERDICTS for c in z["claims"].values())
    # every claim read before arrival too (or why not)
    assert all(c["anticipation"]["verdict"] in claims.VERDICTS + (None,)
               for c in z["claims"].values())
    assert any(c["anticipation"]["verdict"] for c in z["claims"].values())
    left = {x["place"]: x["positives"] for x in head["left_out"]}
    assert left == {"eth_hotel_bench": 7, "eth_hotel_tram_side": 11, "eth_hotel_waiting": 12,
                    "zara01_door": 9, "zara02_door": 21, "edin_01Jul_staircase": 20,
                    "edin_24Aug_staircase": 22, "zara_door": 30}
    status = {x["place"]: x["status"] for x in head["left_out"]}
    assert status["zara_door"].endswith("studied in the full run only (quick mode)")
    names = sorted(head["places"])
    assert set(head["transfer"]) == {f"{a} -> {b}" for a in names for b in names if a != b}
    for block in head["transfer"].values():
        assert "anticipation_view" in block["lstm_f3"]
        assert "anticipation_view" not in block["dwell_so_far"]     # zero before arrival
    assert "ordered pairs" in head["transfer_summary"]
    bags = head["ros4hri"]["auroc"]
    if bags:                                    # the bags are in ../shared/data
        assert {"engagement baseline (mean score)",
                "control: distance alone (closer = engaged)",
                "control: random scores (seed)"} <= set(bags)
    table = json.loads((out / "claims.json").read_text())
    real = {r["id"]: r for r in table["real_claims"]}
    assert real["3"]["places"]["students01_stand"]["measured"] == \
        z["numbers"]["per_bin_mean"]["lstm"]["f1"]
    # the simulated column is the simulated table's own claim
    sim = {c["id"]: c for c in table["claims"]}
    assert real["1"]["simulated"]["measured"] == sim["1"]["measured"]
    index = (out / "index.html").read_text()
    assert 'id="real-claims"' in index and "zara_door" in index and "edin_staircase" in index
    assert "before arrival" in index and ('id="real-bags"' in index) == bool(bags)
    html = (out / "08-real-recordings.html").read_text()
    assert "<b>RECORDED</b> data" in html and "no orientation" in html.lower()

_chromium = chromium


ANTICIPATION_REPORTS = {"04-sequence-level": ({"coffee"}, ("lstm_f5", "lstm_f1", "lc_f1")),
                        "06-robot-scenarios": ({"waiter", "info"},
                                               ("lstm_f5", "lstm_f1", "lc_f5", "rf_f5", "mlp_f5")),
                        "09-anticipation": ({"students01_stand", "edin_staircase"},
                                               ("lstm_f3", "lc_f1", "mlp_f3", "rf_f3",
                                                "hgb_fa_2s", "hgb_f3a_2s", "lstm_fa_2s"))}


@pytest.mark.parametrize("name", sorted(ANTICIPATION_REPORTS))
def test_anticipation_records_of_every_place(quick_run, name):
    """Every place has records at h = 0, 2, 3 s for the six controls and the paper's models,
    with every key; the random control's matched AUROC is its chance level, 0.5."""
    res, out = quick_run
    head = json.loads((out / f"{name}.json").read_text())["headline"]
    if head.get("skipped"):
        pytest.skip(head["skipped"])
    places, models = ANTICIPATION_REPORTS[name]
    recs = head["anticipation"]
    assert {r["place"] for r in recs} == places
    keys = {"place", "source", "predictor", "setting", "horizon_s", "auroc_matched", "auroc_ci",
            "detected_at_fa10", "median_lead_s", "n_interacting", "n_passers", "enough"}
    assert all(keys <= set(r) for r in recs)
    for place in places:
        for h in (0.0, 2.0, 3.0):
            have = {r["predictor"] for r in recs if r["place"] == place and r["horizon_s"] == h}
            assert set(ANTICIPATION_CONTROLS) <= have, (place, h)
            assert set(models) <= have, (place, h)
    for r in recs:
        if r["predictor"] == "random" and r["auroc_matched"] is not None:
            assert 0.45 <= r["auroc_matched"] <= 0.55, r
        assert r["enough"] == (r["n_interacting"] >= 10)
    if name == "09-anticipation":
        assert {r["setting"] for r in recs} == {"in_place", "untrained", "transfer",
                                                "sim_to_real"}
        assert {r["source"] for r in recs} == {"real"}
        # the anticipators trained elsewhere: on the other places pooled, and on simulation
        elsewhere = {(r["place"], r["setting"], r["predictor"]) for r in recs
                     if r["horizon_s"] == 2.0}
        for place in places:
            assert (place, "transfer", "hgb_fa_2s from the other places") in elsewhere
            assert (place, "sim_to_real", "hgb_fa_2s from simulation") in elsewhere
        # the pooled transfer rule: one row per anticipator and per control, on the places
        # whose 2 s windows hold enough people
        pooled = head["anticipation_pooled"]
        names = {r["predictor"] for r in pooled["rows"]}
        assert "random" in names and pooled["level"] == 0.9
        assert set(pooled["places"]) | set(pooled["left_out"]) == set(places)
        for r in pooled["rows"]:
            assert r["replicates"] + r["dropped"] == r["n_boot"]


def test_tables_as_csv_beside_each_report(quick_run):
    """Every table of a report has its CSV beside it, linked under the table; the index links
    every headline JSON."""
    res, out = quick_run
    index = (out / "index.html").read_text()
    for name in NOTEBOOKS:
        html = (out / f"{name}.html").read_text()
        head = json.loads((out / f"{name}.json").read_text())
        files = [t["file"] for t in head["tables"]]
        if name in STUDY:
            assert files, f"{name}: no table written as CSV"
        for f in files:
            assert (out / f).stat().st_size > 0 and f'href="{f}"' in html, f
        assert f'href="{name}.json"' in index
        assert report.external_urls(html) == [], name


def test_reports_make_no_request_offline(quick_run, tmp_path):
    """Each report loaded in Chromium with the network disabled requests nothing outside its
    own file (Chromium's net log)."""
    exe = _chromium()
    if exe is None:
        pytest.skip("headless Chromium is not installed")
    res, out = quick_run
    for name in NOTEBOOKS:
        dom, urls = page_requests(exe, out / f"{name}.html", tmp_path)
        assert urls == [], (name, urls)
        # as rendered by the browser: numbered captions with real alt text, a CSV link under
        # every table, never nbconvert's placeholder alt
        assert '<figcaption><b>Figure 1.</b>' in dom, name
        alts = re.findall(r'<img[^>]* alt="([^"]*)"', dom)
        assert alts and all(a.startswith("Figure ") for a in alts), (name, alts[:3])
        assert "No description has been provided" not in dom, name
        n_tables = len(re.findall(r"<table", dom))
        n_csv = len(re.findall(r'href="[^"]*table-\d\d[^"]*\.csv"', dom))
        assert n_csv >= 1 if n_tables else n_csv == 0, (name, n_tables, n_csv)
    dom, urls = page_requests(exe, out / "index.html", tmp_path)
    assert urls == [] and 'id="commit-warning"' in dom


def test_explorer_notebook_runs(quick_run, tmp_path, monkeypatch):
    """12-explore (JupyterLab only, not in the reports) runs headless on the quick run's cached
    predictions; its widget-free numbers are intent.explore's. Its code cells are executed in
    this process, in order, with QUICK = True injected after the parameters cell as papermill
    does: the widgets are built (no frontend shows them), and there is no kernel whose
    message exchange with a headless client could stall (it did, intermittently, under
    papermill: the kernel idle, the client waiting)."""
    import matplotlib

    matplotlib.use("Agg")
    res, out = quick_run
    name = report.INTERACTIVE_NOTEBOOKS[0]
    assert name not in NOTEBOOKS and f"{name}.html" not in {p.name for p in out.iterdir()}
    assert 'id="explorer"' in (out / "index.html").read_text()
    monkeypatch.setenv(study.ENV_OUT, str(tmp_path))
    monkeypatch.setenv(study.ENV_HEADLESS, "1")
    monkeypatch.chdir(NOTEBOOKS_DIR)
    # the cache counters are per process: count this notebook's fits only, not earlier tests'
    from intent.evaluate import census
    from intent.study import data as study_data

    for counters in (census._CACHE_STATS, study_data._DATA_STATS):
        for k in list(counters):
            monkeypatch.setitem(counters, k, 0)
    nb = report.read_notebook(NOTEBOOKS_DIR / f"{name}.py")
    ns: dict = {"__name__": "__main__"}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        exec(compile(cell.source, f"{name}.py", "exec"), ns)
        if "parameters" in cell.metadata.get("tags", []):
            ns["QUICK"] = True
    head = json.loads((tmp_path / f"{name}.json").read_text())
    assert head["cache"]["fits_run"] == 0 and head["cache"]["fits_cached"] > 0
    s = head["headline"]["summary"]
    assert s["threshold"] == 0.86 and 0 <= s["recall"] <= 1


def test_index_renders_in_chromium_and_links_resolve(quick_run):
    exe = _chromium()
    if exe is None:
        pytest.skip("headless Chromium is not installed (Debian: apt-get install chromium "
                    "chromium-driver; .ci/run installs it)")
    res, out = quick_run
    index = out / "index.html"
    p = subprocess.run([exe, *CHROMIUM_FLAGS, "--dump-dom", index.as_uri()],
                       capture_output=True, text=True, timeout=120)
    dom = p.stdout
    assert p.returncode == 0 and "<table" in dom, p.stderr[-2000:]
    assert 'id="claims"' in dom
    links = re.findall(r'href="([^"]+)"', dom)
    local = [l for l in links if not urlparse(l).scheme or urlparse(l).scheme == "file"]
    assert len(local) >= len(NOTEBOOKS)
    for link in local:
        target = out / unquote(urlparse(link).path) if not urlparse(link).scheme \
            else Path(unquote(urlparse(link).path))
        assert target.exists(), f"index.html links to {link}, which does not exist"
    for name in NOTEBOOKS:
        assert f"{name}.html" in local


def _position_only_recording(path):
    """A small recording without yaw columns: people walking up to the robot and staying
    (interacting), or crossing in front of it."""
    import numpy as np
    import pandas as pd

    import intent

    rng = np.random.default_rng(0)
    parts, t0 = [], 0.0
    for i in range(40):
        rate = 30.0
        if i % 2:
            speed, x0, x_stop = rng.uniform(1.0, 1.5), 5.0, rng.uniform(0.4, 0.8)
            t1 = np.arange(0.0, (x0 - x_stop) / speed, 1 / rate)
            t2 = np.arange(t1[-1] + 1 / rate, t1[-1] + 7.0, 1 / rate)
            x = np.r_[x0 - speed * t1, np.full(len(t2), x_stop)]
            t = np.r_[t1, t2]
            y = np.full(len(t), rng.uniform(-0.5, 0.5))
        else:
            speed, lat = rng.uniform(1.1, 1.5), rng.uniform(0.8, 3.0)
            t = np.arange(0.0, 12.0 / speed, 1 / rate)
            x, y = np.full(len(t), lat), -6.0 + speed * t
        parts.append(pd.DataFrame({"track_id": i, "t": t + t0, "x": x, "y": y}))
        t0 += 20.0
    intent.write_tracks(pd.concat(parts, ignore_index=True), path)
    return path


def test_recording_without_yaw_or_truth(tmp_path):
    """DATA = a position-only recording: the notebooks that need what it lacks say so."""
    rec = _position_only_recording(tmp_path / "walks.parquet")
    out = tmp_path / "reports"
    res = report.run_all(str(rec), 0, True, out_dir=out, only=["00", "01", "02"], echo=None)
    assert res.ok, [r.error for r in res.results if not r.ok]
    data_html = (out / "00-data.html").read_text()
    assert "RECORDED" in data_html and "SIMULATED data:" not in data_html
    assert "no head yaw in these data" in data_html or "head yaw available" in data_html
    assert "no ground truth" in (out / "01-labeling.html").read_text()
    abl = json.loads((out / "02-feature-ablation.json").read_text())
    assert set(abl["headline"]["pooled_auroc"]["lc"]) == {"f1", "f3"}
    assert any("f2" in n and "lack" in n for n in abl["notes"])


def test_every_report_runs_on_a_position_only_shared_recording(tmp_path):
    """The quick study end to end on a real position-only recording (ETH Hotel converted at its
    waiting place, as `python -m intent convert` writes it): every notebook finishes, the
    sections needing yaw or several days say so, and the index lists what each skipped."""
    from intent.config import SHARED_DATA_DIR
    from intent.formats import read_trajectories, to_robot_frame
    from intent import places

    src = SHARED_DATA_DIR / "eth_hotel" / "obsmat.txt"
    if not src.exists():
        pytest.skip(f"needs the ETH Hotel recording in {src.parent} (../shared is absent)")
    place = places.get_place("eth_hotel_waiting")
    rec = tmp_path / "hotel_wait.csv"
    intent_tracks = to_robot_frame(read_trajectories(src, fps=place.fps),
                                   robot_xy=place.origin_xy_m, robot_yaw_rad=place.heading_rad,
                                   world_right_handed=place.world_right_handed)
    intent_tracks.to_csv(rec, index=False)
    out = tmp_path / "reports"
    res = report.run_all(str(rec), 0, True, out_dir=out, echo=None, keep_going=True)
    assert res.ok, [r.error for r in res.results if not r.ok]
    names = {p.stem for p in NOTEBOOKS_DIR.glob("[0-9][0-9]-*.py")} - set(config.INTERACTIVE_NOTEBOOKS)
    assert {p.stem for p in out.glob("[0-9][0-9]-*.html")} == names
    skipped = {n: json.loads((out / f"{n}.json").read_text())["skipped"] for n in names}
    assert any("f5" in t and "yaw" in t for t in skipped["03-per-bin-auroc"])
    assert any("several days" in t for t in skipped["07-deployment"])
    index = (out / "index.html").read_text()
    assert index.count("skipped: ") >= 3


def _compare_runs(a, b) -> dict:
    """benchmarks/bench_arithmetic.compare_runs: the headline leaves of two runs' reports."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "bench_arithmetic", NOTEBOOKS_DIR.parent / "benchmarks" / "bench_arithmetic.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.compare_runs(a, b)


def test_scheduled_and_sequential_runs_give_the_same_numbers(quick_run, tmp_path, monkeypatch):
    """The scheduler changes when notebooks run, never what they compute. Reports
    00 and 06 (neither reads the other: they run side by side) from two empty caches, once
    scheduled and once sequential: their headlines equal leaf for leaf, and run.json shows
    the two overlapping in the scheduled run only."""
    runs = {}
    for mode in ("scheduled", "sequential"):
        monkeypatch.setenv("INTENT_CACHE_DIR", str(tmp_path / f"cache-{mode}"))
        out = tmp_path / mode
        res = report.run_all("coffee", 0, True, out_dir=out, only=["00", "06"], echo=None,
                             sequential=mode == "sequential")
        assert res.ok, [r.error for r in res.results]
        runs[mode] = {r["notebook"]: r for r in json.loads((out / "run.json").read_text())["notebooks"]}
    same = _compare_runs(tmp_path / "sequential", tmp_path / "scheduled")
    assert same["differ"] == 0 and same["leaves"] > 50, same
    assert set(same["per_report"]) == {"00-data", "06-robot-scenarios"}
    a, b = runs["scheduled"]["00-data"], runs["scheduled"]["06-robot-scenarios"]
    assert a["start_s"] < b["end_s"] and b["start_s"] < a["end_s"]       # side by side
    a, b = runs["sequential"]["00-data"], runs["sequential"]["06-robot-scenarios"]
    assert a["end_s"] <= b["start_s"]                                     # one after another
