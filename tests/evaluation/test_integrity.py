"""`trust evaluate` never gives stale or mixed results: resume checks every input, a folder
holds one run at a time, interrupted runs leave no workers and say how to go on, and a Dask
cluster neither serves an edited experiment from its cache nor hangs when it loses workers.

Every evaluation is a process: one of its own where the process is tested (signals, Dask),
else the worker's served one (`tests.conftest.Served`). A signal is sent, or a worker
killed, once the run is seen to be under way (a repetition saved, the pool's workers set up,
a Dask worker holding a task), never after a pause; deadlines only bound a wait that would
otherwise hang."""

from __future__ import annotations

import fcntl
import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import ROOT, run_served, trust_executable

pytestmark = pytest.mark.usefixtures("kernels")

#: A bound for a wait that would otherwise hang (a loaded machine is slow, never this slow).
DEADLINE_S = 300

TEMPLATE = """kind: experiment
schema_version: 1
name: small
scenario: {root}/scenarios/patrol.yaml
operators: [speed-focused, detection-focused]
case_base: {case_base}
feedback_bases:
  expert: {root}/casebases/expert-feedback.yaml
selectors: [highest-count]
trials: {trials}
repetitions: {repetitions}
seed: 4
"""


def experiment(folder: Path, trials=6, repetitions=2, name="small.yaml") -> Path:
    case_base = folder / "cases.yaml"
    if not case_base.exists():
        case_base.write_bytes((ROOT / "casebases" / "patrol-random.yaml").read_bytes())
    path = folder / name
    path.write_text(
        TEMPLATE.format(root=ROOT, case_base=case_base, trials=trials, repetitions=repetitions)
    )
    return path


def edit_case_base(folder: Path) -> None:
    """A real change: the cases that ended at 2 m/s end at 9 m/s, so adaptations differ."""
    path = folder / "cases.yaml"
    text = path.read_text()
    assert "final: {speed: 2.0," in text
    path.write_text(text.replace("final: {speed: 2.0,", "final: {speed: 9.0,"))


def evaluate(trust, path, out, *extra, code=0):
    # No figures: these tests read results.json and the repetitions, never a picture.
    done = trust("evaluate", path, "--out", out, "--format", "none", *extra)
    assert done.code == code, done.stderr
    return done


def results(out: Path) -> bytes:
    return (out / "results.json").read_bytes()


def test_resume_recomputes_what_an_edited_input_changed(served, tmp_path):
    path = experiment(tmp_path)
    out = tmp_path / "run"
    evaluate(served, path, out, "--workers", "1")
    first = results(out)
    edit_case_base(tmp_path)
    again = evaluate(served, path, out, "--workers", "1", "--resume")
    assert "0 of 2 repetitions reused" in again.stderr
    assert "the file of case_base changed" in again.stderr
    fresh = tmp_path / "fresh"
    evaluate(served, path, fresh, "--workers", "1")
    assert results(out) == results(fresh) != first
    saved = json.loads((out / "repetitions" / "repetition-000.json").read_text())
    assert set(saved) >= {"experiment", "inputs", "trustcli", "seed", "trials_per_repetition"}
    assert set(saved["inputs"]) == {"experiment", "scenario", "case_base", "feedback_bases.expert"}


def test_resume_grows_a_run_and_ignores_what_no_trial_depends_on(served, tmp_path):
    out = tmp_path / "run"
    evaluate(served, experiment(tmp_path, repetitions=1), out, "--workers", "1")
    path = experiment(tmp_path, repetitions=2)
    path.write_text("# a comment\n" + path.read_text().replace("name: small", "name: renamed"))
    again = evaluate(served, path, out, "--workers", "1", "--resume")
    assert "1 of 2 repetitions reused, 1 to compute" in again.stderr
    fresh = tmp_path / "fresh"
    evaluate(served, path, fresh, "--workers", "1")
    assert json.loads(results(out))["variants"] == json.loads(results(fresh))["variants"]
    changed = experiment(tmp_path, repetitions=2).read_text().replace("seed: 4", "seed: 5")
    path.write_text(changed)
    third = evaluate(served, path, out, "--workers", "1", "--resume")
    assert "0 of 2 repetitions reused" in third.stderr and "the seed changed" in third.stderr


def test_a_corrupt_repetition_file_is_named_and_recomputed(served, tmp_path):
    path = experiment(tmp_path)
    out = tmp_path / "run"
    evaluate(served, path, out, "--workers", "1")
    first = results(out)
    broken = out / "repetitions" / "repetition-001.json"
    broken.write_text(broken.read_text()[:100])
    again = evaluate(served, path, out, "--workers", "1", "--resume")
    assert f"{broken}: unreadable or truncated" in again.stderr
    assert "1 of 2 repetitions reused" in again.stderr
    assert results(out) == first


