# `make` sets up .venv and runs the main job; `make test` sets up and runs the tests.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: all setup run test check lint clean

all: run

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

# The main job: analyse the built-in examples.
run: $(STAMP)
	$(VENV)/bin/screwsym --version
	$(VENV)/bin/screwsym example 3rps
	$(VENV)/bin/screwsym example hybrid6
	$(VENV)/bin/screwsym example ur5

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(PY) -m ruff check screwsym tests
	$(PY) -m ruff format --check screwsym tests

check: lint

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis .ruff_cache *.egg-info
