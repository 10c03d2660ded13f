"""Simulation benchmarks (run by hand: ``make bench``); prints JSON.

1. one 10 s closed-loop cart-pole run at 1 kHz: pendulab's compiled engine vs python-control's
   ``input_output_response`` on the same model (the plant library's dynamics) and the same
   saturated LQR state feedback, measured in the same process;
2. the 10 000-trial sweep of examples/cartpole-lqr-sweep.toml: trial-steps per second of
   pendulab's batch kernel on one core against a hand-written numba kernel of the same loop
   (RK4, LQR, saturation), and of the whole Dask sweep on 2 local workers (cluster start-up
   excluded and reported separately).
"""

from __future__ import annotations

import json
import math
import platform
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]


@njit(cache=True, error_model="numpy")
def _hand_rhs(x, u, p, o):
    M, m, b, l, I, c, g = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    th = x[2]
    thd = x[3]
    s = math.sin(th)
    co = math.cos(th)
    a11 = M + m
    a12 = m * l * co
    a22 = I + m * l * l
    r1 = u - b * x[1] + m * l * s * thd * thd
    r2 = m * g * l * s - c * thd
    det = a11 * a22 - a12 * a12
    o[0] = x[1]
    o[1] = (a22 * r1 - a12 * r2) / det
    o[2] = thd
    o[3] = (a11 * r2 - a12 * r1) / det


@njit(cache=True, error_model="numpy")
def hand_batch(X0, PAR, K, umax, Ts, nsteps, out):
    """Hand-written reference: RK4 + u = -K x saturated, IAE of theta, per trial."""
    k1 = np.empty(4)
    k2 = np.empty(4)
    k3 = np.empty(4)
    k4 = np.empty(4)
    t = np.empty(4)
    for j in range(X0.shape[0]):
        x = X0[j].copy()
        p = PAR[j]
        iae = 0.0
        for _ in range(nsteps):
            u = -(K[0] * x[0] + K[1] * x[1] + K[2] * x[2] + K[3] * x[3])
            u = min(max(u, -umax), umax)
            iae += abs(x[2]) * Ts
            _hand_rhs(x, u, p, k1)
            for i in range(4):
                t[i] = x[i] + 0.5 * Ts * k1[i]
            _hand_rhs(t, u, p, k2)
            for i in range(4):
                t[i] = x[i] + 0.5 * Ts * k2[i]
            _hand_rhs(t, u, p, k3)
            for i in range(4):
                t[i] = x[i] + Ts * k3[i]
            _hand_rhs(t, u, p, k4)
            for i in range(4):
                x[i] += Ts / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        out[j] = iae


def bench_single_run(sc) -> dict:
    import control

    from pendulab.sim.engine import RunSettings, simulate

    plant, ctrl = sc.plant, sc.controller
    K = np.array(ctrl.K)
    umax = sc.actuator.u_max
    run = RunSettings(dt=1e-3, duration=10.0, substeps=1)
    x0 = [0.0, 0.0, 0.2, 0.0]
    simulate(plant, ctrl, x0, run=run)  # warm (compiled or loaded from the disk cache)
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        r = simulate(plant, ctrl, x0, run=run)
    ours = (time.perf_counter() - t0) / reps

    def upd(t, x, u, params):
        v = float(np.clip(-K @ x, -umax, umax))
        return plant.dynamics(t, x, v)

    sys = control.nlsys(upd, None, states=4, inputs=0, outputs=4, name="cartpole_lqr")
    T = np.arange(0.0, 10.0 + 1e-9, 1e-3)
    t0 = time.perf_counter()
    resp = control.input_output_response(sys, T, 0, x0)
    ref = time.perf_counter() - t0
    diff = float(np.max(np.abs(resp.states[2] - r.x[:, 2])))
    steps = len(T) - 1
    # The sampled-data way python-control offers for a 1 kHz digital controller: hold u over
    # each period and integrate the plant period by period (measured on 1 s, per step)
    plant_sys = control.nlsys(lambda t, x, u, params: plant.dynamics(t, x, u[0]), None,
                              states=4, inputs=1, outputs=4, name="cartpole")
    x = np.array(x0, dtype=float)
    n_sd = 1000
    t0 = time.perf_counter()
    for k in range(n_sd):
        u = float(np.clip(-K @ x, -umax, umax))
        rr = control.input_output_response(plant_sys, [k * 1e-3, (k + 1) * 1e-3], [u, u], x)
        x = rr.states[:, -1]
    sd = (time.perf_counter() - t0) / n_sd
    sd_diff = float(abs(x[2] - r.x[n_sd, 2]))
    return {
        "workload": "cart-pole, saturated LQR, 10 s at 1 kHz (10 000 control steps)",
        "pendulab_s": ours,
        "pendulab_ns_per_step": ours / steps * 1e9,
        "python_control_s": ref,
        "python_control_us_per_step": ref / steps * 1e6,
        "speedup_vs_continuous_loop": ref / ours,
        "python_control_sampled_data_us_per_step": sd * 1e6,
        "speedup_vs_sampled_data_loop": sd * steps / ours,
        "sampled_data_theta_difference_after_1s_rad": sd_diff,
        "target_speedup": 500,
        "max_theta_difference_rad": diff,
        "note": "continuous_loop: one input_output_response call on the loop closed in continuous "
        "time (u = -Kx everywhere; a different, easier workload); sampled_data: the same ZOH "
        "1 kHz loop as pendulab, one input_output_response call per control period",
    }


