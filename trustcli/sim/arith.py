"""Portable floating-point math: exp, log, sin, cos, atan2 and friends with the same bits on
every machine.

A simulation's results must not depend on the machine it runs on, yet libm's functions do:
glibc picks an FMA or a non-FMA variant of `exp`, `sin`, `cos` by the CPU it finds, other
libms round otherwise, numpy's ufuncs go through SIMD code (SVML, Highway) whose last bits
vary with the instruction set, and BLAS fuses products. IEEE-754 fixes the result of + − × ÷
and sqrt (exactly rounded), and of exact helpers (`math.floor`, `math.frexp`, `math.ldexp`,
`abs`, comparisons), and nothing else. Every function here is made of those operations alone,
in a fixed order (no `**`, which calls libm's `pow`; no fma; no numpy ufunc), so it gives the
same bits in CPython and compiled by numba (no fastmath, so no contraction or reassociation),
on x86-64 and ARM alike.

The rule for the simulator: in the path of a result, only the functions of this module and
+ − × ÷ and `math.sqrt`.

The methods are the classic ones (Cody & Waite's range reductions; fdlibm's formulas for the
reduced arguments and its split constants), with Taylor polynomials taken far enough that
their truncation is below 2**-58 of the result; where an argument is reduced inexactly it is
carried as a double-double (hi + lo, by Dekker's and Knuth's exact sums and products).
Accuracy is stated against the exact result, in units in the last place of the result (ulp).
"""

from __future__ import annotations

import math

from trustcli.sim.compiled import kernel

# ---------------------------------------------------------------------------------------------
# Constants (decimal literals of exactly the doubles meant; each one round-trips).

#: Veltkamp's splitter, 2**27 + 1.
_SPLIT = 134217729.0

#: ln 2 in two parts: the high part has 32 significant bits (fdlibm's ln2_hi), so its product
#: with any exponent |k| < 2**21 is exact.
_LN2_HI = 0.6931471803691238
_LN2_LO = 1.9082149292705877e-10
_INV_LN2 = 1.4426950408889634
#: exp overflows above ln(DBL_MAX) and is below half the least subnormal under ln(2**-1075).
_EXP_OVER = 709.782712893384
_EXP_UNDER = -745.1332191019412
_SQRT_HALF = 0.7071067811865476

#: π/2 in four parts, the first three with 33 significant bits (fdlibm's pio2_1, pio2_2,
#: pio2_3), so n·part is exact for |n| < 2**20; together π/2 to about 2**-155.
_PIO2_1 = 1.5707963267341256
_PIO2_2 = 6.077100506303966e-11
_PIO2_3 = 2.0222662487111665e-21
_PIO2_4 = 8.4784276603689e-32
_TWO_OVER_PI = 0.6366197723675814
#: Beyond this the quadrant count would not fit an integer (and a double has no phase left).
_TRIG_LIMIT = 1e18

#: π and π/2 as double-doubles (hi + lo).
_PI_HI = 3.141592653589793
_PI_LO = 1.2246467991473532e-16
_PIO2_HI = 1.5707963267948966
_PIO2_LO = 6.123233995736766e-17

#: atan(i/16), i = 0..16, as double-doubles.
_ATAN_HI = (
    0.0,
    0.06241880999595735,
    0.12435499454676144,
    0.18534794999569476,
    0.24497866312686414,
    0.3028848683749714,
    0.35877067027057225,
    0.4124104415973873,
    0.4636476090008061,
    0.5123894603107377,
    0.5585993153435624,
    0.6022873461349642,
    0.6435011087932844,
    0.6823165548747481,
    0.7188299996216245,
    0.7531512809621944,
    0.7853981633974483,
)
_ATAN_LO = (
    0.0,
    -1.5490756308295046e-18,
    -3.1253241424539383e-18,
    4.180692268843079e-18,
    1.0698755618734451e-17,
    -1.1010827903001369e-17,
    -2.4623815582638635e-17,
    -1.587652227770689e-17,
    2.2698777452961687e-17,
    -2.5462781472855804e-17,
    -5.4556305485916264e-18,
    2.950430737228402e-17,
    1.5834785051444286e-17,
    6.943223671560008e-18,
    -2.1478388444456983e-17,
    -2.4256934659182068e-17,
    3.061616997868383e-17,
)

