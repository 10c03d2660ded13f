"""The one implementation of every runtime controller: one sample, packed parameters.

Each function reads a controller's packed parameter block ``cpar`` and updates its memory
``cst`` in place; the layouts are named in :mod:`pendulab.layout`.  The controller objects of
:mod:`pendulab.controllers` call :func:`controller_step` sample by sample (live use, tests), the
simulator's compiled kernels call the very same function, and the C emitter
(:mod:`pendulab.codegen`) restates it line by line -- its gcc round trip is compared with this
module.  Compiled by numba when installed (:func:`pendulab._jit.kernel`), plain Python otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, sgn, wrap
from ..layout import (
    C_LTI,
    C_NONE,
    C_PID,
    C_RST,
    C_STATE_FEEDBACK,
    C_SUPERVISOR,
    LTI_AC,
    LTI_N,
    LTI_NC,
    LTI_WRAP,
    MODE_STABILIZE,
    MODE_SWINGUP,
    PID_ANTIWINDUP,
    PID_BUMPLESS,
    PID_DCLAMP,
    PID_DTQ,
    PID_DTSCALE,
    PID_EDEAD,
    PID_ESCALE,
    PID_IBAND,
    PID_ICLAMP,
    PID_IDX,
    PID_KD,
    PID_KI,
    PID_KP,
    PID_OSCALE,
    PID_SETPOINT,
    PID_TF,
    PID_UDEAD,
    PID_UMAX,
    PID_UMIN,
    PID_WRAP,
    PIDS_D,
    PIDS_EPREV,
    PIDS_I,
    PIDS_K,
    PIDS_STAMP,
    PIDS_STARTED,
    RST_COEF,
    RST_IDX,
    RST_NR,
    RST_NS,
    RST_NT,
    RST_SETPOINT,
    RST_WRAP,
    SF_INT_IDX,
    SF_INT_REF,
    SF_K,
    SF_KI,
    SF_N,
    SF_WRAP,
    SFS_Z,
    SUP_BSIGN,
    SUP_J,
    SUP_K,
    SUP_LAW,
    SUP_MGL,
    SUP_NPOW,
    SUP_OFF,
    SUP_ON,
    SUP_SF,
    SUP_THETA,
    SUP_THETADOT,
    SUP_UMAX,
    SUP_USE_COS,
    SUPS_MODE,
    SUPS_SF,
)

__all__ = ["state_feedback_step", "pid_step", "rst_step", "lti_step", "supervisor_step",
           "controller_step"]


@kernel(inline=True)
def state_feedback_step(
    cpar: np.ndarray, off: int, cst: np.ndarray, soff: int, y: np.ndarray, Ts: float
) -> float:
    """``u = -K (y - x_ref) - Ki z``, ``z(k) = z(k-1) + (y[int_idx] - int_ref) Ts``.

    The block starts at ``cpar[off]`` and its memory at ``cst[soff]``.
    """
    n = int(cpar[off + SF_N])
    wi = int(cpar[off + SF_WRAP])
    u = 0.0
    for i in range(n):
        e = y[i] - cpar[off + SF_K + n + i]
        if i == wi:
            e = wrap(e)
        u -= cpar[off + SF_K + i] * e
    ki = cpar[off + SF_KI]
    if ki != 0.0:
        idx = int(cpar[off + SF_INT_IDX])
        cst[soff + SFS_Z] += (y[idx] - cpar[off + SF_INT_REF]) * Ts
        u -= ki * cst[soff + SFS_Z]
    return u


@kernel(inline=True)
def pid_step(cpar: np.ndarray, cst: np.ndarray, y: np.ndarray, Ts: float) -> float:
    """Parallel PID ``Kp e + Ki/s e + Kd s/(Tf s + 1) e`` on ``e = setpoint - y[idx]``:
    forward Euler for I, backward Euler for the filtered D, clamping anti-windup.

    The firmware options (``PID_ESCALE`` ... ``PID_DTQ``, all neutral by default) run the
    seeds' own PIDs as written: the error and the output in the firmware's units, dt in its
    time unit and from its clock, limits on the integral and on the derivative, an integral
    band, and a dead zone that zeroes a small output for a small error.
    """
    kp, ki, kd, tf = cpar[PID_KP], cpar[PID_KI], cpar[PID_KD], cpar[PID_TF]
    idx = int(cpar[PID_IDX])
    e = cpar[PID_SETPOINT] - y[idx]
    if cpar[PID_WRAP] != 0.0:
        e = wrap(e)
    e = e * cpar[PID_ESCALE]
    # the sample time the firmware computes with: its clock's ticks between samples, in its unit
    dt = Ts
    q = cpar[PID_DTQ]
    if q > 0.0:
        stamp = math.floor(cst[PIDS_K] * Ts / q + 1e-9) * q
        dt = stamp - cst[PIDS_STAMP]
        cst[PIDS_STAMP] = stamp
        cst[PIDS_K] += 1.0
    dt = dt * cpar[PID_DTSCALE]
    umin, umax = cpar[PID_UMIN], cpar[PID_UMAX]
    osc = cpar[PID_OSCALE]
    if cst[PIDS_STARTED] == 0.0:  # bumpless start: no derivative kick on the first sample
        if cpar[PID_BUMPLESS] != 0.0:
            cst[PIDS_EPREV] = e
        cst[PIDS_STARTED] = 1.0
    de = e - cst[PIDS_EPREV]
    dcl = cpar[PID_DCLAMP]
    if dcl > 0.0 and dt > 0.0:  # the firmware limits de/dt before Kd
        de = min(max(de / dt, -dcl), dcl) * dt
    # derivative with first-order filter, backward Euler: D = Kd s / (Tf s + 1)
    if tf + dt > 0.0:
        cst[PIDS_D] = (tf * cst[PIDS_D] + kd * de) / (tf + dt)
    cst[PIDS_EPREV] = e
    band = cpar[PID_IBAND]
    integrate = band <= 0.0 or abs(e) < band
    u_try = (kp * e + cst[PIDS_I] + ki * dt * e + cst[PIDS_D]) * osc
    # conditional integration (clamping anti-windup)
    if cpar[PID_ANTIWINDUP] != 0.0 and ((u_try > umax and e * ki > 0.0) or (u_try < umin and e * ki < 0.0)):
        integrate = False
    if integrate:
        cst[PIDS_I] += ki * dt * e
        icl = abs(ki) * cpar[PID_ICLAMP]
        if icl > 0.0:  # the firmware limits the integral of e before Ki
            cst[PIDS_I] = min(max(cst[PIDS_I], -icl), icl)
    u = kp * e + cst[PIDS_I] + cst[PIDS_D]
    if cpar[PID_EDEAD] > 0.0 and abs(e) < cpar[PID_EDEAD] and abs(u) < cpar[PID_UDEAD]:
        u = 0.0
    return min(max(u * osc, umin), umax)


@kernel(inline=True)
def rst_step(cpar: np.ndarray, cst: np.ndarray, y: np.ndarray) -> float:
    """``S(q^-1) u = T(q^-1) r - R(q^-1) y`` on one measured state (Landau's notation)."""
    nr, ns, nt = int(cpar[RST_NR]), int(cpar[RST_NS]), int(cpar[RST_NT])
    idx = int(cpar[RST_IDX])
    rk = cpar[RST_SETPOINT]
    yk = y[idx]
    if cpar[RST_WRAP] != 0.0:
        yk = wrap(yk - rk) + rk
    ro, so, to = RST_COEF, RST_COEF + nr, RST_COEF + nr + ns
    # histories: y[k..k-nr+1] at cst[0:nr], u[k-1..k-ns+1] at cst[nr:nr+ns-1], r at the end
    for j in range(nr - 1, 0, -1):
        cst[j] = cst[j - 1]
    cst[0] = yk
    rb = nr + ns
    for j in range(nt - 1, 0, -1):
        cst[rb + j] = cst[rb + j - 1]
    cst[rb] = rk
    acc = 0.0
    for j in range(nt):
        acc += cpar[to + j] * cst[rb + j]
    for j in range(nr):
        acc -= cpar[ro + j] * cst[j]
    for j in range(1, ns):
        acc -= cpar[so + j] * cst[nr + j - 1]
    u = acc / cpar[so]
    for j in range(ns - 1, 0, -1):
        cst[nr + j] = cst[nr + j - 1]
    if ns > 1:
        cst[nr] = u
    return u


@kernel(inline=True)
def lti_step(cpar: np.ndarray, cst: np.ndarray, y: np.ndarray) -> float:
    """``xc(k+1) = Ac xc + Bc e``, ``u = Cc xc + Dc e``, ``e = y - x_ref``."""
    nc, n, wi = int(cpar[LTI_NC]), int(cpar[LTI_N]), int(cpar[LTI_WRAP])
    oa = LTI_AC
    ob = oa + nc * nc
    oc = ob + nc * n
    od = oc + nc
    orf = od + n
    e = np.empty(n)
    for i in range(n):
        e[i] = y[i] - cpar[orf + i]
        if i == wi:
            e[i] = wrap(e[i])
    u = 0.0
    for j in range(nc):
        u += cpar[oc + j] * cst[j]
    for i in range(n):
        u += cpar[od + i] * e[i]
    xn = np.zeros(nc)
    for j in range(nc):
        acc = 0.0
        for l in range(nc):
            acc += cpar[oa + j * nc + l] * cst[l]
        for i in range(n):
            acc += cpar[ob + j * n + i] * e[i]
        xn[j] = acc
    for j in range(nc):
        cst[j] = xn[j]
    return u


@kernel(inline=True)
def supervisor_step(cpar: np.ndarray, cst: np.ndarray, y: np.ndarray, Ts: float) -> tuple[float, int]:
    """Swing-up outside the angle window, the stabilizer inside, with hysteresis (001 eq. 26).
    Returns ``(u, mode)``."""
    ti, tdi = int(cpar[SUP_THETA]), int(cpar[SUP_THETADOT])
    on, off = cpar[SUP_ON], cpar[SUP_OFF]
    delta = wrap(y[ti])
    thd = y[tdi]
    if cst[SUPS_MODE] == MODE_STABILIZE and abs(delta) > off:
        cst[SUPS_MODE] = MODE_SWINGUP
    elif cst[SUPS_MODE] == MODE_SWINGUP and abs(delta) < on:
        cst[SUPS_MODE] = MODE_STABILIZE
    if cst[SUPS_MODE] == MODE_STABILIZE:
        return state_feedback_step(cpar, SUP_SF, cst, SUPS_SF, y, Ts), MODE_STABILIZE
    law, k, npow = int(cpar[SUP_LAW]), cpar[SUP_K], cpar[SUP_NPOW]
    J, mgl, usw = cpar[SUP_J], cpar[SUP_MGL], cpar[SUP_UMAX]
    bsign, use_cos = cpar[SUP_BSIGN], cpar[SUP_USE_COS]
    th = y[ti]
    c = math.cos(th) if use_cos != 0.0 else 1.0
    if law == 0:
        # 001 eq. (24) with delta_s = |delta| (eq. 25): u = -Ksw |delta|^n sgn(theta_dot cos theta)
        u = -k * abs(delta) ** npow * sgn(thd * math.cos(th))
    else:
        # Astrom-Furuta energy pumping: E = J w²/2 + mgl (cos th - 1), target E = 0 (upright)
        E = 0.5 * J * thd * thd + mgl * (math.cos(th) - 1.0)
        u = k * (0.0 - E) * sgn(bsign * thd * c)
        if thd == 0.0 and E < 0.0:  # at rest at the bottom: start the swing
            u = usw
    if usw > 0.0:
        u = min(max(u, -usw), usw)
    return u, MODE_SWINGUP


@kernel(inline=True)
def controller_step(
    kind: int, cpar: np.ndarray, cst: np.ndarray, y: np.ndarray, Ts: float
) -> tuple[float, int]:
    """One sample of any controller kind: returns ``(u, mode)``; ``cst`` is updated in place."""
    if kind == C_STATE_FEEDBACK:
        return state_feedback_step(cpar, 0, cst, 0, y, Ts), MODE_STABILIZE
    if kind == C_PID:
        return pid_step(cpar, cst, y, Ts), MODE_STABILIZE
    if kind == C_RST:
        return rst_step(cpar, cst, y), MODE_STABILIZE
    if kind == C_LTI:
        return lti_step(cpar, cst, y), MODE_STABILIZE
    if kind == C_SUPERVISOR:
        return supervisor_step(cpar, cst, y, Ts)
    if kind == C_NONE:
        return 0.0, MODE_STABILIZE
    return 0.0, MODE_STABILIZE
