"""Errors, warnings, files and the CLI of ``pendulab codegen``."""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from pendulab import controllers as C
from pendulab.codegen import CodegenError, CodegenWarning, generate, generate_loop
from pendulab.plants.registry import get_plant
from pendulab.sim.engine import Actuator
from pendulab.sim.scenario import load_scenario

from ._harness import CFLAGS, GCC, needs_gcc

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
KP, KI, KD, TS = -1.6874, -17.2403, -0.0455, 1e-3  # 002's tuned PID, discretized at T = 1 ms


def _pid_as_rst():
    """002's PID at 1 ms written as an RST (S = 1 - q^-1): the coefficients nearly cancel."""
    R = [KP + KI * TS + KD / TS, -KP - 2 * KD / TS, KD / TS]
    return C.RST(R=R, S=[1.0, -1.0], T=[sum(R)], dt=TS, output="theta")


def test_002_rst_is_fragile_at_4_digits():
    p = get_plant("two-wheeled", preset="two-wheeled/vertical-chassis")
    with pytest.warns(CodegenWarning, match="4 significant digits"):
        code = generate_loop(name="rst002", plant=p, controller=_pid_as_rst(), dt=TS, float_type="float32")
    ps = code.checks["pole_sensitivity"]
    assert ps["4 digits"]["max_relative_pole_shift"] > 0.05
    assert ps["float32"]["max_relative_pole_shift"] < 1e-3
    assert not any("float32" in w for w in code.warnings)


def test_same_pid_in_pid_form_is_not_fragile():
    p = get_plant("two-wheeled", preset="two-wheeled/vertical-chassis")
    ctl = C.PID(Kp=KP, Ki=KI, Kd=KD, dt=TS, output="theta")
    with warnings.catch_warnings():
        warnings.simplefilter("error", CodegenWarning)
        code = generate_loop(name="pid002", plant=p, controller=ctl, dt=TS, float_type="float32")
    assert code.checks["pole_sensitivity"]["4 digits"]["max_relative_pole_shift"] < 0.05


def test_slow_sample_time_warns():
    sc = load_scenario(EXAMPLES / "vertical-chassis-fixed.toml", ["run.dt=0.02"])
    with pytest.warns(CodegenWarning, match="slow for the unstable pole"):
        generate(sc)


def test_no_controller_refused():
    sc = load_scenario(EXAMPLES / "crane-damping.toml", ["controller.type='none'"])
    with pytest.raises(CodegenError, match="^controller: .*no controller"):
        generate(sc)


def test_pwm_too_fine_for_float32_refused():
    p = get_plant("reaction-wheel")
    ctl = C.StateFeedback([-1.0, -1.0, -0.01], 1e-3)
    with pytest.raises(CodegenError, match="pwm_bits = 30"):
        generate_loop(name="x", plant=p, controller=ctl, dt=1e-3, float_type="float32",
                      actuator=Actuator(u_max=10.0, pwm_bits=30))


def test_bad_target_refused():
    sc = load_scenario(EXAMPLES / "crane-damping.toml")
    with pytest.raises(CodegenError, match="target 'avr'"):
        generate(sc, target="avr")


def test_output_directory_not_overwritten(tmp_path):
    sc = load_scenario(EXAMPLES / "crane-damping.toml")
    code = generate(sc)
    out = tmp_path / "gen"
    code.write(out)
    from pendulab.errors import OutputExistsError

    with pytest.raises(OutputExistsError, match="not empty"):  # force=True overwrites (CLI: --force)
        code.write(out)
    assert len(code.write(out, force=True)) == 2


def test_header_documents_dt_units_and_registers():
    sc = load_scenario(EXAMPLES / "reaction-wheel-swingup.toml")
    code = generate(sc, target="arduino-esp32")
    h = code.files["reaction_wheel_swingup.h"]
    assert "#define REACTION_WHEEL_SWINGUP_DT 0.001f" in h
    assert "p->K[1] (theta_dot)" in h and "out->y[2] (phi_dot)" in h
    import re

    for s in (r"100-101 +swing_gain", r"200-201 +K0", r"300-301 +angle_deg", r"400 +stabilizer_active",
              r"0 +theta +rad", r"float32"):
        assert re.search(s, h), s
    ino = code.files["reaction_wheel_swingup.ino"]
    assert "t_ms,theta,theta_dot,phi_dot,u,mode" in ino
    assert "timerAlarmWrite(timer, 1000, true)" in ino
    assert code.float_type == "float32"


