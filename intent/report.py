"""Run the study's notebooks headlessly and publish them as self-contained HTML reports.

Command line (called by ``make reproduce``)::

    python -m intent.report --data coffee --seed 0 [--quick] [--out reports] [--only 02 03]

runs every ``notebooks/NN-topic.py`` in order with papermill (kernel ``python3``), injects the
parameters ``DATA`` / ``SEED`` / ``QUICK``, and exports each executed notebook to
``reports/NN-topic.html`` (figures embedded as PNG, code cells hidden, a header stating what the
data are, the parameters, the seed, the package version / git commit and the run date).  Every
notebook's last cell writes its headline numbers to ``reports/NN-topic.json``
(:meth:`Run.finish`); from those :func:`build_index` computes the claims table of
``reports/index.html`` (see :mod:`intent.claims`, the list of the paper's claims and the rule that
decides whether each holds).

Failure policy: a cell error stops the run with the notebook and the cell named, exit status 1.
Nothing that looks complete is left behind: reports are written to a temporary name and renamed
on success; on failure the failed notebook's report and JSON are removed (its executed notebook is
kept as ``NN-topic.FAILED.html`` for diagnosis), so are those of the notebooks not run, and the
index page states the run failed.

Notebook side (the only API the notebooks use from this module)::

    run = report.start("02-feature-ablation", globals())   # after the parameters cell
    data = run.load(DATA, n_sequences=...)                  # simulated scenario or a recording
    ...
    run.finish({"pooled_auroc": ...})                       # last cell: headline JSON
"""
from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import html
import json
import logging
import os
import subprocess
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .config import CACHE_DIR, NOTEBOOKS_DIR, REPORTS_DIR, ROOT, SCENARIOS, is_scenario

log = logging.getLogger("intent.report")

#: the simulator's scenario names: any other DATA value is a path to a recording
#: environment variables report.py passes to the notebook kernels
ENV_OUT = "INTENT_REPORT_DIR"
ENV_RUN_ID = "INTENT_RUN_ID"
ENV_HEADLESS = "INTENT_HEADLESS"
#: where quick runs go (git-ignored: a .gitignore is written into it)
QUICK_REPORTS_DIR = REPORTS_DIR / "quick"
#: each HTML report must stay below this size
MAX_REPORT_BYTES = 5 * 1024 * 1024
#: cell timeout for papermill (s): generous, a stuck cell still ends the run
CELL_TIMEOUT_S = 3600
PLAIN_TYPES = (type(None), str, bool, int, float, list, dict)


# --------------------------------------------------------------------------------------------
# provenance
# --------------------------------------------------------------------------------------------
def package_version() -> str:
    try:
        from importlib.metadata import version

        return version("intent")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def git_commit() -> str:
    """Short commit hash of the working tree, with ``+dirty`` when tracked files are modified."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                              capture_output=True, timeout=10, check=True).stdout.strip()
    except Exception:
        return "unknown (not a git checkout)"
    try:
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               text=True, capture_output=True, timeout=10).stdout.strip()
    except Exception:
        dirty = ""
    return head + ("+dirty" if dirty else "")


def git_head(short: bool = True) -> str | None:
    """``git rev-parse [--short] HEAD`` of the checkout, None outside git."""
    try:
        return subprocess.run(["git", "rev-parse", *(["--short"] if short else []), "HEAD"],
                              cwd=ROOT, text=True, capture_output=True, timeout=10,
                              check=True).stdout.strip()
    except Exception:
        return None


#: the code a report depends on: a change here since the render commit makes reports stale
REPORT_CODE_PATHS = ("intent", "notebooks", "environment/requirements.txt")


def rendered_commit(out_dir: Path | str = REPORTS_DIR) -> str | None:
    """The commit the reports in ``out_dir`` were rendered from, as recorded in their
    ``index.html`` (``<meta name="intent-commit">``; ``+dirty`` kept), None without one."""
    import re

    try:
        page = (Path(out_dir) / "index.html").read_text()
    except FileNotFoundError:
        return None
    m = (re.search(r'<meta name="intent-commit" content="([^"]*)"', page)
         or re.search(r"git commit <code>([^<]*)</code>", page))   # indexes before the meta tag
    return html.unescape(m.group(1)) if m else None


def staleness(out_dir: Path | str = REPORTS_DIR) -> dict:
    """Are the reports in ``out_dir`` older than the code? ``rendered`` (commit of the index),
    ``head`` (current HEAD), ``dirty_render`` (rendered from a modified tree), ``changed``
    (files of :data:`REPORT_CODE_PATHS` that differ between the render commit and the working
    tree: ``git diff --name-only``), ``stale`` (True when anything changed, the render was dirty
    or the commit is unknown) and ``message`` (what to do)."""
    rendered = rendered_commit(out_dir)
    head = git_head()
    out = {"rendered": rendered, "head": head, "dirty_render": False, "changed": [],
           "stale": True}
    if rendered is None:
        out["message"] = (f"{Path(out_dir) / 'index.html'} records no render commit: "
                          f"re-render with make reproduce")
        return out
    commit = rendered.split("+")[0]
    out["dirty_render"] = rendered.endswith("+dirty")
    try:
        diff = subprocess.run(["git", "diff", "--name-only", commit, "--", *REPORT_CODE_PATHS],
                              cwd=ROOT, text=True, capture_output=True, timeout=30, check=True)
        out["changed"] = [f for f in diff.stdout.splitlines() if f.strip()]
    except Exception as e:
        out["message"] = f"cannot compare render commit {commit} with the code: {e}"
        return out
    out["stale"] = bool(out["changed"]) or out["dirty_render"]
    if out["stale"]:
        what = (f"{len(out['changed'])} code file(s) changed since" if out["changed"]
                else "rendered from a modified working tree at")
        out["message"] = (f"the reports in {out_dir} are older than the code: {what} their "
                          f"render commit {rendered} (HEAD {head}): run make reproduce")
    else:
        out["message"] = (f"the reports in {out_dir} were rendered from {rendered}; the code "
                          f"(intent/, notebooks/, requirements) is unchanged since (HEAD {head})")
    return out


def model_provenance(quick: bool = False, seed: int = 0,
                     feature_sets: tuple = ("f1", "f5", "f6")) -> dict:
    """The MLP and LSTM this run uses beside the paper's (sec. 3.3): the hyperparameters read
    off the estimators of :func:`intent.models.make_model` (with :data:`QUICK_MODEL_PARAMS` in
    quick mode) and their trainable parameters counted on built models, per feature set:
    the MLP fitted briefly on random rows of that width (``coefs_`` + ``intercepts_``), the
    LSTM's torch module (:func:`intent.models.n_parameters`)."""
    import numpy as np

    from . import paper
    from .features import FEATURE_SETS
    from .models import _make_net, make_model, n_parameters

    def params(name):
        return (QUICK_MODEL_PARAMS.get(name) or {}) if quick else {}

    mlp = make_model("mlp", seed=seed, **params("mlp"))
    lstm = make_model("lstm", seed=seed, **params("lstm"))
    mp = mlp.estimator.get_params()
    lp = lstm.get_params()
    rng = np.random.default_rng(seed)
    counts = {"mlp": {}, "lstm": {}}
    for fs in feature_sets:
        k = len(FEATURE_SETS[fs].columns)
        X = rng.normal(size=(300, k))
        y = (X[:, 0] + rng.normal(size=300) > 0).astype(int)
        fitted = make_model("mlp", seed=seed, max_iter=2).fit(X, y)
        clf = fitted.pipeline_.named_steps["clf"]
        counts["mlp"][fs] = int(sum(c.size for c in clf.coefs_)
                                + sum(b.size for b in clf.intercepts_))
        counts["lstm"][fs] = n_parameters(_make_net(k, lp["hidden_size"], lp["num_layers"]))
    sizes = mp["hidden_layer_sizes"]
    return {
        "mlp": {"ours": f"{len(sizes)} hidden layers x {'/'.join(map(str, sizes))} "
                        f"{mp['activation']} units; {mp['solver']} lr {mp['learning_rate_init']:g}, batch "
                        f"{mp['batch_size']}, stops after {mp['n_iter_no_change']} epochs "
                        f"without a gain on {mp['validation_fraction']:.0%} validation rows "
                        f"(bound {mp['max_iter']})",
                "paper": "2 hidden layers x 30 sigmoid units",
                "parameters": counts["mlp"]},
        "lstm": {"ours": f"{lp['num_layers']} LSTM layers x {lp['hidden_size']} units + linear "
                         f"read-out; Adam (intent.models) lr {lp['lr']:g}, batch {lp['batch_size']} sequences, "
                         f"stops after {lp['patience']} epochs without a gain on "
                         f"{lp['val_fraction']:.0%} validation sequences (bound "
                         f"{lp['max_epochs']})",
                 "paper": "2 LSTM cells x 10-d hidden state",
                 "parameters": counts["lstm"]},
        "paper_parameters": paper.MODEL_PARAMETERS_APPROX,
    }


