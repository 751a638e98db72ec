"""The evaluation's metrics (paper §5.2).

For one trial, the operator's feedback during the trial is ranked by how often each feedback
type occurred; the agent's explanation (a feedback type, or none when Algorithm 1 found no
candidate) is scored by:

- **Most Common** (lenient): it is the most frequent type (any of them, when several tie for
  most);
- **Most Common, strict**: it is the most frequent type and no other type is given as often
  (a tie for most counts as a miss);
- **Matched One**: it is one of the types the operator used;
- **Rank**: its position in the ranked list, 1 + the number of types given strictly more
  often (tied types share a rank); a type not in the list, or no explanation at all, ranks
  list size + 1.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Score:
    """One explanation scored against one trial's feedback."""

    most_common: bool
    matched_one: bool
    rank: int
    explained: bool
    most_common_strict: bool = False


def score(explained: str | None, feedback: Iterable[str]) -> Score:
    """Score the explained feedback type against the types the operator gave in the trial.

    Examples:
        >>> score("speed", ["speed", "missed-object", "speed"])
        Score(most_common=True, matched_one=True, rank=1, explained=True, most_common_strict=True)
        >>> score("speed", ["speed", "missed-object"]).most_common_strict  # a tie for most
        False
        >>> score("missed-object", ["speed", "missed-object", "speed"])
        Score(most_common=False, matched_one=True, rank=2, explained=True, most_common_strict=False)
        >>> score("safety", ["speed", "missed-object", "speed"]).rank
        3
        >>> score(None, ["speed"])  # doctest: +NORMALIZE_WHITESPACE
        Score(most_common=False, matched_one=False, rank=2, explained=False,
              most_common_strict=False)
    """
    counts = Counter(feedback)
    if explained is None or explained not in counts:
        return Score(False, False, len(counts) + 1, explained is not None)
    mine = counts[explained]
    higher = sum(1 for n in counts.values() if n > mine)
    level = sum(1 for n in counts.values() if n == mine)
    return Score(higher == 0, True, 1 + higher, True, higher == 0 and level == 1)
