"""vsin/vcos against the C library: within one unit in the last place, exact at zero."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendulab.sim._vmath import vcos, vsin

numba = pytest.importorskip("numba")


@numba.njit
def _both(x, s, c):
    for i in range(x.size):
        s[i] = vsin(x[i])
        c[i] = vcos(x[i])


@pytest.mark.parametrize("span", [1.0, math.pi, 50.0, 1e4, 6e7])
def test_within_one_ulp_of_libm(span, rng):
    x = rng.uniform(-span, span, 200_000)
    s, c = np.empty_like(x), np.empty_like(x)
    _both(x, s, c)
    for got, want in ((s, np.sin(x)), (c, np.cos(x))):
        ulps = np.abs(got - want) / np.spacing(np.abs(want))
        assert ulps.max() <= 1.0
        assert np.mean(got == want) > 0.9


def test_multiples_of_half_pi_zero_and_non_finite():
    x = np.r_[np.arange(-4000, 4000) * (math.pi / 2), 0.0, 1e-300, math.inf, -math.inf, math.nan]
    s, c = np.empty_like(x), np.empty_like(x)
    _both(x, s, c)
    np.testing.assert_allclose(s[:-3], np.sin(x[:-3]), rtol=0, atol=1e-15)
    np.testing.assert_allclose(c[:-3], np.cos(x[:-3]), rtol=0, atol=1e-15)
    assert s[-4] == 1e-300 and c[-5] == 1.0 and s[-5] == 0.0
    assert np.isnan(s[-3:]).all() and np.isnan(c[-3:]).all()


def test_plain_python_gives_the_same_numbers():
    x = np.linspace(-20, 20, 101)
    s, c = np.empty_like(x), np.empty_like(x)
    _both(x, s, c)
    np.testing.assert_array_equal(s, [vsin.py_func(v) for v in x])
    np.testing.assert_array_equal(c, [vcos.py_func(v) for v in x])
