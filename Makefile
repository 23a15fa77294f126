# `make` sets up .venv and runs the main job; `make test` sets up and runs the tests.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: all setup tex generate pdf run test test-slow fuzz check lint bench docs clean

all: run

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e '.[all,test]'
	touch $(STAMP)

# A TeX engine for the reports and the LaTeX compile test: Debian's texlive packages
# (pdflatex, amsmath, booktabs, longtable, ...), installed when missing and apt-get works.
TEX_PACKAGES := texlive-latex-base texlive-latex-recommended
tex:
	@if ! command -v pdflatex >/dev/null 2>&1; then \
	  if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	    echo "installing a TeX engine ($(TEX_PACKAGES))"; \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(TEX_PACKAGES) >/dev/null \
	    || { apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(TEX_PACKAGES) >/dev/null; }; \
	  else echo "no pdflatex and no apt-get as root: install a TeX engine to build PDFs and run the LaTeX tests"; fi; \
	fi

setup: $(STAMP) tex

# Regenerate generated/ (kernels, LaTeX) from derivations/; deterministic.
generate: $(STAMP)
	$(PY) -m derivations.build --out generated

# PDFs of the generated derivations and example reports, into build/pdf.
pdf: setup
	$(PY) -m derivations.build --out generated --pdf build/pdf

# The main job: regenerate, build the PDFs, then analyse the built-in examples.
run: generate pdf
	$(VENV)/bin/screwsym --version
	$(VENV)/bin/screwsym example 3rps
	$(VENV)/bin/screwsym example hybrid6
	$(VENV)/bin/screwsym example ur5
	$(VENV)/bin/screwsym example 2r
	$(VENV)/bin/screwsym singularities ur5 --config 0.1 -1.2 0 -0.6 1.1 0.3
	@echo "PDFs of the derivations and example reports: build/pdf/"

# The test suite without the slow regeneration test (that is `make test-slow`, and `make check`),
# on every core (pytest-xdist; a file's tests stay together, in order, in one worker).
test: setup
	$(PY) -m pytest -q -m "not slow" -n auto --dist loadfile

test-slow: setup
	$(PY) -m pytest -q -m slow

# The long fuzz profile (tests/test_fuzz.py with SCREWSYM_FUZZ=long: 22,000 cases, fresh seeds).
fuzz: setup
	SCREWSYM_FUZZ=long $(PY) -m pytest -q -p no:cacheprovider tests/test_fuzz.py

lint: $(STAMP)
	$(PY) -m ruff check screwsym screwsym_runtime derivations tests benchmarks
	$(PY) -m ruff format --check screwsym screwsym_runtime derivations tests benchmarks
	$(PY) -m ruff check --select F generated

# Lint, and regenerate into a temporary folder and diff against generated/.
check: lint
	$(PY) -m derivations.build --out generated --check

# The documentation site (Sphinx: user's guide from the README, API reference), into build/docs;
# warnings are errors. Run `make pdf` first to have the derivation PDFs copied into the site.
docs: $(STAMP)
	$(PY) -m sphinx -b html -W --keep-going -q docs build/docs
	@echo "build/docs/index.html"

# Benchmarks (not timed tests): generated kernels vs LAPACK/SciPy routes, side by side.
bench: $(STAMP)
	$(PY) -m benchmarks.kernels
	$(PY) -m benchmarks.exact
	$(PY) -m benchmarks.sweeps
	$(PY) -m benchmarks.startup

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis .ruff_cache *.egg-info build
