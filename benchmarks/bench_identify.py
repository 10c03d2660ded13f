"""Speed of every ``pendulab identify`` command on a 60 000-sample problem; prints JSON.

Friction: six 10 s free-swing records at 1 kHz (4096-count encoder, noise, jitter, started
mid-swing), all seven damping laws compared.  Decay / step / arx: one 60 000-sample record.
Each command runs through ``pendulab.cli.main`` (CSV reading included) in a warm process:
one call first, then the timed repeats.  ``first_call_s`` is the first call of a fresh
process, which loads the compiled kernels from numba's on-disk cache (no compilation once
that cache exists).  Run by hand: ``make bench``.  Target: each command <= 2 s warm.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

TRUTH = {"w0": 6.5, "Fv_over_J": 0.05, "Fc_over_J": 0.08, "Fq_over_J": 0.006}


def _swing_files(d: Path, rng) -> list[str]:
    from pendulab.identify.friction import simulate_swing

    paths = []
    q = 2 * math.pi / 4096
    for k, a in enumerate((1.6, 1.35, 1.1, 0.9, 0.7, 1.45)):
        n = 10_000 + 1000
        t = np.sort(np.arange(n) * 1e-3 + 40e-6 * rng.standard_normal(n))
        th, _ = simulate_swing(t, theta0=math.pi - a, **TRUTH)
        skip = int(rng.integers(100, 900))
        t, th = t[skip: skip + 10_000], th[skip: skip + 10_000]
        y = np.round((th + 3e-4 * rng.standard_normal(t.size)) / q) * q
        p = d / f"swing{k + 1}.csv"
        np.savetxt(p, np.column_stack([t - t[0], np.rad2deg(y - math.pi)]), delimiter=",",
                   header="t,theta", comments="", fmt="%.9g")
        paths.append(str(p))
    return paths


def _io_files(d: Path, rng) -> dict[str, str]:
    from scipy.signal import lfilter

    from pendulab.identify.second_order import model_response

    n = 60_000
    t = np.arange(n) * 1e-3
    out = {}
    y = model_response(t, gain=1.0, zeta=0.01, wn=3.0) + 0.002 * rng.standard_normal(n)
    np.savetxt(d / "impulse.csv", np.column_stack([t, y]), delimiter=",", header="t,y", comments="")
    out["decay"] = str(d / "impulse.csv")
    y = model_response(t, gain=2.0, zeta=0.05, wn=3.0, response="step") + 0.002 * rng.standard_normal(n)
    np.savetxt(d / "step.csv", np.column_stack([t, y]), delimiter=",", header="t,y", comments="")
    out["step"] = str(d / "step.csv")
    u = np.repeat(rng.choice([-1.0, 1.0], n // 200), 200)
    y = lfilter([0.0, 1e-4, 1e-4], [1.0, -1.99, 0.9902], u) + 1e-3 * rng.standard_normal(n)
    np.savetxt(d / "io.csv", np.column_stack([t, u, y]), delimiter=",", header="t,u,y", comments="")
    out["arx"] = str(d / "io.csv")
    return out


def _time(argv: list[str], repeats: int) -> dict:
    from pendulab.cli import main

    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == 0  # warm-up
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            main(argv)
            times.append(time.perf_counter() - t0)
    return {"min_s": min(times), "median_s": statistics.median(times)}


def main() -> int:
    rng = np.random.default_rng(13)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        swings = _swing_files(d, rng)
        io_files = _io_files(d, rng)
        friction = ["identify", "friction", *swings, "--angle-unit", "deg", "--angle-reference", "down"]
        commands = {
            "friction": friction,
            "decay": ["identify", "decay", io_files["decay"]],
            "step": ["identify", "step", io_files["step"]],
            "arx": ["identify", "arx", io_files["arx"], "--max-order", "4"],
            "motor": ["identify", "motor", "--table5"],
        }
        code = ("import time, contextlib, io; t0 = time.perf_counter(); from pendulab.cli import main\n"
                f"with contextlib.redirect_stdout(io.StringIO()): main({friction!r})\n"
                "print(time.perf_counter() - t0)")
        first = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     check=True).stdout.strip().splitlines()[-1])
        timings = {name: _time(argv, 3 if name == "friction" else 5) for name, argv in commands.items()}
        from pendulab.cli import main as cli

        sink = io.StringIO()
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
            cli([*friction, "--json"])
        rep = json.loads(sink.getvalue())
    print(json.dumps({
        "problem": {"records": 6, "samples": 60_000, "rate_hz": 1000, "truth": TRUTH},
        "warm_s": timings,
        "friction_first_call_in_a_fresh_process_s": first,
        "target_warm_s": 2.0,  # the target: each command in a warm process
        "friction_result": {k: {"value": rep[k], "interval95": rep["intervals"].get(k)}
                            for k in TRUTH},
        "friction_law": rep["damping"]["law"],
        "friction_fit_percent": rep["fit_percent"],
    }, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