def _models_html(models: dict | None) -> str:
    if not models:
        return ""
    rows = []
    for key, label in (("mlp", "MLP"), ("lstm", "LSTM")):
        m = models.get(key) or {}
        n = ", ".join(f"{v} on {fs}" for fs, v in (m.get("parameters") or {}).items())
        rows.append(f"<b>{label}</b>: {html.escape(m.get('ours', '?'))}; {html.escape(n)} "
                    f"trainable parameters (paper: {html.escape(m.get('paper', '?'))}, about "
                    f"{models.get('paper_parameters')})")
    return "<li>models: " + "<br>".join(rows) + "</li>"


def _cache_text(headline: dict | None, seconds: float | None) -> str:
    c = (headline or {}).get("cache") or {}
    run_s = f"rendered in {seconds:.0f} s" if seconds is not None else ""
    if not c:
        return run_s
    fits = c.get("fits_cached", 0) + c.get("fits_run", 0)
    # counted: the fits of intent.evaluate (not the online predictor's fit_cached retraining)
    if fits == 0:
        how = "no cross-validation fits"
    elif c.get("fits_run", 0) == 0:
        how = (f"<b>all {fits} cross-validation fits loaded from the cache</b> (.cache/, "
               f"results of an earlier run)")
    elif c.get("fits_cached", 0) == 0:
        how = f"all {fits} cross-validation fits run now"
    else:
        how = (f"{c['fits_cached']} of {fits} cross-validation fits loaded from the cache, "
               f"{c['fits_run']} run now")
    data = c.get("data_cached", 0) + c.get("data_built", 0)
    dtxt = (f"; data: {c.get('data_cached', 0)} of {data} data sets from the cache"
            if data else "")
    return f"{run_s}; {how}{dtxt}"


def describe_data(data: str) -> str:
    """One line for the report header: SIMULATED scenario, or which recording."""
    if is_scenario(data):
        return (f"SIMULATED data: scenario '{data}' of intent.simulate (the paper's recordings "
                f"were never published; every number here comes from the simulator)")
    p = Path(str(data))
    return f"RECORDED data: {p.name} ({p.resolve() if p.exists() else p}, missing!)" \
        if not p.exists() else f"RECORDED data: {p.resolve()}"


# --------------------------------------------------------------------------------------------
# data loading, shared by the notebooks (cached on disk: simulating the coffee day takes ~30 s)
# --------------------------------------------------------------------------------------------
_CODE_FILES = ("dataset.py", "segment.py", "label.py", "schema.py", "load.py", "features.py")


