"""Equations of motion from the symbolic Lagrangian models, as MathML and LaTeX.

The equations come from :func:`pendulab.plants._lagrange.derive` of the plant form's
:class:`~pendulab.plants._lagrange.LagrangianModel` -- the same single source the generated
dynamics come from.  They are printed with sympy's presentation-MathML printer (rendered natively
by the browser, no script and no CDN) and, for copying, as LaTeX.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import sympy as sp
    from sympy.printing.mathml import MathMLPresentationPrinter

    from ..plants._lagrange import LagrangianModel

__all__ = ["EquationSet", "equations_of_motion", "find_model", "mathml"]

_DOTS = {"dot": "\u0307", "ddot": "\u0308"}  # combining dot above / diaeresis


@dataclass(frozen=True)
class EquationSet:
    """The displayed equations of one plant form."""

    model: str  #: generated module / LagrangianModel name
    doc: str
    energies: list[tuple[str, str, str]]  #: (label, MathML, LaTeX) for T, V, D
    eom: list[tuple[str, str]]  #: (MathML, LaTeX), one per coordinate and extra state
    states: list[str]
    inputs: list[str]
    params: list[str]


def _printer(dotted: dict[str, tuple[str, str]]) -> MathMLPresentationPrinter:
    """A presentation-MathML printer that puts over-dots on velocities and accelerations."""
    from sympy.printing.mathml import MathMLPresentationPrinter

    class _Printer(MathMLPresentationPrinter):
        def _print_Symbol(self, sym: sp.Symbol, style: str = "plain") -> Any:  # a DOM element
            if sym.name in dotted:
                # base letter + combining dot(s) in one <mi>: renders with any font (an
                # accent <mover> needs a MATH-table font that headless browsers may lack)
                base, accent = dotted[sym.name]
                mi = super()._print_Symbol(_symbol(base), style)
                if mi.tagName == "mi":
                    mi.firstChild.data = mi.firstChild.data + accent
                    return mi
                mover = self.dom.createElement("mover")
                mover.appendChild(mi)
                mo = self.dom.createElement("mo")
                mo.appendChild(self.dom.createTextNode("." if accent == _DOTS["dot"] else ".."))
                mover.appendChild(mo)
                return mover
            return super()._print_Symbol(sym, style)

        def _print_csign(self, e: sp.Expr) -> Any:  # Coulomb friction direction: print as sgn(v)
            import sympy as sp

            return self._print(sp.Function("sgn")(e.args[0]))

    return _Printer({"mul_symbol": "dot"})


def _symbol(name: str) -> sp.Symbol:
    import sympy as sp

    return sp.Symbol(name)


def mathml(expr: Any, *, dotted: dict[str, tuple[str, str]] | None = None, block: bool = True) -> str:
    """Presentation MathML of a sympy expression (a complete ``<math>`` element)."""
    p = _printer(dotted or {})
    inner = p.doprint(expr)
    disp = ' display="block"' if block else ""
    return f'<math{disp}>{inner}</math>'


def find_model(kind: str, module: str) -> LagrangianModel:
    """The :class:`LagrangianModel` named *module* for plant *kind* (crane: cartpole's)."""
    from ..plants.registry import KINDS

    candidates = [KINDS[kind][0], "cartpole"]
    for modname in dict.fromkeys(candidates):
        mod = importlib.import_module(f"pendulab.plants.{modname}")
        fn = getattr(mod, "lagrangian_models", None)
        if fn is None:
            continue
        for m in fn():
            if m.name == module:
                return m
    raise LookupError(f"no Lagrangian model named {module!r} for plant kind {kind!r}")


def equations_of_motion(kind: str, module: str) -> EquationSet:
    """Derive and print the equations of motion of one plant form.

    Each Euler--Lagrange equation is shown as ``M(q) q_dd + ... = Q`` with the terms grouped by
    acceleration and each coefficient trig-simplified (display only: the dynamics are unchanged).

    Raises
    ------
    MissingExtraError
        sympy is not installed (``pip install 'pendulab[symbolic]'``).
    """
    from ..errors import require

    sp = require("sympy", what="the report's equations of motion", extra="symbolic")

    from ..plants._lagrange import derive

    model = find_model(kind, module)
    derived = derive(model)
    sub: dict[Any, Any] = {}
    dotted: dict[str, tuple[str, str]] = {}
    qdd = []
    for q, v in zip(model.coords, model.speeds, strict=True):
        d1, d2 = sp.Symbol(f"{q.name}dot"), sp.Symbol(f"{q.name}ddot")
        sub[v] = d1
        sub[sp.Symbol(f"{q.name}_ddot")] = d2
        dotted[d1.name] = (q.name, _DOTS["dot"])
        dotted[d2.name] = (q.name, _DOTS["ddot"])
        qdd.append(d2)
    eqs: list[tuple[str, str]] = []
    for e in derived.eom:
        groups = sp.collect(sp.expand(e.lhs.subs(sub)), qdd, evaluate=False)
        lhs = sum((sp.trigsimp(c) * k for k, c in groups.items()), sp.S.Zero)
        eq = sp.Eq(lhs, e.rhs.subs(sub), evaluate=False)
        eqs.append((mathml(eq, dotted=dotted), _latex(eq)))
    for z, dz in zip(model.extra, model.extra_rhs, strict=True):
        dzs = sp.Symbol(f"{z.name}dot")
        dotted[dzs.name] = (z.name, _DOTS["dot"])
        eq = sp.Eq(dzs, dz.subs(sub), evaluate=False)
        eqs.append((mathml(eq, dotted=dotted), _latex(eq)))
    energies = []
    for label, expr in (("T", model.T), ("V", model.V), ("D", model.D)):
        e = sp.Eq(sp.Symbol(label), expr.subs(sub), evaluate=False)
        energies.append((label, mathml(e, dotted=dotted), _latex(e)))
    return EquationSet(
        model=model.name,
        doc=model.doc,
        energies=energies,
        eom=eqs,
        states=[s.name for s in model.states],
        inputs=[s.name for s in model.inputs],
        params=[s.name for s in model.params],
    )


def _latex(expr: sp.Basic) -> str:
    import sympy as sp

    return sp.latex(expr)
