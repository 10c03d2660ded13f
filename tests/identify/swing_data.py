"""Free-swing records made the way a rig makes them, by an integrator independent of pendulab's.

The truth is integrated by scipy's DOP853 at rtol 1e-11 piece by piece between velocity
reversals (an event at θ̇ = 0 restarts it with the Coulomb term's new sign, or holds the
pendulum when it sticks), sampled at jittered clock times with missing rows, read through a
4096-count encoder with noise, and written in any unit / reference / wrapping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

#: the suite's truth: a 0.23 m pendulum (w0 ≈ 6.5 rad/s) with all three damping terms
TRUTH = {"w0": 6.5, "Fv_over_J": 0.05, "Fc_over_J": 0.08, "Fq_over_J": 0.006}


def reference_swing(t, theta0, omega0, *, w0, Fv_over_J=0.0, Fc_over_J=0.0, Fq_over_J=0.0):
    """θ (rad from upright) at times *t* from (theta0, omega0) at t[0], exact sgn."""
    t = np.asarray(t, dtype=float)
    w2, a, c, q = w0 * w0, Fv_over_J, Fc_over_J, Fq_over_J
    out = np.empty(t.size)
    t0, x = float(t[0]), np.array([theta0, omega0], dtype=float)

    def f(_t, z, s):
        return [z[1], w2 * math.sin(z[0]) - a * z[1] - c * s - q * z[1] * abs(z[1])]

    s = math.copysign(1.0, x[1]) if x[1] != 0 else -math.copysign(1.0, math.sin(x[0]))
    while True:
        if x[1] == 0.0 and abs(w2 * math.sin(x[0])) <= c:  # stuck
            m = t >= t0
            out[m] = x[0]
            return out

        def ev(_t, z, s):
            return z[1]

        ev.terminal = True
        ev.direction = -s
        sol = solve_ivp(f, (t0, float(t[-1])), x, args=(s,), method="DOP853", rtol=1e-11,
                        atol=1e-12, dense_output=True, events=ev)
        t1 = float(sol.t[-1])
        m = (t >= t0) & (t <= t1)
        out[m] = sol.sol(t[m])[0]
        if sol.status == 0 or t1 >= t[-1]:
            return out
        t0, x, s = t1, np.array([sol.y[0, -1], 0.0]), -s


@dataclass
class Rig:
    """How a record is taken: rate, clock jitter, missing rows, encoder, noise, format."""

    rate: float = 1000.0
    jitter: float = 40e-6  # s, standard deviation of the sample clock
    missing: int = 3  # rows lost
    counts: int = 4096  # encoder counts per revolution (0: no quantization)
    noise: float = 3e-4  # rad, electrical noise before the quantizer
    unit: str = "rad"
    reference: str = "upright"  # or "down"
    wrap: bool = False  # write the angle wrapped to (-180, 180] / (-π, π]


def record(rng, *, duration=10.0, amplitude=1.6, skip=None, truth=TRUTH, rig=None):
    """A record that starts mid-swing: released at rest at ``amplitude`` from hanging, the
    first ``skip`` seconds (random, within the first period) not recorded.

    Returns ``(t, angle as written, true start state (θ0, θ̇0) in rad from upright)``.
    """
    rig = Rig() if rig is None else rig
    period = 2 * math.pi / truth["w0"]
    skip = rng.uniform(0.1, 0.9) * period if skip is None else skip
    n = int(duration * rig.rate)
    t_clock = skip + np.arange(n) / rig.rate + rig.jitter * rng.standard_normal(n)
    t_clock.sort()
    if rig.missing:
        drop = rng.choice(np.arange(10, n - 10), size=rig.missing, replace=False)
        t_clock = np.delete(t_clock, drop)
    tt = np.concatenate([[0.0, skip], t_clock])
    th = reference_swing(tt, math.pi - amplitude, 0.0, **truth)
    # the true state at the first recorded sample
    th_start = th[2]
    eps = 1e-6
    th_eps = reference_swing(np.array([0.0, tt[2] - eps, tt[2] + eps]), math.pi - amplitude, 0.0, **truth)
    om_start = (th_eps[2] - th_eps[1]) / (2 * eps)
    y = th[2:] + rig.noise * rng.standard_normal(t_clock.size)
    if rig.counts:
        qstep = 2 * math.pi / rig.counts
        y = np.round(y / qstep) * qstep
    if rig.reference == "down":
        y = y - math.pi
    if rig.wrap:
        y = (y + math.pi) % (2 * math.pi) - math.pi
    if rig.unit == "deg":
        y = np.rad2deg(y)
    t_stamp = np.round((t_clock - t_clock[0] + 0.25) * 1e6) / 1e6  # micros() of the MCU
    return t_stamp, y, (th_start, om_start)


def write_csv(path, t, y, *, time_unit="s", header=("t", "theta")):
    scale = {"s": 1.0, "ms": 1e3, "us": 1e6}[time_unit]
    with open(path, "w") as fh:
        fh.write(",".join(header) + "\n")
        for a, b in zip(t * scale, y, strict=True):
            fh.write(f"{a:.9g},{b:.9g}\n")
    return path
