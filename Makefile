# coevo: set-up, tests, demo and benchmark. Every target builds the venv first if needed.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LOCKED := $(VENV)/.locked
LOCK   := requirements.lock

.PHONY: install lock lock-check check typecheck test docs demo lint format bench mutation campaigns clean

install: $(STAMP)

# The venv from nothing, with exactly the versions of the lock (hashes checked; the locked pip
# first, which installs faster than the system's; less the setuptools venv brings, which nothing
# needs), again whenever the lock changes; then coevo itself, without dependencies and built by
# the locked hatchling, again whenever pyproject.toml changes (docs/development.md, Dependencies).
$(LOCKED): $(LOCK)
	$(PYTHON) -m venv --clear $(VENV)
	$(PYTHON) tools/lock.py --only pip > $(VENV)/pip.lock
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r $(VENV)/pip.lock
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(BIN)/python -m pip uninstall --quiet --yes setuptools
	touch $(LOCKED)

$(STAMP): $(LOCKED) pyproject.toml
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python tools/lock.py --installed
	touch $(STAMP)

# Compile the lock again from pyproject.toml (uv, from PyPI), after changing a dependency there;
# commit both files. The next make target installs what it locked.
lock: | $(BIN)/uv
	$(BIN)/python tools/lock.py

$(BIN)/uv:
	$(MAKE) --no-print-directory install

# One line and exit 1 when pyproject.toml's dependency lists are not the ones the lock was compiled
# from (no network: a hash in the lock's first line).
lock-check:
	@$(PYTHON) tools/lock.py --check

# What make test checks before the tests: the lock, ruff (lint and format) and mypy over coevo/.
check: lock-check lint typecheck

typecheck: $(STAMP)
	$(BIN)/mypy

test: check docs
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

# The docs' comparisons (docs/campaigns.md): both campaigns tuned and compared on their held-out
# seeds in CAMPAIGNS (resumable; about an hour on 2 cores), then their tables and figures copied
# into docs/, where the pages print them. Not part of make test or CI.
CAMPAIGNS ?= outputs/campaigns
campaigns: $(STAMP)
	for c in alternatives beyond; do \
	  $(BIN)/coevo tune campaign=$$c --out $(CAMPAIGNS) -q && \
	  $(BIN)/coevo compare campaign=$$c --out $(CAMPAIGNS) -q && \
	  mkdir -p docs/data/campaigns/$$c docs/figures/campaigns/$$c && \
	  cp $(CAMPAIGNS)/$$c/claims.csv $(CAMPAIGNS)/$$c/claims.tex $(CAMPAIGNS)/$$c/summary.csv \
	     $(CAMPAIGNS)/$$c/cost.csv $(CAMPAIGNS)/$$c/tuned.yaml docs/data/campaigns/$$c/ && \
	  cp $(CAMPAIGNS)/$$c/figures/tuned_*.png docs/figures/campaigns/$$c/ || exit 1; \
	done

clean:
	rm -rf $(VENV) dist build site .pytest_cache .ruff_cache mutants
