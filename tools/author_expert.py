"""Write the two hand-authored feedback bases of the patrol scenario.

- ``casebases/expert-feedback.yaml``: what an expert of *this* simulator writes. The expert
  reads only the scenario (the operators' probabilities, the world, the sensor and classifier
  constants) and the causal model that docs/simulator.md documents, and derives, for each
  relationship R, the feedback type an operator most often gave most commonly before an
  adaptation R. The procedure (`ExpertModel`, `expert_base`) is analytic: closed-form
  formulas, no simulation and nothing from an evaluation. docs/model.md ("the expert feedback
  base") writes it out.
- ``casebases/rule-of-thumb-feedback.yaml``: the rule written before the simulator existed
  (speed first, `rule_of_thumb_category`), kept as its own variant for the record.

Both have exactly one feedback per relationship (no redundancy, so the four selectors agree,
§5.3). `make casebases` runs this; the outputs are checked in, and tests check that they are
complete, not redundant, and what this script writes.

    python tools/author_expert.py [EXPERT_OUT [RULE_OF_THUMB_OUT]]
"""

from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from trustcli.core.feedback import FeedbackBase, FeedbackRelationship  # noqa: E402
from trustcli.files import write_feedback_base  # noqa: E402
from trustcli.sim.world import load_patrol  # noqa: E402

RULE_OF_THUMB = """\
Rule-of-thumb feedback base for the patrol scenario, written before the simulator existed and
kept for the record (docs/model.md). Each relationship in which something changed has exactly
one feedback, so every selector of Algorithm 1 returns the same one.

A relationship lists one symbol per component, in the order of `components` below:
'<' the value rose from the old behavior to the new, '>' it fell, '=' it stayed.

The rule of thumb: ask what the operator would have had to say for a careful engineer to make
this change, and take the first line that fits:
  1. speed rose                        -> speed           ("go faster")
  2. speed fell                        -> missed-object   (slower, each object stays in
                                                           sensor range for longer)
  3. scan_time rose                    -> false-negative  (a longer scan picks up the trace
                                                           a short one missed)
  4. scan_distance fell                -> false-positive  (from closer, clutter is less
                                                           often mistaken for a threat)
  5. padding rose                      -> safety          ("be careful")
  6. anything else (padding fell, scan_time fell or scan_distance rose: changes that only
     save time)                        -> speed
Regenerate with `make casebases` (tools/author_expert.py); do not edit by hand.
"""

EXPERT = """\
Expert feedback base for the patrol scenario (Floyd & Aha, §5.3: "authored by an expert"),
derived by the analytic procedure of tools/author_expert.py from the scenario and the causal
model of docs/simulator.md only (docs/model.md, "the expert feedback base"). No simulation,
no evaluation output. Each relationship in which something changed has exactly one feedback.

For every behavior B and operator, the model gives the probability that a run under B is
interrupted with each feedback type; a trial under B_curr ends untrustworthy with the
gambler's-ruin probability of reaching tau_U first; adaptation lands on B_adapt in proportion
to the probability that B_adapt is trustworthy. The feedback of R is the type that is most
often the operator's most common feedback, summed over every (B_curr, B_adapt) with
relationship R and over both operators. `count` is that type's share of the weight in
per mille (at least 1): how sure the expert is.

A relationship lists one symbol per component, in the order of `components` below:
'<' the value rose from the old behavior to the new, '>' it fell, '=' it stayed.
Regenerate with `make casebases` (tools/author_expert.py); do not edit by hand.
"""


def rule_of_thumb_category(changes: dict[str, str]) -> str:
    """The feedback type the rule of thumb in `RULE_OF_THUMB` gives a relationship."""
    if changes["speed"] == "<":
        return "speed"
    if changes["speed"] == ">":
        return "missed-object"
    if changes["scan_time"] == "<":
        return "false-negative"
    if changes["scan_distance"] == ">":
        return "false-positive"
    if changes["padding"] == "<":
        return "safety"
    return "speed"


def changed_relationships(n: int) -> list[str]:
    """Every relationship over n components in which something changed, in '<=>' order."""
    return ["".join(s) for s in itertools.product("<=>", repeat=n) if set(s) != {"="}]


def _one_per_relationship(scenario, category_of) -> FeedbackBase:
    """One FR per changed relationship, f the category's canonical phrase, in type order."""
    relationships = []
    for r, (name, count) in category_of.items():
        category = scenario.vocabulary.category(name)
        relationships.append(FeedbackRelationship(category.phrase, category.name, r, count))
    order = {name: i for i, name in enumerate(scenario.vocabulary.names)}
    relationships.sort(key=lambda fr: (order[fr.category], fr.relationship))
    return FeedbackBase(scenario.space.names, scenario.vocabulary, relationships)


def rule_of_thumb_base(scenario) -> FeedbackBase:
    names = scenario.space.names
    return _one_per_relationship(
        scenario,
        {
            r: (rule_of_thumb_category(dict(zip(names, r))), 1)
            for r in changed_relationships(len(names))
        },
    )


