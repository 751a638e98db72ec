"""Write casebases/expert-feedback.yaml: the expert-authored feedback base of the patrol scenario.

The paper's expert gave every relationship exactly one piece of feedback (no redundancy, so
the four selectors agree, §5.3). We author ours the same way, by the rule of thumb in
`RULE`, applied to each of the 80 relationships over speed, padding, scan_time and
scan_distance in which something changed. `make casebases` runs this; the output is checked
in, and tests check that it is complete, not redundant, and what this script writes.

    python tools/author_expert.py [OUT]
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from trustcli.core.feedback import FeedbackBase, FeedbackRelationship  # noqa: E402
from trustcli.files import load_scenario, write_feedback_base  # noqa: E402

RULE = """\
Expert-authored feedback base for the patrol scenario (Floyd & Aha, §5.3: "authored by an
expert"). Each relationship in which something changed has exactly one feedback, so every
selector of Algorithm 1 returns the same one.

A relationship lists one symbol per component, in the order of `components` below:
'<' the value rose from the old behavior to the new, '>' it fell, '=' it stayed.

The rule of thumb: ask what the operator would have had to say for a careful engineer to make
this change, and take the first line that fits:
  1. speed rose                        -> speed           ("go faster")
  2. speed fell                        -> missed-object   (slower, each object stays in
                                                           sensor range for longer)
  3. scan_time rose                    -> false-negative  (a longer scan picks up the trace
                                                           a short one missed)
  4. scan_distance fell                -> false-positive  (from closer, clutter is less
                                                           often mistaken for a threat)
  5. padding rose                      -> safety          ("be careful")
  6. anything else (padding fell, scan_time fell or scan_distance rose: changes that only
     save time)                        -> speed
Regenerate with `make casebases` (tools/author_expert.py); do not edit by hand.
"""


def expert_category(changes: dict[str, str]) -> str:
    """The feedback type the rule of thumb in `RULE` gives a relationship."""
    if changes["speed"] == "<":
        return "speed"
    if changes["speed"] == ">":
        return "missed-object"
    if changes["scan_time"] == "<":
        return "false-negative"
    if changes["scan_distance"] == ">":
        return "false-positive"
    if changes["padding"] == "<":
        return "safety"
    return "speed"


def expert_base(scenario) -> FeedbackBase:
    """One FR per changed relationship, cnt 1, f the category's canonical phrase."""
    names = scenario.space.names
    relationships = []
    for symbols in itertools.product("<=>", repeat=len(names)):
        r = "".join(symbols)
        if set(r) == {"="}:
            continue
        category = scenario.vocabulary.category(expert_category(dict(zip(names, r))))
        relationships.append(FeedbackRelationship(category.phrase, category.name, r, 1))
    order = {name: i for i, name in enumerate(scenario.vocabulary.names)}
    relationships.sort(key=lambda fr: (order[fr.category], fr.relationship))
    return FeedbackBase(names, scenario.vocabulary, relationships)


def main(out: str = "casebases/expert-feedback.yaml") -> None:
    scenario = load_scenario(ROOT / "scenarios" / "patrol.yaml")
    write_feedback_base(out, expert_base(scenario), scenario, header=RULE)


if __name__ == "__main__":
    main(*sys.argv[1:])
