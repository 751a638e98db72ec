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
