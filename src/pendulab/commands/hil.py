"""``pendulab hil``: hardware-in-the-loop -- the plant in real time here, the controller on a device."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._common import Subparsers

EPILOG = """\
examples:
  pendulab codegen examples/reaction-wheel-swingup.toml --target c --hil --out fw
  gcc -std=c99 -O2 -o fw/mcu fw/*.c -lm          # a virtual MCU on this host
  socat pty,raw,echo=0,link=/tmp/mcu pty,raw,echo=0,link=/tmp/host &
  fw/mcu /tmp/mcu &
  pendulab hil examples/reaction-wheel-swingup.toml --port /tmp/host --duration 10 --json
  pendulab hil examples/reaction-wheel-swingup.toml --port /dev/ttyUSB0 --baud 921600

The frame protocol (sensor readings out, command in) is documented in pendulab.codegen._hil
(python -c "import pendulab.codegen._hil as h; help(h)").
"""


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        "hil",
        help="hardware-in-the-loop: simulate the plant in real time against a device on a serial port",
        description="Run the scenario's plant in real time and exchange frames with a device over a "
        "serial port: every control period the plant's sensor readings (encoder counts, gyro and "
        "accelerometer values, in the layout of the generated <name>_input struct) go out and the "
        "device's command comes back.  The device runs the firmware `pendulab codegen --hil` "
        "generates.  A device that stays silent for --silence seconds, or a port that vanishes, "
        "puts the plant in the safe state (actuator off) and says which.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", metavar="SCENARIO.toml")
    p.add_argument("--port", required=True, help="serial device or pyserial URL, e.g. /dev/ttyUSB0")
    p.add_argument("--baud", type=int, default=921600, help="baud rate (default 921600)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override a scenario key, e.g. --set initial.theta=0.1 (repeatable)")
    p.add_argument("--duration", metavar="S", type=float, default=None,
                   help="seconds to run (default: the scenario's run.duration)")
    p.add_argument("--reply-timeout", metavar="S", type=float, default=None,
                   help="wait this long for each command (default: one control period)")
    p.add_argument("--silence", metavar="S", type=float, default=0.2,
                   help="no valid command for this long trips the safe state (default 0.2 s)")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..live.hil import HILOptions, run_hil
    from ..sim.scenario import load_scenario
    from ._common import emit_json

    sc = load_scenario(args.scenario, args.overrides)
    opts = HILOptions(port=args.port, baud=args.baud, duration=args.duration,
                      reply_timeout=args.reply_timeout, silence=args.silence)
    res = run_hil(sc, opts, progress=None if args.json else lambda s: print(s, flush=True))
    if args.json:
        emit_json(res.summary())
    else:
        for line in res.lines():
            print(line)
    return 0 if res.safe_state is None else 3
