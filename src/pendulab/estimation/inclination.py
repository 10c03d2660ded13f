"""Accelerometer inclination, gyro integration and bias calibration (003 eqs. 4.1–4.8).

Axis conventions are the caller's: pass the components in the order the formula needs, with
the signs of your mounting (002's firmware uses ``atan2(−ax, az)``).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, overload

import numpy as np

from .._arrays import as_1d
from ..errors import DataError, DataWarning
from ._common import check_dt

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["inclination_two_axis", "inclination_three_axis", "GyroIntegrator", "BiasCalibrator"]


@overload
def inclination_two_axis(a_num: float, a_den: float) -> float: ...
@overload
def inclination_two_axis(a_num: npt.ArrayLike, a_den: npt.ArrayLike) -> np.ndarray: ...
def inclination_two_axis(a_num: npt.ArrayLike, a_den: npt.ArrayLike) -> float | np.ndarray:
    """Inclination ``atan2(a_num, a_den)`` from two accelerometer axes, rad (003 eq. 4.1).

    Parameters
    ----------
    a_num : float or array_like
        Component along the tilt direction (e.g. ``Ay``, or ``−Ax`` in 002), m/s² (any unit).
    a_den : float or array_like
        Component along the untilted vertical (``Az``), same unit.
    """
    return np.arctan2(a_num, a_den)


@overload
def inclination_three_axis(ax: float, ay: float, az: float) -> float: ...
@overload
def inclination_three_axis(ax: npt.ArrayLike, ay: npt.ArrayLike, az: npt.ArrayLike) -> np.ndarray: ...
def inclination_three_axis(
    ax: npt.ArrayLike, ay: npt.ArrayLike, az: npt.ArrayLike
) -> float | np.ndarray:
    """Pitch from three axes, ``atan(Ay / sqrt(Ax² + Az²))``, rad (003 eq. 4.2).

    Insensitive to rotation about the tilt axis (``Ax`` and ``Az`` enter through their
    magnitude).  Range ``[−π/2, π/2]``.
    """
    return np.arctan2(ay, np.hypot(ax, az))


class GyroIntegrator:
    """Angle from a rate gyro by backward Euler, ``θ(k) = θ(k−1) + ω(k) Δt`` (003 eq. 4.6).

    Parameters
    ----------
    dt : float
        Sample time, s.
    theta0 : float
        Angle before the first sample, rad.
    bias : float
        Rate bias subtracted from every sample, rad/s (see :class:`BiasCalibrator`).
    """

    def __init__(self, *, dt: float, theta0: float = 0.0, bias: float = 0.0) -> None:
        self.dt = check_dt(dt)
        self.theta0 = float(theta0)
        self.bias = float(bias)
        self.x = self.theta0

    def __repr__(self) -> str:
        return f"GyroIntegrator(dt={self.dt!r}, theta0={self.theta0!r}, bias={self.bias!r})"

    def reset(self) -> None:
        """Back to ``theta0``."""
        self.x = self.theta0

    def update(self, omega: float) -> float:
        """Integrate one rate sample (rad/s); returns the angle (rad)."""
        # θ(k) = θ(k−1) + (ω(k) − b) Δt
        self.x = self.x + (float(omega) - self.bias) * self.dt
        return self.x

    def filter(self, omega: npt.ArrayLike) -> np.ndarray:
        """Offline: the angle after each sample of *omega* (continues from the current state)."""
        w = as_1d(omega, "omega")
        out = self.x + np.cumsum((w - self.bias) * self.dt)
        if out.size:
            self.x = float(out[-1])
        return out


class BiasCalibrator:
    """Sensor bias as the mean of ``n`` samples at rest, ``D_bias = Σ D / n`` (003 eq. 4.7), and its
    removal ``D_corr = D − D_bias`` (eq. 4.8).

    Parameters
    ----------
    n : int
        Number of samples averaged (003: 100).
    rest_tolerance : float, optional
        Warn when the samples' standard deviation exceeds this (sensor probably not at rest),
        in the sensor's unit.

    Attributes
    ----------
    bias_ : float or numpy.ndarray
        Mean of the first ``n`` samples (per column for 2-D input).
    std_ : float or numpy.ndarray
        Their standard deviation.
    """

    def __init__(self, *, n: int = 100, rest_tolerance: float | None = None) -> None:
        self.n = n
        self.rest_tolerance = rest_tolerance

    def __repr__(self) -> str:
        return f"BiasCalibrator(n={self.n!r}, rest_tolerance={self.rest_tolerance!r})"

    def fit(self, samples: npt.ArrayLike) -> BiasCalibrator:
        """Average the first ``n`` samples (rows) of *samples*."""
        if not isinstance(self.n, int) or self.n < 1:
            raise DataError(f"n must be a positive integer, got {self.n!r}")
        s = np.asarray(samples, dtype=float)
        if s.ndim == 0 or s.shape[0] < self.n:
            got = 0 if s.ndim == 0 else s.shape[0]
            raise DataError(f"too few samples at rest for a bias calibration: {got} (need n = {self.n})")
        rest = s[: self.n]
        if not np.all(np.isfinite(rest)):
            raise DataError("calibration samples contain non-finite values")
        self.bias_ = rest.mean(axis=0)
        self.std_ = rest.std(axis=0, ddof=1) if self.n > 1 else np.zeros_like(self.bias_)
        if self.rest_tolerance is not None and np.any(self.std_ > self.rest_tolerance):
            warnings.warn(
                f"calibration samples vary (std {np.max(self.std_):.3g} > {self.rest_tolerance:g}): "
                f"was the sensor at rest?", DataWarning, stacklevel=2)
        return self

    def transform(self, samples: npt.ArrayLike) -> np.ndarray | float:
        """Remove the bias: ``D − D_bias`` (eq. 4.8)."""
        return np.asarray(samples, dtype=float) - self.bias_

    def fit_transform(self, samples: npt.ArrayLike) -> np.ndarray | float:
        """:meth:`fit` then :meth:`transform` on the same samples."""
        return self.fit(samples).transform(samples)
