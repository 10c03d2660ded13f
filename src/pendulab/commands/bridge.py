"""``pendulab bridge``: telemetry from a real device's serial port into the historian and dashboard."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._common import Subparsers


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "bridge",
        help="read a device's CSV telemetry from a serial port into the historian and dashboard",
        description="Read the telemetry lines a device prints on a serial port (pyserial), "
        "show them on the live dashboard and log them to the historian. Format: field names "
        "separated by commas (t_ms|t|t_us for the time stamp, _ to skip a value); presets "
        "'default' (t_ms,theta,theta_dot,phi_dot,u,mode) and '001' (the thesis firmware's "
        "display output: theta,phi_dot,u_swing,theta_dot,u_stab, records separated by spaces).",
        epilog="examples:\n"
        "  pendulab bridge --port /dev/ttyUSB0 --baud 115200 --historian rig.sqlite\n"
        "  pendulab bridge --port /dev/ttyUSB0 --format 001\n"
        "  pendulab bridge --port /dev/ttyACM0 --format t_ms,theta,_,u --http 127.0.0.1:8051",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--port", required=True, help="serial device or pyserial URL, e.g. /dev/ttyUSB0")
    p.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    p.add_argument("--format", default="default", dest="fmt",
                   help="preset name or comma-separated field names (default: 'default')")
    p.add_argument("--record-sep", default=None,
                   help="record separator (default: newline; ' ' for the 001 preset)")
    p.add_argument("--http", metavar="HOST:PORT", default="127.0.0.1:8050",
                   help="dashboard address (default 127.0.0.1:8050; 'off' to disable)")
    p.add_argument("--historian", metavar="FILE", help="log every record to this SQLite file")
    p.add_argument("--commit-interval", metavar="S", type=float, default=0.5,
                   help="historian commit period (default 0.5 s)")
    p.add_argument("--allow-remote", action="store_true", help="allow binding beyond loopback")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import asyncio

    from ..live.bridge import SerialBridge, TelemetryFormat
    from ..live.loop import TelemetrySource
    from ..live.server import LiveServer, parse_address

    sep = None if args.record_sep is None else args.record_sep.encode().decode("unicode_escape")
    fmt = TelemetryFormat.parse(args.fmt, sep)
    source = TelemetrySource(fmt.columns, name=f"serial {args.port}")
    server = LiveServer(source, modbus=None, http=parse_address(args.http, 8050, what="http"),
                        historian=args.historian, commit_interval=args.commit_interval,
                        allow_remote=args.allow_remote,
                        meta={"port": args.port, "baud": args.baud, "format": list(fmt.fields)})

    async def main() -> None:
        loop = asyncio.get_running_loop()

        def bad(n: int) -> None:
            source.lines_bad += n

        br = SerialBridge(args.port, args.baud, fmt,
                          on_rows=lambda rows: loop.call_soon_threadsafe(source.ingest, rows),
                          on_bad=lambda n: loop.call_soon_threadsafe(bad, n))
        print(f"serial {args.port} @ {args.baud} baud, fields {','.join(fmt.fields)}", flush=True)
        br.start()
        try:
            await server.serve_forever(banner=lambda s: print(s, flush=True))
        finally:
            br.close()

    asyncio.run(main())
    return 0
