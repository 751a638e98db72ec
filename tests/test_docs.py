"""The documentation site builds with --strict and holds every generated page; what it is
built from (the generator, the link hook) fails where it should; the packaging files agree."""

from __future__ import annotations

import importlib.util
import logging
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

import trustcli
from tests.conftest import ROOT

QUIET = {"NO_MKDOCS_2_WARNING": "1", "DISABLE_MKDOCS_2_WARNING": "true"}


def build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
        capture_output=True, text=True, cwd=ROOT, env={**os.environ, **QUIET},
        timeout=900,  # a bound for a hang, not a measure
    )  # fmt: skip


@pytest.mark.slow
def test_the_site_builds_strictly_with_every_generated_page(tmp_path):
    pytest.importorskip("mkdocs", reason="the docs extra is not installed (make docs installs it)")
    done = build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert done.returncode == 0, done.stderr
    site = tmp_path / "site"
    files = (site / "reference" / "files" / "index.html").read_text()
    from trustcli.files import KINDS

    for kind in KINDS:
        assert f'id="{kind}"' in files, kind
    commands = (site / "reference" / "commands" / "index.html").read_text()
    for name in ("explain", "simulate", "adapt", "learn-feedback", "evaluate", "schema", "init",
                 "study pilot"):  # fmt: skip
        assert f"trust {name}" in commands, name
    api = (site / "reference" / "api" / "index.html").read_text()
    for name in trustcli.__all__:
        if name != "__version__":
            assert f'id="{trustcli._HOMES[name]}.{name}"' in api, name
    assert (site / "index.html").is_file()
    for page in ("concepts", "tutorial", "model", "simulator", "evaluation", "study",
                 "formats", "api", "changelog", "reference/results"):  # fmt: skip
        assert (site / page / "index.html").is_file(), page
    tutorial = (site / "tutorial" / "index.html").read_text()
    assert 'href="../source/examples/own_robot_loop.py/"' in tutorial  # the hook's doing


@pytest.mark.slow
def test_a_broken_link_fails_the_build(tmp_path):
    pytest.importorskip("mkdocs", reason="the docs extra is not installed (make docs installs it)")
    docs = tmp_path / "docs"
    shutil.copytree(ROOT / "docs", docs)
    with (docs / "concepts.md").open("a") as page:
        page.write("\nSee [the missing page](no-such-page.md).\n")
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    config["docs_dir"] = str(docs)
    config["hooks"] = [str(ROOT / "tools" / "docs_hooks.py")]
    config["plugins"][1]["gen-files"]["scripts"] = [str(ROOT / "tools" / "docs_pages.py")]
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump(config, allow_unicode=True))
    done = build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert done.returncode == 1
    assert "'no-such-page.md', but the target is not found" in done.stderr


def _pages_module(monkeypatch, tmp_path):
    """tools/docs_pages.py, writing its pages into `tmp_path` instead of a build."""
    pytest.importorskip("mkdocs_gen_files", reason="the docs extra is not installed")
    spec = importlib.util.spec_from_file_location("docs_pages", ROOT / "tools" / "docs_pages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    class Files:
        @staticmethod
        def open(name, mode="w"):
            (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
            return open(tmp_path / name, mode, encoding="utf-8")

    monkeypatch.setattr(module, "mkdocs_gen_files", Files)
    return module


def test_a_public_name_without_a_docstring_is_a_warning_strict_fails_on(
    monkeypatch, tmp_path, caplog
):
    pages = _pages_module(monkeypatch, tmp_path)

    def find_explanation(*args):  # undocumented on purpose
        return None

    monkeypatch.setattr(trustcli, "find_explanation", find_explanation)
    with caplog.at_level(logging.WARNING, logger="mkdocs"):
        pages.api_page()
    warned = [r for r in caplog.records if r.name.startswith("mkdocs.")]
    assert [r.getMessage() for r in warned] == ["trustcli.find_explanation has no docstring"]
    assert "::: trustcli.core.explanation.find_explanation" in (
        tmp_path / "reference" / "api.md"
    ).read_text()


def test_every_file_kind_page_lists_each_field_of_its_schema(monkeypatch, tmp_path):
    pages = _pages_module(monkeypatch, tmp_path)
    pages.files_page()
    text = (tmp_path / "reference" / "files.md").read_text()
    from trustcli.files import KINDS

    for kind, model in KINDS.items():
        section = text.split(f"## `{kind}`\n", 1)[1].split("\n## `", 1)[0]
        for field in model.model_json_schema(by_alias=True).get("properties", {}):
            assert f"| `{field}` |" in section, (kind, field)
    assert "\\\\|" not in text  # a type's alternatives stay inside their cell


def test_the_link_hook_points_repository_links_at_their_pages():
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "tools" / "docs_hooks.py")
    hooks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hooks)
    hooks._pages.update({"source/examples/own_operator.py.md", "changelog.md"})

    class Page:
        class file:
            src_uri = "reference/results.md"

    text = "[a](../../examples/own_operator.py#L3) [b](../../CHANGELOG.md) [c](../../tools/x.py)"
    assert hooks.on_page_markdown(text, Page, None, None) == (
        "[a](../source/examples/own_operator.py.md) [b](../changelog.md) [c](../../tools/x.py)"
    )


# ---- packaging -------------------------------------------------------------------------------


def test_one_version_everywhere_and_a_changelog_entry_for_it():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert trustcli.__version__ == version
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert str(citation["version"]) == version
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert re.search(rf"^## \[{re.escape(version)}\] - \d{{4}}-\d{{2}}-\d{{2}}$", changelog, re.M)
    assert "## [Unreleased]" in changelog


def test_the_license_is_the_one_pyproject_declares():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n") and "the trust authors" in text
    assert yaml.safe_load((ROOT / "CITATION.cff").read_text())["license"] == "MIT"


def test_the_citation_names_the_paper_it_implements():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["type"] == "software"
    (paper,) = citation["references"]
    assert paper["title"] == "Incorporating Transparency During Trust-Guided Behavior Adaptation"
    assert [a["family-names"] for a in paper["authors"]] == ["Floyd", "Aha"]
    assert paper["year"] == 2016


def test_model_md_gives_the_shipped_learned_base_as_it_is():
    """docs/model.md's figures of casebases/learned-feedback.yaml: the feedback given (its
    header), the counts and the relationships (its body)."""
    from trustcli.files import load_feedback_base, load_scenario

    path = ROOT / "casebases" / "learned-feedback.yaml"
    header = re.search(r"from ([\d,]+) pieces of feedback", path.read_text())
    given = int(header[1].replace(",", ""))
    base = load_feedback_base(path, load_scenario(ROOT / "scenarios" / "patrol.yaml"))
    counted = sum(fr.count for fr in base)
    said = " ".join((ROOT / "docs" / "model.md").read_text().split())
    assert (
        f"{given:,} pieces of feedback given and {counted:,} counted, in {len(base):,} feedback"
        " relationships" in said
    )
