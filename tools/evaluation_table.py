"""The table of docs/evaluation.md from an evaluation's results.json.

python tools/evaluation_table.py RESULTS.json
"""

from __future__ import annotations

import json
import sys

PAPER = {"expert": "75 % / 91 %", "learned": "61 % / 81 %"}


def cell(entry, percent=True) -> str:
    if entry["mean"] is None:
        return "—"
    if not percent:
        return f"{entry['mean']:.2f} [{entry['ci_low']:.2f}–{entry['ci_high']:.2f}]"
    return f"{entry['mean']:.1f} [{entry['ci_low']:.1f}–{entry['ci_high']:.1f}]"


def p_text(row) -> str:
    ps = [row[m].get("p_vs_baseline") for m in ("most_common", "matched_one", "mean_rank")]
    if any(p is None for p in ps):
        return "—"
    worst = max(ps)
    return "< 10⁻⁶" if worst < 1e-6 else f"{worst:.2g}"


def main(path: str) -> None:
    with open(path, encoding="utf-8") as file:
        results = json.load(file)
    print(
        "| variant | Most Common | Most Common, strict | Matched One | Mean Rank"
        " | p vs Baseline | no candidate | paper MC / M1 |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in results["variants"]:
        paper = "—"
        if r["feedback_base"] == "expert" or (
            r["feedback_base"] == "learned" and r["selector"] != "random" and "fallback" not in r
        ):
            paper = PAPER[r["feedback_base"]]
        nc = r["no_candidates"]["mean"]
        print(
            f"| {r['name']} | {cell(r['most_common'])} | {cell(r['most_common_strict'])}"
            f" | {cell(r['matched_one'])} | {cell(r['mean_rank'], False)} | {p_text(r)}"
            f" | {'—' if nc is None else f'{nc:.1f}'} | {paper} |"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])
