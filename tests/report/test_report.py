"""The report machinery (intent.report, intent.study.run and intent.study.claims) on tiny synthetic notebooks: headers,
embedded figures, hidden code, failure naming the notebook and cell, no partial report left
looking complete, the claims table computed from headline JSON."""
from __future__ import annotations

import json
import subprocess
import sys

import jupytext
import nbformat
import pytest

from conftest import chromium, claim_headlines, page_requests, real_headlines
from intent import config, report, study
from intent.report import execute, provenance
from intent.study import claims, paper

IMPORTS = "from intent import study\nfrom intent.study import plots\nimport matplotlib.pyplot as plt\nimport pandas as pd"
PARAMS = 'DATA = "coffee"\nSEED = 0\nQUICK = False'


def _nb(path, body: list[str], finish: bool = True, name: str | None = None, reads=()):
    name = name or path.stem
    cells = [nbformat.v4.new_code_cell(IMPORTS),
             nbformat.v4.new_code_cell(PARAMS, metadata={"tags": ["parameters"]}),
             nbformat.v4.new_code_cell(f'run = study.start("{name}", globals(), reads={tuple(reads)!r})'),
             nbformat.v4.new_markdown_cell("## A section\nOne sentence comparing with the paper.")]
    cells += [nbformat.v4.new_code_cell(b) for b in body]
    if finish:
        cells.append(nbformat.v4.new_code_cell('run.finish({"summary": {"answer": 42.0}})'))
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    jupytext.write(nb, str(path))  # a jupytext percent script, as notebooks/NN-topic.py


FIGURE = "fig, ax = plt.subplots(); ax.plot([0, 1], [0, 1]); secret_code_marker = 1"
TABLE = 'pd.DataFrame({"auroc": [0.5, 0.9]}, index=["f1", "f5"])'
NAMED_TABLE = ('run.table(pd.DataFrame({"n": [3, 4], "auroc": [0.123456789, 0.5]}, '
               'index=["lc", "rf"]).style.format(precision=2), "AUROC by model", '
               '"Pooled AUROC of two models.")')


@pytest.fixture(scope="module")
def two_notebook_run(tmp_path_factory):
    """One notebook that works, one whose 6th cell raises; a stale report of the second."""
    d = tmp_path_factory.mktemp("nbs")
    out = tmp_path_factory.mktemp("out")
    _nb(d / "00-good.py", [FIGURE, TABLE, NAMED_TABLE])
    _nb(d / "01-bad.py", [TABLE, "raise ValueError('boom in a cell')"])
    _nb(d / "02-after.py", [TABLE], reads=("01-bad",))   # reads the failing one: not run
    (out / "01-bad.html").write_text("<html>stale report of an earlier run</html>")
    (out / "02-after.html").write_text("<html>stale</html>")
    res = report.run_all("coffee", 3, True, out_dir=out, nb_dir=d, echo=None)
    return res, out


@pytest.mark.slow
def test_good_notebook_report(two_notebook_run):
    res, out = two_notebook_run
    good = res.results[0]
    assert good.ok and good.name == "00-good"
    html = (out / "00-good.html").read_text()
    assert "SIMULATED" in html                          # the data are said to be simulated
    assert "SEED=3" in html and "QUICK=True" in html    # the parameters
    assert "git commit" in html and res.run_id in html  # provenance
    assert html.count('class="jp-RenderedImage') == 1   # the figure, embedded
    assert "data:image/png;base64," in html
    assert "<table" in html
    assert "secret_code_marker" not in html             # no code input cells
    assert good.html_bytes < report.MAX_REPORT_BYTES
    head = json.loads((out / "00-good.json").read_text())
    assert head["run_id"] == res.run_id and head["headline"]["summary"]["answer"] == 42.0
    assert head["params"]["SEED"] == 3


@pytest.mark.slow
def test_tables_downloadable_as_csv(two_notebook_run):
    """Every table shown, plain or through run.table, is numbered and written as CSV beside
    the report (full precision, not the 2 digits shown), linked under it."""
    import pandas as pd

    res, out = two_notebook_run
    html = (out / "00-good.html").read_text()
    assert 'href="00-good/table-01.csv"' in html and 'href="00-good/table-02-auroc-by-model.csv"' \
        in html
    assert "<b>Table 2.</b> Pooled AUROC of two models." in html
    t1 = pd.read_csv(out / "00-good" / "table-01.csv", index_col=0)
    assert t1.loc["f5", "auroc"] == 0.9 and list(t1.index) == ["f1", "f5"]
    t2 = pd.read_csv(out / "00-good" / "table-02-auroc-by-model.csv", index_col=0)
    assert t2.loc["lc", "auroc"] == 0.123456789 and t2.loc["rf", "n"] == 4
    head = json.loads((out / "00-good.json").read_text())
    assert [t["file"] for t in head["tables"]] == ["00-good/table-01.csv",
                                                   "00-good/table-02-auroc-by-model.csv"]
    # the failed notebook left no CSV behind; the index links the JSON and the CSVs
    assert not list((out / "01-bad").glob("*.csv")) if (out / "01-bad").exists() else True
    index = (out / "index.html").read_text()
    assert 'href="00-good.json"' in index and 'href="00-good/table-02-auroc-by-model.csv"' in index


