# coevo: set-up, tests, demo and benchmark. Every target builds the venv first if needed.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install test docs demo lint format bench mutation clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

test: docs
	$(BIN)/python -m pytest -q

# The docs site into site/, strictly: every link, anchor and cross-reference must resolve.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet --site-dir site

# A real, small sweep of the four cases (5 seeds, paper-size runs), then the figures, in demo/
# (its own tree, git-ignored: never mixed with your runs in outputs/).
demo: $(STAMP)
	$(BIN)/coevo sweep seeds=0-4 --out demo
	$(BIN)/coevo plot demo

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# Mutation testing with mutmut (docs/mutation.md); slow, so not part of `make test` or CI. One
# child process (the machine is shared); MUTANTS narrows the run, e.g. MUTANTS='coevo.evolution*'.
MUTANTS ?=
mutation: $(STAMP)
	$(BIN)/mutmut run --max-children 1 $(MUTANTS)
	$(BIN)/mutmut results

bench: $(STAMP)
	$(BIN)/coevo bench

clean:
	rm -rf $(VENV) dist build site .pytest_cache .ruff_cache mutants