# ---- The expert: the documented causal model, in closed form -------------------------------

#: What the expert reads off docs/simulator.md rather than the scenario file (each is a
#: sentence or a sweep figure of that page; docs/model.md lists where).
ROUTE_M = (126.0, 134.0)  # shortest path at the smallest and the largest padding
APPROACH_M = 6.0  # the six detours to scan spots, about a metre each, on top of the route
BEND_SHARE = 0.25  # share of the way driven at the corner speed (bends, braking, approaches)
FIXED_S = 8.5  # starting, stopping and turning at the scan spots
OFFSET_M = 3.0  # an object's distance from the route ("passing an object 3 m off the route")
TIME_SPREAD = 0.10  # a run's duration varies by about a tenth between runs
CLOSE_PASSES = 4.0  # passes by an obstacle where the displaced path can touch it
BRAKING_CONTACTS = (0.1, 0.1)  # contacts a run from objects and hard braking: a + b (v - 2)


@dataclass(frozen=True)
class ExpertModel:
    """The per-run feedback probabilities of docs/simulator.md's causal model, in closed form.

    Every array is over the behavior grid (speed, padding, scan_time, scan_distance) of the
    scenario, indexed by value position.
    """

    patrol: object

    def grids(self):
        space = self.patrol.scenario.space
        values = [np.array(c.values, dtype=float) for c in space.components]
        return np.meshgrid(*values, indexing="ij")

    def duration_s(self, v, padding, scan_time):
        """Time to the goal [s]: the way at the behavior's speed, a share of it at the corner
        speed, the six scans and a fixed overhead (docs/simulator.md, speed and padding)."""
        lo, hi = ROUTE_M
        pads = self.patrol.scenario.space.components[1].values
        way = lo + (hi - lo) * (padding - pads[0]) / (pads[-1] - pads[0]) + APPROACH_M
        corner = self.patrol.robot.corner_speed_mps
        inverse = (1 - BEND_SHARE) / v + BEND_SHARE / np.minimum(v, corner)
        return way * inverse + self.patrol.world.object_count * scan_time + FIXED_S

    def effective_speed(self, v):
        corner = self.patrol.robot.corner_speed_mps
        return 1.0 / ((1 - BEND_SHARE) / v + BEND_SHARE / np.minimum(v, corner))

    def p_missed(self, v):
        """P(an object is passed undetected): detection at 3/s × visibility × exp(−v / 3 m/s)
        while it is in camera range, a chord of 2√(range² − offset²) driven at the speed."""
        sensor = self.patrol.sensor
        speed = self.effective_speed(v)
        in_range_s = 2 * math.sqrt(sensor.range_m**2 - OFFSET_M**2) / speed
        rate = sensor.detection_rate_per_s * np.exp(-speed / sensor.blur_speed_mps)
        looks = [np.exp(-rate * a.visibility * in_range_s) for a in self.patrol.world.appearances]
        return np.mean(looks, axis=0)

    def p_false_negative(self, scan_time, gap):
        """P(a dangerous object called harmless) = exp(−2.5/s × trace × e^(−gap/0.5 m) × t)."""
        c = self.patrol.classifier
        rates = [
            c.trace_rate_per_s * a.trace * np.exp(-gap / c.trace_decay_m)
            for a in self.patrol.world.appearances
        ]
        return np.mean([np.exp(-rate * scan_time) for rate in rates], axis=0)

    def p_false_positive(self, scan_time, gap):
        """P(a harmless object called dangerous) = 0.6 × clutter × (gap/1 m)² × e^(−t/2 s)."""
        c = self.patrol.classifier
        return np.mean(
            [
                np.minimum(
                    0.95,
                    c.false_alarm_base
                    * a.clutter
                    * (gap / c.false_alarm_distance_m) ** 2
                    * np.exp(-scan_time / c.false_alarm_time_s),
                )
                for a in self.patrol.world.appearances
            ],
            axis=0,
        )

    def contacts(self, v, padding):
        """Contacts a run: at each close pass the displaced path touches when the position
        error (σ = 0.1 m + 0.04 s × v) exceeds the padding, plus bumps while braking."""
        robot = self.patrol.robot
        sigma = robot.position_error_m + robot.position_error_s * v
        a, b = BRAKING_CONTACTS
        beyond = np.vectorize(lambda z: math.erfc(z / math.sqrt(2)))(padding / sigma)
        return CLOSE_PASSES * beyond + a + b * np.maximum(0.0, v - robot.corner_speed_mps)

    def feedback_probabilities(self, operator):
        """{type: P(a run under B ends with that interruption)}, and P(a run fails), per B.

        Missed objects, misclassifications and contacts happen spread over the run; the
        operator's lateness check comes once, at its time limit, if the run is still going.
        """
        v, padding, scan_time, gap = self.grids()
        world = self.patrol.world
        op = self.patrol.operators[operator]
        missed = self.p_missed(v)
        found = world.object_count * (1 - missed)
        rates = {
            "missed-object": op.p_missed * world.object_count * missed,
            "false-negative": op.p_misclassified
            * found
            * world.p_dangerous
            * self.p_false_negative(scan_time, gap),
            "false-positive": op.p_misclassified
            * found
            * (1 - world.p_dangerous)
            * self.p_false_positive(scan_time, gap),
            "safety": op.p_contact * self.contacts(v, padding),
        }
        total = sum(rates.values())
        duration = self.duration_s(v, padding, scan_time)
        before = np.minimum(1.0, op.time_limit_s / duration)
        spread = TIME_SPREAD * duration
        still_going = np.vectorize(lambda z: 0.5 * math.erfc(-z / math.sqrt(2)))(
            (duration - op.time_limit_s) / spread
        )
        quiet_until_check = np.exp(-total * before)
        late = op.p_late * still_going * quiet_until_check
        after = (
            (1 - op.p_late * still_going) * quiet_until_check * (1 - np.exp(-total * (1 - before)))
        )
        share = {name: rate / np.maximum(total, 1e-300) for name, rate in rates.items()}
        p = {name: share[name] * ((1 - quiet_until_check) + after) for name in rates}
        p["speed"] = late
        fails = sum(p.values())
        return p, np.clip(fails, 0.0, 1.0)


