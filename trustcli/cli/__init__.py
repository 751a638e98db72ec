"""The `trust` command line (the console script calls `main`)."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["app", "main"]


def main(argv: list[str] | None = None) -> Any:
    """The console script: `trustcli.cli.app.main`, imported here, so that Ctrl-C during
    the commands' imports (the first second or so) is the one line "interrupted" and exit
    130, as it is after them, rather than a traceback of the import."""
    try:
        from trustcli.cli.app import main as run
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    return run(argv)


def __getattr__(name: str) -> Any:
    """`app`, the typer application, imported when first asked for."""
    if name == "app":
        from trustcli.cli.app import app

        return app
    raise AttributeError(f"module 'trustcli.cli' has no attribute '{name}'")