@pytest.mark.slow
def test_report_provenance_banner(two_notebook_run):
    """Models beside the paper's with counted parameters, the runtime, the cache use."""
    res, out = two_notebook_run
    html = (out / "00-good.html").read_text()
    # MLP 2 x 30 on f5 (6 inputs): 7*30 + 31*30 + 31 weights; LSTM 2 x 10: 4*10*(6+10) + 80
    # + 4*10*(10+10) + 80 + 11
    assert "2 hidden layers x 30/30 logistic units" in html and "1171 on f5" in html
    assert "2 LSTM layers x 10 units" in html and "1611 on f5" in html
    assert "paper: 2 hidden layers x 30 sigmoid units, about 1500" in html
    assert "patience" not in html and "stops after 3 epochs" in html     # quick-mode LSTM/MLP
    assert "rendered in " in html and "no cross-validation fits" in html
    head = json.loads((out / "00-good.json").read_text())
    assert head["cache"] == {"fits_cached": 0, "fits_run": 0, "data_cached": 0,
                             "data_built": 0, "model_fits_cached": 0, "model_fits_run": 0}
    assert set(head["cpu_seconds"]) == {"kernel", "workers", "total"}
    index = (out / "index.html").read_text()
    assert f'<meta name="intent-commit" content="{config.git_commit()}">' in index
    assert 'id="commit-warning"' in index and "make reproduce" in index


def test_model_parameter_counts():
    prov = report.model_provenance()
    # MLP: (k + 1) * 30 + 31 * 30 + 31 for k inputs; LSTM: layer 1 4*10*(k + 10) + 80, layer 2
    # 880, read-out 11
    for fs, k in (("f1", 1), ("f5", 6), ("f6", 8)):
        assert prov["mlp"]["parameters"][fs] == (k + 1) * 30 + 31 * 30 + 31
        assert prov["lstm"]["parameters"][fs] == 40 * (k + 10) + 80 + 880 + 11
    assert prov["paper_parameters"] == paper.MODEL_PARAMETERS_APPROX == 1500
    quick = report.model_provenance(quick=True)
    assert "stops after 3 epochs" in quick["lstm"]["ours"]
    assert "stops after 6 epochs" in prov["lstm"]["ours"]
    assert "not stretched" in quick["lstm"]["ours"]
    assert "stretched on sets of fewer than 20 batches" in prov["lstm"]["ours"]


