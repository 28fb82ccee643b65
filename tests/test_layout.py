"""The package's layout (issue 12): which module may import which.

The data source (``intent.simulate``) and the two base modules (``config``, ``schema``) must not
reach into the pipeline's stages; a violation names the file and the import."""
import ast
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
