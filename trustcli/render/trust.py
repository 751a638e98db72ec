"""Trust_B over time: one behavior's runs (`simulate --render-trust`) and a session's
behaviors and adaptations (`adapt --learn --render-trust`)."""

from __future__ import annotations

from itertools import pairwise

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import trustcli.render.common as common

TRUST_STYLE = {
    "estimate": {"color": "#1f77b4", "ls": "-", "marker": "o"},
    "trustworthy": {"color": "#2ca02c", "ls": (0, (5, 2))},
    "untrustworthy": {"color": "#d62728", "ls": (0, (5, 1.5, 1, 1.5))},
    "adaptation": {"color": "#6a3d9a", "ls": (0, (1, 1.2))},
}


def _trust_axes(estimates, trust, width_in: float, restarts=()):
    """A figure with Trust_B after each run (runs numbered from 1), τ_T and τ_U; the line
    is broken after each run in `restarts` (an adaptation: the next behavior's estimate
    starts afresh)."""
    figure, ax = plt.subplots(figsize=(width_in, max(2.2, 0.62 * width_in)))
    runs = list(range(1, len(estimates) + 1))
    style = TRUST_STYLE["estimate"]
    edges = [0, *restarts, len(estimates)]
    dense = len(estimates) > 40  # then a step per run would draw a comb: a thin line
    for a, b in pairwise(edges):
        ax.plot(
            runs[a:b],
            estimates[a:b],
            drawstyle="default" if dense else "steps-mid",
            color=style["color"],
            ls=style["ls"],
            lw=0.8 if dense else 1.4,
            zorder=4,
        )
    ax.plot(
        runs,
        estimates,
        ls="",
        marker=style["marker"],
        ms=1.2 if dense else 2.8,
        color=style["color"],
        zorder=5,
        label=r"$\mathrm{Trust}_B$ after the run",
    )
    for verdict, value in (
        ("trustworthy", trust.trustworthy),
        ("untrustworthy", trust.untrustworthy),
    ):
        s = TRUST_STYLE[verdict]
        symbol = r"$\tau_T$" if verdict == "trustworthy" else r"$\tau_U$"
        ax.axhline(value, color=s["color"], ls=s["ls"], lw=1, label=f"{symbol} ({verdict})")
    ax.axhline(0, color="grey", lw=0.5)
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlim(0.5, max(len(estimates), 1) + 0.5)
    ax.set_xlabel("run (numbered from 1)", fontsize=7)
    ax.set_ylabel(r"$\mathrm{Trust}_B$", fontsize=7)
    ax.tick_params(labelsize=7)
    return figure, ax


def _trust_legend(figure, ax) -> None:
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)


def render_trust_estimate(
    estimates,
    trust,
    out,
    title: str = "",
    width_in: float = 3.5,
) -> None:
    """Trust_B of one behavior after each of its runs (numbered from 1), with τ_T and τ_U
    and where the estimate first reached each: the visual explanation the paper's §4 mentions.
    `width_in`: the figure's width [in] (a column's by default)."""
    figure, ax = _trust_axes(estimates, trust, width_in)
    markers = {"untrustworthy": "v", "trustworthy": "^"}
    for verdict in ("untrustworthy", "trustworthy"):
        hits = [k for k, v in enumerate(estimates) if trust.verdict(v) == verdict]
        if hits:
            ax.scatter(
                [hits[0] + 1],
                [estimates[hits[0]]],
                s=36,
                marker=markers[verdict],
                color=TRUST_STYLE[verdict]["color"],
                edgecolor="black",
                lw=0.5,
                zorder=6,
                label=f"first {verdict}: after run {hits[0] + 1}",
            )
    ax.set_title(title, fontsize=7.5)
    _trust_legend(figure, ax)
    common.save_figure(figure, out, dpi=300)


def session_trust(events: list[dict]) -> dict:
    """What a session's figure draws, from its session-event log (one session's events):
    Trust_B after each run, the runs after which the agent adapted (numbered from 1) with the
    explanation it gave, if any, and how the session ended."""
    estimates, adaptations, behaviors = [], [], []
    start = next((e for e in events if e["event"] == "session-start"), {})
    end = next((e for e in events if e["event"] == "session-end"), {})
    for e in events:
        if e["event"] == "run":
            estimates.append(e["trust"])
            behaviors.append(e["behavior_number"])
        elif e["event"] in ("adapted", "explicit-adaptation"):
            explanation = e.get("explanation") or {}
            expected = explanation.get("expected_feedback")
            if e["event"] == "explicit-adaptation":
                said = f"acted on \u201c{e['feedback']['phrase']}\u201d"
            elif expected:
                said = expected["category"]
            elif explanation:
                said = "(none found)"
            else:
                said = ""
            adaptations.append((len(estimates), said))
    return {
        "operator": start.get("operator"),
        "seed": start.get("seed"),
        "session": start.get("session", 0),
        "estimates": estimates,
        "behaviors": behaviors,
        "adaptations": adaptations,
        "outcome": end.get("outcome"),
    }


def render_session_trust(events: list[dict], trust, out, width_in: float = 3.5) -> None:
    """Trust_B over one trust-guided session (from its session-event log): the estimate after
    each run (numbered from 1), restarting with each behavior, the adaptations as vertical
    lines with the explanation given, τ_T and τ_U; titled by what it shows."""
    drawn = session_trust(events)
    estimates, adaptations = drawn["estimates"], drawn["adaptations"]
    restarts = [k for k, _ in adaptations]
    figure, ax = _trust_axes(estimates, trust, width_in, restarts)
    # every other behavior's runs on a grey band, so a restart of the estimate reads as one
    edges = [0, *restarts, len(estimates)]
    for n, (a, b) in enumerate(pairwise(edges)):
        if n % 2:
            ax.axvspan(
                a + 0.5,
                b + 0.5,
                color="#eeeeee",
                lw=0,
                zorder=0,
                label="behaviors, alternately shaded" if n == 1 else None,
            )
    style = TRUST_STYLE["adaptation"]
    top = trust.trustworthy
    for n, (k, said) in enumerate(adaptations):
        ax.axvline(
            k + 0.5,
            color=style["color"],
            ls=style["ls"],
            lw=1.2,
            label="adaptation (the type explained)" if n == 0 else None,
            zorder=3,
        )
        if said:
            ax.annotate(
                said,
                (k + 0.5, top),
                xytext=(-2, -2),
                textcoords="offset points",
                rotation=90,
                fontsize=5.5,
                va="top",
                ha="right",
                color=style["color"],
            )
    ended = {
        "trustworthy": f"trustworthy after run {len(estimates)}",
        "gave-up": f"given up after run {len(estimates)}",
    }.get(drawn["outcome"], f"{len(estimates)} runs")
    count = len(adaptations)
    who = f"{drawn['operator']} operator" if drawn["operator"] else "the operator"
    ax.set_title(
        f"Trust over a session: {count} adaptation{'s' if count != 1 else ''}, {ended}\n"
        f"({who}, session {drawn['session'] + 1}, seed {drawn['seed']})",
        fontsize=7.5,
    )
    _trust_legend(figure, ax)
    common.save_figure(figure, out, dpi=300)


#: Every category a figure tells apart by colour is told apart by a hatch or a marker too, so
#: that it survives a grey-scale print and a reader who does not see the colours.