def _code_hash() -> str:
    """Hash of the modules that determine the data (the simulator package included), so the
    on-disk cache follows code changes."""
    h = hashlib.sha1()
    here = Path(__file__).resolve().parent
    files = [here / n for n in _CODE_FILES] + sorted((here / "simulate").glob("*.py")) \
        + [here / "simulate.py"]
    for f in files:
        if f.exists():
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _file_hash(path: Path) -> str:
    """Identity of a recording and its sidecars (path, size, modification time)."""
    h = hashlib.sha1()
    for f in sorted(path.parent.glob(path.name.rsplit(".", 1)[0] + "*")):
        st = f.stat()
        h.update(f"{f.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


@dataclass
class StudyData:
    """What a notebook works on: the labelled data plus, for simulated data, the simulator's
    ground truth (``truth``) and interaction events; ``None`` where a recording lacks them."""

    spec: str
    labelled: Any                    # intent.label.LabelledData
    simulated: bool
    tracks: Any = None               # the raw track table
    truth: Any = None                # per-track ground truth (simulator only)
    events: Any = None               # interaction events (simulator, or a recording's sidecar)
    simulation: Any = None           # the intent.Simulation (simulator only)
    description: str = ""

    @property
    def labeller(self) -> str:
        return str(self.labelled.report.get("labeller", "")) if self.labelled.report else ""

    @property
    def has_head_yaw(self) -> bool:
        s = self.labelled.samples
        return "head_yaw" in s.columns and bool(s["head_yaw"].notna().any())

    @property
    def has_torso_yaw(self) -> bool:
        s = self.labelled.samples
        return "torso_yaw" in s.columns and bool(s["torso_yaw"].notna().any())

    @property
    def has_truth(self) -> bool:
        return self.truth is not None

    @property
    def n_days(self) -> int:
        seqs = self.labelled.sequences
        return int(seqs["day"].nunique()) if "day" in seqs.columns else 0

    def segments(self):
        """The segmented sequences *before* labelling (positive ones not yet cut at the
        interaction), at the labelled data's rate: what the labelling heuristics look at."""
        from .segment import segment as _segment

        return _segment(self.tracks, rate_hz=self.labelled.rate_hz)

    def lacks(self, *needs: str) -> list[str]:
        """Names among ``needs`` (``torso_yaw``, ``head_yaw``, ``truth``, ``events``) the data lack."""
        have = {"torso_yaw": self.has_torso_yaw, "head_yaw": self.has_head_yaw,
                "truth": self.has_truth, "events": self.events is not None}
        return [n for n in needs if not have.get(n, False)]


def _load_dataset(spec: str, seed: int, n_sequences, rate_hz: float, key: str):
    from .dataset import load_dataset

    return load_dataset(spec, seed=seed, n_sequences=n_sequences, rate_hz=rate_hz)


#: data sizes in quick mode (sequences; None = the scenario's full size)
QUICK_N_SEQUENCES = {"coffee": 100, "waiter": 120, "info": 72}


def resolve_n_sequences(spec: str, n_sequences: int | None, quick: bool) -> int | None:
    """``n_sequences`` if given, else the quick-mode size (quick) or the scenario's default."""
    if n_sequences is not None:
        return int(n_sequences)
    return QUICK_N_SEQUENCES.get(str(spec)) if quick else None


def load_data(spec: str, *, seed: int = 0, n_sequences: int | None = None,
              rate_hz: float = 10.0, cache: bool = True) -> StudyData:
    """The simulated scenario ``spec`` (``coffee``, ``waiter``, ``info``) labelled by its own
    signal, or a recording (see :func:`intent.dataset.load_dataset`: ``.parquet``/``.csv``
    track table or Kinect ``.json``, optional ``.events.csv`` / ``.sensor.json`` sidecars).
    Cached on disk, keyed by the arguments, the recording's files and the data modules' code."""
    if is_scenario(spec):
        key = _code_hash()
    else:
        path = Path(str(spec))
        if not path.exists():
            raise FileNotFoundError(
                f"DATA={spec!r} is neither a simulator scenario {SCENARIOS} nor an existing file")
        spec = str(path.resolve())
        key = _code_hash() + _file_hash(path)
    fn = _memory().cache(_load_dataset) if cache else _load_dataset
    args = (str(spec), int(seed), n_sequences, float(rate_hz), key)
    hit = bool(cache) and fn.check_call_in_cache(*args)
    _DATA_STATS["data_cached" if hit else "data_built"] += 1
    ds = fn(*args)
    sim = ds.simulation
    events = getattr(sim, "events", None) if sim is not None else None
    return StudyData(spec=str(spec), labelled=ds.data, simulated=bool(ds.simulated),
                     tracks=ds.tracks, truth=getattr(sim, "truth", None), events=events,
                     simulation=sim, description=ds.description)


#: data sets this process loaded from the cache / built (see :func:`cache_stats`)
_DATA_STATS = {"data_cached": 0, "data_built": 0}


def _memory():
    from joblib import Memory

    return Memory(str(CACHE_DIR / "report-data"), verbose=0)


#: protocol sizes of a full run: the paper's (5 folds, 10 SSL days, 20 runs) and this study's
#: bootstrap replicates; ``QUICK_SETTINGS`` are the quick-mode ones (make reproduce QUICK=1)
def _full_settings() -> dict:
    from . import paper

    return {"n_folds": 5, "n_boot": 200, "n_boot_seq": 1000, "n_days": paper.SSL_N_DAYS,
            "n_runs": paper.SSL_N_RUNS, "waiter_days": max(paper.WAITER_DAY_AUROC),
            "sensitivity_sequences": 1200}


#: n_boot: replicates of the ablation's intervals (every model x feature set; none in quick
#: mode, where they cost more than the fits); n_boot_seq: sequence-level intervals and the
#: paired test (cheap)
QUICK_SETTINGS = {"n_folds": 2, "n_boot": 0, "n_boot_seq": 50, "n_days": 6, "n_runs": 1,
                  "waiter_days": 3, "sensitivity_sequences": 100}
#: quick mode only: a lighter training schedule (the LSTM stops after 3 epochs without a
#: validation-loss gain instead of 6; the MLP after 3 instead of 5)
QUICK_MODEL_PARAMS = {"lstm": {"patience": 3}, "mlp": {"n_iter_no_change": 3}}


def protocol_sizes(quick: bool, **sizes):
    """The protocol sizes a notebook runs with: ``sizes`` maps settings of
    :func:`_full_settings` (``n_folds=N_FOLDS``, ``n_days=N_DAYS``...) to the values of the
    notebook's parameters cell, which shows the full defaults. In quick mode a value still at its
    full default becomes the quick size (:data:`QUICK_SETTINGS`); any other value is kept. Returns
    the values in the order given (one value alone, not a tuple)."""
    full = _full_settings()
    unknown = sorted(set(sizes) - set(full))
    if unknown:
        raise KeyError(f"protocol_sizes: no protocol setting {unknown}; the settings are "
                       f"{sorted(full)}")
    values = tuple(QUICK_SETTINGS[k] if quick and v == full[k] else v for k, v in sizes.items())
    return values[0] if len(values) == 1 else values


# --------------------------------------------------------------------------------------------
# notebook side: start() ... finish()
# --------------------------------------------------------------------------------------------
def _jsonable(obj):
    """Convert numpy / pandas scalars and containers to plain JSON (NaN -> None)."""
    import math

    try:
        import numpy as np
    except Exception:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if np is not None:
        if isinstance(obj, np.ndarray):
            return [_jsonable(v) for v in obj.tolist()]
        if isinstance(obj, np.generic):
            obj = obj.item()
    if hasattr(obj, "to_dict") and not isinstance(obj, type):
        return _jsonable(obj.to_dict())
    if isinstance(obj, float):
        return None if not math.isfinite(obj) else obj
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    return str(obj)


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
    settings: dict = field(default_factory=dict)
    tables: list = field(default_factory=list)
    t0: float = field(default_factory=time.perf_counter)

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
        import re

        from pandas.io.formats.style import Styler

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
             rate_hz: float = 10.0) -> StudyData:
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
        :mod:`intent.realdata`, call it themselves)."""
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
            table = QUICK_SETTINGS if self.params.get("QUICK") else _full_settings()
            value = table[name]
        self.settings[name] = value
        return value

    def model(self, name: str):
        """The model to evaluate: its name (full mode: ``intent.make_model(name)`` defaults), or
        in quick mode an estimator with :data:`QUICK_MODEL_PARAMS` (recorded in the header)."""
        params = QUICK_MODEL_PARAMS.get(str(name)) if self.params.get("QUICK") else None
        if not params:
            return name
        from .models import make_model

        self.settings[f"{name} (quick)"] = params
        return make_model(name, seed=int(self.params.get("SEED", 0)), **params)

    def ablation(self, data: StudyData, models: list, feature_sets: list, *, n_folds: int,
                 n_boot: int, return_predictions: bool = False, bins=None):
        """:func:`intent.evaluate.run_feature_ablation` with :meth:`model` for each name; the
        table and the predictions are keyed by the names given. ``bins``: distance bins in
        metres (default the paper's seven)."""
        from . import evaluate

        resolved = [self.model(m) for m in models]
        rename = {type(r).__name__: m for m, r in zip(models, resolved) if not isinstance(r, str)}
        out = evaluate.run_feature_ablation(data.labelled, resolved, feature_sets,
                                            n_folds=n_folds, seed=int(self.params.get("SEED", 0)),
                                            n_boot=n_boot, return_predictions=True,
                                            bins=evaluate.PAPER_BINS if bins is None else bins)
        table, preds = out
        if rename:
            table = table.assign(model=table["model"].replace(rename))
            preds = {(rename.get(m, m), f): p for (m, f), p in preds.items()}
        return (table, preds) if return_predictions else table

    def feature_sets(self, data: StudyData, wanted: list) -> list:
        """The feature sets of ``wanted`` the data support (a note names those dropped)."""
        from .features import available_feature_sets

        ok = set(available_feature_sets(data.labelled.samples))
        keep = [f for f in wanted if f in ok]
        dropped = [f for f in wanted if f not in ok]
        if dropped:
            self.note(f"the data ({data.spec}) lack the yaw columns that "
                      f"{', '.join(dropped)} need: those feature sets are left out.")
        return keep

    def feature_set(self, data: StudyData, wanted: str) -> str:
        """``wanted`` if the data support it, else the richest available one (with a note)."""
        keep = self.feature_sets(data, [wanted])
        if keep:
            return wanted
        from .features import available_feature_sets

        fallback = available_feature_sets(data.labelled.samples)[-1]
        self.note(f"using {fallback} instead of {wanted}.")
        return fallback

    def note(self, text: str) -> None:
        """Show a note in the report and keep it in the headline JSON (e.g. what a recording
        lacks, so a section is skipped instead of failing)."""
        self.notes.append(text)
        _display_markdown(f"> **Note.** {text}")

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

    def finish(self, headline: dict) -> None:
        """Write the notebook's headline numbers (plain JSON, ``json_path``) for the index page
        and the tests."""
        payload = {"notebook": self.name, "run_id": self.run_id, "params": self.params,
                   "sources": self.sources, "notes": self.notes, "settings": self.settings,
                   "started": self.started,
                   "finished": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
                   "version": package_version(), "commit": git_commit(),
                   "seconds": round(time.perf_counter() - self.t0, 1),
                   "cache": cache_stats(), "tables": self.tables,
                   "headline": _jsonable(headline)}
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


def cache_stats() -> dict:
    """What this process took from the on-disk caches: ``fits_cached`` / ``fits_run`` (the
    cross-validation fits of :mod:`intent.evaluate`, looked up before they run) and
    ``data_cached`` / ``data_built`` (the data sets of :func:`load_data`)."""
    from . import evaluate

    return {**evaluate.cache_stats(), **_DATA_STATS}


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
    import pandas as pd
    from pandas.io.formats.style import Styler

    fmt = ip.display_formatter.formatters["text/html"]
    fmt.for_type(pd.DataFrame, lambda df: run._table_html(df))
    fmt.for_type(Styler, lambda st: run._table_html(st))


def _display_markdown(text: str) -> None:
    try:
        from IPython.display import Markdown, display

        display(Markdown(text))
    except Exception:  # pragma: no cover - outside IPython
        print(text)


def start(name: str, namespace: dict | None = None, **params) -> Run:
    """Begin a notebook's run.  ``namespace`` (pass ``globals()``) contributes its plain-typed
    UPPER_CASE names, i.e. the parameters cell after papermill's injection; ``params`` adds more.
    Under ``intent.report`` the header is added to the HTML at export; interactively (JupyterLab)
    it is shown here."""
    got = {}
    for k, v in (namespace or {}).items():
        if k.isupper() and not k.startswith("_") and isinstance(v, PLAIN_TYPES):
            got[k] = v
    got.update(params)
    headless = os.environ.get(ENV_HEADLESS) == "1"
    # interactive runs (JupyterLab) never overwrite the headlines of the rendered reports
    out_dir = Path(os.environ.get(ENV_OUT) or (CACHE_DIR / "interactive"))
    run = Run(name=name, params=_jsonable(got), out_dir=out_dir,
              run_id=os.environ.get(ENV_RUN_ID, "interactive"), headless=headless)
    from . import plots

    plots.setup()
    if headless:
        _register_table_formatter(run)
    if not headless:
        _display_markdown(f"**{name}** -- parameters: "
                          + ", ".join(f"`{k}={v!r}`" for k, v in got.items()))
    return run


# --------------------------------------------------------------------------------------------
# headline builders: results -> the plain dict a notebook's last cell writes
# (``summary`` is what the index page shows next to the link; claims read the other keys,
# see intent.claims.HEADLINE_KEYS)
# --------------------------------------------------------------------------------------------
def headline_data(data: StudyData) -> dict:
    import numpy as np

    seqs = data.labelled.sequences
    dur = (seqs["t_end"] - seqs["t_start"]).to_numpy(float)
    h = {"n_sequences": int(len(seqs)), "n_positive": int(seqs["label"].sum()),
         "fraction_positive": float(seqs["label"].mean()) if len(seqs) else None,
         "n_samples": int(len(data.labelled.samples)),
         "hours": float(dur.sum() / 3600.0), "median_duration_s": float(np.median(dur))
         if len(dur) else None, "n_days": data.n_days, "simulated": data.simulated,
         "has_head_yaw": data.has_head_yaw, "has_truth": data.has_truth}
    h["summary"] = {"sequences": h["n_sequences"], "interacting": h["n_positive"],
                    "tracked hours": round(h["hours"], 2)}
    return h


def headline_labeling(data: StudyData, label_quality: dict | None = None,
                      length_cue=None, sensitivity=None) -> dict:
    """Headline of 01-labeling: label counts and, on simulated data, agreement with truth and
    the self-labels' precision and recall beside two control labellers
    (:func:`intent.study.label_quality`)."""
    from . import plots

    seqs = data.labelled.sequences
    h = {"n_sequences": int(len(seqs)), "n_positive": int(seqs["label"].sum()),
         "labeller": data.labeller, "report": data.labelled.report,
         "label_quality": label_quality or {},
         "length_cue": (length_cue.to_dict(orient="index")
                        if hasattr(length_cue, "to_dict") else {}),
         "label_noise_sensitivity": (sensitivity.to_dict()
                                     if hasattr(sensitivity, "to_dict") else {})}
    summ = plots.label_agreement_summary(data)
    if "value" in summ.columns:
        h["agreement"] = summ["value"].to_dict()
    h["summary"] = {"interacting sequences": h["n_positive"], "of": h["n_sequences"]}
    for k in ("precision of the self-labels", "recall of the self-labels"):
        if k in h.get("agreement", {}):
            h["summary"][k] = h["agreement"][k]
    return h


def _cell(table, model, fs, metric, col="value"):
    t = table[(table["model"] == model) & (table["feature_set"] == fs)
              & (table["metric"] == metric)]
    return float(t[col].iloc[0]) if len(t) else None


def _grid(table, metric, col="value") -> dict:
    t = table[table["metric"] == metric]
    out = {}
    for m in dict.fromkeys(t["model"]):
        out[m] = {fs: _cell(table, m, fs, metric, col)
                  for fs in dict.fromkeys(t.loc[t["model"] == m, "feature_set"])}
    return out


def _grid_ci(table, metric) -> dict:
    lo, hi = _grid(table, metric, "ci_low"), _grid(table, metric, "ci_high")
    return {m: {fs: [lo[m][fs], hi[m][fs]] for fs in lo[m]} for m in lo}


def headline_ablation(table) -> dict:
    """Headline of 02-feature-ablation from :func:`intent.evaluate.run_feature_ablation`."""
    from . import paper

    pooled = _grid(table, "pooled_auroc")
    m, f = paper.PAPER_CHOICE
    vals = [v for row in pooled.values() for v in row.values() if v is not None]
    return {"pooled_auroc": pooled, "pooled_auroc_ci": _grid_ci(table, "pooled_auroc"),
            "average_precision": _grid(table, "average_precision"),
            "summary": {f"pooled AUROC {m.upper()} {f}": (pooled.get(m) or {}).get(f),
                        "best pooled AUROC": max(vals) if vals else None,
                        "paper's best (Table 2)": max(v for r in paper.TABLE2_POOLED_AUROC.values()
                                                      for v in r.values())}}


def headline_per_bin(table, velocity_test: dict | None = None) -> dict:
    """Headline of 03-per-bin-auroc from :func:`intent.evaluate.run_feature_ablation` (and
    :func:`intent.study.velocity_tests`)."""
    from . import evaluate, paper

    t = table[table["metric"] == "bin_auroc"]
    # the table's bins in order: the paper's seven, or those a recording's range needed
    labels = list(dict.fromkeys(t["bin"])) or list(evaluate.BIN_LABELS)
    per_bin = {}
    for mdl in dict.fromkeys(t["model"]):
        per_bin[mdl] = {}
        for fs in dict.fromkeys(t.loc[t["model"] == mdl, "feature_set"]):
            rows = t[(t["model"] == mdl) & (t["feature_set"] == fs)].set_index("bin")
            per_bin[mdl][fs] = [float(rows["value"].get(b)) if b in rows.index else None
                                for b in labels]
    mean = _grid(table, "mean_bin_auroc")
    best = evaluate.best_configuration(table, "mean_bin_auroc")
    m, f = paper.PAPER_CHOICE
    return {"bins": labels, "per_bin_auroc": per_bin, "per_bin_mean": mean,
            "per_bin_mean_ci": _grid_ci(table, "mean_bin_auroc"), "best": list(best),
            "velocity_test": velocity_test or {},
            "summary": {f"mean per-bin AUROC {m.upper()} {f}": (mean.get(m) or {}).get(f),
                        "best configuration": f"{best[0].upper()} {best[1]} "
                                              f"({(mean.get(best[0]) or {}).get(best[1]):.3f})",
                        "LC on f1 (near 0.5 expected)": (mean.get("lc") or {}).get("f1")}}


def _curve_points(sm, step: float = 0.05) -> dict:
    c = sm.grid(step)
    return {"thresholds": c["threshold"].tolist(), "recall": c["tpr"].tolist(),
            "precision": c["precision"].tolist(), "fpr": c["fpr"].tolist(),
            "mean_advance_s": c["advance_time_s"].tolist(),
            "mean_advance_m": c["advance_distance_m"].tolist()}


def headline_sequence(sm, ci: dict | None = None, prefix: str = "") -> dict:
    """Sequence-level headline (04-sequence-level; 06 with ``prefix='transfer_'``) from
    :class:`intent.evaluate.SequenceMetrics` and a :func:`intent.evaluate.bootstrap_ci`."""
    from . import paper

    r1 = sm.recall1 or {}
    at = sm.at(paper.TRANSFER_THRESHOLD)
    h = {"sequence_auroc": sm.auroc, "sequence_auroc_ci": [ci["low"], ci["high"]] if ci else None,
         "sequence_average_precision": sm.average_precision,
         "n_positive": sm.n_positive, "n_negative": sm.n_negative,
         "recall1_threshold": sm.recall1_threshold,
         "precision_at_recall1": r1.get("precision"), "fpr_at_recall1": r1.get("fpr"),
         "advance_s_at_recall1": r1.get("advance_time_s"),
         "advance_m_at_recall1": r1.get("advance_distance_m"),
         "at_paper_threshold": {"threshold": at.get("threshold"), "recall": at.get("tpr"),
                                "precision": at.get("precision"),
                                "advance_s": at.get("advance_time_s")},
         **_curve_points(sm)}
    if prefix:
        h = {(prefix + k if not k.startswith(prefix) else k): v for k, v in h.items()}
        h[prefix + "auroc"] = h.pop(prefix + "sequence_auroc")
    return h


def headline_sequence_level(sm, ci: dict | None = None, study: dict | None = None) -> dict:
    """Headline of 04-sequence-level; ``study`` is the headline of
    :func:`intent.study.sequence_study` (controls, operating point)."""
    if ci is None and study and study.get("auroc_ci"):
        ci = {"low": study["auroc_ci"][0], "high": study["auroc_ci"][1]}
    h = headline_sequence(sm, ci)
    if study:
        h["controls"] = study.get("controls") or {}
        h["operating"] = study.get("operating") or {}
        h["grouping"] = study.get("grouping")
    h["summary"] = {"sequence AUROC": sm.auroc,
                    "recall 1 at threshold": sm.recall1_threshold,
                    "precision there": h["precision_at_recall1"],
                    "mean advance there (s)": h["advance_s_at_recall1"]}
    return h


def headline_ssl(tab, controls: dict | None = None) -> dict:
    """Headline of 05-ssl-days from :func:`intent.evaluate.ssl_days` (and
    :func:`intent.study.ssl_controls`)."""
    from .evaluate import ssl_summary

    s = ssl_summary(tab)
    h = {"days": [int(d) for d in s.index], "median_by_day": s["median"].tolist(),
         "q1_by_day": s["q1"].tolist(), "q3_by_day": s["q3"].tolist(),
         "n_train_sequences": s["n_train_sequences"].tolist(), "n_runs": int(tab["run"].nunique()),
         "model": tab.attrs.get("model"), "feature_set": tab.attrs.get("feature_set"),
         "controls": {k: {"median_by_day": v["median_by_day"]}
                      for k, v in (controls or {}).items()}}
    med = h["median_by_day"]
    h["summary"] = {"median AUROC day 1": med[1] if len(med) > 1 else None,
                    f"median AUROC day {h['days'][-1]}": med[-1], "runs": h["n_runs"]}
    return h


def headline_robot(waiter_table, transfer_result, ci: dict | None = None,
                   study: dict | None = None) -> dict:
    """Headline of 06-robot-scenarios from :func:`intent.evaluate.waiter_days` and
    :func:`intent.evaluate.transfer` (and the control blocks of
    :func:`intent.study.robot_study`)."""
    if ci is None and study and study.get("transfer_auroc_ci"):
        ci = {"low": study["transfer_auroc_ci"][0], "high": study["transfer_auroc_ci"][1]}
    w = {int(r.day): float(r.pooled_auroc) for r in waiter_table.itertuples()}
    h = {"waiter_auroc_by_day": w,
         "waiter_mean_bin_auroc_by_day": {int(r.day): float(r.mean_bin_auroc)
                                          for r in waiter_table.itertuples()}}
    h.update(headline_sequence(transfer_result.sequence, ci, prefix="transfer_"))
    h["transfer_pooled_auroc"] = transfer_result.pooled_auroc
    h["transfer_at_threshold"] = transfer_result.at_threshold
    h["transfer_auroc_ci"] = h.get("transfer_sequence_auroc_ci")
    for k in ("waiter_controls", "waiter_sequence", "waiter_auroc_ci_by_day",
              "transfer_controls", "transfer_sequence", "transfer_operating"):
        if study and k in study:
            h[k] = study[k]
    last = max(w)
    at = transfer_result.at_threshold or {}
    h["summary"] = {f"waiter AUROC day {last}": w[last],
                    "transfer sequence AUROC": h["transfer_auroc"],
                    f"recall / precision at {transfer_result.threshold:g}":
                        f"{at.get('tpr', float('nan')):.2f} / {at.get('precision', float('nan')):.2f}",
                    "advance there (s)": at.get("advance_time_s")}
    return h


# --------------------------------------------------------------------------------------------
# running notebooks
# --------------------------------------------------------------------------------------------
#: notebooks for JupyterLab only (widgets): not run by ``make reproduce``, named on the index
INTERACTIVE_NOTEBOOKS = ("09-explore",)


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


class NotebookFailed(RuntimeError):
    def __init__(self, notebook: str, cell: int | None, message: str):
        self.notebook, self.cell = notebook, cell
        super().__init__(message)


@dataclass
class NotebookResult:
    name: str
    ok: bool
    seconds: float
    html: Path | None = None
    json: Path | None = None
    html_bytes: int = 0
    error: str = ""
    warnings: list = field(default_factory=list)


@dataclass
class RunResult:
    run_id: str
    params: dict
    out_dir: Path
    results: list = field(default_factory=list)
    started: str = ""
    seconds: float = 0.0
    not_run: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.results) and not self.not_run


