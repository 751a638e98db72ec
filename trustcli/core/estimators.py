"""Trust estimators compared with the paper's inverse trust, selectable by name.

A trust estimator watches the commands run with the agent's current behavior B, one at a
time, as the paper's inverse trust does (paper §2: each command is completed, or failed or
interrupted), and after each says three things (`Assessment`): its estimate, the
uncertainty of that estimate where it has one (a credible band), and a verdict, trustworthy,
untrustworthy or undecided. The trust-guided agent (`trustcli.core.agent`) adapts at
"untrustworthy" and stops at "trustworthy", whichever estimator gave them.

By name (`ESTIMATORS`), the name used in files and on the command line:

- ``inverse-trust``: the paper's `InverseTrust` (trustcli.core.trust), unchanged, and the
  default everywhere: Trust_B = Σ w_i · inf_i against τ_T and τ_U. No uncertainty.
- ``beta-reputation``: Jøsang & Ismail's beta reputation (2002) with forgetting, as
  Dagdanov et al. (RA-L 2025) use it for a person's trust in a robot: the operator's
  satisfaction rate θ (the probability that a command with B completes) has the posterior
  Beta(r + 1, s + 1), r and s the completed and the failed-or-interrupted commands, each
  discounted by λ per later command. Trustworthy when P(θ > θ_T) ≥ c, untrustworthy when
  P(θ < θ_U) ≥ c.
- ``bayes-interruption``: a Bayesian estimate of the operator's interruption probability in
  the spirit of Guo & Yang (2021): π, the probability that a command with B ends interrupted
  (or failed), Bernoulli per command with the prior Beta(a₀, b₀), so the posterior after k
  such commands of n is Beta(a₀ + k, b₀ + n − k); no forgetting (B does not change while
  its commands are counted). Untrustworthy when P(π > π_U) ≥ c, trustworthy when
  P(π < π_T) ≥ c.

docs/estimators.md states each model, its parameters with their units and defaults, and
its sources. A `module:callable` names an estimator of the user's own: it is called with
the parameters as keywords and returns an object with `assess`, `assessing`,
`check_reachable` and `describe`.

Arithmetic: a verdict compares a posterior probability with c. With whole-number posterior
parameters (bayes-interruption with a whole-number prior) that probability is a binomial
sum of + and × alone, the same bits on every machine; with fractional ones (forgetting) it
is a continued fraction through `math.lgamma`, `math.log` and `math.exp`, whose last bit may
differ between C libraries, which can change a verdict only where the probability equals c
to the last bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, Protocol, runtime_checkable

from trustcli.core.registry import Registry
from trustcli.core.trust import (
    REASONS,
    TRUSTWORTHY,
    UNDECIDED,
    UNTRUSTWORTHY,
    Assessment,
    Command,
    InverseTrust,
)
from trustcli.errors import InputError

__all__ = [
    "DEFAULT_ESTIMATOR",
    "ESTIMATORS",
    "Assessment",
    "BayesInterruption",
    "BetaReputation",
    "TrustEstimator",
    "beta_cdf",
    "beta_quantile",
    "fewest_to_verdict",
    "make_estimator",
]

#: The paper's estimator, the default of every session, experiment and study.
DEFAULT_ESTIMATOR = "inverse-trust"


@runtime_checkable
class TrustEstimator(Protocol):
    """What the trust-guided agent asks of an estimator of its operator's trust in B."""

    @property
    def name(self) -> str:
        """The estimator's name in `ESTIMATORS`."""
        ...

    def assess(self, commands: Sequence[Command], *, band: bool = False) -> Assessment:
        """The assessment after `commands`, the commands run with B, oldest first; with
        `band`, the estimate's uncertainty band too (where the estimator has one)."""
        ...

    def assessing(self, *, band: bool = False) -> Callable[[Command], Assessment]:
        """A function taking B's commands one at a time and returning the assessment after
        each: the same as `assess` of the commands so far, in constant time a command."""
        ...

    def check_reachable(self, max_commands: int) -> None:
        """InputError when, within `max_commands` commands of one behavior, a verdict of
        trustworthy or of untrustworthy could never be reached."""
        ...

    def describe(self) -> dict[str, Any]:
        """The estimator's name and parameters, as a record prints them."""
        ...


