import pytest
"""The package's layout: which module may import which, and no history in its text.

The architecture contract (import-linter, configured in ``pyproject.toml``) holds the stages in
order; beside it, the data source (``intent.simulate``) and the two base modules (``config``,
``schema``) must not reach into the pipeline's stages, no package's modules import its face
back, the online runtime loads no plotting; a violation names the file and the import. The comments and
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


# ------------------------------------------------------------------ the architecture contract
#: the import-linter contracts live in pyproject.toml ([tool.importlinter]): the stages in
#: layers (nothing reaches back upstream, even indirectly; every stage named) and no import
#: circle among the modules of a subpackage
ROOT = PKG.parent


def _lint_imports(root: Path) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("lint-imports")
    return subprocess.run([str(exe), "--config", str(root / "pyproject.toml"), "--no-cache"],
                          capture_output=True, text=True, cwd=root,
                          env=dict(os.environ, PYTHONPATH=str(root)))


def test_the_architecture_contract_holds():
    out = _lint_imports(ROOT)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "2 kept, 0 broken" in out.stdout


def test_the_architecture_contract_can_fail(tmp_path):
    """A copy of the package where segmentation reaches into the study, and one where two
    evaluation modules import each other: both contracts say so."""
    import shutil

    for planted, contract in (("segment.py", "the stages"),
                              ("evaluate/bootstrap.py", "no import circle")):
        root = tmp_path / planted.replace("/", "_")
        shutil.copytree(PKG, root / "intent", ignore=shutil.ignore_patterns("__pycache__"))
        shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
        f = root / "intent" / planted
        extra = ("from .study import claims  # noqa\n" if planted == "segment.py"
                 else "from .amoc import People  # noqa\n")
        f.write_text(f.read_text() + "\n" + extra)
        out = _lint_imports(root)
        assert out.returncode != 0 and "BROKEN" in out.stdout, out.stdout[-2000:]
        broken = out.stdout[out.stdout.index("Broken contracts"):]
        assert contract in broken, broken[:1500]


def _faces_imported_back(packages) -> list[str]:
    """A package whose ``__init__`` imports a child module that imports the package's face
    back (``from . import name`` of a name that is not a module, or ``from intent.pkg import
    name``): an import circle through the package itself."""
    bad = []
    for pkg in packages:
        name = ".".join(pkg.relative_to(PKG.parent).parts)
        face = {m for m, _ in _imports_with_names(pkg / "__init__.py")}
        for f in sorted(pkg.glob("*.py")):
            if f.name == "__init__.py":
                continue
            me = f"{name}.{f.stem}"
            if me not in face and not any(m.startswith(me + ".") for m in face):
                continue
            for mod, names in _imports_with_names(f):
                via = mod.rsplit(".", 1)
                back = (mod == name and names) or (
                    len(via) == 2 and via[0] == name and names is None
                    and not (pkg / f"{via[1]}.py").exists() and not (pkg / via[1]).is_dir())
                if back:
                    bad.append(f"{f.relative_to(PKG.parent)} imports {name} back")
                    break
    return bad


def test_no_child_imports_its_package_face_back():
    packages = sorted(p.parent for p in PKG.rglob("__init__.py"))
    assert _faces_imported_back(packages) == []


def test_the_face_rule_can_fail(tmp_path, monkeypatch):
    pkg = tmp_path / "intent" / "places"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .image import size\nROOT = 1\n")
    (pkg / "image.py").write_text("from . import ROOT\nsize = ROOT\n")
    monkeypatch.setattr(sys.modules[__name__], "PKG", tmp_path / "intent")
    assert _faces_imported_back([pkg]) == ["intent/places/image.py imports intent.places back"]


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


@pytest.mark.slow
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
    intent.report.index and intent.report.execute would if the index took RunResult and the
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


@pytest.mark.slow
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
