# The documentation site: `make docs` builds it with --strict into site/ (not in git).
# docs/*.md are the pages as written (they read the same on a repository browser); the pages
# of every file kind, every command, the API reference, the results and the changelog are
# generated at build time by tools/docs_pages.py, from the JSON Schemas, the command line,
# the docstrings and docs/paper-results.json, so they cannot fall behind the code.
site_name: trust
site_description: Inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha)
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Getting started: index.md
  - The paper in the code: concepts.md
  - Bring your own robot:
      - The tutorial: tutorial.md
      - "Example: your components in the loop": source/examples/own_robot_loop.py.md
      - "Example: your operator model": source/examples/own_operator.py.md
      - "Example: your robot's logs": source/examples/logs_to_feedback.py.md
      - "Example: explaining your agent": source/examples/explain_adaptations.py.md
      - "Notebook: the paper's figures": source/notebooks/paper_figures.py.md
  - Guides:
      - The model and its decisions: model.md
      - The simulator: simulator.md
      - The evaluation: evaluation.md
      - The preregistration: preregistration.md
      - Trust estimators compared: estimators.md
      - The user study: study.md
      - File formats: formats.md
      - The library: api.md
      - Working on trust: development.md
  - Reference:
      - File kinds: reference/files.md
      - Commands: reference/commands.md
      - API: reference/api.md
      - Results: reference/results.md
  - Changelog: changelog.md

# Every broken link is a warning, and --strict makes a warning fail the build.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

not_in_nav: |
  /study/*
  /source/*

hooks:
  - tools/docs_hooks.py

plugins:
  - search
  - gen-files:
      scripts:
        - tools/docs_pages.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
