"""Per-plant compiled closed-loop kernels, rendered from one template and cached on disk.

Numba caches a compiled function only when everything it calls is a module-level global, so a
kernel cannot take the plant's ``rhs`` as an argument and stay cached.  Instead the template
below (the whole fixed-step engine, written once) is rendered into a small module per plant
form that imports that form's generated ``rhs_into``; the file lands in a cache directory and
``@njit(cache=True)`` stores the machine code next to it, so a second run pays no compilation.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

__all__ = ["kernel_module", "cache_dir"]

TEMPLATE = '''\
"""Closed-loop kernel for the {form} plant form (rendered by pendulab.sim.kernels; do not edit)."""
import math

import numpy as np
from numba import njit

from pendulab.plants._generated.{form} import rhs_into as _rhs_py
from pendulab._jit import wrap
from pendulab.controllers._kernels import controller_step
from pendulab.layout import *  # noqa: F403
from pendulab.sim._engine import actuate, sense

rhs = njit(cache=True, inline="always", error_model="numpy")(_rhs_py)
NX = {nx}  # number of states (a compile-time constant for the loops)


@njit(cache=True, inline="always", error_model="numpy")
def dist_input(t, dist, nd):
    """Sum of the input disturbances active at time t (pulse, step, sine)."""
    d = 0.0
    for j in range(nd):
        kind = dist[j, 0]
        t0 = dist[j, 1]
        t1 = dist[j, 2]
        if dist[j, 5] >= 0.0:
            continue
        if kind == D_PULSE and t0 <= t < t1:
            d += dist[j, 3]
        elif kind == D_STEP and t >= t0:
            d += dist[j, 3]
        elif kind == D_SINE and t >= t0 and (t1 <= t0 or t < t1):
            d += dist[j, 3] * math.sin(2.0 * math.pi * dist[j, 4] * (t - t0))
    return d


@njit(cache=True, inline="always", error_model="numpy")
def rk4(x, u, par, h, k1, k2, k3, k4, tmp):
    """One classical Runge-Kutta step of length h with the input held."""
    n = NX
    rhs(x, u, par, k1)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * h * k1[i]
    rhs(tmp, u, par, k2)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * h * k2[i]
    rhs(tmp, u, par, k3)
    for i in range(n):
        tmp[i] = x[i] + h * k3[i]
    rhs(tmp, u, par, k4)
    for i in range(n):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, error_model="numpy")
def init(x, cfg, hold, metrics):
    """Reset run accumulators and seed the noise generator."""
    np.random.seed(int(cfg[SEED]))
    for j in range(M_SIZE):
        metrics[j] = 0.0
    metrics[M_FELL_T] = -1.0
    metrics[M_NONFINITE_T] = -1.0
    metrics[M_UPRIGHT_T] = -1.0
    for j in range(hold.size):
        hold[j] = 0.0
    hold[4] = abs(wrap(x[int(cfg[ANGLE_IDX])] - cfg[ANGLE_REF]))


@njit(cache=True, error_model="numpy", nogil=True)
def advance(x, par, cfg, smode, spar, dist, ckind, cpar, cst, sst, hold, k0, nsteps, last,
            log_t, log_x, log_y, log_u, log_mode, metrics):
    """Advance the closed loop from control step k0 by nsteps samples (state kept in x, cst,
    sst, hold), logging every cfg[LOG_EVERY]; if `last`, step k0 + nsteps is the final sample
    (sensed, controlled and logged, not integrated).  Returns (samples logged, stopped).

    The plant is integrated with fixed-step RK4 (cfg[NSUB] steps per control period), the
    controller runs every cfg[TS] seconds with zero-order hold (and an optional one-sample
    computation delay); log_u[:, 0] is the command, log_u[:, 1] the applied input.
    hold = [u_hold, u_next, d_rand, n_saturated, initial error].
    """
    n = NX
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    xdot = np.empty(n)
    y = np.empty(n)
    uin = np.zeros(1)
    Ts = cfg[TS]
    nsub = max(int(cfg[NSUB]), 1)
    h = Ts / nsub
    log_every = int(cfg[LOG_EVERY])
    nd = int(cfg[N_DIST])
    ai = int(cfg[ANGLE_IDX])
    alim = cfg[ANGLE_LIMIT]
    aref = cfg[ANGLE_REF]
    delay = cfg[DELAY] != 0.0
    ilim = cfg[I_LIMIT]
    imu = cfg[IMU_ON] != 0.0
    ideal = True
    for i in range(n):
        if smode[i] != SENS_IDEAL:
            ideal = False
    u_hold = hold[0]
    u_next = hold[1]
    d_rand = hold[2]
    e0 = hold[4]
    nlog = 0
    stopped = False
    kend = k0 + nsteps
    for k in range(k0, kend + 1):
        if k == kend and not last:
            break
        t = k * Ts
        for j in range(nd):  # state kicks ("a push") at their instant
            if dist[j, 0] == D_KICK and t <= dist[j, 1] < t + Ts:
                x[int(dist[j, 5])] += dist[j, 3]
            if dist[j, 0] == D_RANDOM and dist[j, 1] <= t and (dist[j, 2] <= dist[j, 1] or t < dist[j, 2]):
                d_rand = dist[j, 3] * np.random.standard_normal()
        uin[0] = u_hold + dist_input(t, dist, nd) + d_rand
        if imu:
            rhs(x, uin, par, xdot)  # the accelerometer needs the accelerations
        if ideal:
            for i in range(n):
                y[i] = x[i]
        else:
            sense(x, xdot, cfg, smode, spar, sst, y)
        u_cmd, mode = controller_step(ckind, cpar, cst, y, Ts)
        u_act, sat = actuate(u_cmd, cfg)
        if ilim > 0.0:
            w = x[int(cfg[I_SPEED_IDX])]
            if cfg[I_SPEED_IDX2] >= 0.0:
                w -= x[int(cfg[I_SPEED_IDX2])]
            emf = cfg[I_KE] * w
            lo = emf - cfg[I_R] * ilim
            hi = emf + cfg[I_R] * ilim
            if u_act < lo:
                u_act = lo
                sat = True
            elif u_act > hi:
                u_act = hi
                sat = True
        if sat:
            hold[3] += 1.0
        if mode == MODE_STABILIZE and metrics[M_UPRIGHT_T] < 0.0 and ckind == C_SUPERVISOR:
            metrics[M_UPRIGHT_T] = t
        if delay:
            u_hold = u_next
            u_next = u_act
        else:
            u_hold = u_act
        err = abs(wrap(x[ai] - aref))
        if k < kend or not last:
            metrics[M_IAE] += err * Ts
            metrics[M_ISE] += err * err * Ts
            metrics[M_ENERGY] += u_hold * u_hold * Ts
        if err > metrics[M_MAXABS]:
            metrics[M_MAXABS] = err
        if err > 0.02 * e0:
            metrics[M_SETTLE_T] = t
        if log_every > 0 and k % log_every == 0 and nlog < log_t.size:
            log_t[nlog] = t
            for i in range(n):
                log_x[nlog, i] = x[i]
                log_y[nlog, i] = y[i]
            log_u[nlog, 0] = u_cmd
            log_u[nlog, 1] = u_hold
            log_mode[nlog] = mode
            nlog += 1
        metrics[M_STEPS] = k
        finite = True
        for i in range(n):
            if not np.isfinite(x[i]):
                finite = False
        if not finite:
            metrics[M_NONFINITE_T] = t
            stopped = True
            break
        if alim > 0.0 and err > alim:
            metrics[M_FELL_T] = t
            stopped = True
            break
        if k == kend:
            break
        for j in range(nsub):
            uin[0] = u_hold + dist_input(t + j * h, dist, nd) + d_rand
            rk4(x, uin, par, h, k1, k2, k3, k4, tmp)
    hold[0] = u_hold
    hold[1] = u_next
    hold[2] = d_rand
    metrics[M_SATFRAC] = hold[3] / max(metrics[M_STEPS] + 1.0, 1.0)
    metrics[M_FINAL_ABS] = abs(wrap(x[ai] - aref))
    return nlog, stopped


@njit(cache=True, error_model="numpy", nogil=True)
def run(x, par, cfg, smode, spar, dist, ckind, cpar, cst, log_t, log_x, log_y, log_u, log_mode,
        metrics):
    """A whole run from t = 0 (x is advanced in place); returns the number of logged samples."""
    n = x.size
    sst = np.zeros((n, SST_SIZE))
    hold = np.zeros(5)
    init(x, cfg, hold, metrics)
    nsteps = int(np.round(cfg[T_FINAL] / cfg[TS]))
    nlog, _ = advance(x, par, cfg, smode, spar, dist, ckind, cpar, cst, sst, hold, 0, nsteps,
                      True, log_t, log_x, log_y, log_u, log_mode, metrics)
    return nlog


@njit(cache=True, error_model="numpy", nogil=True)
def run_batch(X0, PAR, cfg, smode, spar, dist, ckind, cpar, cst0, seed0, out):
    """Many trials without trajectories: out[i] = metrics of trial i (seed seed0 + i)."""
    ntr = X0.shape[0]
    c = cfg.copy()
    c[LOG_EVERY] = 0.0
    e = np.empty(0)
    e2 = np.empty((0, X0.shape[1]))
    e3 = np.empty((0, 2))
    m = np.empty(M_SIZE)
    for i in range(ntr):
        c[SEED] = seed0 + i
        cst = cst0.copy()
        x = X0[i].copy()
        run(x, PAR[i], c, smode, spar, dist, ckind, cpar, cst, e, e2, e2, e3, e, m)
        for j in range(M_SIZE):
            out[i, j] = m[j]
'''

_loaded: dict[str, ModuleType] = {}


def cache_dir() -> Path:
    """Where rendered kernels (and numba's machine code) are kept.

    ``$PENDULAB_CACHE`` if set, else ``$XDG_CACHE_HOME/pendulab`` or ``~/.cache/pendulab``.
    """
    env = os.environ.get("PENDULAB_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pendulab"


def kernel_module(form: str) -> ModuleType:
    """The compiled kernel module for a generated plant form (rendered once, then cached)."""
    if form in _loaded:
        return _loaded[form]
    gen = importlib.import_module(f"pendulab.plants._generated.{form}")
    src = TEMPLATE.format(form=form, nx=len(gen.STATES))
    from ..plants import _generated  # noqa: F401 - the package must be importable

    gen_path = Path(str(gen.__file__))
    from .. import _jit, layout
    from ..controllers import _kernels as ck
    from ..estimation import _kernels as ek
    from . import _engine

    h = hashlib.sha256(src.encode() + gen_path.read_bytes())
    for m in (_engine, layout, _jit, ck, ek):  # everything the kernel inlines
        h.update(Path(str(m.__file__)).read_bytes())
    digest = h.hexdigest()[:16]
    d = cache_dir() / "kernels"
    d.mkdir(parents=True, exist_ok=True)
    name = f"pendulab_kernel_{form}_{digest}"
    path = d / f"{name}.py"
    if not path.exists() or path.read_text() != src:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(src)
        tmp.replace(path)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None  # noqa: S101 - internal invariant
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _loaded[form] = mod
    return mod
