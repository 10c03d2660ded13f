"""Plant-independent compiled pieces of the closed loop: the sensors and the actuator.

The per-plant kernels (:mod:`.kernels`) call :func:`sense` and :func:`actuate` every control
period.  The sensors do not restate any filter: the encoder quantizes, the IMU model computes
what the accelerometer reads with :func:`pendulab.estimation._kernels.imu_specific_force`, and
the estimates come from the filters' own steps (:mod:`pendulab.estimation._kernels`), the very
functions the estimation objects run.  Controllers are in :mod:`pendulab.controllers._kernels`.
Array layouts are named in :mod:`pendulab.layout`.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, sgn
from ..estimation._kernels import accel_angle, complementary_step, fd_velocity_step, imu_specific_force
from ..layout import (
    DZ_COMP,
    DZ_PLANT,
    IMU_ACC_STD,
    IMU_ALPHA,
    IMU_BASESCALE,
    IMU_BASEVEL,
    IMU_BIAS_COMP,
    IMU_D,
    IMU_G,
    IMU_GYRO_BIAS,
    IMU_GYRO_STD,
    IMU_THETA,
    IMU_THETADOT,
    PWM_BITS,
    SENS_ENCODER,
    SENS_FD,
    SENS_GYRO,
    SENS_IMU_ANGLE,
    SP_A,
    SP_EVERY,
    SP_Q,
    SP_SRC,
    SP_STD,
    TS,
    U_MAX,
    V_DROP,
)
from ._random import std_normal


@kernel(inline=True)
def actuate(u, cfg):
    """Command -> applied actuator value: dead-zone compensation, saturation, PWM, dead band,
    bridge drop.  Returns ``(applied, saturated)``."""
    umax = cfg[U_MAX]
    v = u
    sat = umax > 0.0 and abs(u) > umax
    dz = cfg[DZ_COMP]
    if dz > 0.0 and umax > 0.0 and v != 0.0:
        v = sgn(v) * (dz + min(abs(v), umax) * (umax - dz) / umax)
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
def sense(x, xdot, cfg, mode, spar, sst, y, rng):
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
            y[i] = complementary_step(sst[i], accel_angle(ff, fu), gyro * Ts, cfg[IMU_ALPHA])
