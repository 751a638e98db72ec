"""What every picture shares: the Agg backend, the formats, and writing a figure so the
same results give the same bytes."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from trustcli.files.preconditions import PICTURE_FORMATS, PICTURE_NAMES
from trustcli.files.write import write_bytes_atomic

#: The picture formats written, by file suffix.
FORMATS = PICTURE_FORMATS


def figure_format(path: str | Path) -> str:
    """'png', 'svg' or 'pdf', by the suffix of `path` (ValueError otherwise)."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ValueError(f"a picture is named {PICTURE_NAMES}, not '{Path(path).name}'")
    return suffix


def save_figure(figure, out: str | Path, dpi: int = 110) -> None:
    """Write a figure atomically in the format its suffix names (PNG at `dpi`), then close it.

    Metadata that changes from run to run (creation dates, the software version) is left
    out, so the same results give the same bytes.
    """
    fmt = figure_format(out)
    metadata = {
        "png": {"Software": None},
        "svg": {"Date": None, "Creator": None},
        "pdf": {"CreationDate": None, "Producer": None, "Creator": None},
    }[fmt]
    buffer = io.BytesIO()
    if fmt == "svg":
        with matplotlib.rc_context({"svg.hashsalt": "trust"}):
            figure.savefig(buffer, format=fmt, bbox_inches="tight", metadata=metadata)
    else:
        figure.savefig(buffer, format=fmt, dpi=dpi, bbox_inches="tight", metadata=metadata)
    plt.close(figure)
    write_bytes_atomic(out, buffer.getvalue())