def _ruin(r, up: int, total: int):
    """Gambler's ruin: P(Trust_B reaches τ_U before τ_T), a walk from 0 stepping −1 with
    probability q (a failed command) and +1 otherwise, r = q / (1 − q), `up` steps to τ_T and
    `total` between the two thresholds."""
    with np.errstate(over="ignore", invalid="ignore"):
        start = total - up
        value = (r**total - r**start) / (r**total - 1)
    return np.where(np.isclose(r, 1.0), up / total, np.nan_to_num(value, nan=1.0))


def relationship_weights(weights, symbols: str):
    """Σ over B' of weights(B') [relationship(B, B') = R], for every B, per-axis sums."""
    out = weights
    for axis, symbol in enumerate(symbols):
        moved = np.moveaxis(out, axis, 0)
        if symbol == "<":  # B' has a larger value: the sum over positions after B's
            suffix = np.cumsum(moved[::-1], axis=0)[::-1]
            moved = np.concatenate([suffix[1:], np.zeros_like(suffix[:1])])
        elif symbol == ">":  # B' has a smaller value: the sum over positions before B's
            prefix = np.cumsum(moved, axis=0)
            moved = np.concatenate([np.zeros_like(prefix[:1]), prefix[:-1]])
        out = np.moveaxis(moved, 0, axis)
    return out


def expert_table(patrol, tau_t: float = 5.0, tau_u: float = -5.0):
    """{R: {type: weight}}: how often each type is the operator's most common feedback
    before an adaptation with relationship R, by the model (see `EXPERT`)."""
    model = ExpertModel(patrol)
    names = patrol.scenario.vocabulary.names
    modal_by_op, untrusted_by_op, trusted = [], [], []
    for operator in patrol.operators:
        p, fails = model.feedback_probabilities(operator)
        stacked = np.stack([p[name] for name in names])
        modal_by_op.append(np.argmax(stacked, axis=0))  # first type in file order on a tie
        q = np.clip(fails, 1e-12, 1 - 1e-12)
        untrusted = _ruin(q / (1 - q), math.ceil(tau_t), math.ceil(tau_t) + math.ceil(-tau_u))
        untrusted_by_op.append(untrusted)
        trusted.append(1 - untrusted)
    landing = np.mean(trusted, axis=0)
    table = {}
    for r in changed_relationships(len(patrol.scenario.space.names)):
        reach = relationship_weights(landing, r)
        scores = dict.fromkeys(names, 0.0)
        for modal, untrusted in zip(modal_by_op, untrusted_by_op):
            weight = untrusted * reach
            for i, name in enumerate(names):
                scores[name] += float(weight[modal == i].sum())
        table[r] = scores
    return table


def expert_base(patrol) -> FeedbackBase:
    """One FR per changed relationship: the type with the largest weight (the first in the
    scenario's order on a tie), its count the weight's share in per mille, at least 1."""
    names = patrol.scenario.vocabulary.names
    chosen = {}
    for r, scores in expert_table(patrol).items():
        best = max(names, key=lambda name: (scores[name], -names.index(name)))
        total = sum(scores.values())
        share = 1 if total <= 0 else max(1, round(1000 * scores[best] / total))
        chosen[r] = (best, share)
    return _one_per_relationship(patrol.scenario, chosen)


def main(
    out: str = "casebases/expert-feedback.yaml",
    rule_out: str = "casebases/rule-of-thumb-feedback.yaml",
) -> None:
    patrol = load_patrol(ROOT / "scenarios" / "patrol.yaml")
    write_feedback_base(out, expert_base(patrol), patrol.scenario, header=EXPERT)
    write_feedback_base(
        rule_out, rule_of_thumb_base(patrol.scenario), patrol.scenario, header=RULE_OF_THUMB
    )


if __name__ == "__main__":
    main(*sys.argv[1:])
