"""Pictures (matplotlib, Agg). Imported only when a picture is asked for."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Rectangle

from trustcli.files.io import write_bytes_atomic

OBSTACLE_COLOURS = {
    "building": "#8d8d8d",
    "vehicle": "#4a6fa5",
    "cone": "#f28e2b",
    "box": "#b07aa1",
    "wall": "#555555",
}
GROUND_COLOURS = {"grass": "#cfe8c4"}


def save_figure(figure, out: str | Path) -> None:
    """Write a figure as PNG atomically, then close it."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight", metadata={"Software": None})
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
    ax.annotate("start", world.start, xytext=(4, -10), textcoords="offset points", fontsize=8)
    ax.plot(*world.goal, marker="*", color="black", ms=12, zorder=6)
    ax.annotate("goal", world.goal, xytext=(6, 2), textcoords="offset points", fontsize=8)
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
        ax.plot(
            result.path[:, 1],
            result.path[:, 2],
            color="#d62728",
            lw=1.4,
            zorder=5,
            label="path taken",
        )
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
            f"{o.index}: {o.appearance.name}\n{truth}, {verdict}",
            o.position,
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=7,
            zorder=8,
        )
    contacts = [e["at"] for e in result.events if e["type"] == "contact"]
    if contacts:
        xs, ys = zip(*contacts)
        ax.scatter(xs, ys, marker="x", color="black", s=50, zorder=9, label="contact")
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
            label="interrupted",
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
    ax.legend(loc="upper left", fontsize=8)
    save_figure(figure, out)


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
    x = np.arange(len(estimates))
    ax.step(x, estimates, where="post", color="#1f77b4", lw=1.6, label="Trust_B")
    ax.axhline(trust.trustworthy, color="#2ca02c", ls="--", lw=1, label="τ_T (trustworthy)")
    ax.axhline(trust.untrustworthy, color="#d62728", ls="--", lw=1, label="τ_U (untrustworthy)")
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
    ax.set_xlabel("command")
    ax.set_ylabel("Trust_B")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="best")
    save_figure(figure, out)


def _bars(ax, rows, metric, offset, width, label, colour):
    import numpy as np

    means = [r[metric]["mean"] or 0.0 for r in rows]
    low = [max(0.0, (r[metric]["mean"] or 0.0) - (r[metric]["ci_low"] or 0.0)) for r in rows]
    high = [max(0.0, (r[metric]["ci_high"] or 0.0) - (r[metric]["mean"] or 0.0)) for r in rows]
    x = np.arange(len(rows)) + offset
    ax.bar(x, means, width, yerr=[low, high], capsize=3, label=label, color=colour)


def render_evaluation(results: dict, out_dir) -> None:
    """fig1.png (Most Common and Matched One, as the paper's Figure 1) and fig2.png (Mean
    Rank, as Figure 2), bars with 95% intervals across repetitions."""
    from pathlib import Path

    import numpy as np

    rows = results["variants"]
    names = [r["name"] for r in rows]
    figure, ax = plt.subplots(figsize=(max(8, 1.1 * len(rows)), 4.5))
    _bars(ax, rows, "most_common", -0.2, 0.4, "Most Common", "#4c72b0")
    _bars(ax, rows, "matched_one", 0.2, 0.4, "Matched One", "#dd8452")
    ax.set_xticks(np.arange(len(rows)), names, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("% of trials")
    ax.set_ylim(0, 100)
    ax.legend()
    ax.set_title("Explanations matching the operator's feedback (95% intervals)", fontsize=10)
    save_figure(figure, Path(out_dir) / "fig1.png")
    figure, ax = plt.subplots(figsize=(max(8, 1.1 * len(rows)), 4.5))
    _bars(ax, rows, "mean_rank", 0.0, 0.6, "Mean Rank", "#55a868")
    ax.set_xticks(np.arange(len(rows)), names, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("mean rank (lower is better)")
    ax.set_title("Rank of the explanation among the trial's feedback (95% intervals)", fontsize=10)
    save_figure(figure, Path(out_dir) / "fig2.png")
    render_budget(results, out_dir)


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


def render_budget(results: dict, out_dir) -> None:
    """fig3.png: Most Common and Matched One against the pieces of feedback learned, one line
    per selector, with the expert and the ceiling as horizontal lines. Drawn only when the
    experiment has learned bases of at least two sizes."""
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
    axes[0].legend(fontsize=7, loc="lower right")
    figure.suptitle("Learned feedback bases by learning budget (95% intervals)", fontsize=10)
    save_figure(figure, Path(out_dir) / "fig3.png")
