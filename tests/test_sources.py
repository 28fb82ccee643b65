"""The cache keys follow the code they depend on: the import closure is read from the source."""
from __future__ import annotations

from intent import sources
from intent.study import data as study_data

PKG = sources.PKG


def _names(paths):
    return {str(p.relative_to(PKG)) for p in paths}


def test_the_closure_follows_imports_through_other_modules_and_not_parent_packages():
    names = _names(sources.closure([PKG / "rosbag.py"]))
    # rosbag imports tf_tree and schema; schema imports config: reached through another module
    assert {"rosbag.py", "tf_tree.py", "schema.py", "config.py"} <= names
    # being in the package does not pull the package's __init__ (which imports everything)
    assert "__init__.py" not in names and "report/execute.py" not in names
    assert sources.module_file("intent.label") == PKG / "label.py"
    assert sources.module_file("intent.label.horizon_target") is None


def test_the_data_cache_key_covers_the_configuration_and_the_bag_readers():
    """A change to the social radius in config.py, or to the tf lookups, must invalidate the
    cached data sets: the files the key hashes include them."""
    files = _names(sources.closure([PKG / n for n in study_data._CODE_FILES]))
    assert {"config.py", "rosbag.py", "tf_tree.py", "segment.py", "label.py"} <= files


def test_the_hash_changes_with_any_file_of_the_closure(tmp_path, monkeypatch):
    pkg = tmp_path / "intent"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("from . import c\nf = 1\n")
    (pkg / "c.py").write_text("x = 1\n")
    monkeypatch.setattr(sources, "PKG", pkg)
    assert _names_in(pkg, sources.closure([pkg / "a.py"])) == {"a.py", "b.py", "c.py"}
    before = sources.sources_hash([pkg / "a.py"])
    (pkg / "c.py").write_text("x = 2\n")
    assert sources.sources_hash([pkg / "a.py"]) != before


def _names_in(pkg, paths):
    return {str(p.relative_to(pkg)) for p in paths}
