"""``pendulab serve``: a scenario's closed loop in real time behind Modbus (TCP, RTU) and a dashboard."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..live.server import ServeOptions
    from ._common import Subparsers

EPILOG = """\
examples:
  pendulab serve examples/reaction-wheel-swingup.toml
  pendulab serve --historian run.sqlite --historian-rate 1000
  pendulab serve --register-map 001 --unit-id 1          # 001's own 16-bit ESP32 map
  pendulab serve --rtu /dev/ttyUSB0 --baud 19200 --parity E --modbus off
  pendulab serve plant.toml --modbus 127.0.0.1:1502 --http 127.0.0.1:8080 --read-only
  pendulab serve plant.toml --http 0.0.0.0:8050 --allow-remote   # prints a write token

Without a scenario file the built-in 001 reaction-wheel rig is served (hanging; it swings up
and an LQR stabilizer catches it).  Register maps: pendulab serve --registers [--register-map
001] (float map: float32, high word first, e.g. mbpoll -0 -r 300 -c 1 -t 4:float -B -p 5020
127.0.0.1 reads the angle in degrees; 001 map: mbpoll -0 -r 300 -c 5 -t 4 -p 5020 127.0.0.1).
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``serve``."""
    p.add_argument("scenario", nargs="?", metavar="SCENARIO.toml",
                   help="scenario file (default: the built-in 001 reaction-wheel rig)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override a scenario key, e.g. --set initial.theta=0.1 (repeatable)")
    g = p.add_argument_group("Modbus")
    g.add_argument("--modbus", metavar="HOST:PORT", default="127.0.0.1:5020",
                   help="Modbus TCP address (default 127.0.0.1:5020; 'off' to disable)")
    g.add_argument("--rtu", metavar="PORT", help="also serve Modbus RTU on this serial port")
    g.add_argument("--baud", type=int, default=19200, help="RTU baud rate (default 19200)")
    g.add_argument("--parity", choices=("N", "E", "O"), default="E",
                   help="RTU parity (default E; N uses two stop bits)")
    g.add_argument("--register-map", choices=("float", "001"), default="float",
                   help="float: float32 pairs (default); 001: 001's signed 16-bit ESP32 map")
    g.add_argument("--word-order", choices=("ABCD", "CDAB"), default="ABCD",
                   help="float map: ABCD high word first (default), CDAB low word first")
    g.add_argument("--unit-id", type=int, default=1, help="unit id answered, 1..247 (default 1)")
    g.add_argument("--max-connections", type=int, default=16,
                   help="simultaneous Modbus TCP clients (default 16)")
    g.add_argument("--idle-timeout", metavar="S", type=float, default=60.0,
                   help="disconnect a Modbus TCP client silent this long (default 60 s)")
    g.add_argument("--remote", action="store_true",
                   help="start in remote mode: heartbeat watchdog armed (register 1 must be written)")
    g.add_argument("--watchdog", metavar="S", type=float, default=2.0,
                   help="heartbeat timeout in remote mode (default 2 s)")
    g.add_argument("--heartbeat", choices=("any", "counter"), default="any",
                   help="any: every heartbeat write feeds the watchdog (default); counter: only a "
                   "changed value does")
    p.add_argument("--http", metavar="HOST:PORT", default="127.0.0.1:8050",
                   help="dashboard address (default 127.0.0.1:8050; 'off' to disable)")
    p.add_argument("--historian", metavar="FILE", help="log every sample and write to this SQLite file")
    p.add_argument("--historian-rate", metavar="HZ", type=float, default=None,
                   help="samples per second logged (default: every control period)")
    p.add_argument("--commit-interval", metavar="S", type=float, default=0.5,
                   help="historian commit period (default 0.5 s)")
    p.add_argument("--read-only", action="store_true", help="refuse every write (Modbus and dashboard)")
    p.add_argument("--realtime-factor", metavar="X", type=float, default=1.0,
                   help="simulated seconds per wall second (default 1)")
    p.add_argument("--tick", metavar="S", type=float, default=0.01,
                   help="wall-clock pacing period (default 0.01 s: 10 steps at 1 kHz)")
    p.add_argument("--allow-remote", action="store_true",
                   help="allow binding beyond loopback (dashboard writes then need the printed token)")
    p.add_argument("--token", help="dashboard write token, >= 16 characters (default: random when "
                   "bound beyond loopback)")
    p.add_argument("--allowed-host", metavar="NAME", action="append", default=[], dest="allowed_hosts",
                   help="a host name the dashboard answers to besides IP addresses and localhost")
    p.add_argument("--push", metavar="RAD_S", type=float, default=0.5,
                   help="angle-rate change of the push command (default 0.5 rad/s)")
    p.add_argument("--stability-check", choices=("sampled", "continuous", "off"), default="sampled",
                   help="gain writes must stabilize the linear loop: sampled (ZOH at the control "
                   "period, default), continuous (eig(A - BK)) or off (ranges only)")
    p.add_argument("--registers", action="store_true",
                   help="print this scenario's Modbus register map and exit")
    p.add_argument("--json", action="store_true", help="with --registers: machine-readable output")
    p.add_argument("--update-rate", metavar="HZ", type=float, default=25.0,
                   help="dashboard updates per second (default 25)")


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "serve",
        help="run a scenario in real time behind Modbus TCP/RTU and a browser dashboard",
        description="Run a scenario's closed loop paced to wall-clock time (the simulator's "
        "Stepper at the scenario's rate), serve it on Modbus TCP and optionally RTU, and on a "
        "browser dashboard, and optionally log every sample and every write to SQLite.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(p)
    p.set_defaults(run=run)


def options(args: argparse.Namespace) -> ServeOptions:
    """The typed :class:`~pendulab.live.server.ServeOptions` of parsed arguments."""
    from ..live.server import RtuPort, ServeOptions, parse_address

    return ServeOptions(
        scenario=args.scenario, overrides=tuple(args.overrides),
        modbus=parse_address(args.modbus, 5020, what="modbus"),
        http=parse_address(args.http, 8050, what="http"),
        rtu=RtuPort(args.rtu, args.baud, args.parity) if args.rtu else None,
        register_map=args.register_map, word_order=args.word_order, unit_id=args.unit_id,
        max_connections=args.max_connections, idle_timeout=args.idle_timeout,
        historian=args.historian, historian_rate=args.historian_rate,
        commit_interval=args.commit_interval, read_only=args.read_only,
        realtime_factor=args.realtime_factor, tick=args.tick, allow_remote=args.allow_remote,
        token=args.token, allowed_hosts=tuple(args.allowed_hosts), remote=args.remote,
        watchdog_timeout=args.watchdog, heartbeat_mode=args.heartbeat, push_amount=args.push,
        stability_check=args.stability_check, update_rate=args.update_rate,
    )


def _print_registers(args: argparse.Namespace) -> int:
    from ..live.server import register_table

    rows = register_table(args.scenario, args.overrides, layout=args.register_map,
                          word_order=args.word_order)
    if args.json:
        from ._common import emit_json

        emit_json(rows)
        return 0
    print(f"register map {args.register_map}"
          + (f", word order {args.word_order}" if args.register_map == "float" else ""))
    print("address  regs  type  access  name               unit    state / meaning")
    for r in rows:
        print(f"{r['address']:>7}  {r['registers']:>4}  {r['type']:<4}  {r['access']:<6}  "
              f"{r['name']:<17}  {r['unit']:<6}  {r['doc']}")
    if args.register_map == "float":
        order = "high word first (mbpoll -t 4:float -B)" if args.word_order == "ABCD" else \
            "low word first (mbpoll -t 4:float)"
        print(f"f32: IEEE-754 float32 in two registers, {order}; 0-based addresses (mbpoll -0)")
        print("the 001 map (--register-map 001) keeps 001's ESP32 layout: one signed 16-bit "
              "register per value (100 swing gain, 200+i gains, 300 deg, 301-302 rpm, 303-304 V, "
              "400-401 flags)")
    else:
        print("i16: signed 16-bit, two's complement (mbpoll -t 4 prints 65459 (-77); write a "
              "negative value v as 65536 + v); gains are integers as 001's firmware keeps them; "
              "measured values truncated toward zero, -32768 = not available; 0-based addresses "
              "(mbpoll -0)")
        print("the float map (default) carries the same quantities as float32 pairs")
    print("watchdog: in remote mode (reg 4 = 1) a heartbeat (reg 1) must arrive every "
          "watchdog_timeout; --heartbeat counter: only a changed value counts; the timer starts "
          "when the server listens")
    return 0


def run(args: argparse.Namespace) -> int:
    import logging

    from ..live.server import build_server, run_server

    if args.registers:
        return _print_registers(args)
    if not logging.getLogger("pendulab").handlers:
        h = logging.StreamHandler(sys.stderr)
        h.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%H:%M:%S"))
        logging.getLogger("pendulab").addHandler(h)
        logging.getLogger("pendulab").setLevel(logging.INFO)
    return run_server(build_server(options(args)))
