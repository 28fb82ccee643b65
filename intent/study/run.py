"""What a notebook calls: :func:`start` begins its run (parameters, report header, table
numbering), :class:`Run` loads the data, picks the protocol sizes (:meth:`Run.setting`, from
:data:`intent.config.FULL_SETTINGS` / :data:`intent.config.QUICK_SETTINGS`) and the models, and
:meth:`Run.finish` writes the headline JSON::

    run = study.start("02-feature-ablation", globals())    # after the parameters cell
    data = run.load(DATA, n_sequences=...)                  # simulated scenario or a recording
    ...
    run.finish({"pooled_auroc": ...})                       # last cell: headline JSON
"""
from __future__ import annotations

import datetime as _dt
import html
import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from pandas.io.formats.style import Styler

from .. import arithmetic, cores, evaluate
from ..config import (CACHE_DIR, DEFAULT_RATE_HZ, FULL_SETTINGS, QUICK_MODEL_PARAMS,
                      QUICK_SETTINGS, git_commit, package_version, same_run_params)
from ..features import available_feature_sets
from ..models import make_model
from . import plots
from .data import (StudyData, data_cache_stats, describe_data, load_data,  # noqa: F401
                   resolve_n_sequences)


#: environment variables the report runner (:mod:`intent.report`) passes to the notebook kernels
#: (defined in intent.config, where the runner reads them without importing the study)
from ..config import ENV_HEADLESS, ENV_OUT, ENV_RUN_ID  # noqa: E402,F401
#: the types of the parameters :func:`start` takes from a notebook's namespace
PLAIN_TYPES = (type(None), str, bool, int, float, list, dict)


def read_report_docs(out_dir) -> dict[str, dict]:
    """The report documents (``NN-name.json``) in ``out_dir``, by name (the file's stem); a
    file that is not JSON (yet: a report being written) is left out."""
    out = {}
    for p in sorted(Path(out_dir).glob("[0-9][0-9]-*.json")):
        try:
            out[p.stem] = json.loads(p.read_text())
        except (OSError, ValueError):
            continue
    return out


def run_headlines(run) -> dict[str, dict]:
    """The headlines the study's other notebooks wrote in this run (same run id, same
    directory as ``run``): notebook name -> headline; empty when they have not run. A
    notebook ``run`` reads that is outside this run (a run of some notebooks, ``--only``)
    is read from its previous report in the same directory when that report has this run's
    :data:`intent.config.RUN_PARAMS`; ``run.kept_headlines`` records its run id and commit
    (written with the report as ``read_kept``).

    In a scheduled run the notebooks ``run`` reads the headlines of
    (``study.start(reads_headlines=...)``) may still be running when it starts: this waits
    until each has ended (lending the kernel's core, :func:`intent.cores.await_ended`), and
    raises RuntimeError naming those that failed or were not run."""
    states = cores.await_ended(run.name, run.reads_headlines)
    bad = {n: s for n, s in states.items() if s not in ("ok", cores.OUTSIDE_RUN)}
    if bad:
        raise RuntimeError(
            f"{run.name} reads the headlines of " + ", ".join(f"{n} ({s})" for n, s in
                                                              bad.items())
            + " in this run: they did not complete, so this report cannot compare with them; "
              "mend the failed notebook and run again")
    docs = read_report_docs(run.out_dir)
    out = {d["notebook"]: d.get("headline") or {} for d in docs.values()
           if d.get("run_id") == run.run_id and d.get("notebook") != run.name}
    for name, state in states.items():
        d = docs.get(name)
        if state != cores.OUTSIDE_RUN or name in out or d is None:
            continue
        if same_run_params(d.get("params") or {}, run.params):
            out[name] = d.get("headline") or {}
            run.kept_headlines[name] = {"run_id": d.get("run_id"), "commit": d.get("commit")}
    return out


