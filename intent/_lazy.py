"""Names of a package imported from their module on first use (PEP 562), so that importing
the package stays light: one helper for ``intent`` and ``intent.evaluate``."""
from __future__ import annotations

import importlib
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
