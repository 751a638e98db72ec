"""The repetitions saved in an evaluation's folder: each written as soon as its last trial is
in, with what its trials were computed from, and reused by --resume only when that is the same."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from trustcli.errors import InputError
from trustcli.evaluation.experiment import Experiment
from trustcli.files.opener import read_bytes
from trustcli.files.write import write_bytes_atomic

#: The repetition file's schema: 2 since its checksum reads the trials as the file holds them
#: (in 1 it read their canonical JSON, keys sorted and no spaces).
SCHEMA_VERSION = 2


def repetition_file(folder: Path, r: int) -> Path:
    return folder / f"repetition-{r:03d}.json"


def _provenance(experiment: Experiment) -> dict[str, Any]:
    """What a repetition's trials depend on, recorded in its file and checked on --resume:
    the experiment as run, every file it reads, and the code (the package's source and its
    dependencies' versions: `provenance.code_digest`)."""
    from trustcli import __version__
    from trustcli.provenance import code_digest

    return {
        "experiment": experiment.digest,
        "inputs": dict(sorted(experiment.inputs.items())),
        "trustcli": __version__,
        "code": code_digest(),
        "seed": experiment.seed,
        "trials_per_repetition": experiment.trials,
    }


def trial_text(trial: dict[str, Any]) -> str:
    """A trial as its repetition file holds it (JSON as `json.dumps` writes it): made by the
    worker that ran the trial, so that the parent only joins them when the repetition's last
    trial is in."""
    return json.dumps(trial)


def _trials_text(texts: list[str]) -> bytes:
    """The repetition file's "trials" list from its trials' texts, in trial order: the same
    text as `json.dumps` of the list, UTF-8 encoded (as `json.dumps` writes it, ASCII)."""
    return ("[" + ", ".join(texts) + "]").encode()


def _checksum_of(trials_text: bytes) -> str:
    """SHA-256 of the trials as the file holds them (its "trials" list as `json.dumps` writes
    it): a hand edit that keeps the file valid JSON still changes it."""
    return hashlib.sha256(trials_text).hexdigest()


def _checksum(trials: list) -> str:
    """`_checksum_of` trials read back from a file: `json.dumps` writes again exactly the
    text it read (floats in their shortest round-trip form, keys in their order)."""
    return _checksum_of(json.dumps(trials).encode())


def _reusable(path: Path, experiment: Experiment, r: int) -> tuple[list | None, str]:
    """(the trials saved in `path`, "") when they were computed from exactly these inputs,
    else (None, why not)."""
    try:  # read as every input is: a FIFO or a /proc file in its place is refused, not waited on
        saved = json.loads(read_bytes(path).decode("utf-8"))
    except InputError as error:
        return None, f"unreadable ({error.problem})"
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        return None, f"unreadable or truncated ({type(error).__name__})"
    if not isinstance(saved, dict) or saved.get("kind") != "evaluation-repetition":
        return None, "not a repetition file"
    if saved.get("schema_version") != SCHEMA_VERSION:
        return None, "its file format changed"
    expected = _provenance(experiment)
    for key, label in (
        ("trustcli", "the package version"),
        ("code", "the code (trustcli's source or a dependency's version)"),
        ("seed", "the seed"),
        ("trials_per_repetition", "the number of trials"),
    ):
        if saved.get(key) != expected[key]:
            return None, f"{label} changed"
    inputs = saved.get("inputs")
    if isinstance(inputs, dict):
        # the experiment file's own bytes are recorded, not compared: its fields are, below
        changed = sorted(
            k
            for k in set(inputs) | set(expected["inputs"])
            if k != "experiment" and inputs.get(k) != expected["inputs"].get(k)
        )
        if changed:
            return None, f"the file of {', '.join(changed)} changed"
    if saved.get("experiment") != experiment.digest:
        return None, "the experiment's settings changed"
    trials = saved.get("trials")
    if (
        saved.get("repetition") != r
        or not isinstance(trials, list)
        or len(trials) != experiment.trials
        or [t.get("trial") if isinstance(t, dict) else None for t in trials]
        != list(range(experiment.trials))
    ):
        return None, "its trials are incomplete"
    if saved.get("checksum") != _checksum(trials):
        return None, "its content does not match its checksum (edited by hand?)"
    return trials, ""


def prepare_folder(
    folder: Path, experiment: Experiment, resume: bool, note: Callable[[str], None]
) -> dict[int, list]:
    """The repetitions to keep from `folder`; every other repetition file is removed, so the
    folder never holds a file that is not part of this run's result."""
    done: dict[int, list] = {}
    why: dict[str, list[int]] = {}
    for path in sorted(folder.glob("repetition-*.json")):
        stem = path.stem.removeprefix("repetition-")
        r = int(stem) if stem.isdigit() else -1
        if resume and 0 <= r < experiment.repetitions:
            trials, reason = _reusable(path, experiment, r)
            if trials is not None:
                done[r] = trials
                continue
            if "unreadable" in reason:
                note(f"{path}: {reason}: recomputed")
            why.setdefault(reason, []).append(r)
        path.unlink()
    if resume:
        recompute = experiment.repetitions - len(done)
        reasons = "; ".join(
            f"{', '.join(map(str, rs))}: {reason}" for reason, rs in sorted(why.items())
        )
        note(
            f"--resume: {len(done)} of {experiment.repetitions} repetitions reused,"
            f" {recompute} to compute" + (f" (recomputed {reasons})" if reasons else "")
        )
    return done


def save_repetition_texts(folder: Path, experiment: Experiment, r: int, texts: list[str]) -> None:
    """Write repetition `r` from each of its trials' text (`trial_text`), in trial order, with
    what they were computed from: the same bytes as `json.dumps` of the whole file, whose
    "trials" list is the last field."""
    trials_text = _trials_text(texts)
    head = json.dumps(
        {
            "kind": "evaluation-repetition",
            "schema_version": SCHEMA_VERSION,
            **_provenance(experiment),
            "repetition": r,
            "checksum": _checksum_of(trials_text),
        }
    )
    # In pieces, not joined into one text: the trials are 4 KB each, and a copy of a whole
    # repetition's (1.7 MB for 400 trials) took 1–2 ms, most of it faulting in new pages.
    write_bytes_atomic(
        repetition_file(folder, r), (head[:-1].encode() + b', "trials": ', trials_text, b"}\n")
    )
