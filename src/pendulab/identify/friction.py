"""Pendulum damping from free-swing records: the identifiable combinations, the damping law
chosen by the data, and a fit percent that means what a control engineer reads into it.

A free swing obeys (θ from upright, the toolkit's convention: the pendulum hangs at π)

.. math:: \\ddot\\theta = w_0^2 \\sin\\theta - \\frac{F_v}{J}\\dot\\theta
          - \\frac{F_c}{J}\\,\\mathrm{sgn}\\,\\dot\\theta
          - \\frac{F_q}{J}\\,\\dot\\theta\\,|\\dot\\theta|,
          \\qquad w_0^2 = \\frac{m g l}{J}

(viscous, Coulomb and quadratic "air" drag; 001 eq. 14 has the first two).  A free swing
identifies only ``w0`` and the damping terms divided by ``J``; the physical ``J, mgl, Fv, Fc,
Fq`` follow when ``J`` or ``mgl`` is known (given, or from a plant preset).

=============== =================== ======= ================================================
JSON key        attribute           unit    meaning
=============== =================== ======= ================================================
``w0``          ``w0_``             rad/s   small-swing natural frequency, ``sqrt(mgl/J)``
``Fv_over_J``   ``Fv_over_J_``      1/s     viscous term
``Fc_over_J``   ``Fc_over_J_``      rad/s²  Coulomb term
``Fq_over_J``   ``Fq_over_J_``      1/rad   quadratic drag term
=============== =================== ======= ================================================

A term the chosen law does not contain is 0.  How :class:`FrictionIdentifier` fits:

1. every record is converted to the toolkit convention (degrees, hanging reference, wrapping),
   its time stamps kept as they are (jitter and missing rows are integrated as recorded);
2. a frequency from the zero crossings of the hanging position (amplitude-corrected with the
   complete elliptic integral, ``T = 4 K(sin²(A/2)) / w0``) and an equation-error estimate
   (the equation of motion integrated over quarter periods of the smoothed record, linear in
   the parameters) give a start that cannot sit in a wrong local optimum of ``w0``;
3. multiple shooting: every record is cut into two-period segments, each with its own initial
   angle and velocity (velocity from a column when there is one), and all are fitted at once
   by a bounded Levenberg-Marquardt on the simulated angle (exact Jacobian from the forward
   sensitivities, :mod:`._swing`); then the segments are joined into one per record and every
   damping law (viscous, Coulomb, quadratic and their combinations) is refined from there;
4. the law is chosen by BIC (or AIC, or the held-out fit) among the laws whose every term is
   identified (its 95 % interval excludes 0), with the residuals' autocorrelation taken into
   account (an AR(1) effective sample count) in both the criterion and the intervals;
5. every fit percent — training records and held-out ``validation`` records alike — is computed
   by simulating the fitted law from the state the record really starts in, on its own time
   stamps: that state is estimated from the record's first quarter period alone (a two-state
   least-squares smoother with the identified dynamics, :func:`start_state`), never taken from
   the fit's own initial states, and never assumed at rest.

Intervals are ``±1.96`` standard errors from the Jacobian at the optimum; a term at its bound 0,
or with an interval wider than its value, is flagged in :attr:`FrictionIdentifier.flags_`.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import ParameterError
from ..records import (
    AngleReference,
    AngleUnit,
    DataError,
    DataWarning,
    UnevenPolicy,
    angle_to_upright,
    as_1d,
    check_clipping,
    check_min_samples,
    check_time,
    fit_percent,
)

if TYPE_CHECKING:
    from typing import TypeAlias

    import numpy.typing as npt
    from matplotlib.figure import Figure

    #: one record's samples, or several records' (a sequence of 1-D arrays)
    _Samples: TypeAlias = np.ndarray | Sequence[float] | Sequence[np.ndarray] | Sequence[Sequence[float]]

__all__ = [
    "TERMS",
    "LAWS",
    "DampingTerm",
    "PendulumModel",
    "SwingRecord",
    "LawScore",
    "RecordFit",
    "FrictionIdentifier",
    "simulate_swing",
    "simulate_decay",
    "start_state",
]

DampingTerm = Literal["viscous", "coulomb", "quadratic"]
#: the damping terms, in the order of the model's parameters
TERMS: tuple[DampingTerm, ...] = ("viscous", "coulomb", "quadratic")
#: every damping law: each non-empty combination of the terms
LAWS: tuple[tuple[DampingTerm, ...], ...] = tuple(
    c for n in range(1, 4) for c in itertools.combinations(TERMS, n))
#: JSON key, unit and physical name of each parameter
KEYS: dict[str, tuple[str, str, str]] = {
    "w0": ("w0", "rad/s", "mgl"),
    "viscous": ("Fv_over_J", "1/s", "Fv"),
    "coulomb": ("Fc_over_J", "rad/s²", "Fc"),
    "quadratic": ("Fq_over_J", "1/rad", "Fq"),
}
_PHYS_UNITS = {"J": "kg·m²", "mgl": "N·m", "Fv": "N·m·s/rad", "Fc": "N·m", "Fq": "N·m·s²/rad²"}


def law_name(law: Sequence[str]) -> str:
    """``("viscous", "coulomb")`` → ``"viscous+coulomb"``."""
    return "+".join(law)


def parse_law(damping: str | Sequence[str]) -> tuple[DampingTerm, ...]:
    """A damping law from ``"viscous,coulomb"`` (or ``+``-joined, or a sequence), in
    :data:`TERMS` order."""
    items = damping.replace("+", ",").split(",") if isinstance(damping, str) else list(damping)
    names = [s.strip() for s in items if s.strip()]
    if not names:
        raise ParameterError("damping must name at least one of viscous, coulomb, quadratic")
    for n in names:
        if n not in TERMS:
            from ..errors import unknown

            raise unknown("damping term", n, TERMS)
    return tuple(t for t in TERMS if t in names)


@dataclass(frozen=True)
class PendulumModel:
    """Generic pendulum ``J θ̈ = mgl sin θ − Fv θ̇ − Fc sgn θ̇ − Fq θ̇|θ̇|`` (θ from upright).

    Attributes
    ----------
    J : float
        Inertia about the pivot, kg·m².
    mgl : float
        Gravity torque amplitude ``m g l`` (mass × gravity × pivot-to-centre distance), N·m.
    """

    J: float
    mgl: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.J) and self.J > 0):
            raise ParameterError(f"J (inertia about the pivot) must be > 0 kg·m², got {self.J}")
        if not (math.isfinite(self.mgl) and self.mgl > 0):
            raise ParameterError(f"mgl (gravity torque) must be > 0 N·m, got {self.mgl}")


# --------------------------------------------------------------------------------------------
# records
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SwingRecord:
    """One free-swing record, in the toolkit's convention.

    Attributes
    ----------
    t : numpy.ndarray
        Time stamps as recorded (strictly increasing, jitter and gaps allowed), s.
    theta : numpy.ndarray
        Angle, rad, 0 upright, hanging at π, unwrapped.
    omega : numpy.ndarray or None
        Measured angular velocity, rad/s, if the record has one.
    name : str
        For messages and reports (the file name).
    unit, reference : str
        Unit and zero of the record as measured (for plots in the recorded unit).
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray | None = None
    name: str = "record"
    unit: AngleUnit = "rad"
    reference: AngleReference = "upright"

    @classmethod
    def from_measured(cls, t: npt.ArrayLike, theta: npt.ArrayLike, *, omega: npt.ArrayLike | None = None,
                      angle_unit: AngleUnit = "rad",
                      angle_reference: AngleReference = "upright", name: str = "record",
                      uneven: UnevenPolicy = "keep") -> SwingRecord:
        """Convert a record as measured: *t* in s, *theta* (and *omega*, per second) in
        *angle_unit* from *angle_reference*.  Time stamps are checked with *uneven*.

        Raises
        ------
        DataError
            Bad time stamps, an angle that looks like degrees, a constant angle.
        """
        th = as_1d(theta, f"{name}: theta")
        om = None if omega is None else as_1d(omega, f"{name}: omega")
        series: tuple[np.ndarray, ...] = (th,) if om is None else (th, om)
        tt, checked = check_time(t, *series, uneven=uneven)
        th = angle_to_upright(checked[0], unit=angle_unit, reference=angle_reference,
                              name=f"{name}: theta")
        if om is not None:
            om = np.deg2rad(checked[1]) if angle_unit == "deg" else checked[1]
        check_clipping(th, f"{name}: theta")
        return cls(t=tt, theta=th, omega=om, name=name, unit=angle_unit, reference=angle_reference)

    def to_measured(self, theta: np.ndarray) -> np.ndarray:
        """A toolkit-convention angle in this record's unit and reference."""
        th = theta - math.pi if self.reference == "down" else theta
        return np.rad2deg(th) if self.unit == "deg" else th

    def start_state(self, window: float) -> tuple[float, float, str]:
        """``(θ0, θ̇0, how)``: a first guess of the state the record starts in, from a cubic
        least-squares fit to its samples within *window* seconds of the first one (at least
        7), or the velocity column's first value (refined by :func:`start_state`)."""
        n = int(np.searchsorted(self.t, self.t[0] + window, side="right"))
        n = min(max(n, 7), self.t.size)
        tau = self.t[:n] - self.t[0]
        scale = float(tau[-1]) or 1.0
        c = np.polyfit(tau / scale, self.theta[:n], min(3, n - 1))
        th0 = float(c[-1])
        if self.omega is not None:
            return th0, float(self.omega[0]), "velocity column"
        return th0, float(c[-2]) / scale, f"cubic fit to the first {n} samples"


