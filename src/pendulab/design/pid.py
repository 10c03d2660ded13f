"""PID design: analytic (Phillips & Harbor), frequency-domain auto-tuning, time-domain tuning.

The controller is the parallel form with a first-order derivative filter

.. math::

    C(s) = K_p + \\frac{K_i}{s} + \\frac{K_d\\,s}{T_f\\,s + 1}

(``Tf = 0`` is the ideal derivative), in a unity negative-feedback loop with the plant
:math:`G(s)`: closed-loop characteristic polynomial
:math:`d_C(s)\\,d_G(s) + n_C(s)\\,n_G(s)`, reference-to-output :math:`CG/(1+CG)`.

Three designs:

* :func:`pid_analytic` — Phillips & Harbor's analytic method. From the specs (overshoot,
  settling time) the dominant pole :math:`s_1 = |s_1|\\angle\\beta` is fixed; the loop must
  satisfy :math:`C(s_1)G(s_1) = -1`, two real equations linear in
  :math:`(K_p, K_i, K_d)`, solved with one gain fixed (``Ki`` for PID; ``Kd = 0`` for PI,
  ``Ki = 0`` for PD). With :math:`G(s_1) = |G|\\angle\\psi` and ``Tf = 0`` this is

  .. math::

      K_p = \\frac{-\\sin(\\beta+\\psi)}{|G|\\sin\\beta} - \\frac{2K_i\\cos\\beta}{|s_1|},\\qquad
      K_d = \\frac{\\sin\\psi}{|s_1|\\,|G|\\sin\\beta} + \\frac{K_i}{|s_1|^2}.

  The method is applied to the *plant* :math:`G(s_1)`, not to a closed loop. It places a
  closed-loop pole exactly at :math:`s_1`; the other poles are wherever they land, so the
  result reports them and whether the loop is stable.
* :func:`pid_tune` — like MATLAB ``pidtune``: a target phase margin (default 60°) at a
  crossover :math:`\\omega_c` either given or chosen by balancing speed against robustness:
  of all the designs with the target margin (crossovers over a window, Ti/Td ratios), the one
  whose reference step settles fastest, ties broken by load-disturbance rejection; only
  stabilizing designs (checked on the closed-loop poles) are returned.
* :func:`pid_spec` — numerical tuning (Nelder–Mead) to an overshoot and settling time,
  reporting whether the specs were met on the exact step response.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal, cast

import numpy as np

from ..analysis._lti import make_tf, pole_is_stable
from ..analysis.margins import Margins, loop_polynomials, stability_margins
from ..analysis.specs import spec_from_overshoot_settling
from ..analysis.stepinfo import StepInfo, stepinfo
from ..errors import DesignError, ParameterError

if TYPE_CHECKING:
    import control

    from ..controllers import PID

__all__ = [
    "PIDGains",
    "PIDDesign",
    "ControllerType",
    "phillips_harbor",
    "pid_analytic",
    "pid_tune",
    "pid_spec",
    "closed_loop_poles",
]

ControllerType = Literal["PI", "PD", "PID"]


def _check_type(kind: str) -> ControllerType:
    k = str(kind).upper()
    if k not in ("PI", "PD", "PID"):
        from ..errors import unknown

        raise unknown("controller type", kind, ["PI", "PD", "PID"])
    return cast(ControllerType, k)


@dataclass(frozen=True)
class PIDGains:
    """Parallel PID gains ``C = Kp + Ki/s + Kd s/(Tf s + 1)``.

    Attributes
    ----------
    Kp : float
        Proportional gain (input units per output unit).
    Ki : float
        Integral gain, 1/s.
    Kd : float
        Derivative gain, s.
    Tf : float
        Derivative filter time constant, s (0 = ideal derivative).
    """

    Kp: float
    Ki: float = 0.0
    Kd: float = 0.0
    Tf: float = 0.0

    def __post_init__(self) -> None:
        for name in ("Kp", "Ki", "Kd", "Tf"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ParameterError(f"{name} must be finite, got {v}")
        if self.Tf < 0:
            raise ParameterError(f"Tf (derivative filter time constant) must be >= 0, got {self.Tf}")

    def polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerator and denominator of :math:`C(s)` (descending powers of s)."""
        Kp, Ki, Kd, Tf = self.Kp, self.Ki, self.Kd, self.Tf
        if Ki != 0.0:
            # (Kp s (Tf s+1) + Ki (Tf s+1) + Kd s^2) / (s (Tf s+1))
            num = np.array([Kp * Tf + Kd, Kp + Ki * Tf, Ki])
            den = np.array([Tf, 1.0, 0.0])
        else:
            num = np.array([Kp * Tf + Kd, Kp])
            den = np.array([Tf, 1.0])
        den = np.trim_zeros(den, "f")
        num = np.trim_zeros(num, "f")
        return (num if num.size else np.zeros(1)), den

    def __call__(self, s: complex) -> complex:
        """Evaluate :math:`C(s)`."""
        return self.Kp + self.Ki / s + self.Kd * s / (self.Tf * s + 1.0)

    def transfer_function(self) -> control.TransferFunction:
        """:math:`C(s)` as ``control.TransferFunction`` (improper when ``Tf = 0, Kd != 0``)."""
        import control

        num, den = self.polynomials()
        return control.tf(num, den)

    def as_dict(self) -> dict[str, float]:
        """``{"Kp": ..., "Ki": ..., "Kd": ..., "Tf": ...}``."""
        return {"Kp": self.Kp, "Ki": self.Ki, "Kd": self.Kd, "Tf": self.Tf}


