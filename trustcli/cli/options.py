"""What the commands share: option types, their panels, and the checks of their values."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from trustcli.core.cases import LEARNING
from trustcli.core.explanation import SELECTORS
from trustcli.core.scenario import Scenario
from trustcli.core.trust import InverseTrust
from trustcli.errors import InputError
from trustcli.files import load_scenario, shipped
from trustcli.files.preconditions import PICTURE_FORMATS

DEFAULT_SCENARIO = Path("scenarios/patrol.yaml")
#: Upper bounds of the counts a command takes: far above any study, low enough that a typo
#: (an extra zero or three) is an error and not a week of computing or exhausted memory.
MAX_RUNS = 100_000
MAX_CASES = 10_000


#: --adapt-with: how a learning session adapts (`trustcli.core.cases.LEARNING`).
Learning = StrEnum("Learning", {name: name for name in LEARNING})


#: --format: a picture format, or none (no figures: a sweep's many evaluations, a script
#: reading results.json).
FigureFormat = StrEnum("FigureFormat", {name: name for name in (*PICTURE_FORMATS, "none")})


FILES = "Files"
RUN = "Run"
OUTPUT = "Output"


def file_option(*flags: str, help: str) -> Any:
    """A typer option naming a file (its flag, perhaps a short one, and its help): FILE in
    the usage, listed in the Files panel."""
    return typer.Option(*flags, metavar="FILE", help=help, rich_help_panel=FILES)


def _complete_selectors(incomplete: str) -> list[str]:
    return [n for n in SELECTORS.names() if n.startswith(incomplete)]


def _complete_weights(incomplete: str) -> list[str]:
    from trustcli.core.trust import WEIGHTS

    return [n for n in WEIGHTS.names() if n.startswith(incomplete)]


def _complete_estimators(incomplete: str) -> list[str]:
    from trustcli.core.estimators import ESTIMATORS

    return [n for n in ESTIMATORS.names() if n.startswith(incomplete)]


def _complete_operators(incomplete: str) -> list[str]:
    return [n for n in ("speed-focused", "detection-focused") if n.startswith(incomplete)]


ScenarioOption = Annotated[
    Path,
    file_option(
        "--scenario",
        "-s",
        help="Scenario file (kind: scenario). A relative path is looked up in the current"
        " folder, then among the shipped files (`trust init` copies them out).",
    ),
]
MethodOption = Annotated[
    str,
    typer.Option(
        "--method",
        "-m",
        metavar="SELECTOR",
        help="selectFeedback variant: "
        + ", ".join(n for n in SELECTORS.names())
        + ", or module:callable for one of your own.",
        autocompletion=_complete_selectors,
        rich_help_panel=RUN,
    ),
]
OperatorOption = Annotated[
    str | None,
    typer.Option(
        "--operator",
        metavar="OPERATOR[,OPERATOR…]",
        help="Simulated operators of the scenario (speed-focused, detection-focused), or"
        " module:callable; comma-separated where a command takes several.",
        autocompletion=_complete_operators,
        rich_help_panel=RUN,
    ),
]
SeedOption = Annotated[
    int, typer.Option("--seed", help="Seed of every random draw.", rich_help_panel=RUN)
]
JsonOption = Annotated[
    bool,
    typer.Option(
        "--json", help="Print the result as JSON instead of tables.", rich_help_panel=OUTPUT
    ),
]
TauTOption = Annotated[
    float, typer.Option("--tau-t", help="τ_T, the trustworthy threshold.", rich_help_panel=RUN)
]
TauUOption = Annotated[
    float,
    typer.Option("--tau-u", help="τ_U, the untrustworthy threshold.", rich_help_panel=RUN),
]
WeightsOption = Annotated[
    str,
    typer.Option(
        "--weights",
        metavar="WEIGHTING",
        help="Trust weighting: uniform, recency, per-reason, or module:callable.",
        autocompletion=_complete_weights,
        rich_help_panel=RUN,
    ),
]
ReasonWeightsOption = Annotated[
    str | None,
    typer.Option(
        "--reason-weights",
        help="With --weights per-reason: w by how a command ended,"
        " e.g. 'contact=3,missed=2' (1 elsewhere).",
        rich_help_panel=RUN,
    ),
]
EstimatorOption = Annotated[
    str,
    typer.Option(
        "--estimator",
        metavar="ESTIMATOR",
        help="Trust estimator: inverse-trust (the paper's, with --tau-t,"
        " --tau-u, --weights), beta-reputation, bayes-interruption, or module:callable.",
        autocompletion=_complete_estimators,
        rich_help_panel=RUN,
    ),
]
EstimatorParamsOption = Annotated[
    str | None,
    typer.Option(
        "--estimator-params",
        help="The estimator's parameters, e.g. 'forgetting=0.8,credibility=0.9'; any not"
        " named keep their defaults (the project's documentation, 'Trust estimators').",
        rich_help_panel=RUN,
    ),
]
FigureWidthOption = Annotated[
    str,
    typer.Option(
        "--figure-width",
        metavar="WIDTH",
        help="Width of the figures drawn: 'column' (3.5 in), 'two-column' (7.16 in, a page's"
        " full width) or inches.",
        rich_help_panel=OUTPUT,
    ),
]
OutOption = Annotated[
    Path | None,
    typer.Option("--out", "-o", help="Write the result to this file.", rich_help_panel=OUTPUT),
]


#: The names of a JSON Lines file (one record a line): a .json reader cannot read one.
JSON_LINES = (".jsonl", ".ndjson")


def check_json_lines(path: Path | None, what: str) -> None:
    """InputError unless `path` (an output of JSON Lines: `what` it holds) is named as such.

    A user who names the runs runs.json expects one JSON document; JSON Lines (a record a
    line, written as each is made, so that a stopped command keeps what it did) is not one,
    and no JSON reader takes it. So the name says what the file holds, as the help does.
    """
    if path is not None and path.suffix.lower() not in JSON_LINES:
        raise InputError(
            f"{what} are written as JSON Lines, one record a line (not one JSON document):"
            f" name the file {' or '.join(JSON_LINES)}",
            source=str(path),
        )


def scenario_from(path: str | Path) -> Scenario:
    return load_scenario(shipped(path))


def check_selector(method: str) -> None:
    try:
        SELECTORS.get(method)
    except InputError as error:
        raise error.within(source="--method") from None


def check_operators(patrol, names, option: str = "--operator") -> None:
    """Each of `names` is one of `patrol`'s operators (or an importable one of the user's
    own); InputError naming `option` otherwise."""
    for name in names:
        try:
            patrol.operator(name)
        except InputError as error:
            raise error.within(source=option) from None


def operator_names(operator: str | None, option: str = "--operator") -> list[str]:
    """The names of `option` (comma-separated); InputError when none is given."""
    names = [name.strip() for name in (operator or "").split(",") if name.strip()]
    if not names:
        raise InputError(f"name a simulated operator: {option} NAME[,NAME…]", source=option)
    return names


def rng_from(seed: int) -> np.random.Generator:
    if not 0 <= seed < 2**63:
        raise InputError(f"must be a whole number in 0 … 2^63 − 1, not {seed}", source="--seed")
    return np.random.default_rng(seed)


def trust_options(
    threshold_t: float, threshold_u: float, weights: str, reason_weights: str | None
) -> InverseTrust:
    """The InverseTrust of the command line's --tau-t, --tau-u, --weights, --reason-weights."""
    from trustcli.core.trust import WEIGHT_KEYS

    table = _key_values(reason_weights, "--reason-weights", "reason=weight")
    try:  # InverseTrust's own checks, and the simulator's reasons: each named by its option
        trust = InverseTrust(threshold_t, threshold_u, weights, reason_weights=table)
        trust.check_reasons(WEIGHT_KEYS)
    except InputError as error:
        where = _TRUST_OPTIONS.get(error.loc[0] if error.loc else None, "--weights")
        raise InputError(error.problem, source=where) from None
    return trust


