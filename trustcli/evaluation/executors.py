"""Where an experiment's trials run: a process pool of this machine, or a Dask cluster; and
how a run notices a lost cluster."""

from __future__ import annotations

import time
import weakref
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager, suppress
from typing import Any

from trustcli.errors import InputError, Stopped

#: How long a Dask cluster may have no worker at all before the run gives up [s]
#: (the environment variable TRUST_NO_WORKERS_TIMEOUT_S sets another).
NO_WORKERS_TIMEOUT_S = 60.0

#: How long `--scheduler` may take to connect and handshake before the run gives up [s]
#: (the environment variable TRUST_SCHEDULER_TIMEOUT_S sets another). A refused connection
#: is said at once. A scheduler answers in milliseconds; the margin is for one whose event
#: loop is busy (distributed's own connect timeout was the 5 s this used to be).
SCHEDULER_TIMEOUT_S = 10.0


class LoadedOnce:
    """What a worker process runs its tasks against (an experiment, a comparison), loaded
    once per content of its files: a task names its file, its overrides and the digest of
    every input file the parent loaded, so a long-lived worker (a Dask cluster's) never
    answers from one whose files have since been edited, and a worker that finds other
    contents than the parent refuses to run. One at a time: an edited one replaces its old
    self.

    Args:
        load: (path, overrides) → the loaded object, with its `digest`.
        what: what it is, for the refusal ("evaluation", "comparison").
    """

    def __init__(self, load: Callable[[str, tuple], Any], what: str):
        self._load, self._what = load, what
        self._held: dict[tuple, Any] = {}

    def get(self, path: str, overrides: tuple, digest: str) -> Any:
        """The object `path` with `overrides` loads, refused unless its digest is `digest`."""
        key = (path, overrides, digest)
        if key not in self._held:
            loaded = self._load(path, overrides)
            if loaded.digest != digest:
                raise InputError(
                    f"its files differ from those this {self._what} started with (edited"
                    " during the run, or a worker that sees other files); nothing from it was"
                    " used",
                    source=path,
                )
            self.keep(path, overrides, loaded)
        return self._held[key]

    def keep(self, path: str, overrides: tuple, loaded: Any) -> None:
        """Make `loaded` (loaded by this process from `path` with `overrides`) the one `get`
        answers with: a worker forked from this process then has it as loaded here."""
        self._held.clear()
        self._held[(path, overrides, loaded.digest)] = loaded


class EvaluationStopped(Stopped):
    """The run stopped before its end (a signal, a lost cluster); finished repetitions are
    saved. `code` is the exit code the command line gives."""


def check_scheduler(address: str) -> None:
    """InputError unless `address` reads as a Dask scheduler address, [proto://]host:port,
    and the times a run on it waits for (`seconds_from_environment`) are numbers."""
    from urllib.parse import urlsplit

    text = address if "://" in address else f"tcp://{address}"
    try:
        parts = urlsplit(text)
        port = parts.port
    except ValueError as error:
        raise InputError(f"'{address}' is not an address ({error})", source="--scheduler") from None
    if parts.scheme not in ("tcp", "tls", "ws", "wss", "inproc", "ucx") or not parts.hostname:
        raise InputError(
            f"'{address}' is not an address of the form tcp://HOST:PORT", source="--scheduler"
        )
    if port is None or parts.path not in ("", "/"):
        raise InputError(
            f"'{address}' is not an address of the form tcp://HOST:PORT", source="--scheduler"
        )
    seconds_from_environment("TRUST_SCHEDULER_TIMEOUT_S", SCHEDULER_TIMEOUT_S)
    seconds_from_environment("TRUST_NO_WORKERS_TIMEOUT_S", NO_WORKERS_TIMEOUT_S)