def fewest_to_verdict(estimator: TrustEstimator, commands: Sequence[Command]) -> float:
    """How many more commands, at the fewest, B runs before `estimator` could give it a
    verdict, after `commands`: the estimator's own `fewest_to_verdict(commands)` where it
    has one (`InverseTrust`), else 1. A loop that knows its commands' outcomes do not depend
    on one another may run that many at once (the evaluation's trials do). The bound is
    only a saving: one too high runs commands never read, never changes a result."""
    bound = getattr(estimator, "fewest_to_verdict", None)
    return 1 if bound is None else bound(commands)


# ---- the Beta distribution, computed here (the core imports no scipy) --------------------


def beta_cdf(x: float, a: float, b: float) -> float:
    """I_x(a, b), the probability that a Beta(a, b) variable is at most `x` (0 ≤ x ≤ 1).

    Examples:
        >>> beta_cdf(0.5, 1, 1)
        0.5
        >>> beta_cdf(0.5, 1, 4)  # P(θ ≤ 1/2) after three failures from the uniform prior
        0.9375
    """
    if not (a > 0 and b > 0):
        raise ValueError(f"Beta parameters must be > 0, not a = {a}, b = {b}")
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    if float(a).is_integer() and float(b).is_integer() and a + b <= 2001:
        return _binomial_tail(x, int(a), int(b))
    # The continued fraction converges fast for x < (a + 1) / (a + b + 2); beyond, use the
    # symmetry I_x(a, b) = 1 − I_{1−x}(b, a) (Numerical Recipes §6.4).
    front = math.exp(
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    if x < (a + 1) / (a + b + 2):
        return front * _beta_fraction(x, a, b) / a
    return 1.0 - front * _beta_fraction(1.0 - x, b, a) / b


def _binomial_tail(x: float, a: int, b: int) -> float:
    """I_x(a, b) for whole a, b: P(at least a successes of n = a + b − 1, each with
    probability x), summed with + and × only (portable to the last bit)."""
    n = a + b - 1
    powers_x, powers_y = [1.0], [1.0]
    for _ in range(n):
        powers_x.append(powers_x[-1] * x)
        powers_y.append(powers_y[-1] * (1.0 - x))
    total = 0.0
    for j in range(a, n + 1):
        total += math.comb(n, j) * powers_x[j] * powers_y[n - j]
    return min(total, 1.0)


def _beta_fraction(x: float, a: float, b: float) -> float:
    """The continued fraction of I_x(a, b), by Lentz's method (Numerical Recipes §6.4)."""
    tiny, eps = 1e-300, 1e-15
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 1000):
        m2 = 2 * m
        for numerator in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                          -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):  # fmt: skip
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            break
    return h


def beta_quantile(p: float, a: float, b: float) -> float:
    """The x with I_x(a, b) = p, by bisection to within 1e-12 (bands only: no verdict reads it).

    Examples:
        >>> round(beta_quantile(0.5, 2, 2), 9)
        0.5
    """
    low, high = 0.0, 1.0
    for _ in range(45):
        middle = 0.5 * (low + high)
        if beta_cdf(middle, a, b) < p:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


# ---- the estimators ---------------------------------------------------------------------


def _check(value: float, name: str, low: float, high: float) -> None:
    """InputError unless low < value ≤ high."""
    if not (isinstance(value, int | float) and math.isfinite(value) and low < value <= high):
        raise InputError(f"{name} must be in ({low:g}, {high:g}], not {value}", loc=(name,))


def _ends() -> list[Command]:
    """Every way a command can end other than completed."""
    return [Command("failed"), *(Command("interrupted", r) for r in REASONS)]


#: The field holding the level of each verdict.
_LEVELS = {TRUSTWORTHY: "trust_level", UNTRUSTWORTHY: "distrust_level"}


