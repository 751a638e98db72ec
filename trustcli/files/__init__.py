"""The file boundary: schemas, parsing with located errors, atomic writes, core conversion."""

from trustcli.files.kinds import KINDS
from trustcli.files.load import (
    behavior_data,
    explanation_data,
    feedback_base_data,
    load_behavior,
    load_feedback_base,
    load_pairs,
    load_scenario,
    write_feedback_base,
)
from trustcli.files.read import read_document
from trustcli.files.shipped_files import shipped
from trustcli.files.write import write_atomic, write_document

__all__ = [
    "KINDS",
    "behavior_data",
    "explanation_data",
    "feedback_base_data",
    "load_behavior",
    "load_feedback_base",
    "load_pairs",
    "load_scenario",
    "read_document",
    "shipped",
    "write_atomic",
    "write_document",
    "write_feedback_base",
]