def jsonable(obj):
    """Convert numpy / pandas scalars and containers to plain JSON (NaN -> None)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if hasattr(obj, "to_dict") and not isinstance(obj, type):
        return jsonable(obj.to_dict())
    if isinstance(obj, float):
        return None if not math.isfinite(obj) else obj
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    return str(obj)


def _samples(data):
    """The labelled samples of a :class:`StudyData` or an :class:`intent.dataset.Dataset`."""
    lab = getattr(data, "labelled", None)
    return (lab if lab is not None else data.data).samples


@dataclass
class Run:
    """One notebook's run: its parameters, the data it loaded, and its headline numbers."""

    name: str
    params: dict
    out_dir: Path
    run_id: str
    headless: bool
    started: str = field(default_factory=lambda: _dt.datetime.now().astimezone().isoformat(
        timespec="seconds"))
    sources: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    skips: list = field(default_factory=list)    # sections skipped: what the data lack
    settings: dict = field(default_factory=dict)
    tables: list = field(default_factory=list)
    t0: float = field(default_factory=time.perf_counter)
    #: the notebooks whose output this one reads (declared in its study.start call; the
    #: report runner's schedule runs them first)
    reads: tuple = ()
    #: the notebooks whose headlines this one reads (:func:`run_headlines`) and which may
    #: still run when it starts: it waits for them where it reads them
    reads_headlines: tuple = ()
    #: the notebooks outside this run whose previous reports :func:`run_headlines` read:
    #: name -> their ``run_id`` and ``commit``
    kept_headlines: dict = field(default_factory=dict)
    #: this process's counters at the start (intent.evaluate.snapshot): the report counts
    #: its own run
    counters: dict = field(default_factory=evaluate.snapshot)

    # -- tables --------------------------------------------------------------------------------
    @property
    def table_dir(self) -> Path:
        """Where this report's tables go as CSV: ``<out_dir>/<notebook name>/``."""
        return self.out_dir / self.name

    def table(self, df, name: str | None = None, caption: str | None = None):
        """Show ``df`` (a DataFrame or a pandas ``Styler``) as "Table K." with ``caption``
        above it and, under it, a link to the CSV of its full-precision values, written to
        ``<notebook>/table-KK-<name>.csv`` beside the report (K counts this report's tables in
        the order shown). Under ``intent.report`` every other DataFrame a cell shows gets the
        same CSV and link (as ``table-KK.csv``, see :func:`start`); interactively (JupyterLab)
        no file is written. Returns None, so a notebook cell can end with it."""
        _display_html(self._table_html(df, name, caption))

    def _table_html(self, df, name: str | None = None, caption: str | None = None) -> str:
        data = df.data if isinstance(df, Styler) else df    # a Styler's frame, unformatted
        k = len(self.tables) + 1
        slug = re.sub(r"[^a-z0-9]+", "-", str(name or "").lower()).strip("-")
        fname = f"table-{k:02d}" + (f"-{slug}" if slug else "") + ".csv"
        entry = {"number": k, "name": name, "caption": caption,
                 "rows": int(data.shape[0]), "columns": int(data.shape[1]), "file": None}
        link = ""
        if self.headless:
            self.table_dir.mkdir(parents=True, exist_ok=True)
            data.to_csv(self.table_dir / fname)
            entry["file"] = f"{self.name}/{fname}"
            link = (f'<p class="intent-csv" style="font-size:0.85em;margin:0.2em 0 1em 0">'
                    f'<a href="{html.escape(entry["file"])}" download>Table {k} as CSV</a> '
                    f'({entry["rows"]} rows, full precision)</p>')
        self.tables.append(entry)
        cap = (f'<p class="intent-caption"><b>Table {k}.</b> {html.escape(caption)}</p>'
               if caption else "")
        body = df._repr_html_() if hasattr(df, "_repr_html_") else df.to_html()
        return f'<div class="intent-table">{cap}{body}{link}</div>'

    # -- data ----------------------------------------------------------------------------------
    def load(self, spec: str | None = None, *, n_sequences: int | None = None,
             rate_hz: float = DEFAULT_RATE_HZ) -> StudyData:
        """Load (and record in the report header) the data this notebook works on."""
        spec = self.params.get("DATA", "coffee") if spec is None else spec
        seed = int(self.params.get("SEED", 0))
        n_sequences = resolve_n_sequences(spec, n_sequences, bool(self.params.get("QUICK")))
        data = load_data(spec, seed=seed, n_sequences=n_sequences, rate_hz=rate_hz)
        self.add_source(data, description=describe_data(spec), n_sequences_requested=n_sequences)
        return data

    def add_source(self, data: StudyData, *, description: str, **extra) -> None:
        """Record ``data`` in the report header and the headline JSON (what :meth:`load` does
        for the data it loads; notebooks that load data otherwise, e.g. the real places of
        :mod:`intent.study.realdata`, call it themselves)."""
        lab = data.labelled
        seqs = lab.sequences
        entry = {"spec": str(data.spec), "simulated": data.simulated,
                 "description": description, "source": data.description,
                 "labeller": data.labeller, "n_sequences": int(len(seqs)),
                 "n_positive": int(seqs["label"].sum()) if "label" in seqs else None,
                 "n_samples": int(len(lab.samples)), "rate_hz": float(lab.rate_hz),
                 "seed": int(self.params.get("SEED", 0)), **extra}
        if entry not in self.sources:
            self.sources.append(entry)

    def setting(self, name: str, value=None):
        """``value`` when the notebook's parameter sets it, else the run's default for ``name``
        (the paper's protocol size, or the smaller quick-mode one); recorded in the header."""
        if value is None:
            table = QUICK_SETTINGS if self.params.get("QUICK") else FULL_SETTINGS
            value = table[name]
        self.settings[name] = value
        return value

    def model(self, name: str):
        """The model to evaluate: its name (full mode: ``intent.make_model(name)`` defaults), or
        in quick mode an estimator with :data:`QUICK_MODEL_PARAMS` (recorded in the header)."""
        params = QUICK_MODEL_PARAMS.get(str(name)) if self.params.get("QUICK") else None
        if not params:
            return name
        self.settings[f"{name} (quick)"] = params
        return make_model(name, seed=int(self.params.get("SEED", 0)), **params)

    def ablation(self, data: StudyData, models: list, feature_sets: list, *, n_folds: int,
                 n_boot: int, return_predictions: bool = False, bins=None):
        """:func:`intent.evaluate.run_feature_ablation` with :meth:`model` for each name; the
        table and the predictions are keyed by the names given. ``bins``: distance bins in
        metres (default the paper's seven)."""
        resolved, rename = self._resolved(models)
        out = evaluate.run_feature_ablation(data.labelled, resolved, feature_sets,
                                            n_folds=n_folds, seed=int(self.params.get("SEED", 0)),
                                            n_boot=n_boot, return_predictions=True,
                                            bins=evaluate.PAPER_BINS if bins is None else bins)
        table, preds = out
        if rename:
            table = table.assign(model=table["model"].replace(rename))
            preds = {(rename.get(m, m), f): p for (m, f), p in preds.items()}
        return (table, preds) if return_predictions else table

    def _resolved(self, models: list) -> tuple[list, dict]:
        """:meth:`model` of each name, and the estimators' class names -> the names given."""
        resolved = [self.model(m) for m in models]
        return resolved, {type(r).__name__: m for m, r in zip(models, resolved)
                          if not isinstance(r, str)}

    def predictions(self, data: StudyData, models: list, feature_sets: list, *,
                    n_folds: int) -> dict:
        """Out-of-fold predictions of every (model, feature set) of the ablation grid, keyed by
        the names given (:func:`intent.evaluate.ablation_predictions`, the same cached fits as
        :meth:`ablation`; no metrics)."""
        resolved, rename = self._resolved(models)
        preds = evaluate.ablation_predictions(data.labelled, resolved, feature_sets,
                                              n_folds=n_folds,
                                              seed=int(self.params.get("SEED", 0)))
        return {(rename.get(m, m), f): p for (m, f), p in preds.items()}

    def feature_sets(self, data, wanted: list) -> list:
        """The feature sets of ``wanted`` the data (a StudyData or a Dataset) support (a note
        names those dropped)."""
        ok = set(available_feature_sets(_samples(data)))
        keep = [f for f in wanted if f in ok]
        dropped = [f for f in wanted if f not in ok]
        if dropped:
            self.skipped(f"the data ({getattr(data, 'spec', None) or data.name}) lack the yaw "
                         f"columns that {', '.join(dropped)} need: those feature sets are left "
                         "out.")
        return keep

    def feature_set(self, data: StudyData, wanted: str) -> str:
        """``wanted`` if the data support it, else f3 (the paper's richest position-only set)
        or the richest the data support (with a note)."""
        keep = self.feature_sets(data, [wanted])
        if keep:
            return wanted
        usable = available_feature_sets(_samples(data))
        fallback = "f3" if "f3" in usable else usable[-1]
        self.note(f"using {fallback} instead of {wanted}.")
        return fallback

    def skipped(self, text: str | None) -> None:
        """A section that needs what the data lack: one sentence in the report (a note) and in
        the report JSON's ``skipped`` list, which the index shows (nothing for None)."""
        if text:
            self.skips.append(text)
            self.note(text)

    def note(self, text: str) -> None:
        """Show a note in the report and keep it in the headline JSON (e.g. what a recording
        lacks, so a section is skipped instead of failing)."""
        self.notes.append(text)
        _display_markdown(f"> **Note.** {text}")

    def say(self, text: str) -> None:
        """Show a sentence computed in this run (e.g. what transfers) as a paragraph."""
        _display_markdown(text)

    def unavailable(self, data: StudyData, *needs: str, what: str = "this section") -> bool:
        """True (with a note shown) when ``data`` lack one of ``needs``; the plotting and table
        helpers accept ``None`` in that case, so notebooks need no ``if``."""
        missing = data.lacks(*needs)
        if missing:
            self.note(f"{what} needs {', '.join(missing)}, which the data ({data.spec}) lack: "
                      f"skipped.")
        return bool(missing)

    # -- headline ------------------------------------------------------------------------------
    @property
    def json_path(self) -> Path:
        return self.out_dir / f"{self.name}.json"

    def _census(self) -> dict:
        """This run's work (since :attr:`counters`): ``cache`` (data sets and fits from the
        cache or built), ``fits`` (the census of every fit asked for), ``cpu_seconds``
        (kernel, workers, total) and ``slot_wait_seconds`` (time the kernel waited for a
        core of a scheduled run)."""
        done = evaluate.since(self.counters)
        data = {k: int(v - self.counters.get("data", {}).get(k, 0))
                for k, v in data_cache_stats().items()}
        return {"cache": {**done["cache"], **data}, "fits": done["fits"],
                "cpu_seconds": done["cpu_seconds"],
                "slot_wait_seconds": round(cores.slot_wait_seconds(), 1)}

    def finish(self, headline: dict) -> None:
        """Write the notebook's headline numbers (plain JSON, ``json_path``) for the index page
        and the tests."""
        census = self._census()
        constant = [f"{r['one_class_constant']} of the {r['fits']} {r['model']} fits of "
                    f"{r['step']}" for r in census["fits"] if r.get("one_class_constant")]
        if constant:
            self.note("Constant scores: " + "; ".join(constant) + " had training samples of "
                      "one class only, so no model could be learned: their test samples got "
                      "the constant score 0.5 (AUROC 0.5; e.g. a robot's first day, before it "
                      "has seen both outcomes).")
        payload = {"notebook": self.name, "run_id": self.run_id, "params": self.params,
                   "sources": self.sources, "notes": self.notes, "skipped": self.skips,
                   "settings": self.settings,
                   "started": self.started,
                   "finished": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
                   "version": package_version(), "commit": git_commit(),
                   "seconds": round(time.perf_counter() - self.t0, 1),
                   "reads": list(self.reads), "reads_headlines": list(self.reads_headlines),
                   "read_kept": dict(self.kept_headlines),
                   **census,
                   "tables": self.tables,
                   # the kernels this notebook's numbers were computed with (intent.arithmetic)
                   "arithmetic": arithmetic.status(),
                   "headline": jsonable(headline)}
        self.out_dir.mkdir(parents=True, exist_ok=True)
        tmp = self.json_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(payload, indent=1, allow_nan=False))
        os.replace(tmp, self.json_path)
        if not self.headless:
            _display_markdown(f"Headline numbers written to `{self.json_path}`.")


