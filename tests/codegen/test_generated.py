"""Generated C against the Python reference, sample by sample.

Every generated loop is compiled with ``gcc -std=c99 -Wall -Wextra -Werror -O2`` and driven with
the same state sequences as the Python objects (``pendulab.sim._engine``: sense,
controller_step, actuate).  Agreement, relative to each output's scale over the run:

* float64: 1e-12 (measured: 0, i.e. bit-identical, for PID, RST, the sensor chain and the
  example scenarios; <= 4e-16 for state feedback, LTI and the supervisor, where numba's
  compiled loop and gcc round one intermediate differently).
* float32: 2e-5, on smooth paths only (no sign switching, window switching or quantization
  threshold in the float32 runs: there a float32 rounding can legitimately flip a decision and
  the outputs then differ by a PWM step or a mode).  Why 2e-5: inputs and coefficients are
  rounded to float32 (relative 6e-8) and the recursions carry the error through poles near
  z = 1 (integrators, slow filters), which amplify it by O(10-100); measured max 6.2e-7 for
  the loops, 7.7e-6 for the steady-state Kalman filter (bias state, pole at z ~ 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendulab import controllers as C
from pendulab.codegen import generate, generate_loop
from pendulab.plants.registry import get_plant
from pendulab.sim.engine import IMU, Actuator, Encoder, FDVelocity, Gyro

from ._harness import F32_TOL, F64_TOL, needs_gcc, rel_error, run_loop

pytestmark = [needs_gcc, pytest.mark.filterwarnings("ignore::pendulab.codegen.CodegenWarning")]
N = 1500


def _states(rng, n, scale, N=N, dt=1e-3):
    """Smooth sweeps + a random walk per state (exercises saturation and switching)."""
    t = np.arange(N) * dt
    X = np.empty((N, n))
    for i in range(n):
        w = rng.uniform(1.0, 6.0)
        X[:, i] = scale[i] * (np.sin(w * t + rng.uniform(0, 6)) + 0.3 * np.cumsum(rng.normal(0, 0.05, N)))
    return X


def _check(code, X, tmp_path, tol, XD=None):
    c, ref = run_loop(code, X, np.zeros_like(X) if XD is None else XD, tmp_path)
    assert c.shape == ref.shape
    err = rel_error(c, ref)
    print(f"AGREEMENT {code.name} {code.float_type}: {err:.3g}")
    assert err <= tol, f"max relative error {err:.3g} > {tol:g}"
    return c, ref, err


@pytest.mark.parametrize("ft", ["float64", "float32"])
def test_state_feedback_with_reference_integral_and_wrap(tmp_path, rng, ft):
    p = get_plant("reaction-wheel")
    ctl = C.StateFeedback([-30.0, -4.0, -0.02], 1e-3, x_ref=[0.05, 0.0, 1.0], Ki=2.0,
                          int_state="theta", int_ref=0.01, wrap="theta")
    code = generate_loop(name="sf", plant=p, controller=ctl, dt=1e-3, float_type=ft)
    X = _states(rng, 3, [4.0, 5.0, 100.0])  # theta beyond pi: the wrap is exercised
    _check(code, X, tmp_path, F64_TOL if ft == "float64" else F32_TOL)


def test_pid_saturation_and_antiwindup(tmp_path, rng):
    p = get_plant("reaction-wheel")
    ctl = C.PID(Kp=-20.0, Ki=-80.0, Kd=-0.5, Tf=0.004, dt=1e-3, output="theta", setpoint=0.02,
                umin=-5.0, umax=4.0)
    code = generate_loop(name="pid", plant=p, controller=ctl, dt=1e-3,
                         actuator=Actuator(u_max=4.5, dead_zone_comp=1.2, pwm_bits=10))
    X = _states(rng, 3, [0.6, 2.0, 10.0])
    c, ref, err = _check(code, X, tmp_path, F64_TOL)
    assert np.any(ref[:, 0] == 4.0) and np.any(ref[:, 0] == -5.0)  # both limits hit
    assert np.any(ref[:, 3] == 1.0)  # actuator saturation flag
    np.testing.assert_array_equal(c[:, 2], ref[:, 2])  # PWM counts identical


def test_pid_wrap_float32_unsaturated(tmp_path, rng):
    p = get_plant("reaction-wheel")
    ctl = C.PID(Kp=-2.0, Ki=-1.0, Kd=-0.05, Tf=0.01, dt=1e-3, output="theta", wrap=True)
    code = generate_loop(name="pid32", plant=p, controller=ctl, dt=1e-3, float_type="float32")
    X = _states(rng, 3, [1.0, 1.0, 1.0])
    _check(code, X, tmp_path, F32_TOL)


@pytest.mark.parametrize("ft", ["float64", "float32"])
@pytest.mark.parametrize("S", [[1.0, -0.6, 0.1], [2.0]])
def test_rst(tmp_path, rng, ft, S):
    p = get_plant("crane")
    ctl = C.RST(R=[1.5, -1.1, 0.2], S=S, T=[0.4, 0.2], dt=0.025, output="theta", setpoint=math.pi,
                wrap=True)
    code = generate_loop(name="rst", plant=p, controller=ctl, dt=0.025, at="down", float_type=ft)
    X = _states(rng, 4, [1.0, 1.0, 4.0, 1.0], dt=0.025)
    X[:, 2] += math.pi
    _check(code, X, tmp_path, F64_TOL if ft == "float64" else F32_TOL)


@pytest.mark.parametrize("ft", ["float64", "float32"])
def test_lti_observer_controller(tmp_path, rng, ft):
    p = get_plant("cartpole")
    Ac = np.array([[0.9, 0.05], [-0.02, 0.95]])
    Bc = rng.normal(0, 0.1, (2, 4))
    ctl = C.LTIController(Ac=Ac, Bc=Bc, Cc=[1.0, -0.5], Dc=[2.0, 1.0, 30.0, 4.0], dt=0.005,
                          x_ref=[0.1, 0, 0, 0], wrap="theta")
    code = generate_loop(name="lti", plant=p, controller=ctl, dt=0.005, float_type=ft)
    X = _states(rng, 4, [0.5, 1.0, 1.0, 2.0], dt=0.005)
    _check(code, X, tmp_path, F64_TOL if ft == "float64" else F32_TOL)


@pytest.mark.parametrize("law", ["energy", "sigma-n"])
def test_swingup_supervisor_switching(tmp_path, rng, law):
    p = get_plant("reaction-wheel")
    sf = C.StateFeedback([-40.0, -5.0, -0.03], 1e-3, Ki=0.5, int_state="theta")
    ctl = C.SwingUpSupervisor(stabilizer=sf, theta="theta", theta_dot="theta_dot", law=law, k=30.0,
                              n=5.0, J=0.01, mgl=0.3, u_max=6.0, b_sign=-1.0, on=0.2, off=0.35)
    code = generate_loop(name="sup", plant=p, controller=ctl, dt=1e-3,
                         actuator=Actuator(u_max=10.06, dead_zone_comp=5.75, pwm_bits=10))
    t = np.arange(3000) * 1e-3
    X = np.column_stack([0.8 * np.sin(2.0 * t) + 3.2 * (t > 2.0) + rng.normal(0, 0.01, t.size),
                         3.0 * np.cos(1.3 * t), 50.0 * np.sin(0.7 * t)])
    X[100:110, 1] = 0.0  # theta_dot exactly 0: the "start the swing" branch and sgn(0)
    c, ref, err = _check(code, X, tmp_path, F64_TOL)
    switches = int(np.count_nonzero(np.diff(ref[:, 4])))
    assert switches >= 3, switches
    np.testing.assert_array_equal(c[:, 4], ref[:, 4])


def test_sensors_encoder_fd_gyro_imu(tmp_path, rng):
    p = get_plant("two-wheeled")
    sensors = (IMU(theta="theta", theta_dot="theta_dot", base_velocity="phi_dot", base_scale=0.034,
                   d=0.07, gyro_bias=0.01, bias_compensation=0.008, T=0.5),
               Gyro(state="theta_dot"), Encoder(state="phi", ppr=11, quadrature=4),
               FDVelocity(state="phi_dot", source="phi", every=3, T=0.02))
    ctl = C.StateFeedback([-40.0, -0.1, -3.0, -0.2, 0.0], 0.005)
    code = generate_loop(name="sens", plant=p, controller=ctl, dt=0.005, sensors=sensors,
                         actuator=Actuator(u_max=6.96, dead_zone_comp=5.8, pwm_bits=8))
    X = _states(rng, 5, [0.3, 20.0, 2.0, 20.0, 1.0], dt=0.005)
    XD = _states(rng, 5, [2.0, 20.0, 20.0, 50.0, 1.0], dt=0.005)
    c, ref, err = _check(code, X, tmp_path, F64_TOL, XD=XD)
    assert err == 0.0  # same operations in the same order: bit-identical


@pytest.mark.parametrize("example", ["reaction-wheel-swingup", "seeds/002-as-printed", "seeds/004-as-printed",
                                     "crane-damping"])
def test_example_scenarios(tmp_path, rng, example):
    from pathlib import Path

    from pendulab.sim.scenario import load_scenario

    root = Path(__file__).resolve().parents[2] / "examples"
    with pytest.warns(UserWarning) if example == "seeds/002-as-printed" else _nullcontext():
        sc = load_scenario(root / f"{example}.toml")
        sc = _noiseless(sc)
        code = generate(sc)
    n = len(sc.plant.state_names)
    X = sc.x0 + _states(rng, n, [0.3] * n, N=800, dt=sc.run.dt)
    XD = _states(rng, n, [3.0] * n, N=800, dt=sc.run.dt)
    _check(code, X, tmp_path, F64_TOL, XD=XD)


class _nullcontext:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def _noiseless(sc):
    import dataclasses

    sens = tuple(dataclasses.replace(s, acc_noise=0.0, gyro_noise=0.0) if isinstance(s, IMU) else
                 dataclasses.replace(s, noise=0.0) if isinstance(s, Encoder) else s for s in sc.sensors)
    return dataclasses.replace(sc, sensors=sens)


@pytest.mark.parametrize("ft", ["float64", "float32"])
def test_pid_firmware_options(tmp_path, rng, ft):
    """002/004 firmware features in the generated PID: units, clamps, band, dead zone, millis dt."""
    p = get_plant("furuta")
    ctl = C.PID(Kp=40.0, Ki=5.0, Kd=0.2, dt=0.0025, output="alpha", error_scale=180 / math.pi,
                output_scale=0.05, dt_scale=1000.0, i_clamp=30.0, d_clamp=400.0, i_band=8.0,
                e_dead=0.5, u_dead=0.8, dt_quantum=1e-3, bumpless=False, anti_windup=False,
                umin=-12.0, umax=12.0)
    code = generate_loop(name="fw", plant=p, controller=ctl, dt=0.0025, float_type=ft,
                         actuator=Actuator(u_max=12.0, dead_zone_offset=1.5, pwm_bits=10))
    X = _states(rng, 4, [0.5, 0.2, 2.0, 2.0], dt=0.0025)
    if ft == "float32":  # stay clear of thresholds (clamps, band, dead zone, clock ticks), where a
        # float32 rounding may legitimately decide differently
        code = generate_loop(name="fw32", plant=p, controller=C.PID(
            Kp=40.0, Ki=5.0, Kd=0.2, dt=0.0025, output="alpha", error_scale=180 / math.pi,
            output_scale=0.05, dt_scale=1000.0, bumpless=False), dt=0.0025, float_type=ft)
    c, ref, err = _check(code, X, tmp_path, F64_TOL if ft == "float64" else F32_TOL)
    if ft == "float64":
        assert err == 0.0


def test_sensor_firmware_quirks(tmp_path, rng):
    """002's IMU front end (mounting offset, 93 deg added to every increment, dt in ms, estimate
    starting at 0) and 004's zero calibration, in the generated sensor code."""
    p = get_plant("two-wheeled")
    sensors = (IMU(theta="theta", theta_dot="theta_dot", base_velocity="phi_dot", base_scale=0.034,
                   d=0.07, T=0.75, angle_offset=math.radians(93), increment_offset=math.radians(93),
                   increment_scale=1000.0, theta0=0.0),
               Encoder(state="phi", ppr=11, quadrature=1, calibrated_at=math.pi))
    ctl = C.StateFeedback([-40.0, -0.1, -3.0, -0.2, 0.0], 0.01)
    code = generate_loop(name="quirks", plant=p, controller=ctl, dt=0.01, sensors=sensors)
    assert "zero error" in code.files["quirks.c"]
    X = _states(rng, 5, [0.3, 20.0, 2.0, 20.0, 1.0], dt=0.01)
    XD = _states(rng, 5, [2.0, 20.0, 20.0, 50.0, 1.0], dt=0.01)
    c, ref, err = _check(code, X, tmp_path, F64_TOL, XD=XD)
    assert err == 0.0
