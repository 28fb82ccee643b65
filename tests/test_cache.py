"""Every cache is keyed by what it runs: the import closure of the cached code, read from the
source, with the libraries' versions and the arithmetic."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from intent import cache
from intent.dataset import load_dataset

PKG = cache.PKG


def _names(paths):
    return {str(p.relative_to(PKG)) for p in paths}


def test_the_closure_follows_imports_through_other_modules_and_not_parent_packages():
    names = _names(cache.closure([PKG / "rosbag.py"]))
    # rosbag imports tf_tree and schema; schema imports config: reached through another module
    assert {"rosbag.py", "tf_tree.py", "schema.py", "config.py"} <= names
    # being in the package does not pull the package's __init__ (which imports everything)
    assert "__init__.py" not in names and "report/execute.py" not in names
    assert cache.module_file("intent.label") == PKG / "label.py"
    assert cache.module_file("intent.label.horizon_target") is None


def test_the_data_cache_key_covers_the_configuration_and_the_bag_readers():
    """A change to the social radius in config.py, or to the tf lookups, must invalidate the
    cached data sets: the files the key hashes include them."""
    files = _names(cache.closure([cache.source_file(load_dataset)]))
    assert {"config.py", "rosbag.py", "tf_tree.py", "segment.py", "label.py"} <= files


def _package(tmp_path, monkeypatch, files: dict):
    """A package of ``files`` (name: source) standing in for intent/, its cache module too."""
    pkg = tmp_path / "intent"
    pkg.mkdir()
    for name, text in files.items():
        (pkg / name).write_text(text)
    monkeypatch.setattr(cache, "PKG", pkg)
    monkeypatch.setattr(cache, "_THIS", pkg / "cache.py")
    return pkg


def test_the_hash_changes_with_any_file_of_the_closure(tmp_path, monkeypatch):
    pkg = _package(tmp_path, monkeypatch, {"__init__.py": "", "a.py": "from .b import f\n",
                                           "b.py": "from . import c\nf = 1\n",
                                           "c.py": "x = 1\n"})
    assert _names_in(pkg, cache.closure([pkg / "a.py"])) == {"a.py", "b.py", "c.py"}
    before = cache.sources_hash([pkg / "a.py"])
    (pkg / "c.py").write_text("x = 2\n")
    assert cache.sources_hash([pkg / "a.py"]) != before


def _names_in(pkg, paths):
    return {str(p.relative_to(pkg)) for p in paths}


def test_the_cache_module_takes_no_part_in_a_key(tmp_path, monkeypatch):
    """It stores results and computes none: neither hashed nor followed."""
    pkg = _package(tmp_path, monkeypatch, {"a.py": "from .cache import memory\nfrom .b import f\n",
                                           "b.py": "f = 1\n", "cache.py": "from .c import x\n",
                                           "c.py": "x = 1\n"})
    assert _names_in(pkg, cache.closure([pkg / "a.py"], skip=[pkg / "cache.py"])) == {"a.py",
                                                                                      "b.py"}
    before = cache.sources_hash([pkg / "a.py"])
    (pkg / "cache.py").write_text("from .c import x\n# changed\n")
    (pkg / "c.py").write_text("x = 2\n")
    assert cache.sources_hash([pkg / "a.py"]) == before
    (pkg / "b.py").write_text("f = 2\n")
    assert cache.sources_hash([pkg / "a.py"]) != before


def test_a_package_that_imports_its_names_on_first_use_counts_with_all_its_modules(
        tmp_path, monkeypatch):
    """``from .ev import f`` where ``ev/__init__`` resolves ``f`` at run time: the source does not
    say which module defines it, so every module of ``ev`` is in the closure."""
    pkg = _package(tmp_path, monkeypatch, {"a.py": "from .ev import f\n", "b.py": "g = 1\n"})
    (pkg / "ev").mkdir()
    (pkg / "ev" / "__init__.py").write_text(
        "from .._lazy import lazy_attributes\n"
        "__getattr__, __dir__ = lazy_attributes(__name__, globals(), {'f': 'm'}, {})\n")
    (pkg / "ev" / "m.py").write_text("from ..b import g\nf = g\n")
    names = _names_in(pkg, cache.closure([pkg / "a.py"]))
    assert names == {"a.py", "ev/__init__.py", "ev/m.py", "b.py"}
    (pkg / "ev" / "__init__.py").write_text("from .m import f\n")     # says where f is
    cache._imports_on_first_use.cache_clear()
    assert _names_in(pkg, cache.closure([pkg / "a.py"])) == {"a.py", "ev/__init__.py", "ev/m.py",
                                                             "b.py"}
    (pkg / "ev" / "__init__.py").write_text("")
    cache._imports_on_first_use.cache_clear()
    assert _names_in(pkg, cache.closure([pkg / "a.py"])) == {"a.py", "ev/__init__.py"}


def test_a_class_counts_with_its_bases_and_an_estimator_with_the_estimators_it_holds(
        tmp_path, monkeypatch):
    from intent.models import make_model
    from intent.models.lstm import LSTMClassifier

    (tmp_path / "user_model.py").write_text(
        "from intent.models.lstm import LSTMClassifier\n"
        "class Mine(LSTMClassifier):\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import user_model
    code = cache.code_of(user_model.Mine)
    assert code[0] is user_model.Mine and LSTMClassifier in code
    files, outside = cache._roots((user_model.Mine,))
    assert PKG / "models" / "lstm.py" in files and outside[0].startswith("user_model.py:")
    # the library's own bases (sklearn's BaseEstimator, object) are keyed by its version
    assert all(c.__module__.startswith(("intent", "user_model")) for c in code)
    rf = make_model("rf")
    inner = [type(v) for v in rf.get_params(deep=True).values() if hasattr(v, "get_params")]
    assert inner and set(inner) <= set(cache.code_of(rf)) and cache.code_of(rf)[0] is type(rf)


def test_every_cache_key_follows_the_libraries_and_the_arithmetic(monkeypatch, tmp_path):
    """The four caches (data sets, the ROS4HRI table, cross-validation fits, single fits) and
    the ablation metrics take their code from :func:`intent.cache.code_key`: a library
    upgrade, or native kernels, changes each key."""
    from intent.evaluate import experiments, runner
    from intent.models import fit_cache, make_model
    from intent.study import data as study_data, ros4hri

    est = make_model("lc")
    (tmp_path / "bag.db3").write_bytes(b"x")

    def keys():
        return (study_data._code_hash(), ros4hri._bags_version(tmp_path),
                runner.task_key(est, "design", [0], [1]),
                cache.code_key(fit_cache._fit_and_time, *cache.code_of(est)),
                cache.code_key(experiments._ablation_metrics))

    before = keys()
    assert len(set(before)) == len(before)
    monkeypatch.setattr(cache, "library_versions", lambda: "numpy==0.0")
    upgraded = keys()
    assert all(a != b for a, b in zip(before, upgraded))
    monkeypatch.undo()
    assert keys() == before
    monkeypatch.setenv("INTENT_ARITHMETIC", "native")
    assert all(a != b for a, b in zip(before, keys()))


def test_code_defined_outside_the_package_is_keyed_by_its_file(tmp_path, monkeypatch):
    mod = tmp_path / "user_estimator.py"
    mod.write_text("class Mine:\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import user_estimator
    k = cache.code_key(user_estimator.Mine)
    assert cache.code_key(user_estimator.Mine) == k
    cache._roots.cache_clear()
    mod.write_text("class Mine:\n    pass  # changed\n")
    assert cache.code_key(user_estimator.Mine) != k


_FIT = textwrap.dedent("""
    import sys
    import numpy as np
    from intent.evaluate import runner
    from intent.models import make_model
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 3)); y = (X[:, 0] > 0).astype(np.int64)
    g = np.repeat(np.arange(12), 5); w = np.ones(60)
    design = runner.Design(X, y, g, w, runner.content_hash(X, y, g, w))
    runner.run_tasks([(make_model("lc"), design, np.arange(40), np.arange(40, 60))],
                     cache=sys.argv[1], n_jobs=1)
    from intent.evaluate.census import cache_stats
    print("cached" if cache_stats()["fits_cached"] else "ran")
