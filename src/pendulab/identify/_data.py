"""Data plumbing shared by the identifiers and estimators: CSV columns, time stamps, fit metrics.

Every check raises :class:`DataError` (a :class:`~pendulab.errors.ParameterError`, hence a
:class:`~pendulab.errors.PendulabError`) with a one-line message naming the problem, or warns
with :class:`DataWarning` when the data can still be used.
"""

from __future__ import annotations

import csv
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from .._arrays import as_1d
from ..errors import DataError, DataWarning, ParameterError, unknown

__all__ = [
    "DataError",
    "DataWarning",
    "CsvData",
    "read_csv",
    "parse_column_map",
    "as_1d",
    "check_time",
    "check_min_samples",
    "check_clipping",
    "nrmse",
    "fit_percent",
]


@dataclass(frozen=True)
class CsvData:
    """Numeric columns of a CSV file, by header name.

    Attributes
    ----------
    path : str
        File the data came from (for messages).
    columns : dict of str to numpy.ndarray
        Every column that parsed as numbers, by its header.
    """

    path: str
    columns: dict[str, np.ndarray]

    def get(self, name: str, mapping: Mapping[str, str] | None = None) -> np.ndarray:
        """Column for the logical signal *name*, through the column *mapping* if given.

        Raises
        ------
        DataError
            If the column is missing (the message lists the columns there are).
        """
        col = (mapping or {}).get(name, name)
        if col not in self.columns:
            close = unknown("column", col, tuple(self.columns))
            raise DataError(f"{self.path}: missing column for {name!r}: {close}")
        return self.columns[col]

    def has(self, name: str, mapping: Mapping[str, str] | None = None) -> bool:
        """Whether the logical signal *name* is present."""
        return (mapping or {}).get(name, name) in self.columns

    def column_name(self, name: str, mapping: Mapping[str, str] | None = None) -> str:
        """Header of the column used for the logical signal *name*."""
        return (mapping or {}).get(name, name)


def read_csv(path: str | Path) -> CsvData:
    """Read a CSV file with a header row; numeric columns only (``#`` lines are comments).

    Parameters
    ----------
    path : str or Path
        The file.

    Raises
    ------
    DataError
        If the file is missing, empty, or has rows of unequal length.
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: no such file")
    with p.open(newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.lstrip().startswith("#"))]
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if len(rows) < 2:
        raise DataError(f"{p}: needs a header row and at least one data row")
    header = [h.strip() for h in rows[0]]
    cols: dict[str, list[float]] = {h: [] for h in header}
    bad: set[str] = set()
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise DataError(f"{p}: row {i} has {len(r)} fields, the header has {len(header)}")
        for h, c in zip(header, r, strict=True):
            try:
                cols[h].append(float(c))
            except ValueError:
                bad.add(h)
    return CsvData(
        path=str(p), columns={h: np.asarray(v, dtype=float) for h, v in cols.items() if h not in bad}
    )


def parse_column_map(items: Sequence[str]) -> dict[str, str]:
    """Turn ``["t=time_s", "y=angle"]`` into ``{"t": "time_s", "y": "angle"}``."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ParameterError(f"--column expects NAME=COLUMN, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def check_min_samples(n: int, minimum: int, what: str) -> None:
    """Refuse fewer than *minimum* samples."""
    if n < minimum:
        raise DataError(f"too few samples for {what}: {n} (need at least {minimum})")


def check_time(
    t,
    *signals: np.ndarray,
    uneven: Literal["refuse", "resample", "allow"] = "refuse",
    rtol: float = 0.01,
) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Check time stamps (s): strictly increasing, and evenly spaced unless allowed.

    Parameters
    ----------
    t : array_like
        Time stamps, s.
    *signals : numpy.ndarray
        Signals sampled at *t* (resampled with them).
    uneven : {"refuse", "resample", "allow"}
        What to do when the step varies by more than *rtol*: raise, resample linearly onto a
        uniform grid of the median step (with a :class:`DataWarning` saying so), or accept.
    rtol : float
        Tolerated relative spread of the time step.

    Returns
    -------
    t, signals
        The (possibly resampled) time stamps and signals.

    Raises
    ------
    DataError
        Non-monotonic or repeated time stamps (always), or uneven ones with ``"refuse"``.
    """
    t = as_1d(t, "t (time)")
    check_min_samples(t.size, 3, "a time series")
    for s in signals:
        if s.shape != t.shape:
            raise DataError(f"signal has {s.size} samples but t has {t.size}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        raise DataError(
            f"time stamps are not strictly increasing at sample {k + 1} "
            f"(t = {t[k]:g} then {t[k + 1]:g} s); sort or de-duplicate the data"
        )
    h = float(np.median(dt))
    spread = float(np.max(np.abs(dt - h)) / h)
    if spread > rtol:
        if uneven == "refuse":
            raise DataError(
                f"time stamps are unevenly spaced (step {dt.min():g} to {dt.max():g} s, "
                f"median {h:g} s); resample the data or pass uneven='resample'"
            )
        if uneven == "resample":
            n = int(math.floor((t[-1] - t[0]) / h + 1e-9)) + 1
            tu = t[0] + h * np.arange(n)
            warnings.warn(
                f"time stamps are unevenly spaced (step {dt.min():g} to {dt.max():g} s); "
                f"resampled linearly onto a uniform {h:g} s grid ({n} samples)",
                DataWarning,
                stacklevel=2,
            )
            return tu, tuple(np.interp(tu, t, s) for s in signals)
    return t, tuple(signals)


def check_clipping(
    y: np.ndarray, name: str, *, run: int = 5, action: Literal["warn", "raise"] = "warn"
) -> bool:
    """Detect a saturated or clipped signal: a run of >= *run* samples stuck at its max or min.

    Returns ``True`` (after warning, or raising :class:`DataError` with ``action="raise"``)
    when the signal sits at its extreme value for *run* consecutive samples or more.
    """
    y = np.asarray(y, dtype=float)
    span = float(np.ptp(y)) if y.size else 0.0
    if span == 0.0:
        raise DataError(f"{name} is constant ({y[0] if y.size else 'empty'}); nothing to identify")
    for extreme, word in ((y.max(), "maximum"), (y.min(), "minimum")):
        at = np.abs(y - extreme) <= 1e-9 * span
        # longest run of consecutive samples at the extreme
        longest, cur = 0, 0
        for a in at:
            cur = cur + 1 if a else 0
            longest = max(longest, cur)
        if longest >= run:
            msg = (
                f"{name} looks saturated or clipped: {longest} consecutive samples at its "
                f"{word} {extreme:g}"
            )
            if action == "raise":
                raise DataError(msg)
            warnings.warn(msg, DataWarning, stacklevel=2)
            return True
    return False


def nrmse(y, yhat) -> float:
    """Normalized RMS error ``||y − ŷ|| / ||y − mean(y)||`` (0 is perfect)."""
    y = np.asarray(y, dtype=float)
    yhat = np.asarray(yhat, dtype=float)
    den = float(np.linalg.norm(y - y.mean()))
    if den == 0.0:
        return math.inf
    return float(np.linalg.norm(y - yhat) / den)


def fit_percent(y, yhat) -> float:
    """Fit in percent, ``100 (1 − NRMSE)`` (MATLAB's ``compare``; 100 is perfect)."""
    return 100.0 * (1.0 - nrmse(y, yhat))
