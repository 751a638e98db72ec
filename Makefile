# make demo   — create .venv, install, run the main job (the quick evaluation) on the shipped defaults
# make test   — create .venv if needed, install with test extras, run the whole suite
# make bench  — print the speed figures and write bench.json
# make lint   — ruff
# make casebases — regenerate every shipped case base (byte-identical; see each file's header)

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
# An install stamp per extra, redone when pyproject.toml changes.
INSTALLED := $(VENV)/.installed
INSTALLED_TEST := $(VENV)/.installed-test

.PHONY: demo test bench lint casebases clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(INSTALLED): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(INSTALLED_TEST): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(INSTALLED)

demo: $(INSTALLED)
	$(BIN)/trust evaluate scenarios/quick.yaml --out evaluation-quick

test: $(INSTALLED_TEST)
	$(BIN)/python -m pytest

bench: $(INSTALLED)
	$(BIN)/python bench/bench.py

lint: $(INSTALLED_TEST)
	$(BIN)/ruff check trustcli tests bench tools

# The seed of the Patrol Random campaign, whose sessions also teach the learned feedback base.
CASEBASE_SEED := 2015

casebases: $(INSTALLED)
	$(BIN)/python tools/author_expert.py casebases/expert-feedback.yaml \
		casebases/rule-of-thumb-feedback.yaml
	mkdir -p build
	$(BIN)/trust adapt --learn --operator speed-focused,detection-focused --cases 25 \
		--seed $(CASEBASE_SEED) --feedback-rate 1.0 \
		--out casebases/patrol-random.yaml --log build/patrol-random-sessions.jsonl
	$(BIN)/trust learn-feedback build/patrol-random-sessions.jsonl \
		--out casebases/learned-feedback.yaml

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .hypothesis bench.json
