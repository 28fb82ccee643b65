"""Run the study's notebooks headlessly and publish them as self-contained HTML reports.

``execute``     papermill over ``notebooks/NN-topic.py``, the offline HTML export with its
                header, the tables as CSV beside each report
``provenance``  the render commit and whether the code changed since, the models used
``index``       the landing page ``index.html`` and ``claims.json``
``__main__``    the command line (``python -m intent.report``, called by ``make reproduce``)
"""
from __future__ import annotations

import sys

# jsonschema (under nbformat) imports the optional IRI format checker rfc3987_syntax, which
# builds a Lark grammar at import (about 2 CPU-seconds in each of the runner's processes);
# the notebook schema has no "iri" field, so the runner goes without it (an absent module:
# jsonschema skips that check). A process that imported it already keeps it.
sys.modules.setdefault("rfc3987_syntax", None)

# The names below load on first use (intent._lazy): ``python -m intent.report`` imports this
# package first, and the runner starts its servers before the study, torch, papermill and
# nbconvert load.
_NAMES = {
    "INTERACTIVE_NOTEBOOKS": "execute", "build_index": "index", "read_headlines": "index",
    "real_claims": "index",
    "REPORT_CODE_PATHS": "provenance", "model_provenance": "provenance",
    "rendered_commit": "provenance", "staleness": "provenance",
    "CELL_TIMEOUT_S": "execute", "MAX_REPORT_BYTES": "execute", "QUICK_REPORTS_DIR": "execute",
    "NotebookFailed": "execute", "NotebookResult": "execute", "RunResult": "execute",
    "external_urls": "execute", "notebooks": "execute", "offline_exporter": "execute",
    "read_notebook": "execute", "run_all": "execute", "run_notebook": "execute",
}
_MODULES = {m: m for m in ("index", "provenance", "execute", "schedule", "environment", "results")}

from .._lazy import lazy_attributes  # noqa: E402

__getattr__, __dir__ = lazy_attributes(__name__, globals(), _NAMES, _MODULES)

__all__ = list(_NAMES)

from .._lazy import moved_modules  # noqa: E402

__getattr__ = moved_modules(__name__, {"runner": "execute"}, then=__getattr__)
