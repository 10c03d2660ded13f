"""The ``pendulab`` command line: thin subcommands over the library.

Run ``pendulab COMMAND --help`` for each command's options and an example.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "build_parser"]

# (command, module under pendulab.commands); modules import numerics only inside run().
COMMANDS: tuple[tuple[str, str], ...] = (
    ("plants", "plants"),
    ("show", "show"),
    ("linearize", "linearize"),
    ("analyze", "analyze"),
    ("design", "design"),
    ("stepinfo", "stepinfo"),
    ("identify", "identify"),
    ("estimate", "estimate"),
    ("simulate", "simulate"),
    ("sweep", "sweep"),
    ("serve", "serve"),
    ("history", "history"),
    ("bridge", "bridge"),
    ("codegen", "codegen"),
    ("hil", "hil"),
    ("report", "report"),
    ("demo", "demo"),
)

EPILOG = """\
examples:
  pendulab plants
  pendulab show furuta --preset furuta/srv02-high-gear
  pendulab linearize cartpole --set m=0.2 --at upright --json
  pendulab simulate examples/reaction-wheel-swingup.toml --out out
  pendulab report --out report-out
  pendulab demo --out demo-out
"""


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every registered subcommand."""
    from .commands._common import Parser

    parser = Parser(
        prog="pendulab",
        description="Model, linearize, design and simulate inverted pendulums.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"pendulab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for _name, modname in COMMANDS:
        mod = importlib.import_module(f"pendulab.commands.{modname}")
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    import warnings

    from .errors import PendulabError

    def one_line(message, category, filename, lineno, file=None, line=None):  # noqa: ARG001
        print(f"pendulab {args.command}: warning: {message}", file=sys.stderr)

    previous = warnings.showwarning
    warnings.showwarning = one_line
    try:
        return int(args.run(args) or 0)
    except PendulabError as exc:
        print(f"pendulab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `pendulab linearize furuta --json | head`
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as exc:  # unwritable output directory, missing file...
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"pendulab {args.command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pendulab {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = previous


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
