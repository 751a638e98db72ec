"""Pictures of trust estimates over a behavior's runs, each with its uncertainty band
(matplotlib, Agg; imported only when a picture is asked for). docs/estimators.md shows one."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from trustcli.render import save_figure

#: What each shipped estimator's estimate is, and how the truth q_B (the probability that a
#: command with B ends interrupted or failed) reads on its scale.
SCALES = {
    "inverse-trust": (r"$\mathrm{Trust}_B$", None),
    "beta-reputation": (r"$\theta$: P(command completes)", lambda q: 1.0 - q),
    "bayes-interruption": (r"$\pi$: P(command interrupted)", lambda q: q),
}
COLOURS = {"trustworthy": "#2ca02c", "untrustworthy": "#d62728", "undecided": "#7f7f7f"}


def _levels(estimator) -> list[tuple[float, str, str]]:
    """(value, label, verdict) of each threshold on the estimate's scale."""
    d = estimator.describe()
    if d.get("trust_level") == d.get("distrust_level") and "trust_level" in d:
        return [(d["trust_level"], "trust / distrust level", "undecided")]
    if d["name"] == "inverse-trust":
        return [
            (d["trustworthy"], r"$\tau_T$", "trustworthy"),
            (d["untrustworthy"], r"$\tau_U$", "untrustworthy"),
        ]
    if "trust_level" in d and "distrust_level" in d:
        return [
            (d["trust_level"], "trust level", "trustworthy"),
            (d["distrust_level"], "distrust level", "untrustworthy"),
        ]
    return []


def draw_estimate(ax, estimator, assessments: Sequence, *, truth_q=None, decided=None) -> None:
    """One estimator's estimate after each run (a line), its band (shaded; a verdict is the
    band wholly past its level), its thresholds, the truth on its scale (dotted) and the run
    at which its trial decided (a vertical line, coloured by the verdict)."""
    name = estimator.describe()["name"]
    label, on_scale = SCALES.get(name, ("estimate", None))
    x = list(range(1, len(assessments) + 1))
    y = [a.estimate for a in assessments]
    bands = [a.band for a in assessments]
    if any(b is not None for b in bands):
        low = [b[0] if b is not None else v for b, v in zip(bands, y)]
        high = [b[1] if b is not None else v for b, v in zip(bands, y)]
        credibility = estimator.describe().get("credibility")
        ax.fill_between(
            x,
            low,
            high,
            color="#1f77b4",
            alpha=0.2,
            lw=0,
            label=f"central {2 * credibility - 1:.0%} credible band" if credibility else "band",
        )
    ax.plot(x, y, color="#1f77b4", lw=1.8, marker=".", ms=4, label="estimate")
    for value, text, verdict in _levels(estimator):
        ax.axhline(value, color=COLOURS[verdict], ls="--", lw=0.9, label=f"{text} ({value:g})")
    if truth_q is not None and on_scale is not None:
        ax.axhline(on_scale(truth_q), color="black", ls=":", lw=1.2, label="the operator's own")
    if decided is not None and decided[0] <= len(assessments):
        ax.axvline(
            decided[0], color=COLOURS.get(decided[1], "grey"), lw=1.5, alpha=0.8,
            label=f"{decided[1]} after run {decided[0]}",
        )  # fmt: skip
    if on_scale is not None:
        ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel(label, fontsize=8)
    banded = any(a.band is not None for a in assessments)
    ax.set_title(name + ("" if banded else " (no band: the estimate has none)"), fontsize=9,
                 loc="left")  # fmt: skip
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


def render_estimates(series: dict, out: str | Path, *, title: str = "") -> None:
    """Each estimator's estimate over the same runs, one panel each: `series` maps a name to
    (estimator, [Assessment after each run, with its band])."""
    figure, axes = plt.subplots(len(series), 1, figsize=(8, 2.4 * len(series)), squeeze=False)
    for ax, (estimator, assessments) in zip(axes[:, 0], series.values()):
        draw_estimate(ax, estimator, assessments)
    axes[-1, 0].set_xlabel("after run")
    figure.suptitle(title, fontsize=9)
    save_figure(figure, out)


def render_sessions(panels: list, out: str | Path, *, title: str = "") -> None:
    """The comparison's figure: a column per trial (trial record, its series as in
    `render_estimates`, {estimator: runs its trial took}), a row per estimator."""
    rows = len(panels[0][1])
    figure, axes = plt.subplots(
        rows, len(panels), figsize=(6.5 * len(panels), 2.3 * rows), squeeze=False
    )
    for column, (trial, series, decided) in enumerate(panels):
        for row, (name, (estimator, assessments)) in enumerate(series.items()):
            ax = axes[row, column]
            outcome = trial["estimators"][name]["outcome"]
            draw_estimate(
                ax,
                estimator,
                assessments,
                truth_q=trial["truth"]["q"],
                decided=(decided[name], outcome),
            )
        truth = trial["truth"]
        behavior = ", ".join(f"{k}={v}" for k, v in trial["initial"].items())
        axes[0, column].set_title(
            f"{trial['operator']}: {behavior}\nq_B = {truth['q']:.2f}"
            f" [{truth['ci_low']:.2f}, {truth['ci_high']:.2f}] ({truth['class']})\n"
            f"{axes[0, column].get_title(loc='left')}",
            fontsize=8,
            loc="left",
        )
        axes[-1, column].set_xlabel("after run")
    figure.suptitle(title, fontsize=9)
    figure.tight_layout()
    save_figure(figure, out)
