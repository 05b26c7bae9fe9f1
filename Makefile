# The SPT reproducibility book. `make test` and `make book` set themselves up on a fresh machine.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PROFILE ?= cpu
STAMP := $(VENV)/.installed

.PHONY: test test-browser scores book book-html execute bench clean-book help table1

help:
	@echo "make test            - create .venv if missing, install pinned requirements, run the tests"
	@echo "make book            - execute every chapter (PROFILE=$(PROFILE), reusing stored runs) and build _build/html"
	@echo "make book PROFILE=smoke  - re-execute everything small, in minutes"
	@echo "make bench           - print data-generation and training throughput"
	@echo "make table1          - train (or resume) the fifteen Table 1 runs of PROFILE, parents before fine-tunes"

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.txt
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest tests --ignore=tests/browser

execute: $(STAMP)
	$(PY) -m spt.book execute --profile $(PROFILE)

book-html: $(STAMP)
	$(VENV)/bin/jupyter-book build . --builder html -W --keep-going

book: execute book-html

# The evaluation store behind the sanity rows and the re-scored reproduction checkpoints.
SETTINGS := nav:15 nav:30 nav:50 manip:18 manip:36
PEER := ../shared/peer
scores: $(STAMP)
	for s in $(SETTINGS); do for m in oracle euclidean manhattan; do \
	  $(PY) -m spt score --model $$m --task $${s%%:*} --map-size $${s##*:} --profile $(PROFILE) || exit 1; done; done
	for c in nav:15:dspt15 nav:30:dspt30 manip:18:dspt18; do t=$${c%%:*}; r=$${c#*:}; \
	  if [ -f $(PEER)/$${r#*:}.ckpt ]; then $(PY) -m spt score --model repro:$(PEER)/$${r#*:}.ckpt --task $$t --map-size $${r%%:*} --profile $(PROFILE) || exit 1; \
	  else echo "skipping $${r#*:}: $(PEER)/$${r#*:}.ckpt not present"; fi; done

bench: $(STAMP)
	$(PY) -m spt bench data
	$(PY) -m spt bench train
	$(PY) -m spt bench planners

# Table 1: three planners x five settings. Order matters at the cpu profile: a fine-tuned cell
# (nav M=50, manip M=36, SPT and GPPN nav M=30, SPT manip M=18) starts from an earlier run. About four hours on 2 cores.
MODELS := spt vin gppn
table1: $(STAMP)
	for m in $(MODELS); do for s in $(SETTINGS); do \
	  $(PY) -m spt train --model $$m --task $${s%%:*} --map-size $${s##*:} --profile $(PROFILE) --quiet || exit 1; done; done

clean-book:
	rm -rf _build book/_executed

# The rendered book in a real headless Chromium (needs `make book` first and Debian's chromium).
test-browser: $(STAMP)
	SPT_REQUIRE_BOOK=1 $(PY) -m pytest tests/browser
