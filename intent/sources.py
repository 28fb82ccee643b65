"""The source files a cached result depends on, found from the code rather than kept by hand:
given the modules that compute it, every module of this package they import, directly or
through others (relative and ``intent.`` imports, read from the source with :mod:`ast`, so
neither import order nor what else is loaded matters). A package's ``__init__`` counts where
a name is imported from it (``from ..evaluate import auroc``), not for being a parent nor for
``from . import submodule``.
:func:`sources_hash` hashes the closure's files and contents: a cache keyed by it follows a
change in any module its result could depend on."""
from __future__ import annotations

import ast
import hashlib
from pathlib import Path

#: the package directory
PKG = Path(__file__).resolve().parent


def _module_name(path: Path) -> list[str]:
    rel = path.resolve().relative_to(PKG.parent).with_suffix("").parts
    return list(rel[:-1]) if rel[-1] == "__init__" else list(rel)


def module_file(name: str) -> Path | None:
    """The source file of the dotted module ``name`` of this package (None when it is not a
    module of it, e.g. a function imported from a module)."""
    parts = name.split(".")
    if parts[0] != PKG.name:
        return None
    p = PKG.joinpath(*parts[1:])
    for f in (p / "__init__.py", p.with_suffix(".py")):
        if f.is_file():
            return f
    return None


def imported_modules(path: Path) -> set[str]:
    """The dotted names of this package that the module at ``path`` imports (``from X import
    a`` gives ``X.a`` where ``a`` is a submodule, else ``X``, whose code defines ``a``)."""
    path = Path(path)
    mod = _module_name(path)
    package = mod if path.name == "__init__.py" else mod[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == PKG.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - (node.level - 1)] + (
                    node.module.split(".") if node.module else [])
            elif node.module and node.module.split(".")[0] == PKG.name:
                base = node.module.split(".")
            else:
                continue
            for a in node.names:        # a submodule, or a name defined in ``base``
                sub = ".".join(base + [a.name])
                out.add(sub if module_file(sub) is not None else ".".join(base))
    return out


def closure(paths) -> list[Path]:
    """``paths`` (source files of this package) and every source file they import, directly
    or not, in name order."""
    seen: set[Path] = set()
    todo = [Path(p).resolve() for p in paths]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        for name in imported_modules(f):
            g = module_file(name)
            if g is not None and g.resolve() not in seen:
                todo.append(g.resolve())
    return sorted(seen)


def sources_hash(paths, extra: str = "") -> str:
    """Hash (16 hex digits) of the files of :func:`closure` of ``paths`` (their paths in the
    package and contents) and of ``extra``."""
    h = hashlib.sha1(extra.encode())
    for f in closure(paths):
        h.update(str(f.relative_to(PKG)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


__all__ = ["closure", "imported_modules", "module_file", "sources_hash", "PKG"]
