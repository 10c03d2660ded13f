"""Live operation: the closed loop in real time behind Modbus TCP and RTU, a browser dashboard,
a SQLite historian, a serial bridge for real devices and hardware-in-the-loop.

Modules (each imports its heavy dependency only when used):

- :mod:`~pendulab.live.registers` - the documented Modbus register maps (float32 pairs, or
  001's signed 16-bit layout), the watchdog rules;
- :mod:`~pendulab.live.loop` - :class:`LiveLoop`, the Stepper paced to wall-clock time, with
  validated writes and the heartbeat watchdog;
- :mod:`~pendulab.live.modbus` - the Modbus application layer and its TCP and RTU transports;
- :mod:`~pendulab.live.dashboard` - the aiohttp dashboard (assets bundled in ``static/``);
- :mod:`~pendulab.live.historian` - SQLite (WAL) logging and CSV/Parquet export;
- :mod:`~pendulab.live.bridge` - serial telemetry (pyserial) into the same historian/dashboard;
- :mod:`~pendulab.live.hil` - hardware-in-the-loop: the plant in real time against a device
  running the firmware ``pendulab codegen --hil`` generates;
- :mod:`~pendulab.live.server` - composition (:class:`ServeOptions`, :func:`build_server`).

Install the optional dependencies with ``pip install 'pendulab[live]'``.
"""

__all__: list[str] = []
