"""Names of a package imported from their module on first use (PEP 562), so that importing
the package stays light: one helper for ``intent`` and ``intent.evaluate``; and modules that
moved, still importable under their old name for one release (:func:`moved_modules`)."""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from typing import Callable, Mapping


def lazy_attributes(package: str, namespace: dict, names: Mapping[str, str],
                    modules: Mapping[str, str]) -> tuple[Callable, Callable]:
    """``(__getattr__, __dir__)`` for the package ``package`` whose globals are
    ``namespace``: ``names`` maps a public name to the submodule (relative, dotted) that
    defines it, ``modules`` an attribute to the submodule it is. A name is imported on first
    use and kept in ``namespace``; another raises AttributeError naming the package."""
    def __getattr__(name: str):
        if name in modules:
            value = importlib.import_module(f".{modules[name]}", package)
        elif name in names:
            value = getattr(importlib.import_module(f".{names[name]}", package), name)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(names) | set(modules))

    return __getattr__, __dir__


#: old dotted module name -> the dotted names of the modules now holding its contents
MOVED: dict[str, tuple[str, ...]] = {}


class _MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports a moved module's old name (:data:`MOVED`) as a module holding the public names
    of the modules it moved to, with a DeprecationWarning naming them. It is consulted after
    every other finder and only for the names in :data:`MOVED`."""

    def find_spec(self, fullname, path=None, target=None):
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        new = MOVED[module.__name__]
        warnings.warn(f"{module.__name__} moved to {' and '.join(new)}; the old name goes in "
                      "the next release", DeprecationWarning, stacklevel=2)
        names = []
        for target in new:
            m = importlib.import_module(target)
            for name in getattr(m, "__all__", [n for n in vars(m) if not n.startswith("_")]):
                if name not in module.__dict__:
                    module.__dict__[name] = getattr(m, name)
                    names.append(name)
        module.__all__ = names
        module.__doc__ = f"Deprecated: moved to {', '.join(new)}."


_FINDER = _MovedFinder()


def moved_modules(package: str, moved: Mapping[str, str | tuple],
                  then: Callable | None = None) -> Callable:
    """Keep the old submodule names of ``package`` importable for one release: ``moved`` maps
    an old name to the submodule (or submodules) now holding its contents. ``import
    package.old`` and ``from package.old import x`` give a module with the new modules' public
    names and warn (DeprecationWarning); nothing is imported or registered in ``sys.modules``
    until someone imports an old name. Returns the package's ``__getattr__`` (``package.old``
    imports it; other names go to ``then``, the package's previous ``__getattr__``, if any)."""
    for old, new in moved.items():
        MOVED[f"{package}.{old}"] = tuple(f"{package}.{t}"
                                          for t in ((new,) if isinstance(new, str) else new))
    if _FINDER not in sys.meta_path:
        sys.meta_path.append(_FINDER)

    def __getattr__(name: str):
        if f"{package}.{name}" in MOVED:
            return importlib.import_module(f"{package}.{name}")
        if then is not None:
            return then(name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
