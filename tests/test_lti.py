"""Minimal realization and clean transfer functions against independent constructions."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendulab.lti import controllable_rank, minimal_realization, minimal_tf, observable_rank


def _eval(tf, s):
    return np.polyval(np.squeeze(tf.num[0][0]), s) / np.polyval(np.squeeze(tf.den[0][0]), s)


def test_cancels_an_exact_pole_zero_pair():
    # G = (s+2)/((s+2)(s+3)) realised in companion form: the s = -2 mode is unobservable
    sys = control.tf2ss(control.tf([1, 2], np.polymul([1, 2], [1, 3])))
    tf = minimal_tf(sys)
    np.testing.assert_allclose(np.squeeze(tf.den[0][0]), [1, 3], rtol=1e-10)
    np.testing.assert_allclose(np.squeeze(tf.num[0][0]), [1], rtol=1e-10)


def test_stiff_system_keeps_fast_mode():
    """A fast electrical pole (-1e4) next to slow ones is neither lost nor spuriously cancelled."""
    A = np.array([[0, 1, 0], [20.0, 0, 5.0], [0, -3.0, -1e4]])
    B = np.array([[0.0], [0.0], [1e4]])
    C = np.array([[1.0, 0, 0]])
    tf = minimal_tf(control.ss(A, B, C, 0))
    assert len(tf.poles()) == 3
    np.testing.assert_allclose(np.sort(tf.poles().real), np.sort(np.linalg.eigvals(A).real), rtol=1e-8)


def test_ranks_of_parallel_identical_modes():
    # two identical first-order modes driven by one input: only one is controllable
    A = -np.eye(2)
    B = np.array([[1.0], [1.0]])
    C = np.array([[1.0, 0.0]])
    assert controllable_rank(A, B) == 1
    assert observable_rank(A, C) == 1  # x2 never reaches y either
    Am, Bm, Cm, _ = minimal_realization(A, B, C, np.zeros((1, 1)))
    assert Am.shape == (1, 1)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 5))
def test_minimal_tf_preserves_frequency_response(seed, n):
    """Second algorithm: C (sI - A)^-1 B + D evaluated directly at test frequencies."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, 1))
    C = rng.normal(size=(1, n))
    D = rng.normal(size=(1, 1))
    tf = minimal_tf(control.ss(A, B, C, D))
    for w in (0.37, 1.9, 11.0):
        s = 1j * w
        want = (C @ np.linalg.solve(s * np.eye(n) - A, B) + D)[0, 0]
        np.testing.assert_allclose(_eval(tf, s), want, rtol=1e-6, atol=1e-9)


def test_badly_scaled_realization_keeps_its_states():
    """000's Table 8 PID on its eq. (184): coefficients from 1e-8 to 1e12.  The minimal
    realization keeps the 4 states that do not cancel (the pole at 0 cancels the zero at
    -2.2e-12), and stepinfo agrees with a time-rescaled simulation (t' = 1000 t)."""
    import control
    from scipy import signal

    from pendulab.analysis._lti import minimal_siso, siso_model
    from pendulab.analysis.stepinfo import stepinfo

    num = np.polymul([72.2053, 169705.9018, 65970920.7396], [134.7, 4.214e4, 9.125e-8])
    den = np.polymul([1, 0], [1, 604.7, -2.295e6, 4.77e7, -1.748e7])
    G = control.tf(num, den)
    assert minimal_siso(siso_model(G)).n == 4
    info = stepinfo(control.feedback(G, 1), on_unstable="flag")
    # independent: the same closed loop in milliseconds (s = 1000 s'), simulated by scipy
    cn = np.polyadd(den, num)
    n = len(cn) - 1

    def ms(c):  # c(s) with s = 1000 s', divided by 1000^n
        c = np.asarray(c, dtype=float)
        return c * 1000.0 ** (np.arange(len(c) - 1, -1, -1) - n)

    sn = signal.lti(ms(num), ms(cn))
    t, y = sn.step(T=np.linspace(0, 20, 200001))
    assert info.Peak == pytest.approx(y.max(), rel=1e-4)  # 18.3 % above the final value 1
    assert info.Overshoot == pytest.approx(100 * (y.max() - info.SteadyStateValue), abs=0.01)
    assert info.PeakTime == pytest.approx(t[np.argmax(y)] / 1000, rel=2e-3)