@needs_gcc
def test_write_register_and_cpp_linkage(tmp_path):
    import subprocess

    sc = load_scenario(EXAMPLES / "reaction-wheel-swingup.toml")
    code = generate(sc)
    code.write(tmp_path)
    nm = code.name
    (tmp_path / "m.c").write_text(f"""#include <stdio.h>
#include "{nm}.h"
int main(void) {{ {nm}_params p; {nm}_state s; {nm}_init(&p, &s);
  if ({nm}_write_register(&p, 202, -4.5f) != 0 || p.K[1] != -4.5) return 1;
  if ({nm}_write_register(&p, 100, 7.0f) != 0 || p.k != 7.0) return 2;
  if ({nm}_write_register(&p, 300, 1.0f) != -1) return 3;
  return 0; }}
""")
    exe = tmp_path / "m"
    srcs = [str(tmp_path / f"{nm}.c"), str(tmp_path / "m.c")]
    r = subprocess.run([GCC, *CFLAGS, "-o", str(exe), *srcs, "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert subprocess.run([str(exe)]).returncode == 0


def _cli(argv):
    from pendulab.commands import codegen

    parser = argparse.ArgumentParser(prog="pendulab")
    sub = parser.add_subparsers(dest="command")
    codegen.register(sub)
    args = parser.parse_args(["codegen", *argv])
    return args.run(args)


def test_cli_json(tmp_path, capsys):
    out = tmp_path / "o"
    rc = _cli([str(EXAMPLES / "seeds/002-as-printed.toml"), "--target", "arduino-esp32", "--out",
               str(out), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["float"] == "float32" and len(s["written"]) == 3
    assert any("unstable" in w for w in s["warnings"])
    from pendulab.errors import OutputExistsError

    with pytest.raises(OutputExistsError, match="not empty"):  # the library speaks of the directory
        _cli([str(EXAMPLES / "seeds/002-as-printed.toml"), "--out", str(out)])
    from pendulab.cli import main  # ... and the command line of its flag

    assert main(["codegen", str(EXAMPLES / "seeds/002-as-printed.toml"), "--out", str(out)]) == 2
    assert "use --force" in capsys.readouterr().err


def test_cli_text(tmp_path, capsys):
    rc = _cli([str(EXAMPLES / "crane-damping.toml"), "--out", str(tmp_path / "c"), "--float", "float32"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "crane-damping: c, float32" in text and "wrote" in text
    assert np.isfinite(1.0)


_ARDUINO_STUB = """#include <stddef.h>
#include <stdint.h>
typedef struct { int x; } hw_timer_t;
#define IRAM_ATTR
static inline hw_timer_t *timerBegin(int, int, bool) { static hw_timer_t t; return &t; }
static inline void timerAttachInterrupt(hw_timer_t *, void (*)(), bool) {}
static inline void timerAlarmWrite(hw_timer_t *, uint64_t, bool) {}
static inline void timerAlarmEnable(hw_timer_t *) {}
struct SerialT { void begin(long) {} void print(double, int = 2) {} void print(unsigned long) {}
  void print(const char *) {} void println(int) {} };
static SerialT Serial;
"""


@pytest.mark.skipif(__import__("shutil").which("g++") is None, reason="g++ not found: sketch not compiled")
def test_sketch_compiles_against_a_stub_core(tmp_path):
    """The .ino is C++ calling the C loop: checks the extern "C" linkage and syntax (ESP32 core 2.x
    timer API stubbed; the real core is not available here)."""
    import shutil
    import subprocess

    sc = load_scenario(EXAMPLES / "vertical-chassis-fixed.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = generate(sc, target="arduino-esp32")
    code.write(tmp_path)
    (tmp_path / "Arduino.h").write_text(_ARDUINO_STUB)
    shutil.copy(tmp_path / f"{code.name}.ino", tmp_path / "sketch.cpp")
    r = subprocess.run(["g++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-I", str(tmp_path), "-c",
                        str(tmp_path / "sketch.cpp"), "-o", str(tmp_path / "sketch.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
