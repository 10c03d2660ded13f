"""Per-plant compiled closed-loop kernels, rendered from one template and cached on disk.

Numba caches a compiled function only when everything it calls is a module-level global, so a
kernel cannot take the plant's ``rhs`` as an argument and stay cached.  Instead the template
below (the whole fixed-step engine, written once) is rendered into a small module per plant
form; the file lands in a cache directory and ``@njit(cache=True)`` stores the machine code next
to it, so a second run pays no compilation.

The engine is **struct of arrays**: it advances ``w`` trials ("lanes") in lock-step, every
per-trial quantity an array over lanes -- states ``X`` and parameters ``PAR`` as
``(n, w)`` with the lane innermost, so that LLVM vectorizes the integrator across trials --
and one run of :func:`pendulab.simulate` is the same engine with one lane.  The plant's
dynamics are not restated: the generated ``rhs_into`` of the form is rendered twice from its
syntax tree (:func:`render`), as ``rhs`` on one state vector and as ``rhs_lane`` on lane ``j``
of the arrays, with ``math.sin``/``math.cos`` replaced by the vectorizable
:func:`~pendulab.sim._vmath.vsin`/:func:`~pendulab.sim._vmath.vcos` (within 1 ulp).  Sensors,
filters, controllers and the actuator are the shared per-sample steps
(:mod:`pendulab.sim._engine`, :mod:`pendulab.controllers._kernels`), called lane by lane; noise
comes from each lane's own generator (:mod:`pendulab.sim._random`), seeded ``seed + trial``.
A trial therefore gives the same numbers to the last bit whether it runs alone, in a batch of
any size, or in any lane (``tests/sim/test_batch.py``).

Functions of a rendered module (``kernel_module(form)``):

``rhs(x, u, par, out)``, ``rk4(x, u, par, h, k1, k2, k3, k4, tmp)``
    one state vector (hardware-in-the-loop, tests);
``init(X, cfg, smode, spar, dist, CST, cst0, SST, HOLD, RNG, M, KS, seeds, mask)``
    reset the lanes where ``mask`` is true;
``advance(X, PAR, cfg, smode, spar, dist, ckind, cpar, CST, SST, HOLD, RNG, M, KS, UEXT, Y,
nsteps, last, split, log_t, log_x, log_y, log_u, log_mode)``
    the closed loop for ``nsteps`` control periods (``UEXT``: external commands instead of the
    controller, for the Gymnasium environments);
``init_chunks``, ``advance_chunks``
    the same over ``(chunks, ..., LANES)`` arrays, chunks in parallel (numba ``prange``);
``run`` (one trial with a log), ``run_batch`` (many, metrics only).
"""

from __future__ import annotations

import ast
import copy
import hashlib
import importlib
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

__all__ = ["kernel_module", "cache_dir", "render", "LANES", "warm"]

#: trials advanced together by one thread (a chunk); its arrays stay in the L2 cache
LANES = 128

