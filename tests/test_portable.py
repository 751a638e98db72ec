"""Portable arithmetic: `trust evaluate` gives byte-identical results whatever the CPU path.

A run uses IEEE + − × ÷ and sqrt and the project's own exp/log/sin/cos (trustcli/sim/arith.py)
only: no BLAS, no libm transcendental, no SIMD numpy ufunc in a result's path
(docs/simulator.md, "Portable arithmetic"). So a reduced paper protocol
(tests/data/portable.yaml: every feedback base, selector, fallback, the context-aware
explanation, the comparators and the baseline, on 2 × 24 trials and an 8-trial comparators'
campaign, which reach every arc of the simulator's code that a 40-trial campaign did) is run
once as it runs here (the reference: none of the variables below set),
then again in a subprocess under each of:

- `NPY_DISABLE_CPU_FEATURES`: numpy's dispatched SIMD paths off. Only the features of the
  issue's list (X86_V3 X86_V4 AVX512_ICL AVX512_SPR) that this numpy dispatches and this CPU
  has are listed (disabling one it lacks changes nothing); skipped when there are none;
- `OPENBLAS_CORETYPE=Prescott`: OpenBLAS's oldest x86-64 kernels;
- `GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F`: libm's (and libc's) non-FMA,
  non-AVX2 variants;
- all of these and `NUMBA_CPU_NAME=generic`;
- `TRUST_PURE_PYTHON=1`: the kernels' source run uncompiled by CPython (~3-4× the reference).

Each must write a results.json byte-identical to the reference's, and the same repetition
files (every trial's record, with more digits than results.json's rounded metrics).

The variables run together, in one case, and with `TRUST_PURE_PYTHON=1` in another: whatever
one of them changes, the combined run changes too. When the combined run differs, each
variable is then run alone, and the message names the ones whose run differs too.

numba's generic target is no longer a variant of its own: the kernels are compiled for it on
every machine (`trustcli.sim.compiled._pin_target`; tests/sim/test_kernels.py holds them to
it), so `NUMBA_CPU_NAME=generic` names the target the reference runs too, and the combined
case loads the same cached kernels. Until that change this module compiled the generic
target beside this CPU's and held the two to the same bytes, which they were.

The reference is run once per test run, by whichever worker asks first
(`tests.conftest.once`); each case starts its run before it waits for the reference.

Before running, a probe in the same environment checks that the variables do change what
they should here (numpy's active features, OpenBLAS's core, glibc's active AVX2/FMA bits,
numba's target CPU, plain-Python mode): a case whose variables this machine ignores is
skipped, never passed vacuously. When a run differs, the message says whether the input
files (their digests in results.json) or trustcli's sources changed meanwhile, and the
reference is run once more: if the two references differ too, something changed while the
module ran (or runs are not reproducible). Every run uses `--workers 1` (the suite runs under
pytest-xdist) and `--format none`: the figures are drawn from results.json, which is compared,
and would be most of a run's time.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, once

pytestmark = pytest.mark.slow

EXPERIMENT = ROOT / "tests" / "data" / "portable.yaml"
COMPARE = ROOT / "tools" / "compare_results.py"

#: The issue's list of numpy features to disable.
NPY_FEATURES = ("X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR")


def _disabled_numpy_features() -> str:
    """The issue's features that this numpy dispatches and this CPU has, space-separated."""
    from numpy._core import _multiarray_umath as umath

    dispatched = set(getattr(umath, "__cpu_dispatch__", ()))
    present = {name for name, on in umath.__cpu_features__.items() if on}
    return " ".join(f for f in NPY_FEATURES if f in dispatched and f in present)


NPY_DISABLE = _disabled_numpy_features()
OPENBLAS = {"OPENBLAS_CORETYPE": "Prescott"}
GLIBC = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"}
NUMBA = {"NUMBA_CPU_NAME": "generic"}
NUMPY = {"NPY_DISABLE_CPU_FEATURES": NPY_DISABLE} if NPY_DISABLE else {}
PURE = {"TRUST_PURE_PYTHON": "1"}

#: Every variable a case sets, removed from the reference run's environment.
VARIABLES = (
    "NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "GLIBC_TUNABLES", "NUMBA_CPU_NAME",
    "NUMBA_CPU_FEATURES", "TRUST_PURE_PYTHON",
)  # fmt: skip

#: What each variable changes, as reported by PROBE (its keys).
EFFECT = {
    "NPY_DISABLE_CPU_FEATURES": "numpy",
    "OPENBLAS_CORETYPE": "openblas",
    "GLIBC_TUNABLES": "glibc",
    "NUMBA_CPU_NAME": "numba",
    "TRUST_PURE_PYTHON": "pure",
}