@dataclass(frozen=True, eq=False)
class PIDDesign:
    """Result of a PID design.

    Attributes
    ----------
    gains : PIDGains
    method : str
        ``"pid-analytic"``, ``"pid-tune"`` or ``"pid-spec"``.
    closed_loop_poles : ndarray
        Roots of :math:`d_C d_G + n_C n_G`.
    stable : bool
    stepinfo : StepInfo or None
        Closed-loop reference step (None if unstable).
    margins : Margins or None
        Of the loop :math:`CG`.
    spec_met : bool or None
        Whether overshoot and settling specs hold on the exact response (when given).
    s1 : complex or None
        Target dominant pole (analytic design).
    crossover : float or None
        Design crossover frequency, rad/s (pid-tune).
    message : str
        One-line summary.
    """

    gains: PIDGains
    method: str
    closed_loop_poles: np.ndarray
    stable: bool
    stepinfo: StepInfo | None = None
    margins: Margins | None = None
    spec_met: bool | None = None
    s1: complex | None = None
    crossover: float | None = None
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    output: str | int | None = None

    def controller(self, dt: float, *, output: str | int | None = None, setpoint: float = 0.0,
                   umin: float = -math.inf, umax: float = math.inf, wrap: bool = False) -> PID:
        """The runtime PID (:class:`pendulab.controllers.PID`) with these gains, on the error
        ``setpoint - y[output]`` (the unity-feedback loop the design assumed).

        Parameters
        ----------
        dt : float
            Control period, s (forward Euler for I, backward Euler for the filtered D).
        output : str or int, optional
            The measured state the PID acts on; default the output the design was made for.
        setpoint, umin, umax, wrap
            As :class:`pendulab.controllers.PID`.
        """
        from ..controllers import PID

        out = self.output if output is None else output
        if out is None:
            raise DesignError("output: name the measured state the PID acts on, e.g. "
                              "controller(dt=0.001, output='theta')")
        g = self.gains
        return PID(Kp=g.Kp, Ki=g.Ki, Kd=g.Kd, Tf=g.Tf, dt=dt, output=out, setpoint=setpoint,
                   umin=umin, umax=umax, wrap=wrap)


def _plant_polys(plant: Any) -> tuple[np.ndarray, np.ndarray]:
    num, den = loop_polynomials(plant)
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    if num.size == 0:
        raise DesignError("the plant transfer function is zero; nothing to control")
    return num, den


