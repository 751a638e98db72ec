"""The table of docs/evaluation.md from an evaluation's results.json.

python tools/evaluation_table.py RESULTS.json
"""

from __future__ import annotations

import json
import sys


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
    # the reference figures the experiment declares (the paper's, for scenarios/paper.yaml);
    # the paper reports its best selectors, so Random and the fallbacks get none
    reference = results["experiment"].get("reference") or {
        "expert": {"most_common": 75, "matched_one": 91},
        "learned": {"most_common": 61, "matched_one": 81},
    }
    for r in results["variants"]:
        paper = "—"
        figures = reference.get(r["feedback_base"] or "")
        if figures and r["selector"] != "random" and "fallback" not in r:
            paper = f"{figures['most_common']:.0f} % / {figures['matched_one']:.0f} %"
        nc = r["no_candidates"]["mean"]
        print(
            f"| {r['name']} | {cell(r['most_common'])} | {cell(r['most_common_strict'])}"
            f" | {cell(r['matched_one'])} | {cell(r['mean_rank'], False)} | {p_text(r)}"
            f" | {'—' if nc is None else f'{nc:.1f}'} | {paper} |"
        )


if __name__ == "__main__":
    main(*sys.argv[1:])
