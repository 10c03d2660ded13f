"""Historian: every logged sample to SQLite (WAL), batched commits, CSV/Parquet export.

Schema (one database may hold several runs)::

    runs(id INTEGER PRIMARY KEY, started REAL, source TEXT, name TEXT, columns TEXT, meta TEXT)
    samples(run INTEGER, t REAL, wall REAL, <one REAL column per signal>)
    audit(run INTEGER, wall REAL, t REAL, source TEXT, peer TEXT, field TEXT, old TEXT,
          new TEXT, ok INTEGER, reason TEXT)

``audit`` is the trail of operator writes and refusals (Modbus and dashboard): Unix time,
simulated time, where it came from (``modbus``, ``modbus-rtu``, ``http``), the peer address,
the field or register, the old and new values (JSON text) and, for a refusal, why.

``columns`` is the JSON list of the run's signal names (e.g. ``theta, theta_dot, phi_dot, u_cmd,
u, mode``); signals a later run adds become new nullable columns.  ``wall`` is the Unix time at
which the sample's block was produced.

The writer runs in its own thread: producers (the real-time loop, the serial bridge) only append
blocks to an unbounded queue, so nothing is dropped and the loop never waits for the disk; the
thread inserts what arrived and commits every ``commit_interval`` seconds.  After a crash
(even ``kill -9``) everything committed - all samples older than about one commit interval -
is in the file (WAL mode, ``synchronous=NORMAL``).
"""

from __future__ import annotations

import json
import math
import queue
import re
import sqlite3
import threading
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError, PendulabError

if TYPE_CHECKING:
    import numpy.typing as npt
    import pandas as pd

__all__ = ["Historian", "HistoryError", "read_history", "read_audit", "history_summary", "export_history"]

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class HistoryError(PendulabError, ValueError):
    """A historian file is missing, not a pendulab history, or cannot be exported."""


