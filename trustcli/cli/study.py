"""`trust study …`: serve a study to people, pilot it with bots, export, score and replay.

Thin commands, as the rest of the CLI: parse, load the study (every check before anything
starts), call one function, print. The web parts are imported only by the commands that need
them, so the rest works without the `study` extra.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import check_operators, operator_names
from trustcli.errors import InputError, missing_extra

study_app = typer.Typer(
    name="study",
    help="Human operators in the loop: a user study in the browser.",
    epilog="`trust init DIR` copies the example study (scenarios/study.yaml) out to edit;"
    " `trust schema study` prints its file's schema.",
    no_args_is_help=True,
)

StudyArg = Annotated[str, typer.Argument(help="Study file (kind: study).")]
DataOption = Annotated[
    Path, typer.Option("--data", "-d", help="The study's data folder (its SQLite database).")
]


def _study(path: str):
    from trustcli.files import shipped
    from trustcli.study.spec import load_study

    return load_study(shipped(path))


def _existing_store(data: Path):
    from trustcli.study.store import Store

    if not (data / "study.sqlite3").is_file():
        raise InputError("no study data here (no study.sqlite3)", source=str(data))
    return Store(data)


def _web():
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as error:
        raise missing_extra("study", error.name) from None


@study_app.command()
def serve(
    study: StudyArg,
    data: DataOption,
    host: Annotated[str, typer.Option("--host", help="Address to listen on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", "-p", help="Port (0: a free one).")] = 8000,
    token: Annotated[
        str | None, typer.Option("--token", help="The researcher's token (default: random).")
    ] = None,
) -> None:
    """Serve the participants' pages and the researcher's page."""
    _web()
    from trustcli.study.app import create_app
    from trustcli.study.serving import bind, run_server
    from trustcli.study.store import Store

    loaded = _study(study)
    from trustcli.sim.precompile import compile_kernels

    # Before the first participant: else their first patrol waits for the compiler.
    compile_kernels(note=lambda text: print(text, file=sys.stderr, flush=True))
    sock = bind(host, port)
    app = create_app(loaded, Store(data), token)
    bound = sock.getsockname()[1]
    base = f"http://{host}:{bound}"
    secret = app.state.researcher_token
    name = loaded.spec.participant_param
    # The platform's placeholder, not an ID: opened as it is, the link starts no session.
    print(f"study {loaded.name}: participants at {base}/?{name}={{{{%{name}%}}}}")
    print(f"researcher: {base}/researcher?token={secret}", flush=True)
    run_server(app, sock)


@study_app.command()
def pilot(
    study: StudyArg,
    data: DataOption,
    bots: Annotated[int, typer.Option("--bots", "-n", help="How many bot participants.")] = 4,
    operators: Annotated[
        str, typer.Option("--operators", help="Their operator models, comma-separated, in turn.")
    ] = "speed-focused,detection-focused",
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """The simulated operators as participants, through the study's HTTP interface."""
    _web()
    from trustcli.study.bots import pilot as run_pilot
    from trustcli.study.store import Store

    if not 1 <= bots <= 10_000:
        raise InputError(f"must be 1 … 10000, not {bots}", source="--bots")
    loaded = _study(study)
    names = operator_names(operators, "--operators")
    check_operators(loaded.patrol, names, "--operators")
    store = Store(data)
    try:
        rows = run_pilot(loaded, store, bots, names)
    finally:
        store.close()
    if as_json:
        print(json.dumps(rows))
        return
    from trustcli.report import print_pilot

    print_pilot(rows, f"pilot of {loaded.name}: {bots} bots → {data}")


@study_app.command()
def export(
    data: Annotated[Path, typer.Argument(help="The study's data folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write the export to.")],
) -> None:
    """Session logs (kind: session-event), run records (by: human) and answers (CSV)."""
    from trustcli.study.export import export as write

    store = _existing_store(data)
    files = write(store, out)
    store.close()
    logs = sum(name.startswith("sessions/") for name in files)
    print(f"{out}: {logs} session logs, run records, answers.csv, sessions.csv")


@study_app.command()
def score(
    data: Annotated[Path, typer.Argument(help="The study's data folder.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """The paper's Most Common / Matched One / Mean Rank of the agent's explanations."""
    from dataclasses import asdict

    from trustcli.study.export import score as compute

    store = _existing_store(data)
    results = compute(store)
    store.close()
    if as_json:
        print(json.dumps([asdict(r) for r in results]))
        return
    from trustcli.report import print_score

    print_score(results, f"explanations scored against the participants' feedback ({data})")


@study_app.command()
def replay(
    log: Annotated[str, typer.Argument(help="A participant's session log (exported).")],
    study: Annotated[str, typer.Option("--study", help="The study file it was run with.")],
) -> None:
    """Re-run a session from its log and check that it reproduces exactly."""
    from trustcli.study.replay import replay as rerun

    result = rerun(_study(study), log)
    if result.code_then != result.code_now:
        print(f"note: logged with trustcli {result.code_then}, replayed with {result.code_now}")
    if result.exact:
        print(f"{log}: reproduced exactly ({result.events} events, {result.runs} runs)")
        return
    for line in result.differences:
        print(line)
    raise typer.Exit(1)