def bench_sweep(sc, trials: int) -> dict:
    from dask.distributed import Client, LocalCluster

    from pendulab import layout as L
    from pendulab.sim.engine import pack
    from pendulab.sim.kernels import kernel_module
    from pendulab.sim.sweep import sample_trials, sweep

    X0, PAR, _ = sample_trials(sc, trials, 1)
    pk = pack(sc.plant, sc.controller, sc.run, sc.actuator, sc.sensors, sc.disturbances)
    k = kernel_module(sc.plant.generated.NAME)
    nsteps = int(round(sc.run.duration / sc.run.dt))
    out = np.empty((trials, L.M_SIZE))
    k.run_batch(X0[:2], PAR[:2], pk.cfg, pk.smode, pk.spar, pk.dist, pk.ckind, pk.cpar, pk.cst, 0, out[:2])
    K = np.array(sc.controller.K)
    hout = np.empty(trials)
    hand_batch(X0[:2], PAR[:2], K, sc.actuator.u_max, sc.run.dt, nsteps, hout)
    t0 = time.perf_counter()
    k.run_batch(X0, PAR, pk.cfg, pk.smode, pk.spar, pk.dist, pk.ckind, pk.cpar, pk.cst, 0, out)
    ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    hand_batch(X0, PAR, K, sc.actuator.u_max, sc.run.dt, nsteps, hout)
    hand = time.perf_counter() - t0
    steps = float(np.sum(out[:, L.M_STEPS] + 1))
    iae_diff = float(np.max(np.abs(out[:, L.M_IAE] - hout)))
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    client = Client(cluster)
    startup = time.perf_counter() - t0
    try:
        sweep(sc, trials=min(trials, 500), client=client, progress=False)  # warm the workers
        res = sweep(sc, trials=trials, client=client, progress=False)
        res_big = sweep(sc, trials=trials, client=client, progress=False, batch=trials // 2)
    finally:
        client.close()
        cluster.close()
    return {
        "workload": f"{trials} trials x {nsteps} steps (examples/cartpole-lqr-sweep.toml)",
        "one_core_pendulab_trial_steps_per_s": steps / ours,
        "one_core_hand_numba_trial_steps_per_s": trials * nsteps / hand,
        "pendulab_over_hand_time_ratio": ours / hand,
        "target_ratio": 1.5,
        "hand_vs_pendulab_max_iae_difference": iae_diff,
        "dask_2_workers_trial_steps_per_s": res.summary["trial_steps_per_second"],
        "dask_sweep_seconds": res.summary["seconds"],
        "dask_batch": res.summary["batch"],
        "dask_2_workers_trial_steps_per_s_one_task_per_worker": res_big.summary["trial_steps_per_second"],
        "dask_cluster_startup_s": startup,
        "target_trial_steps_per_s": 2e7,
        "success_rate": res.summary["success_rate"],
    }


def main() -> int:
    from pendulab.sim.scenario import load_scenario

    sc = load_scenario(ROOT / "examples" / "cartpole-lqr-sweep.toml")
    out = {
        "machine": {"python": platform.python_version(), "cpu_count": __import__("os").cpu_count()},
        "single_run": bench_single_run(sc),
        "sweep": bench_sweep(sc, int(sc.sweep["trials"])),
    }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
