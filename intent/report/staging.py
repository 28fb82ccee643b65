"""Where a report run writes, and how it replaces the previous reports only when it ends.

A run writes into a staging folder beside ``--out`` (:func:`staging_dir`), a copy of the
previous run's reports (:func:`stage`: what an ``--only`` run reads), and at its end
:func:`publish` swaps the folders by two renames. A notebook that failed or did not run keeps
its previous complete report when that report was made with the same parameters
(:func:`keep_previous`). Folders inside ``--out`` that are not a notebook's (e.g. the quick
reports in ``reports/quick``) are not copied: they move across at the swap. One run at a time
writes into a folder (:class:`OutputLock`).
"""
from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
from pathlib import Path

from ..config import same_run_params

#: a notebook's own folder of tables inside the reports folder: ``NN-topic``
_NOTEBOOK_DIR = re.compile(r"^\d\d-")


def staging_dir(final_dir: Path, run_id: str) -> Path:
    """Where the run ``run_id`` writes before it replaces ``final_dir``: a hidden sibling
    (the same file system, so the swap is two renames)."""
    return final_dir.parent / f".{final_dir.name}.run-{run_id}"


def reports_dir_of(path: Path) -> Path:
    """The reports folder a staging folder stands for (any other folder: itself)."""
    return path.parent / re.sub(r"^\.(.*)\.run-[^/]*$", r"\1", path.name)


def _ours(p: Path) -> bool:
    """A file or a notebook's folder of the reports (copied into the staging folder)."""
    return p.is_file() or bool(_NOTEBOOK_DIR.match(p.name))


def stage(final_dir: Path, stage_dir: Path) -> None:
    """Make ``stage_dir`` a copy of the reports in ``final_dir`` (its files and the notebooks'
    folders; other folders, such as nested report folders and staging folders, stay)."""
    stage_dir.mkdir(parents=True)
    for p in final_dir.iterdir():
        if p.is_file():
            shutil.copy2(p, stage_dir / p.name)
        elif _ours(p):
            shutil.copytree(p, stage_dir / p.name)


def keep_previous(final_dir: Path, stage_dir: Path, result) -> dict:
    """Copy into ``stage_dir`` the previous complete report (HTML, headline JSON, its tables)
    of every notebook ``result`` did not finish or left out (``result.outside``), when it was
    made with the same run parameters (:func:`intent.config.same_run_params`: the notebook's
    own parameters may differ from the run's); notebook -> ``{"run_id", "commit"}`` of the
    kept report."""
    kept = {}
    for name in ([r.name for r in result.results if not r.ok] + list(result.not_run)
                 + list(result.outside)):
        html_p, json_p = final_dir / f"{name}.html", final_dir / f"{name}.json"
        if not (html_p.is_file() and json_p.is_file()):
            continue
        try:
            doc = json.loads(json_p.read_text())
        except (ValueError, OSError):
            continue
        if not same_run_params(doc.get("params") or {}, result.params):
            continue                    # another DATA / SEED / QUICK: not this run's report
        shutil.copy2(html_p, stage_dir / html_p.name)
        shutil.copy2(json_p, stage_dir / json_p.name)
        if (final_dir / name).is_dir():
            shutil.copytree(final_dir / name, stage_dir / name, dirs_exist_ok=True)
        kept[name] = {"run_id": doc.get("run_id"), "commit": doc.get("commit")}
    return kept


def publish(stage_dir: Path, final_dir: Path, result):
    """Replace ``final_dir`` by the finished run's ``stage_dir`` (two renames; the previous
    folder is put back if the second fails), move the folders that are not the reports'
    (nested report folders) across, and point the result's paths into ``final_dir``."""
    old = final_dir.parent / f".{final_dir.name}.old-{result.run_id}"
    os.replace(final_dir, old)
    try:
        os.replace(stage_dir, final_dir)
    except BaseException:
        os.replace(old, final_dir)
        raise
    for p in old.iterdir():
        if not _ours(p) and not (final_dir / p.name).exists():
            os.replace(p, final_dir / p.name)
    shutil.rmtree(old, ignore_errors=True)
    result.out_dir = final_dir
    for r in result.results:
        for attr in ("html", "json"):
            p = getattr(r, attr, None)
            if p is not None:
                setattr(r, attr, final_dir / Path(p).name)
    return result


class OutputLock:
    """An exclusive lock on a reports folder for one run (``fcntl.flock`` on a hidden file
    beside it); a second run is refused, naming the run that holds it."""

    def __init__(self, final_dir: Path, run_id: str):
        self.path = final_dir.parent / f".{final_dir.name}.lock"
        self.run_id = run_id
        self.fd = None

    def __enter__(self):
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 200).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise SystemExit(f"another report run ({holder}) is writing into "
                             f"{self.path.parent / self.path.name[1:-5]}: wait for it to end, "
                             "or give another --out") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"run {self.run_id}, pid {os.getpid()}".encode())
        self.fd = fd
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


__all__ = ["staging_dir", "reports_dir_of", "stage", "keep_previous", "publish", "OutputLock"]
