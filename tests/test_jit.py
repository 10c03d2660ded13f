"""pendulab._jit: the compiled wrap equals Python's modulo bit for bit (its slow path calls C's
fmod instead of the optimizer's frem), in a scalar call and in a loop the compiler vectorizes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendulab._jit import wrap


def python_wrap(a: float) -> float:
    """The definition: Python's float modulo (fmod, then the divisor's sign)."""
    if -math.pi <= a < math.pi:
        return a
    return (a + math.pi) % (2.0 * math.pi) - math.pi


SPECIAL = [0.0, -0.0, math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 2 * math.pi, -2 * math.pi,
           math.nextafter(math.pi, 0.0), math.nextafter(-math.pi, -4.0), 1e300, -1e300,
           math.inf, -math.inf, math.nan, 5e-324]


def _same(x: float, y: float) -> bool:
    return (math.isnan(x) and math.isnan(y)) or (x == y and math.copysign(1, x) == math.copysign(1, y))


@pytest.mark.parametrize("a", SPECIAL)
def test_wrap_special_values(a):
    assert _same(wrap(a), python_wrap(a))


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True))
def test_wrap_equals_python_modulo(a):
    assert _same(wrap(a), python_wrap(a))


def test_wrap_in_a_vectorized_loop():
    numba = pytest.importorskip("numba")

    @numba.njit(error_model="numpy")
    def lanes(x, out):
        for j in range(x.size):
            out[j] = wrap(x[j])

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, s, 256) for s in (0.5, 10.0, 1e4, 1e12)] + [np.array(SPECIAL)])
    out = np.empty_like(x)
    lanes(x, out)
    want = np.array([python_wrap(float(v)) for v in x])
    assert all(_same(float(a), float(b)) for a, b in zip(out, want, strict=True))
    fin = out[np.isfinite(out)]  # (pi itself comes out for a just below -pi: rounding of a + 2 pi)
    assert np.all((fin >= -math.pi) & (fin <= math.pi))