def _padd(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n = max(a.size, b.size)
    return np.pad(a, (n - a.size, 0)) + np.pad(b, (n - b.size, 0))


def closed_loop_poles(gains: PIDGains, plant: Any) -> np.ndarray:
    """Roots of the unity-feedback characteristic polynomial :math:`d_C d_G + n_C n_G`."""
    ng, dg = _plant_polys(plant)
    nc, dc = gains.polynomials()
    char = np.trim_zeros(_padd(np.convolve(dc, dg), np.convolve(nc, ng)), "f")
    if char.size == 0:
        raise DesignError("the closed-loop characteristic polynomial is identically zero")
    return np.roots(char)


def _closed_loop_tf(gains: PIDGains, ng: np.ndarray, dg: np.ndarray) -> control.TransferFunction:
    nc, dc = gains.polynomials()
    num = np.convolve(nc, ng)
    den = _padd(np.convolve(dc, dg), num)
    return make_tf(num, den)


def _loop_tf(gains: PIDGains, ng: np.ndarray, dg: np.ndarray) -> control.TransferFunction:
    nc, dc = gains.polynomials()
    return make_tf(np.convolve(nc, ng), np.convolve(dc, dg))


def _evaluate(
    gains: PIDGains,
    plant: Any,
    method: str,
    *,
    overshoot: float | None = None,
    settling: float | None = None,
    band: float = 0.02,
    s1: complex | None = None,
    crossover: float | None = None,
    message: str = "",
    analyze: bool = True,
) -> PIDDesign:
    ng, dg = _plant_polys(plant)
    poles = closed_loop_poles(gains, plant)
    stable = bool(all(pole_is_stable(complex(p), 0.0) for p in poles))
    info = None
    margins = None
    met = None
    if not analyze:
        return PIDDesign(gains=gains, method=method, closed_loop_poles=poles, stable=stable,
                         s1=s1, crossover=crossover, message=message)
    if stable:
        try:
            info = stepinfo(_closed_loop_tf(gains, ng, dg), settling_threshold=band)
        except (DesignError, ParameterError):
            info = None
    try:
        L = _loop_tf(gains, ng, dg)
        margins = stability_margins(L)
    except (DesignError, ParameterError):
        margins = None
    if overshoot is not None and settling is not None:
        met = bool(
            info is not None
            and info.Overshoot is not None
            and info.SettlingTime is not None
            and info.Overshoot <= overshoot * 1.001 + 1e-9
            and info.SettlingTime <= settling * 1.001
        )
    return PIDDesign(
        gains=gains, method=method, closed_loop_poles=poles, stable=stable, stepinfo=info,
        margins=margins, spec_met=met, s1=s1, crossover=crossover, message=message,
    )


def _plant_at(plant: Any, s: complex) -> complex:
    ng, dg = _plant_polys(plant)
    d = np.polyval(dg, s)
    if d == 0:
        raise DesignError(f"the plant has a pole at s1 = {s}; the analytic method needs G(s1) finite")
    return complex(np.polyval(ng, s) / d)


def phillips_harbor(G_s1: complex, s1: complex, *, Ki: float = 0.0) -> tuple[float, float]:
    """Phillips & Harbor's closed-form ``(Kp, Kd)`` for a fixed ``Ki`` (ideal derivative).

    .. math::

        K_p = \\frac{-\\sin(\\beta+\\psi)}{|G|\\sin\\beta} - \\frac{2K_i\\cos\\beta}{|s_1|},\\qquad
        K_d = \\frac{\\sin\\psi}{|s_1|\\,|G|\\sin\\beta} + \\frac{K_i}{|s_1|^2}

    with :math:`s_1 = |s_1|e^{j\\beta}`, :math:`G(s_1) = |G|e^{j\\psi}` (angles in radians).

    Parameters
    ----------
    G_s1 : complex
        Plant value at the desired pole.
    s1 : complex
        Desired closed-loop pole (not on the real axis).
    Ki : float
        The fixed integral gain, 1/s.
    """
    beta = cmath.phase(s1)
    psi = cmath.phase(G_s1)
    if abs(math.sin(beta)) < 1e-12:
        raise DesignError("s1 is on the real axis; the analytic PID method needs complex s1")
    mag_s, mag_g = abs(s1), abs(G_s1)
    Kp = -math.sin(beta + psi) / (mag_g * math.sin(beta)) - 2 * Ki * math.cos(beta) / mag_s
    Kd = math.sin(psi) / (mag_s * mag_g * math.sin(beta)) + Ki / mag_s**2
    return Kp, Kd


def pid_analytic(
    plant: Any,
    *,
    overshoot: float,
    settling: float,
    kind: ControllerType = "PID",
    Ki: float | None = None,
    Tf: float = 0.0,
    band: float = 0.02,
    analyze: bool = True,
) -> PIDDesign:
    """Analytic design placing a closed-loop pole at the dominant pole of the specs.

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace (SISO) or (num, den)
        The plant :math:`G(s)`.
    overshoot : float
        Percent overshoot of the desired second-order dynamics (ζ from it, exact formula).
    settling : float
        Settling time, s (:math:`\\omega_n = 4/(\\zeta t_s)` for the 2 % band, 3/(ζ t_s) for 5 %).
    kind : {"PID", "PI", "PD"}
        ``PID`` needs *Ki* (the fixed gain); ``PI`` sets ``Kd = 0``; ``PD`` sets ``Ki = 0``.
    Ki : float, optional
        The fixed integral gain for ``PID``, 1/s.
    Tf : float
        Derivative filter, s; the pole at :math:`s_1` is exact for any ``Tf`` because
        :math:`C(s_1)` stays linear in the gains.
    band : float
        Settling band for ωn (0.02 or 0.05).
    analyze : bool
        Also compute the closed-loop step characteristics and margins (False: gains and
        closed-loop poles only).

    Raises
    ------
    DesignError
        PID without *Ki*, a plant pole at :math:`s_1`, or a singular gain system.
    """
    kind = _check_type(kind)
    spec = spec_from_overshoot_settling(overshoot=overshoot, settling=settling, band=band)
    s1 = spec.s1
    G1 = _plant_at(plant, s1)
    if G1 == 0:
        raise DesignError(f"the plant has a zero at s1 = {s1:.6g}; no gain can place a pole there")
    X = -1.0 / G1  # required C(s1)
    cols = {"Kp": 1.0 + 0j, "Ki": 1.0 / s1, "Kd": s1 / (Tf * s1 + 1.0)}
    if kind == "PID":
        if Ki is None:
            raise DesignError(
                "the analytic PID method has two equations for three gains: fix Ki "
                "(e.g. --fix-ki -0.1), or use --type PI / PD"
            )
        fixed = {"Ki": float(Ki)}
        unknowns = ("Kp", "Kd")
    elif kind == "PI":
        fixed = {"Kd": 0.0}
        unknowns = ("Kp", "Ki")
    else:
        fixed = {"Ki": 0.0}
        unknowns = ("Kp", "Kd")
    rhs = X - sum(cols[k] * v for k, v in fixed.items())
    M = np.array([[cols[u].real for u in unknowns], [cols[u].imag for u in unknowns]])
    if abs(np.linalg.det(M)) < 1e-14 * max(1.0, np.abs(M).max() ** 2):
        raise DesignError(f"the gain equations are singular at s1 = {s1:.6g}")
    sol = np.linalg.solve(M, np.array([rhs.real, rhs.imag]))
    values = dict(fixed)
    values.update(dict(zip(unknowns, sol.tolist(), strict=True)))
    gains = PIDGains(Kp=values["Kp"], Ki=values.get("Ki", 0.0), Kd=values.get("Kd", 0.0), Tf=Tf)
    d = _evaluate(gains, plant, "pid-analytic", overshoot=overshoot, settling=settling,
                  band=band, s1=s1, analyze=analyze)
    msg = (
        f"pole placed at s1 = {s1.real:.6g}{s1.imag:+.6g}j (zeta={spec.zeta:.4f}, "
        f"wn={spec.wn:.4f} rad/s); closed loop {'stable' if d.stable else 'UNSTABLE'}"
    )
    if d.spec_met is False and d.stable:
        msg += "; other closed-loop poles/zeros keep the response from meeting the specs"
    return replace(d, message=msg)


# ---------------------------------------------------------------------------- pid-tune
#: Ti/Td ratios the tuner tries when none is given (Ziegler–Nichols' 4 among them)
_TI_TD_RATIOS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0, 100.0)
#: crossover window, relative to the reference frequency, and grid points per decade
_WINDOW = (1e-2, 10.0)
_PER_DECADE = 20
#: designs this close to the fastest reference settling compete on disturbance rejection
_SETTLING_SLACK = 1.10