# --------------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------------


def _hmax(w0: float) -> float:
    """Largest RK4 substep, s: 1/50 of a radian of phase (RK4 error ~1e-11 rad per step)."""
    return 0.02 / max(w0, 1e-6)


def simulate_swing(t: npt.ArrayLike, *, theta0: float, omega0: float = 0.0, w0: float, Fv_over_J: float = 0.0,
                   Fc_over_J: float = 0.0, Fq_over_J: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Simulated free swing ``(θ, θ̇)`` at the time stamps *t* (s, any spacing), from the state
    ``(theta0, omega0)`` at ``t[0]`` (rad from upright, rad/s)."""
    from . import _swing

    t = as_1d(t, "t")
    th = np.empty(t.size)
    om = np.empty(t.size)
    p = np.array([w0 * w0, Fv_over_J, Fc_over_J, Fq_over_J])
    _swing.simulate(t, np.array([0]), np.array([t.size]), np.array([[theta0, omega0]]), p,
                    _hmax(w0), th, om)
    return th, om


def simulate_decay(*, t: npt.ArrayLike, theta0: float, model: PendulumModel, Fv: float = 0.0, Fc: float = 0.0,
                   Fq: float = 0.0, omega0: float = 0.0) -> np.ndarray:
    """Simulated free decay of a :class:`PendulumModel` in physical units: the angle (rad from
    upright) at the time stamps *t* (s), from ``(theta0, omega0)``.

    Parameters
    ----------
    t : array_like
        Time stamps, s.
    theta0, omega0 : float
        Start state, rad and rad/s.
    model : PendulumModel
        ``J`` and ``mgl``.
    Fv, Fc, Fq : float
        Viscous (N·m·s/rad), Coulomb (N·m) and quadratic (N·m·s²/rad²) friction.
    """
    J = model.J
    return simulate_swing(t, theta0=theta0, omega0=omega0, w0=math.sqrt(model.mgl / J),
                          Fv_over_J=Fv / J, Fc_over_J=Fc / J, Fq_over_J=Fq / J)[0]


# --------------------------------------------------------------------------------------------
# start values: zero crossings and equation error
# --------------------------------------------------------------------------------------------


def _noise(y: np.ndarray) -> float:
    return float(np.median(np.abs(np.diff(y, 2)))) / 0.6745 / math.sqrt(6.0) if y.size > 3 else 0.0


@dataclass
class _Swing:
    """What the zero crossings of the hanging position say about one record."""

    crossings: np.ndarray  # times, s
    amplitudes: np.ndarray  # per half swing, rad
    w0: np.ndarray  # per half swing, rad/s

    @property
    def periods(self) -> float:
        return max(self.crossings.size - 1, 0) / 2.0


def _zero_crossings(rec: SwingRecord) -> _Swing:
    """Crossings of θ = π (with a noise band), half-swing amplitudes and the amplitude-corrected
    frequency ``w0 = 2 K(sin²(A/2)) / T_half`` of each half swing."""
    from scipy.special import ellipk

    e = rec.theta - math.pi
    band = max(3.0 * _noise(e), 1e-9)
    cls = np.where(e > band, 1, np.where(e < -band, -1, 0))
    idx = np.flatnonzero(cls)
    if idx.size < 2:
        return _Swing(np.empty(0), np.empty(0), np.empty(0))
    s = cls[idx]
    ch = np.flatnonzero(s[1:] != s[:-1])
    i, j = idx[ch], idx[ch + 1]
    tc = rec.t[i] + (rec.t[j] - rec.t[i]) * e[i] / (e[i] - e[j])
    amps = np.array([float(np.max(np.abs(e[a:b + 1]))) for a, b in zip(j[:-1], i[1:] + 1, strict=True)])
    th = np.diff(tc)
    ok = (amps > 10.0 * band) & (amps < 3.0)
    m = np.sin(np.minimum(amps, 3.0) / 2.0) ** 2
    w = np.where(ok, 2.0 * ellipk(m) / np.maximum(th, 1e-300), np.nan)
    return _Swing(tc, amps, w)


def _smoothed(rec: SwingRecord, period: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The record on a uniform grid of its median step, Savitzky-Golay smoothed over 1/20 of a
    period: ``(t, θ, θ̇)``."""
    from scipy.signal import savgol_filter

    h = float(np.median(np.diff(rec.t)))
    n = int(math.floor((rec.t[-1] - rec.t[0]) / h + 1e-9)) + 1
    tu = rec.t[0] + h * np.arange(n)
    yu = np.interp(tu, rec.t, rec.theta)
    wmax = n // 2 if (n // 2) % 2 else n // 2 - 1
    w = max(7, min(int(round(period / 20.0 / h)) | 1, wmax))
    ths = savgol_filter(yu, w, 3)
    oms = savgol_filter(yu, w, 3, deriv=1, delta=h)
    return tu, ths, oms


def _equation_error(smooth: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], period: float,
                    law: Sequence[str]) -> np.ndarray:
    """``(w2, a, c, q)`` from the equation of motion integrated over quarter periods,
    ``Δθ̇ = w2 ∫sin θ − a Δθ − c ∫sgn θ̇ − q ∫θ̇|θ̇|``, linear least squares (the law's
    terms; the others 0; negative damping clipped to 0)."""
    rows, rhs = [], []
    for tu, ths, oms in smooth:
        h = float(tu[1] - tu[0])
        L = max(4, int(round(period / 4.0 / h)))
        if tu.size < L + 2:
            continue

        def cum(f: np.ndarray, h: float = h) -> np.ndarray:
            return np.concatenate([[0.0], np.cumsum(0.5 * h * (f[1:] + f[:-1]))])

        cs, cg, cq = cum(np.sin(ths)), cum(np.sign(oms)), cum(oms * np.abs(oms))
        j0 = np.arange(0, tu.size - L, max(1, L // 2))
        j1 = j0 + L
        rows.append(np.column_stack([cs[j1] - cs[j0], -(ths[j1] - ths[j0]), -(cg[j1] - cg[j0]),
                                     -(cq[j1] - cq[j0])]))
        rhs.append(oms[j1] - oms[j0])
    p = np.zeros(4)
    if not rows:
        return p
    M, v = np.vstack(rows), np.concatenate(rhs)
    cols = [0] + [1 + TERMS.index(t) for t in law]  # type: ignore[arg-type]
    sol, *_ = np.linalg.lstsq(M[:, cols], v, rcond=None)
    p[cols] = sol
    p[1:] = np.maximum(p[1:], 0.0)
    return p


# --------------------------------------------------------------------------------------------
# the fit
# --------------------------------------------------------------------------------------------


class _Problem:
    """Records concatenated, cut into segments, with the normal equations of a law."""

    def __init__(self, recs: Sequence[SwingRecord], starts: np.ndarray, stops: np.ndarray,
                 hmax: float) -> None:
        self.t = np.ascontiguousarray(np.concatenate([r.t for r in recs]))
        self.y = np.ascontiguousarray(np.concatenate([r.theta for r in recs]))
        self.starts = np.ascontiguousarray(starts, dtype=np.int64)
        self.stops = np.ascontiguousarray(stops, dtype=np.int64)
        self.hmax = hmax
        self.nseg = self.starts.size
        self.n = int(np.sum(self.stops - self.starts))

    def normal(self, p: np.ndarray, X: np.ndarray, cols: Sequence[int]
               ) -> tuple[float, np.ndarray, np.ndarray]:
        """``(ssr, JᵀJ, Jᵀr)`` over the global columns *cols* (of w2, a, c, q) and the segments'
        (θ0, θ̇0)."""
        from . import _swing

        A = np.empty((self.nseg, 6, 6))
        b = np.empty((self.nseg, 6))
        ssr = np.empty(self.nseg)
        _swing.normal_equations(self.t, self.y, self.starts, self.stops, np.ascontiguousarray(X),
                                np.ascontiguousarray(p), self.hmax, A, b, ssr)
        k = len(cols)
        P = k + 2 * self.nseg
        M = np.zeros((P, P))
        c = list(cols)
        M[:k, :k] = A[:, c][:, :, c].sum(axis=0)
        cross = A[:, c, 4:6]  # (nseg, k, 2)
        M[:k, k:] = cross.transpose(1, 0, 2).reshape(k, 2 * self.nseg)
        M[k:, :k] = M[:k, k:].T
        blk = np.arange(self.nseg)
        ii = k + 2 * blk
        for u in range(2):
            for v in range(2):
                M[ii + u, ii + v] = A[blk, 4 + u, 4 + v]
        g = np.concatenate([b[:, c].sum(axis=0), b[:, 4:6].reshape(-1)])
        return float(ssr.sum()), M, g

    def simulate(self, p: np.ndarray, X: np.ndarray) -> np.ndarray:
        from . import _swing

        th = np.empty(self.t.size)
        om = np.empty(self.t.size)
        _swing.simulate(self.t, self.starts, self.stops, np.ascontiguousarray(X),
                        np.ascontiguousarray(p), self.hmax, th, om)
        return th


@dataclass
class _Solution:
    p: np.ndarray  # (w2, a, c, q)
    X: np.ndarray  # (nseg, 2)
    ssr: float
    M: np.ndarray  # JᵀJ at the optimum over cols + segments
    cols: list[int]
    iterations: int
    converged: bool


def _levenberg_marquardt(prob: _Problem, p0: np.ndarray, X0: np.ndarray, cols: Sequence[int],
                         max_iter: int = 60) -> _Solution:
    """Bounded Levenberg-Marquardt (damping terms >= 0, w2 > 0) on the angle residual, with
    Marquardt's diagonal scaling; a parameter at its bound whose gradient points outwards is
    held there for the step (projected active set)."""
    cols = list(cols)
    k = len(cols)
    x = np.concatenate([p0[cols], X0.reshape(-1)])
    lower = np.full(x.size, -np.inf)
    lower[:k] = [1e-9 if c == 0 else 0.0 for c in cols]

    def unpack(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.zeros(4)
        p[cols] = x[:k]
        return p, x[k:].reshape(-1, 2)

    def normal(x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        p, X = unpack(x)
        return prob.normal(p, X, cols)

    x = np.maximum(x, lower)
    ssr, M, g = normal(x)
    lam = 1e-3
    converged = False
    it = 0
    decrease = 0.0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is reported
        fixed = (x <= lower) & (g > 0)
        free = ~fixed
        Mf = M[np.ix_(free, free)]
        d = np.diag(Mf).copy()
        d = np.maximum(d, 1e-12 * max(float(d.max()), 1e-300))
        accepted = False
        while lam < 1e12:
            try:
                step = np.linalg.solve(Mf + lam * np.diag(d), -g[free])
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            trial = x.copy()
            trial[free] += step
            trial = np.maximum(trial, lower)
            ssr_t, M_t, g_t = normal(trial)
            if math.isfinite(ssr_t) and ssr_t < ssr:
                decrease = ssr - ssr_t
                x, ssr, M, g = trial, ssr_t, M_t, g_t
                lam = max(lam / 5.0, 1e-12)
                accepted = True
                break
            lam *= 5.0
        if not accepted or decrease <= 1e-9 * ssr + 1e-300:
            converged = True
            break
    p, X = unpack(x)
    return _Solution(p=p, X=X.copy(), ssr=ssr, M=M, cols=cols, iterations=it, converged=converged)


@dataclass(frozen=True)
class LawScore:
    """One damping law as fitted: criteria, fits and parameters.

    Attributes
    ----------
    law : tuple of str
        Its terms.
    aic, bic : float
        Information criteria with the effective sample count.
    fit_percent : float
        Mean fit of the training records simulated from their own start, percent.
    validation_fit_percent : float or None
        Mean fit of the validation records, percent.
    identified : bool
        Every term of the law has a 95 % interval that excludes 0.
    params : dict of str to float
        ``w0`` and the ``*_over_J`` values.
    """

    law: tuple[str, ...]
    aic: float
    bic: float
    fit_percent: float
    validation_fit_percent: float | None
    identified: bool
    params: dict[str, float]


@dataclass(frozen=True)
class RecordFit:
    """How the chosen law reproduces one record, simulated from its own start."""

    name: str
    samples: int
    periods: float
    theta0: float
    omega0: float
    start: str
    fit_percent: float
    rms: float  # rad


@dataclass
class _LawFit:
    law: tuple[DampingTerm, ...]
    sol: _Solution
    cov: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    records: list[RecordFit] = field(default_factory=list)
    validation: list[RecordFit] = field(default_factory=list)
    aic: float = math.nan
    bic: float = math.nan


class FrictionIdentifier:
    """Identify ``w0`` and the damping of a pendulum from free-swing records.

    Parameters
    ----------
    damping : "auto" or str or sequence of {"viscous", "coulomb", "quadratic"}
        ``"auto"`` compares every law and keeps the best (see *criterion*); a law
        (``"viscous,quadratic"`` or a sequence) forces it.
    criterion : {"bic", "aic", "validation"}
        How ``"auto"`` chooses among the identified laws: the smallest BIC or AIC on the
        training records, or the best mean held-out fit (needs validation records).
    J, mgl : float, optional
        Known inertia (kg·m²) and/or gravity torque (N·m): the physical ``J_``, ``mgl_``,
        ``Fv_``, ``Fc_``, ``Fq_`` are reported.  A free swing identifies ``w0² = mgl/J`` itself,
        so a given *mgl* only scales (and is checked against ``J w0²`` when both are given).
    model : PendulumModel, optional
        ``J`` and ``mgl`` of a generic pendulum (instead of *J*, *mgl*).
    plant : pendulab plant, optional
        A plant with ``Fv`` (and ``Fc``) parameters: its effective ``J`` and ``mgl`` at the
        pendulum coordinate *angle_state* (other states at rest, input 0) are used as known.
    angle_state : str
        The plant's pendulum angle state (its rate must be ``angle_state + "_dot"``).
    angle_unit : {"rad", "deg"}
        Unit of the angle (and velocity, per second) given to :meth:`fit`, :meth:`score`.
    angle_reference : {"upright", "down"}
        Zero of that angle: upright (the toolkit's) or the hanging position.
    segment_periods : float, optional
        Final fit: one segment per record (``None``) or segments of this many periods, each
        with its own initial state.
    min_periods : float
        Refuse a record with fewer oscillation periods (zero crossings of the hanging position).
    start_window : float
        Length of the start-state smoother (:func:`start_state`), in periods of ``w0``: the
        fit percent of a record is from the state estimated over its first samples.
    max_iter : int
        Levenberg-Marquardt iterations per law.

    Attributes
    ----------
    w0_, Fv_over_J_, Fc_over_J_, Fq_over_J_ : float
        The identified combinations (a term not in the chosen law is 0).
    law_ : tuple of str
        The chosen damping law.
    laws_ : list of LawScore
        Every law compared (one when forced).
    stderr_, interval_ : dict
        Standard errors and 95 % intervals by JSON key (``w0``, ``Fv_over_J``...).
    correlation_ : (list of str, numpy.ndarray)
        Names and correlation matrix of the chosen law's parameters.
    flags_ : list of str
        One line per problem: a term at its bound or with an interval wider than its value, a
        term left out as not identified, a possible local optimum, a poor record.
    records_, validation_ : list of RecordFit
        Each record simulated from its own start.
    fit_percent_, nrmse_ : float
        Mean over the training records (from their own start).
    J_, mgl_, Fv_, Fc_, Fq_ : float or None
        Physical values, when ``J`` or ``mgl`` is known.
    effective_samples_ : float
        The AR(1) effective number of independent samples behind the intervals.
    start_ : dict
        Start values: the zero-crossing frequency and the equation-error estimate.
    """

    flags_: list[str]
    records_: list[RecordFit]
    validation_: list[RecordFit]

    def __init__(self, *, damping: str | Sequence[str] = "auto",
                 criterion: Literal["bic", "aic", "validation"] = "bic",
                 J: float | None = None, mgl: float | None = None,
                 model: PendulumModel | None = None, plant: Any | None = None,
                 angle_state: str = "theta", angle_unit: AngleUnit = "rad",
                 angle_reference: AngleReference = "upright", segment_periods: float | None = None,
                 min_periods: float = 1.0, start_window: float = 0.25, max_iter: int = 60) -> None:
        self.damping = damping
        self.criterion = criterion
        self.J = J
        self.mgl = mgl
        self.model = model
        self.plant = plant
        self.angle_state = angle_state
        self.angle_unit = angle_unit
        self.angle_reference = angle_reference
        self.segment_periods = segment_periods
        self.min_periods = min_periods
        self.start_window = start_window
        self.max_iter = max_iter

    def __repr__(self) -> str:
        known = ""
        if self.plant is not None:
            known = f", plant={self.plant.kind!r}"
        elif self.model is not None:
            known = f", model={self.model!r}"
        else:
            known = "".join(f", {n}={v!r}" for n, v in (("J", self.J), ("mgl", self.mgl)) if v is not None)
        return (f"FrictionIdentifier(damping={self.damping!r}, criterion={self.criterion!r}{known}, "
                f"angle_unit={self.angle_unit!r}, angle_reference={self.angle_reference!r})")

    # -- options ---------------------------------------------------------------------------
    def _law_candidates(self) -> tuple[tuple[DampingTerm, ...], ...]:
        if isinstance(self.damping, str) and self.damping == "auto":
            return LAWS
        return (parse_law(self.damping),)

    def _known(self) -> tuple[float | None, float | None, str | None]:
        """(J, mgl, source) known from the options."""
        given = [n for n, v in (("J", self.J), ("mgl", self.mgl), ("model", self.model),
                                ("plant", self.plant)) if v is not None]
        if len(given) > 1 and not (set(given) <= {"J", "mgl"}):
            raise ParameterError(f"give J/mgl, model or plant, not {' and '.join(given)}")
        for name in ("J", "mgl"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise ParameterError(f"{name} must be a positive number, got {v}")
        if self.model is not None:
            return self.model.J, self.model.mgl, "model"
        if self.plant is not None:
            J, mgl = _plant_equivalent(self.plant, self.angle_state)
            return J, mgl, f"plant {self.plant.kind!r}"
        return self.J, self.mgl, "given" if given else None

    # -- fitting ---------------------------------------------------------------------------
    def fit(self, t: _Samples, theta: _Samples, *, omega: _Samples | None = None,
            names: Sequence[str] | None = None,
            validation: Sequence[tuple] = ()) -> FrictionIdentifier:
        """Identify from one record (arrays) or several (sequences of arrays).

        Parameters
        ----------
        t, theta : array_like or sequence of array_like
            Time stamps (s) and angles (``angle_unit`` from ``angle_reference``).
        omega : array_like or sequence, optional
            Measured angular velocity (``angle_unit`` per second).
        names : sequence of str, optional
            Record names for the report.
        validation : sequence of (t, theta) or (t, theta, omega)
            Held-out records, simulated from their own start.
        """
        many = isinstance(theta, list | tuple) and len(theta) > 0 and np.ndim(theta[0]) == 1
        ts, ths = (list(t), list(theta)) if many else ([t], [theta])
        if many and len(ts) != len(ths):
            raise ParameterError(f"t has {len(ts)} records but theta has {len(ths)}")
        oms = list(omega) if (many and omega is not None) else [omega] * len(ths)
        nm = list(names) if names is not None else [f"record {i + 1}" for i in range(len(ths))]
        recs = [self._record(a, b, c, n) for a, b, c, n in zip(ts, ths, oms, nm, strict=True)]
        val = [self._record(v[0], v[1], v[2] if len(v) > 2 else None, f"validation {i + 1}")
               for i, v in enumerate(validation)]
        return self.fit_records(recs, validation=val)

    def _record(self, t: npt.ArrayLike, theta: npt.ArrayLike, omega: npt.ArrayLike | None,
                name: str) -> SwingRecord:
        return SwingRecord.from_measured(t, theta, omega=omega, angle_unit=self.angle_unit,
                                         angle_reference=self.angle_reference, name=name)

    def fit_records(self, records: Sequence[SwingRecord],
                    validation: Sequence[SwingRecord] = ()) -> FrictionIdentifier:
        """Identify from :class:`SwingRecord` objects (already in the toolkit's convention).

        Raises
        ------
        DataError
            A record too short, measured from the wrong reference, or with too few swings.
        """
        if self.criterion not in ("bic", "aic", "validation"):
            raise ParameterError(f"criterion must be 'bic', 'aic' or 'validation', got {self.criterion!r}")
        if self.criterion == "validation" and not validation:
            raise ParameterError("criterion='validation' needs validation records")
        laws = self._law_candidates()
        J, mgl, source = self._known()
        recs = list(records)
        if not recs:
            raise ParameterError("no records to fit")
        swings = [self._check_record(r) for r in recs]
        vswings = [self._check_record(r, validation=True) for r in validation]
        w_all = np.concatenate([s.w0 for s in swings])
        w_all = w_all[np.isfinite(w_all)]
        if w_all.size == 0:
            raise DataError("no half swing between the noise and ±3 rad to estimate a frequency from")
        w0_zc = float(np.median(w_all))
        period = 2.0 * math.pi / w0_zc
        smooth = [_smoothed(r, period) for r in recs]
        p_ee = _equation_error(smooth, period, TERMS)
        ee_w0 = math.sqrt(p_ee[0]) if p_ee[0] > 0 else math.nan
        p0 = p_ee.copy()
        if not (math.isfinite(ee_w0) and abs(ee_w0 / w0_zc - 1.0) < 0.1):
            p0[0] = w0_zc**2  # the zero crossings guard against a wrong frequency
        hmax = _hmax(w0_zc)
        # stage 1: two-period segments (multiple shooting), every term
        starts, stops, seg_rec = _segments(recs, 2.0 * period)
        X1 = self._segment_states(recs, smooth, starts, seg_rec)
        prob1 = _Problem(recs, starts, stops, hmax)
        s1 = _levenberg_marquardt(prob1, p0, X1, [0, 1, 2, 3], self.max_iter)
        # stage 2: joined segments, every candidate law
        if self.segment_periods is None:
            keep = np.flatnonzero(np.r_[True, seg_rec[1:] != seg_rec[:-1]])
        else:
            if not (math.isfinite(self.segment_periods) and self.segment_periods >= 1.0):
                raise ParameterError(f"segment_periods must be >= 1, got {self.segment_periods}")
            keep = _merge(starts, seg_rec, recs, self.segment_periods * period)
        stops2 = np.r_[starts[keep][1:], 0]
        last = np.r_[seg_rec[keep][1:] != seg_rec[keep][:-1], True]
        rec_end = np.cumsum([r.t.size for r in recs])
        stops2[last] = rec_end[seg_rec[keep][last]]
        prob2 = _Problem(recs, starts[keep], stops2, hmax)
        full = _levenberg_marquardt(prob2, s1.p, s1.X[keep], [0, 1, 2, 3], self.max_iter)
        fits: list[_LawFit] = []
        for law in laws:
            cols = [0] + [1 + TERMS.index(x) for x in law]
            if len(law) == 3:
                sol = full
            else:
                p = np.zeros(4)
                p[cols] = full.p[cols]
                sol = _levenberg_marquardt(prob2, p, full.X, cols, self.max_iter)
            fits.append(_LawFit(law=law, sol=sol))
        # residual autocorrelation of the richest fit -> effective sample count
        ref = max(fits, key=lambda f: len(f.law))
        n_eff, rho = _effective_samples(prob2, ref.sol)
        self.effective_samples_ = n_eff
        self.residual_autocorrelation_ = rho
        window = self.start_window * period
        for f in fits:
            self._score_law(f, prob2, n_eff, recs, list(validation), window, swings, vswings)
        chosen, choice_flags = self._choose(fits)
        self._validation_recs = list(validation)
        self._set_results(chosen, fits, recs, w0_zc, J, mgl, source)
        self.flags_ = choice_flags + self.flags_
        self.start_ = {"w0_zero_crossings": w0_zc, "w0_equation_error": ee_w0,
                       "equation_error": {KEYS[k][0]: float(v) for k, v in
                                          zip(("w0",) + TERMS, [ee_w0, *p_ee[1:]], strict=True)},
                       "multiple_shooting_segments": int(starts.size),
                       "iterations": {law_name(f.law): f.sol.iterations for f in fits}}
        return self

    def _check_record(self, rec: SwingRecord, validation: bool = False) -> _Swing:
        check_min_samples(rec.t.size, 50, f"a free-swing fit ({rec.name})")
        centre = float(np.median(rec.theta))
        off = math.remainder(centre - math.pi, 2.0 * math.pi)
        other = "down" if rec.reference == "upright" else "upright"
        if abs(off) > 0.5 * math.pi:
            raise DataError(
                f"{rec.name}: the angle swings about {centre:.3g} rad in the toolkit's convention "
                f"(0 upright), near upright, not about the hanging position π: it is measured from "
                f"{'the hanging position' if rec.reference == 'upright' else 'upright'}; pass "
                f"angle_reference='{other}'")
        if abs(off) > 0.3:
            warnings.warn(f"{rec.name}: the angle swings about {centre:.3g} rad, {off:+.3g} rad from "
                          f"the hanging position π: an encoder offset biases the fit", DataWarning,
                          stacklevel=3)
        sw = _zero_crossings(rec)
        if sw.periods < self.min_periods:
            raise DataError(
                f"{rec.name}: decay too short: {sw.crossings.size} crossings of the hanging position "
                f"above the noise ({sw.periods:g} periods; need {self.min_periods:g}); record longer")
        return sw

    def _segment_states(self, recs: Sequence[SwingRecord],
                        smooth: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
                        starts: np.ndarray, seg_rec: np.ndarray) -> np.ndarray:
        """Initial (θ, θ̇) of each segment from the smoothed record or its velocity column."""
        X = np.empty((starts.size, 2))
        offs = np.r_[0, np.cumsum([r.t.size for r in recs])]
        for s, (i, r) in enumerate(zip(starts, seg_rec, strict=True)):
            rec = recs[r]
            tu, ths, oms = smooth[r]
            ti = rec.t[i - offs[r]]
            X[s, 0] = np.interp(ti, tu, ths)
            X[s, 1] = rec.omega[i - offs[r]] if rec.omega is not None else np.interp(ti, tu, oms)
        return X

    def _score_law(self, f: _LawFit, prob: _Problem, n_eff: float, recs: Sequence[SwingRecord],
                   val: Sequence[SwingRecord], window: float, swings: Sequence[_Swing],
                   vswings: Sequence[_Swing]) -> None:
        sol = f.sol
        k = len(sol.cols)
        P = k + 2 * prob.nseg
        s2 = sol.ssr / max(prob.n - P, 1)
        infl = prob.n / n_eff
        try:
            inv = np.linalg.inv(sol.M)
        except np.linalg.LinAlgError:
            inv = np.linalg.pinv(sol.M)
        f.cov = s2 * infl * inv[:k, :k]
        # criteria: Gaussian log-likelihood with the effective sample count
        loglik = n_eff * math.log(max(sol.ssr / prob.n, 1e-300))
        f.aic = loglik + 2.0 * P
        f.bic = loglik + P * math.log(n_eff)
        f.records = [_record_fit(r, sol.p, window, sw) for r, sw in zip(recs, swings, strict=True)]
        f.validation = [_record_fit(r, sol.p, window, sw) for r, sw in zip(val, vswings, strict=True)]

    def _terms_identified(self, f: _LawFit) -> bool:
        se = np.sqrt(np.maximum(np.diag(f.cov), 0.0))
        return all(f.sol.p[c] > 1.96 * se[i] and f.sol.p[c] > 0
                   for i, c in enumerate(f.sol.cols) if c > 0)

    def _choose(self, fits: list[_LawFit]) -> tuple[_LawFit, list[str]]:
        flags: list[str] = []
        if len(fits) == 1:
            return fits[0], flags
        ok = [f for f in fits if self._terms_identified(f)]
        pool = ok or fits
        if not ok:
            flags.append("no damping law has every term identified: the smallest "
                         f"{self.criterion.upper()} is reported")
        if self.criterion == "validation":
            best = max(_mean(g.validation) for g in pool)
            chosen = min((g for g in pool if _mean(g.validation) >= best - 0.05),
                         key=lambda g: (len(g.law), -_mean(g.validation)))
        else:
            chosen = min(pool, key=lambda g: g.bic if self.criterion == "bic" else g.aic)
        if self.criterion != "validation":
            def crit(g: _LawFit) -> float:
                return g.bic if self.criterion == "bic" else g.aic

            close = [g for g in ok if g is not chosen and crit(g) - crit(chosen) < 2.0]
            for g in close:
                flags.append(f"{law_name(g.law)} explains these records about as well as "
                             f"{law_name(chosen.law)} (Δ{self.criterion.upper()} "
                             f"{crit(g) - crit(chosen):.1f}): they cannot tell these laws apart; "
                             f"records over a wider range of amplitudes would")
        if any(f.validation for f in fits) and self.criterion != "validation":
            vbest = max(pool, key=lambda g: _mean(g.validation))
            if _mean(vbest.validation) > _mean(chosen.validation) + 1.0:
                flags.append(f"the held-out records favour {law_name(vbest.law)} "
                             f"({_mean(vbest.validation):.2f} % vs {_mean(chosen.validation):.2f} %)")
        richest = max(fits, key=lambda g: len(g.law))
        se = np.sqrt(np.maximum(np.diag(richest.cov), 0.0))
        for i, c in enumerate(richest.sol.cols):
            term = TERMS[c - 1] if c > 0 else None
            if term is None or term in chosen.law:
                continue
            key, unit, _ = KEYS[term]
            v = float(richest.sol.p[c])
            if v <= 0.0:
                flags.append(f"{key} not identified by these records: at its bound 0 in "
                             f"{law_name(richest.law)} (95 % upper limit {1.96 * se[i]:.3g} {unit}); "
                             f"reported as 0")
            elif v <= 1.96 * se[i]:
                flags.append(f"{key} not identified by these records: {v:.3g} ± {1.96 * se[i]:.3g} "
                             f"{unit} (95 %) in {law_name(richest.law)}; reported as 0")
        return chosen, flags

    def _set_results(self, f: _LawFit, fits: Sequence[_LawFit], recs: Sequence[SwingRecord], w0_zc: float,
                     J: float | None, mgl: float | None, source: str | None) -> None:
        p = f.sol.p
        w0 = math.sqrt(p[0])
        self.law_ = f.law
        self.w0_ = w0
        self.Fv_over_J_, self.Fc_over_J_, self.Fq_over_J_ = (float(v) for v in p[1:])
        # parameters in JSON terms: w0 (not w2) and the law's terms
        names = ["w0"] + [KEYS[TERMS[c - 1]][0] for c in f.sol.cols[1:]]
        jac = np.eye(len(f.sol.cols))
        jac[0, 0] = 1.0 / (2.0 * w0)  # d w0 / d w2
        cov = jac @ f.cov @ jac.T
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
        vals = [w0] + [float(p[c]) for c in f.sol.cols[1:]]
        self.stderr_ = dict(zip(names, se.tolist(), strict=True))
        self.interval_ = {n: (v - 1.96 * s, v + 1.96 * s) for n, v, s in zip(names, vals, se, strict=True)}
        d = np.where(se > 0, se, 1.0)
        self.correlation_ = (names, cov / np.outer(d, d))
        self._cov = cov
        self._names = names
        self.flags_ = []
        units = {KEYS[k][0]: KEYS[k][1] for k in KEYS}
        for n, v, s in zip(names, vals, se, strict=True):
            if n == "w0":
                continue
            if v <= 0.0:
                self.flags_.append(f"{n} at its bound 0: not identified by these records "
                                   f"(95 % upper limit {1.96 * s:.3g} {units[n]})")
            elif 1.96 * s > v:
                self.flags_.append(f"{n} = {v:.3g} ± {1.96 * s:.3g} {units[n]} (95 %): the interval "
                                   f"is wider than the value")
        if abs(w0 / w0_zc - 1.0) > 0.05:
            self.flags_.append(f"w0 = {w0:.4g} rad/s differs from the zero-crossing estimate "
                               f"{w0_zc:.4g} rad/s by {100 * (w0 / w0_zc - 1):+.1f} %: possibly a local "
                               f"optimum or a record that is not a free swing")
        if not f.sol.converged:
            self.flags_.append(f"the fit stopped after {f.sol.iterations} iterations without converging")
        for r in f.records + f.validation:
            if r.fit_percent < 80.0:
                self.flags_.append(f"{r.name}: fit {r.fit_percent:.1f} % from its own start: the model "
                                   f"does not reproduce this record")
        self.laws_ = [LawScore(law=g.law, aic=g.aic, bic=g.bic, fit_percent=_mean(g.records),
                               validation_fit_percent=_mean(g.validation) if g.validation else None,
                               identified=self._terms_identified(g),
                               params=_params(g.sol.p)) for g in fits]
        self.records_ = f.records
        self.validation_ = f.validation
        self.fit_percent_ = _mean(f.records)
        self.nrmse_ = 1.0 - self.fit_percent_ / 100.0
        self._records = recs
        self._fit = f
        # physical values
        self.J_ = self.mgl_ = self.Fv_ = self.Fc_ = self.Fq_ = None
        self.physical_source_ = source
        self.physical_stderr_: dict[str, float] = {}
        if J is None and mgl is None:
            return
        w2 = float(p[0])
        Jv = float(J) if J is not None else float(mgl) / w2  # type: ignore[arg-type]
        self.J_ = Jv
        self.mgl_ = Jv * w2
        self.Fv_, self.Fc_, self.Fq_ = (Jv * float(v) for v in p[1:])
        # standard errors by linear propagation (J = mgl / w2 when only mgl is known)
        where = {c: i for i, c in enumerate(f.sol.cols)}
        for name, col in (("J", None), ("mgl", 0), ("Fv", 1), ("Fc", 2), ("Fq", 3)):
            g = np.zeros(len(f.sol.cols))
            if J is not None:  # X = J p[col], J exact
                if col is not None and col in where:
                    g[where[col]] = Jv
            elif name == "J":
                g[0] = -Jv / w2
            elif name != "mgl":  # X = mgl p[col] / w2
                g[0] = -Jv * float(p[col]) / w2  # type: ignore[index]
                if col in where:
                    g[where[col]] += Jv
            self.physical_stderr_[name] = float(math.sqrt(max(g @ f.cov @ g, 0.0)))
        if J is not None and mgl is not None:
            s = self.physical_stderr_["mgl"]
            if abs(self.mgl_ - mgl) > max(3.0 * s, 0.02 * mgl):
                self.flags_.append(f"the given mgl = {mgl:.4g} N·m disagrees with J w0² = "
                                   f"{self.mgl_:.4g} N·m from the records: check J or mgl")

    # -- using the result ------------------------------------------------------------------
    def predict(self, t: npt.ArrayLike, *, theta0: float, omega0: float = 0.0) -> np.ndarray:
        """Simulated angle at the time stamps *t* (s) from ``(theta0, omega0)`` at ``t[0]``,
        all in ``angle_unit`` from ``angle_reference`` (velocity per second)."""
        th0 = math.radians(theta0) if self.angle_unit == "deg" else theta0
        om0 = math.radians(omega0) if self.angle_unit == "deg" else omega0
        if self.angle_reference == "down":
            th0 += math.pi
        th, _ = simulate_swing(t, theta0=th0, omega0=om0, w0=self.w0_, Fv_over_J=self.Fv_over_J_,
                               Fc_over_J=self.Fc_over_J_, Fq_over_J=self.Fq_over_J_)
        if self.angle_reference == "down":
            th = th - math.pi
        return np.rad2deg(th) if self.angle_unit == "deg" else th

    def score(self, t: npt.ArrayLike, theta: npt.ArrayLike, omega: npt.ArrayLike | None = None) -> float:
        """Fit percent of a record (``angle_unit`` from ``angle_reference``) simulated from the
        state it starts in (see :meth:`SwingRecord.start_state`)."""
        rec = self._record(t, theta, omega, "scored record")
        sw = _zero_crossings(rec)
        return _record_fit(rec, self._params_vector(), self.start_window * 2 * math.pi / self.w0_,
                           sw).fit_percent

    def _params_vector(self) -> np.ndarray:
        return np.array([self.w0_**2, self.Fv_over_J_, self.Fc_over_J_, self.Fq_over_J_])

    def results(self) -> dict:
        """Everything identified, as plain data (the ``identify friction --json`` report)."""
        out: dict[str, Any] = {
            "w0": self.w0_, "Fv_over_J": self.Fv_over_J_, "Fc_over_J": self.Fc_over_J_,
            "Fq_over_J": self.Fq_over_J_,
            "units": {v[0]: v[1] for v in KEYS.values()},
            "damping": {"law": law_name(self.law_), "terms": list(self.law_),
                        "criterion": self.criterion if len(self.laws_) > 1 else "forced"},
            "laws": [{"law": law_name(s.law), "aic": s.aic, "bic": s.bic,
                      "delta_bic": s.bic - min(x.bic for x in self.laws_),
                      "fit_percent": s.fit_percent, "validation_fit_percent": s.validation_fit_percent,
                      "identified": s.identified, **s.params} for s in self.laws_],
            "stderr": self.stderr_,
            "intervals": {k: list(v) for k, v in self.interval_.items()},
            "correlation": {"names": self.correlation_[0], "matrix": self.correlation_[1].tolist()},
            "flags": list(self.flags_),
            "fit_percent": self.fit_percent_,
            "records": [_record_dict(r) for r in self.records_],
            "validation": [_record_dict(r) for r in self.validation_],
            "effective_samples": self.effective_samples_,
            "residual_autocorrelation": self.residual_autocorrelation_,
            "start": self.start_,
        }
        if self.J_ is not None:
            out.update({"J": self.J_, "mgl": self.mgl_, "Fv": self.Fv_, "Fc": self.Fc_, "Fq": self.Fq_,
                        "physical": {"source": self.physical_source_, "units": _PHYS_UNITS,
                                     "stderr": self.physical_stderr_}})
        return out

    def plot_record(self, i: int = 0, *, validation: bool = False, axes: Any = None) -> Figure:
        """Measured vs fitted angle of record *i* (simulated from its own start) and the
        residual, in the record's unit; returns the Figure.

        Parameters
        ----------
        i : int
            Record index (training records, or validation records with *validation*).
        axes : (Axes, Axes), optional
            Where to draw (angle, residual); a new Figure otherwise.
        """
        recs = self._validation_recs if validation else self._records
        fits = self.validation_ if validation else self.records_
        rec, fr = recs[i], fits[i]
        if axes is None:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(8, 5), layout="constrained")
            ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1])
        else:
            ax1, ax2 = axes
            fig = ax1.figure
        sim, _ = simulate_swing(rec.t, theta0=fr.theta0, omega0=fr.omega0, w0=self.w0_,
                                Fv_over_J=self.Fv_over_J_, Fc_over_J=self.Fc_over_J_,
                                Fq_over_J=self.Fq_over_J_)
        unit = "deg" if rec.unit == "deg" else "rad"
        ref = "from hanging" if rec.reference == "down" else "from upright"
        t = rec.t - rec.t[0]
        ax1.plot(t, rec.to_measured(rec.theta), lw=0.8, color="0.4", label="measured")
        ax1.plot(t, rec.to_measured(sim), lw=0.8, label=f"{law_name(self.law_)} from the record's start")
        ax1.set_ylabel(f"angle ({unit}, {ref})")
        ax1.set_title(f"{rec.name}: fit {fr.fit_percent:.2f} %")
        ax1.legend(loc="upper right", fontsize="small")
        scale = math.degrees(1.0) if rec.unit == "deg" else 1.0
        ax2.plot(t, scale * (rec.theta - sim), lw=0.6)
        ax2.set_ylabel(f"residual ({unit})")
        ax2.set_xlabel("t (s)")
        return fig


def _segments(recs: Sequence[SwingRecord], length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cut every record into segments of about *length* seconds (at least 20 samples; a short
    tail joins the previous segment): ``(starts, stops, record index)`` in concatenated indices."""
    starts, stops, which = [], [], []
    off = 0
    for r, rec in enumerate(recs):
        n = rec.t.size
        edges = [0]
        while True:
            nxt = int(np.searchsorted(rec.t, rec.t[edges[-1]] + length))
            nxt = max(nxt, edges[-1] + 20)
            if nxt >= n or rec.t[-1] - rec.t[min(nxt, n - 1)] < 0.5 * length or n - nxt < 20:
                break
            edges.append(nxt)
        edges.append(n)
        for a, b in itertools.pairwise(edges):
            starts.append(off + a)
            stops.append(off + b)
            which.append(r)
        off += n
    return np.array(starts), np.array(stops), np.array(which)


def _merge(starts: np.ndarray, seg_rec: np.ndarray, recs: Sequence[SwingRecord], length: float) -> np.ndarray:
    """Indices of the stage-1 segments that start a stage-2 segment of about *length* s."""
    t = np.concatenate([r.t for r in recs])
    keep = []
    last_t = -math.inf
    last_r = -1
    for i, (s, r) in enumerate(zip(starts, seg_rec, strict=True)):
        if r != last_r or t[s] - last_t >= 0.999 * length:
            keep.append(i)
            last_t, last_r = t[s], r
    return np.array(keep)


def _effective_samples(prob: _Problem, sol: _Solution) -> tuple[float, float]:
    """AR(1) effective sample count ``N (1 − ρ)/(1 + ρ)`` from the lag-1 autocorrelation ρ of
    the residuals within segments."""
    r = prob.simulate(sol.p, sol.X) - prob.y
    same = np.ones(r.size - 1, dtype=bool)
    same[prob.starts[1:] - 1] = False
    num = float(np.sum(r[:-1][same] * r[1:][same]))
    den = float(np.sum(r * r))
    rho = min(max(num / den if den > 0 else 0.0, 0.0), 0.999)
    return max(prob.n * (1.0 - rho) / (1.0 + rho), 10.0), rho


def start_state(rec: SwingRecord, p: np.ndarray, window: float) -> tuple[float, float, str]:
    """``(θ0, θ̇0, how)``: the state *rec* starts in, estimated from its own first samples.

    A least-squares smoother over the first *window* seconds: only ``(θ0, θ̇0)`` are adjusted,
    the dynamics ``p = (w2, a, c, q)`` held fixed (Gauss-Newton from the cubic start of
    :meth:`SwingRecord.start_state`, or the velocity column).  Over a quarter period of a
    4096-count encoder record this is within ~1e-4 rad and ~1e-3 rad/s of the true state,
    where an end-point derivative is off by ~0.1 rad/s.
    """
    from . import _swing

    th0, om0, how = rec.start_state(0.3 * window)
    n = min(max(int(np.searchsorted(rec.t, rec.t[0] + window, side="right")), 10), rec.t.size)
    x = np.array([[th0, om0]])
    args = (rec.t, rec.theta, np.array([0]), np.array([n]))
    hmax = _hmax(math.sqrt(p[0]))
    A, b, ssr = np.empty((1, 6, 6)), np.empty((1, 6)), np.empty(1)
    _swing.normal_equations(*args, x, p, hmax, A, b, ssr)
    for _ in range(8):
        try:
            step = np.linalg.solve(A[0, 4:, 4:], -b[0, 4:])
        except np.linalg.LinAlgError:
            break
        trial = x + step
        A_t, b_t, ssr_t = np.empty((1, 6, 6)), np.empty((1, 6)), np.empty(1)
        _swing.normal_equations(*args, trial, p, hmax, A_t, b_t, ssr_t)
        if not ssr_t[0] < ssr[0]:
            break
        done = ssr[0] - ssr_t[0] <= 1e-10 * ssr[0]
        x, A, b, ssr = trial, A_t, b_t, ssr_t
        if done:
            break
    src = "velocity column" if rec.omega is not None else "cubic"
    return (float(x[0, 0]), float(x[0, 1]),
            f"least squares over the first {n} samples ({window:.3g} s) with the model, from the {src}")


def _record_fit(rec: SwingRecord, p: np.ndarray, window: float, sw: _Swing) -> RecordFit:
    from . import _swing

    th0, om0, how = start_state(rec, p, window)
    th = np.empty(rec.t.size)
    om = np.empty(rec.t.size)
    _swing.simulate(rec.t, np.array([0]), np.array([rec.t.size]), np.array([[th0, om0]]), p,
                    _hmax(math.sqrt(p[0])), th, om)
    return RecordFit(name=rec.name, samples=int(rec.t.size), periods=sw.periods, theta0=th0,
                     omega0=om0, start=how, fit_percent=fit_percent(rec.theta, th),
                     rms=float(np.sqrt(np.mean((rec.theta - th) ** 2))))


def _record_dict(r: RecordFit) -> dict:
    return {"file": r.name, "fit_percent": r.fit_percent, "samples": r.samples, "periods": r.periods,
            "rms_residual": r.rms, "start": {"theta": r.theta0, "omega": r.omega0, "from": r.start}}


def _mean(fits: Sequence[RecordFit]) -> float:
    return float(np.mean([r.fit_percent for r in fits])) if fits else math.nan


def _params(p: np.ndarray) -> dict[str, float]:
    return {"w0": math.sqrt(p[0]), "Fv_over_J": float(p[1]), "Fc_over_J": float(p[2]),
            "Fq_over_J": float(p[3])}


def _plant_equivalent(plant: Any, angle_state: str) -> tuple[float, float]:
    """Effective ``(J, mgl)`` of a plant's pendulum coordinate: ``θ̈ = (mgl sin θ − Fv θ̇)/J``
    read from its dynamics at rest (other states 0, input 0); warns when the pendulum's
    acceleration also depends on another state (a coupling the free-swing model leaves out)."""
    gen = plant.generated
    if "Fv" not in gen.PARAMS:
        raise ParameterError(f"plant {plant.kind!r} has no Fv parameter: it has no pendulum damping")
    if angle_state not in gen.STATES:
        raise ParameterError(f"plant {plant.kind!r} has no state {angle_state!r} "
                             f"(states: {', '.join(gen.STATES)})")
    rate = angle_state + "_dot"
    if rate not in gen.STATES:
        raise ParameterError(f"plant {plant.kind!r} has no state {rate!r}")
    i_th, i_om = gen.STATES.index(angle_state), gen.STATES.index(rate)
    par = plant.param_vector
    u = np.zeros(len(gen.INPUTS))

    def acc(theta: float, omega: float, fv: float) -> float:
        x = np.zeros(len(gen.STATES))
        x[i_th], x[i_om] = theta, omega
        q = par.copy()
        q[gen.PARAMS.index("Fv")] = fv
        if "Fc" in gen.PARAMS:
            q[gen.PARAMS.index("Fc")] = 0.0
        return float(gen.rhs(x, u, q)[i_om])

    J = 1.0 / (acc(math.pi, 1.0, 0.0) - acc(math.pi, 1.0, 1.0))
    mgl = J * acc(math.pi / 2.0, 0.0, 0.0)
    if not (J > 0 and mgl > 0):
        raise ParameterError(f"plant {plant.kind!r}: no pendulum at {angle_state!r} "
                             f"(effective J = {J:g}, mgl = {mgl:g})")
    x = np.zeros(len(gen.STATES))
    x[i_th] = math.pi
    A, _ = plant.jacobians(x, u)
    others = [gen.STATES[j] for j in range(len(gen.STATES))
              if j not in (i_th, i_om) and abs(A[i_om, j]) > 1e-9 * abs(A[i_om, i_th])]
    if others:
        warnings.warn(f"plant {plant.kind!r}: the pendulum's acceleration also depends on "
                      f"{', '.join(others)} (e.g. a motor's back-EMF brake); the free-swing model "
                      f"leaves that out, so the damping identified is all the pendulum feels",
                      DataWarning, stacklevel=3)
    return J, mgl


