"""On-disk caches keyed by what they run.

Every cache of the package (the data sets, the ROS4HRI engagement table, the
cross-validation fits and their metrics, single fits) is a :class:`joblib.Memory` under
``CACHE_DIR`` (:func:`memory`) whose entries carry :func:`code_key` of the code that computes
them: the source of every module of this package that code imports, directly or through
others (its *import closure*), the versions of the computing libraries
(:data:`LIBRARIES`) and the arithmetic's fingerprint (:func:`intent.arithmetic.fingerprint`:
pinned or native kernels, the CPU vendor). A change to any module the result could depend on,
a library upgrade or other kernels recompute the entry; a change anywhere else keeps it.

The import closure is read from the source with :mod:`ast` (relative and ``intent.``
imports, at module level or inside functions), so neither import order nor what else is
loaded matters. A package's ``__init__`` counts where a name is imported from it
(``from ..models import make_model``), not for being a parent nor for ``from . import
submodule``; a package whose ``__init__`` imports its names on first use
(:func:`intent._lazy.lazy_attributes`) counts with every module under it, since which one
defines a name is known only at run time. A class counts with the classes it derives from
(:func:`code_of`); code defined outside the package is keyed by its file's bytes, and code
without a file (a class typed into a notebook) by its qualified name only.
"""
from __future__ import annotations

import ast
import functools
import hashlib
import inspect
import os
import sysconfig
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from types import ModuleType

import joblib

from . import arithmetic
from .config import CACHE_DIR

#: the package directory
PKG = Path(__file__).resolve().parent
_THIS = Path(__file__).resolve()

#: the distributions whose versions take part in every key: the libraries that compute
#: (a version change can change a number, so it recomputes)
LIBRARIES = ("numpy", "scipy", "pandas", "scikit-learn", "torch", "joblib", "pyarrow", "rosbags")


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


def closure(paths, skip=()) -> list[Path]:
    """``paths`` (source files of this package) and every source file they import, directly
    or not, in name order; the files ``skip`` are neither included nor followed."""
    seen: set[Path] = set()
    skipped = {Path(p).resolve() for p in skip}
    todo = [Path(p).resolve() for p in paths]
    while todo:
        f = todo.pop()
        if f in seen or f in skipped:
            continue
        seen.add(f)
        if f.name == "__init__.py" and _imports_on_first_use(f):
            todo.extend(g.resolve() for g in sorted(f.parent.rglob("*.py"))
                        if "__pycache__" not in g.parts and g.resolve() not in seen)
        for name in imported_modules(f):
            g = module_file(name)
            if g is not None and g.resolve() not in seen:
                todo.append(g.resolve())
    return sorted(seen)


@functools.lru_cache(maxsize=None)
def _imports_on_first_use(init: Path) -> bool:
    """Does the package ``__init__`` at ``init`` resolve its names when first used
    (``lazy_attributes(...)``), so that its source does not say which module defines them?"""
    return any(isinstance(n, ast.Call) and getattr(n.func, "id", getattr(n.func, "attr", None))
               == "lazy_attributes" for n in ast.walk(ast.parse(init.read_text(), str(init))))


def sources_hash(paths, extra: str = "") -> str:
    """Hash (16 hex digits) of the files of :func:`closure` of ``paths`` (their paths in the
    package and contents), and of ``extra``. This module is left out (neither hashed nor
    followed): it stores and looks up results and computes none, so it takes no part in a
    key."""
    return _files_hash(closure(paths, skip=(_THIS,)), extra)


