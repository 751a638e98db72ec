# make demo   — create .venv, install, run the main job (the quick evaluation) on the shipped defaults
# make test   — create .venv if needed, install with test extras, run the whole suite
# make test-quick — the same without the tests marked slow (install, Dask, signals, portability)
# make bench  — print the speed figures and write bench.json
# make lint   — ruff
# make docs   — build the documentation site into site/ (mkdocs --strict; the docs extra)
# make casebases — regenerate every shipped case base (byte-identical; see each file's header)
# make budget  — the learning-budget bases: learned feedback from 100- and 400-case campaigns
# make reproduce — run the full paper protocol afresh into build/reproduce (minutes), print its
#                  wall time and compare its results.json with docs/paper-results.json number
#                  for number (exit 0 when equal, 1 when not)

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
# An install stamp per extra, redone when pyproject.toml changes.
INSTALLED := $(VENV)/.installed
INSTALLED_TEST := $(VENV)/.installed-test
INSTALLED_DOCS := $(VENV)/.installed-docs

.PHONY: demo test test-quick bench lint docs docs-serve install-docs casebases budget reproduce clean

# The installer: uv (from PyPI), which installs the project and its dependencies in about 12 s
# where pip takes about 35 s (a fresh venv, measured: docs/development.md), or pip where uv
# cannot be had or cannot install (uv reaches PyPI only, not an index that only pip is set up
# for). $(call install,ARGS) installs ARGS into the venv. Like pip, uv is asked to compile the
# modules' bytecode at install: where PYTHONDONTWRITEBYTECODE is set (as on this machine kind)
# Python writes none itself, and every process would compile each module it imports again.
#
# pip shows a build backend's warnings even under --quiet, and setuptools ends every editable
# install of a package-dir layout like ours (scenarios/ installed as trustcli/shipped/…) with an
# informational "Editable installation." box (setuptools.warnings.InformationOnly: folders of
# the working directory named like the package may shadow it; here that folder is the package
# itself). That notice alone is filtered; any other warning still shows. uv's --quiet shows no
# build output.
$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	-$(BIN)/python -m pip install --quiet uv

# Each also brings the venv's pip up to date (the tests build a wheel with it).
pip_install = $(BIN)/python -m pip install --quiet --upgrade pip \
	&& PYTHONWARNINGS='ignore:Editable installation' $(BIN)/python -m pip install --quiet $(1)
install = echo "installing $(1) into $(VENV)"; \
	if [ -x $(BIN)/uv ]; then $(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python \
	--upgrade-package pip pip $(1) \
	|| { echo "uv could not install; pip installs instead"; $(call pip_install,$(1)); }; \
	else $(call pip_install,$(1)); fi

$(INSTALLED): pyproject.toml | $(BIN)/python
	@$(call install,-e .)
	touch $@

$(INSTALLED_TEST): pyproject.toml | $(BIN)/python
	@$(call install,-e '.[test]')
	touch $@ $(INSTALLED)

$(INSTALLED_DOCS): pyproject.toml | $(BIN)/python
	@$(call install,-e '.[docs]')
	touch $@ $(INSTALLED)

demo: $(INSTALLED)
	$(BIN)/trust evaluate scenarios/quick.yaml --out evaluation-quick

test: $(INSTALLED_TEST)
	$(BIN)/python -m pytest -n auto

test-quick: $(INSTALLED_TEST)
	$(BIN)/python -m pytest -n auto -m "not slow"

bench: $(INSTALLED)
	$(BIN)/python bench/bench.py

# The documentation site (mkdocs.yml): docs/*.md, with the pages of every file kind, every
# command and the API reference generated at build time (tools/docs_pages.py), into site/.
# --strict: a broken link, a missing page or a public name without a docstring fails the build.
# (Material's plugins print a banner about MkDocs 2 on every build; the variables quiet it.)
MKDOCS := NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true $(BIN)/mkdocs

docs: $(INSTALLED_DOCS)
	$(MKDOCS) build --strict --site-dir site

# The docs extra alone (CI installs it before `make test`, so that the site's build and the
# notebook's run are tested rather than skipped).
install-docs: $(INSTALLED_DOCS)

docs-serve: $(INSTALLED_DOCS)
	$(MKDOCS) serve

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

# The full protocol of docs/evaluation.md, run afresh (the folder is removed first, so nothing
# of an earlier run is reused), then compared with the results.json kept from the documented run
# (tools/compare_results.py: package versions are noted, not compared; keys the reference lacks,
# such as a variant added since, are listed as new keys apart from the differences).
REPRODUCE_WORKERS ?= 2
REPRODUCE_OUT := build/reproduce

reproduce: $(INSTALLED)
	rm -rf $(REPRODUCE_OUT)
	mkdir -p build
	$(BIN)/trust evaluate scenarios/paper.yaml --workers $(REPRODUCE_WORKERS) --out $(REPRODUCE_OUT)
	@$(BIN)/python -c 'import json, sys; t = json.load(open(sys.argv[1])); \
		print("wall time: %s s, %s trials/s, workers: %s (%s)" \
		% (t["wall_s"], t["trials_per_s"], t["workers"], sys.argv[1]))' $(REPRODUCE_OUT)/timing.json
	$(BIN)/python tools/compare_results.py $(REPRODUCE_OUT)/results.json docs/paper-results.json

clean:
	rm -rf $(VENV) build site *.egg-info .pytest_cache .ruff_cache .hypothesis bench.json
