"""Reaction-wheel inverted pendulum (seed ``001_*.txt``).

A rod pivoted at its middle carries a motor-driven wheel at one end and a counterweight at the
other; the motor torque between rod and wheel balances the rod.

States and inputs
-----------------
===== ============ ======= ===========================================================
index name         unit    meaning
===== ============ ======= ===========================================================
0     theta        rad     pendulum angle from the **upward** vertical (0 = upright;
                           001 calls it sigma, same sign and origin)
1     theta_dot    rad/s   pendulum angular velocity
2     phi_dot      rad/s   wheel speed **relative to the pendulum** (motor output shaft,
                           what the motor encoder measures); the absolute wheel speed
                           is theta_dot + phi_dot
u     V            V       motor voltage (DC motor without inductance, gear n, brush
                           friction Am), saturating at ``Vmax`` in the simulator
===== ============ ======= ===========================================================

The wheel angle phi is cyclic (appears nowhere in the dynamics) and is left out of the state,
as in 001 eq. (21).  Measured outputs: ``theta`` and ``phi_dot`` (encoders).
Equilibria: ``upright`` (theta = 0, unstable), ``down`` (theta = pi, stable).

Model (Lagrange, 001 eqs. 2–13): ``T = ½ (Ip − Ir) θ̇² + ½ Ir (θ̇ + φ̇)²``,
``V = (M1 − M2) g cos θ``, motor torque on the wheel ``τ = n Kt (V − n Kv φ̇)/Ra − Am φ̇``
(reaction −τ on the rod), pendulum friction ``Fv θ̇ + Fc sgn θ̇`` (001 eq. 14 with its missing
'+' restored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .base import Equilibrium, Form, Plant, Signal
from .params import Params, param

if TYPE_CHECKING:
    from ._lagrange import LagrangianModel

__all__ = ["ReactionWheelParams", "ReactionWheel", "lagrangian_models"]


@dataclass(frozen=True)
class ReactionWheelParams(Params):
    """Reaction-wheel pendulum parameters (001 Tables 1–2)."""

    DERIVED = {
        "M1": ("kg·m", "wheel-side mass moment (Mm + Mr + Ma) Lh3"),
        "M2": ("kg·m", "counterweight mass moment Mc Lh4"),
        "Ip": ("kg·m²", "rod assembly inertia about the pivot, wheel included"),
    }

    Mm: float = param(None, unit="kg", doc="motor mass", gt=0)
    Mr: float = param(None, unit="kg", doc="wheel mass", gt=0)
    Ma: float = param(None, unit="kg", doc="motor-wheel coupling mass", ge=0)
    Mc: float = param(None, unit="kg", doc="counterweight mass", ge=0)
    Mh: float = param(None, unit="kg", doc="rod mass", ge=0)
    L: float = param(None, unit="m", doc="rod length (pivot at its middle)", gt=0)
    Lh3: float = param(None, unit="m", doc="pivot to wheel-side mass centre", gt=0)
    Lh4: float = param(None, unit="m", doc="pivot to counterweight", ge=0)
    Ir: float = param(None, unit="kg·m²", doc="wheel inertia about its axis", gt=0)
    Ra: float = param(None, unit="Ω", doc="motor armature resistance", gt=0)
    Kt: float = param(None, unit="N·m/A", doc="motor torque constant", gt=0)
    Kv: float = param(None, unit="V·s/rad", doc="motor back-EMF constant", gt=0)
    n: float = param(None, unit="1", doc="gear ratio", gt=0)
    Am: float = param(0.0, unit="N·m·s/rad", doc="motor brush/bearing viscous friction", ge=0)
    Fv: float = param(0.0, unit="N·m·s/rad", doc="pendulum viscous friction", ge=0)
    Fc: float = param(0.0, unit="N·m", doc="pendulum Coulomb friction", ge=0)
    vc: float = param(
        1e-3, unit="rad/s", doc="Coulomb regularization speed, sgn ramps linearly below it", gt=0
    )
    Vmax: float = param(12.0, unit="V", doc="voltage available at the motor", gt=0)
    g: float = param(9.81, unit="m/s²", doc="gravity", gt=0)

    def _check(self) -> None:
        from ..errors import ParameterError

        if self.Lh3 > self.L / 2 + 1e-12 or self.Lh4 > self.L / 2 + 1e-12:
            raise ParameterError(
                f"Lh3, Lh4 (mass positions) must be <= L/2 = {self.L / 2:g} m, "
                f"got Lh3 = {self.Lh3:g}, Lh4 = {self.Lh4:g}"
            )
        M1 = (self.Mm + self.Mr + self.Ma) * self.Lh3
        if M1 <= self.Mc * self.Lh4:
            raise ParameterError(
                f"Mc (counterweight) too heavy: Mc Lh4 = {self.Mc * self.Lh4:g} >= "
                f"(Mm + Mr + Ma) Lh3 = {M1:g}, the pendulum would not be inverted"
            )

    def values(self) -> dict[str, float]:
        """Fields plus the eq. (1) reconstruction M1, M2, Ip (see the preset notes)."""
        v = super().values()
        heavy = self.Mm + self.Mr + self.Ma
        v["M1"] = heavy * self.Lh3
        v["M2"] = self.Mc * self.Lh4
        v["Ip"] = heavy * self.Lh3**2 + self.Mc * self.Lh4**2 + self.Mh * self.L**2 / 12 + self.Ir
        return v


def lagrangian_models() -> list[LagrangianModel]:
    """The reaction-wheel form (generation time)."""
    import sympy as sp

    from ._lagrange import LagrangianModel, csign
    from ._physics import dc_motor_torque

    th, ph, thd, phd = sp.symbols("theta phi theta_dot phi_dot")
    Ip, Ir, M1, M2, g, Ra, Kt, Kv, n, Am, Fv, Fc, vc = sp.symbols(
        "Ip Ir M1 M2 g Ra Kt Kv n Am Fv Fc vc"
    )
    V_in = sp.Symbol("V")
    T = sp.Rational(1, 2) * (Ip - Ir) * thd**2 + sp.Rational(1, 2) * Ir * (thd + phd) ** 2
    V = (M1 - M2) * g * sp.cos(th)
    D = sp.Rational(1, 2) * Fv * thd**2 + sp.Rational(1, 2) * Am * phd**2
    tau = dc_motor_torque(V_in, phd, R=Ra, Kt=Kt, Ke=Kv, n=n)
    return [
        LagrangianModel(
            name="reaction_wheel_voltage",
            coords=(th, ph),
            speeds=(thd, phd),
            params=(Ip, Ir, M1, M2, g, Ra, Kt, Kv, n, Am, Fv, Fc, vc),
            inputs=(V_in,),
            T=T,
            V=V,
            D=D,
            Q=(-Fc * csign(thd, vc), tau),
            states=(th, thd, phd),
        )
    ]


class ReactionWheel(Plant):
    """Reaction-wheel pendulum; see the module docstring for the state table."""

    kind = "reaction-wheel"
    description = "pendulum balanced by a motor-driven wheel at its tip, with counterweight"
    params_type = ReactionWheelParams
    params: ReactionWheelParams
    default_preset = "reaction-wheel/bike-disc"
    forms = (Form("standard", "V", "reaction_wheel_voltage", "input: motor voltage"),)
    signals = {
        "theta": Signal("theta", "rad", "pendulum angle from upright"),
        "theta_dot": Signal("theta_dot", "rad/s", "pendulum angular velocity"),
        "phi_dot": Signal("phi_dot", "rad/s", "wheel speed relative to the pendulum"),
        "V": Signal("V", "V", "motor voltage"),
    }
    measured = ("theta", "phi_dot")
    drift_rate = "phi_dot"  # the base rate watched by the run verdict (a runaway base)
    drift_tol = 5.0  # rad/s: about 50 rpm of the wheel
    equilibria = (
        Equilibrium("upright", {"theta": 0.0}, "pendulum up (unstable)"),
        Equilibrium("down", {"theta": math.pi}, "pendulum hanging (stable)"),
    )
    swing_uses_cos = False  # the wheel torque acts on the rod directly

    def energy_constants(self) -> tuple[float, float]:
        """``(Ip - Ir, (M1 - M2) g)``: rod energy with the wheel's own spin left out."""
        v = self.params.values()
        return v["Ip"] - v["Ir"], (v["M1"] - v["M2"]) * v["g"]
