"""--resume reuses a repetition only when the code that made it, and its content, are current."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import ROOT
from trustcli import provenance
from trustcli.cli import main

EXPERIMENT = f"""kind: experiment
schema_version: 1
name: small
scenario: {ROOT}/scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
case_base: {ROOT}/casebases/patrol-random.yaml
feedback_bases:
  expert: {ROOT}/casebases/expert-feedback.yaml
selectors: [highest-count]
trials: 4
repetitions: 2
seed: 4
"""


def evaluate(capsys, path: Path, out: Path, *extra: str) -> str:
    with pytest.raises(SystemExit) as done:
        main(["evaluate", str(path), "--out", str(out), "-w", "1", "--format", "none", "--json",
              *extra])  # fmt: skip
    captured = capsys.readouterr()
    assert done.value.code == 0, captured.err
    return captured.err


@pytest.fixture
def run(kernels, tmp_path, capsys):
    path = tmp_path / "small.yaml"
    path.write_text(EXPERIMENT)
    out = tmp_path / "run"
    evaluate(capsys, path, out)
    return path, out


def test_a_repetition_made_by_other_code_is_recomputed(run, capsys, monkeypatch):
    path, out = run
    before = (out / "results.json").read_bytes()
    assert "2 of 2 repetitions reused" in evaluate(capsys, path, out, "--resume")
    monkeypatch.setattr(provenance, "code_digest", lambda: "0" * 64)  # as if edited
    said = evaluate(capsys, path, out, "--resume")
    assert "0 of 2 repetitions reused" in said and "the code" in said, said
    assert said.count("\n") <= 2  # the reason in the one --resume line (and the compile note)
    assert (out / "results.json").read_bytes() == before


def test_a_hand_edited_repetition_is_recomputed(run, capsys):
    path, out = run
    before = (out / "results.json").read_bytes()
    saved_path = out / "repetitions" / "repetition-001.json"
    saved = json.loads(saved_path.read_text())
    scored = next(t for t in saved["trials"] if "scores" in t)
    score = next(iter(scored["scores"].values()))
    score["most_common"] = not score["most_common"]  # still valid JSON, still a repetition
    saved_path.write_text(json.dumps(saved))
    said = evaluate(capsys, path, out, "--resume")
    assert "1 of 2 repetitions reused" in said and "checksum" in said, said
    assert (out / "results.json").read_bytes() == before


def test_a_repetition_of_another_file_format_is_recomputed(run, capsys):
    """A repetition file of another schema (1: its checksum read the trials' canonical JSON)
    is not reused, and the one line says why."""
    path, out = run
    before = (out / "results.json").read_bytes()
    saved_path = out / "repetitions" / "repetition-000.json"
    text = saved_path.read_text()
    saved_path.write_text(text.replace('"schema_version": 2', '"schema_version": 1'))
    said = evaluate(capsys, path, out, "--resume")
    assert "1 of 2 repetitions reused" in said and "file format" in said, said
    assert (out / "results.json").read_bytes() == before


def test_the_source_digest_follows_every_byte_of_the_source(tmp_path):
    copy = tmp_path / "trustcli"
    shutil.copytree(ROOT / "trustcli", copy, ignore=shutil.ignore_patterns("__pycache__"))
    first = provenance.source_digest(copy)
    assert first == provenance.source_digest(ROOT / "trustcli")
    motion = copy / "sim" / "motion.py"
    motion.write_text(motion.read_text() + "\n# an edit\n")
    provenance.source_digest.cache_clear()
    assert provenance.source_digest(copy) != first


def test_a_full_disk_names_the_file_what_was_saved_and_how_to_go_on(
    kernels, tmp_path, capsys, monkeypatch
):
    import errno
    import os

    from trustcli.files import write

    path = tmp_path / "small.yaml"
    path.write_text(EXPERIMENT)
    out = tmp_path / "run"
    calls = []
    real = os.fsync

    def fsync(fd):  # the second repetition file finds the disk full
        calls.append(fd)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd)

    monkeypatch.setattr(write.os, "fsync", fsync)
    with pytest.raises(SystemExit) as done:
        main(["evaluate", str(path), "--out", str(out), "--workers", "1", "--json"])
    err = capsys.readouterr().err.splitlines()[-1]
    assert done.value.code == 1
    assert "repetition-001.json: cannot be written (No space left on device)" in err, err
    assert "1 of 2 repetitions are saved" in err and "--resume" in err
    assert sorted(p.name for p in (out / "repetitions").iterdir()) == ["repetition-000.json"]
    monkeypatch.setattr(write.os, "fsync", real)
    said = evaluate(capsys, path, out, "--resume")
    assert "1 of 2 repetitions reused" in said


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(), inner, max_size=4),
    max_leaves=12,
)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.dictionaries(st.text(), _JSON, max_size=5), max_size=4))
def test_a_repetition_written_from_its_trials_texts_is_json_dumps_of_the_whole(trials):
    """`save_repetition_texts` joins each trial's text (`trial_text`, made by the worker) into
    the file `json.dumps` would write of the whole document, with the checksum of its trials
    as written; read back, the trials give that checksum again (`_checksum`): whatever they
    hold (non-ASCII text, NaN, −0.0, nested values, none at all)."""
    import hashlib
    import tempfile
    from types import SimpleNamespace

    from trustcli.evaluation import resume

    experiment = SimpleNamespace()
    provenance_ = {"experiment": "e", "inputs": {"a": "ü"}, "seed": 3}
    with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
        patch.setattr(resume, "_provenance", lambda _: provenance_)
        texts = [resume.trial_text(t) for t in trials]
        resume.save_repetition_texts(Path(folder), experiment, 2, texts)
        written = resume.repetition_file(Path(folder), 2).read_text()
    checksum = hashlib.sha256(json.dumps(trials).encode()).hexdigest()
    whole = {"kind": "evaluation-repetition", "schema_version": 2, **provenance_,
             "repetition": 2, "checksum": checksum, "trials": trials}  # fmt: skip
    assert written == json.dumps(whole) + "\n"
    assert resume._checksum(json.loads(written)["trials"]) == checksum
