"""Modules that moved stay importable under their old names for one release, with a warning
naming the new place; nothing else changes."""
from __future__ import annotations

import subprocess
import sys
import warnings

import pytest


@pytest.mark.parametrize("old,name,new", [
    ("intent.report.runner", "run_all", "intent.report.execute"),
    ("intent.cli.train", "cmd_train", "intent.cli.train_command"),
    ("intent.study.plots.worlds", "claims_over_worlds", "intent.study.plots.world_figures"),
    ("intent.study.claims.meeting", "c_coffee_ahead", "intent.study.claims.ahead"),
    ("intent.study.experiments", "label_quality", "intent.study.label_checks"),
    ("intent.study.experiments", "sequence_study", "intent.study.sequence_experiment"),
    ("intent.sources", "sources_hash", "intent.cache"),
])
def test_an_old_module_name_imports_with_a_warning_and_gives_the_new_names(old, name, new):
    """In a fresh interpreter: nothing of the old names is in sys.modules until imported; the
    import warns naming the new module; its names are the new module's objects."""
    code = f"""
import sys, warnings
import intent.study, intent.study.plots, intent.study.claims, intent.report, intent.cli
assert {old!r} not in sys.modules
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    from {old} import {name} as value
assert [x.category for x in w] == [DeprecationWarning], [str(x.message) for x in w]
assert {new!r} in str(w[0].message), str(w[0].message)
import {new} as new_module
assert value is new_module.{name}
import importlib.util
assert importlib.util.find_spec({old!r}) is not None
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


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


def test_importing_the_packages_warns_of_nothing():
    code = ("import warnings; warnings.simplefilter('error', DeprecationWarning); "
            "import intent, intent.study, intent.study.plots, intent.study.claims, "
            "intent.report, intent.cli, pickle; "
            "from intent.study import plots; pickle.whichmodule(plots.figure, None)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
