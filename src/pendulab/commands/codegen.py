"""``pendulab codegen``: C99 / Arduino-ESP32 code for a scenario's controller and estimator."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ._common import add_scenario_set

if TYPE_CHECKING:
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "codegen",
        help="generate dependency-free C99 (or an ESP32 sketch) for a scenario's controller",
        description="Translate a scenario's sensors/estimators, controller and actuator map into C99: "
        "<name>.h / <name>.c with one <name>_step() per sample period (sample time baked in), a state "
        "struct, init/reset, units and Modbus registers in the header.  --target arduino-esp32 adds a "
        "<name>.ino skeleton (hardware-timer loop, encoder/PWM hooks, CSV telemetry for `pendulab "
        "bridge`).  Warns when float32 rounding or the sample time makes the design fragile.",
        epilog="examples:\n  pendulab codegen examples/reaction-wheel-swingup.toml --target c --out gen\n"
        "  pendulab codegen examples/vertical-chassis-fixed.toml --target arduino-esp32 --float float32 "
        "--out vertical_chassis_fixed --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", metavar="SCENARIO.toml")
    p.add_argument("--target", choices=("c", "arduino-esp32"), default="c", help="output kind (default c)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: the scenario's C name)")
    p.add_argument("--float", dest="float_type", choices=("float32", "float64"), default=None,
                   help="arithmetic of the generated code (default float64 for c, float32 for the ESP32)")
    add_scenario_set(p)
    p.add_argument("--tol", type=float, default=0.05,
                   help="relative closed-loop pole move counted as fragile (default 0.05)")
    p.add_argument("--hil", action="store_true",
                   help="add the hardware-in-the-loop device side (frame protocol for `pendulab hil`; "
                   "with --target c also <name>_hil_main.c, a virtual MCU for this host)")
    p.add_argument("--force", action="store_true", help="write into an existing, non-empty directory")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import warnings

    from ..codegen import generate
    from ..sim.scenario import load_scenario
    from ._common import emit_json

    sc = load_scenario(args.scenario, args.overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # collected in code.warnings and printed below
        code = generate(sc, target=args.target, float_type=args.float_type, tol=args.tol, hil=args.hil)
    out = args.out or code.name
    paths = code.write(out, force=args.force)
    summary = code.summary()
    summary["written"] = [str(p) for p in paths]
    if args.json:
        emit_json(summary)
        return 0
    for w in code.warnings:
        print(f"warning: {w}")
    print(f"{sc.name}: {code.target}, {code.float_type}, dt = {code.dt:g} s ({1 / code.dt:g} Hz)")
    ps = code.checks.get("pole_sensitivity")
    if ps:
        parts = []
        for label in ("float32", "4 digits"):
            r = ps.get(label, {})
            parts.append(f"{label}: {r.get('radius', float('nan')):.6g} "
                         f"(pole shift {r.get('max_relative_pole_shift', float('nan')):.2g})")
        print(f"  closed-loop spectral radius {ps['radius']:.6g}; " + "; ".join(parts))
    for p in paths:
        print(f"  wrote {p}")
    return 0
