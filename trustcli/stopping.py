"""Stopping a long command cleanly: SIGTERM raised like Ctrl-C, so what is done is kept.

`trust evaluate` keeps its finished repetitions and `trust simulate` the runs it has written;
both then say so in one line (exit 143 for SIGTERM, 130 for Ctrl-C).
"""

from __future__ import annotations

from contextlib import contextmanager

__all__ = ["Terminated", "exit_code", "signal_name", "sigterm_raises"]


class Terminated(Exception):
    """SIGTERM arrived (raised from its handler, `sigterm_raises`)."""


@contextmanager
def sigterm_raises():
    """While inside: SIGTERM raises Terminated, so a command stops as on Ctrl-C, saying
    what it kept (exit 143 from the command line). The previous handler
    comes back after. Outside the main thread (where Python takes no signal handlers) this
    does nothing."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminated(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def signal_name(stop: BaseException) -> str:
    """What stopped the command, for the line that says what was kept: SIGTERM or Ctrl-C."""
    return "SIGTERM" if isinstance(stop, Terminated) else "Ctrl-C"


def exit_code(stop: BaseException) -> int:
    """143 for SIGTERM (128 + 15), 130 for Ctrl-C (128 + 2)."""
    return 143 if isinstance(stop, Terminated) else 130
