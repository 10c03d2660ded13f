"""Live-server benchmark (run by hand; prints JSON).

One ``python -m pendulab serve`` subprocess serves the built-in 001 scenario at 1 kHz with
Modbus, the dashboard and the historian logging every sample, for ``--duration`` seconds, while
this process loads it like a SCADA would: ``--clients`` Modbus clients each polling 14 registers
at ``--poll-hz`` and one dashboard WebSocket.  Reported:

- ``loop``: ticks, missed deadlines (a 10 ms tick that woke > 10 ms late) and their fraction;
  ``os_baseline`` is the same count for a bare ``asyncio.sleep(0.01)`` loop here, before the
  run, i.e. what the machine's scheduler alone costs;
- ``modbus``: read round-trip p50/p99/max over all clients, requests, errors;
- ``dashboard``: WebSocket messages per second (configured 25);
- ``historian``: rows in the file after a graceful stop vs control periods run (lost = 0 is the
  requirement), rows/s, and the raw insert capacity of one Historian fed as fast as possible;
- ``missed_deadlines_ratio``: the loop's missed-deadline fraction divided by the bare loop's
  (``os_baseline``) on the same host (a baseline of 0 is floored at one tick, and said so);
- ``pipelined``: one Modbus TCP connection sending ``--batch`` FC3 requests per segment for
  ``--pipeline-seconds``: answers per second (every request answered, in order);
- ``flood``: ``--flood`` connection attempts at once against the connection cap: accepted,
  closed by the cap, and the loop's missed deadlines during the flood;
- ``hil``: the generated firmware built with gcc as a virtual MCU on a socat pty pair,
  ``pendulab hil`` for ``--hil-seconds``: round trip p50/p99/max, jitter (std), late fraction.

Usage::

    python benchmarks/bench_live.py            # 60 s
    python benchmarks/bench_live.py --duration 10
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


async def _os_baseline(seconds: float, period: float = 0.01) -> dict:
    n = missed = 0
    late = []
    deadline = time.monotonic() + period
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        await asyncio.sleep(max(deadline - time.monotonic(), 0))
        lt = time.monotonic() - deadline
        late.append(lt)
        n += 1
        missed += lt > period
        deadline += period
    return {"ticks": n, "missed": missed, "missed_fraction": missed / max(n, 1),
            "lateness_p99_ms": float(np.percentile(late, 99) * 1e3)}


async def _modbus_client(port: int, hz: float, until: float, rtts: list, errors: list) -> None:
    from pymodbus.client import AsyncModbusTcpClient

    c = AsyncModbusTcpClient("127.0.0.1", port=port, timeout=2)
    await c.connect()
    period = 1.0 / hz
    nxt = time.monotonic()
    while time.monotonic() < until:
        t0 = time.perf_counter()
        try:
            r = await c.read_holding_registers(300, count=14)
            if r.isError():
                errors.append(str(r))
            else:
                rtts.append(time.perf_counter() - t0)
        except Exception as exc:  # noqa: BLE001 - counted
            errors.append(repr(exc))
        nxt += period
        await asyncio.sleep(max(nxt - time.monotonic(), 0))
    c.close()


async def _ws_client(url: str, until: float, out: dict) -> None:
    import aiohttp

    n = 0
    async with aiohttp.ClientSession() as s:
        async with s.get(url.replace("/ws", "/")) as r:  # the page's CSRF token
            csrf = re.search(r'name="pendulab-csrf" content="([^"]+)"', await r.text()).group(1)
        ws = await s.ws_connect(f"{url}?csrf={csrf}")
        t0 = time.monotonic()
        while time.monotonic() < until:
            try:
                await asyncio.wait_for(ws.receive(), timeout=max(until - time.monotonic(), 0.01))
                n += 1
            except TimeoutError:
                break
        out["messages"] = n
        out["seconds"] = time.monotonic() - t0
        await ws.close()


async def _pipelined(port: int, seconds: float, batch: int) -> dict:
    """Requests per second on one connection with ``batch`` requests in each segment."""
    import struct

    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    req = b"".join(struct.pack(">HHHBBHH", i, 0, 6, 1, 3, 300, 14) for i in range(batch))
    resp_len = 9 + 28
    n = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        writer.write(req)
        await reader.readexactly(resp_len * batch)
        n += batch
    dt = time.perf_counter() - t0
    writer.close()
    return {"batch": batch, "requests": n, "seconds": dt, "requests_per_s": n / dt}


async def _flood(port: int, n: int) -> dict:
    """Open ``n`` connections at once; count the ones the server keeps vs closes."""
    socks = []
    failed = 0
    for _ in range(n):
        try:
            socks.append(await asyncio.wait_for(asyncio.open_connection("127.0.0.1", port), 2.0))
        except (OSError, TimeoutError):
            failed += 1
    await asyncio.sleep(0.5)
    closed = 0
    for r, w in socks:
        try:
            if await asyncio.wait_for(r.read(1), 0.01) == b"":
                closed += 1
        except TimeoutError:
            pass
        w.close()
    return {"attempts": n, "connect_failed": failed, "closed_by_server": closed,
            "kept_open": len(socks) - closed}


def _hil(seconds: float) -> dict:
    """The HIL round trip with the generated firmware as a virtual MCU on a pty pair."""
    import shutil
    import warnings

    if not (shutil.which("gcc") and shutil.which("socat")):
        return {"skipped": "needs gcc and socat"}
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from pendulab.codegen import generate
    from pendulab.live.hil import HILOptions, run_hil
    from pendulab.sim.scenario import load_scenario

    sc = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "reaction-wheel-swingup.toml",
                       ["initial.theta=0.1"])
    with tempfile.TemporaryDirectory() as d:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            generate(sc, target="c", hil=True).write(d, force=True)
        exe = Path(d) / "mcu"
        subprocess.run(["gcc", "-std=c99", "-O2", "-o", str(exe), *map(str, Path(d).glob("*.c")), "-lm"],
                       check=True)
        a, b = Path(d) / "mcu.pty", Path(d) / "host.pty"
        socat = subprocess.Popen(["socat", f"pty,raw,echo=0,link={a}", f"pty,raw,echo=0,link={b}"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for _ in range(100):
                if a.exists() and b.exists():
                    break
                time.sleep(0.05)
            mcu = subprocess.Popen([str(exe), str(a)], stderr=subprocess.DEVNULL)
            try:
                res = run_hil(sc, HILOptions(port=str(b), duration=seconds, silence=1.0))
            finally:
                mcu.terminate()
                mcu.wait(10)
        finally:
            socat.terminate()
            socat.wait(10)
    s = res.summary()
    return {k: s[k] for k in ("samples", "replies", "late", "late_fraction", "bad_frames", "safe_state",
                              "round_trip_ms", "period_start_lateness_ms", "max_abs_angle_last_s")}


def _historian_capacity(seconds: float = 3.0) -> dict:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from pendulab.live.historian import Historian

    with tempfile.TemporaryDirectory() as d:
        h = Historian(Path(d) / "cap.sqlite", ["theta", "theta_dot", "phi_dot", "V_cmd", "V", "mode"],
                      commit_interval=0.5)
        k = 0
        t0 = time.perf_counter()
        vals = {c: np.zeros(10) for c in h.columns}
        while time.perf_counter() - t0 < seconds:
            h.add(np.arange(k, k + 10) * 1e-3, vals)
            k += 10
        h.close()
        dt = time.perf_counter() - t0
        return {"rows": h.rows_written, "rows_per_s": h.rows_written / dt, "queued": k}


async def _run(args) -> dict:
    out: dict = {"duration_s": args.duration, "clients": args.clients, "poll_hz": args.poll_hz}
    out["os_baseline"] = await _os_baseline(min(10.0, args.duration))
    tmp = tempfile.mkdtemp(prefix="pendulab-bench-")
    db = Path(tmp) / "bench.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendulab", "serve", "--modbus", "127.0.0.1:0", "--http",
         "127.0.0.1:0", "--historian", str(db), "--commit-interval", "0.5"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")},
    )
    mb = http = None
    for line in proc.stdout:
        if m := re.match(r"modbus tcp://127\.0\.0\.1:(\d+)", line):
            mb = int(m.group(1))
        if m := re.match(r"dashboard http://127\.0\.0\.1:(\d+)/", line):
            http = int(m.group(1))
        if line.strip() == "ready":
            break
    try:
        import aiohttp

        until = time.monotonic() + args.duration
        rtts: list[float] = []
        errors: list[str] = []
        ws: dict = {}
        await asyncio.gather(
            *[_modbus_client(mb, args.poll_hz, until, rtts, errors) for _ in range(args.clients)],
            _ws_client(f"http://127.0.0.1:{http}/ws", until, ws),
        )
        state_url = f"http://127.0.0.1:{http}/api/state"
        async with aiohttp.ClientSession() as s, s.get(state_url) as r:
            st = await r.json()
        out["pipelined"] = await _pipelined(mb, args.pipeline_seconds, args.batch)
        async with aiohttp.ClientSession() as s, s.get(state_url) as r:
            before = await r.json()
        out["flood"] = await _flood(mb, args.flood)
        await asyncio.sleep(1.0)
        async with aiohttp.ClientSession() as s, s.get(state_url) as r:
            after = await r.json()
        out["flood"]["missed_deadlines_during"] = after["missed"] - before["missed"]
        out["flood"]["ticks_during"] = after["ticks"] - before["ticks"]
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(30)
        proc.stdout.close()
    r = np.array(rtts) * 1e3
    out["loop"] = {"ticks": st["ticks"], "missed": st["missed"],
                   "missed_fraction": st["missed"] / max(st["ticks"], 1), "sim_time_s": st["t"]}
    out["modbus"] = {"requests": len(rtts), "errors": len(errors),
                     "rtt_p50_ms": float(np.percentile(r, 50)), "rtt_p99_ms": float(np.percentile(r, 99)),
                     "rtt_max_ms": float(r.max()),
                     "requests_per_s": len(rtts) / args.duration}
    out["dashboard"] = {"messages": ws.get("messages", 0),
                        "updates_per_s": ws.get("messages", 0) / max(ws.get("seconds", 1), 1e-9)}
    con = sqlite3.connect(db)
    n, tmax = con.execute("SELECT COUNT(*), MAX(t) FROM samples").fetchone()
    con.close()
    expected = int(round(tmax / 1e-3)) + 1
    out["historian"] = {"rows": n, "expected_from_t": expected, "lost": expected - n,
                        "rows_per_s": n / max(st["t"], 1e-9), "capacity": _historian_capacity()}
    base = out["os_baseline"]
    floor = base["missed_fraction"] == 0
    base_frac = max(base["missed_fraction"], 1 / max(base["ticks"], 1))
    out["missed_deadlines_ratio"] = {"loop_fraction": out["loop"]["missed_fraction"],
                                     "bare_loop_fraction": base["missed_fraction"],
                                     "ratio": out["loop"]["missed_fraction"] / base_frac,
                                     "baseline_floored_at_one_tick": floor}
    out["hil"] = _hil(args.hil_seconds)
    return out


def main(cmdline: list[str] | None = None) -> int:
    """Run the benchmark and print JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--clients", type=int, default=10)
    p.add_argument("--poll-hz", type=float, default=50.0)
    p.add_argument("--batch", type=int, default=50, help="pipelined requests per TCP segment")
    p.add_argument("--pipeline-seconds", type=float, default=5.0)
    p.add_argument("--flood", type=int, default=2000, help="connection attempts at once")
    p.add_argument("--hil-seconds", type=float, default=5.0)
    args = p.parse_args(cmdline)
    print(json.dumps(asyncio.run(_run(args)), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