def _worker_start(parent: int) -> None:
    """Set up a pool worker: Ctrl-C is the parent's to handle, and the worker dies with it.

    Without this a worker whose parent was killed (kill -9) would wait for work forever.
    """
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:  # Linux: the kernel sends SIGKILL when the parent goes
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass

    def watch() -> None:  # everywhere else, and if the parent died before prctl
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextmanager
def executor_for(workers: int, scheduler: str | None, note: Callable[[str], None] | None = None):
    """(an Executor, the Dask client or None): a process pool of `workers`, or the Executor
    of a Dask cluster at `scheduler`. A pool's kernels are made ready in this process first
    (`compile_kernels`, which tells `note` when it compiles)."""
    if scheduler is None:
        import os

        from trustcli.sim.precompile import compile_kernels

        # The workers fork from this process: with the kernels loaded here, each has them
        # from its first trial, instead of loading them itself (about 0.1 s of CPU a worker,
        # more than a short run's trials take) or, on a cold cache, each compiling them all.
        # The command line has done it already, before its progress bar; from Python it is
        # done here.
        compile_kernels(note)
        pool = ProcessPoolExecutor(
            max_workers=workers, initializer=_worker_start, initargs=(os.getpid(),)
        )
        try:
            yield pool, None
        except BaseException:
            # Stop at once: cancel what has not started and end the workers now, rather than
            # wait for the trials in flight.
            processes = list((getattr(pool, "_processes", None) or {}).values())
            winding = _WINDING.pop(pool, None)
            if winding is None:
                pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.kill()
            if winding is not None:
                winding.join()
            raise
        else:
            winding = _WINDING.pop(pool, None)
            if winding is None:
                pool.shutdown(wait=True)
            else:
                winding.join()
        return

    check_scheduler(scheduler)
    try:
        from distributed import Client
    except ImportError:
        from trustcli.errors import missing_extra

        raise missing_extra("distributed", "distributed", source="--scheduler") from None
    import logging
    import os

    if not os.environ.get("TRUST_DEBUG"):
        # A lost scheduler or every worker gone is one line from us; distributed would add
        # pages of reconnects, and tornado and asyncio the tracebacks of its callbacks.
        quiet = ("distributed", "tornado", "asyncio")
        for name in [*quiet, *logging.root.manager.loggerDict]:
            if name.startswith(quiet):
                logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    timeout = seconds_from_environment("TRUST_SCHEDULER_TIMEOUT_S", SCHEDULER_TIMEOUT_S)
    _reachable(scheduler, timeout)
    try:
        client = Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as error:
        raise _unreachable(scheduler, error) from None
    except (TypeError, ValueError) as error:  # tls:// without dask's TLS settings, say
        raise InputError(
            f"cannot connect to the scheduler at {scheduler}: {error}", source="--scheduler"
        ) from None
    try:
        yield client.get_executor(), client
    finally:
        with suppress(Exception):  # a scheduler already gone: nothing left to close
            client.close(timeout=5)


#: The pools `wind_down` is shutting down, each with the thread that does it.
_WINDING: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def wind_down(pool) -> None:
    """Let `pool`'s workers exit now, while this process goes on (writing the results), when
    no more tasks will be given to it: `executor_for` then waits for them at its end.

    A worker's exit takes about 7 ms here (its copy of the parent's page tables torn down),
    which used to be waited for after the results were written; now it overlaps their writing.
    Nothing for a Dask cluster's executor, whose workers stay."""
    import threading

    from trustcli.stopping import HELD

    if isinstance(pool, ProcessPoolExecutor) and pool not in _WINDING:
        thread = threading.Thread(target=pool.shutdown, name="trust-pool-shutdown", daemon=True)
        # Kept only once started, and a stop waits for both: `executor_for` joins only a
        # started thread, and shuts the pool down itself when the start failed.
        with HELD:
            thread.start()
            _WINDING[pool] = thread


def seconds_from_environment(name: str, default: float) -> float:
    """The environment variable `name` as a number of seconds above 0, or `default` when it
    is not set; InputError naming it otherwise."""
    import math
    import os

    text = os.environ.get(name)
    if not text:  # unset, or set to nothing
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value < math.inf:
        raise InputError(f"must be a number of seconds above 0, not '{text}'", source=name)
    return value


