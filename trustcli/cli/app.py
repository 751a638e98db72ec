"""The `trust` command line: thin commands over the core and the file layer.

Each command parses its options, loads its files (every check happens here, before anything
is written), calls one core function, writes its files atomically and prints. A user's
mistake is one line on stderr and exit code 2; an internal failure is one line and exit 1
(TRUST_DEBUG=1 shows the traceback).

One module a command (`trustcli.cli.explain`, `…simulate`, `…adapt`, `…learn_feedback`,
`…evaluate`, `…files` for schema and init, `…study` for the study's group), the options they
share in `trustcli.cli.options`; this module puts them together and runs them.
"""

from __future__ import annotations

import os
import sys
import traceback
from typing import Annotated, Any

import typer
from typer.exceptions import TyperException

from trustcli import __version__
from trustcli.cli.adapt import adapt
from trustcli.cli.evaluate import evaluate
from trustcli.cli.explain import explain
from trustcli.cli.files import init, schema
from trustcli.cli.help import conventional, usage_message
from trustcli.cli.learn_feedback import learn_feedback
from trustcli.cli.simulate import simulate
from trustcli.cli.study import study_app
from trustcli.core.registry import FILE_CODE_ALLOWED
from trustcli.errors import InputError, Stopped, one_line
from trustcli.stopping import Terminated

app = typer.Typer(
    name="trust",
    help="Inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        print(f"trust {__version__}")
        raise typer.Exit()


# One module a command (the order of `trust --help`); `trust study …` is docs/study.md's group.
for command in (explain, simulate, adapt):
    app.command()(command)
app.command("learn-feedback")(learn_feedback)
for command in (evaluate, schema, init):
    app.command()(command)
app.add_typer(study_app, name="study")


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
    allow_code: Annotated[
        bool,
        typer.Option(
            "--allow-code",
            help="Let an experiment or study file name parts of your own (module:callable),"
            " which importing runs.",
        ),
    ] = False,
) -> None:
    """trust: estimate trust, adapt behavior, and explain each adaptation."""
    FILE_CODE_ALLOWED.set(allow_code)


def fail(message: str, code: int) -> None:
    """One line on stderr (red on a terminal), then exit. Whatever the message quotes is
    escaped (`one_line`): a user's string cannot add a line or colour the terminal."""
    line = f"error: {one_line(message)}"
    if sys.stderr.isatty() and not os.environ.get("NO_COLOR"):  # https://no-color.org
        line = f"\x1b[31m{line}\x1b[0m"
    print(line, file=sys.stderr)
    sys.exit(code)


class _PipeClosed(Exception):
    """stdout's reader went away (`trust … | head`)."""


class _Interrupted(Exception):
    """Ctrl-C during a command."""


def _guarded(callback):
    """`callback`, with a closed pipe and Ctrl-C raised as our own exceptions: typer's main
    would turn them into a silent exit 1 and a silent 130 before `main` could say anything."""
    import functools

    @functools.wraps(callback)
    def run(*args, **kwargs):
        try:
            return callback(*args, **kwargs)
        except BrokenPipeError:
            raise _PipeClosed() from None
        except KeyboardInterrupt:
            raise _Interrupted() from None

    return run


def _guard(typer_app: typer.Typer) -> None:
    for registered in typer_app.registered_commands:
        if not getattr(registered.callback, "__wrapped__", None):
            registered.callback = _guarded(registered.callback)
    for group in typer_app.registered_groups:
        _guard(group.typer_instance)


def _pipe_closed(console) -> None:
    """A reader that stopped reading (`trust … | head`) is no failure: exit 0, quietly."""
    console.quiet = True
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    raise SystemExit(0)


def main(argv: list[str] | None = None) -> Any:
    """The console script: run the app, turning every user mistake into one line and exit 2."""
    from rich.console import Console

    # rich (our tables and typer's help alike) exits 1 on a closed pipe; this process says 0.
    Console.on_broken_pipe = _pipe_closed
    _guard(app)
    command = typer.main.get_command(app)
    # metavars as people know them: a flag takes none; INTEGER, PATH, NAME
    conventional(command, app.info.context_settings["help_option_names"])
    if not (sys.argv[1:] if argv is None else argv):
        argv = ["--help"]  # help is the answer to a bare `trust`, not an error
    # A file's module:callable runs only with --allow-code (the root callback says).
    FILE_CODE_ALLOWED.set(False)
    try:
        code = command.main(args=argv, prog_name="trust", standalone_mode=False)
    except InputError as error:
        fail(str(error), 2)
    except Stopped as stop:  # what was kept is in the message
        fail(str(stop), stop.code)
    except typer.Exit as done:
        sys.exit(done.exit_code)
    except typer.Abort:
        fail("aborted", 1)
    except TyperException as error:  # the option parser's usage errors
        if type(error).__name__ == "NoArgsIsHelpError":  # `trust study`: its help, printed
            sys.exit(0)
        fail(usage_message(error), 2)
    except (KeyboardInterrupt, _Interrupted):
        fail("interrupted", 130)
    except Terminated:  # SIGTERM where no command says what it kept (before any trial ran)
        fail("terminated", 143)
    except (BrokenPipeError, _PipeClosed):
        # The reader went away (`trust … | head`): it has what it wanted; nothing left to say.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)
    except MemoryError:
        fail("out of memory: this machine has not the memory this command needs", 1)
    except Exception as error:
        if os.environ.get("TRUST_DEBUG"):
            traceback.print_exc()
        fail(f"internal error: {type(error).__name__}: {error} (TRUST_DEBUG=1 shows where)", 1)
    sys.exit(code if isinstance(code, int) else 0)
