"""The one exception type for a user's mistake.

Every check of user input (a file, an option, an inline behavior) raises `InputError`. The
command line turns it into one line on stderr and exit code 2; Python callers catch it like
any `ValueError`.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: names where it came from, where in it, and what is wrong.

    Args:
        problem: what is wrong, as a sentence fragment ("unknown component 'sped'").
        source: the file or option the input came from ("scenarios/patrol.yaml", "--from").
        place: where in it ("line 12, column 5", "relationships[3].category"), if known.
        loc: the path to the offending item inside a parsed document (("relationships", 3,
            "category")), for the file layer to turn into a line number; relative to
            whatever the raiser was handed.

    Examples:
        >>> str(InputError("unknown component 'sped'", source="b.yaml", place="values.sped"))
        "b.yaml: values.sped: unknown component 'sped'"
    """

    def __init__(
        self,
        problem: str,
        source: str | None = None,
        place: str | None = None,
        loc: tuple[str | int, ...] = (),
    ):
        self.problem = problem
        self.source = source
        self.place = place
        self.loc = loc
        super().__init__(str(self))

    def __str__(self) -> str:
        place = self.place or format_loc(self.loc)
        return ": ".join(part for part in (self.source, place, self.problem) if part)

    def within(self, source: str | None = None, place: str | None = None) -> InputError:
        """The same problem, located: fills in the source and place where still unknown."""
        return InputError(self.problem, self.source or source, self.place or place, self.loc)

    def under(self, *prefix: str | int) -> InputError:
        """The same problem, its `loc` seen from one level up (prefix prepended)."""
        return InputError(self.problem, self.source, self.place, (*prefix, *self.loc))


def check_count(name: str, value: object, least: int) -> None:
    """InputError unless `value` is a whole number ≥ `least` (a bool is not one); its place is
    `name`, for a caller that took the value from an option or a field to name that instead."""
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise InputError(f"must be a whole number ≥ {least}, not {value!r}", place=name)


class Stopped(Exception):
    """A run stopped before its end, by a signal or a fault outside the input (a lost
    cluster): what it saved is named in the message. `code` is the command line's exit code
    (130 for Ctrl-C, 143 for SIGTERM, 1 otherwise)."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


class WriteFailed(Stopped):
    """A file could not be written (the disk full, a quota, an I/O error): nothing half
    written is left, and the message names the file and the system's reason. Exit code 1."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: cannot be written ({reason})", 1)
        self.path = path


def missing_extra(extra: str, missing: str | None, source: str | None = None) -> InputError:
    """The refusal of a command whose optional part (`extra`, e.g. "study") is not installed,
    with an install line that works however trustcli was installed: the extra's own
    requirements, as this install's metadata lists them (trustcli itself is not on PyPI, so
    `pip install 'trustcli[study]'` would find nothing), and the clone's editable form."""
    from importlib import metadata

    try:
        requires = metadata.requires("trustcli") or []
    except metadata.PackageNotFoundError:  # run from a source tree that was never installed
        requires = []
    marker = f'extra == "{extra}"'
    wanted = [r.split(";")[0].strip() for r in requires if marker in r.replace("'", '"')]
    packages = " ".join(f"'{r}'" for r in wanted) if wanted else f"the '{extra}' extra"
    what = f" ({missing} is missing)" if missing else ""
    return InputError(
        f"needs the '{extra}' extra{what}: pip install {packages}"
        f" (or, in a clone of trust, pip install -e '.[{extra}]')",
        source=source,
    )


def format_loc(loc: tuple[str | int, ...]) -> str:
    """A document path as people write it.

    Examples:
        >>> format_loc(("relationships", 3, "category"))
        'relationships[3].category'
    """
    text = ""
    for item in loc:
        text += f"[{item}]" if isinstance(item, int) else f".{item}" if text else str(item)
    return text


def one_line(text: str) -> str:
    r"""`text` safe to print as one terminal line: every character that could end the line,
    move the cursor or restyle the terminal (C0 and C1 controls, ESC, U+2028/U+2029, the
    format characters such as bidirectional overrides) written as its escape, so a string a
    user gave (an option, a file name, a value quoted back) can never forge a second line.

    Examples:
        >>> one_line("speed=1.0\nerror: forged")
        'speed=1.0\\nerror: forged'
        >>> one_line("\x1b[31mred\u2028")
        '\\x1b[31mred\\u2028'
    """
    if text.isprintable():  # the common case: nothing to escape
        return text
    out = []
    for ch in text:
        if ch.isprintable() or ch == " ":
            out.append(ch)
        elif ch in "\n\t\r":
            out.append(repr(ch)[1:-1])
        else:
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")
    return "".join(out)
