"""`trust evaluate` never writes over, or removes, a file its experiment reads."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from tests.conftest import ROOT, refused


def experiment(**changes) -> dict:
    spec = yaml.safe_load((ROOT / "scenarios" / "quick.yaml").read_text())
    spec.update(
        {
            "scenario": str(ROOT / "scenarios" / "patrol.yaml"),
            "case_base": str(ROOT / "casebases" / "patrol-random.yaml"),
            "feedback_bases": {
                name: str(ROOT / "casebases" / Path(base).name)
                for name, base in spec["feedback_bases"].items()
            },
            **changes,
        }
    )
    return spec


def test_an_experiment_saved_as_its_own_results_is_refused(capsys, tmp_path):
    out = tmp_path / "Y"
    out.mkdir()
    path = out / "results.json"
    path.write_text(json.dumps(experiment()))
    before = path.read_bytes()
    assert "would replace the input" in refused(capsys, "evaluate", path, "--out", out)
    assert path.read_bytes() == before and sorted(p.name for p in out.iterdir()) == [path.name]


def test_a_case_base_saved_as_the_runs_timing_is_refused(capsys, tmp_path):
    out = tmp_path / "X"
    out.mkdir()
    base = out / "timing.json"
    base.write_text(json.dumps(yaml.safe_load((ROOT / "casebases/patrol-random.yaml").read_text())))
    before = base.read_bytes()
    path = tmp_path / "e.json"
    path.write_text(json.dumps(experiment(case_base=str(base))))
    assert "would replace the input" in refused(capsys, "evaluate", path, "--out", out)
    assert base.read_bytes() == before


def test_a_base_kept_among_the_repetitions_is_refused(capsys, tmp_path):
    out = tmp_path / "Z"
    (out / "repetitions").mkdir(parents=True)
    base = out / "repetitions" / "repetition-000.json"
    base.write_text(json.dumps(yaml.safe_load((ROOT / "casebases/patrol-random.yaml").read_text())))
    path = tmp_path / "e.json"
    path.write_text(json.dumps(experiment(case_base=str(base))))
    assert "which a run may remove" in refused(capsys, "evaluate", path, "--out", out)
    assert base.exists()


def test_a_files_own_code_runs_only_with_allow_code(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "evil.py").write_text(
        "from pathlib import Path\nPath('ran').write_text('yes')\nraise RuntimeError('ran')\n"
    )
    path = tmp_path / "e.json"
    path.write_text(json.dumps(experiment(selectors=["highest-count", "evil:f"])))
    err = refused(capsys, "evaluate", path, "--out", tmp_path / "out")
    assert "selectors[1]" in err and "evil:f" in err and "--allow-code" in err
    assert not (tmp_path / "ran").exists()
    err = refused(capsys, "--allow-code", "evaluate", path, "--out", tmp_path / "out")
    assert "cannot import the selector 'evil:f' (RuntimeError: ran)" in err
    assert (tmp_path / "ran").exists()


def test_an_input_linked_as_a_figure_of_another_format_is_refused(capsys, tmp_path):
    # A run removes an earlier run's figures in every format when its results change, so a
    # case base that OUT/fig1.svg is a hard link of is refused even when the run draws PNG.
    out = tmp_path / "F"
    out.mkdir()
    base = tmp_path / "base.json"
    base.write_text(json.dumps(yaml.safe_load((ROOT / "casebases/patrol-random.yaml").read_text())))
    (out / "fig1.svg").hardlink_to(base)
    path = tmp_path / "e.json"
    path.write_text(json.dumps(experiment(case_base=str(base))))
    assert "would replace the input" in refused(capsys, "evaluate", path, "--out", out)
    assert (out / "fig1.svg").exists() and sorted(p.name for p in out.iterdir()) == ["fig1.svg"]


def test_an_output_that_cannot_be_written_is_refused_before_any_trial(capsys, tmp_path):
    # A FIFO where results.json goes: refused at once (it was refused only after every
    # trial had run), and nothing in OUT changes, the earlier figure included.
    import os

    out = tmp_path / "O"
    out.mkdir()
    os.mkfifo(out / "results.json")
    (out / "fig1.png").write_text("drawn earlier")
    path = tmp_path / "e.json"
    path.write_text(json.dumps(experiment()))
    err = refused(capsys, "evaluate", path, "--out", out)
    assert "results.json: cannot be written: not a regular file" in err
    assert sorted(p.name for p in out.iterdir()) == ["fig1.png", "results.json"]
