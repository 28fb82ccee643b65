"""Run the study's notebooks headlessly and publish them as self-contained HTML reports.

Command line (called by ``make reproduce``)::

    python -m intent.report --data coffee --seed 0 [--quick] [--out reports] [--only 02 03]

runs every ``notebooks/NN-topic.py`` (jupytext percent scripts) in order with papermill (kernel ``python3``), injects the
parameters ``DATA`` / ``SEED`` / ``QUICK``, and exports each executed notebook to
``reports/NN-topic.html`` (figures embedded as PNG, code cells hidden, a header stating what the
data are, the parameters, the seed, the package version / git commit and the run date).  Every
notebook's last cell writes its headline numbers to ``reports/NN-topic.json``
(:meth:`intent.study.Run.finish`); from those :func:`build_index` computes the claims table of
``reports/index.html`` (see :mod:`intent.study.claims`, the list of the paper's claims and the rule that
decides whether each holds).

Failure policy: a cell error stops the run with the notebook and the cell named, exit status 1;
its executed notebook is kept as ``NN-topic.FAILED.html`` and the index says the run failed.
The previous reports are replaced only when a run ends (:mod:`intent.report.staging`).

The notebooks' side (``start`` ... ``finish``) is :mod:`intent.study.run`; the landing page is
:mod:`intent.report.index`, the command line :mod:`intent.report.__main__`.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import html
import json
import os
import re
import shutil
import sys
import time
import uuid
from pathlib import Path

# Light imports only: ``run_all`` starts the notebooks' fork server before it imports the
# study, torch, papermill or nbconvert (they load in the server meanwhile; each function
# imports what it needs, and the notebooks' processes have it preloaded).
from .. import arithmetic
from ..config import (BENCH_DIR, CACHE_DIR, ENV_HEADLESS, ENV_OUT, ENV_RUN_ID,
                      INTERACTIVE_NOTEBOOKS, NOTEBOOKS_DIR, REPORTS_DIR, SCENARIOS, git_commit,
                      is_scenario, package_version)
from .. import cores
from ..cores import ENV_N_JOBS, default_n_jobs
from ..progress import progress_enabled
from . import staging
from .environment import run_environment
from .results import NotebookFailed, NotebookResult, RunResult  # noqa: F401 (re-exported)
from .schedule import (blocked, census_times, dependency_graph, last_run_times, mark_result,
                       merged, progress_line, run_scheduled, start_child_server)


#: where quick runs go (git-ignored: a .gitignore is written into it)
QUICK_REPORTS_DIR = REPORTS_DIR / "quick"
#: each HTML report must stay below this size
MAX_REPORT_BYTES = 5 * 1024 * 1024
#: cell timeout for papermill (s): generous, a stuck cell still ends the run
CELL_TIMEOUT_S = 7200

def notebooks(nb_dir: Path = NOTEBOOKS_DIR) -> list[Path]:
    """The study's notebooks, ``NN-topic.py`` (jupytext percent scripts), in order (without
    :data:`INTERACTIVE_NOTEBOOKS`)."""
    return sorted(p for p in Path(nb_dir).glob("[0-9][0-9]-*.py")
                  if p.stem not in INTERACTIVE_NOTEBOOKS)


def read_notebook(nb_path: Path):
    """The notebook of a jupytext percent script ``NN-topic.py`` (``# %%`` cells), as the
    nbformat notebook that papermill executes."""
    import jupytext

    return jupytext.read(str(nb_path))


def _header_html(name: str, params: dict, headline: dict | None, run: dict,
                 seconds: float | None = None) -> str:
    """The header every report starts with."""
    from ..study import describe_data
    from .provenance import cache_text, models_html

    sources = (headline or {}).get("sources") or []
    data = params.get("DATA", "coffee")
    lines = []
    if sources:
        for s in sources:
            kind = "SIMULATED" if s.get("simulated") else "RECORDED"
            src = str(s.get("source") or s["spec"])
            if src.upper().startswith(kind):
                src = src[len(kind):].strip()
            lines.append(f"<b>{kind}</b> data: {html.escape(src)}"
                         f" &mdash; {s.get('n_sequences')} sequences ({s.get('n_positive')} "
                         f"interacting), {s.get('n_samples')} samples at {s.get('rate_hz'):g} Hz; "
                         f"labels: {html.escape(str(s.get('labeller')))}")
    else:
        lines.append(html.escape(describe_data(data)))
    simulated = all(s.get("simulated") for s in sources) if sources else is_scenario(data)
    banner = ("These results are computed on SIMULATED data (intent.simulate), not on the "
              "paper's recordings." if simulated else
              "These results are computed on RECORDINGS of people (not simulated).")
    nb_params = (headline or {}).get("params") or {}
    shown = {**nb_params, **params}
    ptxt = ", ".join(f"<code>{html.escape(k)}={html.escape(repr(v))}</code>"
                     for k, v in shown.items())
    settings = (headline or {}).get("settings") or {}
    if settings:
        ptxt += "; protocol: " + ", ".join(f"<code>{html.escape(k)}={html.escape(repr(v))}</code>"
                                           for k, v in settings.items())
    color = "#fff4e5" if simulated else "#e8f4ff"
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in (headline or {}).get("notes") or [])
    return f"""<div class="intent-header" style="border:2px solid #d08a00;background:{color};
padding:0.6em 1em;margin:0.5em 0 1em 0;font-family:sans-serif;font-size:0.95em">
<div style="font-size:1.1em;font-weight:bold">{html.escape(name)} &mdash; {banner}</div>
<ul style="margin:0.3em 0">{''.join(f'<li>{l}</li>' for l in lines)}
<li>parameters: {ptxt}; seed <b>{html.escape(str(params.get('SEED')))}</b>;
quick mode: <b>{'yes' if params.get('QUICK') else 'no'}</b></li>
<li>package intent {html.escape(run['version'])}, git commit <code>{html.escape(run['commit'])}</code>,
run {html.escape(run['date'])} (run id <code>{html.escape(run['run_id'])}</code>);
{cache_text(headline, seconds)}</li>{_arithmetic_html(headline)}{models_html(run.get('models'))}{notes}
</ul>
<div><a href="index.html">&larr; all reports and the claims table</a></div></div>"""


def _arithmetic_html(headline: dict | None) -> str:
    """The header line of the arithmetic the notebook's kernel computed with (the status its
    last cell recorded, :func:`intent.arithmetic.status`)."""
    st = (headline or {}).get("arithmetic")
    if not st:
        return ""
    return f"<li>{html.escape(arithmetic.describe(st))}</li>"


def _source_cell_number(nb_path: Path, source: str) -> int | None:
    """1-based position, in the committed notebook, of the cell with this source."""
    for i, c in enumerate(read_notebook(nb_path).cells, start=1):
        if c.source.strip() == (source or "").strip():
            return i
    return None


#: the lab template without what it would fetch from a CDN: require.js (no widget or JS output
#: in the reports needs it), MathJax (no notebook uses LaTeX), mermaid (no diagrams) and the
#: ipywidgets embedder (widgets are not exported: 12-explore is for JupyterLab)
OFFLINE_TEMPLATE = """{%- extends 'index.html.j2' -%}
{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}
{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{% block jupyter_widgets %}{% endblock jupyter_widgets %}
"""


def offline_exporter():
    """nbconvert's ``HTMLExporter`` (lab template) whose pages reference no external URL:
    figures are embedded as data URIs, the CSS is inlined, and the template blocks that load
    require.js, MathJax, mermaid and the widget embedder from a CDN are emptied
    (:data:`OFFLINE_TEMPLATE`). Math in markdown would then show as its TeX source."""
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter

    return HTMLExporter(template_name="lab", template_file="intent_offline.html.j2",
                        extra_loaders=[DictLoader({"intent_offline.html.j2": OFFLINE_TEMPLATE})],
                        embed_images=True)


def external_urls(page: str) -> list[str]:
    """The external URLs a page would fetch: ``http(s)://`` or protocol-relative ``//`` in a
    ``src``/``href`` attribute, a CSS ``url(...)`` or ``@import`` (links inside CSS comments
    and plain text are not requests)."""
    page = re.sub(r"/\*.*?\*/", "", page, flags=re.S)   # CSS comments
    pats = (r"""\b(?:src|href)\s*=\s*["']?\s*((?:https?:)?//[^"'\s>]+)""",
            r"""url\(\s*["']?\s*((?:https?:)?//[^"')\s]+)""",
            r"""@import\s+["']((?:https?:)?//[^"']+)""",
            r"""\bimport\s*\(?\s*["']((?:https?:)?//[^"']+)""")
    out = []
    for pat in pats:
        out += re.findall(pat, page, flags=re.I)
    return sorted(set(out))


def export_html(nb, header: str) -> str:
    """Executed notebook -> self-contained HTML without code input, figures embedded."""
    import nbformat

    nb = nbformat.from_dict(nb)
    warnings = []
    for c in nb.cells:
        if c.cell_type == "code":
            keep = []
            for o in c.get("outputs", []):
                if o.get("output_type") == "stream" and o.get("name") == "stderr":
                    warnings.append(o.get("text", ""))
                    continue
                keep.append(o)
            c["outputs"] = keep
    nb.cells.insert(0, nbformat.v4.new_markdown_cell(header))
    exporter = offline_exporter()
    exporter.exclude_input = True
    exporter.exclude_input_prompt = True
    exporter.exclude_output_prompt = True
    body, _ = exporter.from_notebook_node(nb)
    return body, warnings


def _table_files(out_dir: Path, name: str) -> list[Path]:
    """The CSV tables of report ``name`` (:meth:`Run.table`)."""
    return sorted((Path(out_dir) / name).glob("table-*.csv"))


def _remove(*paths: Path) -> None:
    for p in paths:
        try:
            p.unlink()
        except FileNotFoundError:
            pass


#: papermill's tqdm bar over the cells of each notebook (the fit grid is cells of 02-06): set
#: by `run_all` from the runner's own terminal before the kernels' environment is set.
_CELL_PROGRESS = False


def run_notebook(nb_path: Path, out_dir: Path, params: dict, run: dict,
                 timeout: int = CELL_TIMEOUT_S) -> NotebookResult:
    """Execute one notebook and export it; raises nothing, returns the result."""
    import nbformat
    import papermill as pm
    from papermill.exceptions import PapermillExecutionError

    name = nb_path.stem
    html_path, json_path = out_dir / f"{name}.html", out_dir / f"{name}.json"
    failed_html = out_dir / f"{name}.FAILED.html"
    key = str(staging.reports_dir_of(out_dir).resolve())    # not the run's staging folder
    work = CACHE_DIR / "report-work" / hashlib.sha1(key.encode()).hexdigest()[:8]
    work.mkdir(parents=True, exist_ok=True)
    executed = work / f"{name}.ipynb"
    # stale outputs of this notebook never survive a new attempt
    _remove(json_path, failed_html, executed, *_table_files(out_dir, name))
    t0 = time.perf_counter()
    try:
        pm.execute_notebook(read_notebook(nb_path), str(executed), parameters=params,
                            kernel_name="python3", language="python",
                            progress_bar=_CELL_PROGRESS, cwd=str(nb_path.parent),
                            request_save_on_cell_execute=False, execution_timeout=timeout,
                            # the kernel's own log (e.g. ipykernel's TCP notice) off the console
                            extra_arguments=["--IPKernelApp.log_level=CRITICAL"])
        error = None
    except PapermillExecutionError as e:
        cell = _source_cell_number(nb_path, e.source)
        first = (e.source or "").strip().splitlines()[:1]
        error = (f"notebook {nb_path.name} failed in cell {cell if cell else '?'}"
                 f" ({first[0][:80] if first else ''!r}): {e.ename}: {e.evalue}")
    except Exception as e:  # kernel died, timeout, bad notebook...
        error = f"notebook {nb_path.name} could not be executed: {type(e).__name__}: {e}"
    seconds = time.perf_counter() - t0
    headline = None
    if error is None:
        try:
            headline = json.loads(json_path.read_text())
            if headline.get("run_id") != run["run_id"]:
                error = (f"notebook {nb_path.name}: its last cell did not write the headline "
                         f"JSON of this run ({json_path.name} has run id "
                         f"{headline.get('run_id')!r}); end it with run.finish(...)")
        except FileNotFoundError:
            error = (f"notebook {nb_path.name} ran but wrote no headline JSON {json_path.name}: "
                     f"its last cell must call run.finish(...)")
    if error is not None:
        _remove(html_path, json_path, *_table_files(out_dir, name))
        if executed.exists():  # keep the executed notebook, clearly marked, for diagnosis
            try:
                nb = nbformat.read(str(executed), as_version=4)
                body, _ = export_html(nb, f'<div style="background:#fdd;border:3px solid red;'
                                           f'padding:1em;font-size:1.2em"><b>FAILED</b>: '
                                           f'{html.escape(error)}</div>')
                failed_html.write_text(body)
            except Exception:
                pass
        return NotebookResult(name, False, seconds, error=error)
    nb = nbformat.read(str(executed), as_version=4)
    body, warnings = export_html(nb, _header_html(name, params, headline, run, seconds))
    size = len(body.encode())
    if size > MAX_REPORT_BYTES:
        _remove(html_path, json_path)
        return NotebookResult(name, False, seconds, error=(
            f"report {name}.html would be {size / 1e6:.1f} MB, over the 5 MB limit: lower the "
            f"figure dpi or plot fewer points"))
    tmp = html_path.with_suffix(".html.tmp")
    tmp.write_text(body)
    os.replace(tmp, html_path)
    return NotebookResult(name, True, seconds, html=html_path, json=json_path, html_bytes=size,
                          warnings=[w for w in warnings if w.strip()])


def run_all(data: str = "coffee", seed: int = 0, quick: bool = False, *,
            out_dir: Path | str = REPORTS_DIR, only: list[str] | None = None,
            nb_dir: Path | str = NOTEBOOKS_DIR, keep_going: bool = False,
            extra_params: dict | None = None, echo=print, sequential: bool = False,
            max_parallel: int | None = None) -> RunResult:
    """Run the notebooks, export them, then write ``index.html`` and ``run.json`` (the
    run's schedule and times).

    By default the notebooks run side by side as their declared inputs allow
    (:mod:`intent.report.schedule`; ``max_parallel`` notebooks at once, default the number
    of cores), every kernel and fit worker sharing the machine's cores (:mod:`intent.cores`);
    ``sequential``: one after another, in order. Either way the numbers are the same."""
    final_dir = Path(out_dir).expanduser().resolve()
    if final_dir.parent == final_dir:
        raise SystemExit(f"--out {out_dir}: give a folder for the reports, not the root")
    final_dir.mkdir(parents=True, exist_ok=True)
    if final_dir.resolve() == QUICK_REPORTS_DIR.resolve():
        (final_dir / ".gitignore").write_text("# quick-mode reports are not committed\n*\n")
    if not is_scenario(data):  # the kernels run in notebooks/: pass recordings by absolute path
        path = Path(str(data)).expanduser()
        if not path.exists():
            raise SystemExit(f"DATA={data!r} is neither a simulator scenario ({', '.join(SCENARIOS)})"
                             f" nor an existing recording file (.parquet, .csv, Kinect .json)")
        data = str(path.resolve())
    params = {"DATA": str(data), "SEED": int(seed), "QUICK": bool(quick), **(extra_params or {})}
    run_id = _dt.datetime.now().strftime("%Y%m%dT%H%M%S") + "-" + uuid.uuid4().hex[:6]
    out_dir = staging.staging_dir(final_dir, run_id)
    run = {"run_id": run_id, "version": package_version(), "commit": git_commit(),
           "date": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
           # the kernels of this run (intent.arithmetic; each report's header: its kernel's)
           "arithmetic": arithmetic.describe()}
    kernel_env, plan = run_environment(out_dir, run_id, quick, sequential, max_parallel)
    global _CELL_PROGRESS
    # terminal only (not CI, not redirected, not papermill); one notebook at a time only
    _CELL_PROGRESS = progress_enabled() and sequential
    saved = {k: os.environ.get(k) for k in kernel_env}
    os.environ.update(kernel_env)
    keep_stage = False
    lock = staging.OutputLock(final_dir, run_id).__enter__()   # one run at a time per folder
    try:
        staging.stage(final_dir, out_dir)      # the previous reports: what an --only run reads
        if not sequential:      # the notebooks' fork server imports while this process goes on
            start_child_server()
        from .provenance import model_provenance   # torch: after the server started

        run["models"] = model_provenance(bool(quick), int(seed))
        return staging.publish(out_dir, final_dir, _run_all(
            data, params, run, run_id, out_dir, nb_dir, only, keep_going, echo, plan,
            final_dir))
    except Exception as exc:
        # an error, not an interruption: keep what the run made, and say where
        keep_stage = out_dir.exists()
        if keep_stage:
            print(f"intent.report: the run's reports did not replace {final_dir} "
                  f"({type(exc).__name__}: {exc}); what it made is in {out_dir}",
                  file=sys.stderr)
        raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        shutil.rmtree(kernel_env[cores.ENV_SLOTS], ignore_errors=True)
        if not keep_stage:        # an interrupted run leaves --out as it was
            shutil.rmtree(out_dir, ignore_errors=True)
        lock.__exit__(None, None, None)


def _run_all(data, params, run, run_id, out_dir, nb_dir, only, keep_going, echo,
             plan, final_dir: Path) -> RunResult:
    every = notebooks(Path(nb_dir))
    nbs = every
    if only:
        nbs = [p for p in nbs if any(p.stem == o or p.stem.startswith(o) for o in only)]
    if not nbs:
        raise SystemExit(f"no notebooks NN-*.py found in {nb_dir}")
    graph = dependency_graph(nbs, [p.stem for p in every])
    late = dependency_graph(nbs, [p.stem for p in every], keyword="reads_headlines")
    for p in every:             # what a notebook of this run would wait for in vain
        if p not in nbs:
            cores.mark_ended(p.stem, cores.OUTSIDE_RUN)
    last = last_run_times(out_dir, plan["slots"])   # before this run replaces them
    result = RunResult(run_id=run_id, params=params, out_dir=final_dir,
                       started=run["date"], outside=[p.stem for p in every if p not in nbs])
    _remove(out_dir / "index.html")  # the staging folder holds no index until this run's
    t0 = time.perf_counter()
    record: dict = {"done": {}, "not_run": result.not_run, "timeline": {}}
    if plan["mode"] == "sequential":
        _run_loop(nbs, out_dir, params, run, keep_going, echo, record, t0,
                  merged(graph, late), last)
    else:
        run_scheduled(nbs, run_notebook, (out_dir, params, run), graph=graph,
                      max_parallel=plan["max_parallel"], slots=plan["slots"],
                      keep_going=keep_going, last=last, echo=echo if echo is print else None,
                      t0=t0, record=record, late=late,
                      order_by=None if last else _first_run_order(params, plan["slots"]))
    _settle(nbs, out_dir, result, record)
    result.kept = staging.keep_previous(final_dir, out_dir, result)
    timeline = record["timeline"]
    result.seconds = time.perf_counter() - t0
    _write_run_json(out_dir, result, plan, graph, late, timeline)
    _build_index(out_dir, result, run)
    return result


def _build_index(out_dir: Path, result: RunResult, run: dict) -> None:
    """:func:`intent.report.index.build_index`, imported when the run ends (it loads the study:
    the notebooks' processes have it, this process needs it only now)."""
    from .index import build_index

    build_index(out_dir, result, run)


def _first_run_order(params: dict, slots: int) -> dict:
    """The times that order a run with no last run in its directory: the committed cold
    run's census of the same mode (``benchmarks/results/reproduce_<mode>.json``; a quick
    run's proportions are not the full run's: report 08 is its longest), else the committed
    full reports' times."""
    mode = "quick" if params.get("QUICK") else "full"
    return census_times(BENCH_DIR / f"reproduce_{mode}.json") or last_run_times(REPORTS_DIR, slots)


def _write_run_json(out_dir: Path, result: RunResult, plan: dict, graph: dict, late: dict,
                    timeline: dict) -> None:
    """``run.json``: the run's schedule (mode, cores, notebooks at once), its wall time and
    each notebook's start and end (s from the run's start) and what it read."""
    doc = {"run_id": result.run_id, **plan, "wall_seconds": round(result.seconds, 1),
           "notebooks": [{"notebook": r.name, "ok": r.ok, "seconds": round(r.seconds, 1),
                          "reads": list(graph.get(r.name, ())),
                          "reads_headlines": list(late.get(r.name, ())),
                          **timeline.get(r.name, {})}
                         for r in result.results],
           "not_run": list(result.not_run), "kept": dict(result.kept)}
    (out_dir / "run.json").write_text(json.dumps(doc, indent=1))


def _settle(nbs, out_dir: Path, result: RunResult, record: dict) -> None:
    """The run's results in the notebooks' order, from what finished (``record["done"]``);
    every other notebook is marked not run and its outputs in ``out_dir`` removed (the
    staging folder: :func:`intent.report.staging.keep_previous` puts back the kept ones)."""
    done = record["done"]
    result.results = [done[p.stem] for p in nbs if p.stem in done]
    for nb in nbs:
        if nb.stem not in done and nb.stem not in result.not_run:
            result.not_run.append(nb.stem)
    result.not_run.sort(key=[p.stem for p in nbs].index)
    for n in result.not_run:
        _remove(out_dir / f"{n}.html", out_dir / f"{n}.json", *_table_files(out_dir, n))


def _run_loop(nbs, out_dir, params, run, keep_going, echo, record, t0, graph, last):
    """The sequential runner: the notebooks one after another, in order, each unless it is
    :func:`~intent.report.schedule.blocked` (the scheduler's rule)."""
    done, not_run, timeline = record["done"], record["not_run"], record["timeline"]
    failed = False
    for i, nb in enumerate(nbs, start=1):
        if blocked(nb.stem, graph, done, not_run, failed, keep_going):
            not_run.append(nb.stem)
            cores.mark_ended(nb.stem, "not run")
            continue
        if echo is print:
            echo(f"[{i}/{len(nbs)}] {nb.name} ...", flush=True)
        timeline[nb.stem] = {"start_s": round(time.perf_counter() - t0, 1)}
        r = run_notebook(nb, out_dir, params, run)
        timeline[nb.stem]["end_s"] = round(time.perf_counter() - t0, 1)
        done[nb.stem] = r
        mark_result(r)
        if echo is print:
            progress_line(echo, r, i, len(nbs), t0, [p.stem for p in nbs[i:]], {}, graph,
                          last, 1, timeline)
        failed = failed or not r.ok


# --------------------------------------------------------------------------------------------
# the landing page
