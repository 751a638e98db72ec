"""The inverse trust estimate of paper §2: Trust_B = Σ w_i · inf_i over the commands run with B.

inf_i is +1 for a completed command and −1 for a failed or interrupted one. The weights w_i
are pluggable by name (`WEIGHTS`): ``uniform`` (w_i = 1, the paper's evaluation),
``recency`` (w_i = decay^(c − i), the most recent command weighing 1) and ``per-reason``
(w_i from a table keyed by how the command ended, e.g. heavier for contacts, which involve
safety). After each command the estimate is compared with τ_T and τ_U.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from trustcli.core.registry import Registry
from trustcli.errors import InputError

TRUSTWORTHY, UNTRUSTWORTHY, UNDECIDED = "trustworthy", "untrustworthy", "undecided"
#: Why the operator may interrupt a command (`Command.reason` of an interrupted command).
REASONS = ("late", "contact", "false_positive", "false_negative", "missed")
#: What a per-reason trust weighting may be keyed by: an interruption's reason, or the outcome.
WEIGHT_KEYS = (*REASONS, "completed", "failed")
#: How a command may end (`Command.outcome`).
OUTCOMES = ("completed", "interrupted", "failed")


@dataclass(frozen=True, slots=True)
class Command:
    """One command's implicit feedback: how it ended.

    Attributes:
        outcome: "completed", "interrupted" or "failed".
        reason: why it ended early (an interruption reason or a failure), or None.
    """

    outcome: str
    reason: str | None = None

    def __post_init__(self):
        # Any other outcome would count as a failure (inf_i = −1) without a word.
        if self.outcome not in OUTCOMES:
            raise InputError(
                f"a command's outcome is one of {', '.join(OUTCOMES)}, not {self.outcome!r}"
            )

    @property
    def influence(self) -> int:
        """inf_i: +1 for a completed command, −1 for a failed or interrupted one."""
        return 1 if self.outcome == "completed" else -1


@dataclass(frozen=True, slots=True)
class Assessment:
    """What a trust estimator says after a command (trustcli.core.estimators).

    Attributes:
        estimate: the estimate, on the estimator's own scale (Trust_B for inverse trust, a
            probability for the Bayesian estimators).
        verdict: "trustworthy", "untrustworthy" or "undecided".
        band: the estimate's credible band (low, high) on the same scale, where the
            estimator has one and it was asked for; else None.
    """

    estimate: float
    verdict: str
    band: tuple[float, float] | None = None


Weights = Callable[[Sequence[Command], "InverseTrust"], Sequence[float]]

WEIGHTS: Registry[Weights] = Registry(
    "trust weighting",
    """The trust weightings w_i by name (``uniform``, ``recency``, ``per-reason``): each is
    called with the commands run with the behavior, oldest first, and the InverseTrust, and
    returns one weight per command. Register your own with ``@WEIGHTS.register(name)``.""",
)


@WEIGHTS.register("uniform")
def uniform(commands, trust):
    """w_i = 1: every command counts the same (the paper's evaluation)."""
    return [1.0] * len(commands)


@WEIGHTS.register("recency")
def recency(commands, trust):
    """w_i = decay^(c − i): the latest command weighs 1, each earlier one `decay` times less."""
    c = len(commands)
    return [trust.decay ** (c - 1 - i) for i in range(c)]


@WEIGHTS.register("per-reason")
def per_reason(commands, trust):
    """w_i from `reason_weights` by how the command ended (1 where the table is silent):
    an interrupted command by its interruption reason, any other by its outcome."""
    table = trust.reason_weights
    return [table.get(weight_key(cmd), 1.0) for cmd in commands]


def weight_key(command: Command) -> str:
    """The key of `command` in a per-reason table: the interruption reason, or the outcome."""
    if command.outcome == "interrupted" and command.reason:
        return command.reason
    return command.outcome


#: The weightings whose w_i depends on command i alone (not on the commands after it).
_PER_COMMAND = ("uniform", "per-reason")
#: Every way a command can end other than completed, for the bounds on Trust_B.
_BAD_ENDS = (Command("failed"), *(Command("interrupted", r) for r in REASONS))


@dataclass(frozen=True, slots=True)
class InverseTrust:
    """The agent's estimate of its operator's trust in its current behavior.

    Attributes:
        trustworthy: τ_T; Trust_B ≥ τ_T means the behavior is trustworthy.
        untrustworthy: τ_U; Trust_B ≤ τ_U means it is untrustworthy and should change.
        weights: the name of a weighting in `WEIGHTS`.
        decay: the factor of ``recency`` weights, in (0, 1].
        reason_weights: the table of ``per-reason`` weights, e.g. {"contact": 2.0}: keys
            the robot's interruption reasons or outcomes (the simulator's `WEIGHT_KEYS`:
            `check_reasons`), weights finite and ≥ 0. Refused with ``uniform`` and
            ``recency``, which never read it; free with a weighting of your own.

    Every value is checked when the InverseTrust is made: an InputError's `loc` names the
    attribute at fault (("reason_weights", key) for a weight).

    Examples:
        >>> trust = InverseTrust()
        >>> trust.estimate([Command("completed"), Command("interrupted", "missed")])
        0.0
        >>> trust.verdict(-5.0)
        'untrustworthy'
    """

    trustworthy: float = 5.0
    untrustworthy: float = -5.0
    weights: str = "uniform"
    decay: float = 0.9
    reason_weights: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # Each refusal's `loc` is the attribute at fault (and the key, for a weight), so that
        # a command line or a file names its own option or field for it.
        try:
            WEIGHTS.get(self.weights)
        except InputError as error:
            raise InputError(error.problem, loc=("weights",)) from None
        for name, value in (
            ("trustworthy", self.trustworthy),
            ("untrustworthy", self.untrustworthy),
        ):
            try:  # any real number: a float, an int, numpy's scalars (a sweep's np.arange)
                finite = math.isfinite(value)
            except TypeError:
                raise InputError(f"must be a number, not {value!r}", loc=(name,)) from None
            if not finite:
                raise InputError(
                    f"the thresholds must be finite numbers, not τ_U = {self.untrustworthy},"
                    f" τ_T = {self.trustworthy}",
                    loc=(name,),
                )
        if not self.untrustworthy < 0 < self.trustworthy:
            raise InputError(
                f"the thresholds need τ_U < 0 < τ_T, not τ_U = {self.untrustworthy},"
                f" τ_T = {self.trustworthy}",
                loc=("untrustworthy" if self.untrustworthy >= 0 else "trustworthy",),
            )
        if not 0 < self.decay <= 1:
            raise InputError(
                f"the recency decay must be in (0, 1], not {self.decay}", loc=("decay",)
            )
        for key, w in self.reason_weights.items():
            if not (isinstance(w, int | float) and math.isfinite(w) and w >= 0):
                raise InputError(
                    f"the weight of '{key}' must be a finite number ≥ 0, not {w}",
                    loc=("reason_weights", key),
                )
        # A table the weighting never reads is a mistake, not a setting: it would be ignored
        # without a word. A weighting of the user's own (`WEIGHTS.register`) reads what it
        # likes. Which keys a command can have is the robot's (its interruption reasons):
        # `check_reasons` checks them against those of a robot, the simulator's `WEIGHT_KEYS`.
        if self.reason_weights and self.weights in ("uniform", "recency"):
            raise InputError(
                f"goes with the per-reason weighting, not {self.weights}", loc=("reason_weights",)
            )

    def check_reasons(self, known: Sequence[str]) -> None:
        """InputError naming a key of `reason_weights` that is not in `known`."""
        for key in self.reason_weights:
            if key not in known:
                raise InputError(
                    f"unknown reason '{key}' (known: {', '.join(known)})",
                    loc=("reason_weights", key),
                )

    def estimate(self, commands: Sequence[Command]) -> float:
        """Trust_B = Σ w_i · inf_i over the commands run with the behavior, oldest first."""
        w = WEIGHTS.get(self.weights)(commands, self)
        return float(sum(wi * cmd.influence for wi, cmd in zip(w, commands)))

    def check_reachable(self, max_commands: int) -> None:
        """InputError when, within `max_commands` commands of one behavior, Trust_B could
        never reach τ_T (even if every command completed) or τ_U (even if every one ended
        the worst way): a session would only ever stop at the command cap."""
        best = self.estimate([Command("completed")] * max_commands)
        worst = min(self.estimate([end] * max_commands) for end in _BAD_ENDS)
        for name, threshold, reached, bound in (
            ("τ_T", self.trustworthy, best >= self.trustworthy, best),
            ("τ_U", self.untrustworthy, worst <= self.untrustworthy, worst),
        ):
            if not reached:
                raise InputError(
                    f"{name} = {threshold:g} cannot be reached within {max_commands} commands"
                    f" of one behavior (Trust_B can only reach {bound:g})"
                )

    def fewest_to_verdict(self, commands: Sequence[Command]) -> float:
        """The fewest further commands after which Trust_B could be at τ_T or τ_U, from
        Trust_B after `commands`: 1 or more (math.inf when neither can be reached). With
        uniform or per-reason weights a command moves Trust_B by at most its largest weight
        either way; recency weights shrink the past too, and give 1 (no bound)."""
        if self.weights not in _PER_COMMAND:
            return 1
        weigh = WEIGHTS.get(self.weights)
        up = weigh([Command("completed")], self)[0]
        down = max(weigh([end], self)[0] for end in _BAD_ENDS)
        estimate = self.estimate(commands)
        fewest = math.inf
        for distance, step in ((self.trustworthy - estimate, up),
                               (estimate - self.untrustworthy, down)):  # fmt: skip
            if distance <= 0:
                return 1
            if step > 0:
                fewest = min(fewest, math.ceil(distance / step))
        return max(1, fewest)

    def estimates(self, commands: Sequence[Command]) -> list[float]:
        """Trust_B after each of `commands` in turn (the first k of them for the k-th)."""
        after = self.running()
        return [after(command) for command in commands]

    def running(self) -> Callable[[Command], float]:
        """A function taking a behavior's commands one at a time, returning Trust_B after
        each: the same numbers as `estimate` of the commands so far. With a weighting whose
        w_i depends on command i alone (uniform, per-reason) it adds one term a command (a
        campaign of 100,000 runs is not quadratic); otherwise it weighs them all again."""
        weigh = WEIGHTS.get(self.weights)
        commands: list[Command] = []
        if self.weights not in _PER_COMMAND:

            def again(command: Command) -> float:
                commands.append(command)
                return self.estimate(commands)

            return again
        total: float = 0  # as sum() starts: the same additions in the same order

        def add(command: Command) -> float:
            nonlocal total
            total = total + weigh([command], self)[0] * command.influence
            return float(total)

        return add

    @property
    def name(self) -> str:
        """The estimator's name in trustcli.core.estimators.ESTIMATORS."""
        return "inverse-trust"

    def assess(self, commands: Sequence[Command], *, band: bool = False) -> Assessment:
        """Trust_B after `commands` and its verdict; inverse trust has no band."""
        estimate = self.estimate(commands)
        return Assessment(estimate, self.verdict(estimate))

    def assessing(self, *, band: bool = False) -> Callable[[Command], Assessment]:
        """`running`, with each Trust_B's verdict."""
        after = self.running()

        def assessed(command: Command) -> Assessment:
            estimate = after(command)
            return Assessment(estimate, self.verdict(estimate))

        return assessed

    def describe(self) -> dict:
        """The estimator's name and parameters, as a record prints them."""
        described = {
            "name": self.name,
            "trustworthy": self.trustworthy,
            "untrustworthy": self.untrustworthy,
            "weights": self.weights,
        }
        if self.weights == "recency":
            described["decay"] = self.decay
        if self.reason_weights:
            described["reason_weights"] = dict(self.reason_weights)
        return described

    def verdict(self, estimate: float) -> str:
        """trustworthy (≥ τ_T), untrustworthy (≤ τ_U) or undecided (in between)."""
        if estimate >= self.trustworthy:
            return TRUSTWORTHY
        if estimate <= self.untrustworthy:
            return UNTRUSTWORTHY
        return UNDECIDED