def _files_hash(files, extra: str) -> str:
    """Hash of ``files`` (their paths in the package and contents, read at each call) and
    ``extra``."""
    h = hashlib.sha1(extra.encode())
    for f in files:
        h.update(str(f.relative_to(PKG)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def library_versions() -> str:
    """``name==version`` of each of :data:`LIBRARIES` (``absent`` when not installed; read
    once per process)."""
    out = []
    for name in LIBRARIES:
        try:
            out.append(f"{name}=={version(name)}")
        except PackageNotFoundError:
            out.append(f"{name} absent")
    return ";".join(out)


def source_file(code) -> Path | None:
    """The source file defining ``code`` (a function, class, method or module), None when
    it has none (a builtin, a class made at run time)."""
    obj = code
    if not isinstance(obj, ModuleType):
        obj = inspect.unwrap(getattr(obj, "__func__", obj))
    try:
        f = inspect.getsourcefile(obj)
    except TypeError:
        return None
    return Path(f).resolve() if f else None


def arithmetic_key() -> str:
    """:func:`intent.arithmetic.fingerprint`, computed once per setting of the variables it
    reads (the mode and the pinned variables): a process that switches to native kernels
    gets another key."""
    return _fingerprint_under(tuple(os.environ.get(k) for k in (arithmetic.ENV_MODE,
                                                               *arithmetic.PINNED_VARIABLES)))


@functools.lru_cache(maxsize=16)
def _fingerprint_under(settings: tuple) -> str:
    return arithmetic.fingerprint()


#: the installed libraries' folders: their code is keyed by their versions (:data:`LIBRARIES`)
_INSTALLED = {Path(sysconfig.get_paths()[k]).resolve() for k in ("purelib", "platlib", "stdlib")}


def code_of(*objs) -> tuple:
    """The code ``objs`` run, for :func:`code_key`: each object (a function, class or module),
    for a class also the classes it derives from (outside the installed libraries), and for
    an estimator (an object with ``get_params``) its class and the classes of the estimators
    among its parameters."""
    out: list = []
    for o in objs:
        if hasattr(o, "get_params") and not isinstance(o, type):
            out.append(type(o))
            out.extend(type(v) for v in o.get_params(deep=True).values()
                       if hasattr(v, "get_params") and not isinstance(v, type))
        else:
            out.append(o)
    classes = [c for c in out if isinstance(c, type)]
    for c in classes:
        out.extend(b for b in inspect.getmro(c)[1:] if not _installed(b))
    return tuple(dict.fromkeys(out))


def _installed(cls) -> bool:
    f = source_file(cls)
    return f is None or any(f.is_relative_to(d) for d in _INSTALLED) and not f.is_relative_to(PKG)


@functools.lru_cache(maxsize=None)
def _roots(code: tuple) -> tuple[tuple[Path, ...], tuple[str, ...]]:
    """The import closure of the package's source files defining ``code`` (found once per
    process), and what identifies the code outside the package (its file's bytes hashed,
    else its qualified name)."""
    inside, outside = [], []
    for c in code_of(*code):
        f = source_file(c)
        if f is not None and f.is_relative_to(PKG):
            inside.append(f)
        elif f is not None and f.is_file():
            outside.append(f"{f.name}:{hashlib.sha1(f.read_bytes()).hexdigest()}")
        else:
            outside.append(f"{getattr(c, '__module__', '')}.{getattr(c, '__qualname__', c)}")
    return tuple(closure(inside, skip=(_THIS,))), tuple(outside)


def code_key(*code) -> str:
    """The key (16 hex digits) of what ``code`` runs (the cached function, and any class,
    estimator or function it is handed; :func:`code_of`): the source of the import closure
    (:func:`closure`) of the modules defining them, the bytes of those defined outside this
    package, :func:`library_versions` and the arithmetic (:func:`arithmetic_key`)."""
    files, outside = _roots(tuple(code))
    return _files_hash(files, extra="|".join((arithmetic_key(), library_versions()) + outside))


def memory(name: str, cache=True) -> joblib.Memory | None:
    """The :class:`joblib.Memory` of the cache ``name`` under ``CACHE_DIR`` (``cache`` True)
    or under the directory ``cache``; None when ``cache`` is False or None (no cache)."""
    if cache is False or cache is None:
        return None
    return joblib.Memory(str(Path(CACHE_DIR if cache is True else cache) / name), verbose=0)


__all__ = ["LIBRARIES", "PKG", "arithmetic_key", "closure", "code_key", "code_of",
           "imported_modules", "library_versions", "memory", "module_file", "source_file",
           "sources_hash"]
