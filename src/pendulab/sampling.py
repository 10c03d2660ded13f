"""The sample-time rule, written once (design, simulation and code generation all use it).

A sampled loop can hold an unstable plant only if it samples fast relative to the unstable
pole: with ``p`` the largest positive real part of the open-loop poles (rad/s), pendulab asks
for ``dt * p <= 0.2`` (about 30 samples per e-folding time ``1/p``; Åström & Wittenmark's rule
of thumb of 0.1-0.6 per time constant, taken at its careful end because the pendulum's
non-linearity, saturation and a one-sample delay all eat margin).  Stable modes, however fast,
do not limit the sample time of a zero-order-hold design: their ZOH model is exact.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SAMPLE_TIME_LIMIT", "SampleTimeCheck", "sample_time_check", "warn_sample_time"]

#: largest accepted dt * (fastest unstable pole)
SAMPLE_TIME_LIMIT = 0.2


@dataclass(frozen=True)
class SampleTimeCheck:
    """Result of :func:`sample_time_check`.

    Attributes
    ----------
    dt : float
        Sample time, s.
    fastest_unstable_pole : float
        Largest positive real part of the open-loop poles, rad/s (0: none unstable).
    dt_times_pole : float
        ``dt * fastest_unstable_pole``.
    ok : bool
        ``dt_times_pole <= SAMPLE_TIME_LIMIT``.
    """

    dt: float
    fastest_unstable_pole: float
    dt_times_pole: float
    ok: bool

    @property
    def message(self) -> str:
        """One line explaining a failed check ('' when it passes)."""
        if self.ok:
            return ""
        p = self.fastest_unstable_pole
        return (f"sample time {self.dt * 1e3:g} ms is slow for the unstable pole at {p:.3g} rad/s "
                f"(dt * p = {self.dt_times_pole:.2f} > {SAMPLE_TIME_LIMIT}): the sampled loop may "
                f"not hold it; use dt <= {SAMPLE_TIME_LIMIT / p:.3g} s")

    def as_dict(self) -> dict[str, float | bool]:
        """JSON-friendly form."""
        return {"dt": self.dt, "fastest_unstable_pole": self.fastest_unstable_pole,
                "dt_times_pole": self.dt_times_pole, "ok": self.ok}


def sample_time_check(A: Any, dt: float) -> SampleTimeCheck:
    """Check ``dt`` against the fastest unstable eigenvalue of the continuous matrix ``A``."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    ev = np.linalg.eigvals(A) if A.size else np.zeros(0)
    p = float(max((e.real for e in ev if e.real > 0), default=0.0))
    r = float(dt * p)
    return SampleTimeCheck(float(dt), p, r, bool(r <= SAMPLE_TIME_LIMIT))


def warn_sample_time(A: Any, dt: float, *, stacklevel: int = 3) -> SampleTimeCheck:
    """:func:`sample_time_check`, with a ``UserWarning`` when it fails."""
    chk = sample_time_check(A, dt)
    if not chk.ok:
        warnings.warn(chk.message, UserWarning, stacklevel=stacklevel)
    return chk
