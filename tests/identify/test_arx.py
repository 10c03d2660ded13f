"""ARX / output error against a known sampled plant; d2c against control's c2d."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.signal import lfilter

from pendulab.errors import DesignError
from pendulab.identify.arx import ARX, OutputError, d2c, select_order

G = control.tf([4.0], [1.0, 0.8, 4.0])
DT = 0.05


def _data(rng, N=2000, equation_noise=0.0, output_noise=0.0):
    Gd = control.sample_system(G, DT, "zoh")
    num = np.atleast_1d(np.squeeze(Gd.num[0][0]))
    den = np.atleast_1d(np.squeeze(Gd.den[0][0]))
    num_q = np.concatenate([np.zeros(den.size - num.size), num])
    u = np.repeat(rng.choice([-1.0, 1.0], N // 10), 10)
    e = equation_noise * rng.standard_normal(N)
    y = lfilter(num_q, den, u) + lfilter([1.0], den, e) + output_noise * rng.standard_normal(N)
    return np.arange(N) * DT, u, y, den


def test_arx_recovers_equation_error_model_and_selects_order(rng):
    t, u, y, den = _data(rng, equation_noise=1e-3)
    m = ARX(na=2, nb=2, nk=1).fit(t, u, y)
    assert np.allclose(m.a_, den, atol=2e-3)
    best, table = select_order(t, u, y, orders=[(n, n, 1) for n in range(1, 5)])
    aics = [r.aic for r in table]
    assert (best.na, best.nb) == (2, 2) or aics[1] - min(aics) < 10  # AIC within noise of order 2
    assert table[0].aic > table[1].aic + 100  # order 1 clearly worse
    pc = np.sort_complex(control.poles(m.to_continuous()))
    assert np.allclose(pc, np.sort_complex(control.poles(G)), atol=0.02)


def test_output_error_unbiased_under_measurement_noise(rng):
    t, u, y, _ = _data(rng, output_noise=0.05)
    oe = OutputError(nb=2, nf=2, nk=1).fit(t, u, y)
    Gc = oe.to_continuous()
    assert np.allclose(np.sort_complex(control.poles(Gc)), np.sort_complex(control.poles(G)), atol=0.03)
    assert control.dcgain(Gc) == pytest.approx(1.0, rel=0.02)
    assert oe.fit_percent_ > 90
    # validation-based order selection on fresh data
    tv, uv, yv, _ = _data(np.random.default_rng(7), output_noise=0.05)
    best, table = select_order(t, u, y, orders=[(1, 1, 1), (2, 2, 1), (3, 3, 1)], model="oe",
                               criterion="validation", validation=(tv, uv, yv))
    assert table[1].fit_percent > table[0].fit_percent + 10
    assert best.score(tv, uv, yv) > 90


def test_d2c_inverts_zoh():
    Gd = control.sample_system(G, DT, "zoh")
    Gc = d2c(Gd)
    w = np.array([0.3, 1.0, 3.0])
    assert np.allclose(Gc(1j * w), G(1j * w), rtol=1e-8)


def test_d2c_refuses_negative_real_pole():
    with pytest.raises(DesignError, match="no real"):
        d2c(control.tf([1.0], [1.0, 0.5], 0.1))


def test_sample_time_is_the_median_step_not_the_first(rng):
    t, u, y, _ = _data(rng, equation_noise=1e-3)
    t2 = t + 5e-4 * rng.standard_normal(t.size)  # 1 % clock jitter
    t2[1] += 0.15 * DT  # and the first step 15 % long
    a = ARX(na=2, nb=2, nk=1).fit(t, u, y)
    b = ARX(na=2, nb=2, nk=1).fit(t2, u, y)
    assert b.dt_ == pytest.approx(DT, rel=1e-3)
    assert np.allclose(b.a_, a.a_) and np.allclose(b.b_, a.b_)
    assert np.sort_complex(control.poles(b.to_continuous())) == pytest.approx(
        np.sort_complex(control.poles(a.to_continuous())), rel=1e-3)
