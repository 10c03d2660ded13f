"""Plant-independent compiled pieces of the closed loop: the sensors and the actuator.

The per-plant kernels (:mod:`.kernels`) call :func:`sense` and :func:`actuate` every control
period.  The sensors do not restate any filter: the encoder quantizes, the IMU model computes
what the accelerometer reads with :func:`pendulab.estimation._kernels.imu_specific_force`, and
the estimates come from the filters' own steps (:mod:`pendulab.estimation._kernels`), the very
functions the estimation objects run.  Controllers are in :mod:`pendulab.controllers._kernels`.
Array layouts are named in :mod:`pendulab.layout`.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, sgn
from ..estimation._kernels import accel_angle, complementary_step, fd_velocity_step, imu_specific_force
from ..layout import (
    CF_STARTED,
    CF_X,
    D_PULSE,
    D_SINE,
    D_STEP,
    D_TARGET,
    D_WHERE,
    DZ_COMP,
    DZ_OFFSET,
    DZ_PLANT,
    IMU_ACC_STD,
    IMU_ALPHA,
    IMU_ANGLE_OFFSET,
    IMU_BASESCALE,
    IMU_BASEVEL,
    IMU_BIAS_COMP,
    IMU_D,
    IMU_G,
    IMU_GYRO_BIAS,
    IMU_GYRO_STD,
    IMU_HAS_X0,
    IMU_INC_OFFSET,
    IMU_INC_SCALE,
    IMU_THETA,
    IMU_THETADOT,
    IMU_X0,
    PWM_BITS,
    SENS_ENCODER,
    SENS_FD,
    SENS_GYRO,
    SENS_IMU_ANGLE,
    SP_A,
    SP_EVERY,
    SP_OFFSET,
    SP_Q,
    SP_SRC,
    SP_STD,
    TS,
    U_MAX,
    V_DROP,
)
from ._random import std_normal


@kernel(inline=True)
def actuate(u: float, cfg: np.ndarray) -> tuple[float, bool]:
    """Command -> applied actuator value: dead-zone compensation (map or offset), saturation,
    PWM, dead band, bridge drop.  Returns ``(applied, saturated)``."""
    umax = cfg[U_MAX]
    v = u
    sat = umax > 0.0 and abs(u) > umax
    dz = cfg[DZ_COMP]
    if dz > 0.0 and umax > 0.0 and v != 0.0:
        v = sgn(v) * (dz + min(abs(v), umax) * (umax - dz) / umax)
    off = cfg[DZ_OFFSET]
    if off > 0.0 and v != 0.0:
        v = sgn(v) * (abs(v) + off)
        if umax > 0.0 and abs(v) > umax:  # the offset pushed it past the limit
            sat = True
    if umax > 0.0 and abs(v) >= umax:
        v = sgn(v) * umax
    bits = cfg[PWM_BITS]
    if bits > 0.0 and umax > 0.0:
        levels = 2.0**bits - 1.0
        v = np.round(v / umax * levels) / levels * umax
    if abs(v) < cfg[DZ_PLANT]:
        v = 0.0
    drop = cfg[V_DROP]
    if drop > 0.0:
        v = sgn(v) * max(abs(v) - drop, 0.0)
    return v, sat


@kernel(inline=True)
def sense(
    x: np.ndarray, xdot: np.ndarray, cfg: np.ndarray, mode: np.ndarray, spar: np.ndarray, sst: np.ndarray,
    y: np.ndarray, rng: np.ndarray,
) -> None:
    """Measurements of the state ``x`` into ``y`` (one control sample).

    ``xdot`` (the state derivative at this instant) feeds the IMU model, whose accelerometer
    sees the body's own acceleration plus gravity.  ``sst`` (n x 4) keeps filter states.
    """
    n = x.size
    Ts = cfg[TS]
    for i in range(n):
        m = mode[i]
        if m == SENS_ENCODER:
            q = spar[i, SP_Q]
            v = x[i]
            if q > 0.0:
                v = np.round(v / q) * q
            v += spar[i, SP_OFFSET]  # the zero calibration's error (0: exact)
            if spar[i, SP_STD] > 0.0:
                v += spar[i, SP_STD] * std_normal(rng)
            y[i] = v
        elif m == SENS_GYRO:
            y[i] = x[i] + cfg[IMU_GYRO_BIAS] - cfg[IMU_BIAS_COMP]
            if cfg[IMU_GYRO_STD] > 0.0:
                y[i] += cfg[IMU_GYRO_STD] * std_normal(rng)
        elif m == 0:
            y[i] = x[i]
    for i in range(n):
        m = mode[i]
        if m == SENS_FD:
            every = max(int(spar[i, SP_EVERY]), 1)
            y[i] = fd_velocity_step(sst[i], y[int(spar[i, SP_SRC])], every * Ts, spar[i, SP_A], every)
        elif m == SENS_IMU_ANGLE:
            thdi = int(cfg[IMU_THETADOT])
            ab = cfg[IMU_BASESCALE] * xdot[int(cfg[IMU_BASEVEL])]
            ff, fu = imu_specific_force(x[int(cfg[IMU_THETA])], x[thdi], xdot[thdi], ab, cfg[IMU_D],
                                        cfg[IMU_G])
            if cfg[IMU_ACC_STD] > 0.0:
                ff += cfg[IMU_ACC_STD] * std_normal(rng)
                fu += cfg[IMU_ACC_STD] * std_normal(rng)
            gyro = x[thdi] + cfg[IMU_GYRO_BIAS] - cfg[IMU_BIAS_COMP]
            if cfg[IMU_GYRO_STD] > 0.0:
                gyro += cfg[IMU_GYRO_STD] * std_normal(rng)
            if sst[i, CF_STARTED] == 0.0 and cfg[IMU_HAS_X0] != 0.0:  # the firmware's initial estimate
                sst[i, CF_X] = cfg[IMU_X0]
                sst[i, CF_STARTED] = 1.0
            inc = gyro * Ts * cfg[IMU_INC_SCALE] + cfg[IMU_INC_OFFSET]
            y[i] = complementary_step(sst[i], accel_angle(ff, fu) + cfg[IMU_ANGLE_OFFSET], inc,
                                      cfg[IMU_ALPHA])


@kernel(inline=True)
def dist_output(t: float, dist: np.ndarray, nd: int, y: np.ndarray) -> None:
    """Add the output disturbances active at time t to the measurements ``y`` (000's Simulink
    model adds its impulse and sine to the measured angle)."""
    for j in range(nd):
        if dist[j, D_WHERE] != 1.0:
            continue
        kind = dist[j, 0]
        t0 = dist[j, 1]
        t1 = dist[j, 2]
        i = int(dist[j, D_TARGET])
        if kind == D_PULSE and t0 <= t < t1:
            y[i] += dist[j, 3]
        elif kind == D_STEP and t >= t0:
            y[i] += dist[j, 3]
        elif kind == D_SINE and t >= t0 and (t1 <= t0 or t < t1):
            y[i] += dist[j, 3] * math.sin(2.0 * math.pi * dist[j, 4] * (t - t0))
