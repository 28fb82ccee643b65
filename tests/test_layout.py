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


def _package_imports(path: Path) -> set[str]:
    """Modules of the package that ``path`` imports (absolute names, e.g. ``intent.segment``)."""
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = parts[: len(parts) - node.level + (1 if path.name == "__init__.py" else 0)]
            out.add(".".join(base + ([node.module] if node.module else [])))
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("intent"):
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("intent"))
    return out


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


#: what the online runtime (intent/online/) may not import: plotting, the study's protocols,
#: report and figures; of intent.evaluate only its metric functions
RUNTIME_FORBIDDEN = ("matplotlib", "intent.evaluate", "intent.report", "intent.plots",
                     "intent.study", "intent.deploy", "intent.deploy_plots")
METRIC_NAMES = {"auroc", "pooled_auroc", "average_precision", "per_bin_auroc", "mean_bin_auroc",
                "predictions_frame", "PAPER_BINS"}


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
    assert _runtime_violations([PKG / "deploy_plots.py"]) == [
        "intent/deploy_plots.py imports matplotlib.pyplot",
        "intent/deploy_plots.py imports intent.plots (OKABE_ITO)"]
    found = _runtime_violations([PKG / "deploy.py"])
    assert "intent/deploy.py imports intent.evaluate (default_n_jobs)" in found
    assert "intent/deploy.py imports intent.plots (OKABE_ITO)" in found


def test_importing_the_online_runtime_loads_no_plotting():
    code = ("import sys, intent.online; "
            "bad = [m for m in sys.modules if m.split('.')[0] == 'matplotlib' or m in "
            "('intent.report', 'intent.plots', 'intent.deploy', 'intent.study')]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(PKG.parent)), check=True)
    assert out.stdout.strip() == "[]"