#: Run in the case's environment: what the variables act on, as this process sees it (None
#: where it cannot be read here: no bundled OpenBLAS, a glibc before 2.33, not x86).
PROBE = r"""
import ctypes, glob, json, os
import numpy as np
from numpy._core._multiarray_umath import __cpu_features__
out = {"numpy": sorted(k for k, v in __cpu_features__.items() if v), "openblas": None,
       "glibc": None}
for path in glob.glob(os.path.dirname(np.__file__) + ".libs/lib*openblas*.so*"):
    lib = ctypes.CDLL(path)
    for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                 "openblas_get_corename64_", "openblas_get_corename"):
        corename = getattr(lib, name, None)
        if corename is not None:
            corename.restype = ctypes.c_char_p
            out["openblas"] = corename().decode()
            break
# glibc >= 2.33 (<sys/platform/x86.h>): leaf 0 is CPUID 1, leaf 1 is CPUID 7; each is
# cpuid[eax, ebx, ecx, edx] then active[eax, ebx, ecx, edx].
leaf = getattr(ctypes.CDLL(None), "__x86_get_cpuid_feature_leaf", None)
if leaf is not None:
    leaf.restype, leaf.argtypes = ctypes.POINTER(ctypes.c_uint * 8), [ctypes.c_uint]
    one, seven = leaf(0).contents, leaf(1).contents
    out["glibc"] = {"FMA": one[6] >> 12 & 1, "AVX2": seven[5] >> 5 & 1,
                    "AVX512F": seven[5] >> 16 & 1}
from trustcli.sim import compiled
out["numba"] = None if compiled.PURE_PYTHON else list(compiled.target())
out["pure"] = compiled.PURE_PYTHON
out["trustcli"] = compiled.__file__
print(json.dumps(out))
"""

#: Each variable alone, run when the combined case differs, to say which of them matter.
ALONE = {
    "numpy-features": NUMPY,
    "openblas-prescott": OPENBLAS,
    "glibc-no-avx2-fma": GLIBC,
}

CASES = {
    "all-and-numba-generic": {**NUMPY, **OPENBLAS, **GLIBC, **NUMBA},
    "pure-python": PURE,
}


def _environment(extra: dict[str, str]) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in VARIABLES}
    return {**env, **extra}


