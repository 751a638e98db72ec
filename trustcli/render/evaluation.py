"""The evaluation's figures: the paper's Figures 1 and 2 (fig1, fig2) and the learning
budget (fig3)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import trustcli.render.common as common

METRIC_STYLES = {
    "most_common": {"label": "Most Common", "color": "#4c72b0", "hatch": ""},
    "matched_one": {"label": "Matched One", "color": "#dd8452", "hatch": "////"},
    "mean_rank": {"label": "Mean Rank", "color": "#55a868", "hatch": ""},
}
#: Bar groups up to which the variants stand side by side (as the paper's figures); more are
#: drawn as horizontal bars, whose labels stay level and readable at a column's width.
MAX_UPRIGHT_GROUPS = 8


def _bars(ax, rows, metric, offset, width, upright, bottom=0.0):
    """One bar per row for `metric`, with its 95% interval, at positions 0, 1, … + offset
    (along x when `upright`, else along y)."""
    import numpy as np

    style = METRIC_STYLES[metric]
    means = [r[metric]["mean"] if r[metric]["mean"] is not None else bottom for r in rows]
    low = [max(0.0, m - (r[metric]["ci_low"] or m)) for m, r in zip(means, rows)]
    high = [max(0.0, (r[metric]["ci_high"] or m) - m) for m, r in zip(means, rows)]
    at = np.arange(len(rows)) + offset
    common = {
        "label": style["label"],
        "color": style["color"],
        "hatch": style["hatch"],
        "edgecolor": "white",  # the hatch's colour: white lines over the bar's
        "linewidth": 0,
        "error_kw": {"elinewidth": 0.8, "capthick": 0.8},
        "capsize": 2,
    }
    lengths = [m - bottom for m in means]
    if upright:
        ax.bar(at, lengths, width, bottom=bottom, yerr=[low, high], **common)
    else:
        ax.barh(at, lengths, width, left=bottom, xerr=[low, high], **common)
    return at


def _merge_identical(rows: list[dict]) -> tuple[list[dict], list[str], list[str]]:
    """The variants to draw, their labels, and notes: the selectors of one feedback base whose
    results agree in every metric and repetition (as an expert base with one feedback per
    relationship makes them) become one bar."""
    drawn, labels, notes = [], [], []
    seen: set[str] = set()
    metrics = ("most_common", "matched_one", "mean_rank")
    for row in rows:
        if row["name"] in seen:
            continue
        base = row["feedback_base"]
        same = [
            other
            for other in rows
            if base is not None
            and other["feedback_base"] == base
            and other.get("fallback") == row.get("fallback")
            and all(other[m]["per_repetition"] == row[m]["per_repetition"] for m in metrics)
        ]
        seen.update(o["name"] for o in same)
        drawn.append(row)
        of_base = [o for o in rows if o["feedback_base"] == base and not o.get("fallback")]
        if len(same) > 1 and len(same) == len(of_base):
            labels.append(f"{base} (all {len(same)} selectors)")
            notes.append(
                f"{base}: its {len(same)} selectors gave identical results in every repetition"
                ", drawn as one bar"
            )
        elif len(same) > 1:
            labels.append(" = ".join([same[0]["name"], *(o["selector"] for o in same[1:])]))
            notes.append(f"{labels[-1]}: identical results in every repetition, drawn as one bar")
        else:
            labels.append(row["name"])
    return drawn, labels, notes


def _drawn(results: dict, options) -> tuple[list[dict], list[str], list[str]]:
    """The rows the figures draw (those `options` chose, in its order), their labels, notes."""
    rows = results["variants"]
    if options.variants is not None:
        by_name = {r["name"]: r for r in rows}
        rows = [by_name[n] for n in options.variants if n in by_name]
    drawn, labels, notes = _merge_identical(rows)
    preset = [options.label(r["name"]) for r in drawn]
    labels = [p or label for p, label in zip(preset, labels, strict=True)]
    return drawn, labels, notes


def _caption(results: dict, notes: list[str], width_in: float, fontsize: float) -> str:
    """n, what bars and whiskers are, and the notes, wrapped to the figure's width."""
    import textwrap

    reps = results["repetitions"]
    scored = sum(r["scored"] for r in reps)
    caption = (
        f"n = {len(reps)} repetitions × {results['trials_per_repetition']} trials started,"
        f" {scored:,} untrustworthy trials scored; bars: mean, whiskers: 95% interval"
        " across repetitions"
    )
    if len(reps) < 3:
        caption += " (not meaningful with fewer than 3 repetitions)"
    # a character of the sans-serif font is about 0.6 of its size wide, spaces included
    chars = max(30, int(width_in * 72 / (0.6 * fontsize)))
    return "\n".join(textwrap.fill(line, chars) for line in [caption, *notes])


