# make demo   — create .venv, install, run the main job (the quick evaluation) on the shipped defaults
# make test   — create .venv if needed, install with test extras, run the whole suite
# make bench  — print the speed figures and write bench.json
# make lint   — ruff
# make casebases — regenerate every shipped case base (byte-identical; see each file's header)
# make budget  — the learning-budget bases: learned feedback from 100- and 400-case campaigns

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
# An install stamp per extra, redone when pyproject.toml changes.
INSTALLED := $(VENV)/.installed
INSTALLED_TEST := $(VENV)/.installed-test

.PHONY: demo test bench lint casebases budget clean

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
	$(BIN)/python -m pytest -n auto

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
	$(BIN)/python tools/feedback_cases.py build/patrol-random-sessions.jsonl \
		casebases/patrol-random-feedback.jsonl

# The learning-budget curve (docs/evaluation.md): feedback learned from trust-guided campaigns
# of 100 and 400 cases, as the Patrol Random base's 25, with seeds of their own (disjoint from
# every evaluation seed). Their session logs stay in build/; the bases are small and shipped.
BUDGET_SEEDS := 100:2100 400:2400

budget: $(INSTALLED)
	mkdir -p build
	for pair in $(BUDGET_SEEDS); do \
		cases=$${pair%%:*}; seed=$${pair##*:}; \
		$(BIN)/trust adapt --learn --operator speed-focused,detection-focused --cases $$cases \
			--seed $$seed --feedback-rate 1.0 --out build/campaign-$$cases.yaml \
			--log build/campaign-$$cases-sessions.jsonl --json > /dev/null || exit 1; \
		$(BIN)/trust learn-feedback build/campaign-$$cases-sessions.jsonl \
			--out casebases/learned-feedback-$$cases.yaml --json > /dev/null || exit 1; \
	done

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .hypothesis bench.json