def _header_html(name: str, params: dict, headline: dict | None, run: dict,
                 seconds: float | None = None) -> str:
    """The header every report starts with."""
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
{_cache_text(headline, seconds)}</li>{_models_html(run.get('models'))}{notes}
</ul>
<div><a href="index.html">&larr; all reports and the claims table</a></div></div>"""


def _source_cell_number(nb_path: Path, source: str) -> int | None:
    """1-based position, in the committed notebook, of the cell with this source."""
    for i, c in enumerate(read_notebook(nb_path).cells, start=1):
        if c.source.strip() == (source or "").strip():
            return i
    return None


#: the lab template without what it would fetch from a CDN: require.js (no widget or JS output
#: in the reports needs it), MathJax (no notebook uses LaTeX), mermaid (no diagrams) and the
#: ipywidgets embedder (widgets are not exported: 09-explore is for JupyterLab)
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
    import re

    page = re.sub(r"/\*.*?\*/", "", page, flags=re.S)   # CSS comments
    pats = (r"""\b(?:src|href)\s*=\s*["']?\s*((?:https?:)?//[^"'\s>]+)""",
            r"""url\(\s*["']?\s*((?:https?:)?//[^"')\s]+)""",
            r"""@import\s+["']((?:https?:)?//[^"']+)""",
            r"""\bimport\s*\(?\s*["']((?:https?:)?//[^"']+)""")
    out = []
    for pat in pats:
        out += re.findall(pat, page, flags=re.I)
    return sorted(set(out))