def _bar_figure(rows, labels, options):
    """A figure of `options.width_in` for `rows`, upright or lying, and whether upright."""
    upright = len(rows) <= MAX_UPRIGHT_GROUPS
    width = options.width_in
    # upright: about the paper's proportions; lying: two bars of a row about 9 pt thick each
    height = min(max(0.7 * width, 2.4), 5.0) if upright else 0.9 + 0.3 * len(rows)
    return (*plt.subplots(figsize=(width, height)), upright)


def _caption_below(figure, ax, text: str, fontsize: float) -> None:
    """`text` left-aligned under everything the axes draw (tick labels however long); the
    saved picture's tight box takes it in."""
    renderer = figure.canvas.get_renderer()
    box = ax.get_tightbbox(renderer).transformed(figure.transFigure.inverted())
    figure.text(box.x0, box.y0 - 0.01, text, fontsize=fontsize, va="top", ha="left")


def _variant_axis(ax, labels, upright, fontsize):
    import numpy as np

    at = np.arange(len(labels))
    if upright:
        ax.set_xticks(
            at,
            labels,
            rotation=30 if len(labels) > 3 else 0,
            ha="right" if len(labels) > 3 else "center",
            fontsize=fontsize,
            rotation_mode="anchor",
        )
    else:
        ax.set_yticks(at, labels, fontsize=fontsize)
        ax.set_ylim(len(labels) - 0.5, -0.5)  # the first variant on top, as in the table