class _BetaPosterior:
    """What the two Bayesian estimators share: their evidence, two counts updated one command
    at a time; the Beta(a, b) posterior it makes over a probability x; a verdict and a band
    from that posterior; their checks and description."""

    __slots__ = ()
    name: str
    credibility: float
    trust_level: float
    distrust_level: float
    #: The verdicts of x above the higher level and below the lower one.
    ABOVE: str
    BELOW: str
    #: The evidence before the first command.
    NO_EVIDENCE: tuple[float, float]

    def _counted(self, evidence: tuple[float, float], command: Command) -> tuple[float, float]:
        """The evidence after one more command."""
        raise NotImplementedError

    def _beta(self, evidence: tuple[float, float]) -> tuple[float, float]:
        """(a, b) of the posterior Beta(a, b) that the evidence makes."""
        raise NotImplementedError

    def assess(self, commands: Sequence[Command], *, band: bool = False) -> Assessment:
        evidence = self.NO_EVIDENCE
        for command in commands:
            evidence = self._counted(evidence, command)
        return self._judged(*self._beta(evidence), band)

    def assessing(self, *, band: bool = False) -> Callable[[Command], Assessment]:
        evidence = self.NO_EVIDENCE

        def after(command: Command) -> Assessment:
            nonlocal evidence
            evidence = self._counted(evidence, command)
            return self._judged(*self._beta(evidence), band)

        return after

    def _level(self, verdict: str) -> tuple[str, float]:
        """The field holding the level x must pass for `verdict`, and its value."""
        return _LEVELS[verdict], getattr(self, _LEVELS[verdict])

    def _check_levels(self) -> None:
        """c in (0.5, 1); both levels in (0, 1), BELOW's (the lower) at most ABOVE's."""
        _check_decision(self.credibility, self._level(self.BELOW), self._level(self.ABOVE))

    def _judged(self, a: float, b: float, band: bool) -> Assessment:
        """ABOVE when P(x > high) ≥ c, BELOW when P(x < low) ≥ c (both cannot hold: c > ½
        and low ≤ high), else undecided; the estimate is the posterior mean."""
        high, low = self._level(self.ABOVE)[1], self._level(self.BELOW)[1]
        if 1.0 - beta_cdf(high, a, b) >= self.credibility:
            verdict = self.ABOVE
        elif beta_cdf(low, a, b) >= self.credibility:
            verdict = self.BELOW
        else:
            verdict = UNDECIDED
        interval = _band(a, b, self.credibility) if band else None
        return Assessment(a / (a + b), verdict, interval)

    def check_reachable(self, max_commands: int) -> None:
        best = self.assess([Command("completed")] * max_commands).verdict
        worst = {self.assess([end] * max_commands).verdict for end in _ends()}
        reached = {TRUSTWORTHY: best == TRUSTWORTHY, UNTRUSTWORTHY: UNTRUSTWORTHY in worst}
        for verdict in (TRUSTWORTHY, UNTRUSTWORTHY):
            if not reached[verdict]:
                raise InputError(
                    f"{self.name} cannot reach {verdict} within {max_commands} commands of"
                    f" one behavior (its posterior probability stays below c ="
                    f" {self.credibility:g})"
                )

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, **{f.name: getattr(self, f.name) for f in fields(self)}}


