"""``pendulab show``: the parameters of a plant with units and sources."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ._common import add_plant_args

if TYPE_CHECKING:
    from ..plants.base import Plant
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "show",
        help="show a plant's parameters with units",
        description="Show the parameters (with units, derived values and preset sources) "
        "and the state table of a plant.",
        epilog="examples:\n  pendulab show furuta\n"
        "  pendulab show reaction-wheel --preset reaction-wheel/bike-disc --set Fc=0 --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_plant_args(p)
    p.add_argument("--form", help="model form (see `pendulab plants`)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run)


def describe(plant: Plant, preset_name: str | None) -> dict:
    """Parameters, signals and preset provenance of *plant* as plain data."""
    from ..plants.registry import get_preset

    preset_name = preset_name or plant.default_preset
    preset = get_preset(preset_name) if preset_name else None
    params = []
    for row in plant.params.describe():
        src = preset.sources.get(row.name, "") if preset else ""
        params.append(
            {
                "name": row.name,
                "value": row.value,
                "unit": row.unit,
                "doc": row.doc,
                "derived": row.derived,
                "source": src,
            }
        )
    sig = plant.signals
    return {
        "plant": plant.kind,
        "form": plant.form,
        "preset": preset_name,
        "notes": list(preset.notes) if preset else [],
        "params": params,
        "states": [{"name": s, "unit": sig[s].unit, "doc": sig[s].doc} for s in plant.state_names],
        "inputs": [{"name": s, "unit": sig[s].unit, "doc": sig[s].doc} for s in plant.input_names],
        "outputs": list(plant.output_names),
    }


def run(args: argparse.Namespace) -> int:
    from ..plants.registry import get_plant
    from ._common import emit_json, parse_overrides

    plant = get_plant(
        args.plant, preset=args.preset, overrides=parse_overrides(args.overrides), form=args.form
    )
    d = describe(plant, args.preset)
    if args.json:
        emit_json(d)
        return 0
    print(f"{d['plant']} (form {d['form']}" + (f", preset {d['preset']})" if d["preset"] else ")"))
    print(f"  {'parameter':<10} {'value':>12}  {'unit':<10} meaning")
    for r in d["params"]:
        v = "-" if r["value"] is None else f"{r['value']:.6g}"
        tag = " (derived)" if r["derived"] else ""
        print(f"  {r['name']:<10} {v:>12}  {r['unit']:<10} {r['doc']}{tag}")
        if r["source"]:
            print(f"  {'':<10} {'':>12}  {'':<10}   source: {r['source']}")
    print("  states: " + ", ".join(f"{s['name']} [{s['unit']}]" for s in d["states"]))
    print("  inputs: " + ", ".join(f"{s['name']} [{s['unit']}]" for s in d["inputs"]))
    print("  outputs: " + ", ".join(d["outputs"]))
    for note in d["notes"]:
        print(f"  note: {note}")
    return 0
