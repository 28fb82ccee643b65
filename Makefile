# intent: reproducible study of self-supervised intention-to-interact prediction.
# `make` alone lists the targets.
.DEFAULT_GOAL := help
SHELL := /bin/bash

VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
# every command that computes runs under the pinned arithmetic (intent.arithmetic: the same
# floating-point bits on any x86-64 machine with AVX2); INTENT_ARITHMETIC=native turns it off
PINNED  := $(PY) -m intent.arithmetic --
REQS    := environment/requirements.txt
# the documentation's own venv (mkdocs, mkdocs-material, mkdocstrings: make docs)
DOCS_VENV  := .venv-docs
DOCS_STAMP := $(DOCS_VENV)/.installed
DOCS_REQS  := environment/docs-requirements.txt
QUICK   ?= 0
DATA    ?= coffee
SEED    ?= 0
# SEQUENTIAL=1: the notebooks one after another (default: side by side, sharing the cores)
SEQUENTIAL ?= 0
# more options for `make lab`, e.g. LAB_ARGS="--no-browser --port 8899"
LAB_ARGS ?=
# host:port of a Dask scheduler: the fit grid runs on that cluster (empty: local processes)
DASK_SCHEDULER ?=

.PHONY: help setup reproduce test test-fast lab bench verify verify-update docs clean

help: ## list the targets
	@grep -hE '^[a-zA-Z_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*?## "}; {printf "  make %-10s %s\n", $$1, $$2}'
	@echo "  variables: QUICK=1 (small data, few runs), DATA=coffee|waiter|info|path/to/recording, SEED=0,"
	@echo "             DASK_SCHEDULER=host:port (fit on a Dask cluster), FULL=1 (make bench: cold full runs),"
	@echo "             LAB_ARGS=\"--no-browser --port 8899\" (more options for make lab),"
	@echo "             SEQUENTIAL=1 (make reproduce: notebooks one after another; same numbers),"
	@echo "             FORCE=1 (make reproduce QUICK=1: run even when reports/quick/ is this tree's run)"

$(STAMP): $(REQS)
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r $(REQS)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (intent .venv)" >/dev/null
	@touch $(STAMP)

setup: $(STAMP) ## build .venv from environment/requirements.txt (idempotent) and register its python3 kernel

reproduce: setup ## run every notebook on the embedded simulated data into reports/*.html (QUICK=1: small data, a few minutes cold; skipped when reports/quick/ is already this tree's run, e.g. after make test)
	$(if $(DASK_SCHEDULER),DASK_SCHEDULER="$(DASK_SCHEDULER)" ,)$(PINNED) $(PY) -m intent.report --data "$(DATA)" --seed $(SEED) $(if $(filter 1 true yes,$(QUICK)),--quick $(if $(filter 1 true yes,$(FORCE)),,--if-stale),) $(if $(filter 1 true yes,$(SEQUENTIAL)),--sequential,)

test: setup ## run the test suite
	$(PINNED) $(PY) -m pytest -q tests

test-fast: setup ## the tests a developer runs often: no notebooks, no slow marks, across both cores (pytest-xdist)
	$(PINNED) $(PY) -m pytest -q -n 2 -m "not slow" tests

# environment/jupyter/labconfig: JupyterLab opens the notebooks' .py files (jupytext percent
# scripts) as notebooks by default (jupytext's "Jupytext Notebook" viewer)
lab: setup ## open the notebooks (notebooks/NN-topic.py, jupytext scripts) in JupyterLab
	JUPYTER_CONFIG_PATH="$(CURDIR)/environment/jupyter$${JUPYTER_CONFIG_PATH:+:$$JUPYTER_CONFIG_PATH}" \
	  $(PINNED) $(VENV)/bin/jupyter lab --notebook-dir=notebooks $(if $(filter 0,$(shell id -u)),--allow-root,) $(LAB_ARGS)

bench: setup ## run the benchmarks in benchmarks/, figures to benchmarks/results/
	@mkdir -p benchmarks/results
	@# FULL=1: bench_arithmetic.py also times two cold full runs, pinned and native (~45 min)
	@set -e; for b in benchmarks/bench_*.py; do extra=""; \
	  echo "== $$b"; \
	  if [ "$$b" = benchmarks/bench_arithmetic.py ] && [ -n "$(filter 1 true yes,$(FULL))" ]; then extra=--full; fi; \
	  $(PINNED) $(PY) $$b $$extra; done
	@# where the committed make reproduce run spent its time (read off its reports, no fitting)
	@if ls reports/[0-9][0-9]-*.json >/dev/null 2>&1; then echo "== benchmarks/census.py"; $(PY) benchmarks/census.py; fi

verify: setup ## run the quick study from an empty cache (a temp folder) and compare every headline leaf with reports/quick-reference.json (a few minutes; exit 1 when any differs)
	$(PINNED) $(PY) -m intent.report.verify

verify-update: setup ## rewrite reports/quick-reference.json from a cold quick run on this machine (deliberate; recorded in benchmarks/results/machines.json)
	$(PINNED) $(PY) -m intent.report.verify --update

$(DOCS_STAMP): $(DOCS_REQS)
	@test -x $(DOCS_VENV)/bin/python || python3 -m venv $(DOCS_VENV)
	$(DOCS_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(DOCS_VENV)/bin/python -m pip install --quiet -r $(DOCS_REQS)
	@touch $(DOCS_STAMP)

# docs/generate.py (standard library only) writes docs/results.md, docs/benchmarks.md and the
# README's facts block from the committed reports; mkdocs reads intent/ by static analysis
docs: $(DOCS_STAMP) ## build the documentation site into site/ (own .venv-docs; docs/generate.py, then mkdocs build --strict, offline)
	$(DOCS_VENV)/bin/python docs/generate.py
	NO_MKDOCS_2_WARNING=1 $(DOCS_VENV)/bin/mkdocs build --strict -d site

clean: ## remove caches and quick-mode reports (keeps .venv and the committed full reports)
	rm -rf .cache .pytest_cache reports/quick benchmarks/results/*.tmp
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
