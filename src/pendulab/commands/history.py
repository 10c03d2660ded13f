"""``pendulab history``: inspect and export a historian SQLite file."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "history",
        help="summarize or export a historian file (CSV / Parquet)",
        description="List the runs in a historian SQLite file written by `pendulab serve "
        "--historian` or `pendulab bridge --historian`, and export samples to CSV or Parquet "
        "(format from the file name).",
        epilog="examples:\n"
        "  pendulab history run.sqlite\n"
        "  pendulab history run.sqlite --export run.csv\n"
        "  pendulab history run.sqlite --run 2 --export run2.parquet --json\n"
        "  pendulab history run.sqlite --audit          # who wrote what, when (and refusals)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="historian SQLite file")
    p.add_argument("--export", metavar="OUT", help="write samples to OUT (.csv or .parquet)")
    p.add_argument("--run", type=int, dest="run_id", metavar="N", help="only this run (default: all runs)")
    p.add_argument("--audit", action="store_true",
                   help="list the audit trail: every write and refusal with time, peer, old -> new")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import time

    from ..live.historian import export_history, history_summary, read_audit
    from ._common import emit_json

    out = history_summary(args.file)
    if args.audit:
        out["audit"] = read_audit(args.file, run=args.run_id)
    if args.export:
        out["export"] = export_history(args.file, args.export, run=args.run_id)
    if args.json:
        emit_json(out)
        return 0
    print(f"{out['file']}: {len(out['runs'])} run(s), {out['samples']} samples")
    for r in out["runs"]:
        span = "" if r["t_first"] is None else f", t = {r['t_first']:.4g} .. {r['t_last']:.6g} s"
        print(f"  run {r['run']} [{r['source']}] {r['name']}: {r['samples']} samples{span}, "
              f"{r['audit_events']} audit events; columns {', '.join(r['columns'])}")
    for e in out.get("audit", []):
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(e["wall"]))
        verdict = "" if e["ok"] else f"  REFUSED: {e['reason']}"
        print(f"  [{e['run']}] {when} t={e['t']:.3f} s {e['source']} {e['peer']} {e['field']}: "
              f"{e['old']} -> {e['new']}{verdict}")
    if args.export:
        e = out["export"]
        print(f"exported {e['rows']} rows to {e['file']}")
    return 0
