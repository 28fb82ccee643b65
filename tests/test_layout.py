"""The package's layout: which module may import which, and no history in its text.

The data source (``intent.simulate``) and the two base modules (``config``, ``schema``) must not
reach into the pipeline's stages; a violation names the file and the import. The comments and
docstrings of the package, the tests and the notebooks say what the code does now: no issue
numbers, commit hashes or dates (history is git's and ``CHANGELOG.md``'s)."""
import ast
import io
import os
import re
import subprocess
import sys
import tokenize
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
#: the pipeline's stages in order (no module reaches back upstream): a module may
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
    """The report package's modules import one way: no two of them import each other (as
    intent.report.index and intent.report.runner would if the index took RunResult and the
    runner build_index)."""
    assert _mutual_imports(sorted((PKG / "report").glob("*.py"))) == []


def test_the_mutual_import_rule_can_fail(tmp_path, monkeypatch):
    pkg = tmp_path / "intent" / "report"
    pkg.mkdir(parents=True)
    (pkg / "a.py").write_text("from .b import x\n")
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import y\n")
    monkeypatch.setattr(sys.modules[__name__], "PKG", tmp_path / "intent")
    assert _mutual_imports(sorted(pkg.glob("*.py"))) == ["intent.report.a <-> intent.report.b"]


# ----------------------------------------------------------------------------- no history
ROOT = Path(__file__).resolve().parent.parent
#: the trees whose text says what the code does now (their *.py files)
HISTORY_FREE = ("intent", "tests", "notebooks")
#: an issue number anywhere in a file: the word issue(s), then a number, "#N" or "-N"
ISSUE_RE = re.compile(r"\bissues?[\s#-]*\d+", re.IGNORECASE)
#: a commit-like token in a comment or docstring: 7-40 lowercase hex digits, at least one a
#: digit and one a letter (so neither a plain number nor a word like "defaced")
HASH_RE = re.compile(r"\b(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")
#: an ISO date in a comment or docstring
DATE_RE = re.compile(r"\b(?:19|20)\d{2}-(?:0[1-9]|1[0-2])-(?:0[1-9]|[12]\d|3[01])\b")
#: mentions tolerated, as (file, the line's stripped text), in files whose text is another
#: change's to rewrite: any other mention is reported, and an entry whose line is gone fails
HISTORY_EXEMPT: set[tuple[str, str]] = set()


def _prose(text: str) -> dict[int, list[str]]:
    """Line number -> the comment and docstring text on that line of a Python source: every
    comment token, and each line of a string that stands as a statement of its own (module,
    class, function and attribute docstrings)."""
    lines = text.splitlines()
    out: dict[int, list[str]] = {}
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.COMMENT:
            out.setdefault(tok.start[0], []).append(tok.string)
    for node in ast.walk(ast.parse(text)):
        if (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
                and isinstance(node.value.value, str)):
            for n in range(node.lineno, node.end_lineno + 1):
                out.setdefault(n, []).append(lines[n - 1])
    return out


def _history_mentions(path: Path, root: Path = ROOT) -> list[str]:
    """``file:line: what: text`` for each line of ``path`` naming an issue (anywhere), or with
    a commit-like hash or an ISO date in a comment or docstring."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    rel = path.relative_to(root).as_posix()
    prose = _prose(text)
    found = []
    for n, line in enumerate(lines, 1):
        what = ["issue number"] if ISSUE_RE.search(line) else []
        for seg in prose.get(n, ()):
            if HASH_RE.search(seg) and "commit hash" not in what:
                what.append("commit hash")
            if DATE_RE.search(seg) and "date" not in what:
                what.append("date")
        if what and (rel, line.strip()) not in HISTORY_EXEMPT:
            found.append(f"{rel}:{n}: {', '.join(what)}: {line.strip()}")
    return found


def _history_files(root: Path = ROOT) -> list[Path]:
    return sorted(p for d in HISTORY_FREE for p in (root / d).rglob("*.py")
                  if not any(part.startswith(".") for part in p.relative_to(root).parts))


def test_code_and_tests_carry_no_history():
    """No issue number anywhere, no commit hash or date in a comment or docstring of the
    package, the tests or the notebooks: each one found is listed as file:line."""
    files = _history_files()
    assert len(files) > 50 and any(f.parent.name == "notebooks" for f in files)
    found = [m for f in files for m in _history_mentions(f)]
    assert found == [], "history in the text (say what the code does now):\n" + "\n".join(found)
    lines = {(rel, line.strip()) for f in files
             for rel in [f.relative_to(ROOT).as_posix()] for line in f.read_text().splitlines()}
    assert sorted(HISTORY_EXEMPT - lines) == [], "exempt lines that are gone: drop them"


def test_the_history_rule_can_fail(tmp_path):
    """A planted issue number, a hash in a comment and a date in a docstring are each reported
    with their line; the same hash and date in code, and a plain long number, are not."""
    issue, sha, day = "issue", "f0e1d2c", "-".join(("2031", "04", "09"))
    src = (f'"""A module, changed on {day}."""\n'
           f"x = 1  # fixes {issue} 12\n"
           f"y = 2  # as in {sha}\n"
           f"z = ({sha!r}, {day!r}, 1234567)  # a fixture, not history\n"
           f"def f():\n    \"\"\"{issue.title()} 7: read.\"\"\"\n")
    bad = tmp_path / "tests" / "test_planted.py"
    bad.parent.mkdir()
    bad.write_text(src)
    assert _history_files(tmp_path) == [bad]
    assert _history_mentions(bad, tmp_path) == [
        f'tests/test_planted.py:1: date: """A module, changed on {day}."""',
        f"tests/test_planted.py:2: issue number: x = 1  # fixes {issue} 12",
        f"tests/test_planted.py:3: commit hash: y = 2  # as in {sha}",
        f'tests/test_planted.py:6: issue number: """{issue.title()} 7: read."""']