#: The option of each InverseTrust attribute (its errors' `loc`).
_TRUST_OPTIONS = {
    "trustworthy": "--tau-t/--tau-u",
    "untrustworthy": "--tau-t/--tau-u",
    "weights": "--weights",
    "reason_weights": "--reason-weights",
}


def estimator_options(
    name: str,
    parameters: str | None,
    inverse: InverseTrust,
    *,
    max_commands: int | None = None,
):
    """The trust estimator of --estimator and --estimator-params: `inverse` (made of --tau-t,
    --tau-u, --weights, --reason-weights) for inverse-trust, else the one named, which those
    options do not apply to."""
    from trustcli.core.estimators import DEFAULT_ESTIMATOR, make_estimator

    table = _key_values(parameters, "--estimator-params", "name=value")
    # The defaults of --tau-t, --tau-u and --weights are InverseTrust's: others were asked for
    default = InverseTrust()
    asked = (inverse.trustworthy, inverse.untrustworthy, inverse.weights)
    if name != DEFAULT_ESTIMATOR and asked != (
        default.trustworthy,
        default.untrustworthy,
        default.weights,
    ):
        raise InputError(
            f"--tau-t, --tau-u, --weights and --reason-weights go with --estimator"
            f" inverse-trust, not {name}",
            source="--estimator",
        )
    try:
        return make_estimator(name, table, inverse, max_commands=max_commands)
    except InputError as error:
        source = "--estimator-params" if error.loc else "--estimator"
        raise InputError(error.problem, source=source) from None


def _key_values(text: str | None, option: str, form: str) -> dict[str, float]:
    """'a=1,b=2' as {a: 1.0, b: 2.0}; InputError naming `option` for an item not of `form`."""
    table: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in (text or "").split(","))):
        key, sep, value = item.partition("=")
        try:
            table[key.strip()] = float(value)
        except ValueError:
            raise InputError(f"'{item}' is not of the form {form}", source=option) from None
        if not sep or not key.strip():
            raise InputError(f"'{item}' is not of the form {form}", source=option)
    return table


def check_mode(context, mode: str | None, *, only_learn, only_retrieve) -> None:
    """InputError for an option given on the command line that the chosen mode ignores."""
    # typer's own option parser (typer._click), which says where each value came from
    from typer._click.core import ParameterSource

    given = {
        p.name: max(p.opts, key=len)
        for p in context.command.params
        if context.get_parameter_source(p.name) == ParameterSource.COMMANDLINE
    }
    unused = [given[n] for n in (only_retrieve if mode else only_learn) if n in given]
    if unused:
        raise InputError(
            f"{', '.join(unused)} only applies " + ("without --learn" if mode else "with --learn"),
            source="trust adapt",
        )
