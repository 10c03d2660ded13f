"""Serial bridge: CSV telemetry lines a real device prints -> historian and dashboard.

A format is a comma-separated list of field names, one per value in a record:

``t_ms`` / ``t`` / ``t_us``
    the device's time stamp in milliseconds / seconds / microseconds (stored as ``t`` in s);
    without one, the host's arrival time (seconds since the bridge started) is used;
``_``
    a value to ignore;
any other identifier
    a signal, stored under that name (``theta``, ``theta_dot``, ``phi_dot``, ``u``, ``mode``...).

The default format is ``t_ms,theta,theta_dot,phi_dot,u,mode`` (one record per line, ``mode``
0 = stabilizer, 1 = swing-up).  The preset ``001`` reads the thesis firmware's display output
(appendix A.2, lines 275-284): ``theta,phi_dot,u_swing,theta_dot,u_stab`` with records separated
by a space, not a newline (``Serial.print(" ")``).

Malformed records (wrong field count, non-numbers) are counted and skipped, never fatal.
"""

from __future__ import annotations

import math
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ParameterError, PendulabError

__all__ = ["TelemetryFormat", "FORMATS", "SerialBridge", "BridgeError"]

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_TIME = {"t": 1.0, "t_ms": 1e-3, "t_us": 1e-6}


class BridgeError(PendulabError, OSError):
    """The serial port cannot be opened or read."""


@dataclass(frozen=True)
class TelemetryFormat:
    """How to split and name a device's telemetry.

    Parameters
    ----------
    fields : tuple of str
        One name per value (see the module docstring).
    record_sep : str
        Record separator (``"\\n"``; ``" "`` for the 001 firmware).
    """

    fields: tuple[str, ...]
    record_sep: str = "\n"

    def __post_init__(self) -> None:
        if not self.fields:
            raise ParameterError("telemetry format: at least one field")
        seen = set()
        for f in self.fields:
            if f != "_" and not _IDENT.match(f):
                raise ParameterError(f"telemetry format: field {f!r} is not a plain identifier")
            if f != "_" and f in seen:
                raise ParameterError(f"telemetry format: field {f!r} appears twice")
            seen.add(f)
        if len([f for f in self.fields if f in _TIME]) > 1:
            raise ParameterError("telemetry format: at most one time field (t, t_ms or t_us)")
        if not self.record_sep:
            raise ParameterError("telemetry format: empty record separator")

    @classmethod
    def parse(cls, spec: str, record_sep: str | None = None) -> TelemetryFormat:
        """From ``"t_ms,theta,..."`` or a preset name (``default``, ``001``)."""
        if spec in FORMATS:
            f = FORMATS[spec]
            return f if record_sep is None else cls(f.fields, record_sep)
        fields = tuple(s.strip() for s in spec.split(","))
        return cls(fields, "\n" if record_sep is None else record_sep)

    @property
    def time_field(self) -> str | None:
        """The time stamp field, if any."""
        return next((f for f in self.fields if f in _TIME), None)

    @property
    def columns(self) -> tuple[str, ...]:
        """Signals stored (without the time field and ``_``)."""
        return tuple(f for f in self.fields if f != "_" and f not in _TIME)

    def parse_record(self, text: str, t_host: float) -> dict[str, float] | None:
        """One record -> ``{"t": s, signal: value...}``; None if malformed or empty."""
        text = text.strip().strip(",")
        if not text:
            return None
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != len(self.fields):
            return None
        out: dict[str, float] = {}
        try:
            for name, p in zip(self.fields, parts, strict=True):
                if name == "_":
                    continue
                v = float(p)
                if not math.isfinite(v):
                    return None
                if name in _TIME:
                    out["t"] = v * _TIME[name]
                else:
                    out[name] = v
        except ValueError:
            return None
        out.setdefault("t", t_host)
        return out


FORMATS = {
    "default": TelemetryFormat(("t_ms", "theta", "theta_dot", "phi_dot", "u", "mode")),
    "001": TelemetryFormat(("theta", "phi_dot", "u_swing", "theta_dot", "u_stab"), record_sep=" "),
}


class SerialBridge:
    """Read telemetry from a serial port (pyserial) in a thread and hand parsed rows on.

    Parameters
    ----------
    port : str
        Device or pyserial URL (``/dev/ttyUSB0``, ``/dev/pts/5``, ``loop://``).
    baud : int
        Baud rate.
    fmt : TelemetryFormat
        How to parse.
    on_rows : callable
        Called (from the reader thread) with a list of parsed rows.
    on_bad : callable, optional
        Called with the count of malformed records in each read.
    """

    def __init__(self, port: str, baud: int, fmt: TelemetryFormat,
                 on_rows: Callable[[list[dict[str, float]]], object],
                 on_bad: Callable[[int], object] | None = None) -> None:
        try:
            import serial
        except ImportError:
            raise BridgeError("the serial bridge needs pyserial: pip install 'pendulab[live]' "
                              "(or pip install pyserial)") from None
        self.fmt = fmt
        self.on_rows = on_rows
        self.on_bad = on_bad
        try:
            self._ser = serial.serial_for_url(port, baudrate=baud, timeout=0.05)
        except (serial.SerialException, ValueError) as exc:
            raise BridgeError(f"cannot open serial port {port!r}: {exc}") from None
        self.port = port
        self._t0 = time.monotonic()
        self._buf = ""
        self.records = 0
        self.bad = 0
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._reader, name="pendulab-serial", daemon=True)

    def start(self) -> SerialBridge:
        """Start the reader thread."""
        self._thread.start()
        return self

    def feed(self, text: str) -> list[dict[str, float]]:
        """Split ``text`` (appended to what is buffered) into parsed rows; keeps the tail."""
        self._buf += text
        *records, self._buf = self._buf.split(self.fmt.record_sep)
        if len(self._buf) > 4096:  # a device that never sends a separator
            self._buf = ""
            self.bad += 1
        t = time.monotonic() - self._t0
        rows, bad = [], 0
        for rec in records:
            if not rec.strip():
                continue
            r = self.fmt.parse_record(rec, t)
            if r is None:
                bad += 1
            else:
                rows.append(r)
        self.records += len(rows)
        self.bad += bad
        if bad and self.on_bad is not None:
            self.on_bad(bad)
        return rows

    def _reader(self) -> None:
        try:
            while not self._stop.is_set():
                data = self._ser.read(self._ser.in_waiting or 1)
                if not data:
                    continue
                rows = self.feed(data.decode("ascii", errors="replace").replace("\r", ""))
                if rows:
                    self.on_rows(rows)
        except BaseException as exc:  # noqa: BLE001 - reported through .error
            if not self._stop.is_set():
                self.error = exc

    def close(self) -> None:
        """Stop reading and close the port."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(2.0)
        self._ser.close()
