"""``pendulab report``: write the self-contained HTML reproduction report."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    """Add the ``report`` subcommand."""
    p = sub.add_parser(
        "report",
        help="write the HTML reproduction report (one chapter per seed document)",
        description="Build a self-contained HTML report (figures embedded, equations as MathML, "
        "no network access needed to open it): for every seed document the system and its "
        "parameters with their sources, the derived equations of motion, the linear model, every "
        "published number next to pendulab's with a verdict, the redone designs, simulations of "
        "the nonlinear closed loop and the firmware section.",
        epilog="examples:\n  pendulab report --out report-out\n"
        "  pendulab report --out report-out --force --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", metavar="DIR", default="report-out",
                   help="output directory (default: report-out); must be empty or new")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty directory (replaces its index.html)")
    p.add_argument("--json", action="store_true", help="machine-readable summary on stdout")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Build the report; print its path (or a JSON summary)."""
    from ..report import check_target, make_report
    from ._common import emit_json

    target = check_target(args.out, force=args.force)  # refuse before the expensive part
    report = make_report()
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(report.html, encoding="utf-8")
    s = report.summary()
    if args.json:
        emit_json({"path": str(target), **s})
    else:
        for c in s["chapters"]:
            print(f"  {c['seed']}  {c['checked']:3d} checked, {c['agree']:3d} agree, "
                  f"{c['differ']:3d} differ  ({c['preset']})")
        print(f"report written to {target} ({s['checked']} numbers checked, {s['differ']} differ; "
              f"{s['seconds']:.1f} s)")
    return 0
