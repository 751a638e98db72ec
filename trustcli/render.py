"""Pictures (matplotlib, Agg). Imported only when a picture is asked for."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle

from trustcli.files.write import write_bytes_atomic

OBSTACLE_COLOURS = {
    "building": "#8d8d8d",
    "vehicle": "#4a6fa5",
    "cone": "#f28e2b",
    "box": "#b07aa1",
    "wall": "#555555",
}
GROUND_COLOURS = {"grass": "#cfe8c4"}


#: The picture formats written, by file suffix.
FORMATS = ("png", "svg", "pdf")


def figure_format(path: str | Path) -> str:
    """'png', 'svg' or 'pdf', by the suffix of `path` (ValueError otherwise)."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ValueError(f"a picture is named .png, .svg or .pdf, not '{Path(path).name}'")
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


def draw_world(ax, patrol) -> None:
    """The map: ground, object regions, obstacles, start and goal."""
    world = patrol.world
    w, h = world.size
    ax.add_patch(Rectangle((0, 0), w, h, facecolor="#f4f1ea", edgecolor="#333333", lw=1))
    for g in world.ground:
        x0, y0, x1, y1 = g.rect
        ax.add_patch(
            Rectangle(
                (x0, y0),
                x1 - x0,
                y1 - y0,
                facecolor=GROUND_COLOURS.get(g.kind, "#e0e0d0"),
                lw=0,
                zorder=1,
            )
        )
    for _name, (x0, y0, x1, y1) in world.regions:
        ax.add_patch(
            Rectangle(
                (x0, y0),
                x1 - x0,
                y1 - y0,
                fill=False,
                ls="--",
                lw=0.8,
                edgecolor="#b8860b",
                zorder=2,
            )
        )
    for o in world.obstacles:
        colour = OBSTACLE_COLOURS.get(o.kind, "#777777")
        if o.rect is not None:
            x0, y0, x1, y1 = o.rect
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=colour, zorder=3))
        else:
            x, y, r = o.circle
            ax.add_patch(Circle((x, y), r, facecolor=colour, zorder=3))
    ax.plot(*world.start, marker="s", color="black", ms=7, zorder=6)
    ax.plot(*world.goal, marker="*", color="black", ms=12, zorder=6)
    ax.set_xlim(-1, w + 1)
    ax.set_ylim(-1, h + 1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def render_run(patrol, result, out: str | Path) -> None:
    """One run: the path taken, the objects (truth and what the robot said), contacts and
    the interruption, over the map."""
    figure, ax = plt.subplots(figsize=(10, 7))
    draw_world(ax, patrol)
    if len(result.path):
        ax.plot(result.path[:, 1], result.path[:, 2], color="#d62728", lw=1.4, zorder=5)
    # Objects carry their number only, and the list beside the map says what each was:
    # six labels of two lines each cannot be kept apart on the map itself.
    key = []
    for o in result.objects:
        said = result.said.get(o.index)
        truth = "dangerous" if o.dangerous else "harmless"
        colour = "#c0392b" if o.dangerous else "#27ae60"
        ax.add_patch(
            Circle(
                o.position,
                max(o.appearance.radius_m, 0.25),
                facecolor=colour,
                edgecolor="black",
                lw=0.6,
                zorder=7,
            )
        )
        if said is None:
            verdict = "missed" if o.index in _missed(result) else "not reached"
        else:
            verdict = f"said {said}" + ("" if said == truth else " ✗")
        ax.annotate(
            str(o.index),
            o.position,
            xytext=(5, 5),
            textcoords="offset points",
            fontsize=8,
            fontweight="bold",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": colour, "lw": 0.8},
            zorder=8,
        )
        key.append(f"{o.index}: {o.appearance.name}, {truth}; {verdict}")
    contacts = [e["at"] for e in result.events if e["type"] == "contact"]
    if contacts:
        xs, ys = zip(*contacts)
        ax.scatter(xs, ys, marker="x", color="black", s=50, zorder=9)
    if result.interruption is not None:
        at = next(e["at"] for e in result.events if e["type"] == "interrupted")
        i = result.interruption
        ax.scatter(
            *at,
            marker="X",
            s=160,
            color="#ff00ff",
            edgecolor="black",
            zorder=10,
        )
        ax.annotate(
            f'"{i.phrase}" ({i.category}, t = {i.at_s:.1f} s)',
            at,
            xytext=(8, -14),
            textcoords="offset points",
            fontsize=8,
            color="#8e008e",
            zorder=10,
        )
    values = ", ".join(f"{k}={v}" for k, v in result.behavior.as_dict().items())
    ax.set_title(
        f"run {result.run} (seed {result.seed}), {result.operator}: {result.outcome}"
        f" after {result.duration_s:.1f} s\n{values}",
        fontsize=9,
    )
    handles = [
        *_map_legend(patrol),
        Line2D([], [], color="#d62728", lw=1.4, label="path taken"),
        Line2D([], [], ls="", marker="o", mfc="#c0392b", mec="black", label="object: dangerous"),
        Line2D([], [], ls="", marker="o", mfc="#27ae60", mec="black", label="object: harmless"),
    ]
    if contacts:
        handles.append(Line2D([], [], ls="", marker="x", color="black", label="contact"))
    if result.interruption is not None:
        handles.append(
            Line2D([], [], ls="", marker="X", mfc="#ff00ff", mec="black", ms=9, label="interrupted")
        )
    legend = ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False
    )
    ax.add_artist(legend)
    ax.text(
        1.02,
        0.0,
        "objects (number: appearance, truth; what the robot said)\n" + "\n".join(key),
        transform=ax.transAxes,
        fontsize=7.5,
        va="bottom",
        ha="left",
        family="monospace",
    )
    save_figure(figure, out, dpi=150)