def _export_html(nb, header: str) -> str:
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
    work = CACHE_DIR / "report-work" / hashlib.sha1(str(out_dir.resolve()).encode()).hexdigest()[:8]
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
        err_cell = cell
    except Exception as e:  # kernel died, timeout, bad notebook...
        error = f"notebook {nb_path.name} could not be executed: {type(e).__name__}: {e}"
        err_cell = None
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
        err_cell = None
    if error is not None:
        _remove(html_path, json_path, *_table_files(out_dir, name))
        if executed.exists():  # keep the executed notebook, clearly marked, for diagnosis
            try:
                nb = nbformat.read(str(executed), as_version=4)
                body, _ = _export_html(nb, f'<div style="background:#fdd;border:3px solid red;'
                                           f'padding:1em;font-size:1.2em"><b>FAILED</b>: '
                                           f'{html.escape(error)}</div>')
                failed_html.write_text(body)
            except Exception:
                pass
        return NotebookResult(name, False, seconds, error=error)
    nb = nbformat.read(str(executed), as_version=4)
    body, warnings = _export_html(nb, _header_html(name, params, headline, run, seconds))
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
            extra_params: dict | None = None, echo=print) -> RunResult:
    """Run the notebooks in order, export them, then write ``index.html``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if out_dir.resolve() == QUICK_REPORTS_DIR.resolve():
        (out_dir / ".gitignore").write_text("# quick-mode reports are not committed\n*\n")
    if not is_scenario(data):  # the kernels run in notebooks/: pass recordings by absolute path
        path = Path(str(data)).expanduser()
        if not path.exists():
            raise SystemExit(f"DATA={data!r} is neither a simulator scenario ({', '.join(SCENARIOS)})"
                             f" nor an existing recording file (.parquet, .csv, Kinect .json)")
        data = str(path.resolve())
    params = {"DATA": str(data), "SEED": int(seed), "QUICK": bool(quick), **(extra_params or {})}
    run_id = _dt.datetime.now().strftime("%Y%m%dT%H%M%S") + "-" + uuid.uuid4().hex[:6]
    run = {"run_id": run_id, "version": package_version(), "commit": git_commit(),
           "date": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
           "models": model_provenance(bool(quick), int(seed))}
    # the kernels inherit this environment (set for the run only, restored afterwards)
    kernel_env = {ENV_OUT: str(out_dir.resolve()), ENV_RUN_ID: run_id, ENV_HEADLESS: "1",
                  "TQDM_DISABLE": "1",  # no progress bars in executed notebooks
                  # inline figures (MPLBACKEND=Agg would silently drop them)
                  "MPLBACKEND": "module://matplotlib_inline.backend_inline",
                  "PYTHONWARNINGS": os.environ.get("PYTHONWARNINGS",
                                                   "ignore::DeprecationWarning")}
    global _CELL_PROGRESS
    from .progress import progress_enabled

    _CELL_PROGRESS = progress_enabled()   # terminal only: not CI, not redirected, not papermill
    saved = {k: os.environ.get(k) for k in kernel_env}
    os.environ.update(kernel_env)
    try:
        return _run_all(data, params, run, run_id, out_dir, nb_dir, only, keep_going, echo)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _run_all(data, params, run, run_id, out_dir, nb_dir, only, keep_going, echo) -> RunResult:
    nbs = notebooks(Path(nb_dir))
    if only:
        nbs = [p for p in nbs if any(p.stem == o or p.stem.startswith(o) for o in only)]
    if not nbs:
        raise SystemExit(f"no notebooks NN-*.py found in {nb_dir}")
    result = RunResult(run_id=run_id, params=params, out_dir=out_dir,
                       started=run["date"])
    _remove(out_dir / "index.html")  # no index of a previous run while this one is under way
    t0 = time.perf_counter()
    try:
        _run_loop(nbs, out_dir, params, run, result, keep_going, echo)
    except BaseException:  # interrupted (Ctrl-C, kill): the index says the run is incomplete
        done = {r.name for r in result.results}
        for nb in nbs:
            if nb.stem not in done and nb.stem not in result.not_run:
                result.not_run.append(nb.stem)
                _remove(out_dir / f"{nb.stem}.html", out_dir / f"{nb.stem}.json",
                        *_table_files(out_dir, nb.stem))
        result.seconds = time.perf_counter() - t0
        build_index(out_dir, result, run)
        raise
    result.seconds = time.perf_counter() - t0
    build_index(out_dir, result, run)
    return result


def _run_loop(nbs, out_dir, params, run, result, keep_going, echo):
    failed = False
    for i, nb in enumerate(nbs, start=1):
        if failed and not keep_going:
            result.not_run.append(nb.stem)
            _remove(out_dir / f"{nb.stem}.html", out_dir / f"{nb.stem}.json",
                    *_table_files(out_dir, nb.stem))
            continue
        if echo is print:
            echo(f"[{i}/{len(nbs)}] {nb.name} ...", flush=True)
        r = run_notebook(nb, out_dir, params, run)
        result.results.append(r)
        if echo is print:
            echo(f"[{i}/{len(nbs)}] {nb.stem}: {'ok' if r.ok else 'FAILED'} in {r.seconds:.1f} s"
                 + (f", {r.html_bytes / 1e6:.2f} MB" if r.ok else ""))
            for w in r.warnings:
                echo("    stderr: " + " | ".join(w.strip().splitlines()[-2:])[:300])
            if not r.ok:
                echo("    " + r.error)
        failed = failed or not r.ok


# --------------------------------------------------------------------------------------------
# the landing page
# --------------------------------------------------------------------------------------------
def read_headlines(out_dir: Path | str = REPORTS_DIR) -> dict[str, dict]:
    out = {}
    for p in sorted(Path(out_dir).glob("[0-9][0-9]-*.json")):
        try:
            out[p.stem] = json.loads(p.read_text())
        except Exception:
            continue
    return out


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.3f}"
    if isinstance(v, list):
        return ", ".join(_fmt(x) for x in v)
    return html.escape(str(v))


def _summary_text(h: dict) -> str:
    """The headline's ``summary`` (a dict or a sentence); else its first scalar entries."""
    summary = h.get("summary") if isinstance(h, dict) else None
    if isinstance(summary, dict):
        return "; ".join(f"{html.escape(str(k))}: {_fmt(v)}" for k, v in summary.items())
    if summary:
        return html.escape(str(summary))
    scal = [(k, v) for k, v in (h or {}).items() if isinstance(v, (int, float, str))][:4]
    return "; ".join(f"{html.escape(str(k))}: {_fmt(v)}" for k, v in scal)


