"""Exact time responses of LTI systems: step, impulse, ramp and initial-condition.

For a continuous system :math:`\\dot x = Ax + Bu,\\ y = Cx + Du` the responses are evaluated
on a uniform grid with the exact transition matrix of the input-augmented system, e.g. for a
step

.. math::

    \\begin{bmatrix} x \\\\ u \\end{bmatrix}_{k+1} =
    \\exp\\!\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} \\Delta t\\right)
    \\begin{bmatrix} x \\\\ u \\end{bmatrix}_{k},

so grid values are exact up to rounding (no integrator error); a ramp adds a third block row
(:math:`\\dot u = 1`). Discrete systems are iterated exactly. :func:`step_value` evaluates the
step response at arbitrary times (used for interpolation-free crossings in
:mod:`pendulab.analysis.stepinfo`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import scipy.linalg

from ..errors import DimensionError, ParameterError
from ._lti import SisoModel, minimal_siso, siso_model

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "Response",
    "step_response",
    "impulse_response",
    "ramp_response",
    "initial_response",
    "default_horizon",
    "step_value",
]

ResponseKind = Literal["step", "impulse", "ramp", "initial"]


@dataclass(frozen=True, eq=False)
class Response:
    """A sampled response.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    y : ndarray, shape (N,)
        Output (units of the chosen output).
    u : ndarray, shape (N,)
        Input applied (zero for ``initial``; for ``impulse`` the impulse is at ``t = 0`` and
        ``u`` is reported as zero).
    kind : str
        ``"step"``, ``"impulse"``, ``"ramp"`` or ``"initial"``.
    dt : float
        Sampling period of a discrete system, 0 for continuous.
    """

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    kind: str
    dt: float = 0.0

    def to_pandas(self) -> pd.DataFrame:
        """The response as a ``pandas.DataFrame`` indexed by time (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - optional dependency
            raise ImportError("to_pandas needs pandas: pip install 'pendulab[sim]'") from exc
        return pd.DataFrame({"u": self.u, "y": self.y}, index=pd.Index(self.t, name="t"))


def default_horizon(model: SisoModel) -> float:
    """A time horizon long enough for the slowest mode to decay, s (or samples · dt).

    Continuous: :math:`T = 10/\\sigma_{min}` with :math:`\\sigma_{min}` the smallest decay rate
    :math:`-\\mathrm{Re}\\,p` of the minimal realization (at least five periods of the slowest
    oscillation); unstable or marginal modes use :math:`5/|p|`. Discrete: the same in samples
    with :math:`\\sigma = -\\ln|z|/\\Delta t`.
    """
    mini = minimal_siso(model)
    poles = mini.poles()
    if poles.size == 0:
        return 1.0 if model.continuous else 10.0 * model.dt
    if model.continuous:
        s = poles
    else:
        with np.errstate(divide="ignore"):
            s = np.log(np.where(poles == 0, 1e-300, poles).astype(complex)) / model.dt
    horizon = 0.0
    for p in s:
        sigma = -p.real
        mag = max(abs(p), 1e-12)
        if sigma > 1e-9 * mag:
            horizon = max(horizon, 10.0 / sigma)
            if abs(p.imag) > 1e-12:
                horizon = max(horizon, min(10.0 / sigma, 5 * 2 * np.pi / abs(p.imag)))
        else:
            horizon = max(horizon, 5.0 / mag if mag > 1e-9 else 10.0)
    horizon = min(horizon, 1e6)
    if not model.continuous:
        horizon = max(horizon, 20 * model.dt)
    return float(horizon)


def _grid(model: SisoModel, t_final: float | None, n_points: int | None) -> np.ndarray:
    if t_final is None:
        t_final = default_horizon(model)
    if not np.isfinite(t_final) or t_final <= 0:
        raise ParameterError(f"t_final must be a positive time in seconds, got {t_final}")
    if not model.continuous:
        k = int(np.floor(t_final / model.dt + 1e-9))
        return np.arange(k + 1) * model.dt
    if n_points is None:
        poles = model.poles()
        fastest = float(np.max(np.abs(poles))) if poles.size else 1.0
        n_points = int(np.clip(40 * fastest * t_final / (2 * np.pi), 2001, 40001))
    if n_points < 2:
        raise ParameterError(f"n_points must be at least 2, got {n_points}")
    return np.linspace(0.0, float(t_final), int(n_points))


def _propagate(M: np.ndarray, z0: np.ndarray, t: np.ndarray, continuous: bool) -> np.ndarray:
    """States of ``z' = M z`` (or ``z+ = M z``) on a uniform grid, one row per time."""
    z = np.empty((t.size, z0.size))
    z[0] = z0
    if t.size == 1:
        return z
    Phi = scipy.linalg.expm(M * (t[1] - t[0])) if continuous else M
    for k in range(1, t.size):
        z[k] = Phi @ z[k - 1]
    return z


def _model(sys: Any, input: int | str | None, output: int | str | None) -> SisoModel:
    if isinstance(sys, SisoModel):
        return sys
    return siso_model(sys, input=input, output=output)


def step_response(
    sys: Any,
    *,
    t_final: float | None = None,
    n_points: int | None = None,
    amplitude: float = 1.0,
    input: int | str | None = None,
    output: int | str | None = None,
) -> Response:
    """Exact response to a step of height *amplitude* applied at ``t = 0``.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or (num, den)
        The system (continuous or discrete).
    t_final : float, optional
        Horizon, s; default :func:`default_horizon`.
    n_points : int, optional
        Grid size for continuous systems (default: ≥ 40 points per period of the fastest pole).
    amplitude : float
        Step height (input units).
    input, output : int or str, optional
        Channel of a MIMO system (index or signal name); required if there is more than one.
    """
    m = _model(sys, input, output)
    t = _grid(m, t_final, n_points)
    n = m.n
    if m.continuous:
        M = np.zeros((n + 1, n + 1))
        M[:n, :n] = m.A
        M[:n, n:] = m.B
    else:
        M = np.eye(n + 1)
        M[:n, :n] = m.A
        M[:n, n:] = m.B
    z0 = np.zeros(n + 1)
    z0[n] = amplitude
    z = _propagate(M, z0, t, m.continuous)
    y = z[:, :n] @ m.C[0] + m.D * amplitude
    return Response(t=t, y=y, u=np.full(t.size, float(amplitude)), kind="step", dt=m.dt)


def impulse_response(
    sys: Any,
    *,
    t_final: float | None = None,
    n_points: int | None = None,
    input: int | str | None = None,
    output: int | str | None = None,
) -> Response:
    """Exact response to a unit impulse at ``t = 0``.

    Continuous: :math:`y(t) = C e^{At} B` for :math:`t > 0` (the :math:`D\\,\\delta(t)` term is
    not representable and is omitted). Discrete: the unit pulse ``u_0 = 1``, so ``y_0 = D``
    and :math:`y_k = C A^{k-1} B`.
    """
    m = _model(sys, input, output)
    t = _grid(m, t_final, n_points)
    if m.continuous:
        x = _propagate(m.A, m.B[:, 0], t, True)
        y = x @ m.C[0]
    else:
        y = np.empty(t.size)
        y[0] = m.D
        if t.size > 1:
            x = _propagate(m.A, m.B[:, 0], t[1:], False)
            y[1:] = x @ m.C[0]
    return Response(t=t, y=y, u=np.zeros(t.size), kind="impulse", dt=m.dt)


def ramp_response(
    sys: Any,
    *,
    t_final: float | None = None,
    n_points: int | None = None,
    slope: float = 1.0,
    input: int | str | None = None,
    output: int | str | None = None,
) -> Response:
    """Exact response to the ramp ``u(t) = slope · t`` (input units per second)."""
    m = _model(sys, input, output)
    t = _grid(m, t_final, n_points)
    n = m.n
    if m.continuous:
        M = np.zeros((n + 2, n + 2))
        M[:n, :n] = m.A
        M[:n, n : n + 1] = m.B
        M[n, n + 1] = 1.0
        z0 = np.zeros(n + 2)
        z0[n + 1] = slope
        z = _propagate(M, z0, t, True)
        y = z[:, :n] @ m.C[0] + m.D * z[:, n]
        u = z[:, n]
    else:
        u = slope * t
        x = np.zeros(n)
        y = np.empty(t.size)
        for k in range(t.size):
            y[k] = m.C[0] @ x + m.D * u[k]
            x = m.A @ x + m.B[:, 0] * u[k]
    return Response(t=t, y=y, u=u, kind="ramp", dt=m.dt)


def initial_response(
    sys: Any,
    *,
    x0: Any,
    t_final: float | None = None,
    n_points: int | None = None,
    output: int | str | None = None,
) -> Response:
    """Free response from the initial state *x0* (zero input).

    Parameters
    ----------
    x0 : array_like, shape (n,)
        Initial state, in the state coordinates of *sys* (for a transfer function, those of
        ``control.tf2ss``).
    """
    from ._lti import channel_index, to_statespace

    ss = to_statespace(sys)
    o = channel_index(ss, output, "output")
    A = np.asarray(ss.A, dtype=float)
    C = np.asarray(ss.C, dtype=float)[o]
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.size != A.shape[0]:
        raise DimensionError(f"x0 must have {A.shape[0]} entries (one per state), got {x0.size}")
    dt = 0.0 if ss.dt in (0, None) else float(ss.dt)
    m = SisoModel(A=A, B=np.zeros((A.shape[0], 1)), C=C[None, :], D=0.0, dt=dt)
    t = _grid(m, t_final, n_points)
    x = _propagate(A, x0, t, m.continuous)
    return Response(t=t, y=x @ C, u=np.zeros(t.size), kind="initial", dt=dt)


def step_value(model: SisoModel, t: float, *, amplitude: float = 1.0) -> float:
    """Exact continuous step response at one time *t* (s), via one matrix exponential."""
    n = model.n
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = model.A
    M[:n, n:] = model.B
    z0 = np.zeros(n + 1)
    z0[n] = amplitude
    z = scipy.linalg.expm(M * t) @ z0
    return float(model.C[0] @ z[:n] + model.D * amplitude)


def impulse_value(model: SisoModel, t: float) -> float:
    """Exact continuous impulse response :math:`C e^{At} B` at one time *t* (s)."""
    return float(model.C[0] @ (scipy.linalg.expm(model.A * t) @ model.B[:, 0]))