def _map_legend(patrol) -> list:
    """Legend entries for every kind of shape the map draws."""
    world = patrol.world
    handles = [
        Patch(facecolor=OBSTACLE_COLOURS.get(kind, "#777777"), label=kind)
        for kind in dict.fromkeys(o.kind for o in world.obstacles)
    ]
    handles += [
        Patch(facecolor=GROUND_COLOURS.get(kind, "#e0e0d0"), label=f"ground: {kind}")
        for kind in dict.fromkeys(g.kind for g in world.ground)
    ]
    handles += [
        Patch(fill=False, ls="--", edgecolor="#b8860b", label="object region"),
        Line2D([], [], ls="", marker="s", color="black", label="start"),
        Line2D([], [], ls="", marker="*", color="black", ms=10, label="goal"),
    ]
    return handles


def _missed(result) -> set[int]:
    return {e["object"] for e in result.events if e["type"] == "missed"}


def render_trust_estimate(
    estimates,
    trust,
    out,
    title: str = "",
    adaptations: list[int] | None = None,
    labels: list[str] | None = None,
) -> None:
    """Trust_B over the commands, with τ_T and τ_U: the visual explanation the paper's §4
    mentions. `adaptations` are the commands after which the behavior changed (the estimate
    restarts there); without them, where the estimate first reached a threshold is marked."""
    import numpy as np

    figure, ax = plt.subplots(figsize=(9, 4))
    # one more point so the last run's value is a step of its own, not a lone tick
    x = np.arange(len(estimates) + 1)
    y = [*estimates, estimates[-1]] if estimates else []
    ax.step(
        x[: len(y)],
        y,
        where="post",
        color="#1f77b4",
        lw=2.2,
        zorder=4,
        label=r"$\mathrm{Trust}_B$",
    )
    ax.axhline(trust.trustworthy, color="#2ca02c", ls="--", lw=1, label=r"$\tau_T$ (trustworthy)")
    ax.axhline(
        trust.untrustworthy, color="#d62728", ls="--", lw=1, label=r"$\tau_U$ (untrustworthy)"
    )
    ax.axhline(0, color="grey", lw=0.5)
    if adaptations:
        for n, k in enumerate(adaptations):
            ax.axvline(
                k + 0.5, color="#9467bd", lw=1, alpha=0.7, label="adaptation" if n == 0 else None
            )
            if labels:
                ax.annotate(
                    labels[n],
                    (k + 0.5, trust.trustworthy),
                    rotation=90,
                    fontsize=7,
                    va="top",
                    ha="right",
                    color="#6a3d9a",
                )
    else:
        for verdict, colour in (("untrustworthy", "#d62728"), ("trustworthy", "#2ca02c")):
            hits = [k for k, v in enumerate(estimates) if trust.verdict(v) == verdict]
            if hits:
                ax.scatter(
                    [hits[0]],
                    [estimates[hits[0]]],
                    s=60,
                    color=colour,
                    zorder=5,
                    label=f"first {verdict}",
                )
    ax.set_xlabel("after run")
    ax.set_ylabel(r"$\mathrm{Trust}_B$")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    save_figure(figure, out)


def _bars(ax, rows, metric, offset, width, label, colour, bottom=0.0):
    import numpy as np

    means = [r[metric]["mean"] if r[metric]["mean"] is not None else bottom for r in rows]
    low = [max(0.0, m - (r[metric]["ci_low"] or m)) for m, r in zip(means, rows)]
    high = [max(0.0, (r[metric]["ci_high"] or m) - m) for m, r in zip(means, rows)]
    x = np.arange(len(rows)) + offset
    ax.bar(
        x,
        [m - bottom for m in means],
        width,
        bottom=bottom,
        yerr=[low, high],
        capsize=3,
        label=label,
        color=colour,
    )
    return x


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


