"""The report machinery (intent.report, intent.claims) on tiny synthetic notebooks: headers,
embedded figures, hidden code, failure naming the notebook and cell, no partial report left
looking complete, the claims table computed from headline JSON."""
from __future__ import annotations

import json
import subprocess
import sys

import nbformat
import pytest

from conftest import claim_headlines
from intent import claims, paper, report

IMPORTS = "from intent import report, plots\nimport matplotlib.pyplot as plt\nimport pandas as pd"
PARAMS = 'DATA = "coffee"\nSEED = 0\nQUICK = False'


def _nb(path, body: list[str], finish: bool = True, name: str | None = None):
    name = name or path.stem
    cells = [nbformat.v4.new_code_cell(IMPORTS),
             nbformat.v4.new_code_cell(PARAMS, metadata={"tags": ["parameters"]}),
             nbformat.v4.new_code_cell(f'run = report.start("{name}", globals())'),
             nbformat.v4.new_markdown_cell("## A section\nOne sentence comparing with the paper.")]
    cells += [nbformat.v4.new_code_cell(b) for b in body]
    if finish:
        cells.append(nbformat.v4.new_code_cell('run.finish({"summary": {"answer": 42.0}})'))
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, str(path))


FIGURE = "fig, ax = plt.subplots(); ax.plot([0, 1], [0, 1]); secret_code_marker = 1"
TABLE = 'pd.DataFrame({"auroc": [0.5, 0.9]}, index=["f1", "f5"])'


@pytest.fixture(scope="module")
def two_notebook_run(tmp_path_factory):
    """One notebook that works, one whose 6th cell raises; a stale report of the second."""
    d = tmp_path_factory.mktemp("nbs")
    out = tmp_path_factory.mktemp("out")
    _nb(d / "00-good.ipynb", [FIGURE, TABLE])
    _nb(d / "01-bad.ipynb", [TABLE, "raise ValueError('boom in a cell')"])
    _nb(d / "02-after.ipynb", [TABLE])
    (out / "01-bad.html").write_text("<html>stale report of an earlier run</html>")
    (out / "02-after.html").write_text("<html>stale</html>")
    res = report.run_all("coffee", 3, True, out_dir=out, nb_dir=d, echo=None)
    return res, out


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


def test_kernel_environment_restored(two_notebook_run):
    import os

    assert report.ENV_HEADLESS not in os.environ and report.ENV_OUT not in os.environ


def test_failure_names_notebook_and_cell(two_notebook_run):
    res, out = two_notebook_run
    bad = res.results[1]
    assert not res.ok and not bad.ok
    assert "01-bad.ipynb" in bad.error and "cell 6" in bad.error
    assert "ValueError" in bad.error and "boom in a cell" in bad.error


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


def test_missing_finish_is_an_error(tmp_path):
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-nofinish.ipynb", [TABLE], finish=False)
    res = report.run_all("coffee", 0, True, out_dir=out, nb_dir=d, echo=None)
    assert not res.ok and "run.finish" in res.results[0].error
    assert not (out / "00-nofinish.html").exists()


def test_cli_exit_status(tmp_path):
    d, out = tmp_path / "nbs", tmp_path / "out"
    d.mkdir()
    _nb(d / "00-bad.ipynb", ["1 / 0"])
    p = subprocess.run([sys.executable, "-m", "intent.report", "--data", "coffee", "--quick",
                        "--out", str(out), "--notebooks", str(d)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 1
    assert "00-bad.ipynb" in p.stderr and "ZeroDivisionError" in p.stderr


def test_recording_header(tmp_path):
    h = report._header_html("03-x", {"DATA": str(tmp_path / "rec.parquet"), "SEED": 0,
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
    assert 'id="claims"' in page and page.count('class="yes"') == n - 2
    assert page.count('class="ni"') == 1 and page.count('class="no"') == 1
    assert f"{n} claims: <b>{n - 2}</b> holds, <b>1</b> not informative, <b>1</b> fails" in page
    assert str(paper.TRANSFER_SEQUENCE_AUROC) in page
    sec = page[page.index('id="disagreement"'):]
    assert "Claim 9</b>, fails" in sec and "Claim 10</b>, not informative" in sec
    assert "<td>waiter day 1 AUROC</td><td>0.871</td><td>0.700</td>" in sec
    out = json.loads((tmp_path / "claims.json").read_text())
    assert {c["verdict"] for c in out["claims"]} == {"holds", "fails", "not informative"}
    assert 'href="claims.json"' in page


def test_index_real_claims_table(tmp_path):
    """The second claims table: each real place's verdicts beside the simulated ones, the
    left-out places with their counts; without the real report it says why."""
    from test_claims import _real_heads

    heads = claim_headlines()
    real = {"places": {"zara_door": {"counts": {"sequences": 157, "positives": 30},
                                     "claims_headlines": _real_heads(f3=0.58)}},
            "left_out": [{"place": "eth_hotel_bench", "recording": "eth_hotel",
                          "sequences": 204, "positives": 7,
                          "status": "left out: 7 positive sequences < 30"}]}
    for nb, h in {**heads, report.REAL_NOTEBOOK: real}.items():
        (tmp_path / f"{nb}.json").write_text(json.dumps({"run_id": "x", "headline": h}))
    page = report.build_index(tmp_path).read_text()
    sec = page[page.index('id="real"'):page.index('id="disagreement"')]
    assert 'id="real-claims"' in sec and "zara_door: 157 sequences, 30 positive" in sec
    rows = sec.split("<tr>")[2:]
    assert len(rows) == len(claims.REAL_CLAIMS)
    r18a = next(r for r in rows if r.startswith("<td>18a</td>"))
    # simulated: fails (f3 0.55 below the LSTM's f1 0.62); zara_door: +0.03 fails too
    assert r18a.count('class="no"') == 2
    r1 = next(r for r in rows if r.startswith("<td>1</td>"))
    assert "same models on f5" in r1 and "same models on f3" in r1
    assert "eth_hotel_bench (eth_hotel): 204 sequences, 7 positive" in sec
    # the simulated table is unchanged by the real report
    assert page.count('class="yes"') >= len(claims.CLAIMS)
    out = json.loads((tmp_path / "claims.json").read_text())
    assert [r["id"] for r in out["real_claims"]] == ["1", "3", "18a", "18b", "7", "8"]
    # a run without the real report, or one that skipped it, says so
    (tmp_path / f"{report.REAL_NOTEBOOK}.json").write_text(json.dumps(
        {"run_id": "x", "headline": {"places": {}, "skipped": "the real recordings are not "
                                     "available", "left_out": []}}))
    page = report.build_index(tmp_path).read_text()
    assert 'id="real-claims-none"' in page and "the real recordings are not available" in page
    (tmp_path / f"{report.REAL_NOTEBOOK}.json").unlink()
    page = report.build_index(tmp_path).read_text()
    assert "was not part of this run" in page
