"""Stopping a long command cleanly: SIGTERM raised like Ctrl-C, so what is done is kept.

`trust evaluate` keeps its finished repetitions and `trust simulate` the runs it has written;
both then say so in one line (exit 143 for SIGTERM, 130 for Ctrl-C).
"""

from __future__ import annotations

from contextlib import contextmanager

__all__ = ["HELD", "Terminated", "exit_code", "signal_name", "sigterm_raises"]


class Terminated(Exception):
    """SIGTERM arrived (raised from its handler, `sigterm_raises`)."""


class _Held:
    """`with HELD:` around work that must not be interrupted by an exception: the
    simulator's compiled run, which steps Chipmunk through C callbacks (a Python exception
    raised by a signal handler inside it crashed the process, a segfault seen on SIGTERM
    during `trust simulate`), and a record written together with its count (a stop between
    the two made the line that says what was kept one short). A signal that arrives while
    held is kept and raised as soon as the work is done. Cheap enough for every run (no
    allocation, two attribute updates)."""

    __slots__ = ("depth", "pending")

    def __init__(self) -> None:
        self.depth = 0
        self.pending: BaseException | None = None

    def __enter__(self) -> None:
        self.depth += 1

    def __exit__(self, *exc) -> None:
        self.depth -= 1
        if self.depth == 0 and self.pending is not None:
            stop, self.pending = self.pending, None
            raise stop


HELD = _Held()


@contextmanager
def sigterm_raises():
    """While inside: SIGTERM raises Terminated and Ctrl-C KeyboardInterrupt, so a command
    stops as on Ctrl-C, saying what it kept (exit 143 or 130 from the command line); inside
    `HELD` either waits until the held call returns. The previous handlers come back after.
    Outside the main thread (where Python takes no signal handlers) this does nothing.

    A signal's handler runs at the next bytecode, whatever runs then: also a destructor
    (pymunk frees a body through a cffi callback) or a finalizer, where Python cannot raise
    and only prints "Exception ignored", and the command went on as if never stopped (seen
    under load: `trust simulate -n 100000` ran on after SIGTERM). Such a stop is sent again
    (`sys.unraisablehook`), from another thread, so that its handler runs again in code that
    can raise it."""
    import _thread
    import os
    import signal
    import sys
    import threading
    import time

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    active = True

    def stop(signum, frame):
        error = Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
        if HELD.depth:
            HELD.pending = HELD.pending or error
            return
        if _running(unraisable.__code__, frame):
            # Landed in the hook below, which would only print it: sent again, once it returns.
            send_again_later(signum)
            return
        raise error

    def send_again(signum):
        # A millisecond later, from another thread: by then the destructor or hook has
        # returned; were it still running, the stop lands there again and is sent again.
        time.sleep(0.001)
        if active:
            os.kill(os.getpid(), signum)

    def send_again_later(signum):
        # A bare thread: threading.Thread.start() waits in Python for the thread to begin,
        # and the stop could land in that wait (seen under load in CI), and be lost there.
        _thread.start_new_thread(send_again, (signum,))

    def unraisable(info):
        if active and isinstance(info.exc_value, (Terminated, KeyboardInterrupt)):
            lost = info.exc_value
            send_again_later(signal.SIGTERM if isinstance(lost, Terminated) else signal.SIGINT)
            return
        previous_hook(info)

    previous = signal.signal(signal.SIGTERM, stop)
    previous_int = signal.signal(signal.SIGINT, stop)
    previous_hook, sys.unraisablehook = sys.unraisablehook, unraisable
    try:
        yield
    finally:
        active = False
        sys.unraisablehook = previous_hook
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)
        HELD.pending = None


def _running(code, frame) -> bool:
    """Whether `code` runs in `frame` or in one of the frames that called it."""
    while frame is not None:
        if frame.f_code is code:
            return True
        frame = frame.f_back
    return False


def signal_name(stop: BaseException) -> str:
    """What stopped the command, for the line that says what was kept: SIGTERM or Ctrl-C."""
    return "SIGTERM" if isinstance(stop, Terminated) else "Ctrl-C"


def exit_code(stop: BaseException) -> int:
    """143 for SIGTERM (128 + 15), 130 for Ctrl-C (128 + 2)."""
    return 143 if isinstance(stop, Terminated) else 130