def test_staleness_against_head(tmp_path):
    """The index records its commit; --check says whether the code changed since."""
    head = config.git_head()
    if head is None:
        pytest.skip("not a git checkout")
    (tmp_path / "index.html").write_text(f'<meta name="intent-commit" content="{head}">')
    st = report.staleness(tmp_path)
    changed = subprocess.run(["git", "diff", "--name-only", "HEAD", "--",
                              *report.REPORT_CODE_PATHS], cwd=config.ROOT, capture_output=True,
                             text=True).stdout.split()
    untracked = report.provenance.untracked_code()
    assert st["rendered"] == head and st["changed"] == changed and st["untracked"] == untracked
    assert st["stale"] == bool(changed or untracked)
    # the repository's first commit: intent/config.py (at least) has changed since
    first = subprocess.run(["git", "rev-list", "--max-parents=0", "HEAD"], cwd=config.ROOT,
                           capture_output=True, text=True).stdout.split()[0]
    (tmp_path / "index.html").write_text(f'<meta name="intent-commit" content="{first[:7]}">')
    st = report.staleness(tmp_path)
    assert st["stale"] and "intent/config.py" in st["changed"] and "make reproduce" in st["message"]
    p = subprocess.run([sys.executable, "-m", "intent.report", "--check", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "WARNING" in p.stdout and "    changed: intent/" in p.stdout
    assert f"{len(st['changed'])} code file(s) changed since" in p.stdout
    (tmp_path / "index.html").write_text(f'<meta name="intent-commit" content="{head}+dirty">')
    assert report.staleness(tmp_path)["stale"]
    (tmp_path / "index.html").unlink()
    assert report.staleness(tmp_path)["stale"]


def test_an_untracked_code_file_makes_the_reports_stale(tmp_path, monkeypatch):
    """A file under intent/ or notebooks/ that git does not track: no render commit names it."""
    head = config.git_head()
    if head is None:
        pytest.skip("not a git checkout")
    monkeypatch.setattr(report.provenance, "untracked_code", lambda: ["intent/new_module.py"])
    monkeypatch.setattr(report.provenance.subprocess, "run",
                        lambda *a, **k: subprocess.CompletedProcess(a, 0, stdout="", stderr=""))
    (tmp_path / "index.html").write_text(f'<meta name="intent-commit" content="{head}">')
    st = report.staleness(tmp_path)
    assert st["stale"] and st["untracked"] == ["intent/new_module.py"] and not st["changed"]
    assert "1 untracked code file(s) beside" in st["message"]
    monkeypatch.setattr(report.provenance, "untracked_code", lambda: [])
    assert not report.staleness(tmp_path)["stale"]


@pytest.mark.slow
def test_reports_reference_no_external_url(two_notebook_run, tmp_path):
    """No script, stylesheet or image of a report comes from the network (the lab template's
    require.js, MathJax and mermaid from a CDN are dropped); with the network disabled in
    Chromium the page makes no request outside its own file."""
    res, out = two_notebook_run
    html = (out / "00-good.html").read_text()
    assert report.external_urls(html) == []
    assert "cdnjs" not in html and "MathJax.Hub" not in html
    # the detector finds what it must find
    bad = '<script src="https://cdn.example/x.js"></script><img src="//img.example/a.png">'
    assert report.external_urls(bad) == ["//img.example/a.png", "https://cdn.example/x.js"]
    exe = chromium()
    if exe is None:
        pytest.skip("headless Chromium is not installed (Debian: apt-get install chromium)")
    dom, urls = page_requests(exe, out / "00-good.html", tmp_path)
    assert "jp-RenderedImage" in dom and urls == []
    # positive control: a page with one external script is caught making its request
    probe = tmp_path / "probe.html"
    probe.write_text('<html><body><script src="https://cdn.example.invalid/x.js"></script>'
                     '<p>probe</p></body></html>')
    _, urls = page_requests(exe, probe, tmp_path)
    assert urls == ["https://cdn.example.invalid/x.js"]


@pytest.mark.slow
def test_kernel_environment_restored(two_notebook_run):
    import os

    assert study.ENV_HEADLESS not in os.environ and study.ENV_OUT not in os.environ


@pytest.mark.slow
def test_failure_names_notebook_and_cell(two_notebook_run):
    res, out = two_notebook_run
    bad = res.results[1]
    assert not res.ok and not bad.ok
    assert "01-bad.py" in bad.error and "cell 6" in bad.error
    assert "ValueError" in bad.error and "boom in a cell" in bad.error


@pytest.mark.slow
def test_failure_leaves_no_complete_looking_report(two_notebook_run):
    res, out = two_notebook_run
    assert not (out / "01-bad.html").exists()          # stale report removed
    assert not (out / "01-bad.json").exists()
    assert (out / "01-bad.FAILED.html").exists()        # kept for diagnosis, clearly named
    assert "FAILED" in (out / "01-bad.FAILED.html").read_text()
    assert res.not_run == ["02-after"] and not (out / "02-after.html").exists()
    index = (out / "index.html").read_text()
    assert "THIS RUN FAILED" in index and "01-bad" in index
    assert json.loads((out / "claims.json").read_text())["complete"] is False
    assert not list(out.glob("*.tmp"))


@pytest.mark.slow
def test_missing_finish_is_an_error(tmp_path):
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-nofinish.py", [TABLE], finish=False)
    res = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None)
    assert not res.ok and "run.finish" in res.results[0].error
    assert not (out / "00-nofinish.html").exists()


@pytest.mark.slow
def test_cli_exit_status(tmp_path):
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-bad.py", ["1 / 0"])
    p = subprocess.run([sys.executable, "-m", "intent.report", "--data", "coffee", "--quick",
                        "--out", str(out), "--notebooks", str(d)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 1
    assert "00-bad.py" in p.stderr and "ZeroDivisionError" in p.stderr


def test_recording_header(tmp_path):
    h = execute._header_html("03-x", {"DATA": str(tmp_path / "rec.parquet"), "SEED": 0,
                                      "QUICK": False}, None,
                            {"run_id": "r", "version": "0", "commit": "c", "date": "today"})
    assert "RECORDING" in h and "SIMULATED" not in h


# ---------------------------------------------------------------------------- index page
def test_index_from_headlines(tmp_path):
    heads = claim_headlines()
    heads["06-robot-scenarios"]["transfer_controls"]["lstm_f1"]["auroc"] = 1.0   # not informative
    heads["06-robot-scenarios"]["waiter_auroc_by_day"]["1"] = 0.70               # fails
    heads["06-robot-scenarios"]["waiter_auroc_ci_by_day"]["1"] = [0.65, 0.75]    # paper outside
    for nb, h in heads.items():
        (tmp_path / f"{nb}.json").write_text(json.dumps({"run_id": "x", "headline": h}))
    page = report.build_index(tmp_path).read_text()
    n = len(claims.CLAIMS)
    out = json.loads((tmp_path / "claims.json").read_text())
    # the claims are judged twice: the perturbed numbers are of the paper's protocol, so the
    # readings before arrival all hold, and the claims without one say so
    ant = out["verdicts_anticipation"]
    assert ant["holds"] == n - ant["none"] and ant["none"] == sum(
        c["anticipation"] is None for c in out["claims"]) >= 4
    assert 'id="claims"' in page and page.count('class="yes"') == n - 2 + ant["holds"]
    assert page.count('class="ni"') == 1 and page.count('class="no"') == 1
    assert f"{n} claims: <b>{n - 2}</b> holds, <b>1</b> not informative, <b>1</b> fails" in page
    assert page.count("no reading before arrival: ") == ant["none"]
    assert f"<b>{ant['holds']}</b> holds" in page[page.index('id="verdict-counts"'):]
    # the first screen has the verdict counts and the reports, the full claims
    # table after them
    glance = page[page.index('id="glance"'):page.index('id="reports"')]
    assert f"on the paper's protocol <b>{n - 2}</b> holds, <b>1</b> not informative, <b>1</b> fails" in glance
    assert f"<b>{ant['holds']}</b> holds" in glance
    assert page.index('id="glance"') < page.index('id="reports"') < page.index('id="claims"')
    assert str(paper.TRANSFER_SEQUENCE_AUROC) in page
    sec = page[page.index('id="disagreement"'):]
    assert "Claim 9</b>, fails" in sec and "Claim 10</b>, not informative" in sec
    assert "<td>waiter day 1 AUROC</td><td>0.871</td><td>0.700</td>" in sec
    assert {c["verdict"] for c in out["claims"]} == {"holds", "fails", "not informative"}
    assert out["schema_version"] == report.index.CLAIMS_SCHEMA_VERSION >= 3
    assert all(c["refused_controls"] == [] for c in out["claims"])
    assert 'href="claims.json"' in page


def test_index_real_claims_table(tmp_path):
    """The second claims table: each real place's verdicts beside the simulated ones, the
    left-out places with their counts; without the real report it says why."""

    heads = claim_headlines()
    real = {"places": {"zara_door": {"counts": {"sequences": 157, "positives": 30},
                                     "claims_headlines": real_headlines(f3=0.58)}},
            "left_out": [{"place": "eth_hotel_bench", "recording": "eth_hotel",
                          "sequences": 204, "positives": 7,
                          "status": "left out: 7 positive sequences < 30"}]}
    for nb, h in {**heads, report.index.REAL_NOTEBOOK: real}.items():
        (tmp_path / f"{nb}.json").write_text(json.dumps({"run_id": "x", "headline": h}))
    page = report.build_index(tmp_path).read_text()
    sec = page[page.index('id="real"'):page.index('id="disagreement"')]
    assert 'id="real-claims"' in sec and "zara_door: 157 sequences, 30 positive" in sec
    rows = sec.split("<tr>")[2:]
    assert len(rows) == len(claims.REAL_CLAIMS)
    r18a = next(r for r in rows if r.startswith("<td>18a</td>"))
    # simulated: fails (f3 0.55 below the LSTM's f1 0.62), before arrival too; zara_door:
    # +0.03 fails; the place's headlines carry no view before arrival: "no reading" there
    cells = r18a.split("<td")
    assert r18a.count('class="no"') == 3
    assert [c.split(">")[1].split("<")[0] for c in cells if 'class="na"' in c] == ["no reading"]
    r1 = next(r for r in rows if r.startswith("<td>1</td>"))
    assert "same models on f5" in r1 and "same models on f3" in r1
    assert "eth_hotel_bench (eth_hotel): 204 sequences, 7 positive" in sec
    # the simulated table is unchanged by the real report
    assert page.count('class="yes"') >= len(claims.CLAIMS)
    out = json.loads((tmp_path / "claims.json").read_text())
    assert [r["id"] for r in out["real_claims"]] == ["1", "3", "18a", "18b", "7", "8"]
    # a run without the real report, or one that skipped it, says so
    (tmp_path / f"{report.index.REAL_NOTEBOOK}.json").write_text(json.dumps(
        {"run_id": "x", "headline": {"places": {}, "skipped": "the real recordings are not "
                                     "available", "left_out": []}}))
    page = report.build_index(tmp_path).read_text()
    assert 'id="real-claims-none"' in page and "the real recordings are not available" in page
    (tmp_path / f"{report.index.REAL_NOTEBOOK}.json").unlink()
    page = report.build_index(tmp_path).read_text()
    assert "was not part of this run" in page


@pytest.mark.slow
def test_a_failed_notebook_keeps_its_previous_report(tmp_path):
    """A run replaces the previous reports only with what it finished: a notebook that fails
    this time keeps its previous complete report, named in the index, beside the failed run."""
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-good.py", [TABLE])
    _nb(d / "01-flaky.py", [NAMED_TABLE])
    (out / "quick").mkdir(parents=True)              # a nested report folder: left as it is
    (out / "quick" / "index.html").write_text("quick run")
    first = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None)
    assert first.ok
    files = ["01-flaky.html", "01-flaky.json"] + [
        f"01-flaky/{p.name}" for p in (out / "01-flaky").glob("table-*.csv")]
    assert len(files) == 3                                  # its table, as CSV
    before = {p: (out / p).read_bytes() for p in files}
    _nb(d / "01-flaky.py", [TABLE, "raise ValueError('flaky today')"])
    second = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None)
    assert not second.ok and second.kept["01-flaky"]["run_id"] == first.run_id
    assert {p: (out / p).read_bytes() for p in files} == before
    assert (out / "quick" / "index.html").read_text() == "quick run"
    assert json.loads((out / "run.json").read_text())["kept"] == second.kept
    assert (out / "01-flaky.FAILED.html").exists()
    assert json.loads((out / "00-good.json").read_text())["run_id"] == second.run_id
    index = (out / "index.html").read_text()
    assert "THIS RUN FAILED" in index and f"(run {first.run_id}, commit" in index
    assert not list(tmp_path.glob(".out.run-*"))            # no staging folder left
    # a run with other parameters does not keep this one's report as its own
    third = report.run_all("coffee", 1, True, out_dir=out, nb_dir=d, echo=None)
    assert third.kept == {} and not (out / "01-flaky.html").exists()


def test_a_run_of_some_notebooks_keeps_the_others_reports_in_its_index(tmp_path):
    """--only: the notebooks left out keep their previous reports, which the index lists (with
    their run and commit) and counts, as a failed notebook's kept report is not."""
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-good.py", [TABLE])
    _nb(d / "01-other.py", [NAMED_TABLE])
    first = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None)
    assert first.ok
    before = (out / "01-other.json").read_bytes()
    second = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None, only=["00"])
    assert second.outside == ["01-other"]
    assert second.kept == {"01-other": {"run_id": first.run_id,
                                        "commit": json.loads(before)["commit"]}}
    assert (out / "01-other.json").read_bytes() == before
    index = (out / "index.html").read_text()
    assert f"kept from run {first.run_id}" in index and 'href="01-other.html"' in index
    assert json.loads((out / "00-good.json").read_text())["run_id"] == second.run_id


def test_a_second_run_into_the_same_folder_is_refused(tmp_path):
    from intent.report.staging import OutputLock
    out = tmp_path / "out"
    out.mkdir()
    with OutputLock(out.resolve(), "first"):
        with pytest.raises(SystemExit, match=r"another report run \(run first, pid \d+\)"):
            OutputLock(out.resolve(), "second").__enter__()
    with OutputLock(out.resolve(), "third"):                  # free again
        pass


@pytest.mark.slow
def test_an_interrupted_run_changes_no_report(tmp_path, monkeypatch):
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-good.py", [TABLE])
    _nb(d / "01-next.py", [TABLE])
    assert report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None).ok
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    real = execute.run_notebook
    calls = []

    def interrupted(nb_path, *a, **kw):
        calls.append(nb_path.stem)
        if len(calls) == 2:                                  # Ctrl-C during the second
            raise KeyboardInterrupt
        return real(nb_path, *a, **kw)
    monkeypatch.setattr(execute, "run_notebook", interrupted)
    with pytest.raises(KeyboardInterrupt):
        report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None, sequential=True)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not list(tmp_path.glob(".out.run-*"))
