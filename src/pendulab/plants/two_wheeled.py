"""Two-wheeled inverted pendulum (seeds ``000_*.txt`` and ``002_*.txt``).

A body (pendulum) on an axle with two wheels rolling without slip, driven by geared DC motors
mounted on the body: the motor torque acts between body and wheels.

States and inputs
-----------------
===== ============ ======= ===========================================================
index name         unit    meaning
===== ============ ======= ===========================================================
0     theta        rad     body pitch from the **upward** vertical (0 = upright),
                           positive when the body leans forward (towards +x)
1     phi          rad     wheel angle (absolute, from the ground frame); the robot
                           moves x = r phi forward; the motor encoder measures
                           phi - theta
2     theta_dot    rad/s   body pitch rate (gyro)
3     phi_dot      rad/s   wheel angular velocity
4     i            A       armature current of each motor (``inductance`` form)
u     V            V       motor voltage (all ``motors`` driven together)
===== ============ ======= ===========================================================

Forms
-----
``inductance`` (default, 000): armature inductance kept, ``La di/dt = V - Ra i - n Ke
(phi_dot - theta_dot)``, wheel torque ``motors n Kt i`` (reaction on the body); 5 states.
``no-inductance``: the same with ``La -> 0`` (current algebraic); 4 states.
``static-gain`` (002): Ogata's cart–pendulum with the wheels as a sliding cart of mass ``mw``
and the motor as a static gain, horizontal force ``F = CM V`` at the axle; no back-EMF.

Measured outputs: ``theta``, ``theta_dot`` (IMU) and ``phi`` (encoder).  Equilibrium:
``upright`` only (the body cannot hang through the floor).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .base import Equilibrium, Form, Plant, Signal
from .params import Params, param

if TYPE_CHECKING:
    from ._lagrange import LagrangianModel

__all__ = ["TwoWheeledParams", "TwoWheeled", "lagrangian_models"]


@dataclass(frozen=True)
class TwoWheeledParams(Params):
    """Two-wheeled robot parameters (wheel masses/inertias are totals; motor constants are per
    motor, ``motors`` identical motors driven by the same voltage)."""

    mb: float = param(None, unit="kg", doc="body (pendulum) mass", gt=0)
    l: float = param(None, unit="m", doc="axle to body centre of mass", gt=0)
    Jb: float | None = param(
        None, unit="kg·m²", doc="body inertia about its centre of mass (default mb l²/3)", ge=0,
        derived_default=True,
    )
    mw: float = param(None, unit="kg", doc="mass of both wheels", gt=0)
    Jw: float | None = param(
        None, unit="kg·m²", doc="inertia of both wheels about the axle (default mw r²/2)", ge=0,
        derived_default=True,
    )
    r: float = param(None, unit="m", doc="wheel radius", gt=0)
    Ra: float = param(1.0, unit="Ω", doc="armature resistance of one motor", gt=0)
    La: float = param(1e-3, unit="H", doc="armature inductance of one motor", gt=0)
    Kt: float = param(0.01, unit="N·m/A", doc="motor torque constant (at the motor shaft)", gt=0)
    Ke: float = param(0.01, unit="V·s/rad", doc="motor back-EMF constant (at the motor shaft)", gt=0)
    n: float = param(30.0, unit="1", doc="gear ratio, motor turns per wheel turn", gt=0)
    motors: float = param(2.0, unit="1", doc="number of drive motors", gt=0)
    bm: float = param(0.0, unit="N·m·s/rad", doc="viscous friction between body and wheels", ge=0)
    CM: float = param(1.0, unit="N/V", doc="static motor gain force/voltage (static-gain form)", gt=0)
    Vmax: float = param(12.0, unit="V", doc="voltage available at the motors", gt=0)
    g: float = param(9.81, unit="m/s²", doc="gravity", gt=0)


    def values(self) -> dict[str, float]:
        """Parameters with the optional inertias resolved (uniform rod / uniform discs)."""
        v = super().values()
        if v["Jb"] is None:
            v["Jb"] = self.mb * self.l**2 / 3.0
        if v["Jw"] is None:
            v["Jw"] = self.mw * self.r**2 / 2.0
        return v


def lagrangian_models() -> list[LagrangianModel]:
    """The two-wheeled forms (generation time)."""
    import sympy as sp

    from ._lagrange import LagrangianModel
    from ._physics import dc_motor_torque, pendulum_on_base

    th, ph, thd, phd, i = sp.symbols("theta phi theta_dot phi_dot i")
    mb, l, Jb, mw, Jw, r, g = sp.symbols("mb l Jb mw Jw r g")
    Ra, La, Kt, Ke, n, nm, bm, CM = sp.symbols("Ra La Kt Ke n motors bm CM")
    V_in = sp.Symbol("V")
    T_body, V = pendulum_on_base(r * ph, r * phd, th, thd, mb, l, Jb, g)
    T_wheel = sp.Rational(1, 2) * mw * (r * phd) ** 2 + sp.Rational(1, 2) * Jw * phd**2
    rel = phd - thd  # wheel speed relative to the body = motor output-shaft speed
    D = sp.Rational(1, 2) * bm * rel**2
    mech = dict(coords=(th, ph), speeds=(thd, phd), V=V)
    tau_L = nm * n * Kt * i
    tau_R = nm * dc_motor_torque(V_in, rel, R=Ra, Kt=Kt, Ke=Ke, n=n)
    return [
        LagrangianModel(
            name="two_wheeled_inductance",
            params=(mb, l, Jb, mw, Jw, r, g, Ra, La, Kt, Ke, n, nm, bm),
            inputs=(V_in,),
            T=T_body + T_wheel,
            D=D,
            Q=(-tau_L, tau_L),  # torque on the wheels, reaction on the body
            states=(th, ph, thd, phd, i),
            extra=(i,),
            extra_rhs=((V_in - Ra * i - n * Ke * rel) / La,),
            **mech,
        ),
        LagrangianModel(
            name="two_wheeled_resistive",
            params=(mb, l, Jb, mw, Jw, r, g, Ra, Kt, Ke, n, nm, bm),
            inputs=(V_in,),
            T=T_body + T_wheel,
            D=D,
            Q=(-tau_R, tau_R),
            states=(th, ph, thd, phd),
            **mech,
        ),
        LagrangianModel(
            name="two_wheeled_static_gain",
            params=(mb, l, Jb, mw, r, g, CM),
            inputs=(V_in,),
            T=T_body + sp.Rational(1, 2) * mw * (r * phd) ** 2,
            D=sp.S.Zero,
            Q=(sp.S.Zero, r * CM * V_in),  # force CM V at the axle: generalized force r F on phi
            states=(th, ph, thd, phd),
            **mech,
        ),
    ]


class TwoWheeled(Plant):
    """Two-wheeled inverted pendulum; see the module docstring for the state table."""

    kind = "two-wheeled"
    description = "two-wheeled balancing robot: body + wheels + geared DC motor (inductance kept)"
    params_type = TwoWheeledParams
    default_preset = "two-wheeled/drone"
    forms = (
        Form("inductance", "V", "two_wheeled_inductance", "DC motor with armature inductance (000)"),
        Form("no-inductance", "V", "two_wheeled_resistive", "DC motor, inductance neglected"),
        Form("static-gain", "V", "two_wheeled_static_gain", "motor as static gain F = CM V (002)"),
    )
    signals = {
        "theta": Signal("theta", "rad", "body pitch from upright, + leaning forward"),
        "phi": Signal("phi", "rad", "wheel angle, x = r phi"),
        "theta_dot": Signal("theta_dot", "rad/s", "body pitch rate"),
        "phi_dot": Signal("phi_dot", "rad/s", "wheel angular velocity"),
        "i": Signal("i", "A", "armature current"),
        "V": Signal("V", "V", "motor voltage"),
    }
    measured = ("theta", "theta_dot", "phi")
    drift_rate = "phi_dot"  # the base rate watched by the run verdict (a runaway base)
    drift_tol = 1.0  # rad/s of the wheel: a few cm/s
    equilibria = (Equilibrium("upright", {"theta": 0.0}, "body up (unstable)"),)

    def energy_constants(self) -> tuple[float, float]:
        """``(Jb + mb l², mb g l)`` of the body about the axle."""
        v = self.params.values()
        return v["Jb"] + v["mb"] * v["l"] ** 2, v["mb"] * v["g"] * v["l"]
