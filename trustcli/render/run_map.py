"""The run's path over the map (`trust simulate --render`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle

import trustcli.render.common as common

OBSTACLE_COLOURS = {
    "building": "#8d8d8d",
    "vehicle": "#4a6fa5",
    "cone": "#f28e2b",
    "box": "#b07aa1",
    "wall": "#555555",
}
GROUND_COLOURS = {"grass": "#cfe8c4"}
#: Obstacle kinds told apart by a hatch as well as a colour (a kind not listed: none).
OBSTACLE_HATCHES = {"vehicle": "////", "cone": "....", "box": "xx", "wall": "\\\\\\\\"}
#: An object's hidden label, by colour and by marker: dangerous ones are triangles.
OBJECT_STYLES = {
    True: {"facecolor": "#c0392b", "marker": "^", "label": "dangerous"},
    False: {"facecolor": "#27ae60", "marker": "o", "label": "harmless"},
}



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
            shape = Rectangle((x0, y0), x1 - x0, y1 - y0)
        else:
            x, y, r = o.circle
            shape = Circle((x, y), r)
        hatch = OBSTACLE_HATCHES.get(o.kind)
        shape.set(
            facecolor=colour, hatch=hatch, edgecolor="white" if hatch else colour, lw=0, zorder=3
        )
        ax.add_patch(shape)
    ax.plot(*world.start, marker="s", color="black", ms=7, zorder=6)
    ax.plot(*world.goal, marker="*", color="black", ms=12, zorder=6)
    ax.set_xlim(-1, w + 1)
    ax.set_ylim(-1, h + 1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


#: From this width [in] the legend and the objects' key stand beside the map; below it, under.
SIDE_KEY_WIDTH = 6.0


def render_run(patrol, result, out: str | Path, width_in: float = 3.5) -> None:
    """One run: the path taken, the objects (truth and what the robot said), contacts and
    the interruption, over the map. `width_in`: the figure's width [in] (a column's by
    default; the legend and the key go under the map below SIDE_KEY_WIDTH)."""
    side = width_in >= SIDE_KEY_WIDTH
    fontsize = 8.0 if side else 6.0
    w, h = patrol.world.size
    map_width = width_in * (0.62 if side else 1.0)
    figure, ax = plt.subplots(figsize=(width_in, map_width * h / w + 0.5))
    draw_world(ax, patrol)
    if len(result.path):
        ax.plot(result.path[:, 1], result.path[:, 2], color="#d62728", lw=1.4, zorder=5)
    # Objects carry their number only, and the list beside the map says what each was:
    # six labels of two lines each cannot be kept apart on the map itself.
    key = []
    for o in result.objects:
        said = result.said.get(o.index)
        style = OBJECT_STYLES[bool(o.dangerous)]
        truth, colour = style["label"], style["facecolor"]
        # a marker, not the object's own size: a 0.25 m object is a speck on a 90 m map
        ax.scatter(
            *o.position,
            marker=style["marker"],
            s=28,
            color=colour,
            edgecolor="black",
            lw=0.6,
            zorder=7,
        )
        if said is None:
            verdict = "missed" if o.index in _missed(result) else "not reached"
        else:
            verdict = f"said {said}" + ("" if said == truth else " ✗")
        ax.annotate(
            str(o.index),
            o.position,
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=fontsize,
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
        right = at[0] > patrol.world.size[0] / 2  # the words on the side with room
        ax.annotate(
            f'"{i.phrase}" ({i.category}, t = {i.at_s:.1f} s)',
            at,
            xytext=(-8 if right else 8, 12),
            textcoords="offset points",
            ha="right" if right else "left",
            fontsize=fontsize,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85},
            color="#8e008e",
            zorder=10,
        )
    values = ", ".join(f"{k}={v}" for k, v in result.behavior.as_dict().items())
    # runs are numbered from 1 for people; the record's `run` is the 0-based index
    ax.set_title(
        f"run {result.run + 1} (seed {result.seed}), {result.operator}: {result.outcome}"
        f" after {result.duration_s:.1f} s\n{values}",
        fontsize=fontsize + 1,
    )
    handles = [
        *_map_legend(patrol),
        Line2D([], [], color="#d62728", lw=1.4, label="path taken"),
        *(
            Line2D(
                [],
                [],
                ls="",
                marker=s["marker"],
                mfc=s["facecolor"],
                mec="black",
                label=f"object: {s['label']}",
            )
            for s in OBJECT_STYLES.values()
        ),
    ]
    if contacts:
        handles.append(Line2D([], [], ls="", marker="x", color="black", label="contact"))
    if result.interruption is not None:
        handles.append(
            Line2D([], [], ls="", marker="X", mfc="#ff00ff", mec="black", ms=9, label="interrupted")
        )
    ax.tick_params(labelsize=fontsize)
    ax.xaxis.label.set_size(fontsize)
    ax.yaxis.label.set_size(fontsize)
    key_text = "objects (number: appearance, truth; what the robot said)\n" + "\n".join(key)
    # beside the map on a page's width, under it on a column's; the key under the legend
    legend = ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0) if side else (-0.1, -0.2),
        ncol=1 if side else 3,
        fontsize=fontsize,
        frameon=False,
        handlelength=1.5,
        columnspacing=0.8,
    )
    figure.canvas.draw()  # the legend's place is settled when it is drawn
    box = legend.get_window_extent(figure.canvas.get_renderer())
    box = box.transformed(figure.transFigure.inverted())
    figure.text(
        box.x0,
        box.y0 - 0.01,
        key_text,
        fontsize=fontsize - 0.5,
        va="top",
        ha="left",
        family="monospace",
    )
    common.save_figure(figure, out, dpi=300)


def _map_legend(patrol) -> list:
    """Legend entries for every kind of shape the map draws."""
    world = patrol.world
    handles = [
        Patch(
            facecolor=OBSTACLE_COLOURS.get(kind, "#777777"),
            hatch=OBSTACLE_HATCHES.get(kind),
            edgecolor="white",
            lw=0,
            label=kind,
        )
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


