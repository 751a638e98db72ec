"""Questionnaire templates a study file may name instead of listing the items.

- ``jian-12``: the 12-item checklist for trust between people and automation of Jian, Bisantz
  and Drury (2000), "Foundations for an empirically determined scale of trust in automated
  systems", Int. J. Cognitive Ergonomics 4(1); each item rated 1 (not at all) – 7 (extremely).
  Items 1–5 are worded as distrust: reverse them before summing.
- ``trust-rating``: one rating of trust in the robot, 0–100 %.
"""

from __future__ import annotations

from typing import Any

_JIAN = (
    "The system is deceptive.",
    "The system behaves in an underhanded manner.",
    "I am suspicious of the system's intent, action, or outputs.",
    "I am wary of the system.",
    "The system's actions will have a harmful or injurious outcome.",
    "I am confident in the system.",
    "The system provides security.",
    "The system has integrity.",
    "The system is dependable.",
    "The system is reliable.",
    "I can trust the system.",
    "I am familiar with the system.",
)

TEMPLATES: dict[str, list[dict[str, Any]]] = {
    "jian-12": [
        {
            "id": f"jian_{k:02d}",
            "type": "scale",
            "text": text,
            "min": 1,
            "max": 7,
            "labels": ["not at all", "extremely"],
        }
        for k, text in enumerate(_JIAN, start=1)
    ],
    "trust-rating": [
        {
            "id": "trust_percent",
            "type": "percent",
            "text": "How much do you trust the robot right now?",
        }
    ],
}