def render_evaluation(results: dict, out_dir, fmt: str = "png", options=None) -> list[Path]:
    """fig1 (Most Common and Matched One, as the paper's Figure 1) and fig2 (Mean Rank, as
    Figure 2), and fig3 when there is a learning-budget curve: bars with 95% intervals across
    repetitions, the reference figures the experiment declares as marks, n in the caption.
    PNG at 300 dpi, or SVG or PDF, `options.width_in` wide (a column, 3.5 in, by default).
    Returns the files written."""
    from trustcli.evaluation.figures import FigureOptions

    options = options or FigureOptions()
    rows, labels, notes = _drawn(results, options)
    fontsize = 7.0 if options.width_in < 5 else 8.0
    caption = _caption(results, notes, options.width_in, fontsize - 0.5)
    out_dir = Path(out_dir)
    written = []

    figure, ax, upright = _bar_figure(rows, labels, options)
    at_mc = _bars(ax, rows, "most_common", -0.2, 0.4, upright)
    at_m1 = _bars(ax, rows, "matched_one", 0.2, 0.4, upright)
    reference = results["experiment"].get("reference") or {}
    marked = False
    for k, row in enumerate(rows):
        figures = reference.get(row["feedback_base"] or "")
        if figures and row["selector"] != "random" and not row.get("fallback"):
            for at, metric in ((at_mc[k], "most_common"), (at_m1[k], "matched_one")):
                span, value = [at - 0.2, at + 0.2], [figures[metric]] * 2
                ax.plot(
                    *((span, value) if upright else (value, span)),
                    color="#c51b7d",
                    ls=(0, (2, 1)),
                    lw=1.8,
                    zorder=5,
                    label=None if marked else "reference",
                )
                marked = True
    _variant_axis(ax, labels, upright, fontsize)
    value_axis = ax.set_ylim if upright else ax.set_xlim
    value_axis(0, 100)
    (ax.set_ylabel if upright else ax.set_xlabel)("% of scored trials", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    ax.legend(
        fontsize=fontsize,
        loc="lower left",
        bbox_to_anchor=(0.0, 1.0),
        ncol=3,
        frameon=False,
        handlelength=1.6,
        columnspacing=1.0,
    )
    ax.set_title("Explanations matching the operator's feedback", fontsize=fontsize + 1, pad=16)
    _caption_below(figure, ax, caption, fontsize - 0.5)
    written.append(out_dir / f"fig1.{fmt}")
    common.save_figure(figure, written[-1], dpi=300)

    figure, ax, upright = _bar_figure(rows, labels, options)
    _bars(ax, rows, "mean_rank", 0.0, 0.6, upright, bottom=1.0)
    _variant_axis(ax, labels, upright, fontsize)
    highest = max((r["mean_rank"]["ci_high"] or 1.0) for r in rows)
    value_axis = ax.set_ylim if upright else ax.set_xlim
    value_axis(1, max(2.0, highest + 0.25))  # from the best rank, 1; the top is the data's
    (ax.set_ylabel if upright else ax.set_xlabel)("mean rank (1 is best)", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    ax.set_title("Rank of the explanation among the trial's feedback", fontsize=fontsize + 1)
    _caption_below(figure, ax, caption, fontsize - 0.5)
    written.append(out_dir / f"fig2.{fmt}")
    common.save_figure(figure, written[-1], dpi=300)
    budget = render_budget(results, out_dir, fmt, options)
    return written + ([budget] if budget else [])


def budget_series(results: dict) -> dict[str, list[tuple[int, dict]]]:
    """The learning-budget curve's points: per selector, (pieces of feedback, variant row)
    for every learned base (`learned`, `learned-N`) without a fallback, by pieces."""
    series: dict[str, list[tuple[int, dict]]] = {}
    for r in results["variants"]:
        base = r.get("feedback_base") or ""
        learned = base == "learned" or base.startswith("learned-")
        if learned and "fallback" not in r and r.get("feedback_pieces") is not None:
            series.setdefault(r["selector"], []).append((r["feedback_pieces"], r))
    return {k: sorted(v, key=lambda p: p[0]) for k, v in series.items()}


#: The learning-budget curve's selectors: a marker and a line style each, besides a colour.
SELECTOR_STYLES = {
    "highest-count": ("o", "-"),
    "highest-group-count": ("s", "--"),
    "mean-group-count": ("^", "-."),
    "random": ("D", ":"),
}


def render_budget(results: dict, out_dir, fmt: str = "png", options=None) -> Path | None:
    """fig3 (PNG at 300 dpi, or SVG or PDF): Most Common and Matched One against the pieces
    of feedback learned, one line per selector, with the expert and each metric's ceiling as
    horizontal lines. Drawn (and its path returned) only when the variants drawn hold learned
    bases of at least two sizes; None otherwise."""
    from trustcli.evaluation.comparators import CEILINGS
    from trustcli.evaluation.figures import FigureOptions

    options = options or FigureOptions()
    if options.variants is not None:
        chosen = set(options.variants)
        results = {**results, "variants": [r for r in results["variants"] if r["name"] in chosen]}
    series = budget_series(results)
    if not series or max(len({p for p, _ in s}) for s in series.values()) < 2:
        return None
    rows = {r["name"]: r for r in results["variants"]}
    width = options.width_in
    fontsize = 7.0 if width < 5 else 8.0
    stacked = width < 5  # a column's width takes the two panels one above the other
    figure, axes = plt.subplots(
        2 if stacked else 1,
        1 if stacked else 2,
        figsize=(width, 4.6 if stacked else 0.45 * width),
        sharex=True,
    )
    for ax, metric, title in zip(
        axes, ("most_common", "matched_one"), ("Most Common", "Matched One"), strict=True
    ):
        for k, (selector, points) in enumerate(series.items()):
            marker, line = SELECTOR_STYLES.get(selector, ("vP*X"[k % 4], "-"))
            xs = [p for p, _ in points]
            means = [r[metric]["mean"] for _, r in points]
            low = [m - r[metric]["ci_low"] for m, (_, r) in zip(means, points, strict=True)]
            high = [r[metric]["ci_high"] - m for m, (_, r) in zip(means, points, strict=True)]
            ax.errorbar(
                xs,
                means,
                yerr=[low, high],
                marker=marker,
                ls=line,
                ms=4,
                lw=1,
                capsize=2,
                label=selector,
            )
        ceiling = next((n for n, m in CEILINGS.items() if m == metric), "ceiling")
        for name, label, colour, style in (
            ("expert/highest-count", "expert/highest-count", "black", (0, (5, 2))),
            # one legend for both panels: each panel's line is its own metric's ceiling
            (
                ceiling,
                "the panel's ceiling",
                "#7f7f7f",
                (0, (1, 1.5)),
            ),
        ):
            if name in rows and rows[name][metric]["mean"] is not None:
                ax.axhline(rows[name][metric]["mean"], color=colour, ls=style, lw=1, label=label)
        ax.set_xscale("log")
        ax.set_ylabel("% of scored trials", fontsize=fontsize)
        ax.set_title(title, fontsize=fontsize + 0.5)
        ax.tick_params(labelsize=fontsize)
    axes[-1].set_xlabel("pieces of feedback learned (Σ cnt of the base)", fontsize=fontsize)
    entries = {}  # label → handle, over both panels (a ceiling may be in one only)
    for ax in axes:
        entries.update(zip(*reversed(ax.get_legend_handles_labels()), strict=True))
    figure.legend(
        list(entries.values()),
        list(entries),
        fontsize=fontsize - 0.5,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=3,
        frameon=False,
    )
    figure.suptitle(
        "Learned feedback bases by learning budget (95% intervals)", fontsize=fontsize + 1
    )
    figure.tight_layout()
    path = Path(out_dir) / f"fig3.{fmt}"
    common.save_figure(figure, path, dpi=300)
    return path