""")


@pytest.mark.slow
def test_a_cached_fit_is_recomputed_when_a_module_it_imports_indirectly_changes(tmp_path):
    """A copy of the package in a temporary folder: the same cross-validation fit twice comes
    from the cache; after an edit to a module the fit reaches only through other modules, it
    runs again; an edit outside its closure keeps it."""
    from intent.evaluate import fitting
    from intent.models import make_model
    copy = tmp_path / "src"
    shutil.copytree(PKG, copy / "intent", ignore=shutil.ignore_patterns("__pycache__"))
    roots = [cache.source_file(fitting), cache.source_file(type(make_model("lc")))]
    direct = set(roots) | {cache.module_file(n) for f in roots
                           for n in cache.imported_modules(f)}
    reach = set(cache.closure(roots, skip=[PKG / "cache.py"]))
    indirect = sorted(reach - direct)
    assert PKG / "models" / "inputs.py" in reach and indirect
    edited = copy / "intent" / indirect[0].relative_to(PKG)
    outside = copy / "intent" / "report" / "execute.py"
    assert PKG / "report" / "execute.py" not in reach
    env = {**os.environ, "PYTHONPATH": str(copy), "INTENT_CACHE_DIR": str(tmp_path / "c")}

    def fit():
        out = subprocess.run([sys.executable, "-c", _FIT, str(tmp_path / "fits")],
                             cwd=copy, env=env, text=True, capture_output=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return out.stdout.split()[-1]

    assert fit() == "ran"
    assert fit() == "cached"
    outside.write_text(outside.read_text() + "\n# an edit outside the fit's closure\n")
    assert fit() == "cached"
    edited.write_text(edited.read_text() + "\n# an edit the fit reaches indirectly\n")
    assert fit() == "ran"
    assert fit() == "cached"