def _unit_controller(kind: str, x: Any, alpha: float, N: float) -> Any:
    """``C(jωc)/Kp`` with ``x = ωc·Td`` (PID/PD) or ``x = ωc·Ti`` (PI); *x* may be an array."""
    j = 1j
    if kind == "PI":
        return 1.0 + 1.0 / (j * x)
    if kind == "PD":
        return 1.0 + j * x / (1.0 + j * x / N)
    return 1.0 + 1.0 / (j * alpha * x) + j * x / (1.0 + j * x / N)


def _wrap(deg: float) -> float:
    w = (deg + 180.0) % 360.0 - 180.0
    return 180.0 if w == -180.0 else w


def _gains_of(kind: str, Kp: float, x: float, wc: float, alpha: float, N: float) -> PIDGains:
    """The gains of ``Kp (1 + 1/(Ti s) + Td s/(Td s/N + 1))`` with ``x = ωc Td`` (``ωc Ti``, PI)."""
    if kind == "PI":
        return PIDGains(Kp=Kp, Ki=Kp / (x / wc))
    Td = x / wc
    if kind == "PD":
        return PIDGains(Kp=Kp, Kd=Kp * Td, Tf=Td / N)
    return PIDGains(Kp=Kp, Ki=Kp / (alpha * Td), Kd=Kp * Td, Tf=Td / N)


def _tune_at(
    ng: np.ndarray, dg: np.ndarray, wc: float, pm: float, kind: str, alpha: float, N: float
) -> PIDGains | None:
    """The controller of the family with ``|CG(jωc)| = 1`` and ``∠CG(jωc) = −180° + pm``.

    The phase ``C`` must add is met at the smallest ``x`` (least derivative action) by Brent's
    method; a negative ``Kp`` supplies 180° when the plant needs it (tried second).
    """
    # a complex scalar (numpy's stubs type polyval as returning an array)
    Gw = cast(complex, np.polyval(ng, 1j * wc) / np.polyval(dg, 1j * wc))
    if not np.isfinite(Gw) or Gw == 0:
        return None
    need = _wrap(-180.0 + pm - math.degrees(cmath.phase(Gw)))  # phase C must add
    xs = np.logspace(-3, 3, 2001)
    ph = np.degrees(np.angle(_unit_controller(kind, xs, alpha, N)))
    for sign in (1.0, -1.0):
        target = _wrap(need - (0.0 if sign > 0 else 180.0))
        diff = ph - target
        idx = np.nonzero(np.sign(diff[:-1]) * np.sign(diff[1:]) <= 0)[0]
        if idx.size == 0:
            continue
        from scipy.optimize import brentq

        k = int(idx[0])

        def f(lx: float, target: float = target) -> float:
            return math.degrees(cmath.phase(_unit_controller(kind, 10**lx, alpha, N))) - target

        a, b = math.log10(xs[k]), math.log10(xs[k + 1])
        x = 10 ** (brentq(f, a, b) if f(a) * f(b) < 0 else a)
        Kp = sign / (abs(Gw) * abs(_unit_controller(kind, x, alpha, N)))
        return _gains_of(kind, Kp, x, wc, alpha, N)
    return None


def _family(
    ng: np.ndarray, dg: np.ndarray, wcs: np.ndarray, pm: float, kind: str, alpha: float, N: float
) -> np.ndarray:
    """:func:`_tune_at` for every crossover in *wcs* at once, on a phase table.

    Returns an array ``(len(wcs), 4)`` of ``Kp, Ki, Kd, Tf`` (NaN rows where the family has no
    member): the same branch choice as :func:`_tune_at`, with ``x`` interpolated in a 4001-point
    table instead of solved exactly (phase error below 0.01°); the design finally returned is
    recomputed exactly by :func:`_tune_at`.
    """
    out = np.full((wcs.size, 4), np.nan)
    xs = np.logspace(-3, 3, 4001)
    cx = _unit_controller(kind, xs, alpha, N)
    ph = np.degrees(np.angle(cx))
    Gw = np.polyval(ng, 1j * wcs) / np.polyval(dg, 1j * wcs)
    ok = np.isfinite(Gw) & (Gw != 0)
    need = (-180.0 + pm - np.degrees(np.angle(Gw)) + 180.0) % 360.0 - 180.0
    done = ~ok
    for sign in (1.0, -1.0):
        target = (need - (0.0 if sign > 0 else 180.0) + 180.0) % 360.0 - 180.0
        d = ph[None, :] - target[:, None]
        cross = np.sign(d[:, :-1]) * np.sign(d[:, 1:]) <= 0
        has = cross.any(axis=1) & ~done
        k = np.argmax(cross, axis=1)
        rows = np.nonzero(has)[0]
        for i in rows:
            ki = int(k[i])
            d0, d1 = d[i, ki], d[i, ki + 1]
            t = 0.0 if d0 == d1 else d0 / (d0 - d1)
            lx = math.log(xs[ki]) + t * (math.log(xs[ki + 1]) - math.log(xs[ki]))
            x = math.exp(lx)
            Kp = sign / (abs(Gw[i]) * abs(_unit_controller(kind, x, alpha, N)))
            g = _gains_of(kind, Kp, x, float(wcs[i]), alpha, N)
            out[i] = (g.Kp, g.Ki, g.Kd, g.Tf)
        done |= has
    return out