def render_evaluation(results: dict, out_dir, fmt: str = "png") -> None:
    """fig1 (Most Common and Matched One, as the paper's Figure 1) and fig2 (Mean Rank, as
    Figure 2): bars with 95% intervals across repetitions, the reference figures the
    experiment declares as marks, n in the caption. PNG at 300 dpi, or SVG or PDF."""
    import numpy as np

    rows, labels, notes = _merge_identical(results["variants"])
    reps = results["repetitions"]
    scored = sum(r["scored"] for r in reps)
    caption = (
        f"n = {len(reps)} repetitions × {results['trials_per_repetition']} trials started,"
        f" {scored:,} untrustworthy trials scored; bars: mean, whiskers: 95% interval"
        " across repetitions"
    )
    if len(reps) < 3:
        caption += " (not meaningful with fewer than 3 repetitions)"
    caption = "\n".join([caption, *notes])
    width = max(8, 1.1 * len(rows))
    figure, ax = plt.subplots(figsize=(width, 4.8))
    x_mc = _bars(ax, rows, "most_common", -0.2, 0.4, "Most Common", "#4c72b0")
    x_m1 = _bars(ax, rows, "matched_one", 0.2, 0.4, "Matched One", "#dd8452")
    reference = results["experiment"].get("reference") or {}
    marked = False
    for k, row in enumerate(rows):
        figures = reference.get(row["feedback_base"] or "")
        if figures and row["selector"] != "random" and not row.get("fallback"):
            for x, metric in ((x_mc[k], "most_common"), (x_m1[k], "matched_one")):
                ax.plot(
                    [x - 0.2, x + 0.2],
                    [figures[metric]] * 2,
                    color="#c51b7d",
                    ls=(0, (2, 1)),
                    lw=2.2,
                    zorder=5,
                    label=None if marked else "reference (declared by the experiment)",
                )
                marked = True
    ax.set_xticks(np.arange(len(rows)), labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("% of scored trials")
    ax.set_ylim(0, 100)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_title("Explanations matching the operator's feedback", fontsize=10)
    ax.set_xlabel(caption, fontsize=7.5, loc="left")  # right under the labels, however long
    save_figure(figure, Path(out_dir) / f"fig1.{fmt}", dpi=300)
    figure, ax = plt.subplots(figsize=(width, 4.8))
    _bars(ax, rows, "mean_rank", 0.0, 0.6, "Mean Rank", "#55a868", bottom=1.0)
    ax.set_xticks(np.arange(len(rows)), labels, rotation=30, ha="right", fontsize=8)
    highest = max((r["mean_rank"]["ci_high"] or 1.0) for r in rows)
    ax.set_ylim(1, max(2.0, highest + 0.25))  # from the best rank, 1; the top is the data's
    ax.set_ylabel("mean rank (1 is best)")
    ax.set_title("Rank of the explanation among the trial's feedback", fontsize=10)
    ax.set_xlabel(caption, fontsize=7.5, loc="left")
    save_figure(figure, Path(out_dir) / f"fig2.{fmt}", dpi=300)
    render_budget(results, out_dir, fmt)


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


def render_budget(results: dict, out_dir, fmt: str = "png") -> None:
    """fig3 (PNG at 300 dpi, or SVG or PDF): Most Common and Matched One against the pieces
    of feedback learned, one line per selector, with the expert and the ceiling as horizontal
    lines. Drawn only when the experiment has learned bases of at least two sizes."""
    from pathlib import Path

    series = budget_series(results)
    if not series or max(len({p for p, _ in s}) for s in series.values()) < 2:
        return
    rows = {r["name"]: r for r in results["variants"]}
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    for ax, metric, title in zip(
        axes, ("most_common", "matched_one"), ("Most Common", "Matched One"), strict=True
    ):
        for selector, points in series.items():
            xs = [p for p, _ in points]
            means = [r[metric]["mean"] for _, r in points]
            low = [m - r[metric]["ci_low"] for m, (_, r) in zip(means, points, strict=True)]
            high = [r[metric]["ci_high"] - m for m, (_, r) in zip(means, points, strict=True)]
            ax.errorbar(xs, means, yerr=[low, high], marker="o", capsize=3, label=selector)
        for name, colour, style in (
            ("expert/highest-count", "black", "--"),
            ("ceiling", "#7f7f7f", ":"),
        ):
            if name in rows and rows[name][metric]["mean"] is not None:
                ax.axhline(rows[name][metric]["mean"], color=colour, ls=style, label=name)
        ax.set_xscale("log")
        ax.set_xlabel("pieces of feedback learned (Σ cnt of the base)")
        ax.set_ylabel("% of trials")
        ax.set_title(title, fontsize=10)
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    figure.suptitle("Learned feedback bases by learning budget (95% intervals)", fontsize=10)
    save_figure(figure, Path(out_dir) / f"fig3.{fmt}", dpi=300)