TEMPLATE = '''\
"""Closed-loop kernels for the {form} plant form (rendered by pendulab.sim.kernels; do not edit)."""
import math

import numpy as np
from numba import njit, prange

from pendulab._jit import wrap
from pendulab.controllers._kernels import controller_step
from pendulab.layout import *  # noqa: F403
from pendulab.sim._engine import actuate, dist_output, sense
from pendulab.sim._random import rng_seed, std_normal
from pendulab.sim._vmath import vcos, vsin

NX = {nx}  # number of states (a compile-time constant for the loops)
LANES = {lanes}


@njit(cache=True, inline="always", error_model="numpy")
{rhs}


@njit(cache=True, inline="always", error_model="numpy")
{rhs_lanes}


@njit(cache=True, inline="always", error_model="numpy")
def dist_input(t, dist, nd):
    """Sum of the input disturbances active at time t (pulse, step, sine)."""
    d = 0.0
    for j in range(nd):
        kind = dist[j, 0]
        t0 = dist[j, 1]
        t1 = dist[j, 2]
        if dist[j, D_TARGET] >= 0.0:  # a kick or an output disturbance
            continue
        if kind == D_PULSE and t0 <= t < t1:
            d += dist[j, 3]
        elif kind == D_STEP and t >= t0:
            d += dist[j, 3]
        elif kind == D_SINE and t >= t0 and (t1 <= t0 or t < t1):
            d += dist[j, 3] * math.sin(2.0 * math.pi * dist[j, 4] * (t - t0))
    return d


@njit(cache=True, inline="always", error_model="numpy")
def rk4_lanes(X, U, P, h, K1, K2, K3, K4, TMP, stop):
    """One classical Runge-Kutta step of length h with the input held, on every lane that has
    not stopped (a stopped lane keeps its state)."""
    w = X.shape[1]
    rhs_lanes(X, U, P, K1)
    for i in range(NX):
        for j in range(w):
            TMP[i, j] = X[i, j] + 0.5 * h * K1[i, j]
    rhs_lanes(TMP, U, P, K2)
    for i in range(NX):
        for j in range(w):
            TMP[i, j] = X[i, j] + 0.5 * h * K2[i, j]
    rhs_lanes(TMP, U, P, K3)
    for i in range(NX):
        for j in range(w):
            TMP[i, j] = X[i, j] + h * K3[i, j]
    rhs_lanes(TMP, U, P, K4)
    for i in range(NX):
        for j in range(w):
            xn = X[i, j] + h / 6.0 * (K1[i, j] + 2.0 * K2[i, j] + 2.0 * K3[i, j] + K4[i, j])
            X[i, j] = X[i, j] if stop[j] else xn


@njit(cache=True, error_model="numpy")
def rk4(x, u, par, h, k1, k2, k3, k4, tmp):
    """One RK4 step of one state vector (x advanced in place)."""
    stop = np.zeros(1, dtype=np.bool_)
    rk4_lanes(x.reshape((NX, 1)), u.reshape((1, 1)), par.reshape((par.size, 1)), h,
              k1.reshape((NX, 1)), k2.reshape((NX, 1)), k3.reshape((NX, 1)), k4.reshape((NX, 1)),
              tmp.reshape((NX, 1)), stop)


@njit(cache=True, error_model="numpy")
def noisy(cfg, smode, spar, dist):
    """True when some noise source is on (the lanes then need generator states)."""
    for i in range(smode.size):
        if smode[i] == SENS_ENCODER and spar[i, SP_STD] > 0.0:
            return True
        if smode[i] == SENS_GYRO or smode[i] == SENS_IMU_ANGLE:
            if cfg[IMU_GYRO_STD] > 0.0 or (smode[i] == SENS_IMU_ANGLE and cfg[IMU_ACC_STD] > 0.0):
                return True
    for j in range(int(cfg[N_DIST])):
        if dist[j, 0] == D_RANDOM:
            return True
    return False


@njit(cache=True, error_model="numpy")
def init(X, cfg, smode, spar, dist, CST, cst0, SST, HOLD, RNG, M, KS, seeds, mask):
    """Reset the lanes j with mask[j]: run accumulators, held values, controller and filter
    memories, step counter; the noise generator seeded with seeds[j] (X is the start state)."""
    w = X.shape[1]
    ai = int(cfg[ANGLE_IDX])
    seeded = RNG.shape[1] == RNG_SIZE
    for j in range(w):
        if not mask[j]:
            continue
        if seeded:
            rng_seed(RNG[j], seeds[j])
        for m in range(M_SIZE):
            M[m, j] = 0.0
        M[M_FELL_T, j] = -1.0
        M[M_NONFINITE_T, j] = -1.0
        M[M_UPRIGHT_T, j] = -1.0
        for m in range(H_SIZE):
            HOLD[m, j] = 0.0
        HOLD[H_EPEAK, j] = abs(wrap(X[ai, j] - cfg[ANGLE_REF]))
        for m in range(cst0.size):
            CST[j, m] = cst0[m]
        for i in range(NX):
            for m in range(SST_SIZE):
                SST[j, i, m] = 0.0
        KS[j] = 0


@njit(cache=True, error_model="numpy", nogil=True)
def advance(X, PAR, cfg, smode, spar, dist, ckind, cpar, CST, SST, HOLD, RNG, M, KS, UEXT, Y,
            nsteps, last, split, log_t, log_x, log_y, log_u, log_mode, active):
    """Advance every lane from its control step KS[j] by nsteps samples (state kept in X, CST,
    SST, HOLD, RNG, M; KS[j] becomes the next step), logging lane 0 every cfg[LOG_EVERY] into
    the log arrays (size 0: no log); if `last`, step KS[j] + nsteps is the final sample
    (sensed, controlled and logged, not integrated).  A lane stops at its fall or non-finite
    state (it is then neither integrated nor measured).  UEXT of size w: these commands replace
    the controller's.  Y[j] gets lane j's last measurement.  With `split` (the environments'
    step), the first sample is not measured again (Y holds its measurement) and the sample after
    the last is measured only -- disturbances, sensors -- for the next call to control.
    ``active`` of size w: only the lanes j with active[j] run, the others are not touched (an
    environment's autoreset measures its new episodes so); size 0: every lane.
    Returns (samples logged, lanes stopped).

    The plant is integrated with fixed-step RK4 (cfg[NSUB] steps per control period), the
    controller runs every cfg[TS] seconds with zero-order hold (and an optional one-sample
    computation delay); log_u[:, 0] is the command, log_u[:, 1] the applied input.
    """
    w = X.shape[1]
    K1 = np.empty((NX, w))
    K2 = np.empty((NX, w))
    K3 = np.empty((NX, w))
    K4 = np.empty((NX, w))
    TMP = np.empty((NX, w))
    XD = np.empty((NX, w))
    U = np.empty((1, w))
    stop = np.zeros(w, dtype=np.bool_)
    masked = active.size == w
    nrun = w
    if masked:
        for j in range(w):
            if not active[j]:
                stop[j] = True
                nrun -= 1
    xs = np.empty(NX)
    xds = np.empty(NX)
    ys = np.empty(NX)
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
    external = UEXT.size == w
    ideal = True
    for i in range(NX):
        if smode[i] != SENS_IDEAL:
            ideal = False
    has_out = False
    for d in range(nd):
        if dist[d, D_WHERE] == 1.0:
            has_out = True
    di = int(cfg[DRIFT_IDX])
    k_tail = cfg[TAIL_K]
    k_mid = cfg[TAIL_MID_K]
    nlog = 0
    nstop = 0
    for s in range(nsteps + 1):
        if s == nsteps and not (last or split):
            break
        presensed = split and s == 0 and nsteps > 0
        # disturbances: state kicks ("a push") at their instant, the random input's new value
        for j in range(w):
            if stop[j] or presensed:
                continue
            t = (KS[j] + s) * Ts
            for d in range(nd):
                if dist[d, 0] == D_KICK and t <= dist[d, 1] < t + Ts:
                    X[int(dist[d, 5]), j] += dist[d, 3]
                if dist[d, 0] == D_RANDOM and dist[d, 1] <= t and (dist[d, 2] <= dist[d, 1]
                                                                  or t < dist[d, 2]):
                    HOLD[H_DRAND, j] = dist[d, 3] * std_normal(RNG[j])
            U[0, j] = HOLD[H_U, j] + dist_input(t, dist, nd) + HOLD[H_DRAND, j]
        if imu and not presensed:
            rhs_lanes(X, U, PAR, XD)  # the accelerometer needs the accelerations
        # one control sample per lane: sense, control, actuate, account
        for j in range(w):
            if stop[j]:
                continue
            k = KS[j] + s
            t = k * Ts
            for i in range(NX):
                xs[i] = X[i, j]
            if presensed:
                for i in range(NX):
                    ys[i] = Y[j, i]
            elif ideal:
                for i in range(NX):
                    ys[i] = xs[i]
            else:
                for i in range(NX):
                    xds[i] = XD[i, j]
                sense(xs, xds, cfg, smode, spar, SST[j], ys, RNG[j])
            if has_out and not presensed:
                dist_output(t, dist, nd, ys)
            for i in range(NX):
                Y[j, i] = ys[i]
            if split and s == nsteps:
                continue  # measured; the next call controls this sample
            if external:
                u_cmd = UEXT[j]
                mode = MODE_STABILIZE
            else:
                u_cmd, mode = controller_step(ckind, cpar, CST[j], ys, Ts)
            u_act, sat = actuate(u_cmd, cfg)
            if ilim > 0.0:
                wm = xs[int(cfg[I_SPEED_IDX])]
                if cfg[I_SPEED_IDX2] >= 0.0:
                    wm -= xs[int(cfg[I_SPEED_IDX2])]
                emf = cfg[I_KE] * wm
                lo = emf - cfg[I_R] * ilim
                hi = emf + cfg[I_R] * ilim
                if u_act < lo:
                    u_act = lo
                    sat = True
                elif u_act > hi:
                    u_act = hi
                    sat = True
            if sat:
                HOLD[H_NSAT, j] += 1.0
            if mode == MODE_STABILIZE and M[M_UPRIGHT_T, j] < 0.0 and ckind == C_SUPERVISOR:
                M[M_UPRIGHT_T, j] = t
            u_prev = HOLD[H_U, j]
            if delay:
                u_hold = HOLD[H_U_NEXT, j]
                HOLD[H_U_NEXT, j] = u_act
            else:
                u_hold = u_act
            HOLD[H_U, j] = u_hold
            du = abs(u_hold - u_prev) if k > 0 else 0.0
            M[M_DU, j] += du
            if abs(u_hold) > M[M_UABS_MAX, j]:
                M[M_UABS_MAX, j] = abs(u_hold)
            if k >= k_tail:
                M[M_TAIL_N, j] += 1.0
                M[M_TAIL_DU, j] += du
                if sat:
                    M[M_TAIL_SAT, j] += 1.0
                if di >= 0:
                    if k >= k_mid:
                        M[M_DRIFT_B, j] += xs[di]
                        M[M_DRIFT_NB, j] += 1.0
                    else:
                        M[M_DRIFT_A, j] += xs[di]
                        M[M_DRIFT_NA, j] += 1.0
            err = abs(wrap(xs[ai] - aref))
            if s < nsteps or not last:
                M[M_IAE, j] += err * Ts
                M[M_ISE, j] += err * err * Ts
                M[M_ENERGY, j] += u_hold * u_hold * Ts
            if err > M[M_MAXABS, j]:
                M[M_MAXABS, j] = err
            if err > HOLD[H_EPEAK, j]:
                HOLD[H_EPEAK, j] = err
            if err > 0.02 * HOLD[H_EPEAK, j]:
                M[M_SETTLE_T, j] = t
            if j == 0 and log_every > 0 and k % log_every == 0 and nlog < log_t.size:
                log_t[nlog] = t
                for i in range(NX):
                    log_x[nlog, i] = xs[i]
                    log_y[nlog, i] = ys[i]
                log_u[nlog, 0] = u_cmd
                log_u[nlog, 1] = u_hold
                log_mode[nlog] = mode
                nlog += 1
            M[M_STEPS, j] = k
            finite = True
            for i in range(NX):
                if not np.isfinite(xs[i]):
                    finite = False
            if not finite:
                M[M_NONFINITE_T, j] = t
                stop[j] = True
            elif alim > 0.0 and err > alim:
                M[M_FELL_T, j] = t
                stop[j] = True
            if stop[j]:
                nstop += 1
                KS[j] = k + 1
        if s == nsteps or nstop == nrun:
            break
        for sub in range(nsub):
            for j in range(w):
                t = (KS[j] + s) * Ts
                U[0, j] = HOLD[H_U, j] + dist_input(t + sub * h, dist, nd) + HOLD[H_DRAND, j]
            rk4_lanes(X, U, PAR, h, K1, K2, K3, K4, TMP, stop)
    done = nsteps + 1 if last else nsteps
    for j in range(w):
        if masked and not active[j]:
            continue
        if not stop[j]:
            KS[j] += done
        M[M_SATFRAC, j] = HOLD[H_NSAT, j] / max(M[M_STEPS, j] + 1.0, 1.0)
        M[M_FINAL_ABS, j] = abs(wrap(X[ai, j] - aref))
    return nlog, nstop


@njit(cache=True, error_model="numpy", nogil=True)
def run(x, par, cfg, smode, spar, dist, ckind, cpar, cst, log_t, log_x, log_y, log_u, log_mode,
        metrics):
    """A whole run of one trial from t = 0 (x and cst advanced in place, seed cfg[SEED]);
    returns the number of logged samples."""
    X = x.reshape((NX, 1))
    CST = cst.reshape((1, cst.size))
    cst0 = cst.copy()
    SST = np.zeros((1, NX, SST_SIZE))
    HOLD = np.zeros((H_SIZE, 1))
    RNG = np.zeros((1, RNG_SIZE if noisy(cfg, smode, spar, dist) else 1))
    M = metrics.reshape((M_SIZE, 1))
    KS = np.zeros(1, dtype=np.int64)
    seeds = np.full(1, int(cfg[SEED]), dtype=np.int64)
    mask = np.ones(1, dtype=np.bool_)
    init(X, cfg, smode, spar, dist, CST, cst0, SST, HOLD, RNG, M, KS, seeds, mask)
    nsteps = int(np.round(cfg[T_FINAL] / cfg[TS]))
    nlog, _ = advance(X, par.reshape((par.size, 1)), cfg, smode, spar, dist, ckind, cpar, CST, SST,
                      HOLD, RNG, M, KS, np.empty(0), np.empty((1, NX)), nsteps, True, False, log_t,
                      log_x, log_y, log_u, log_mode, np.empty(0, dtype=np.bool_))
    return nlog


@njit(cache=True, error_model="numpy")
def init_chunks(XB, cfg, smode, spar, dist, CSTB, cst0, SSTB, HOLDB, RNGB, MB, KSB, SEEDB, MASKB):
    """:func:`init` on every chunk of (chunks, ..., LANES) arrays."""
    for c in range(XB.shape[0]):
        init(XB[c], cfg, smode, spar, dist, CSTB[c], cst0, SSTB[c], HOLDB[c], RNGB[c], MB[c],
             KSB[c], SEEDB[c], MASKB[c])


@njit(cache=True, error_model="numpy", nogil=True, parallel=True)
def advance_chunks(XB, PB, cfg, smode, spar, dist, ckind, cpar, CSTB, SSTB, HOLDB, RNGB, MB, KSB,
                   UEXTB, YB, nsteps, last, split, ACTB):
    """:func:`advance` on every chunk of (chunks, ..., LANES) arrays, chunks in parallel
    (UEXTB of shape (chunks, 0): no external commands; ACTB of shape (chunks, 0): every lane
    active, else the lanes that run).  Returns the lanes stopped."""
    nch = XB.shape[0]
    stopped = np.zeros(nch, dtype=np.int64)
    e = np.empty(0)
    e2 = np.empty((0, NX))
    e3 = np.empty((0, 2))
    for c in prange(nch):
        _, ns = advance(XB[c], PB[c], cfg, smode, spar, dist, ckind, cpar, CSTB[c], SSTB[c],
                        HOLDB[c], RNGB[c], MB[c], KSB[c], UEXTB[c], YB[c], nsteps, last, split, e, e2,
                        e2, e3, e, ACTB[c])
        stopped[c] = ns
    return stopped.sum()


def run_batch(X0, PAR, cfg, smode, spar, dist, ckind, cpar, cst0, seed0, out):
    """Many trials without trajectories: out[i] = metrics of trial i (seed seed0 + i)."""
    ntr, npar = X0.shape[0], PAR.shape[1]
    nch = -(-ntr // LANES)
    XB = np.zeros((nch, NX, LANES))
    PB = np.empty((nch, npar, LANES))
    pad = nch * LANES - ntr  # the last chunk is filled up with copies of the last trial
    xs = np.concatenate([X0, np.repeat(X0[-1:], pad, axis=0)]) if pad else X0
    ps = np.concatenate([PAR, np.repeat(PAR[-1:], pad, axis=0)]) if pad else PAR
    XB[:] = xs.reshape(nch, LANES, NX).transpose(0, 2, 1)
    PB[:] = ps.reshape(nch, LANES, npar).transpose(0, 2, 1)
    CSTB = np.empty((nch, LANES, cst0.size))
    SSTB = np.empty((nch, LANES, NX, SST_SIZE))
    HOLDB = np.empty((nch, H_SIZE, LANES))
    RNGB = np.empty((nch, LANES, RNG_SIZE if noisy(cfg, smode, spar, dist) else 1))
    MB = np.empty((nch, M_SIZE, LANES))
    KSB = np.empty((nch, LANES), dtype=np.int64)
    seeds = (int(seed0) + np.arange(nch * LANES, dtype=np.int64)).reshape(nch, LANES)
    mask = np.ones((nch, LANES), dtype=np.bool_)
    init_chunks(XB, cfg, smode, spar, dist, CSTB, cst0, SSTB, HOLDB, RNGB, MB, KSB, seeds, mask)
    nsteps = int(np.round(cfg[T_FINAL] / cfg[TS]))
    advance_chunks(XB, PB, cfg, smode, spar, dist, ckind, cpar, CSTB, SSTB, HOLDB, RNGB, MB, KSB,
                   np.empty((nch, 0)), np.empty((nch, LANES, NX)), nsteps, True, False,
                   np.empty((nch, 0), dtype=np.bool_))
    out[:] = MB.transpose(0, 2, 1).reshape(nch * LANES, M_SIZE)[:ntr]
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


class _Vectorizable(ast.NodeTransformer):
    """``math.sin``/``math.cos`` -> ``vsin``/``vcos``; with ``lane``, ``state[i]`` ->
    ``state[i, j]`` for the array arguments (their lane axis last)."""

    def __init__(self, arrays: tuple[str, ...], lane: str | None) -> None:
        self.arrays = arrays
        self.lane = lane

    def visit_Call(self, node: ast.Call) -> ast.AST:
        self.generic_visit(node)
        f = node.func
        if (isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "math"
                and f.attr in ("sin", "cos")):
            node.func = ast.Name(id="v" + f.attr, ctx=ast.Load())
        return node

    def visit_Subscript(self, node: ast.Subscript) -> ast.AST:
        self.generic_visit(node)
        if self.lane and isinstance(node.value, ast.Name) and node.value.id in self.arrays:
            node.slice = ast.Tuple(elts=[node.slice, ast.Name(id=self.lane, ctx=ast.Load())],
                                   ctx=ast.Load())
        return node


def render(form: str) -> str:
    """The kernel module's source for a generated plant form."""
    gen = importlib.import_module(f"pendulab.plants._generated.{form}")
    tree = ast.parse(Path(str(gen.__file__)).read_text(encoding="utf-8"))
    (fn,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "rhs_into"]
    args = tuple(a.arg for a in fn.args.args)  # (state, inp, par, out)
    body = fn.body[1:] if isinstance(fn.body[0], ast.Expr) else fn.body  # without the docstring

    def variant(name: str, doc: str, lane: str | None) -> str:
        f = copy.deepcopy(fn)
        f.name = name
        f.body = copy.deepcopy(body)
        f = _Vectorizable(args, lane).visit(f)
        if lane:  # the lane loop inside the function: no array is passed per lane (refcounts)
            rng = ast.parse(f"range({args[0]}.shape[1])", mode="eval").body
            f.body = [ast.For(target=ast.Name(id=lane, ctx=ast.Store()), iter=rng, body=f.body,
                              orelse=[])]
        f.body.insert(0, ast.Expr(ast.Constant(doc)))
        return ast.unparse(ast.fix_missing_locations(f))

    return TEMPLATE.format(
        form=form, nx=len(gen.STATES), lanes=LANES,
        rhs=variant("rhs", f"x_dot = f(x, u, p) of {form} (its generated rhs_into).", None),
        rhs_lanes=variant("rhs_lanes", f"{form}'s rhs_into on every lane j of (n, lanes) arrays "
                          "(vectorized across lanes).", "j"),
    )


def kernel_module(form: str) -> ModuleType:
    """The compiled kernel module for a generated plant form (rendered once, then cached)."""
    if form in _loaded:
        return _loaded[form]
    src = render(form)
    gen_path = Path(str(importlib.import_module(f"pendulab.plants._generated.{form}").__file__))
    from .. import _jit, layout
    from ..controllers import _kernels as ck
    from ..estimation import _kernels as ek
    from . import _engine, _random, _vmath

    h = hashlib.sha256(src.encode() + gen_path.read_bytes())
    for m in (_engine, layout, _jit, ck, ek, _random, _vmath):  # everything the kernel inlines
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


def warm(forms: tuple[str, ...] | None = None) -> dict[str, float]:
    """Compile (or load) the kernels of every generated plant form now -- one run, one batch and
    one environment step each -- so that the first simulation of a form after installing does
    not pay numba's compilation (the Makefile's install step runs this).  Returns the seconds
    per form."""
    import time

    import numpy as np

    from .. import layout as L
    from ..plants import _generated

    if forms is None:
        here = Path(str(_generated.__file__)).parent
        forms = tuple(sorted(p.stem for p in here.glob("*.py") if not p.stem.startswith("_")))
    out: dict[str, float] = {}
    for form in forms:
        t0 = time.perf_counter()
        k = kernel_module(form)
        gen = importlib.import_module(f"pendulab.plants._generated.{form}")
        nx, npar = len(gen.STATES), len(gen.PARAMS)
        cfg = np.zeros(L.CFG_SIZE)
        cfg[L.TS], cfg[L.NSUB], cfg[L.T_FINAL], cfg[L.LOG_EVERY] = 1e-3, 1, 2e-3, 1
        cfg[L.I_SPEED_IDX2] = cfg[L.DRIFT_IDX] = -1
        args = (np.zeros(nx, dtype=np.int64), np.zeros((nx, L.SP_SIZE)), np.zeros((1, L.DIST_COLS)),
                L.C_NONE, np.zeros(1))
        par = np.ones(npar)
        e = np.zeros(4)
        k.run(np.zeros(nx), par, cfg, *args, np.zeros(1), e, np.zeros((4, nx)), np.zeros((4, nx)),
              np.zeros((4, 2)), e, np.zeros(L.M_SIZE))
        k.run_batch(np.zeros((2, nx)), np.ones((2, npar)), cfg, *args, np.zeros(1), 0,
                    np.zeros((2, L.M_SIZE)))
        out[form] = time.perf_counter() - t0
    return out


def _warm_one(form: str) -> dict[str, float]:
    return warm((form,))


def warm_parallel(workers: int | None = None) -> dict[str, float]:
    """:func:`warm` of every plant form, one process per core (numba compiles one form at a
    time per process; the forms' caches are separate files)."""
    from concurrent.futures import ProcessPoolExecutor

    from ..plants import _generated

    here = Path(str(_generated.__file__)).parent
    forms = tuple(sorted(p.stem for p in here.glob("*.py") if not p.stem.startswith("_")))
    out: dict[str, float] = {}
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        for r in pool.map(_warm_one, forms):
            out.update(r)
    return out


if __name__ == "__main__":  # python -m pendulab.sim.kernels: warm the cache (make's install step)
    for f, s in warm_parallel().items():
        print(f"pendulab kernel {f}: ready in {s:.1f} s ({cache_dir() / 'kernels'})")