# Taylor coefficients, each the double nearest the exact rational.
# exp: 1/k!, k = 2..14.
_E2 = 0.5
_E3 = 0.16666666666666666
_E4 = 0.041666666666666664
_E5 = 0.008333333333333333
_E6 = 0.001388888888888889
_E7 = 0.0001984126984126984
_E8 = 2.48015873015873e-05
_E9 = 2.7557319223985893e-06
_E10 = 2.755731922398589e-07
_E11 = 2.505210838544172e-08
_E12 = 2.08767569878681e-09
_E13 = 1.6059043836821613e-10
_E14 = 1.1470745597729725e-11
# log: 2/(2k + 1), k = 1..10 (the series of 2·atanh(s) after 2s).
_L1 = 0.6666666666666666
_L2 = 0.4
_L3 = 0.2857142857142857
_L4 = 0.2222222222222222
_L5 = 0.18181818181818182
_L6 = 0.15384615384615385
_L7 = 0.13333333333333333
_L8 = 0.11764705882352941
_L9 = 0.10526315789473684
_L10 = 0.09523809523809523
# sin: (-1)**k / (2k + 1)!, k = 1..8.
_S1 = -0.16666666666666666
_S2 = 0.008333333333333333
_S3 = -0.0001984126984126984
_S4 = 2.7557319223985893e-06
_S5 = -2.505210838544172e-08
_S6 = 1.6059043836821613e-10
_S7 = -7.647163731819816e-13
_S8 = 2.8114572543455206e-15
# cos: (-1)**k / (2k)!, k = 2..8.
_C2 = 0.041666666666666664
_C3 = -0.001388888888888889
_C4 = 2.48015873015873e-05
_C5 = -2.755731922398589e-07
_C6 = 2.08767569878681e-09
_C7 = -1.1470745597729725e-11
_C8 = 4.779477332387385e-14
# atan: (-1)**k / (2k + 1), k = 1..5.
_T1 = -0.3333333333333333
_T2 = 0.2
_T3 = -0.14285714285714285
_T4 = 0.1111111111111111
_T5 = -0.09090909090909091

#: |u| from which a double is an integer (2**52).
_TURN_WHOLE = 4503599627370496.0
#: 1.5·2**52: (v + _ROUNDER) − _ROUNDER is v rounded to an integer (ties to even), |v| < 2**51.
_ROUNDER = 6755399441055744.0


# ---------------------------------------------------------------------------------------------
# Exact building blocks.


@kernel
def _two_sum(a: float, b: float) -> tuple[float, float]:
    """(s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth's TwoSum)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@kernel
def _two_prod(a: float, b: float) -> tuple[float, float]:
    """(p, e) with p = fl(a·b) and p + e = a·b exactly (Dekker's product; no fma)."""
    p = a * b
    t = _SPLIT * a
    ah = t - (t - a)
    al = a - ah
    t = _SPLIT * b
    bh = t - (t - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@kernel
def _sin_kernel(x: float, y: float) -> float:
    """sin(x + y) for |x| ≤ π/4 and |y| ≲ ulp(x) (fdlibm's __kernel_sin, Taylor to x**17)."""
    z = x * x
    v = z * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * (_S6 + z * (_S7 + z * _S8)))))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@kernel
def _cos_kernel(x: float, y: float) -> float:
    """cos(x + y) for |x| ≤ π/4 and |y| ≲ ulp(x) (fdlibm's __kernel_cos, Taylor to x**16)."""
    z = x * x
    r = z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * (_C6 + z * (_C7 + z * _C8))))))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@kernel
def _reduce_pio2(x: float) -> tuple[int, float, float]:
    """(n, hi, lo) with x = n·π/2 + hi + lo, |hi + lo| ≤ π/4 (+ a rounding), to ~2**-100
    relative even next to a multiple of π/2 (Cody–Waite with π/2 in four parts; the first
    three products are exact for |x| < 2**20·π/2)."""
    n = math.floor(x * _TWO_OVER_PI + 0.5)
    a = x - n * _PIO2_1  # exact: n·_PIO2_1 is, and it is within a factor 2 of x (Sterbenz)
    hi, lo = _two_sum(a, -(n * _PIO2_2))
    hi, e = _two_sum(hi, -(n * _PIO2_3))
    hi, lo = _two_sum(hi, (lo + e) - n * _PIO2_4)
    return n, hi, lo


@kernel
def _atan_dd(t: float, tl: float) -> tuple[float, float]:
    """atan(t + tl) as a double-double, for 0 ≤ t ≤ 1 and |tl| ≲ ulp(t): atan(c) from a table
    at c = i/16 plus atan((t − c)/(1 + t·c)), whose argument (|z| ≤ 1/32) is formed as a
    double-double, by its series to z**11."""
    i = math.floor(16.0 * t + 0.5)
    c = i * 0.0625
    nh = t - c  # exact (Sterbenz)
    ph, pl = _two_prod(t, c)
    dh = 1.0 + ph  # 1 ≥ ph: the error of the sum is exact
    dl = ((1.0 - dh) + ph) + (pl + tl * c)
    zh = nh / dh
    qh, ql = _two_prod(zh, dh)
    zl = (((nh - qh) - ql) + (tl - zh * dl)) / dh
    z2 = zh * zh
    p = z2 * (_T1 + z2 * (_T2 + z2 * (_T3 + z2 * (_T4 + z2 * _T5))))
    sh, se = _two_sum(_ATAN_HI[i], zh)
    return sh, se + (_ATAN_LO[i] + (zl + zh * p))