def _polyval_rows(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Row-wise Horner: ``c[k]`` (highest power first) evaluated at every ``x[k, :]``."""
    y = np.zeros(x.shape, dtype=complex)
    for j in range(c.shape[1]):
        y = y * x + c[:, j : j + 1]
    return y


def _settling_rows(num: np.ndarray, den: np.ndarray, band: float, *, of: str) -> np.ndarray:
    """2 % settling time of the step response of each ``num[k]/den[k]``, from poles and residues.

    ``of="final"``: the band is ``band |y(∞)|`` about the final value (reference tracking);
    ``of="peak"``: ``band`` times the largest deviation from the final value (a load
    disturbance, whose final value is 0 with integral action). The response is evaluated
    exactly, ``y(t) = y(∞) + Σ r_i e^{p_i t}``, on a logarithmic time grid from well before the
    fastest mode to when the slowest has decayed by e⁻⁴⁰; the last band crossing is
    interpolated. ``inf`` for an unstable row, a (nearly) repeated pole (residues undefined) or
    a row whose den has a zero leading coefficient.
    """
    K, n1 = den.shape
    out = np.full(K, np.inf)
    lead = den[:, 0]
    ok = lead != 0
    if n1 < 2 or not ok.any():
        return out
    c = den[ok] / lead[ok, None]
    m = n1 - 1
    comp = np.zeros((c.shape[0], m, m))
    comp[:, 0, :] = -c[:, 1:]
    if m > 1:
        comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
    p = np.linalg.eigvals(comp)
    dd = _polyval_rows(_derivative_rows(c), p)
    scale = np.maximum(1.0, np.abs(p)) ** max(m - 1, 0)
    good = np.all(p.real < -1e-9 * np.maximum(1.0, np.abs(p)), axis=1)
    good &= np.all(np.abs(dd) > 1e-9 * scale, axis=1)
    nm = num[ok] / lead[ok, None]
    with np.errstate(divide="ignore", invalid="ignore"):  # pole at 0: rejected by `good`
        yinf = np.where(good, (nm[:, -1] / c[:, -1]).real, 0.0)
        res = _polyval_rows(nm, p) / (p * dd)
    out_ok = np.full(c.shape[0], np.inf)
    g = np.nonzero(good)[0]
    if g.size == 0:
        out[np.nonzero(ok)[0]] = out_ok
        return out
    p, res, yinf = p[g], res[g], yinf[g]
    fast = np.max(-p.real, axis=1)
    slow = np.min(-p.real, axis=1)
    u = np.geomspace(1.0, 1e5, 1200)[None, :]  # normalized, then mapped per row
    t0, t1 = 1e-3 / fast, 40.0 / slow
    t = np.concatenate([np.zeros((g.size, 1)),
                        t0[:, None] * (t1 / t0)[:, None] ** (np.log(u) / np.log(1e5))], axis=1)
    y = yinf[:, None] + np.einsum("ktn,kn->kt", np.exp(t[:, :, None] * p[:, None, :]), res).real
    dev = np.abs(y - yinf[:, None])
    ref = np.abs(yinf) if of == "final" else dev.max(axis=1)
    thr = band * ref
    above = dev > thr[:, None]
    any_above = above.any(axis=1)
    last = above.shape[1] - 1 - np.argmax(above[:, ::-1], axis=1)
    settled = last < above.shape[1] - 1
    r = np.arange(g.size)
    k = np.minimum(last, above.shape[1] - 2)
    lo, hi = dev[r, k] - thr, dev[r, k + 1] - thr
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = t[r, k] + (t[r, k + 1] - t[r, k]) * lo / np.where(lo - hi == 0, 1.0, lo - hi)
    ts = np.where(any_above, np.where(settled, ts, np.inf), 0.0)
    ts = np.where((ref > 0) & np.isfinite(ref), ts, np.inf if of == "final" else 0.0)
    out_ok[g] = ts
    ts = out_ok
    out[np.nonzero(ok)[0]] = ts
    return out


def _derivative_rows(c: np.ndarray) -> np.ndarray:
    """Coefficients of the derivative of each row polynomial (highest power first)."""
    n = c.shape[1] - 1
    return c[:, :-1] * np.arange(n, 0, -1)[None, :]


def _conv_rows(C: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.convolve(C[k], b)`` for every row k."""
    out = np.zeros((C.shape[0], C.shape[1] + b.size - 1))
    for i in range(C.shape[1]):
        out[:, i : i + b.size] += C[:, i : i + 1] * b[None, :]
    return out


def _rank(
    ng: np.ndarray, dg: np.ndarray, rows: np.ndarray, pm: float, band: float
) -> list[tuple[float, float, int]]:
    """``(reference settling, disturbance settling, row)`` of every usable design in *rows*.

    Usable: finite gains, a stable closed loop and one gain crossover whose phase margin is
    within 1° of *pm* (measured on a frequency grid).
    """
    good = np.nonzero(np.all(np.isfinite(rows), axis=1))[0]
    if good.size == 0:
        return []
    w = np.logspace(-6, 6, 2400)
    Gw = np.polyval(ng, 1j * w) / np.polyval(dg, 1j * w)
    Kp, Ki, Kd, Tf = (rows[good, i][:, None] for i in range(4))
    s = 1j * w[None, :]
    L = (Kp + Ki / s + Kd * s / (Tf * s + 1.0)) * Gw[None, :]
    m = np.abs(L) > 1.0
    flips = m[:, 1:] != m[:, :-1]
    k = np.argmax(flips, axis=1)
    r = np.arange(good.size)
    pm_k = np.degrees(np.angle(-L[r, k]))
    tol = 1.0 + np.abs(np.degrees(np.angle(L[r, k + 1] / L[r, k])))
    keep = good[(flips.sum(axis=1) == 1) & (np.abs(pm_k - pm) <= tol)]
    if keep.size == 0:
        return []
    # closed-loop polynomials of every row at once (one controller structure per call)
    Kp, Ki, Kd, Tf = (rows[keep, i] for i in range(4))
    if np.any(Ki != 0):
        nc = np.column_stack([Kp * Tf + Kd, Kp + Ki * Tf, Ki])
        dc = np.column_stack([Tf, np.ones_like(Tf), np.zeros_like(Tf)])
    else:
        nc = np.column_stack([Kp * Tf + Kd, Kp])
        dc = np.column_stack([Tf, np.ones_like(Tf)])
    num_r, num_d = _conv_rows(nc, ng), _conv_rows(dc, ng)
    den = _conv_rows(dc, dg)
    n1 = max(num_r.shape[1], den.shape[1])
    num_r, num_d, den = (np.pad(a, ((0, 0), (n1 - a.shape[1], 0))) for a in (num_r, num_d, den))
    den = den + num_r
    while den.shape[1] > 1 and not np.any(den[:, 0]) and not np.any(num_r[:, 0]):
        num_r, num_d, den = num_r[:, 1:], num_d[:, 1:], den[:, 1:]  # PI: Tf = Kd = 0
    tr = _settling_rows(num_r, den, band, of="final")
    td = _settling_rows(num_d, den, band, of="peak")
    return [(float(a), float(b), int(i)) for a, b, i in zip(tr, td, keep, strict=True)
            if math.isfinite(a)]


def _choose(ranked: list[tuple[float, float, int]]) -> tuple[float, float, int]:
    """Fastest reference settling; among designs within 10 % of it, fastest disturbance rejection."""
    best = min(r[0] for r in ranked)
    pool = [r for r in ranked if r[0] <= _SETTLING_SLACK * best]
    return min(pool, key=lambda r: (r[1], r[0]))


def pid_tune(
    plant: Any,
    *,
    kind: ControllerType = "PID",
    phase_margin: float = 60.0,
    crossover: float | None = None,
    ti_td_ratio: float | None = None,
    filter_ratio: float = 10.0,
) -> PIDDesign:
    """Frequency-domain tuning to a phase margin, balancing speed against robustness.

    The controller is written :math:`K_p\\,(1 + 1/(T_i s) + T_d s/(T_d s/N + 1))` with
    :math:`T_i = r\\,T_d` and :math:`N` = ``filter_ratio``. At a crossover :math:`\\omega_c`
    the two conditions :math:`|C G(j\\omega_c)| = 1`, :math:`\\angle C G(j\\omega_c) = -180° + PM`
    fix :math:`(K_p, T_d)` (PI: :math:`(K_p, T_i)`; PD: :math:`(K_p, T_d)`); a negative
    :math:`K_p` supplies 180° when the plant needs it. Every design of this family has the
    target robustness; they differ in speed.

    How the design is chosen (like MATLAB ``pidtune``, which for a given phase margin balances
    reference tracking against disturbance rejection): every crossover of a logarithmic grid
    over :math:`[\\omega_{ref}/100,\\ 10\\,\\omega_{ref}]` (20 per decade) and, for a PID, every
    ratio :math:`r` of ``_TI_TD_RATIOS`` (1 … 100) is designed; those whose closed loop is stable
    and whose single gain crossover has the target phase margin (within 1°) are kept. Among
    them the fastest 2 % settling of a reference step wins; designs within 10 % of it compete
    on the settling of a step load disturbance at the plant input. So the crossover is never
    pushed so high that the integral action collapses into a slow closed-loop pole (that pole
    would set the settling time), and never kept so low that the loop is sluggish.
    :math:`\\omega_{ref}` is the geometric mean of the nonzero plant pole magnitudes, raised to
    at least twice the largest unstable-pole magnitude: the window reaches a decade beyond the
    plant's own dynamics, no further (a plant with no high-frequency limit of its own, such as
    a first-order lag, gets the window's top crossover).

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace (SISO) or (num, den)
    kind : {"PID", "PI", "PD"}
    phase_margin : float
        Target phase margin, degrees (0, 90).
    crossover : float, optional
        Design at this crossover (rad/s) instead of choosing one.
    ti_td_ratio : float, optional
        Fix :math:`r = T_i/T_d` (Ziegler–Nichols: 4) instead of choosing it (PID only).
    filter_ratio : float
        :math:`N`, the derivative filter :math:`T_f = T_d/N`; widened (×2, ×5, ×10) only when
        no design meets the phase margin (a filter N = 10 caps the phase lead near 55°).

    Raises
    ------
    DesignError
        No stabilizing design meets the phase margin (or not at the given crossover).
    """
    kind = _check_type(kind)
    if not 0.0 < phase_margin < 90.0:
        raise ParameterError(f"phase_margin must be in (0, 90) degrees, got {phase_margin}")
    if (ti_td_ratio is not None and ti_td_ratio <= 0) or filter_ratio <= 1:
        raise ParameterError("ti_td_ratio must be > 0 and filter_ratio (N) > 1")
    if crossover is not None and not (math.isfinite(crossover) and crossover > 0):
        raise ParameterError(f"crossover must be a positive frequency in rad/s, got {crossover}")
    ng, dg = _plant_polys(plant)
    band = 0.02
    ratios: tuple[float, ...] = (
        (4.0,) if kind != "PID" else ((float(ti_td_ratio),) if ti_td_ratio else _TI_TD_RATIOS))
    # a derivative filter N = 10 caps the phase lead near 55°; widen it only if needed
    filters = (filter_ratio,) if kind == "PI" else (filter_ratio, 2 * filter_ratio,
                                                     5 * filter_ratio, 10 * filter_ratio)
    poles = np.roots(dg)
    mags = np.abs(poles[np.abs(poles) > 1e-9])
    w_ref = float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0
    unstable = [abs(p) for p in poles if p.real >= 0 and abs(p) > 1e-9]
    if unstable:
        w_ref = max(w_ref, 2.0 * max(unstable))
    lo, hi = (w_ref * _WINDOW[0], w_ref * _WINDOW[1])
    ng = _trim_leading(ng, w_ref)
    # design in the time unit 1/w_ref (s = w_ref·s'): every coefficient O(1), whatever the
    # plant's frequency scale (000's eq. 184 has coefficients up to 1e7)
    # and in a gain unit that makes both polynomials O(1): G(w_ref s') = kappa ng1/dg1
    ng1, dg1 = _time_scaled(ng, w_ref), _time_scaled(dg, w_ref)
    kappa = float(np.max(np.abs(ng1)) / np.max(np.abs(dg1)))
    ng1, dg1 = ng1 / np.max(np.abs(ng1)), dg1 / np.max(np.abs(dg1))
    if crossover is not None:
        grid = np.array([float(crossover) / w_ref])
    else:
        n = int(round(_PER_DECADE * math.log10(hi / lo))) + 1
        grid = np.geomspace(_WINDOW[0], _WINDOW[1], n)

    def verified(wc: float, r: float, N: float) -> PIDDesign | None:
        g = _tune_at(ng1, dg1, wc, phase_margin, kind, r, N)
        if g is None:
            return None
        if not all(pole_is_stable(complex(p), 0.0) for p in closed_loop_poles(g, (ng1, dg1))):
            return None
        m = stability_margins(_loop_tf(g, ng1, dg1))
        if not m.closed_loop_stable or len(m.gain_crossovers) != 1:
            return None
        if abs(m.phase_margin - phase_margin) > 1.0:
            return None
        return _evaluate(g, (ng1, dg1), "pid-tune", crossover=wc)

    for N in filters:
        rows, meta = [], []
        for r in ratios:
            rows.append(_family(ng1, dg1, grid, phase_margin, kind, r, N))
            meta += [(float(w), r) for w in grid]
        ranked = _rank(ng1, dg1, np.vstack(rows), phase_margin, band)
        for _attempt in range(8):  # the table's pick is re-derived exactly and re-checked
            if not ranked:
                break
            tr, td, i = _choose(ranked)
            wc, r = meta[i]
            d = verified(wc, r, N)
            if d is None:
                ranked = [x for x in ranked if x[2] != i]
                continue
            d = _unscaled(d, w_ref, kappa)
            wc = float(d.crossover or wc * w_ref)
            where = (f"at {wc:g} rad/s (given)" if crossover is not None else
                     f"at crossover {wc:.4g} rad/s (window {lo:.3g}..{hi:.3g} rad/s)")
            shape = (f", Ti/Td = {r:g}" if kind == "PID" else "") + (
                f", derivative filter N = {N:g}" if kind != "PI" else "")
            extra = {"ti_td_ratio": r if kind == "PID" else None,
                     "filter_ratio": N if kind != "PI" else None, "window": (lo, hi),
                     "reference_frequency": w_ref, "settling_reference": tr / w_ref,
                     "settling_disturbance": td / w_ref}
            return replace(d, extra=extra, message=(
                f"{kind}: PM {phase_margin:g}° {where}{shape}; 2 % settling {tr / w_ref:.4g} s "
                f"(reference step), {td / w_ref:.4g} s (load disturbance)"))
    if crossover is not None:
        raise DesignError(
            f"no stabilizing {kind} reaches a {phase_margin:g}° phase margin at "
            f"crossover {crossover:g} rad/s; try another crossover or omit it"
        )
    raise DesignError(
        f"no stabilizing {kind} controller with a {phase_margin:g}° phase margin was found for "
        f"crossovers {lo:.3g}..{hi:.3g} rad/s; try kind='PID', a smaller "
        "phase_margin or an explicit crossover"
    )


def _trim_leading(c: np.ndarray, a: float, rtol: float = 1e-10) -> np.ndarray:
    """Drop leading coefficients that are round-off at the frequency scale *a* (a state-space
    round trip leaves e.g. ``-1e-9 s^2`` on ``134.7 s + 4.2e4``, which would add far zeros)."""
    size = np.abs(_time_scaled(c, a))
    keep = np.nonzero(size > rtol * size.max())[0]
    return c[keep[0]:] if keep.size else c


def _time_scaled(c: np.ndarray, a: float) -> np.ndarray:
    """Coefficients of ``p(a s)`` (highest power first)."""
    return c * a ** np.arange(c.size - 1, -1, -1, dtype=float)


def _per(v: float | None, a: float) -> float | None:
    return None if v is None else v / a


def _unscaled(d: PIDDesign, a: float, kappa: float) -> PIDDesign:
    """A design made for ``G(a s')/kappa`` (time unit ``1/a``) back in seconds and rad/s."""
    g = d.gains
    gains = PIDGains(Kp=g.Kp / kappa, Ki=g.Ki * a / kappa, Kd=g.Kd / (a * kappa), Tf=g.Tf / a)
    info = d.stepinfo
    if info is not None:
        info = replace(info, RiseTime=_per(info.RiseTime, a), TransientTime=_per(info.TransientTime, a),
                       SettlingTime=_per(info.SettlingTime, a), PeakTime=_per(info.PeakTime, a))
    m = d.margins
    if m is not None:
        m = replace(m, phase_crossover=None if m.phase_crossover is None else m.phase_crossover * a,
                    gain_crossover=None if m.gain_crossover is None else m.gain_crossover * a,
                    gain_crossovers=tuple(w * a for w in m.gain_crossovers),
                    phase_crossovers=tuple(w * a for w in m.phase_crossovers))
    return replace(d, gains=gains, stepinfo=info, margins=m,
                   closed_loop_poles=np.asarray(d.closed_loop_poles) * a,
                   crossover=None if d.crossover is None else d.crossover * a)


# ---------------------------------------------------------------------------- pid-spec
def pid_spec(
    plant: Any,
    *,
    overshoot: float,
    settling: float,
    kind: ControllerType = "PID",
    band: float = 0.02,
    start: PIDGains | None = None,
    max_evaluations: int = 600,
) -> PIDDesign:
    """Tune gains numerically so the closed-loop step meets overshoot and settling specs.

    Minimises (Nelder–Mead over the logarithms of the gain magnitudes, signs kept from the
    start point)

    .. math::

        J = \\left(\\frac{\\max(0, OS - OS^*)}{\\max(OS^*, 1)}\\right)^2
          + \\left(\\frac{\\max(0, t_s - t_s^*)}{t_s^*}\\right)^2
          + 10^{-3}\\,\\frac{t_s}{t_s^*}

    (the last term prefers faster responses once the specs hold) with a large penalty for an
    unstable loop. The start point is :func:`pid_tune`'s design unless given; ``Tf`` is kept.
    ``spec_met`` in the result is checked on the exact step response.

    Raises
    ------
    DesignError
        No stabilizing start point exists.
    """
    kind = _check_type(kind)
    if overshoot < 0 or settling <= 0:
        raise ParameterError("overshoot must be >= 0 % and settling > 0 s")
    from scipy.optimize import minimize

    from ..analysis.responses import step_response

    ng, dg = _plant_polys(plant)
    if start is None:
        start = pid_tune(plant, kind=kind).gains
    names = {"PI": ("Kp", "Ki"), "PD": ("Kp", "Kd"), "PID": ("Kp", "Ki", "Kd")}[kind]
    x0 = np.array([getattr(start, n) for n in names], dtype=float)
    signs = np.where(x0 < 0, -1.0, 1.0)
    x0 = np.where(x0 == 0, 1e-6, np.abs(x0))
    Tf = start.Tf

    def gains_of(theta: np.ndarray) -> PIDGains:
        vals = dict(zip(names, (signs * np.exp(theta)).tolist(), strict=True))
        return PIDGains(Kp=vals["Kp"], Ki=vals.get("Ki", 0.0), Kd=vals.get("Kd", 0.0), Tf=Tf)

    t_final = 3.0 * settling
    tgrid = np.linspace(0.0, t_final, 1500)

    def cost(theta: np.ndarray) -> float:
        g = gains_of(theta)
        poles = closed_loop_poles(g, plant)
        worst = float(max(p.real for p in poles))
        if worst >= 0:
            return 1e6 * (1.0 + worst)
        nc, dc = g.polynomials()
        num = np.convolve(nc, ng)
        den = _padd(np.convolve(dc, dg), num)
        if den[-1] == 0 or num[-1] == 0:
            return 1e5
        yfin = num[-1] / den[-1]  # exact DC gain of the closed loop
        try:
            r = step_response(make_tf(num, den), t_final=t_final, n_points=tgrid.size)
        except (DesignError, ParameterError):
            return 1e5
        w = r.y / yfin
        os_ = 100.0 * max(0.0, float(np.max(w)) - 1.0)
        err = np.abs(w - 1.0)
        out = np.nonzero(err > band)[0]
        if out.size == 0:
            ts = 0.0
        elif out[-1] == err.size - 1:  # not settled in the window: graded by the final error
            ts = t_final * (1.0 + err[-1] / band)
        else:
            ts = float(r.t[out[-1] + 1])
        j = (max(0.0, os_ - overshoot) / max(overshoot, 1.0)) ** 2
        j += (max(0.0, ts - settling) / settling) ** 2
        j += 10.0 * (yfin - 1.0) ** 2
        # slow closed-loop poles create tails beyond the window: penalise them directly
        j += max(0.0, 4.0 / settling + worst) ** 2 / (4.0 / settling) ** 2 * 0.1
        return j + 1e-3 * ts / settling

    th0 = np.log(x0)
    if cost(th0) >= 1e5:  # noqa: PLR2004
        raise DesignError("the start point does not stabilize the plant; give a stabilizing start")
    res = minimize(cost, th0, method="Nelder-Mead",
                   options={"maxfev": max_evaluations, "xatol": 1e-4, "fatol": 1e-8,
                            "initial_simplex": th0 + np.vstack([np.zeros(th0.size),
                                                                0.5 * np.eye(th0.size)])})
    g = gains_of(res.x)
    d = _evaluate(g, plant, "pid-spec", overshoot=overshoot, settling=settling, band=band)
    if d.spec_met:
        assert d.stepinfo is not None  # spec_met is only True with a measured step response
        msg = f"specs met: overshoot {d.stepinfo.Overshoot:.3g} % <= {overshoot:g} %, " \
              f"settling {d.stepinfo.SettlingTime:.4g} s <= {settling:g} s"
    elif d.stepinfo is not None:
        msg = (f"specs NOT met: best overshoot {d.stepinfo.Overshoot:.3g} % (target "
               f"{overshoot:g} %), settling {d.stepinfo.SettlingTime:.4g} s (target {settling:g} s)")
    else:
        msg = "specs NOT met: no stable design found"
    return replace(d, message=msg)
