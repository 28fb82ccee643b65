"""The package's front door: every ``intent.<name>`` that an error message or the README tells a
user to call exists, and the model file and online predictor are at the package top."""
from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

import intent

PKG = Path(intent.__file__).resolve().parent
README = PKG.parent / "README.md"
#: a dotted name under the package, e.g. intent.save_model or intent.evaluate.amoc
_NAME = re.compile(r"(?<![\w/.])intent(?:\.[A-Za-z_]\w*)+")


def resolves(dotted: str) -> bool:
    """Whether ``intent.a.b...`` names a module or an attribute reachable from the package (as
    an attribute, or by importing the prefix: ``intent.simulate`` is a function and a
    package)."""
    parts = dotted.split(".")
    obj = intent
    for i in range(1, len(parts)):
        part = parts[i]
        if hasattr(obj, part):
            obj = getattr(obj, part)
            continue
        try:
            prefix = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            prefix = None
        if prefix is not None and hasattr(prefix, part):
            obj = getattr(prefix, part)
            continue
        try:
            obj = importlib.import_module(".".join(parts[:i + 1]))
        except ImportError:
            return False
    return True


def _message_strings(path: Path):
    """The string literals of ``path`` that are not docstrings (error messages, help texts)."""
    tree = ast.parse(path.read_text())
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docs.add(id(body[0].value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            yield node.lineno, node.value


def _mentions():
    for path in sorted(PKG.rglob("*.py")):
        for line, text in _message_strings(path):
            for name in _NAME.findall(text):
                yield f"{path.relative_to(PKG.parent)}:{line}", name.rstrip(".")
    for line, text in enumerate(README.read_text().splitlines(), start=1):
        for name in _NAME.findall(text):
            yield f"README.md:{line}", name.rstrip(".")


@pytest.mark.slow
def test_every_name_a_message_or_the_readme_mentions_exists():
    missing = sorted({f"{where}: {name}" for where, name in _mentions() if not resolves(name)})
    assert missing == []


def test_the_check_finds_a_name_that_does_not_exist():
    assert resolves("intent.evaluate.amoc.matched_windows")
    assert resolves("intent.simulate.TrackerNoise")
    assert not resolves("intent.no_such_thing") and not resolves("intent.evaluate.nothing_here")


@pytest.mark.parametrize("name", ["save_model", "load_model", "ModelBundle",
                                  "IntentionPredictor", "ReactionPolicy", "replay", "make_model",
                                  "read_tracks", "write_tracks", "segment", "feature_matrix"])
def test_the_user_api_is_at_the_package_top(name):
    assert name in dir(intent) and callable(getattr(intent, name))
