# lieverify — set-up, tests, reports and benchmarks.
# `make report` and `make test` each set everything up on a fresh machine.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: setup test lint report seed-claims derivations bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

lint: setup
	$(VENV)/bin/ruff check .

test: lint
	$(PY) -m pytest --ignore=tests/benchmarks -q

seed-claims: setup
	$(VENV)/bin/lieverify claims --report reports/seed-claims.md

derivations: setup
	$(VENV)/bin/lieverify derive report --out reports/derivations.md

report: derivations seed-claims

bench: setup
	$(PY) -m pytest tests/benchmarks --benchmark-only --benchmark-json=.benchmarks/latest.json -q

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .benchmarks