# ---------------------------------------------------------------------------------------------
# The functions.


@kernel
def hypot(x: float, y: float) -> float:
    """sqrt(x² + y²), within 1.5 ulp; portable: products, a sum and sqrt, exactly rounded
    (no rescaling: overflows above ~1e154, as no simulated length does)."""
    return math.sqrt(x * x + y * y)


@kernel
def exp(x: float) -> float:
    """e**x within 1 ulp (normal results); inf above ln(DBL_MAX), 0.0 below ln(2**-1075).

    Portable: x = k·ln2 + r with a two-part ln2 (k·ln2_hi exact), r carried with its
    rounding error, e**r by Taylor to r**14, scaled by math.ldexp.
    """
    if x != x:
        return x
    if x > _EXP_OVER:
        return math.inf
    if x < _EXP_UNDER:
        return 0.0
    k = math.floor(x * _INV_LN2 + 0.5)
    hi = x - k * _LN2_HI  # exact: k·_LN2_HI is, and it is within a factor 2 of x
    r, rr = _two_sum(hi, -(k * _LN2_LO))
    q = _E13 + r * _E14  # Horner's rule, from the highest power down
    q = _E12 + r * q
    q = _E11 + r * q
    q = _E10 + r * q
    q = _E9 + r * q
    q = _E8 + r * q
    q = _E7 + r * q
    q = _E6 + r * q
    q = _E5 + r * q
    q = _E4 + r * q
    q = _E3 + r * q
    q = (r * r) * (_E2 + r * q)  # e**r − 1 − r
    y = 1.0 + r  # 1 > |r|: its rounding error is exact
    y = y + ((((1.0 - y) + r) + rr) + q)
    if k > 1023:  # 2**1024 is no double: scale in two steps (the result is finite)
        return math.ldexp(y, k - 1) * 2.0
    return math.ldexp(y, k)


@kernel
def log(x: float) -> float:
    """Natural logarithm within 1 ulp; -inf at 0, nan below 0 and for nan, inf at inf.

    Portable: math.frexp gives x = m·2**e with m in [sqrt(1/2), sqrt(2)); f = m − 1 (exact),
    s = f/(2 + f), log(1 + f) = f − (f²/2 − s·(f²/2 + R(s²))) with R the series of
    2·atanh(s) to s**21 (fdlibm's arrangement), plus e·ln2 in two parts.
    """
    if x != x or x < 0.0:
        return math.nan
    if x == 0.0:
        return -math.inf
    if x == math.inf:
        return x
    m, e = math.frexp(x)
    if m < _SQRT_HALF:
        m = m + m
        e = e - 1
    f = m - 1.0
    s = f / (2.0 + f)
    z = s * s
    r = _L9 + z * _L10
    r = _L8 + z * r
    r = _L7 + z * r
    r = _L6 + z * r
    r = _L5 + z * r
    r = _L4 + z * r
    r = _L3 + z * r
    r = _L2 + z * r
    r = z * (_L1 + z * r)
    hfsq = 0.5 * f * f
    return e * _LN2_HI - ((hfsq - (s * (hfsq + r) + e * _LN2_LO)) - f)


@kernel
def sin(x: float) -> float:
    """Sine within 1 ulp for |x| < 1.6e6 (our arguments are below 10); nan for inf, nan and
    |x| ≥ 1e18. Portable: Cody–Waite reduction by π/2 in four parts, polynomials on
    [-π/4, π/4], the quadrant by the count's last two bits."""
    if not abs(x) < _TRIG_LIMIT:
        return math.nan
    if abs(x) < 0.7853981633974483:
        return _sin_kernel(x, 0.0)
    n, hi, lo = _reduce_pio2(x)
    quadrant = n & 3
    if quadrant == 0:
        return _sin_kernel(hi, lo)
    if quadrant == 1:
        return _cos_kernel(hi, lo)
    if quadrant == 2:
        return -_sin_kernel(hi, lo)
    return -_cos_kernel(hi, lo)


