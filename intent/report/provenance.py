"""Where a report comes from: the commit it was rendered from and whether the code changed
since (:func:`staleness`), the models it used (:func:`model_provenance`), and the header lines
that say so."""
from __future__ import annotations

import html
import re
import subprocess
from pathlib import Path

import numpy as np

from ..config import QUICK_MODEL_PARAMS, REPORTS_DIR, ROOT, git_head


#: the code a report depends on: a change here since the render commit makes reports stale
REPORT_CODE_PATHS = ("intent", "notebooks", "environment/requirements.txt")


def rendered_commit(out_dir: Path | str = REPORTS_DIR) -> str | None:
    """The commit the reports in ``out_dir`` were rendered from, as recorded in their
    ``index.html`` (``<meta name="intent-commit">``; ``+dirty`` kept), None without one."""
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
    tree: ``git diff --name-only``), ``untracked`` (files there git does not track:
    :func:`untracked_code`), ``stale`` (True when anything changed, a file is untracked, the
    render was dirty or the commit is unknown) and ``message`` (what to do)."""
    rendered = rendered_commit(out_dir)
    head = git_head()
    out = {"rendered": rendered, "head": head, "dirty_render": False, "changed": [],
           "untracked": [], "stale": True}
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
        out["untracked"] = untracked_code()
    except Exception as e:
        out["message"] = f"cannot compare render commit {commit} with the code: {e}"
        return out
    out["stale"] = bool(out["changed"] or out["untracked"]) or out["dirty_render"]
    if out["stale"]:
        what = (f"{len(out['changed'])} code file(s) changed since" if out["changed"]
                else f"{len(out['untracked'])} untracked code file(s) beside"
                if out["untracked"] else "rendered from a modified working tree at")
        out["message"] = (f"the reports in {out_dir} are older than the code: {what} their "
                          f"render commit {rendered} (HEAD {head}): run make reproduce")
    else:
        out["message"] = (f"the reports in {out_dir} were rendered from {rendered}; the code "
                          f"(intent/, notebooks/, requirements) is unchanged since (HEAD {head})")
    return out


def untracked_code() -> list[str]:
    """Files under :data:`REPORT_CODE_PATHS` that git does not track (and does not ignore): code
    a render commit cannot name."""
    return subprocess.run(["git", "ls-files", "--others", "--exclude-standard", "--",
                           *REPORT_CODE_PATHS], cwd=ROOT, text=True, capture_output=True,
                          timeout=30, check=True).stdout.split()


def newest_outside_input() -> float:
    """The latest modification time (s since the epoch) of what a run reads from outside git:
    the shared real recordings (:data:`intent.config.SHARED_DATA_DIR`) and the installed
    packages (the interpreter's site-packages and each entry in it, which an install or
    upgrade touches)."""
    import sysconfig

    from ..config import SHARED_DATA_DIR

    times = [0.0]
    shared = Path(SHARED_DATA_DIR)
    if shared.is_dir():
        times += [f.stat().st_mtime for f in shared.rglob("*")]
    site = Path(sysconfig.get_paths()["purelib"])
    if site.is_dir():
        times += [site.stat().st_mtime] + [e.stat().st_mtime for e in site.iterdir()]
    return max(times)


def current_run(out_dir: Path | str, data: str, seed: int, quick: bool,
                notebooks: list[str]) -> str | None:
    """Why the reports in ``out_dir`` are already what a run would make, or None when they are
    not: a complete run (every one of ``notebooks`` ran and passed, none kept from an older
    run) of a simulated scenario ``data`` with these ``seed`` and ``quick``, under this
    machine's arithmetic (:func:`intent.arithmetic.fingerprint`), rendered from a clean tree
    whose code (:data:`REPORT_CODE_PATHS`) equals the working tree's, with no untracked file
    there, and newer than the shared recordings and the installed packages
    (:func:`newest_outside_input`). A recording's ``data`` is never current (its file is not
    tracked).
    ``make reproduce QUICK=1`` skips such a run (``FORCE=1`` runs it again)."""
    import json

    from .. import arithmetic
    from ..config import is_scenario

    out_dir = Path(out_dir)
    if not is_scenario(data):
        return None
    st = staleness(out_dir)
    if st["stale"]:
        return None
    try:
        run = json.loads((out_dir / "run.json").read_text())
        heads = {n: json.loads((out_dir / f"{n}.json").read_text()) for n in notebooks}
        oldest_output = min((out_dir / f"{n}.json").stat().st_mtime for n in notebooks)
    except (OSError, ValueError, subprocess.SubprocessError):
        return None
    if not notebooks or newest_outside_input() >= oldest_output:
        return None
    ran = {r.get("notebook"): r.get("ok") for r in run.get("notebooks") or []}
    want = {"DATA": data, "SEED": int(seed), "QUICK": bool(quick)}
    fingerprint = arithmetic.fingerprint()
    if (run.get("not_run") or run.get("kept")
            or any(ran.get(n) is not True or not (out_dir / f"{n}.html").is_file()
                   for n in notebooks)
            or any({k: h.get("params", {}).get(k) for k in want} != want
                   or (h.get("arithmetic") or {}).get("fingerprint") != fingerprint
                   for h in heads.values())):
        return None
    return (f"the reports in {out_dir} are a complete run of this tree (render commit "
            f"{st['rendered']}, run {run.get('run_id')}) with DATA={data} SEED={seed} "
            f"QUICK={bool(quick)} under this machine's arithmetic")


def model_provenance(quick: bool = False, seed: int = 0,
                     feature_sets: tuple = ("f1", "f5", "f6")) -> dict:
    """The MLP and LSTM this run uses beside the paper's (sec. 3.3): the hyperparameters read
    off the estimators of :func:`intent.models.make_model` (with :data:`QUICK_MODEL_PARAMS` in
    quick mode) and their trainable parameters counted on built models, per feature set:
    the MLP fitted briefly on random rows of that width (``coefs_`` + ``intercepts_``), the
    LSTM's torch module (:func:`intent.models.n_parameters`). The models (torch) are imported
    here, not with the module: the runner starts its servers first."""
    from ..features import FEATURE_SETS
    from ..models import make_model, n_parameters
    from ..models.lstm import make_net
    from ..study import paper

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
        counts["lstm"][fs] = n_parameters(make_net(k, lp["hidden_size"], lp["num_layers"]))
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
                         f"{lp['max_epochs']}); "
                         + (f"schedule stretched on sets of fewer than {lp['min_updates']} "
                            "batches an epoch" if lp.get("min_updates") else
                            "schedule not stretched on small sets (quick mode)"),
                 "paper": "2 LSTM cells x 10-d hidden state",
                 "parameters": counts["lstm"]},
        "paper_parameters": paper.MODEL_PARAMETERS_APPROX,
    }


def models_html(models: dict | None) -> str:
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


def cache_text(headline: dict | None, seconds: float | None) -> str:
    c = (headline or {}).get("cache") or {}
    run_s = f"rendered in {seconds:.0f} s" if seconds is not None else ""
    if not c:
        return run_s
    fits = c.get("fits_cached", 0) + c.get("fits_run", 0)
    # the cross-validation fits of intent.evaluate; the other fits (intent.models.fit_cache:
    # deployment models, the online retraining) are counted apart below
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
    other = c.get("model_fits_cached", 0) + c.get("model_fits_run", 0)
    otxt = (f"; other fits (deployment models, online retraining): {c.get('model_fits_cached', 0)}"
            f" of {other} from the cache" if other else "")
    cpu = (headline or {}).get("cpu_seconds") or {}
    ctxt = (f"; CPU {cpu['total']:.0f} s (kernel {cpu.get('kernel', 0):.0f}, workers "
            f"{cpu.get('workers', 0):.0f})" if cpu.get("total") is not None else "")
    return f"{run_s}; {how}{dtxt}{otxt}{ctxt}"

