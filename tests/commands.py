"""The command line's click command, built once per process of the test run.

`trustcli.cli.main` has typer build its click command from the app on every call (typer
reads every command's signature and type hints: some 50 ms of CPU), which the console script
does once per process, and the in-process tests (`run_cli`, `refused`, the property tests of
tests/test_one_line_property.py, the served process) some thousands of times in a test run.
The command typer builds from one app is the same each time (`main` then only sets metavars
that are still unset), so each process of the test run builds it once per app."""

from __future__ import annotations


def build_commands_once() -> None:
    """Make `typer.main.get_command` build an app's command once in this process."""
    import typer.main

    build = typer.main.get_command
    if getattr(build, "once", False):
        return
    built: dict[int, tuple] = {}

    def get_command(typer_instance):
        app, command = built.get(id(typer_instance), (None, None))
        if app is not typer_instance:  # kept with it, so a freed app's id is never taken
            command = build(typer_instance)
            built[id(typer_instance)] = (typer_instance, command)
        return command

    get_command.once = True
    typer.main.get_command = get_command
