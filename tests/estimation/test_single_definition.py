"""Each filter is written once: the estimation objects and the simulator's sensors agree from the
first sample (the objects are fed what the simulated sensors measured)."""

from __future__ import annotations

import numpy as np

from pendulab.estimation import ComplementaryFilter, FirstOrderVelocityFilter
from pendulab.estimation._kernels import accel_angle, imu_specific_force
from pendulab.plants.registry import get_plant
from pendulab.sim.engine import IMU, Encoder, FDVelocity, RunSettings, simulate


def _sf(plant, dt):
    from pendulab.controllers import StateFeedback
    from pendulab.design import dlqr
    from pendulab.design.discretize import discretize

    d = discretize(plant.linearize(), dt=dt, method="zoh")
    return StateFeedback(np.ravel(dlqr(d.A, d.B, np.diag([1, 0, 10, 0]), [[0.1]]).K), dt)


def test_complementary_filter_object_equals_the_imu_sensor():
    plant = get_plant("cartpole")
    dt, T, d_imu = 2e-3, 0.3, 0.2
    imu = IMU(theta="theta", theta_dot="theta_dot", base_velocity="x_dot", d=d_imu, T=T,
              bias_compensation=0.01, gyro_bias=0.01)
    r = simulate(plant, _sf(plant, dt), [0.0, 0.0, 0.15, 0.0],
                 run=RunSettings(dt=dt, duration=1.0, angle="theta"), sensors=[imu])
    th, thd = plant.state_names.index("theta"), plant.state_names.index("theta_dot")
    xd = plant.state_names.index("x_dot")
    f = ComplementaryFilter(T=T, dt=dt)
    u_prev = 0.0
    got = []
    for x, u in zip(r.x, r.u, strict=True):
        xdot = plant.dynamics(0.0, x, [u_prev])  # the accelerations the sensor saw at this sample
        ff, fu = imu_specific_force(x[th], x[thd], xdot[thd], xdot[xd], d_imu, 9.81)
        got.append(f.update(accel_angle(ff, fu), x[thd]))  # bias - compensation = 0
        u_prev = u
    err = np.abs(np.array(got) - r.y[:, th])
    assert err[0] < 1e-12  # the first sample too (the old copies differed there by 0.0098)
    assert err.max() < 1e-12
    assert np.ptp(r.y[:, th]) > 0.1  # a real transient, not a constant


def test_velocity_filter_object_equals_the_fd_sensor():
    plant = get_plant("cartpole")
    dt, T = 1e-3, 0.02
    sensors = [Encoder(state="theta", ppr=1000), FDVelocity(state="theta_dot", source="theta", T=T)]
    r = simulate(plant, _sf(plant, dt), [0.0, 0.0, 0.2, 0.0],
                 run=RunSettings(dt=dt, duration=0.5, angle="theta"), sensors=sensors)
    th, thd = plant.state_names.index("theta"), plant.state_names.index("theta_dot")
    f = FirstOrderVelocityFilter(T=T, h=dt)
    got = np.array([f.update(p) for p in r.y[:, th]])
    assert np.max(np.abs(got - r.y[:, thd])) < 1e-12
    assert np.max(np.abs(r.y[:, thd])) > 0.5
    # offline over the same positions: the same step, compiled
    assert np.max(np.abs(FirstOrderVelocityFilter(T=T, h=dt).filter(r.y[:, th]) - got)) < 1e-12


def test_cart_imu_record_uses_the_simulators_accelerometer_model():
    """estimation.imu (rod hanging, angle from down) and the simulator (angle from upright) read
    the same specific force: at rest at angle theta from down, f_y = g sin theta, f_z = g cos theta."""
    from pendulab.estimation.imu import simulate_cart_imu

    rec = simulate_cart_imu(rng=np.random.default_rng(0), duration=3.0, rest=2.0, acc_noise=0.0)
    rest = slice(0, rec.rest)
    np.testing.assert_allclose(rec.ay[rest], 9.81 * np.sin(rec.theta[rest]), atol=1e-12)
    np.testing.assert_allclose(rec.az[rest], 9.81 * np.cos(rec.theta[rest]), atol=1e-12)
    # a rod at rest 0.3 rad from down: 003 eq. (4.2) on the sensor's y = -forward, z = -up axes
    from pendulab.estimation import inclination_three_axis

    ff, fu = imu_specific_force(np.pi - 0.3, 0.0, 0.0, 0.0, 0.1, 9.81)
    assert abs(float(inclination_three_axis(0.0, -ff, -fu)) - 0.3) < 1e-12