def test_a_smaller_run_into_an_old_folder_leaves_no_stale_repetitions(served, tmp_path):
    out = tmp_path / "run"
    evaluate(served, experiment(tmp_path, repetitions=3), out, "--workers", "1")
    assert len(list((out / "repetitions").iterdir())) == 3
    evaluate(served, experiment(tmp_path, repetitions=1), out, "--workers", "1")
    assert [p.name for p in (out / "repetitions").iterdir()] == ["repetition-000.json"]
    assert len(json.loads(results(out))["repetitions"]) == 1


def test_a_second_run_into_a_locked_folder_is_refused(served, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    with open(out / ".lock", "a+") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.write("pid 4242 on somewhere since 2026-12-16 10:00:00\n")
        held.flush()
        done = evaluate(served, experiment(tmp_path), out, "--workers", "1", code=2)
    line = done.stderr.strip()
    assert len(line.splitlines()) == 1
    assert "another evaluation is writing into this folder (pid 4242 on somewhere" in line
    assert not (out / "repetitions").exists()


def children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


def ignores_sigint(pid: int) -> bool:
    """The process has set SIGINT to be ignored (a pool worker, once set up, does)."""
    try:
        status = (Path("/proc") / str(pid) / "status").read_text()
    except OSError:
        return False
    mask = next(line for line in status.splitlines() if line.startswith("SigIgn:"))
    return bool(int(mask.split()[1], 16) >> (signal.SIGINT - 1) & 1)


def wait_until(condition, process: subprocess.Popen, what: str) -> None:
    """Poll `condition` (a state the process reaches) until it holds; the deadline is only a
    bound, and the process ending first is a failure, said with its stderr."""
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        if process.poll() is not None:
            pytest.fail(f"the evaluation ended before {what}: {process.stderr.read()}")
        assert time.monotonic() < deadline, f"never {what}"
        time.sleep(0.02)


def start(path: Path, out: Path) -> tuple[subprocess.Popen, dict[int, int]]:
    """An evaluation on a pool of two, once under way: its first repetition saved and both
    workers set up (SIGINT ignored, which the parent then handles). Returns the process and
    a pidfd per worker (readable once the worker has ended)."""
    process = subprocess.Popen(
        [*trust_executable(), "evaluate", str(path), "--out", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    first = out / "repetitions" / "repetition-000.json"
    wait_until(first.exists, process, "a repetition was saved")
    workers = children(process.pid)
    assert len(workers) == 2, workers
    wait_until(lambda: all(map(ignores_sigint, workers)), process, "the workers were set up")
    return process, {w: os.pidfd_open(w) for w in workers}


def assert_all_end(pidfds: dict[int, int]) -> None:
    """Every one of the processes ends (waits on their pidfds, not on the clock)."""
    try:
        deadline = time.monotonic() + DEADLINE_S
        for pid, fd in pidfds.items():
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            assert ready, f"pool worker {pid} outlived its parent"
    finally:
        for fd in pidfds.values():
            os.close(fd)


#: Many short repetitions: the first is saved within a second or two of work, the run as a
#: whole would take a minute or more.
LONG_RUN = {"trials": 20, "repetitions": 60}


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the workers")
def test_workers_die_with_a_parent_killed_with_sigkill(tmp_path):
    process, workers = start(experiment(tmp_path, **LONG_RUN), tmp_path / "run")
    process.kill()
    process.wait()
    assert_all_end(workers)  # the workers hold the pipes: read them only once they are gone
    process.communicate(timeout=DEADLINE_S)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sent", "code", "said"), [(signal.SIGTERM, 143, "SIGTERM"), (signal.SIGINT, 130, "Ctrl-C")]
)
def test_sigterm_and_ctrl_c_say_what_was_kept_and_how_to_resume(tmp_path, sent, code, said):
    out = tmp_path / "run"
    process, workers = start(experiment(tmp_path, **LONG_RUN), out)
    # Ctrl-C in a terminal goes to the whole process group; SIGTERM to the process.
    os.killpg(process.pid, sent) if sent == signal.SIGINT else process.send_signal(sent)
    _, err = process.communicate(timeout=DEADLINE_S)
    assert process.returncode == code, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert f"stopped by {said}" in lines[0] and "--resume" in lines[0]
    saved = sorted(p.name for p in (out / "repetitions").glob("repetition-*.json"))
    assert 1 <= len(saved) < 60
    kept = f"{len(saved)} of 60 repetitions are saved in {out / 'repetitions'}"
    assert kept in lines[0], lines[0]
    assert_all_end(workers)


@pytest.mark.slow
@pytest.mark.xdist_group("dask")
def test_a_dask_cluster_never_answers_from_an_edited_experiment(
    trust, served, tmp_path, dask_cluster
):
    path = experiment(tmp_path)
    address = dask_cluster.scheduler_address
    evaluate(trust, path, tmp_path / "before", "--scheduler", address)
    edit_case_base(tmp_path)
    evaluate(trust, path, tmp_path / "after", "--scheduler", address)
    evaluate(served, path, tmp_path / "local", "--workers", "1")
    assert results(tmp_path / "after") == results(tmp_path / "local")
    assert results(tmp_path / "after") != results(tmp_path / "before")


@pytest.mark.slow
@pytest.mark.xdist_group("dask")
def test_losing_one_dask_worker_gives_the_same_results(tmp_path, dask_cluster):
    """On the shared cluster: the killed worker's nanny starts it again, and the tests that
    use the cluster after this one need only a cluster that runs evaluations."""
    distributed = pytest.importorskip("distributed")
    client = distributed.Client(dask_cluster)
    try:
        lose_a_worker_mid_run(tmp_path, dask_cluster, client)
    finally:
        client.close()


def lose_a_worker_mid_run(tmp_path, cluster, client):
    path = experiment(tmp_path, trials=60, repetitions=2)
    process = subprocess.Popen(
        [
            *trust_executable(),
            "evaluate",
            str(path),
            "--out",
            str(tmp_path / "dask"),
            "--scheduler",
            cluster.scheduler_address,
            "--format",
            "none",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    busy: list[str] = []

    def a_worker_holds_a_task() -> bool:
        busy[:] = [worker for worker, keys in client.processing().items() if keys]
        return bool(busy)

    wait_until(a_worker_holds_a_task, process, "a Dask worker took a task")
    (victim,) = [n for n in cluster.workers.values() if n.worker_address == busy[0]]
    victim.process.process.kill()  # the worker's process dies with a task of the run in hand
    _, err = process.communicate(timeout=DEADLINE_S)
    assert process.returncode == 0, err
    # the same run on a local pool of two, by the worker's served process (no Dask client in
    # it: the cluster is this test's own)
    evaluate(run_served, path, tmp_path / "local", "-w", "2")
    assert results(tmp_path / "dask") == results(tmp_path / "local")


@pytest.mark.slow
def test_losing_the_scheduler_is_one_line_and_keeps_finished_repetitions(tmp_path):
    pytest.importorskip("distributed")
    script = (
        "import sys\n"
        "from distributed import LocalCluster\n"
        "c = LocalCluster(n_workers=1, threads_per_worker=1, processes=True,"
        " dashboard_address=':0')\n"
        "print(c.scheduler_address, flush=True)\n"
        "sys.stdin.read()\n"  # until the test is done with it
    )
    host = subprocess.Popen(
        [sys.executable, "-c", script],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        address = host.stdout.readline().strip()  # the cluster is up once it says where
        assert address, "the cluster's host ended without an address"
        out = tmp_path / "run"
        path = experiment(tmp_path, trials=30, repetitions=40)
        process = subprocess.Popen(
            [
                *trust_executable(),
                "evaluate",
                str(path),
                "--out",
                str(out),
                "--scheduler",
                address,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        first = out / "repetitions" / "repetition-000.json"
        wait_until(lambda: any(first.parent.glob("*.json")), process, "a repetition was saved")
        os.killpg(host.pid, signal.SIGKILL)
        _, err = process.communicate(timeout=DEADLINE_S)
    finally:
        if host.poll() is None:
            os.killpg(host.pid, signal.SIGKILL)
    lines = [line for line in err.splitlines() if line.strip()]
    assert process.returncode == 1, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert "lost the Dask scheduler" in lines[0] and "--resume" in lines[0]
    assert list((out / "repetitions").glob("repetition-*.json"))


@pytest.mark.slow
def test_a_cluster_without_workers_stops_after_the_timeout(tmp_path):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=0, processes=True, dashboard_address=":0")
    try:
        done = subprocess.run(
            [
                *trust_executable(),
                "evaluate",
                str(experiment(tmp_path)),
                "--out",
                str(tmp_path / "run"),
                "--scheduler",
                cluster.scheduler_address,
            ],
            capture_output=True,
            text=True,
            timeout=DEADLINE_S,  # a bound for a run that never stops, not a measure
            env={**os.environ, "TRUST_NO_WORKERS_TIMEOUT_S": "1"},
        )
    finally:
        cluster.close()
    # It stopped on its own, and for the reason the variable gives (the default is 60 s).
    assert done.returncode == 1, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "has had no worker for 1 s" in lines[0], done.stderr
