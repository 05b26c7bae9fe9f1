# The SPT reproducibility book. `make test` and `make book` set themselves up on a fresh machine.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PROFILE ?= cpu
STAMP := $(VENV)/.installed

# Where PYTHONDONTWRITEBYTECODE is set (as on this project's machines) nothing caches bytecode, and every process
# (a test's subprocess, a sweep worker, a chapter's kernel) recompiled torch from source: about 2.5 CPU-seconds each.
# Here the first import compiles and caches it, for every process after it.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: test test-browser scores book book-html book-check execute bench clean-book help table1 protocol protocol-plan lab verify

help:
	@echo "make test            - create .venv if missing, install pinned requirements, run the tests"
	@echo "make book            - execute every chapter (PROFILE=$(PROFILE), reusing stored runs) and build _build/html"
	@echo "make book PROFILE=smoke  - re-execute everything small, in minutes"
	@echo "make bench           - print data-generation and training throughput"
	@echo "make table1          - train (or resume) the fifteen Table 1 runs of PROFILE, parents before fine-tunes"
	@echo "make protocol        - train (or resume) the claims' protocol sweeps in order, two runs at a time (many hours)"
	@echo "make protocol-plan   - print what each protocol sweep still has to train and the hours it takes (trains nothing)"
	@echo "make book-check      - execute the cpu book and compare every glued number with tests/data/glued-cpu.json"
	@echo "make verify          - re-score the headline cells from their committed checkpoints (minutes)"
	@echo "make lab             - open the chapters (book/src, MyST notebooks via jupytext) in JupyterLab"

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q --no-compile -r requirements.txt  # modules compile on first import (unexport above): faster install
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	$(PY) -m spt.kernel_quiet  # the book's kernel logs errors only: no TCP warnings or shutdown noise in the build log
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest tests --ignore=tests/browser --durations=8

execute: $(STAMP)
	$(PY) -m spt.book execute --profile $(PROFILE)

# One build folder per profile: the cpu book in _build/html, any other in _build/<profile>/_build/html.
BUILD_ARGS := $(if $(filter cpu,$(PROFILE)),,--path-output _build/$(PROFILE))
HTML_DIR := $(if $(filter cpu,$(PROFILE)),_build/html,_build/$(PROFILE)/_build/html)

book-html: $(STAMP)
	$(VENV)/bin/jupyter-book build . --builder html -W --keep-going $(BUILD_ARGS)
	@echo "the $(PROFILE) book: $(HTML_DIR)/index.html"

book: execute book-html

# The cpu book's numbers against the committed snapshot (a redesign must leave them alone; a new result updates the
# snapshot on purpose: `$(PY) -m spt.book_glue save tests/data/glued-cpu.json` after `make execute`).
book-check: $(STAMP)
	$(PY) -m spt.book execute --profile cpu
	$(PY) -m spt.book_glue check tests/data/glued-cpu.json

# The evaluation store behind the sanity rows and the re-scored reproduction checkpoints.
scores: $(STAMP)
	$(PY) -m spt scores --profile $(PROFILE)

bench: $(STAMP)
	$(PY) -m spt bench data
	$(PY) -m spt bench train
	$(PY) -m spt bench planners

# Re-score the headline cells' committed checkpoints on their regenerated test splits.
verify: $(STAMP)
	$(PY) -m spt verify

# Table 1: three planners x five settings, parents before the runs fine-tuned from them.
table1: $(STAMP)
	$(PY) -m spt table1 --profile $(PROFILE) --quiet

# The claims' protocol, in the order the verdicts need it (Claim 1 at nav M=15, Table 1, the mazes, the grid), one
# pool for all four (a later sweep fills a worker an earlier one leaves idle); every run checkpoints, so a stopped
# `make protocol` resumes where it stopped.
PROTOCOL_SWEEPS := protocol_nav15 protocol_table1 protocol_maze15 ablations_protocol
protocol: $(STAMP)
	$(PY) -m spt sweep --workers 2 --quiet $(PROTOCOL_SWEEPS:%=sweeps/%.yaml)

# What the protocol's sweeps still have to train, and how long that takes with two workers (trains nothing).
protocol-plan: $(STAMP)
	@$(PY) -m spt sweep --plan --workers 2 $(PROTOCOL_SWEEPS:%=sweeps/%.yaml) | grep -E '^sweeps/|runs finished'

# JupyterLab is not in requirements.txt (the book and CI do not need it); installed on first use.
lab: $(STAMP)
	$(PY) -m pip install -q jupyterlab==4.6.7
	cd book/src && ../../$(VENV)/bin/jupyter lab $$( [ "$$(id -u)" = 0 ] && echo --allow-root )

clean-book:
	rm -rf _build book/_executed

# The rendered book in a real headless Chromium (needs `make book` first and Debian's chromium).
test-browser: $(STAMP)
	SPT_REQUIRE_BOOK=1 SPT_BOOK_HTML=$(HTML_DIR) $(PY) -m pytest tests/browser
