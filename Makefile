# lieverify — set-up, tests, reports and benchmarks.
# `make report` and `make test` each set everything up on a fresh machine.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: setup test lint report seed-claims derivations bench clean torch test-torch drivers accuracy-report report-torch check-report native

setup: $(STAMP)

# The project and its pins, then the libraries under test (envs/install.py: envs/main/*.txt into
# .venv, each envs/own/*.txt into its own .venvs/<name> for libraries that need another numpy).
$(STAMP): pyproject.toml envs/constraints.txt envs/install.py $(wildcard envs/main/*.txt envs/own/*.txt)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c envs/constraints.txt -e '.[test]'
	$(PY) envs/install.py main own
	touch $(STAMP)

# Opt-in: the PyTorch libraries (several GB) in .venvs/torch; `make test-torch` runs their tests.
torch: setup
	$(PY) envs/install.py torch

test-torch: torch
	$(PY) -m pytest tests/torch -q

lint: setup
	$(VENV)/bin/ruff check .

# Driver programs in other languages (verify/drivers/*/Makefile), each building into
# verify/drivers/build/ and installing what it needs.
DRIVER_DIRS := $(patsubst %/Makefile,%,$(wildcard verify/drivers/*/Makefile))

# One job per driver folder: under `make -jN` (as `make test` runs it) they build side by
# side; their apt installs take turns on one lock (APT_LOCK in each Makefile).
DRIVER_JOBS := $(addprefix driver-,$(notdir $(DRIVER_DIRS)))
.PHONY: $(DRIVER_JOBS)
drivers: $(DRIVER_JOBS)

$(DRIVER_JOBS): driver-%:
	$(MAKE) -C verify/drivers/$*

# The C kernels, for the venv's interpreter: the reference's (reference/precise/native:
# closed forms on Arb balls, a batch of points per call, against Debian's Arb) and the
# exemplary's (verify/exemplary/native: SO(3) and S³ Exp, numpy's steps in C, libm only).
native: setup
	$(MAKE) -C reference/precise/native PY=$(abspath $(PY))
	$(MAKE) -C verify/exemplary/native PY=$(abspath $(PY))

# The Python set-up (mostly downloads) and the driver builds (compilers) run side by side.
# Then the tests that compare float outputs with stored ones (marked `dispatch`) run again as
# each lower x86-64 dispatch level runs them (numpy's SIMD loops, glibc's libm variants:
# verify/dispatch.py), so that they hold on machines other than this one.
test:
	$(MAKE) -j2 lint drivers native
	$(PY) -m pytest --ignore=tests/benchmarks -q -n 2 --dist worksteal
	@for level in $$($(PY) -m verify.dispatch --lower); do \
	  echo "make test: the dispatch tests as an $$level machine runs them"; \
	  $(PY) -m verify.dispatch --run $$level -- $(PY) -m pytest --ignore=tests/benchmarks \
	    -m dispatch -q -n 2 --dist worksteal -p no:cacheprovider || exit 1; \
	done

seed-claims: setup
	$(VENV)/bin/lieverify claims --report reports/seed-claims.md

derivations: setup
	$(VENV)/bin/lieverify derive report --out reports/derivations.md

# The accuracy and speed report of the default targets: reports/report.{md,html,json},
# reports/libs/<target>.md, reports/speed.md, reports/plots/ (`lieverify report`).
accuracy-report: setup drivers native
	$(VENV)/bin/lieverify report

report: derivations seed-claims accuracy-report

# Opt-in: the PyTorch libraries' report, reports/torch/.
report-torch: torch drivers native
	$(VENV)/bin/lieverify report --suite torch

# Every finding of the committed reports reproduced by its snippet (make test runs one per
# target and kind of defect; every finding's input goes through its target's worker in both).
check-report: setup drivers
	LIEVERIFY_REPRODUCE_ALL=1 $(PY) -m pytest tests/report/test_findings_reproduce.py -q

bench: setup native
	$(PY) -m pytest tests/benchmarks --benchmark-only --benchmark-json=.benchmarks/latest.json -q

clean:
	rm -rf $(VENV) .venvs .pytest_cache .ruff_cache .benchmarks
	$(MAKE) -C reference/precise/native clean
	$(MAKE) -C verify/exemplary/native clean
