"""What a run of the notebooks gives back: a notebook's result and the run's (read by the
runner, the scheduler and the index; importing none of them)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["NotebookFailed", "NotebookResult", "RunResult"]


class NotebookFailed(RuntimeError):
    def __init__(self, notebook: str, cell: int | None, message: str):
        self.notebook, self.cell = notebook, cell
        super().__init__(message)


@dataclass
class NotebookResult:
    name: str
    ok: bool
    seconds: float
    html: Path | None = None
    json: Path | None = None
    html_bytes: int = 0
    error: str = ""
    warnings: list = field(default_factory=list)


@dataclass
class RunResult:
    run_id: str
    params: dict
    out_dir: Path
    results: list = field(default_factory=list)
    started: str = ""
    seconds: float = 0.0
    not_run: list = field(default_factory=list)
    #: notebook -> ``{"run_id", "commit"}`` of its previous report, kept because this run did
    #: not replace it (:func:`intent.report.staging.keep_previous`)
    kept: dict = field(default_factory=dict)
    #: the notebooks left out of this run (``--only``): their previous reports, kept where
    #: made with this run's DATA, SEED and QUICK, stand for them in the index and claims
    outside: list = field(default_factory=list)

    @property
    def kept_outside(self) -> list:
        """The notebooks left out of this run whose previous report was kept: they count in
        the index and claims (a failed notebook's kept report does not)."""
        return [n for n in self.outside if n in self.kept]

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.results) and not self.not_run
