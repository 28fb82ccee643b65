"""The package's layout (issue 12): which module may import which.

The data source (``intent.simulate``) and the two base modules (``config``, ``schema``) must not
reach into the pipeline's stages; a violation names the file and the import."""
import ast
import os
import subprocess
import sys
from pathlib import Path

import intent

PKG = Path(intent.__file__).resolve().parent


def _imports_with_names(path: Path):
    """``(module, imported names or None)`` of every import statement of ``path`` (relative
    imports resolved to absolute names)."""
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            names = [a.name for a in node.names]
            if node.level:
                base = parts[: len(parts) - node.level + (1 if path.name == "__init__.py" else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
                if not node.module:                      # from . import x: modules x
                    for n in names:
                        yield f"{mod}.{n}", None
                    continue
            else:
                mod = node.module or ""
            yield mod, names
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, None


def _package_imports(path: Path) -> set[str]:
    """Modules of the package that ``path`` imports (absolute names, e.g. ``intent.segment``)."""
    return {mod for mod, _ in _imports_with_names(path)
            if mod == "intent" or mod.startswith("intent.")}


def _violations(files, allowed_prefixes):
    bad = []
    for f in files:
        for mod in sorted(_package_imports(f)):
            if not any(mod == a or mod.startswith(a + ".") for a in allowed_prefixes):
                bad.append(f"{f.relative_to(PKG.parent)} imports {mod}")
    return bad


def test_simulator_imports_only_config_and_schema():
    files = sorted((PKG / "simulate").glob("*.py"))
    assert files
    assert _violations(files, ("intent.simulate", "intent.config", "intent.schema")) == []


def test_base_modules_import_nothing_of_the_package():
    assert _violations([PKG / "config.py", PKG / "schema.py"], ()) == []


def test_the_rule_catches_an_upstream_import(tmp_path):
    # the check itself must be able to fail: segment importing the simulator is reported
    fake = PKG / "segment.py"
    found = _package_imports(fake)
    assert "intent.config" in found and "intent.schema" in found
    assert _violations([fake], ("intent.schema",)) == [
        "intent/segment.py imports intent.config"]


# ----------------------------------------------------------------------------- stage order
#: the pipeline's stages in order (issue 12: "no module reaches back upstream"): a module may
#: import only modules of a lower rank (or of its own sub-package)
STAGE_RANK = {
    "config": 0, "schema": 0, "progress": 0, "arithmetic": 0, "cores": 0, "_lazy": 0,
    "sources": 0,
    "tf_tree": 1, "simulate": 1, "rosbag": 2, "load": 3, "formats": 4, "pedestrians": 4,
    "segment": 4,
    "label": 5, "places": 6, "dataset": 6, "features": 6,
    "models": 7, "evaluate": 8, "online": 9, "study": 10,
    "report": 12, "cli": 12, "__main__": 13, "": 14,          # "": intent/__init__.py
}


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _upstream_imports(files) -> list[str]:
    bad = []
    for f in files:
        rel = f.relative_to(PKG.parent).with_suffix("")
        me = ".".join(rel.parts[:-1] if rel.parts[-1] == "__init__" else rel.parts)
        for mod in sorted(_package_imports(f)):
            a, b = _stage(me), _stage(mod)
            if a != b and STAGE_RANK[b] >= STAGE_RANK[a]:
                bad.append(f"{f.relative_to(PKG.parent)} ({a}) imports {mod} ({b})")
    return bad


def test_every_stage_imports_only_earlier_stages():
    files = sorted(PKG.rglob("*.py"))
    stages = {_stage(".".join(f.relative_to(PKG.parent).with_suffix("").parts)) for f in files}
    stages = {s if s != "__init__" else "" for s in stages}
    assert stages <= set(STAGE_RANK), f"new stage(s) without a rank: {stages - set(STAGE_RANK)}"
    assert _upstream_imports(files) == []


def test_the_stage_rule_catches_a_reach_back(tmp_path, monkeypatch):
    # models importing the evaluation protocol is reported (must be able to fail)
    monkeypatch.setitem(STAGE_RANK, "evaluate", 6)
    bad = _upstream_imports(sorted((PKG / "evaluate").glob("*.py")))
    assert any("imports intent.models" in b for b in bad)


# ----------------------------------------------------------------------------- budgets
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80


def _over_budget(files) -> list[str]:
    out = []
    for f in files:
        src = f.read_text()
        if src.count("\n") > MAX_MODULE_LINES:
            out.append(f"{f.relative_to(PKG.parent)}: {src.count(chr(10))} lines")
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    out.append(f"{f.relative_to(PKG.parent)}:{node.lineno} {node.name}: {n} lines")
    return out


def test_modules_and_functions_within_budget():
    assert _over_budget(sorted(PKG.rglob("*.py"))) == []


def test_the_budget_rule_can_fail(tmp_path):
    long = tmp_path / "intent" / "long.py"
    long.parent.mkdir()
    long.write_text("def f():\n" + "    x = 1\n" * 90 + "\n" * 420)
    global PKG
    old, PKG = PKG, tmp_path / "intent"
    try:
        found = _over_budget([long])
    finally:
        PKG = old
    assert found == ["intent/long.py: 511 lines", "intent/long.py:1 f: 91 lines"]


#: what the online runtime (intent/online/) may not import: plotting, the study's protocols,
#: report and figures; of intent.evaluate only its metric functions
RUNTIME_FORBIDDEN = ("matplotlib", "intent.evaluate", "intent.report", "intent.plots",
                     "intent.study")
METRIC_NAMES = {"auroc", "pooled_auroc", "average_precision", "per_bin_auroc", "mean_bin_auroc",
                "predictions_frame", "PAPER_BINS"}


def _runtime_violations(files):
    bad = []
    for f in files:
        for mod, names in _imports_with_names(f):
            if not any(mod == p or mod.startswith(p + ".") for p in RUNTIME_FORBIDDEN):
                continue
            if mod in ("intent.evaluate", "intent.evaluate.metrics") and names \
                    and set(names) <= METRIC_NAMES:
                continue                                  # metrics excepted
            bad.append(f"{f.relative_to(PKG.parent)} imports {mod}"
                       + (f" ({', '.join(names)})" if names else ""))
    return bad


def test_online_runtime_imports_no_plotting_nor_protocols():
    files = sorted((PKG / "online").glob("*.py"))
    assert len(files) >= 6
    assert _runtime_violations(files) == []


def test_the_runtime_rule_catches_plotting_and_protocol_imports():
    # the check must be able to fail: report 07's helpers import the plots and a protocol helper
    assert _runtime_violations([PKG / "study" / "plots" / "scenes.py"]) == [
        "intent/study/plots/scenes.py imports matplotlib.pyplot",
        "intent/study/plots/scenes.py imports intent.study.plots.figures (OKABE_ITO)"]
    found = _runtime_violations([PKG / "study" / "deployment.py"])
    assert "intent/study/deployment.py imports intent.evaluate (default_n_jobs)" in found
    assert "intent/study/deployment.py imports intent.study.plots (OKABE_ITO)" in found


def test_importing_the_online_runtime_loads_no_plotting():
    code = ("import sys, intent.online; "
            "bad = [m for m in sys.modules if m.split('.')[0] == 'matplotlib' or m in "
            "('intent.report', 'intent.study')]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(PKG.parent)), check=True)
    assert out.stdout.strip() == "[]"


def _mutual_imports(files) -> list[str]:
    """Pairs of modules of the package that import each other (anywhere in the file,
    annotations-only imports included)."""
    mods = {}
    for f in files:
        rel = f.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = {m for m, _ in _imports_with_names(f) if m.startswith("intent.")}
    pairs = set()
    for a, deps in mods.items():
        for b in deps:
            if b != a and a in mods.get(b, ()) and not (a.startswith(b + ".") or b.startswith(a + ".")):
                pairs.add(" <-> ".join(sorted((a, b))))
    return sorted(pairs)


def test_report_modules_import_in_one_direction():
    """Issue 24: intent.report.index and intent.report.runner imported each other (the index
    took RunResult, the runner build_index); the report package's modules import one way."""
    assert _mutual_imports(sorted((PKG / "report").glob("*.py"))) == []


def test_the_mutual_import_rule_can_fail(tmp_path, monkeypatch):
    pkg = tmp_path / "intent" / "report"
    pkg.mkdir(parents=True)
    (pkg / "a.py").write_text("from .b import x\n")
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import y\n")
    monkeypatch.setattr(sys.modules[__name__], "PKG", tmp_path / "intent")
    assert _mutual_imports(sorted(pkg.glob("*.py"))) == ["intent.report.a <-> intent.report.b"]