def _sources() -> str:
    """A digest of trustcli's sources: the lead may edit them while this module runs."""
    digest = hashlib.sha256()
    for source in sorted((ROOT / "trustcli").rglob("*.py")):
        digest.update(str(source.relative_to(ROOT)).encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()


def _probe(env: dict[str, str]) -> dict:
    done = subprocess.run(
        [sys.executable, "-P", "-c", PROBE], capture_output=True, text=True, env=env, cwd=ROOT,
        timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def _start(out: Path, env: dict[str, str]) -> tuple[subprocess.Popen, Path]:
    """`trust evaluate` of the reduced protocol into `out`, started (see `_finish`). Python's
    -P: trustcli is the one `env` names (PYTHONPATH), never the one in the working folder."""
    process = subprocess.Popen(
        [sys.executable, "-P", "-m", "trustcli", "evaluate", str(EXPERIMENT), "--out", str(out),
         "--workers", "1", "--format", "none"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT,
    )  # fmt: skip
    return process, out


def _finish(started: tuple[subprocess.Popen, Path]) -> Path:
    process, out = started
    _, err = process.communicate(timeout=1800)  # a bound for a hung run, not a measure
    assert process.returncode == 0, f"exit {process.returncode}\n{err[-3000:]}"
    return out


def _evaluate(out: Path, env: dict[str, str]) -> Path:
    return _finish(_start(out, env))


def _first_difference(got: bytes, expected: bytes) -> str:
    """The first line where two texts differ, with its neighbours (a unified diff's head)."""
    diff = difflib.unified_diff(
        expected.decode(errors="replace").splitlines(),
        got.decode(errors="replace").splitlines(),
        "reference", "this run", n=2, lineterm="",
    )  # fmt: skip
    return "\n".join(line[:300] for line in itertools.islice(diff, 14))


def _first_trial_difference(got: bytes, expected: bytes) -> str:
    """The first trial record (a repetition file is one JSON line) that differs."""
    try:
        ours, theirs = json.loads(got), json.loads(expected)
    except ValueError:
        return _first_difference(got, expected)
    for a, b in zip(ours.get("trials", []), theirs.get("trials", [])):
        if a != b:
            return f"reference: {json.dumps(b)[:1500]}\nthis run:  {json.dumps(a)[:1500]}"
    keys = [k for k in theirs if ours.get(k) != theirs[k]]
    return f"differing keys: {keys}"


def _outputs(folder: Path) -> dict[str, bytes]:
    """results.json and the repetition files, by name."""
    files = [folder / "results.json", *sorted((folder / "repetitions").glob("*.json"))]
    return {str(f.relative_to(folder)): f.read_bytes() for f in files}


def _difference(got: dict[str, bytes], expected: dict[str, bytes]) -> tuple[str, str] | None:
    """The first output that differs, and where: None when all are byte-identical."""
    if sorted(got) != sorted(expected):
        return "the output files", f"reference {sorted(expected)}, this run {sorted(got)}"
    for name, theirs in expected.items():
        if got[name] != theirs:
            if name == "results.json":
                return name, _first_difference(got[name], theirs)
            return name, _first_trial_difference(got[name], theirs)
    return None


def _changed_inputs(got: Path, expected: Path) -> list[str]:
    """The inputs (their SHA-256 in results.json) that differ between two runs."""
    try:
        ours, theirs = (json.loads(f.read_bytes()).get("inputs", {}) for f in (got, expected))
    except (OSError, ValueError):
        return []
    return sorted(k for k in {*ours, *theirs} if ours.get(k) != theirs.get(k))


@pytest.fixture(scope="session")
def baseline() -> dict:
    """What the probe sees here with none of the variables set."""
    return _probe(_environment({}))


@pytest.fixture(scope="session")
def reference(kernels, tmp_path_factory) -> tuple[Path, str]:
    """The default run (once per test run), and the digest of
    trustcli's sources it ran."""

    def make(folder):
        (folder / "sources").write_text(_sources())
        _evaluate(folder / "reference", _environment({}))

    folder = once(tmp_path_factory, "portable-reference", make)
    return folder / "reference", (folder / "sources").read_text()


def _acting(extra: dict[str, str], baseline: dict, env: dict[str, str]) -> tuple[list, dict]:
    """The variables of `extra` that change something in `env` (one the probe cannot read,
    None, counts as acting), what the probe saw of each, and all it saw."""
    probed = _probe(env)
    acting = [
        v for v in extra if probed[EFFECT[v]] is None or probed[EFFECT[v]] != baseline[EFFECT[v]]
    ]
    return acting, probed


def _alone(expected: Path, baseline: dict, tmp_path: Path) -> list[str]:
    """After a difference in the combined case: each variable alone, and what it gives."""
    said = []
    for name, extra in ALONE.items():
        if not extra or not _acting(extra, baseline, _environment(extra))[0]:
            said.append(f"{name}: changes nothing here (numpy {np.__version__}), not run")
            continue
        got = _evaluate(tmp_path / f"alone-{name}", _environment(extra))
        found = _difference(_outputs(got), _outputs(expected))
        said.append(f"{name}: " + ("the same" if found is None else f"differs too ({found[0]})"))
    return said


#: The compiled case loads the suite's cached kernels, so it waits for their compile (the
#: `simulated` mark) instead of compiling them beside it into the same cache; the
#: plain-Python one needs none and starts at once.
PARAMETERS = [
    pytest.param(
        extra, id=name, marks=[] if "TRUST_PURE_PYTHON" in extra else pytest.mark.simulated
    )
    for name, extra in CASES.items()
]


@pytest.mark.parametrize("extra", PARAMETERS)
def test_results_are_byte_identical(extra, baseline, request, tmp_path):
    env = _environment(extra)
    # A variable this machine ignores proves nothing; one the probe cannot read (None) runs.
    acting, probed = _acting(extra, baseline, env)
    if not acting:
        shown = {v: probed[EFFECT[v]] for v in extra}
        pytest.skip(f"{' '.join(extra)} change nothing on this machine: {shown}")

    before = _sources()
    run = _start(tmp_path / "run", env)  # before waiting for the kernels' compile
    expected, sources = request.getfixturevalue("reference")
    got = _finish(run)
    found = _difference(_outputs(got), _outputs(expected))
    if found is None:
        return

    name, where = found
    setting = " ".join(f"{k}={v!r}" for k, v in extra.items())
    notes = []
    if not sources == before == _sources():
        notes.append("trustcli's sources changed while this module ran: rerun first.")
    inputs = _changed_inputs(got / "results.json", expected / "results.json")
    if inputs:
        notes.append(f"input files changed between the runs (results.json inputs: {inputs}).")
    again = _evaluate(tmp_path / "reference-again", _environment({}))
    if _difference(_outputs(again), _outputs(expected)) is not None:
        notes.append(
            "the reference, run again now, differs from the first reference too: trustcli"
            " changed during the module, or runs are not reproducible."
        )
    if len(extra) > 1:
        notes.append("each variable alone: " + "; ".join(_alone(expected, baseline, tmp_path)))
    compared = ""
    if name == "results.json":
        done = subprocess.run(
            [sys.executable, str(COMPARE), str(got / name), str(expected / name),
             "--limit", "10"],
            capture_output=True, text=True, cwd=ROOT, timeout=60,
        )  # fmt: skip
        compared = f"\ntools/compare_results.py RESULTS REFERENCE:\n{done.stdout}{done.stderr}"
    pytest.fail(
        f"{name} differs under {setting}\n"
        + "".join(f"NOTE: {note}\n" for note in notes)
        + f"{where}{compared}",
        pytrace=False,
    )
