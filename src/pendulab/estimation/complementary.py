"""Complementary filter: accelerometer angle low-passed, gyro rate integrated and high-passed.

Continuous form (003 eq. 5.1):

.. math:: \\theta_f = \\frac{1}{1+Ts}\\,\\theta_a + \\frac{Ts}{1+Ts}\\,\\frac{\\omega_g}{s}

Backward-Euler discretization (003 eqs. 5.2–5.3; 002 eqs. 54–55 are the same filter with the
gyro *increment* ``ω Δt`` as input):

.. math:: \\theta_f(k) = \\alpha\\,(\\theta_f(k-1) + \\omega_g(k)\\,\\Delta t) + (1-\\alpha)\\,\\theta_a(k),
          \\qquad \\alpha = \\frac{T/\\Delta t}{1 + T/\\Delta t} = \\frac{T}{T + \\Delta t}

The filter is parameterized by the time constant ``T`` and the sample time ``dt``, both in
**seconds**; a ``dt`` that looks like milliseconds is refused (002's firmware used 10 ms as
10 and got α = 0.07 instead of 0.987).

The recursion is :func:`pendulab.estimation._kernels.complementary_step`, the function the
simulator's IMU sensor and the generated C run too: the first sample starts from the
accelerometer, ``θf(0) = θa(0)`` (unless ``theta0`` is given).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from .. import layout as L
from .._arrays import as_1d
from ._common import check_dt, check_positive, same_length

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["ComplementaryFilter", "alpha_from_time_constant"]


def alpha_from_time_constant(*, T: float, dt: float) -> float:
    """``α = (T/Δt) / (1 + T/Δt)`` (003 eq. 5.3, 002 eq. 55), with *T* and *dt* in s."""
    T = check_positive("T", T, "s")
    dt = check_dt(dt, T=T)
    return (T / dt) / (1.0 + T / dt)


class ComplementaryFilter:
    """Complementary filter for one inclination angle.

    Parameters
    ----------
    T : float
        Time constant (crossover ``1/T`` rad/s), s.  003 uses α = 0.98; 002 uses T = 0.75 s.
    dt : float
        Sample time, s (refused if it looks like milliseconds).
    gyro_input : {"rate", "increment"}
        What :meth:`update` receives from the gyro: the rate ω (rad/s; 003 eq. 5.2) or the
        increment ω Δt (rad; 002 eq. 54).
    theta0 : float, optional
        Initial estimate, rad; by default the first accelerometer angle.

    Attributes
    ----------
    alpha : float
        ``T / (T + dt)``.
    x : float or None
        Current estimate θf, rad (None before the first sample).
    """

    def __init__(self, *, T: float, dt: float, gyro_input: Literal["rate", "increment"] = "rate",
                 theta0: float | None = None) -> None:
        self.T = check_positive("T", T, "s")
        self.dt = check_dt(dt, T=self.T)
        if gyro_input not in ("rate", "increment"):
            from ..errors import ParameterError

            raise ParameterError(f"gyro_input must be 'rate' or 'increment', got {gyro_input!r}")
        self.gyro_input = gyro_input
        self.theta0 = theta0
        self.alpha = self.T / (self.T + self.dt)
        self.reset()

    def __repr__(self) -> str:
        return (f"ComplementaryFilter(T={self.T!r}, dt={self.dt!r}, gyro_input={self.gyro_input!r}, "
                f"theta0={self.theta0!r})")

    def reset(self) -> None:
        """Forget the state (back to ``theta0``)."""
        self._st = np.zeros(L.SST_SIZE)
        if self.theta0 is not None:
            self._st[L.CF_X] = float(self.theta0)
            self._st[L.CF_STARTED] = 1.0

    @property
    def x(self) -> float | None:
        """Current estimate θf, rad (None before the first sample)."""
        return float(self._st[L.CF_X]) if self._st[L.CF_STARTED] else None

    def _increment(self, gyro: float | np.ndarray) -> float | np.ndarray:
        return gyro * self.dt if self.gyro_input == "rate" else gyro

    def update(self, theta_a: float, gyro: float) -> float:
        """One sample: accelerometer angle (rad) and gyro rate or increment; returns θf (rad)."""
        from ._kernels import complementary_step

        # θf(k) = α (θf(k−1) + ω(k) Δt) + (1 − α) θa(k)
        return float(complementary_step(self._st, float(theta_a), float(self._increment(gyro)),
                                        self.alpha))

    def filter(self, theta_a: npt.ArrayLike, gyro: npt.ArrayLike) -> np.ndarray:
        """Offline over arrays (the same step, compiled); continues from and updates the current
        state, so chunks and single samples give the same numbers."""
        from ._kernels import complementary_run

        th = as_1d(theta_a, "theta_a")
        g = as_1d(gyro, "gyro")
        same_length(theta_a=th, gyro=g)
        out = np.empty(th.size)
        complementary_run(self._st, th, np.ascontiguousarray(self._increment(g), dtype=float),
                          self.alpha, out)
        return out

    def frequency_response(
        self, omega: npt.ArrayLike, *, discrete: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """Low-pass (accelerometer path) and high-pass (gyro-angle path) responses at *omega* rad/s.

        Discrete: ``LPF(z) = (1−α)/(1 − α z⁻¹)``, ``HPF(z) = α (1 − z⁻¹)/(1 − α z⁻¹)`` acting on
        the integrated gyro angle; continuous: ``1/(1 + Ts)`` and ``Ts/(1 + Ts)``.  In both cases
        ``LPF + HPF = 1`` (003 eq. 5.4).
        """
        w = np.asarray(omega, dtype=float)
        if discrete:
            zi = np.exp(-1j * w * self.dt)  # z⁻¹
            den = 1.0 - self.alpha * zi
            return (1.0 - self.alpha) / den, self.alpha * (1.0 - zi) / den
        s = 1j * w
        return 1.0 / (1.0 + self.T * s), self.T * s / (1.0 + self.T * s)
