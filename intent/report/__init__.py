"""Run the study's notebooks headlessly and publish them as self-contained HTML reports.

``runner``      papermill over ``notebooks/NN-topic.py``, the offline HTML export with its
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

from .index import INTERACTIVE_NOTEBOOKS, build_index, read_headlines, real_claims
from .provenance import REPORT_CODE_PATHS, model_provenance, rendered_commit, staleness
from .runner import (CELL_TIMEOUT_S, MAX_REPORT_BYTES, QUICK_REPORTS_DIR, NotebookFailed,
                     NotebookResult, RunResult, external_urls, notebooks, offline_exporter,
                     read_notebook, run_all, run_notebook)
__all__ = ["INTERACTIVE_NOTEBOOKS", "build_index", "read_headlines", "real_claims",
           "REPORT_CODE_PATHS", "model_provenance", "rendered_commit", "staleness",
           "CELL_TIMEOUT_S", "MAX_REPORT_BYTES", "QUICK_REPORTS_DIR", "NotebookFailed",
           "NotebookResult", "RunResult", "external_urls", "notebooks", "offline_exporter",
           "run_all", "run_notebook", "read_notebook"]
