"""The portable math of `trustcli.sim.arith`: its accuracy, and its bits in both modes.

Accuracy is measured in ulps twice: against exact values (Python's `decimal`, at 60 digits,
whose `exp` and `ln` are correctly rounded and whose sine, cosine and arctangent are summed
here from their series), where the documented bound of 1 ulp must hold; and against CPython's
`math` (the platform's libm, itself within about half an ulp), within 2 ulp as asked of the
module. Inputs are random over each function's documented range plus the edges where a
reduction changes branch. The bits: the compiled kernels against their `.py_func` and against
a plain-Python process (`TRUST_PURE_PYTHON=1`), value for value.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from decimal import Decimal, localcontext
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from trustcli.sim import arith
from trustcli.sim.arith import atan2, cos, exp, hypot, log, normal_pair, sin, sincos_turn

pytestmark = pytest.mark.usefixtures("kernels")

ROOT = Path(__file__).resolve().parents[2]
N = 20_000
COMPILED = hasattr(exp, "py_func") and exp is not exp.py_func
needs_numba = pytest.mark.skipif(not COMPILED, reason="kernels run uncompiled (plain Python)")

# ---------------------------------------------------------------------------------------------
# Exact references.

_PREC = 60
_TINY = Decimal(10) ** -(_PREC - 2)


def _series(first: Decimal, step) -> Decimal:
    """Σ of the terms from `first`, each made from the last by step(term, k), k = 1, 2, ...,
    until they are negligible."""
    total, term, k = Decimal(0), first, 0
    while term != 0 and (total == 0 or abs(term) > _TINY * abs(total)):
        total += term
        k += 1
        term = step(term, k)
    return total


def _atan_small(x: Decimal) -> Decimal:
    """atan(x) for |x| ≤ 0.2 by its series, x − x³/3 + x⁵/5 − ..."""
    x2 = x * x
    total, power, k = Decimal(0), x, 0
    while power != 0 and abs(power) > _TINY * abs(x):
        total += power / (2 * k + 1) if k % 2 == 0 else -power / (2 * k + 1)
        power *= x2
        k += 1
    return total


def _atan(x: Decimal) -> Decimal:
    """atan(x) for any x, exactly to ~58 digits."""
    with localcontext() as context:
        context.prec = _PREC
        if x < 0:
            return -_atan(-x)
        if x > 1:
            return _HALF_PI - _atan(1 / x)
        for _ in range(3):  # atan(x) = 2·atan(x / (1 + sqrt(1 + x²)))
            x = x / (1 + (1 + x * x).sqrt())
        return 8 * _atan_small(x)


with localcontext() as _context:
    _context.prec = _PREC + 5
    _PI = 16 * _atan_small(Decimal(1) / 5) - 4 * _atan_small(Decimal(1) / 239)
    _HALF_PI = _PI / 2


def _sin_cos_reduced(r: Decimal) -> tuple[Decimal, Decimal]:
    """(sin r, cos r) by their series, |r| ≤ π/4."""
    r2 = r * r
    s = _series(r, lambda t, k: -t * r2 / ((2 * k) * (2 * k + 1)))
    c = _series(Decimal(1), lambda t, k: -t * r2 / ((2 * k - 1) * (2 * k)))
    return s, c


def exact_sin_cos(x: Decimal) -> tuple[Decimal, Decimal]:
    """(sin x, cos x) to ~58 digits for |x| ≤ 1e6."""
    with localcontext() as context:
        context.prec = _PREC
        k = (x / _HALF_PI).to_integral_value()
        s, c = _sin_cos_reduced(x - k * _HALF_PI)
        return ((s, c), (c, -s), (-s, -c), (-c, s))[int(k) % 4]


def exact_atan2(y: Decimal, x: Decimal) -> Decimal:
    """atan2(y, x) to ~58 digits (not both zero)."""
    with localcontext() as context:
        context.prec = _PREC
        if x == 0:
            return _HALF_PI if y > 0 else -_HALF_PI
        a = _atan(y / x)
        if x > 0:
            return a
        return a - _PI if y.is_signed() else a + _PI


def exact_exp(x: Decimal) -> Decimal:
    with localcontext() as context:
        context.prec = _PREC
        return x.exp()


def exact_log(x: Decimal) -> Decimal:
    with localcontext() as context:
        context.prec = _PREC
        return x.ln()


def exact_hypot(x: Decimal, y: Decimal) -> Decimal:
    with localcontext() as context:
        context.prec = _PREC
        return (x * x + y * y).sqrt()


def exact_turn(u: Decimal) -> tuple[Decimal, Decimal]:
    """(cos 2πu, sin 2πu) to ~58 digits, reduced by whole turns exactly."""
    with localcontext() as context:
        context.prec = _PREC
        c, s = exact_sin_cos(2 * _PI * (u - u.to_integral_value()))[::-1]
        return c, s


def ulps(got: float, exact: Decimal) -> float:
    """|got − exact| in units in the last place of `exact` (in its own binade)."""
    if exact == 0:
        return 0.0 if got == 0 else math.inf
    if math.isnan(got) or math.isinf(got):
        return math.inf
    nearest = float(exact)
    if nearest == 0:  # below half the least subnormal
        return float(abs(Decimal(got) - exact) / Decimal(math.ldexp(1.0, -1074)))
    m, e = math.frexp(nearest)
    if abs(m) == 0.5 and abs(Decimal(nearest)) > abs(exact):
        e -= 1  # exact is below the power of two it rounds to
    ulp = Decimal(math.ldexp(1.0, max(e - 53, -1074)))
    return float(abs(Decimal(got) - exact) / ulp)


def ulps_from(got: float, reference: float) -> float:
    """|got − reference| in ulps of the double `reference` (for math's results)."""
    return ulps(got, Decimal(reference)) if reference != 0 else (0.0 if got == 0 else math.inf)


# ---------------------------------------------------------------------------------------------
# Inputs: random over the documented ranges, and the edges.


def _rng(name: str) -> np.random.Generator:
    return np.random.default_rng(sum(map(ord, name)))


def _neighbours(values) -> list[float]:
    """Each value and the doubles either side of it."""
    out = []
    for v in values:
        out += [math.nextafter(v, -math.inf), v, math.nextafter(v, math.inf)]
    return out


def exp_inputs(n: int = N) -> list[float]:
    rng = _rng("exp")
    xs = rng.uniform(-700, 700, n // 2).tolist()
    xs += rng.uniform(-1, 1, n // 4).tolist()
    xs += (rng.choice((-1.0, 1.0), n // 4) * 10.0 ** rng.uniform(-20, 0, n // 4)).tolist()
    ln2 = math.log(2.0)
    edges = [0.0, -0.0, 1e-300, -1e-300, 5e-324, 1.0, -1.0, 700.0, -700.0, 709.78, -708.39]
    edges += [k * ln2 for k in range(-1010, 1021, 7)] + [(k + 0.5) * ln2 for k in range(-8, 8)]
    return xs + _neighbours(edges)


def log_inputs(n: int = N) -> list[float]:
    rng = _rng("log")
    xs = (10.0 ** rng.uniform(-300, 300, n // 2)).tolist()
    xs += (1.0 + rng.uniform(-0.3, 0.5, n // 4)).tolist()
    xs += (1.0 + rng.choice((-1.0, 1.0), n // 4) * 10.0 ** rng.uniform(-15, -1, n // 4)).tolist()
    edges = [1.0, 2.0, 0.5, math.sqrt(0.5), math.sqrt(2.0), math.e, 10.0, 5e-324, 1e-310]
    edges += [2.2250738585072014e-308, 1.7976931348623157e308]
    return xs + [x for x in _neighbours(edges) if 0 < x < math.inf]


def trig_inputs(n: int = N) -> list[float]:
    rng = _rng("trig")
    xs = rng.uniform(-10, 10, n // 2).tolist()
    xs += rng.uniform(-1e4, 1e4, n // 4).tolist()
    xs += (rng.choice((-1.0, 1.0), n // 8) * 10.0 ** rng.uniform(-20, 0, n // 8)).tolist()
    xs += rng.uniform(-math.pi / 4, math.pi / 4, n // 8).tolist()
    edges = [0.0, -0.0, 1e-300, math.pi / 4, -math.pi / 4, 1e4, -1e4]
    edges += [k * (math.pi / 2) for k in range(-6366, 6367, 7)]
    edges += [(k + 0.5) * (math.pi / 2) for k in range(-12, 12)]
    return xs + _neighbours(edges)


def turn_inputs(n: int = N) -> list[float]:
    rng = _rng("turn")
    us = rng.random(n).tolist()
    us += (10.0 ** rng.uniform(-20, 0, n // 10)).tolist()
    edges = [k / 8 for k in range(1, 8)] + [2.0**-53, 2.0**-30]
    edges += [(2 * k + 1) / 32 for k in range(16)]  # where 8u is a half-integer
    return [0.0, 5e-324, 1.0 - 2.0**-53] + us + _neighbours(edges)


def atan2_inputs(n: int = N) -> list[tuple[float, float]]:
    rng = _rng("atan2")
    angle = rng.uniform(-math.pi, math.pi, n // 2)
    radius = 10.0 ** rng.uniform(-5, 5, n // 2)
    pairs = list(zip((radius * np.sin(angle)).tolist(), (radius * np.cos(angle)).tolist()))
    pairs += list(zip(rng.uniform(-10, 10, n // 4).tolist(), rng.uniform(-10, 10, n // 4).tolist()))
    scale = rng.choice((-1.0, 1.0), (n // 4, 2)) * 10.0 ** rng.uniform(-300, 300, (n // 4, 2))
    pairs += [tuple(p) for p in scale.tolist()]
    edges = [(0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (1.0, 1.0)]
    edges += [(1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (1e-300, 1.0), (1.0, 1e-300)]
    edges += [(1e-300, -1.0), (3.0, 4.0), (1e300, 1e300), (1e-300, 1e-300), (1.0, 3.0)]
    for y, x in edges[:]:
        edges += [(math.nextafter(y, math.inf), x), (y, math.nextafter(x, -math.inf))]
    # tan(i/16)-ish ratios: the table's breakpoints, and half-way between them
    edges += [(k / 32, 1.0) for k in range(33)] + [(1.0, k / 32) for k in range(1, 33)]
    return pairs + edges


def hypot_inputs(n: int = N) -> list[tuple[float, float]]:
    rng = _rng("hypot")
    a = rng.uniform(-100, 100, (n // 2, 2))
    b = rng.choice((-1.0, 1.0), (n // 2, 2)) * 10.0 ** rng.uniform(-150, 150, (n // 2, 2))
    edges = [(0.0, 0.0), (3.0, 4.0), (-3.0, 4.0), (1.0, 1e-20), (0.0, -2.0)]
    return [tuple(p) for p in a.tolist() + b.tolist()] + edges


# ---------------------------------------------------------------------------------------------
# Accuracy.


def _worst(pairs) -> tuple[float, object]:
    """The largest error and the input it came from, over (error, input) pairs."""
    return max(pairs, key=lambda p: p[0])


def test_the_constants_are_the_values_they_name():
    with localcontext() as context:
        context.prec = _PREC
        ln2, pio2 = Decimal(2).ln(), _HALF_PI
        assert abs(Decimal(arith._LN2_HI) + Decimal(arith._LN2_LO) - ln2) < Decimal(2) ** -85
        parts = (arith._PIO2_1, arith._PIO2_2, arith._PIO2_3, arith._PIO2_4)
        assert abs(sum(map(Decimal, parts)) - pio2) < Decimal(2) ** -150
        for part in parts[:3] + (arith._LN2_HI,):  # few enough bits for exact products
            mantissa = math.frexp(part)[0] * 2.0**53
            assert mantissa == int(mantissa) and int(mantissa) % 2**20 == 0
        for hi, lo, value in (
            (arith._PI_HI, arith._PI_LO, _PI),
            (arith._PIO2_HI, arith._PIO2_LO, _HALF_PI),
            *(
                (h, lo, _atan(Decimal(i) / 16))
                for i, (h, lo) in enumerate(zip(arith._ATAN_HI, arith._ATAN_LO))
            ),
        ):
            assert hi == float(value) and lo == float(value - Decimal(hi))


EXACT_CASES = {
    "exp": (exp_inputs, lambda x: (exp(x),), lambda x: (exact_exp(Decimal(x)),)),
    "log": (log_inputs, lambda x: (log(x),), lambda x: (exact_log(Decimal(x)),)),
    "sin": (trig_inputs, lambda x: (sin(x),), lambda x: exact_sin_cos(Decimal(x))[:1]),
    "cos": (trig_inputs, lambda x: (cos(x),), lambda x: exact_sin_cos(Decimal(x))[1:]),
    "sincos_turn": (turn_inputs, sincos_turn, lambda u: exact_turn(Decimal(u))),
    "atan2": (
        atan2_inputs,
        lambda p: (atan2(*p),),
        lambda p: (exact_atan2(Decimal(p[0]), Decimal(p[1])),),
    ),
    "hypot": (
        hypot_inputs,
        lambda p: (hypot(*p),),
        lambda p: (exact_hypot(Decimal(p[0]), Decimal(p[1])),),
    ),
}
#: The documented bounds [ulp].
BOUND = {"hypot": 1.5}


@pytest.mark.parametrize("name", sorted(EXACT_CASES))
def test_within_its_bound_of_the_exact_value(name):
    inputs, ours, exact = EXACT_CASES[name]
    errors = (
        (max(ulps(g, e) for g, e in zip(ours(v), exact(v))), v)
        for v in inputs()
        if not (name == "atan2" and v == (0.0, 0.0))
    )
    worst, at = _worst(errors)
    assert worst <= BOUND.get(name, 1.0), (name, worst, at)


MATH_CASES = {
    "exp": (exp_inputs, exp, math.exp),
    "log": (log_inputs, log, math.log),
    "sin": (trig_inputs, sin, math.sin),
    "cos": (trig_inputs, cos, math.cos),
}


@pytest.mark.parametrize("name", sorted(MATH_CASES))
def test_within_2_ulp_of_math(name):
    inputs, ours, theirs = MATH_CASES[name]
    worst, at = _worst((ulps_from(ours(x), theirs(x)), x) for x in inputs())
    assert worst <= 2.0, (name, worst, at)


def test_atan2_and_hypot_within_2_ulp_of_math():
    worst, at = _worst(
        (ulps_from(atan2(y, x), math.atan2(y, x)), (y, x)) for y, x in atan2_inputs()
    )
    assert worst <= 2.0, (worst, at)
    worst, at = _worst(
        (ulps_from(hypot(x, y), math.hypot(x, y)), (x, y)) for x, y in hypot_inputs()
    )
    assert worst <= 2.0, (worst, at)


def test_sincos_turn_against_math_and_on_the_circle():
    """Against (cos 2πu, sin 2πu) in math's doubles, whose own error is the angle's: fl(2π)
    is 2.4e-16 short of 2π and the product rounds by up to half an ulp of the angle, which
    moves a sine or cosine by as much (math.sin(2*math.pi*0.5) is 1.2e-16, not 0)."""
    short = float(Decimal(2 * math.pi) - 2 * _PI)  # fl(2π) − 2π, about −2.4e-16
    worst = 0.0
    for u in turn_inputs():
        c, s = sincos_turn(u)
        angle = 2 * math.pi * u
        slack = abs(short) * u + math.ulp(angle) / 2
        for got, want in ((c, math.cos(angle)), (s, math.sin(angle))):
            error = abs(got - want)
            assert error <= 2 * math.ulp(want) + slack, (u, got, want)
            worst = max(worst, error / (2 * math.ulp(want) + slack))
        assert abs(c * c + s * s - 1.0) <= 4e-16, u
    assert worst <= 1.0


def test_edges_and_exact_values():
    assert exp(0.0) == 1.0 and exp(-0.0) == 1.0
    assert exp(710.0) == math.inf and exp(-746.0) == 0.0 and math.isnan(exp(math.nan))
    assert exp(709.782712893384) == math.exp(709.782712893384)  # the largest finite one
    assert exp(-745.0) == math.exp(-745.0)  # subnormal, 2**-1074·(1 + ...)
    assert exp(math.inf) == math.inf and exp(-math.inf) == 0.0
    assert log(1.0) == 0.0 and math.copysign(1.0, log(1.0)) == 1.0
    assert log(0.0) == -math.inf and log(-0.0) == -math.inf
    assert math.isnan(log(-1.0)) and math.isnan(log(math.nan)) and log(math.inf) == math.inf
    assert log(5e-324) == math.log(5e-324)
    assert sin(0.0) == 0.0 and cos(0.0) == 1.0 and sin(1e-300) == 1e-300
    for bad in (math.inf, -math.inf, math.nan, 1e18, -1e300):
        assert math.isnan(sin(bad)) and math.isnan(cos(bad))
    quarter = {0.0: (1.0, 0.0), 0.25: (0.0, 1.0), 0.5: (-1.0, 0.0), 0.75: (0.0, -1.0)}
    for u, (c, s) in quarter.items():
        got = sincos_turn(u)
        assert got == (c, s) and all(
            math.copysign(1.0, g) == math.copysign(1.0, w) for g, w in zip(got, (c, s))
        ), u
    assert sincos_turn(0.125)[0] == sincos_turn(0.125)[1] == math.sqrt(0.5)
    assert sincos_turn(-0.25) == (0.0, -1.0) and sincos_turn(1.25) == (0.0, 1.0)
    assert sincos_turn(2.0**50 + 0.25) == (0.0, 1.0) and sincos_turn(2.0**60) == (1.0, 0.0)
    assert all(math.isnan(v) for v in sincos_turn(math.inf) + sincos_turn(math.nan))
    assert atan2(0.0, -1.0) == math.pi and atan2(-0.0, -1.0) == -math.pi
    assert atan2(0.0, 0.0) == 0.0 and atan2(-0.0, -0.0) == 0.0
    assert atan2(1.0, 0.0) == math.pi / 2 and atan2(-1.0, 0.0) == -math.pi / 2
    assert atan2(1.0, 1.0) == math.pi / 4 and atan2(-1.0, -1.0) == -3 * math.pi / 4
    for y in (math.inf, -math.inf, 1.0, -1.0, 0.0):
        for x in (math.inf, -math.inf, 1.0, -1.0):
            assert atan2(y, x) == math.atan2(y, x), (y, x)
    assert math.isnan(atan2(math.nan, 1.0)) and math.isnan(atan2(1.0, math.nan))
    assert hypot(3.0, -4.0) == 5.0 and hypot(0.0, 0.0) == 0.0
    assert normal_pair(0.0, 0.0) == (0.0, 0.0)
    assert math.copysign(1.0, normal_pair(0.0, 0.0)[0]) == 1.0  # a radius of +0.0


@given(st.floats(allow_nan=False), st.floats(allow_nan=False))
def test_atan2_is_odd_in_y(y, x):
    if not (x == 0 and y == 0):
        assert atan2(-y, x) == -atan2(y, x)


# ---------------------------------------------------------------------------------------------
# normal_pair: the distribution.


def _normals(count: int, seed: int = 7) -> np.ndarray:
    u = np.random.default_rng(seed).random(count).tolist()
    out = []
    for u1, u2 in zip(u[::2], u[1::2]):
        out += normal_pair(u1, u2)
    return np.array(out)


def test_normal_pair_is_standard_normal():
    z = _normals(200_000)
    n = len(z)
    assert abs(z.mean()) < 4 / math.sqrt(n)
    assert abs(z.var() - 1.0) < 4 * math.sqrt(2 / n)
    assert stats.kstest(z, stats.norm.cdf).pvalue > 0.001
    first, second = z[::2], z[1::2]  # the two of a pair are uncorrelated
    assert abs(np.corrcoef(first, second)[0, 1]) < 4 / math.sqrt(n / 2)


# ---------------------------------------------------------------------------------------------
# The bits: compiled against plain Python.

ARGUMENTS = {
    "exp": lambda: [(x,) for x in exp_inputs(2000) + [-720.0, -740.0, -745.1, 709.7]],
    "log": lambda: [(x,) for x in log_inputs(2000) + [0.0, -1.0, math.inf, 1e-320]],
    "sin": lambda: [(x,) for x in trig_inputs(2000) + [1e10, 1e17, -3e6]],
    "cos": lambda: [(x,) for x in trig_inputs(2000) + [1e10, 1e17, -3e6]],
    "sincos_turn": lambda: [(u,) for u in turn_inputs(2000) + [-0.3, 7.9, 2.0**50 + 0.75]],
    "atan2": lambda: atan2_inputs(2000) + [(0.0, 0.0), (1e308, -1e-308), (math.inf, 1.0)],
    "hypot": lambda: hypot_inputs(2000),
    "normal_pair": lambda: [tuple(p) for p in _rng("pair").random((2000, 2)).tolist()],
}


def _bits(value) -> list[str]:
    """A result's bits, as hex (a tuple's each)."""
    return [float(v).hex() for v in (value if isinstance(value, tuple) else (value,))]


@needs_numba
@pytest.mark.parametrize("name", sorted(ARGUMENTS))
def test_compiled_gives_the_plain_functions_bits(name):
    function = getattr(arith, name)
    assert hasattr(function, "py_func") and function is not function.py_func
    for args in ARGUMENTS[name]():
        assert _bits(function(*args)) == _bits(function.py_func(*args)), (name, args)


_PLAIN = """
import json, sys
from trustcli.sim import arith
assert arith.exp.py_func is arith.exp, "not plain Python"
cases = json.load(sys.stdin)
json.dump({name: [[float(v).hex() for v in (r if isinstance(r, tuple) else (r,))]
                  for r in (getattr(arith, name)(*map(float.fromhex, args)) for args in rows)]
           for name, rows in cases.items()}, sys.stdout)
"""


@needs_numba
def test_compiled_gives_a_plain_python_processes_bits():
    """The `.py_func`s call the compiled helpers; a TRUST_PURE_PYTHON=1 process has none."""
    cases = {
        name: [[float(a).hex() for a in args] for args in make()]
        for name, make in ARGUMENTS.items()
    }
    env = {**os.environ, "TRUST_PURE_PYTHON": "1"}
    done = subprocess.run(
        [sys.executable, "-c", _PLAIN],
        input=json.dumps(cases),
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    plain = json.loads(done.stdout)
    for name, rows in cases.items():
        function = getattr(arith, name)
        for args, bits in zip(rows, plain[name]):
            assert _bits(function(*map(float.fromhex, args))) == bits, (name, args)


@needs_numba
@given(st.floats(), st.floats())
def test_compiled_and_plain_agree_everywhere(a, b):
    for function, args in (
        (exp, (a,)),
        (log, (a,)),
        (sin, (a,)),
        (cos, (a,)),
        (sincos_turn, (a,)),
        (atan2, (a, b)),
        (hypot, (a, b)),
    ):
        assert _bits(function(*args)) == _bits(function.py_func(*args)), (function, args)
