"""What ``identify`` and ``estimate`` share on the command line: the CSV flags of
:mod:`pendulab.records`, library messages translated to flags, each warning printed once."""

from __future__ import annotations

import argparse
import re
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

#: library parameters that are flags of these commands (``time_unit='ms'`` → ``--time-unit ms``)
_FLAGS = ("time_unit", "angle_unit", "angle_reference", "nan", "uneven", "gyro_unit", "gyro_range",
          "accel_unit", "accel_range", "damping", "criterion", "J", "mgl", "segment_periods")
_PARAM = re.compile(r"\b(" + "|".join(_FLAGS) + r")=(?:'([^']*)'|([\w.+\-]+))")
_COLUMN = re.compile(r"map it with (\w+)=([^\s)?]+)")
_PHRASES = {
    "pendulab.identify.friction.FrictionIdentifier": "pendulab identify friction",
    "validation records": "--validate records",
}


def cli_message(msg: str) -> str:
    """A library message with its parameter names as this command line's flags."""
    msg = _PARAM.sub(lambda m: f"--{m.group(1).replace('_', '-')} {m.group(2) or m.group(3)}", msg)
    msg = _COLUMN.sub(r"map it with --column \1=\2", msg)
    for a, b in _PHRASES.items():
        msg = msg.replace(a, b)
    return msg


def add_csv_args(p: argparse.ArgumentParser, *, time: bool = True, uneven: str | None = "error",
                 uneven_choices: tuple[str, ...] = ("resample", "error")) -> None:
    """``--column``, ``--nan`` and, for time series, ``--time-unit`` and ``--uneven``."""
    g = p.add_argument_group("CSV input")
    g.add_argument("--column", action="append", default=[], metavar="NAME=COL",
                   help="map a logical signal to a CSV column (repeatable)")
    g.add_argument("--nan", choices=("error", "drop", "interpolate"), default="error",
                   help="empty or NaN cells: refuse naming the first (default), drop the rows, "
                   "or interpolate linearly in time")
    if time:
        g.add_argument("--time-unit", choices=("s", "ms", "us"), default="s",
                       help="unit of the time column (default s)")
    if uneven is not None:
        g.add_argument("--uneven", choices=uneven_choices, default=uneven,
                       help="time steps off the median by more than 25 %% (missing rows): "
                       + ", ".join({"keep": "keep the real stamps", "resample": "resample onto "
                                    "the median step", "error": "refuse"}[c] for c in uneven_choices)
                       + f" (default {uneven})")


@contextmanager
def once(messages: list[str]) -> Iterator[None]:
    """Collect the warnings raised inside; show each distinct one once at the end (in flag
    terms) and append it to *messages* (for the JSON report)."""
    pending: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                yield
            finally:
                pending = list(caught)
    finally:
        seen: set[str] = set()
        for w in pending:
            text = cli_message(str(w.message))
            if text in seen:
                continue
            seen.add(text)
            messages.append(text)
            warnings.showwarning(text, w.category, w.filename, w.lineno)  # type: ignore[arg-type]


def report(build: Callable[[argparse.Namespace], Any], args: argparse.Namespace) -> tuple[Any, list[str]]:
    """``build(args)`` with library errors and warnings in flag terms, each warning once."""
    from ..errors import PendulabError

    msgs: list[str] = []
    with once(msgs):
        try:
            out = build(args)
        except PendulabError as exc:
            text = cli_message(str(exc))
            if text == str(exc):
                raise
            try:
                translated = type(exc)(text)
            except TypeError:  # an error class with another signature: keep it as it is
                raise exc from None
            raise translated from None
    return out, msgs
