# `make` sets up .venv and runs the main job; `make test` sets up and runs the tests.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: all setup generate run test check lint bench clean

all: run

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

# Regenerate generated/ (kernels, LaTeX) from derivations/; deterministic.
generate: $(STAMP)
	$(PY) -m derivations.build --out generated

# The main job: regenerate, then analyse the built-in examples.
run: generate
	$(VENV)/bin/screwsym --version
	$(VENV)/bin/screwsym example 3rps
	$(VENV)/bin/screwsym example hybrid6
	$(VENV)/bin/screwsym example ur5

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(PY) -m ruff check screwsym derivations tests benchmarks
	$(PY) -m ruff format --check screwsym derivations tests benchmarks

# Lint, and regenerate into a temporary folder and diff against generated/.
check: lint
	$(PY) -m derivations.build --out generated --check

# Benchmarks (not timed tests): generated kernels vs LAPACK/SciPy routes, side by side.
bench: $(STAMP)
	$(PY) -m benchmarks.kernels

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis .ruff_cache *.egg-info
