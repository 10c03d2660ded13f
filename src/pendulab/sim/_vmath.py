"""Sine and cosine that a compiler can vectorize: straight-line code, no table, no call.

The compiled simulation kernels evaluate the plants' generated dynamics on many trials at once
(:mod:`.kernels`, trials in the innermost loop).  ``math.sin`` is a libm call, which LLVM cannot
vectorize without a vector math library (numba's SVML support needs Intel's runtime and an
llvmlite built for it; neither is a given), and those calls then cost more than the rest of the
dynamics together.  :func:`vsin` and :func:`vcos` are the same functions written out:

* argument reduction ``x = n π/2 + y`` with ``n = rint(2x/π)`` and ``π/2`` split into three
  27-bit pieces (each product ``n·c`` is exact for ``|n| < 2**26``) plus a tail, each difference
  kept exactly with Knuth's TwoSum, so ``y`` carries ~130 bits of ``π/2``;
* the minimax polynomials of FreeBSD's / fdlibm's ``__kernel_sin`` and ``__kernel_cos`` on
  ``|y| <= π/4`` with the reduced argument's low part (error < 1 ulp);
* the quadrant ``n mod 4`` picks and signs the result arithmetically (``c·1 + s·0`` is exactly
  ``c``), without a branch.

They agree with the C library's ``sin``/``cos`` to within one unit in the last place for
``|x| < 2**26 ≈ 6.7e7`` rad (``tests/sim/test_vmath.py``), which is ten million turns of a
pendulum; beyond that the reduction loses accuracy (the result stays in [-1, 1]).  Every
compiled simulation kernel -- one trial or many -- uses these two functions, so a trial run
alone and the same trial run in a batch are identical to the last bit.  Not used outside the
simulator: the plant library and the analysis keep ``math.sin``.
"""

from __future__ import annotations

from .._jit import kernel

__all__ = ["vsin", "vcos"]

_TWO_OVER_PI = 0.6366197723675814
_TOINT = 6755399441055744.0  # 1.5 * 2**52: (v + _TOINT) - _TOINT rounds v to an integer
# pi/2 = C1 + C2 + C3 + C4 (C1..C3 27 significant bits each, C4 the rest rounded)
_C1 = 1.570796325802803  # 0x1.921fb54000000p+0
_C2 = 9.920935739593517e-10  # 0x1.10b4610000000p-30
_C3 = 5.721188709663575e-18  # 0x1.a626330000000p-58
_C4 = 1.6446256936324258e-26  # 0x1.45c06e0e68948p-86
# fdlibm k_sin.c: sin(y) ~ y + S1 y^3 + ... + S6 y^13 on [-pi/4, pi/4]
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
# fdlibm k_cos.c: cos(y) ~ 1 - y^2/2 + C1 y^4 + ... + C6 y^14
_K1 = 4.16666666666666019037e-02
_K2 = -1.38888888888741095749e-03
_K3 = 2.48015872894767294178e-05
_K4 = -2.75573143513906633035e-07
_K5 = 2.08757232129817482790e-09
_K6 = -1.13596475577881948265e-11


@kernel(inline=True)
def _reduce(x):
    """``(n mod 4, y_hi, y_lo)`` with ``x = n π/2 + y_hi + y_lo``, ``|y| <= π/4`` (n as a float)."""
    n = (x * _TWO_OVER_PI + _TOINT) - _TOINT
    r = x - n * _C1  # exact (Sterbenz)
    # r - n C2 - n C3 as a double-double (TwoSum: exact whatever the magnitudes)
    p = n * _C2
    s = r - p
    bb = s - r
    e = (r - (s - bb)) + (-p - bb)
    p = n * _C3
    s2 = s - p
    bb = s2 - s
    e += (s - (s2 - bb)) + (-p - bb)
    e -= n * _C4
    hi = s2 + e
    lo = (s2 - hi) + e
    q = n - 4.0 * ((n * 0.25 + _TOINT) - _TOINT)  # n mod 4, in {-2, -1, 0, 1, 2}
    q += 4.0 * max(min(-q, 1.0), 0.0)  # ... in {0, 1, 2, 3}, without a branch
    return q, hi, lo


@kernel(inline=True)
def _ksin(x, y):
    """sin(x + y) for |x| <= π/4, y the low part (fdlibm __kernel_sin, iy = 1)."""
    z = x * x
    w = z * z
    r = _S2 + z * (_S3 + z * _S4) + z * w * (_S5 + z * _S6)
    v = z * x
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@kernel(inline=True)
def _kcos(x, y):
    """cos(x + y) for |x| <= π/4 (FreeBSD __kernel_cos)."""
    z = x * x
    w = z * z
    r = z * (_K1 + z * (_K2 + z * _K3)) + w * w * (_K4 + z * (_K5 + z * _K6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@kernel(inline=True)
def _quadrant(q):
    """``(odd, high)`` as 0.0/1.0 for the quadrant q in {0, 1, 2, 3} (min/max: selects)."""
    high = min(max(q - 1.0, 0.0), 1.0)
    return q - 2.0 * high, high


@kernel(inline=True)
def vsin(x):
    """sin(x), within 1 ulp of libm for |x| < 2**26 (module docstring)."""
    q, hi, lo = _reduce(x)
    s = _ksin(hi, lo)
    c = _kcos(hi, lo)
    odd, high = _quadrant(q)
    # c*odd + s*(1 - odd) is exactly c or s (a select the vectorizer keeps in registers)
    return (1.0 - 2.0 * high) * (c * odd + s * (1.0 - odd))


@kernel(inline=True)
def vcos(x):
    """cos(x), within 1 ulp of libm for |x| < 2**26 (module docstring)."""
    q, hi, lo = _reduce(x)
    s = _ksin(hi, lo)
    c = _kcos(hi, lo)
    odd, _ = _quadrant(q)
    return (2.0 * abs(q - 1.5) - 2.0) * (s * odd + c * (1.0 - odd))
