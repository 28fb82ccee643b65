"""Modules that moved stay importable under their old names for one release, with a warning
naming the new place; nothing else changes."""
from __future__ import annotations

import subprocess
import sys
import warnings

import pytest


#: (old module, a name it gives, the module that now holds it)
MOVED = [
    ("intent.report.runner", "run_all", "intent.report.execute"),
    ("intent.cli.train", "cmd_train", "intent.cli.train_command"),
    ("intent.study.plots.worlds", "claims_over_worlds", "intent.study.plots.world_figures"),
    ("intent.study.claims.meeting", "c_coffee_ahead", "intent.study.claims.ahead"),
    ("intent.study.experiments", "label_quality", "intent.study.label_checks"),
    ("intent.study.experiments", "sequence_study", "intent.study.sequence_experiment"),
    ("intent.sources", "sources_hash", "intent.cache"),
]


def test_the_packages_import_silently_and_an_old_module_name_warns_and_gives_the_new_names():
    """In one fresh interpreter (importing the package costs seconds, so the checks share it):
    importing the packages warns of nothing, and pickle can find a figure function's module
    without touching an old name; none of the old names is in sys.modules until imported; the
    first import of each warns once, naming the new module; its names are the new module's
    objects; a second name from the same old module warns no more."""
    code = f"""
import importlib, importlib.util, pickle, sys, warnings
with warnings.catch_warnings():
    warnings.simplefilter("error", DeprecationWarning)
    import intent, intent.study, intent.study.plots, intent.study.claims, intent.report, intent.cli
    from intent.study import plots
    pickle.whichmodule(plots.figure, None)
moved = {MOVED!r}
assert not [old for old, _, _ in moved if old in sys.modules]
seen = set()
for old, name, new in moved:
    assert old in seen or old not in sys.modules, old
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        value = getattr(importlib.import_module(old), name)
    if old in seen:
        assert w == [], (old, [str(x.message) for x in w])
    else:
        assert [x.category for x in w] == [DeprecationWarning], (old, [str(x.message) for x in w])
        assert new in str(w[0].message), (old, str(w[0].message))
    seen.add(old)
    assert value is getattr(importlib.import_module(new), name), (old, name, new)
    assert importlib.util.find_spec(old) is not None, old
print(len(moved))
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == [str(len(MOVED))]


def test_the_package_attribute_is_the_moved_module_and_unknown_names_fail():
    from intent.study import plots

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        assert plots.worlds.seed_spread is plots.world_figures.seed_spread
        assert "seed_spread" in plots.worlds.__all__
        with pytest.raises(AttributeError, match="no_such_figure"):
            plots.worlds.no_such_figure
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        plots.nothing_here
