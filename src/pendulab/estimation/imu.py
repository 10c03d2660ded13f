"""A simulated IMU on a pendulum hanging from a moving cart, and an estimator comparison.

Kinematics (no dynamics needed: the motion is prescribed; the accelerometer reading comes from
:func:`pendulab.estimation._kernels.imu_specific_force`, the simulator's IMU model).  Rail along
world X, Z up; the rod
hangs from the cart at angle θ from the **downward** vertical (as 003 measures it; θ > 0 swings
the lower end towards +X); the IMU sits at distance ``r`` from the pivot.  Its sensor axes:
``z`` along the rod towards the pivot, ``y`` perpendicular to it in the swing plane (towards
increasing θ), ``x`` along the pivot axis.  The accelerometer measures the specific force
``f = p̈ − g`` (``g = (0, −9.81)``) in these axes, so at rest ``f_y = g sin θ``,
``f_z = g cos θ`` and 003 eq. (4.2) returns θ; the cart's acceleration ``ẍc`` adds
``ẍc cos θ`` to ``f_y`` — the motion error.  The gyro (about ``x``) reads ``θ̇ + bias + noise``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .complementary import ComplementaryFilter
from .inclination import BiasCalibrator, GyroIntegrator, inclination_three_axis
from .kalman import AngleBiasKalman

__all__ = ["CartImuRecord", "simulate_cart_imu", "compare_estimators"]


@dataclass(frozen=True)
class CartImuRecord:
    """Simulated signals (SI units) sampled every ``dt`` s."""

    t: np.ndarray  # s
    theta: np.ndarray  # true rod angle from the downward vertical, rad
    theta_dot: np.ndarray  # rad/s
    cart_acc: np.ndarray  # cart acceleration, m/s²
    ax: np.ndarray  # accelerometer, m/s²
    ay: np.ndarray
    az: np.ndarray
    gyro: np.ndarray  # rad/s, with bias and noise
    bias: float  # true gyro bias, rad/s
    dt: float  # s
    rest: int  # number of initial samples at rest (for calibration)


def simulate_cart_imu(*, rng: np.random.Generator, duration: float = 60.0, dt: float = 0.01,
                      rest: float = 2.0, r: float = 0.1, theta_amp: float = 0.35,
                      wn: float = 4.0, cart_acc_amp: float = 1.5, gyro_bias: float = 0.02,
                      gyro_noise: float = 0.003, acc_noise: float = 0.05) -> CartImuRecord:
    """Simulate the IMU.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the sensor noise (seed it).
    duration, dt, rest : float
        Record length, sample time and initial time at rest (all s).
    r : float
        Pivot to IMU, m.
    theta_amp : float
        Swing amplitude, rad; the swing is a sum of two sines near ``wn`` rad/s.
    cart_acc_amp : float
        Cart acceleration amplitude, m/s² (a sum of sines at 2.5, 5.3 and 9 rad/s: back-and-forth moves).
    gyro_bias, gyro_noise : float
        Gyro bias (rad/s) and white-noise standard deviation per sample (rad/s).
    acc_noise : float
        Accelerometer white-noise standard deviation per axis, m/s².
    """
    if not (dt > 0 and duration > rest >= 0):
        raise ParameterError(f"need dt > 0 and duration > rest >= 0, got {dt}, {duration}, {rest}")
    t = np.arange(0.0, duration, dt)
    g = 9.81
    # motion starts smoothly after `rest` seconds: s(t) = smoothstep ramp over 1 s
    tau = np.clip(t - rest, 0.0, None)
    ramp = np.where(tau < 1.0, tau**3 * (10 - 15 * tau + 6 * tau**2), 1.0)
    w1, w2 = wn, 0.6 * wn
    s1 = np.sin(w1 * tau) + 0.4 * np.sin(w2 * tau + 0.7)
    theta = theta_amp * ramp * s1
    # derivatives by the product rule (ramp', ramp'')
    dr = np.where(tau < 1.0, 30 * tau**2 * (1 - tau) ** 2, 0.0) * (t > rest)
    ddr = np.where(tau < 1.0, 60 * tau * (1 - tau) * (1 - 2 * tau), 0.0) * (t > rest)
    ds1 = w1 * np.cos(w1 * tau) + 0.4 * w2 * np.cos(w2 * tau + 0.7)
    dds1 = -(w1**2) * np.sin(w1 * tau) - 0.4 * w2**2 * np.sin(w2 * tau + 0.7)
    theta_dot = theta_amp * (dr * s1 + ramp * ds1)
    theta_dd = theta_amp * (ddr * s1 + 2 * dr * ds1 + ramp * dds1)
    cart = np.sin(2.5 * tau) + 0.6 * np.sin(5.3 * tau + 1.0) + 0.4 * np.sin(9.0 * tau + 2.0)
    cart_acc = cart_acc_amp * ramp * cart / 1.8
    # The accelerometer model is the toolkit's one (upright convention): this rod hangs, so its
    # upright angle is pi - theta, and the sensor's y, z axes are the body's -forward, -up axes.
    from ._kernels import imu_specific_force

    f = np.array([imu_specific_force(np.pi - th, -w, -a, ac, r, g)
                  for th, w, a, ac in zip(theta, theta_dot, theta_dd, cart_acc, strict=True)])
    fy_s, fz_s = -f[:, 0], -f[:, 1]
    n = t.size
    return CartImuRecord(
        t=t, theta=theta, theta_dot=theta_dot, cart_acc=cart_acc,
        ax=acc_noise * rng.standard_normal(n),
        ay=fy_s + acc_noise * rng.standard_normal(n),
        az=fz_s + acc_noise * rng.standard_normal(n),
        gyro=theta_dot + gyro_bias + gyro_noise * rng.standard_normal(n),
        bias=gyro_bias, dt=dt, rest=int(round(rest / dt)),
    )


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e**2)))


def compare_estimators(rec: CartImuRecord, *, T: float = 2.0, q_angle: float = 1e-5,
                       q_bias: float = 1e-8, r_angle: float = 3e-3) -> dict[str, float]:
    """RMS angle errors (rad) after the rest period of: the accelerometer alone (eq. 4.2), the
    integrated gyro (bias-calibrated and raw), the complementary filter (bias calibrated on
    the rest samples, time constant *T*), and the angle + bias Kalman filter."""
    theta_a = inclination_three_axis(rec.ax, rec.ay, rec.az)
    cal = BiasCalibrator(n=rec.rest).fit(rec.gyro)
    gyro_c = cal.transform(rec.gyro)
    k0 = rec.rest
    th_gyro_raw = GyroIntegrator(dt=rec.dt).filter(rec.gyro)
    th_gyro_cal = GyroIntegrator(dt=rec.dt).filter(gyro_c)
    th_cf = ComplementaryFilter(T=T, dt=rec.dt).filter(theta_a, gyro_c)
    kf = AngleBiasKalman(dt=rec.dt, q_angle=q_angle, q_bias=q_bias, r_angle=r_angle,
                         theta0=float(theta_a[0]))
    th_kf, b_kf = kf.filter_imu(theta_a, rec.gyro)
    sl = slice(k0, None)
    e = {
        "accelerometer": theta_a - rec.theta,
        "gyro_raw": th_gyro_raw - rec.theta,
        "gyro_calibrated": th_gyro_cal - rec.theta,
        "complementary": th_cf - rec.theta,
        "kalman": th_kf - rec.theta,
    }
    out = {f"rms_{k}": _rms(v[sl]) for k, v in e.items()}
    out["max_abs_kalman"] = float(np.max(np.abs(e["kalman"][sl])))
    out["max_abs_complementary"] = float(np.max(np.abs(e["complementary"][sl])))
    out["bias_true"] = rec.bias
    out["bias_calibrated"] = float(cal.bias_)
    out["bias_kalman_final"] = float(b_kf[-1])
    out["duration"] = float(rec.t[-1] - rec.t[0])
    out["T"] = T
    out["alpha"] = T / (T + rec.dt)
    out["deg_per_rad"] = 180.0 / math.pi
    return out