_VERDICT_CLASS = {"holds": "yes", "fails": "no", "not informative": "ni",
                  "not available": "na"}


def _claim_row(c: dict, heads: dict) -> str:
    src = c.get("notebook") or ""
    link = f'<a href="{src}.html">{src}</a>' if src in heads else html.escape(src)
    diff = c.get("difference")
    inside = c.get("paper_in_ci")
    dtxt = "" if diff is None else f"{diff:+.3f}"
    if c.get("ci"):
        dtxt += (f"; CI {c['ci'][0]:.3f}-{c['ci'][1]:.3f}: paper "
                 + ("inside" if inside else "outside"))
    ctl = "<br>".join(
        f"{html.escape(x['name'])}: {html.escape(x.get('text') or _fmt(x.get('measured')))} "
        f"&rarr; rule {'holds' if x['rule_holds'] else 'fails'}"
        for x in c.get("controls", []) if x.get("rule_holds") is not None) or "none computed"
    v = c.get("verdict", "not available")
    why = f'<br><span class="meta">{html.escape(c["why"])}</span>' if c.get("why") else ""
    return (f'<tr><td>{html.escape(str(c["id"]))}</td><td>{html.escape(c["claim"])}</td>'
            f'<td>{html.escape(c["measured_text"])}</td>'
            f'<td>{html.escape(c["paper_text"])}</td><td class="meta">{html.escape(dtxt)}</td>'
            f'<td class="meta">{ctl}</td><td class="{_VERDICT_CLASS.get(v, "na")}">'
            f'{html.escape(v)}{why}</td><td class="meta">{html.escape(c["rule"])}</td>'
            f'<td>{link}</td></tr>')