#: The longest first message a Dask scheduler's handshake could plausibly be [bytes]; it is
#: about 60 bytes (the comm's settings, compression and pickle protocol).
_HANDSHAKE_BYTES = 1 << 20


def _reachable(scheduler: str, timeout: float) -> None:
    """InputError unless something listens at a TCP-based scheduler address (tcp, tls, ws,
    wss) and, for tcp, speaks as a Dask scheduler does within `timeout` [s].

    A refused connection is final, and said at once, where distributed's client would retry
    it for its whole timeout. A peer of another kind would hold the client forever when it
    stays silent, since the client's timeout bounds the connection, not the handshake
    (dask/distributed#7698), and would make it allocate whatever its first bytes read as a
    length (an SSH server's banner: 2.8 EiB, "out of memory"). A scheduler speaks first over
    tcp: its handshake, one message of distributed's framing (the message's length in 8
    bytes, then the message), read here in full before the client is made. Over tls and ws
    the client speaks first; that is left to it. `timeout` bounds the whole probe."""
    import socket
    import struct
    import time
    from urllib.parse import urlsplit

    parts = urlsplit(scheduler if "://" in scheduler else f"tcp://{scheduler}")
    if parts.scheme not in ("tcp", "tls", "ws", "wss"):
        return
    deadline = time.monotonic() + timeout

    def not_a_scheduler(what: str) -> InputError:
        return InputError(f"{scheduler} is not a Dask scheduler: {what}", source="--scheduler")

    def read(probe, n: int) -> bytes:
        data = b""
        while len(data) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            probe.settimeout(left)
            more = probe.recv(n - len(data))
            if not more:
                raise not_a_scheduler("it closed the connection before its handshake")
            data += more
        return data

    try:
        with socket.create_connection((parts.hostname, parts.port), timeout=timeout) as probe:
            if parts.scheme != "tcp":
                return
            header = read(probe, 8)
            (length,) = struct.unpack("<Q", header)
            if not 0 < length <= _HANDSHAKE_BYTES:
                raise not_a_scheduler("what it sends first is not a Dask message")
            # Its handshake given back, as ours: a probe that closed before handshaking
            # would be logged by the scheduler ("closed before handshake completed").
            probe.sendall(header + read(probe, length))
    except TimeoutError:
        raise not_a_scheduler(
            f"no handshake within {timeout:g} s (TRUST_SCHEDULER_TIMEOUT_S sets another time)"
        ) from None
    except OSError as error:
        raise _unreachable(scheduler, error) from None


def _unreachable(scheduler: str, error: Exception):
    """The one line for a scheduler address that could not be reached, and why."""

    return InputError(
        f"cannot reach the scheduler at {scheduler} ({type(error).__name__}: {error})",
        source="--scheduler",
    )


def dask_workers(client) -> int:
    if client is None:
        return 0
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:
        return 0


def check_cluster(client, since: float | None) -> float | None:
    """When the cluster has had no worker for NO_WORKERS_TIMEOUT_S, stop; the time since
    it has had none otherwise."""
    if client.status not in ("running", "connecting"):
        raise EvaluationStopped("lost the Dask scheduler", 1)
    if dask_workers(client):
        return None

    limit = seconds_from_environment("TRUST_NO_WORKERS_TIMEOUT_S", NO_WORKERS_TIMEOUT_S)
    now = time.monotonic()
    if since is None:
        return now
    if now - since > limit:
        raise EvaluationStopped(f"the Dask cluster has had no worker for {limit:g} s", 1)
    return since


def task_result(future, client) -> list[dict[str, Any]]:
    """A finished task's trials; a lost scheduler as EvaluationStopped."""

    try:
        return future.result()
    except InputError:
        raise
    except Exception as error:
        if client is None:
            raise
        if (
            client.status not in ("running", "connecting")
            or isinstance(error, OSError | TimeoutError)
            or type(error).__name__ in ("CancelledError", "CommClosedError", "FutureCancelledError")
        ):
            raise EvaluationStopped(
                f"lost the Dask scheduler ({type(error).__name__}: {error})", 1
            ) from None
        raise