@dataclass(frozen=True, slots=True)
class BetaReputation(_BetaPosterior):
    """Beta reputation with forgetting (Jøsang & Ismail 2002; Dagdanov et al., RA-L 2025).

    After each command, r ← λ·r + [completed] and s ← λ·s + [failed or interrupted]; the
    operator's satisfaction rate θ ∈ [0, 1] (the probability that a command with B completes)
    has the posterior Beta(r + 1, s + 1), and the estimate is its mean, the reputation
    rating E = (r + 1) / (r + s + 2).

    Attributes:
        forgetting: λ ∈ (0, 1], per command: a command k commands old weighs λ^k (1: none
            forgotten). With λ < 1 the evidence never exceeds 1 / (1 − λ) commands.
        credibility: c ∈ (0.5, 1): the posterior probability a verdict needs.
        trust_level: θ_T: trustworthy when P(θ > θ_T) ≥ c.
        distrust_level: θ_U ≤ θ_T: untrustworthy when P(θ < θ_U) ≥ c.

    Examples:
        >>> beta = BetaReputation()
        >>> beta.assess([Command("interrupted", "missed")] * 4).verdict
        'untrustworthy'
        >>> beta.assess([Command("completed")] * 3).verdict
        'undecided'
    """

    forgetting: float = 0.9
    credibility: float = 0.95
    trust_level: float = 0.5
    distrust_level: float = 0.5

    name = "beta-reputation"
    NO_EVIDENCE = (0.0, 0.0)  # (r, s)
    # θ is the operator's satisfaction rate: a high one is trusting
    ABOVE, BELOW = TRUSTWORTHY, UNTRUSTWORTHY

    def __post_init__(self) -> None:
        _check(self.forgetting, "forgetting", 0.0, 1.0)
        self._check_levels()

    def _counted(self, evidence: tuple[float, float], command: Command) -> tuple[float, float]:
        """(r, s) after one more command: both discounted by λ, the command's own added."""
        r, s = evidence
        completed = command.outcome == "completed"
        return (
            self.forgetting * r + (1.0 if completed else 0.0),
            self.forgetting * s + (0.0 if completed else 1.0),
        )

    def _beta(self, evidence: tuple[float, float]) -> tuple[float, float]:
        """θ ~ Beta(r + 1, s + 1)."""
        r, s = evidence
        return r + 1.0, s + 1.0


@dataclass(frozen=True, slots=True)
class BayesInterruption(_BetaPosterior):
    """The operator's interruption probability π, Beta-Bernoulli (after Guo & Yang 2021).

    Each command with B ends interrupted or failed (y = 1) with probability π, else completed
    (y = 0), independently; with the prior Beta(a₀, b₀) the posterior after n commands, k of
    them with y = 1, is Beta(a₀ + k, b₀ + n − k). The estimate is its mean
    (a₀ + k) / (a₀ + b₀ + n), the probability the next command is interrupted.

    Attributes:
        prior_interrupted: a₀ > 0, in commands: the prior's pseudo-count of interrupted ones.
        prior_completed: b₀ > 0, in commands: its pseudo-count of completed ones.
        credibility: c ∈ (0.5, 1): the posterior probability a verdict needs.
        trust_level: π_T: trustworthy when P(π < π_T) ≥ c.
        distrust_level: π_U ≥ π_T: untrustworthy when P(π > π_U) ≥ c.

    Examples:
        >>> bayes = BayesInterruption()
        >>> bayes.assess([Command("interrupted", "late")] * 4).verdict
        'untrustworthy'
        >>> bayes.assess([Command("completed")] * 4).estimate
        0.16666666666666666
    """

    prior_interrupted: float = 1.0
    prior_completed: float = 1.0
    credibility: float = 0.95
    trust_level: float = 0.5
    distrust_level: float = 0.5

    name = "bayes-interruption"
    NO_EVIDENCE = (0, 0)  # (k, n − k)
    # π is the probability of being interrupted: a high one is distrusting
    ABOVE, BELOW = UNTRUSTWORTHY, TRUSTWORTHY

    def __post_init__(self) -> None:
        _check(self.prior_interrupted, "prior_interrupted", 0.0, 1e6)
        _check(self.prior_completed, "prior_completed", 0.0, 1e6)
        self._check_levels()

    def _counted(self, evidence: tuple[int, int], command: Command) -> tuple[int, int]:
        """(k, n − k) after one more command: the interrupted or failed ones, the others."""
        interrupted, completed = evidence
        if command.outcome == "completed":
            return interrupted, completed + 1
        return interrupted + 1, completed

    def _beta(self, evidence: tuple[int, int]) -> tuple[float, float]:
        """π ~ Beta(a₀ + k, b₀ + n − k)."""
        interrupted, completed = evidence
        return self.prior_interrupted + interrupted, self.prior_completed + completed


