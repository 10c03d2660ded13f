"""Symbolic Euler–Lagrange machinery: the single source of every plant's physics.

A plant form is described once by a :class:`LagrangianModel`: generalized coordinates, kinetic
and potential energy, a Rayleigh dissipation function, non-conservative generalized forces
(motor torques, Coulomb friction) and optional first-order states (armature current).
:func:`derive` turns it into explicit first-order dynamics ``x_dot = f(x, u, p)`` and its exact
Jacobians; :mod:`pendulab.plants._codegen` writes those into plain Python modules under
``_generated/`` that the plants, the simulator and the code generator all import.

This module imports sympy and is only used at generation time and for reports (LaTeX).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

__all__ = ["LagrangianModel", "DerivedModel", "derive", "csign"]


class csign(sp.Function):  # noqa: N801 - reads like sign() in the equations
    """Coulomb friction direction ``csign(v, vc)``: ``sign(v)`` regularized below ``|v| < vc``.

    Generated code evaluates ``clip(v / vc, -1, 1)``: the exact sign for ``|v| >= vc`` and a
    steep linear ramp through zero, so that a fixed-step integrator does not chatter at rest
    (choose ``vc`` >= the speed change one step of Coulomb torque causes).  Its derivative is
    taken as 0: Coulomb friction has no linearization at rest and is left out of ``A``.
    """

    nargs = 2

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return sp.S.Zero

    def _eval_evalf(self, prec: int) -> sp.Float | None:
        v, vc = (a.evalf(prec) for a in self.args)
        if v.is_Number and vc.is_Number:
            return sp.Float(max(-1.0, min(1.0, float(v) / float(vc))), prec)
        return None

    def _latex(self, printer: Any) -> str:
        return r"\operatorname{sgn}\left(" + printer._print(self.args[0]) + r"\right)"


@dataclass(frozen=True)
class LagrangianModel:
    """One plant form, written as a Lagrangian system.

    Parameters
    ----------
    name : str
        Identifier of the form, also the generated module name (``cartpole_force``).
    coords : tuple of sympy.Symbol
        Generalized coordinates ``q``.
    speeds : tuple of sympy.Symbol
        Generalized velocities ``q_dot`` (same order as *coords*).
    params : tuple of sympy.Symbol
        Model parameters, in the order of the generated parameter vector.
    inputs : tuple of sympy.Symbol
        Inputs ``u``.
    T, V : sympy.Expr
        Kinetic and potential energy, J.
    D : sympy.Expr
        Rayleigh dissipation function, W/2 (its ``q_dot`` gradient is the viscous force).
    Q : tuple of sympy.Expr
        Non-conservative generalized forces along *coords* (N or N·m).
    extra : tuple of sympy.Symbol
        First-order states that are not coordinates (e.g. armature current).
    extra_rhs : tuple of sympy.Expr
        Their time derivatives.
    states : tuple of sympy.Symbol
        The state vector, in order: a selection of coords, speeds and extras.  A coordinate may
        be left out only if it is cyclic (appears nowhere in the dynamics).
    """

    name: str
    coords: tuple[sp.Symbol, ...]
    speeds: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    inputs: tuple[sp.Symbol, ...]
    T: sp.Expr
    V: sp.Expr
    D: sp.Expr
    Q: tuple[sp.Expr, ...]
    states: tuple[sp.Symbol, ...]
    extra: tuple[sp.Symbol, ...] = ()
    extra_rhs: tuple[sp.Expr, ...] = ()
    doc: str = ""


@dataclass(frozen=True)
class DerivedModel:
    """Explicit first-order dynamics derived from a :class:`LagrangianModel`."""

    model: LagrangianModel
    f: sp.Matrix  # x_dot, column
    A: sp.Matrix  # df/dx
    B: sp.Matrix  # df/du
    mass_matrix: sp.Matrix
    eom: list[sp.Eq] = field(default_factory=list)  # M(q) q_dd + ... = Q, for LaTeX


def _time_derivative(
    expr: sp.Expr, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol], qdd: Sequence[sp.Symbol]
) -> sp.Expr:
    """d/dt of an expression of (q, q_dot) along a trajectory."""
    return sum((sp.diff(expr, a) * b for a, b in zip(q, qd, strict=True)), sp.S.Zero) + sum(
        (sp.diff(expr, a) * b for a, b in zip(qd, qdd, strict=True)), sp.S.Zero
    )


def _drop_dirac(expr: sp.Expr) -> sp.Expr:
    """Coulomb friction ``sign(v)`` has derivative 0 away from v = 0; drop the DiracDelta."""
    expr = expr.replace(sp.DiracDelta, lambda *args: sp.S.Zero)
    return expr.replace(
        lambda e: isinstance(e, sp.Derivative) and e.expr.func == sp.sign, lambda e: sp.S.Zero
    )


def derive(model: LagrangianModel) -> DerivedModel:
    """Derive ``x_dot = f(x, u)`` and its exact Jacobians from the Lagrangian.

    The Euler–Lagrange equations

    .. math:: \\frac{d}{dt}\\frac{\\partial T}{\\partial \\dot q} - \\frac{\\partial T}{\\partial q}
              + \\frac{\\partial V}{\\partial q} + \\frac{\\partial D}{\\partial \\dot q} = Q

    are written ``M(q) q_dd = Q - dD/dq_dot - h(q, q_dot)`` and solved for ``q_dd`` with the
    adjugate of ``M`` (exact, no numerical inversion).
    """
    q, qd = model.coords, model.speeds
    qdd = tuple(sp.Symbol(f"{s.name}_ddot") for s in q)
    n = len(q)
    dT_dqd = [sp.diff(model.T, v) for v in qd]
    M = sp.Matrix(n, n, lambda i, j: sp.trigsimp(sp.expand(sp.diff(dT_dqd[i], qd[j]))))
    lhs = []
    for i in range(n):
        lhs.append(
            _time_derivative(dT_dqd[i], q, qd, qdd)
            - sp.diff(model.T, q[i])
            + sp.diff(model.V, q[i])
            + sp.diff(model.D, qd[i])
        )
    eom = [sp.Eq(sp.expand(lhs[i]), model.Q[i]) for i in range(n)]
    # h = lhs at q_dd = 0
    h = sp.Matrix([sp.expand(e.subs(dict.fromkeys(qdd, 0))) for e in lhs])
    rhs = sp.Matrix(model.Q) - h
    det = sp.factor(sp.trigsimp(sp.expand(M.det())))  # sin² + cos² = 1 folded: a cheaper rhs
    adj = M.adjugate()
    acc = (adj * rhs) / det
    deriv = {}
    for i in range(n):
        deriv[q[i]] = qd[i]
        deriv[qd[i]] = acc[i]
    for z, dz in zip(model.extra, model.extra_rhs, strict=True):
        deriv[z] = dz
    f = sp.Matrix([deriv[s] for s in model.states])
    # cyclic coordinates left out of the state must not appear in f
    dropped = [c for c in q if c not in model.states]
    for c in dropped:
        if f.has(c):
            raise ValueError(f"{model.name}: coordinate {c} left out of the state but not cyclic")
    x = sp.Matrix(model.states)
    u = sp.Matrix(model.inputs)
    A = _drop_dirac(f.jacobian(x))
    B = _drop_dirac(f.jacobian(u))
    return DerivedModel(model=model, f=f, A=A, B=B, mass_matrix=M, eom=eom)
