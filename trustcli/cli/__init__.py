"""The `trust` command line (the console script calls `main`)."""

from trustcli.cli.app import app, main

__all__ = ["app", "main"]