class Historian:
    """Write blocks of samples to SQLite from a background thread.

    Parameters
    ----------
    path : str or Path
        Database file (created if missing).
    columns : sequence of str
        Signal names of this run (SQL identifiers).
    rate : float or None
        Samples per second to keep (decimating the source); None keeps every sample.
    source_dt : float
        The source's sample period, s (for ``rate``).
    commit_interval : float
        Seconds between commits.
    """

    def __init__(self, path: str | Path, columns: Iterable[str], *, rate: float | None = None,
                 source_dt: float = 0.0, commit_interval: float = 0.5, name: str = "", source: str = "sim",
                 meta: dict | None = None) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        for c in self.columns:
            if not _IDENT.match(c) or c.lower() in ("run", "t", "wall"):
                raise ParameterError(f"historian column name {c!r} is not a plain identifier")
        if not commit_interval > 0:
            raise ParameterError(f"commit_interval must be > 0 s, got {commit_interval}")
        self.commit_interval = float(commit_interval)
        self.every = 1
        if rate is not None:
            if not rate > 0:
                raise ParameterError(f"historian rate must be > 0 Hz, got {rate}")
            if source_dt > 0:
                self.every = max(int(round(1.0 / (rate * source_dt))), 1)
        self._phase = 0
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self.rows_queued = 0
        self.rows_written = 0
        self.events_written = 0
        self.commits = 0
        self.error: BaseException | None = None
        con = sqlite3.connect(self.path)
        try:
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("CREATE TABLE IF NOT EXISTS runs (id INTEGER PRIMARY KEY, started REAL, "
                        "source TEXT, name TEXT, columns TEXT, meta TEXT)")
            con.execute("CREATE TABLE IF NOT EXISTS samples (run INTEGER, t REAL, wall REAL)")
            have = {r[1] for r in con.execute("PRAGMA table_info(samples)")}
            for c in self.columns:
                if c not in have:
                    con.execute(f'ALTER TABLE samples ADD COLUMN "{c}" REAL')
            con.execute("CREATE INDEX IF NOT EXISTS samples_run_t ON samples(run, t)")
            con.execute("CREATE TABLE IF NOT EXISTS audit (run INTEGER, wall REAL, t REAL, source TEXT, "
                        "peer TEXT, field TEXT, old TEXT, new TEXT, ok INTEGER, reason TEXT)")
            cur = con.execute("INSERT INTO runs (started, source, name, columns, meta) VALUES (?,?,?,?,?)",
                              (time.time(), source, name, json.dumps(self.columns),
                               json.dumps(meta or {})))
            assert cur.lastrowid is not None  # always set after a successful INSERT
            self.run_id = int(cur.lastrowid)
            con.commit()
        finally:
            con.close()
        cols = ", ".join(f'"{c}"' for c in ["run", "t", "wall", *self.columns])
        self._sql = f"INSERT INTO samples ({cols}) VALUES ({', '.join('?' * (len(self.columns) + 3))})"
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._worker, name="pendulab-historian", daemon=True)
        self._thread.start()

    # ---------------------------------------------------------------- producer side
    def add(self, t: npt.ArrayLike, values: dict[str, Any]) -> None:
        """Queue a block: ``t`` (N,) and one (N,) array per column (missing -> NULL)."""
        t = np.asarray(t, dtype=float)
        n = t.size
        if n == 0:
            return
        idx = np.arange((-self._phase) % self.every, n, self.every)
        self._phase = (self._phase + n) % self.every
        if idx.size == 0:
            return
        block = np.full((idx.size, len(self.columns) + 1), np.nan)
        block[:, 0] = t[idx]
        for j, c in enumerate(self.columns):
            v = values.get(c)
            if v is not None:
                block[:, j + 1] = np.asarray(v, dtype=float)[idx]
        self.rows_queued += idx.size
        self._q.put((time.time(), block))

    def add_stepper_chunk(self, chunk: dict[str, np.ndarray], state_names: Sequence[str],
                          input_name: str) -> None:
        """Queue a :meth:`Stepper.advance` log (states, ``<input>_cmd``, ``<input>``, ``mode``)."""
        vals: dict[str, Any] = {nm: chunk["x"][:, i] for i, nm in enumerate(state_names)}
        vals[f"{input_name}_cmd"] = chunk["u_cmd"]
        vals[input_name] = chunk["u"]
        vals["mode"] = chunk["mode"]
        self.add(chunk["t"], vals)

    def add_event(self, ev: dict[str, Any]) -> None:
        """Queue one audit event (see :meth:`pendulab.live.loop.LiveLoop.audit`)."""
        self._q.put(("audit", ev))

    # ---------------------------------------------------------------- writer thread
    def _worker(self) -> None:
        try:
            con = sqlite3.connect(self.path, check_same_thread=False)
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("PRAGMA synchronous=NORMAL")
        except BaseException as exc:  # noqa: BLE001 - reported through .error
            self.error = exc
            return
        last_commit = time.monotonic()
        pending = 0
        events = 0
        try:
            while True:
                timeout = max(self.commit_interval - (time.monotonic() - last_commit), 0.0)
                try:
                    item = self._q.get(timeout=timeout if not self._stop.is_set() else 0.0)
                except queue.Empty:
                    item = None
                if item is not None and item[0] == "audit":
                    ev = item[1]
                    con.execute(_AUDIT_SQL, (self.run_id, ev["wall"], ev["t"], ev["source"], ev["peer"],
                                             ev["field"], json.dumps(ev["old"]), json.dumps(ev["new"]),
                                             int(bool(ev["ok"])), ev["reason"]))
                    pending += 1
                    events += 1
                elif item is not None:
                    wall, block = item
                    rows = [(self.run_id, float(r[0]), wall,
                             *[None if math.isnan(v) else float(v) for v in r[1:]]) for r in block]
                    con.executemany(self._sql, rows)
                    pending += len(rows)
                if pending and (time.monotonic() - last_commit >= self.commit_interval
                                or (item is None and self._stop.is_set())):
                    con.commit()
                    self.rows_written += pending - events
                    self.events_written += events
                    events = 0
                    self.commits += 1
                    pending = 0
                    last_commit = time.monotonic()
                elif not pending and time.monotonic() - last_commit >= self.commit_interval:
                    last_commit = time.monotonic()
                if item is None and self._stop.is_set():
                    break
        except BaseException as exc:  # noqa: BLE001 - reported through .error
            self.error = exc
        finally:
            con.close()

    def close(self, timeout: float = 10.0) -> None:
        """Flush everything queued, commit and stop the thread."""
        self._stop.set()
        self._thread.join(timeout)
        if self.error is not None:
            raise HistoryError(f"historian {self.path}: {self.error}")

    @property
    def backlog(self) -> int:
        """Rows queued but not yet committed."""
        return self.rows_queued - self.rows_written


_AUDIT_SQL = ("INSERT INTO audit (run, wall, t, source, peer, field, old, new, ok, reason) "
              "VALUES (?,?,?,?,?,?,?,?,?,?)")