def _check_decision(credibility: float, low: tuple[str, float], high: tuple[str, float]) -> None:
    """c in (0.5, 1); both levels, (name, value), in (0, 1), the lower at most the higher."""
    if not (isinstance(credibility, int | float) and 0.5 < credibility < 1.0):
        raise InputError(
            f"credibility must be in (0.5, 1), not {credibility}", loc=("credibility",)
        )
    for name, value in (low, high):
        if not (isinstance(value, int | float) and 0.0 < value < 1.0):
            raise InputError(f"{name} must be in (0, 1), not {value}", loc=(name,))
    if low[1] > high[1]:
        raise InputError(
            f"{low[0]} ({low[1]:g}) must not be above {high[0]} ({high[1]:g})", loc=(low[0],)
        )


def _band(a: float, b: float, credibility: float) -> tuple[float, float]:
    """The central credible interval [q_{1−c}, q_c] of Beta(a, b): the estimate's band. A
    verdict is the band wholly on one side of its level."""
    return beta_quantile(1.0 - credibility, a, b), beta_quantile(credibility, a, b)


def _inverse_trust(**parameters: Any) -> InverseTrust:
    """``inverse-trust`` by name: its parameters are τ_T, τ_U and the weighting, which every
    file and command gives in their own fields (trustworthy, untrustworthy, weights, …)."""
    return InverseTrust(**parameters)


ESTIMATORS: Registry[Callable[..., TrustEstimator]] = Registry(
    "trust estimator",
    """The trust estimators by name (``inverse-trust``, ``beta-reputation``,
    ``bayes-interruption``): each is called with its parameters as keywords and returns a
    `TrustEstimator` (`make_estimator` checks them). Register your own with
    ``@ESTIMATORS.register(name)``, or name one as ``module:callable``.""",
)
ESTIMATORS.register(DEFAULT_ESTIMATOR)(_inverse_trust)
ESTIMATORS.register("beta-reputation")(BetaReputation)
ESTIMATORS.register("bayes-interruption")(BayesInterruption)

#: Each shipped estimator's parameters (docs/estimators.md), for messages and checks.
PARAMETERS: dict[str, tuple[str, ...]] = {
    "beta-reputation": tuple(f.name for f in fields(BetaReputation)),
    "bayes-interruption": tuple(f.name for f in fields(BayesInterruption)),
}


def make_estimator(
    name: str,
    parameters: Mapping[str, float],
    inverse: InverseTrust,
    *,
    max_commands: int | None = None,
) -> TrustEstimator:
    """The estimator `name` with `parameters`; ``inverse-trust`` is `inverse` itself (its
    parameters are the thresholds and weighting given in their own fields). Given
    `max_commands`, another estimator is refused when it cannot reach both verdicts within
    that many commands (inverse trust is checked where it always was).

    Raises:
        InputError: an unknown name, an unknown parameter or a value out of range (loc: the
            parameter's name), parameters given to inverse-trust, or verdicts out of reach.
    """
    if name == DEFAULT_ESTIMATOR:
        if parameters:
            raise InputError(
                "inverse-trust takes no parameters here: its τ_T, τ_U and weighting have"
                " fields of their own",
                loc=(next(iter(parameters)),),
            )
        return inverse
    factory = ESTIMATORS.get(name)
    known = PARAMETERS.get(name)
    if known is not None:
        for key in parameters:
            if key not in known:
                raise InputError(
                    f"unknown parameter '{key}' of {name} (known: {', '.join(known)})", loc=(key,)
                )
    try:
        made = factory(**parameters)
    except TypeError as error:  # a user's estimator refusing a keyword
        raise InputError(f"{name} refused its parameters ({error})") from None
    if not isinstance(made, TrustEstimator):
        raise InputError(
            f"'{name}' made a {type(made).__name__}, which lacks assess, assessing,"
            " check_reachable or describe"
        )
    if max_commands is not None:
        made.check_reachable(max_commands)
    return made
