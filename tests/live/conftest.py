"""Fixtures for the live tests: the 001 scenario near upright, one shared server on loopback."""

from __future__ import annotations

import math
import shutil
import subprocess
import threading
import time

import pytest

pytest.importorskip("pymodbus")
pytest.importorskip("aiohttp")

K001 = [-21401.9, -4201.09, -41.01]

SCENARIO_001 = {
    "name": "rw-test",
    "plant": {"kind": "reaction-wheel"},
    "controller": {
        "type": "swing-up", "law": "sigma-n", "k": -0.5, "n": 5,
        "stabilizer": {"type": "state-feedback", "K": K001},
    },
    "actuator": {"u_max": 10.06},
    "initial": {"theta": 0.05},
    "run": {"dt": 0.001, "duration": 1e9},
}

SCENARIO_TOML = f"""
name = "rw-test"
[plant]
kind = "reaction-wheel"
[controller]
type = "swing-up"
law = "sigma-n"
k = -0.5
n = 5
[controller.stabilizer]
type = "state-feedback"
K = {K001}
[actuator]
u_max = 10.06
[initial]
theta = 0.05
[run]
dt = 0.001
duration = 1e9
"""


def scenario_001(**initial):
    """A fresh parsed copy of the test scenario (initial state overridable)."""
    import copy

    from pendulab.sim.scenario import parse_scenario

    d = copy.deepcopy(SCENARIO_001)
    d["initial"].update(initial)
    return parse_scenario(d)


def wait_for(pred, timeout: float = 10.0, what: str = "condition"):
    """Poll ``pred`` until true (a deadline, not a timing assertion)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


class FakeClock:
    """A wall clock the test moves by hand."""

    def __init__(self, t: float = 100.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture(scope="session")
def live():
    """One real server (Modbus + dashboard on free loopback ports) shared by the tests that only
    read it or restore what they change."""
    from pendulab.live.loop import LiveLoop
    from pendulab.live.server import LiveServer, ServerThread

    loop = LiveLoop(scenario_001(), push_amount=0.2)
    srv = LiveServer(loop, modbus=("127.0.0.1", 0), http=("127.0.0.1", 0), update_rate=30.0)
    st = ServerThread(srv).start()
    st.loop = loop
    st.lock = threading.Lock()
    yield st
    st.stop()


@pytest.fixture
def restore_gains(live):
    """Put the scenario's gains back after a test that writes gains (bypassing the write check:
    001's own gains fail the sampled stability check, see LiveLoop.warnings)."""
    lp = live.loop
    saved = dict(lp.gains)

    def restore():
        lp.gains = dict(saved)
        lp.mode = 1
        lp._apply_controller()

    yield
    live.call(restore)


def need_binary(name: str):
    """Skip (with the reason) when a system binary is missing; scripts/system-deps.sh installs it."""
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} not installed (run scripts/system-deps.sh: apt-get install {name})")
    return path


@pytest.fixture
def pty_pair(tmp_path):
    """Two linked pseudo-terminals (socat); yields (server end, master end, socat process)."""
    socat = need_binary("socat")
    a, b = tmp_path / "server", tmp_path / "master"
    proc = subprocess.Popen([socat, f"pty,raw,echo=0,link={a}", f"pty,raw,echo=0,link={b}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_for(lambda: a.exists() and b.exists(), timeout=10, what="socat ptys")
        yield str(a), str(b), proc
    finally:
        proc.terminate()
        proc.wait(10)


def f32(x: float) -> float:
    """Round to float32."""
    import struct

    return struct.unpack(">f", struct.pack(">f", x))[0]


__all__ = ["K001", "SCENARIO_001", "SCENARIO_TOML", "scenario_001", "wait_for", "need_binary", "f32",
           "FakeClock", "math"]