def _display_html(text: str) -> None:
    try:
        from IPython.display import HTML, display

        display(HTML(text))
    except Exception:  # pragma: no cover - outside IPython
        print(text)


def _register_table_formatter(run: "Run") -> None:
    """Under ``intent.report``: every DataFrame or Styler a cell shows is shown through
    :meth:`Run._table_html` (numbered, with its CSV link)."""
    try:
        from IPython import get_ipython
    except Exception:  # pragma: no cover
        return
    ip = get_ipython()
    if ip is None:
        return
    fmt = ip.display_formatter.formatters["text/html"]
    fmt.for_type(pd.DataFrame, lambda df: run._table_html(df))
    fmt.for_type(Styler, lambda st: run._table_html(st))


def _display_markdown(text: str) -> None:
    try:
        from IPython.display import Markdown, display

        display(Markdown(text))
    except Exception:  # pragma: no cover - outside IPython
        print(text)


def start(name: str, namespace: dict | None = None, *, reads=(), reads_headlines=(),
          **params) -> Run:
    """Begin a notebook's run.  ``namespace`` (pass ``globals()``) contributes its plain-typed
    UPPER_CASE names, i.e. the parameters cell after papermill's injection; ``params`` adds more.
    ``reads``: the notebooks whose output (their data in the cache, their fits, their
    headlines) this one reads; the report runner runs them first (:mod:`intent.report.schedule`
    reads this declaration from the notebook's source). ``reads_headlines``: notebooks of
    which it reads only the headlines, through :func:`run_headlines`: the runner may start it
    before they end, and it waits for them there. Under ``intent.report`` the header is
    added to the HTML at export, and the kernel takes a core of the run
    (:func:`intent.cores.hold_slot`); interactively (JupyterLab) the header is shown here."""
    got = {}
    for k, v in (namespace or {}).items():
        if k.isupper() and not k.startswith("_") and isinstance(v, PLAIN_TYPES):
            got[k] = v
    got.update(params)
    headless = os.environ.get(ENV_HEADLESS) == "1"
    # interactive runs (JupyterLab) never overwrite the headlines of the rendered reports
    out_dir = Path(os.environ.get(ENV_OUT) or (CACHE_DIR / "interactive"))
    cores.hold_slot()            # a scheduled run's core, for this kernel's cells
    run = Run(name=name, params=jsonable(got), out_dir=out_dir,
              run_id=os.environ.get(ENV_RUN_ID, "interactive"), headless=headless,
              reads=tuple(reads), reads_headlines=tuple(reads_headlines))
    run.counters["data"] = data_cache_stats()
    plots.setup()
    if headless:
        _register_table_formatter(run)
    if not headless:
        _display_markdown(f"**{name}** -- parameters: "
                          + ", ".join(f"`{k}={v!r}`" for k, v in got.items()))
    return run