def _disagreement_html(claims: list[dict], numbers: list[dict]) -> str:
    """The index section "Where this study disagrees with the paper": every claim that fails or
    is not informative, and every paper number outside our interval, with the explanation of
    :data:`intent.claims.EXPLANATIONS` where one is known."""
    from .claims import EXPLANATIONS

    items = []
    for c in claims:
        if c.get("verdict") in ("fails", "not informative"):
            d = c.get("difference")
            dt = "" if d is None else f" (measured - paper = {d:+.3f})"
            items.append(f'<li><b>Claim {html.escape(str(c["id"]))}</b>, '
                         f'{html.escape(c["verdict"])}: {html.escape(c["claim"])}. Measured '
                         f'{html.escape(c["measured_text"])}{html.escape(dt)}; paper: '
                         f'{html.escape(c["paper_text"])}. {html.escape(c.get("why") or "")} '
                         f'<i>{html.escape(EXPLANATIONS.get(str(c["id"]), ""))}</i></li>')
    outside = [n for n in numbers if n.get("inside") is False]
    ntab = "".join(f'<tr><td>{html.escape(n["what"])}</td><td>{n["paper"]:.3f}</td>'
                   f'<td>{n["measured"]:.3f}</td><td>{n["ci"][0]:.3f}-{n["ci"][1]:.3f}</td>'
                   f'<td>{n["difference"]:+.3f}</td></tr>' for n in outside)
    with_ci = sum(n.get("inside") is not None for n in numbers)
    return f"""<h2 id="disagreement">Where this study disagrees with the paper</h2>
<p>{len(items)} claims fail or are not informative; {len(outside)} of the {with_ci} paper numbers
measured with an interval lie outside our 95% CI.</p>
<ul>{''.join(items) or '<li>none</li>'}</ul>
<table id="outside-ci"><tr><th>paper number</th><th>paper</th><th>measured</th><th>our 95% CI</th>
<th>difference</th></tr>{ntab or '<tr><td colspan="5">none</td></tr>'}</table>"""


REAL_NOTEBOOK = "08-real-recordings"


def real_claims(plain: dict) -> tuple[list[dict], dict]:
    """The position-only claims on the real places of :data:`REAL_NOTEBOOK`'s headline beside
    the same claims on the simulated notebooks of this run (:func:`intent.claims.side_by_side`).
    ``plain``: notebook -> headline. Returns ``(rows, real headline)``; no rows without places."""
    from .claims import side_by_side

    real = plain.get(REAL_NOTEBOOK) or {}
    places = {name: v.get("claims_headlines") or {}
              for name, v in (real.get("places") or {}).items()}
    if not places:
        return [], real
    sim = {k: v for k, v in plain.items() if k != REAL_NOTEBOOK}
    return side_by_side(sim, places), real


def _verdict_cell(row: dict) -> str:
    v = row.get("verdict", "not available")
    why = f'<br><span class="meta">{html.escape(row["why"])}</span>' if row.get("why") else ""
    ctl = "<br>".join(
        f"{html.escape(x['name'])}: {html.escape(x.get('text') or _fmt(x.get('measured')))} "
        f"&rarr; rule {'holds' if x['rule_holds'] else 'fails'}"
        for x in row.get("controls", []) if x.get("rule_holds") is not None) or "none computed"
    return (f'<td>{html.escape(row.get("measured_text", ""))}<br><span class="meta">controls: '
            f'{ctl}</span></td><td class="{_VERDICT_CLASS.get(v, "na")}">{html.escape(v)}{why}'
            '</td>')


def _real_claims_html(rows: list[dict], real: dict, heads: dict) -> str:
    """The index section "on real recordings": one row per position-only claim, the simulated
    verdict of this run beside the verdict on each real place, and the left-out places."""
    link = (f'<a href="{REAL_NOTEBOOK}.html">{REAL_NOTEBOOK}</a>' if REAL_NOTEBOOK in heads
            else REAL_NOTEBOOK)
    head = f'<h2 id="real">The paper\'s position-only claims on real recordings ({link})</h2>'
    left = "".join(f"<li>{html.escape(str(x.get('place')))} ({html.escape(str(x.get('recording')))})"
                   f": {x.get('sequences')} sequences, {x.get('positives')} positive &mdash; "
                   f"{html.escape(str(x.get('status')))}</li>" for x in real.get("left_out") or [])
    left = f"<p>Places left out:</p><ul>{left}</ul>" if left else ""
    if not rows:
        why = real.get("skipped") or ("the report on real recordings was not part of this run"
                                      if not real else "no place qualified")
        return f'{head}<p id="real-claims-none">Not computed: {html.escape(str(why))}.</p>{left}'
    places = list(rows[0]["places"])
    counts = "; ".join(
        f"{html.escape(n)}: {(real['places'][n].get('counts') or {}).get('sequences')} sequences, "
        f"{(real['places'][n].get('counts') or {}).get('positives')} positive" for n in places)
    th = "".join(f"<th>{html.escape(n)}: measured, controls</th><th>{html.escape(n)}: verdict</th>"
                 for n in places)
    body = "".join(
        f'<tr><td>{html.escape(str(r["id"]))}</td><td>{html.escape(r["claim"])}</td>'
        f'{_verdict_cell(r["simulated"])}'
        + "".join(_verdict_cell(r["places"][n]) for n in places)
        + f'<td class="meta">{html.escape(r["rule"])}</td></tr>' for r in rows)
    return f"""{head}
<p>The claims that need positions only, computed by the same rules and controls on people
recorded in public places (no orientation: f1 distance and f3 position only; claim 1's positive
control is the static models on f3 instead of f5). Places studied: {counts}. Beside each, the
verdict of the simulated study of this run.</p>
<table id="real-claims"><tr><th>#</th><th>claim of the paper</th><th>simulated: measured,
controls</th><th>simulated: verdict</th>{th}<th>rule</th></tr>
{body}
</table>{left}"""


PAPER_FIG_CAPTION = ("Every number the paper reports (Table 2, the waiter days, the transfer "
                     "to the information robot) against this run's value, with our 95% "
                     "bootstrap intervals; on the dashed identity line the two agree.")


