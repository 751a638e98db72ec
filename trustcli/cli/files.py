"""`trust schema` and `trust init`: the file kinds' schemas; the shipped files copied out."""

from __future__ import annotations

import difflib
import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from trustcli.cli.options import OutOption
from trustcli.errors import InputError
from trustcli.files import KINDS, write_atomic
from trustcli.files.preconditions import check_writable
from trustcli.files.shipped_files import SHIPPED, copy_shipped


def schema(
    kind: Annotated[
        str | None,
        typer.Argument(help=f"File kind: {', '.join(KINDS)}. Without one, list the kinds."),
    ] = None,
    out: OutOption = None,
) -> None:
    """Print the JSON Schema of a file kind."""
    if kind is None:
        if out is not None:
            raise InputError("name the KIND whose schema to write", source="--out")
        from trustcli.report import print_kinds

        print_kinds({name: (m.__doc__ or "").strip().splitlines()[0] for name, m in KINDS.items()})
        return
    if kind not in KINDS:
        close = difflib.get_close_matches(kind, list(KINDS), n=1, cutoff=0.6)
        hint = f"did you mean {close[0]}? " if close else ""
        raise InputError(
            f"unknown file kind '{kind}' ({hint}the kinds: {', '.join(KINDS)})", source="KIND"
        )
    text = json.dumps(KINDS[kind].model_json_schema(by_alias=True), indent=2) + "\n"
    if out is not None:
        check_writable(out)
        write_atomic(out, text)
    else:
        sys.stdout.write(text)


def init(
    folder: Annotated[
        Path, typer.Argument(metavar="DIR", help="A new or empty folder to copy them into.")
    ],
) -> None:
    """Copy the shipped scenarios, case bases and examples into DIR, to edit and run."""
    from trustcli.files.preconditions import check_output_folder

    check_output_folder(folder, empty=True)
    copied = copy_shipped(folder)
    print(f"{len(copied)} files → {folder}: {', '.join(f'{p}/' for p in SHIPPED)}")
    print(f"Try: cd {folder} && trust evaluate scenarios/quick.yaml")
