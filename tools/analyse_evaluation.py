"""Where explanations go wrong: a confusion table of one variant's explanations against the
most common feedback of each scored trial, from an evaluation's repetition files.

    python tools/analyse_evaluation.py DIR [VARIANT ...]
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path


def main(folder: str, *variants: str) -> None:
    trials = []
    for path in sorted(Path(folder, "repetitions").glob("repetition-*.json")):
        trials.extend(json.loads(path.read_text())["trials"])
    scored = [t for t in trials if t["outcome"] == "untrustworthy"]
    print(f"{len(trials)} trials, {len(scored)} scored")
    most = Counter()
    for t in scored:
        counts = Counter(t["feedback"])
        top = max(counts.values()) if counts else 0
        for category in sorted(c for c, n in counts.items() if n == top):
            most[category] += 1 / sum(1 for n in counts.values() if n == top)
    print("most common feedback of a trial (ties split):")
    for category, n in most.most_common():
        print(f"  {category:16} {n / len(scored):6.1%}")
    for variant in variants or ("expert/highest-count", "learned/highest-count"):
        table = Counter()
        for t in scored:
            counts = Counter(t["feedback"])
            top = max(counts.values()) if counts else 0
            truth = "/".join(sorted(c for c, n in counts.items() if n == top)) or "(none)"
            table[(t["scores"][variant]["explained"] or "(no candidate)", truth)] += 1
        print(f"\n{variant}: explained → most common feedback, share of scored trials")
        for (explained, truth), n in table.most_common(12):
            mark = "✓" if explained in truth.split("/") else " "
            print(f"  {mark} {explained:16} → {truth:32} {n / len(scored):6.1%}")


if __name__ == "__main__":
    main(*sys.argv[1:])