@kernel
def cos(x: float) -> float:
    """Cosine within 1 ulp for |x| < 1.6e6 (our arguments are below 10); nan for inf, nan
    and |x| ≥ 1e18. Portable: as `sin`."""
    if not abs(x) < _TRIG_LIMIT:
        return math.nan
    if abs(x) < 0.7853981633974483:
        return _cos_kernel(x, 0.0)
    n, hi, lo = _reduce_pio2(x)
    quadrant = n & 3
    if quadrant == 0:
        return _cos_kernel(hi, lo)
    if quadrant == 1:
        return -_sin_kernel(hi, lo)
    if quadrant == 2:
        return -_cos_kernel(hi, lo)
    return _sin_kernel(hi, lo)


@kernel
def sincos_turn(u: float) -> tuple[float, float]:
    """(cos 2πu, sin 2πu) within 1 ulp, exactly (1, 0), (0, 1), (-1, 0), (0, -1) at the
    quarter turns, for any finite u (meant for u in [0, 1)); (nan, nan) for inf and nan.

    Portable, and no inexact 2π: u is reduced exactly to |u| < 1 (its fraction), 8u is
    split exactly into the nearest even octant (2·quadrant, a quarter turn) and
    f = 8u − 2·quadrant in [-1, 1]; the angle f·π/4 is formed as a double-double (Dekker's
    product), then the sine and cosine polynomials on [-π/4, π/4] and the quadrant's
    symmetry.
    """
    au = abs(u)
    if not au < _TURN_WHOLE:
        if au == math.inf or u != u:
            return math.nan, math.nan
        return 1.0, 0.0  # u is an integer
    if au >= 1.0:
        u = u - int(u)  # exact: the fraction of a double is one
    quarter = (4.0 * u + _ROUNDER) - _ROUNDER  # 4u to the nearest integer, exactly
    f = 8.0 * u - 2.0 * quarter  # exact, in [-1, 1]
    quadrant = int(quarter)
    ph, pl = _two_prod(f, 0.5 * _PIO2_HI)
    pl = pl + f * (0.5 * _PIO2_LO)
    c = _cos_kernel(ph, pl)
    s = _sin_kernel(ph, pl)
    q = quadrant & 3
    # 0.0 − v rather than −v: no −0.0 at the quarter turns.
    if q == 0:
        return c, s
    if q == 1:
        return 0.0 - s, c
    if q == 2:
        return 0.0 - c, 0.0 - s
    return s, 0.0 - c


@kernel
def atan2(y: float, x: float) -> float:
    """The angle of (x, y) in [-π, π] within 1 ulp, with atan2's quadrant conventions
    (atan2(±0, x < 0) = ±π, atan2(y, ±inf) and atan2(±inf, x) as C's); 0.0 at x = y = 0.

    Portable: t = min/max of |x|, |y| with its division's remainder (exact product), atan(t)
    as a double-double by a table of atan(i/16) and a series, then π/2 − a and π − a in
    double-double, rounded once.
    """
    if x != x or y != y:
        return x + y
    ax, ay = abs(x), abs(y)
    if ay == 0.0:
        if x > 0.0:
            return y
        if x < 0.0:
            return math.copysign(_PI_HI, y)
        return 0.0
    if ax == math.inf or ay == math.inf:
        if ax == ay:
            a = 0.7853981633974483 if x > 0.0 else 2.356194490192345
        elif ay == math.inf:
            a = _PIO2_HI
        else:
            a = 0.0 if x > 0.0 else _PI_HI
        return math.copysign(a, y)
    big = ax if ax > ay else ay
    if big > 1e300 or big < 1e-300:  # keep the exact products from over- and underflowing
        _, e = math.frexp(big)
        ax, ay = math.ldexp(ax, -e), math.ldexp(ay, -e)
    if ay <= ax:
        t = ay / ax
        ph, pl = _two_prod(t, ax)
        ah, al = _atan_dd(t, ((ay - ph) - pl) / ax)
    else:
        t = ax / ay
        ph, pl = _two_prod(t, ay)
        ah, al = _atan_dd(t, ((ax - ph) - pl) / ay)
        ah, e = _two_sum(_PIO2_HI, -ah)
        al = e + (_PIO2_LO - al)
    if x < 0.0:
        ah, e = _two_sum(_PI_HI, -ah)
        al = e + (_PI_LO - al)
    a = ah + al
    return a if y > 0.0 else -a


@kernel
def normal_pair(u1: float, u2: float) -> tuple[float, float]:
    """Two independent standard normals from two uniforms in [0, 1) by Box–Muller: radius
    sqrt(−2·log(1 − u1)) (1 − u1 is in (0, 1], so the log is finite), angle 2π·u2 by
    `sincos_turn`. Portable as its parts are."""
    r = math.sqrt(-2.0 * log(1.0 - u1) + 0.0)  # + 0.0: a radius of +0.0, not −0.0, at u1 = 0
    c, s = sincos_turn(u2)
    return r * c, r * s