def build_index(out_dir: Path | str, result: RunResult | None = None,
                run: dict | None = None) -> Path:
    """Write ``index.html`` (links, headline numbers, claims table) and ``claims.json``."""
    from .claims import evaluate_claims, paper_numbers, verdict_counts

    out_dir = Path(out_dir)
    heads = read_headlines(out_dir)
    if result is not None:  # only the headlines of this run count
        heads = {k: v for k, v in heads.items() if v.get("run_id") == result.run_id}
    plain = {k: v.get("headline", {}) for k, v in heads.items()}
    claims = evaluate_claims(plain)
    numbers = paper_numbers(plain)
    rclaims, real = real_claims(plain)
    run = run or {"run_id": "?", "version": package_version(), "commit": git_commit(),
                  "date": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")}
    params = result.params if result else next(
        ({k: v for k, v in h.get("params", {}).items() if k in ("DATA", "SEED", "QUICK")}
         for h in heads.values()), {})
    ok = result.ok if result else True
    (out_dir / "claims.json").write_text(json.dumps(_jsonable(
        {"run_id": run["run_id"], "params": params, "complete": ok, "claims": claims,
         "verdicts": verdict_counts(claims), "paper_numbers": numbers,
         "real_claims": rclaims}), indent=1))
    rows = []
    names = [r.name for r in result.results] + result.not_run if result else sorted(heads)
    for name in names:
        r = next((x for x in (result.results if result else []) if x.name == name), None)
        h = heads.get(name, {}).get("headline", {})
        summ = _summary_text(h)
        if r is not None and r.ok or (r is None and name in heads and result is None):
            size = f"{r.html_bytes / 1e6:.2f} MB, {r.seconds:.0f} s" if r else ""
            head = heads.get(name, {})
            cache = _cache_text(head, None).lstrip("; ")
            csvs = [t for t in head.get("tables") or [] if t.get("file")]
            files = [f'<a href="{name}.json">headline JSON</a>']
            if csvs:
                files.append(f'{len(csvs)} tables as CSV: ' + ", ".join(
                    f'<a href="{html.escape(t["file"])}">{t["number"]}</a>' for t in csvs))
            rows.append(f'<tr><td><a href="{name}.html">{name}</a></td><td>{summ}</td>'
                        f'<td class="meta">{"; ".join(files)}</td>'
                        f'<td class="meta">{size}{"; " + cache if cache else ""}</td></tr>')
        elif r is not None:
            rows.append(f'<tr class="fail"><td>{name} (<a href="{name}.FAILED.html">failed run'
                        f'</a>)</td><td>FAILED: {html.escape(r.error)}</td><td></td><td></td>'
                        f'</tr>')
        else:
            rows.append(f'<tr class="fail"><td>{name}</td><td>not run (an earlier notebook '
                        f'failed)</td><td></td><td></td></tr>')
    for name in INTERACTIVE_NOTEBOOKS:
        rows.append(f'<tr id="explorer"><td>{name} (interactive)</td><td>Not exported: sliders '
                    f'for the decision threshold and the distance bins redraw precision, recall, '
                    f'advance time and the per-bin AUROC grid from the cached predictions. Open '
                    f'it with <code>make lab</code>, then <code>{name}.py</code>, and run all '
                    f'cells.</td><td></td><td></td></tr>')
    crow = [_claim_row(c, heads) for c in claims]
    from . import plots  # the paper beside us: every number it reports against this run's
    pfig = plots.paper_vs_ours_figure(plain)
    paper_fig = "" if pfig is None else ('<h2 id="paper-vs-ours">The paper beside this run</h2>'
                                         + plots.figure_html(pfig, PAPER_FIG_CAPTION, 1))
    counts = verdict_counts(claims)
    disagree = _disagreement_html(claims, numbers)
    simulated = is_scenario(params.get("DATA", "coffee")) if params else True
    banner = ("All results are computed on SIMULATED data (intent.simulate): the paper's "
              "recordings were never published." if simulated else
              f"Results computed on the recording {html.escape(str(params.get('DATA')))}.")
    status = ("" if ok else '<p class="failbanner">THIS RUN FAILED: the reports below are '
              'incomplete; see the failed notebook.</p>')
    if params.get("QUICK"):
        status += ('<p class="failbanner" style="border-color:#d08a00;background:#fff4e5">QUICK '
                   'MODE: small data, few folds and runs (a smoke test of the whole study); '
                   'the claims below are indicative only. The full run: make reproduce.</p>')
    timing = f"{result.seconds:.0f} s" if result else "?"
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>intent: study reports</title>
<meta name="intent-commit" content="{html.escape(run['commit'])}">
<style>
body {{ font-family: sans-serif; max-width: 80em; margin: 1em auto; padding: 0 1em; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em 0; }}
td, th {{ border: 1px solid #bbb; padding: 0.3em 0.6em; vertical-align: top; text-align: left; }}
th {{ background: #eee; }}
td.yes {{ background: #d8f5d0; font-weight: bold; }} td.no {{ background: #f9d0d0; font-weight: bold; }}
td.ni {{ background: #fbeec2; font-weight: bold; }}
td.na {{ background: #eee; }} td.meta {{ color: #555; font-size: 0.85em; }}
tr.fail td {{ background: #fde; }}
.banner {{ border: 2px solid #d08a00; background: #fff4e5; padding: 0.6em 1em; }}
.failbanner {{ border: 3px solid red; background: #fdd; padding: 0.6em 1em; font-weight: bold; }}
</style></head><body>
<h1>Self-supervised prediction of the intention to interact: reproduction reports</h1>
<p>Abbate, Giusti, Schmuck, Celiktutan, Paolillo (2023), re-run by the <code>intent</code> package.</p>
<div class="banner"><b>{banner}</b><br>
Parameters: {', '.join(f'<code>{k}={html.escape(repr(v))}</code>' for k, v in params.items())};
package intent {html.escape(run['version'])}, git commit <code>{html.escape(run['commit'])}</code>;
run {html.escape(run['date'])} (id <code>{html.escape(run['run_id'])}</code>), {timing} in total.
{_models_html(run.get('models')).replace('<li>', '<br>').replace('</li>', '')}</div>
<p class="failbanner" id="commit-warning" style="border-color:#d08a00;background:#fff4e5">
Rendered from git commit <code>{html.escape(run['commit'])}</code>. This page is static: if the
code has changed since (<code>python -m intent.report --check</code> compares this commit with
your checkout and lists the changed files; <code>git rev-parse --short HEAD</code> shows yours),
these reports are older than the code: run <code>make reproduce</code>.</p>
{status}
<h2>Claims of the paper, checked on this run</h2>
<p id="verdict-counts">{len(claims)} claims: {', '.join(f'<b>{n}</b> {html.escape(v)}'
                                                     for v, n in counts.items())}.
A claim <b>holds</b> only if its rule holds on this study's numbers <i>and fails on every
control</i> (random scores, time since the sequence began, distance alone: numbers that could
have produced the result by accident, computed from the same samples and folds); when a
control passes too, the claim is <b>not informative</b>. "About X" is two-sided. Every value
is read from the headline JSON that the notebooks write in their last cell
(<a href="claims.json">claims.json</a> holds this table); the paper's values come from
<code>intent.paper</code>, the rules and tolerances from <code>intent.claims</code>.</p>
<table id="claims"><tr><th>#</th><th>claim of the paper</th><th>measured in this run</th>
<th>paper</th><th>difference; paper in our 95% CI</th><th>controls (rule on each)</th>
<th>verdict</th><th>rule</th><th>report</th></tr>
{''.join(crow)}
</table>
{paper_fig}
{_real_claims_html(rclaims, real, heads)}
{disagree}
<h2>Reports</h2>
<table id="reports"><tr><th>report</th><th>headline numbers</th><th>data files</th>
<th>size, runtime, cache</th></tr>
{''.join(rows)}
</table>
</body></html>
"""
    tmp = out_dir / "index.html.tmp"
    tmp.write_text(page)
    os.replace(tmp, out_dir / "index.html")
    return out_dir / "index.html"


# --------------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m intent.report", description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default="coffee",
                    help="simulator scenario (coffee, waiter, info) or a recording "
                         "(.parquet / .csv track table, Kinect .json)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="small data and few runs (<= 2 min)")
    ap.add_argument("--out", default=None,
                    help="output directory (default reports/; quick runs: reports/quick/, so a "
                         "quick run never overwrites the committed reports of the full run)")
    ap.add_argument("--only", nargs="*", help="run only these notebooks (name or NN prefix)")
    ap.add_argument("--notebooks", default=str(NOTEBOOKS_DIR), help=argparse.SUPPRESS)
    ap.add_argument("--keep-going", action="store_true",
                    help="run the remaining notebooks after a failure (the run still fails)")
    ap.add_argument("--check", action="store_true",
                    help="run nothing: compare the commit the reports were rendered from with "
                         "the code; exit status 1 when the reports are older than the code")
    a = ap.parse_args(argv)
    if a.check:
        st = staleness(a.out or REPORTS_DIR)
        print(("WARNING: " if st["stale"] else "ok: ") + st["message"])
        for f in st["changed"][:20]:
            print("    changed: " + f)
        if len(st["changed"]) > 20:
            print(f"    ... and {len(st['changed']) - 20} more")
        return 1 if st["stale"] else 0
    if a.out is None:
        a.out = str(QUICK_REPORTS_DIR if a.quick else REPORTS_DIR)
    committed = staleness(REPORTS_DIR)
    if committed["stale"]:
        print("WARNING: " + committed["message"], file=sys.stderr)
    logging.basicConfig(level=logging.WARNING)
    logging.getLogger("traitlets").setLevel(logging.ERROR)  # nbconvert's alt-text nagging
    print(f"intent.report: DATA={a.data} SEED={a.seed} QUICK={a.quick} -> {a.out}")
    res = run_all(a.data, a.seed, a.quick, out_dir=a.out, only=a.only, keep_going=a.keep_going,
                  nb_dir=a.notebooks)
    total = sum(r.html_bytes for r in res.results)
    print(f"{'done' if res.ok else 'FAILED'} in {res.seconds:.1f} s; "
          f"{sum(r.ok for r in res.results)} reports, {total / 1e6:.2f} MB; "
          f"index: {Path(a.out) / 'index.html'}")
    if not res.ok:
        for r in res.results:
            if not r.ok:
                print("error: " + r.error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
