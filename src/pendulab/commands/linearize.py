"""``pendulab linearize``: exact linear model, poles, minimal transfer functions."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ._common import add_plant_args

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy as np

    from ..plants.base import Plant
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "linearize",
        help="exact linear model about an equilibrium",
        description="Linearize a plant exactly (analytic Jacobians) about an equilibrium and "
        "report A, B, C, D, the poles, the minimal transfer function to every measured output, "
        "and controllability/observability.",
        epilog="examples:\n"
        "  pendulab linearize furuta --preset furuta/srv02-high-gear --json\n"
        "  pendulab linearize cartpole --set m=0.3 --at down\n"
        "  pendulab linearize furuta --input tau",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_plant_args(p)
    p.add_argument("--form", help="model form (see `pendulab plants`)")
    p.add_argument("--at", metavar="EQUILIBRIUM", help="upright (default for inverted plants) or down")
    p.add_argument("--input", metavar="NAME", help="input signal, e.g. Vm or tau for furuta")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run)


def linear_report(plant: Plant, *, at: str | None, input: str | None) -> dict:
    """Everything ``linearize`` prints, as plain data (library calls behind the command).

    numpy only: python-control (about a second to import) is not needed for these numbers.
    """
    import numpy as np

    from ..lti import coeff_summary, controllable_rank, minimal_coeffs, observable_rank
    from ._common import complex_pairs

    plant = plant.with_input(input)
    A, B, C, D = plant.linear_matrices(at)
    tfs = {}
    for i, out in enumerate(plant.output_names):
        s = coeff_summary(*minimal_coeffs(A, B, C, D, input=0, output=i))
        tfs[out] = {
            "num": s.num,
            "den": s.den,
            "zeros": complex_pairs(s.zeros),
            "poles": complex_pairs(s.poles),
            "dc_gain": s.dc_gain,
        }
    n = A.shape[0]
    poles = np.linalg.eigvals(A)
    poles = poles[np.lexsort((poles.imag, poles.real))]
    return {
        "plant": plant.kind,
        "form": plant.form,
        "at": at or plant.default_equilibrium,
        "params": plant.params.values(),
        "states": list(plant.state_names),
        "inputs": list(plant.input_names),
        "outputs": list(plant.output_names),
        "A": (A + 0.0).tolist(),
        "B": (B + 0.0).tolist(),
        "C": C.tolist(),
        "D": D.tolist(),
        "poles": complex_pairs(poles),
        "stable": bool(np.all(poles.real < 0)),
        "tf": tfs,
        "controllable": controllable_rank(A, B) == n,
        "observable": observable_rank(A, C) == n,
        "controllable_rank": controllable_rank(A, B),
        "observable_rank": observable_rank(A, C),
    }


def _fmt_poly(c: Sequence[float] | np.ndarray) -> str:
    n = len(c) - 1
    terms = []
    for i, v in enumerate(c):
        k = n - i
        if v == 0:
            continue
        s = "s" if k == 1 else (f"s^{k}" if k > 1 else "")
        terms.append(f"{v:+.5g}{'·' + s if s else ''}")
    return " ".join(terms) if terms else "0"


def run(args: argparse.Namespace) -> int:
    from ..plants.registry import get_plant
    from ._common import emit_json, parse_overrides

    plant = get_plant(
        args.plant, preset=args.preset, overrides=parse_overrides(args.overrides), form=args.form
    )
    r = linear_report(plant, at=args.at, input=args.input)
    if args.json:
        emit_json(r)
        return 0
    print(f"{r['plant']} ({r['form']}) linearized at {r['at']}")
    w = max(len(s) for s in r["states"])
    print("  A, B:")
    for name, row, brow in zip(r["states"], r["A"], r["B"], strict=True):
        cells = " ".join(f"{v:>11.5g}" for v in row)
        bcells = " ".join(f"{v:>11.5g}" for v in brow)
        print(f"    d{name:<{w}} | {cells} | {bcells}")
    print("    states: " + ", ".join(r["states"]) + "; input: " + ", ".join(r["inputs"]))
    print("  poles: " + ", ".join(f"{re:.5g}{im:+.5g}j" if im else f"{re:.5g}" for re, im in r["poles"]))
    print(f"  stable: {r['stable']}; controllable: {r['controllable']}; observable: {r['observable']}")
    for out, tf in r["tf"].items():
        print(f"  {out}/{r['inputs'][0]} = ({_fmt_poly(tf['num'])}) / ({_fmt_poly(tf['den'])})")
        zs = ", ".join(f"{re:.5g}{im:+.5g}j" if im else f"{re:.5g}" for re, im in tf["zeros"])
        print(f"    zeros: {zs or 'none'}; DC gain: {tf['dc_gain']:.5g}")
    return 0