def _connect_ro(path: str | Path) -> sqlite3.Connection:
    p = Path(path)
    if not p.is_file():
        raise HistoryError(f"history file not found: {p}")
    con = sqlite3.connect(f"file:{p}?mode=ro", uri=True)
    try:
        con.execute("SELECT id, columns FROM runs LIMIT 1").fetchall()
        con.execute("SELECT run, t FROM samples LIMIT 1").fetchall()
    except sqlite3.DatabaseError as exc:
        con.close()
        raise HistoryError(f"{p} is not a pendulab history file ({exc})") from None
    return con


def history_summary(path: str | Path) -> dict[str, Any]:
    """Runs in a history file with their sample counts and time ranges."""
    con = _connect_ro(path)
    try:
        runs = []
        for rid, started, source, name, columns in con.execute(
                "SELECT id, started, source, name, columns FROM runs ORDER BY id"):
            n, t0, t1 = con.execute("SELECT COUNT(*), MIN(t), MAX(t) FROM samples WHERE run=?",
                                    (rid,)).fetchone()
            runs.append({"run": rid, "started": started, "source": source, "name": name,
                         "columns": json.loads(columns), "samples": n, "t_first": t0, "t_last": t1,
                         "audit_events": _audit_count(con, rid)})
        return {"file": str(path), "runs": runs, "samples": sum(r["samples"] for r in runs)}
    finally:
        con.close()


def _has_audit(con: sqlite3.Connection) -> bool:
    q = "SELECT 1 FROM sqlite_master WHERE type='table' AND name='audit'"
    return con.execute(q).fetchone() is not None


def _audit_count(con: sqlite3.Connection, run: int) -> int:
    if not _has_audit(con):
        return 0
    return int(con.execute("SELECT COUNT(*) FROM audit WHERE run=?", (run,)).fetchone()[0])


def read_audit(path: str | Path, run: int | None = None) -> list[dict[str, Any]]:
    """The audit trail (writes and refusals), oldest first; ``run=None``: every run."""
    con = _connect_ro(path)
    try:
        if not _has_audit(con):
            return []
        q = "SELECT run, wall, t, source, peer, field, old, new, ok, reason FROM audit"
        args: tuple[int, ...] = ()
        if run is not None:
            q += " WHERE run=?"
            args = (run,)
        out = []
        for r in con.execute(q + " ORDER BY rowid", args):
            out.append({"run": r[0], "wall": r[1], "t": r[2], "source": r[3], "peer": r[4],
                        "field": r[5], "old": json.loads(r[6]), "new": json.loads(r[7]),
                        "ok": bool(r[8]), "reason": r[9]})
        return out
    finally:
        con.close()


def read_history(path: str | Path, run: int | None = None) -> pd.DataFrame:
    """Samples as a ``pandas.DataFrame`` (columns ``run, t, wall`` and the run's signals).

    ``run=None`` reads every run (signals a run does not have are NaN).
    """
    import pandas as pd

    con = _connect_ro(path)
    try:
        args: tuple[int, ...]
        if run is None:
            cols = [r[1] for r in con.execute("PRAGMA table_info(samples)")]
            q, args = "SELECT * FROM samples ORDER BY run, rowid", ()
        else:
            row = con.execute("SELECT columns FROM runs WHERE id=?", (run,)).fetchone()
            if row is None:
                raise HistoryError(f"run {run} not in {path}")
            cols = ["run", "t", "wall", *json.loads(row[0])]
            q = "SELECT " + ", ".join(f'"{c}"' for c in cols) + " FROM samples WHERE run=? ORDER BY rowid"
            args = (run,)
        df = pd.DataFrame(con.execute(q, args).fetchall(), columns=cols)
        return df.astype({c: float for c in cols if c not in ("run",)})
    finally:
        con.close()


def export_history(path: str | Path, out: str | Path, run: int | None = None) -> dict[str, Any]:
    """Write a history (or one run) to ``out`` (.csv or .parquet); returns what was written."""
    out = Path(out)
    df = read_history(path, run)
    suffix = out.suffix.lower()
    if suffix == ".csv":
        df.to_csv(out, index=False)
    elif suffix in (".parquet", ".pq"):
        try:
            df.to_parquet(out, index=False)
        except ImportError as exc:
            raise HistoryError(f"Parquet export needs pyarrow: pip install pyarrow ({exc})") from None
    else:
        raise HistoryError(f"export format from the file name: .csv or .parquet, got {out.name!r}")
    return {"file": str(out), "rows": len(df), "columns": list(df.columns)}
