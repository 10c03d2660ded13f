"""Fragility checks of a design as the generated code will run it.

* **Coefficient sensitivity.**  The sampled closed loop (ZOH model of the plant at the design
  equilibrium + the controller as the generated code stores it) is rebuilt with every controller
  coefficient rounded to float32, and to 4 significant digits (the precision 002 printed its
  eq. 53 with); the poles are compared with the exact ones.  A pole that leaves the unit circle,
  or moves by more than ``tol`` relative to its own continuous-time value
  ``s = ln(z)/dt`` (absolute ``|dz| > tol`` for poles near z = 0), is reported.
* **Sample time.**  :func:`pendulab.sampling.sample_time_check`, the rule the simulator
  and the design functions apply.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import layout as L
from ._lit import round_sig, rounder

#: rad/s: poles slower than this (integrators, z = 1) are compared by absolute move in s
S_FLOOR = 0.1
#: spectral radii within this of 1 are marginal (a pure integrator such as a wheel angle), not unstable
UNIT_TOL = 1e-9

__all__ = ["S_FLOOR", "closed_loop_matrix", "pole_shift", "sensitivity"]


def closed_loop_matrix(ckind: int, cpar: np.ndarray, Phi: np.ndarray, Gam: np.ndarray, dt: float,
                       rnd: Callable = np.asarray) -> np.ndarray | None:
    """Closed-loop transition matrix of the linear part of the controller (packed ``cpar``) with
    coefficients passed through ``rnd``; None for a controller without a linear part."""
    n = Phi.shape[0]
    G = Gam.reshape(n, 1)
    c = np.asarray(cpar, dtype=float)
    T = float(rnd(dt))
    if ckind in (L.C_STATE_FEEDBACK, L.C_SUPERVISOR):
        off = 0 if ckind == L.C_STATE_FEEDBACK else L.SUP_SF
        K = rnd(c[off + L.SF_K:off + L.SF_K + n]).reshape(1, n)
        ki = float(rnd(c[off + L.SF_KI]))
        if ki == 0.0:
            return Phi - G @ K
        ii = int(c[off + L.SF_INT_IDX])
        Ci = np.zeros((1, n))
        Ci[0, ii] = 1.0
        Keff = K + ki * T * Ci  # u = -(K + Ki dt C_i) x - Ki z(k-1)
        top = np.hstack([Phi - G @ Keff, -G * ki])
        bot = np.hstack([T * Ci, np.ones((1, 1))])
        return np.vstack([top, bot])
    if ckind == L.C_PID:
        kp, ki, kd, tf = (float(v) for v in rnd(c[[L.PID_KP, L.PID_KI, L.PID_KD, L.PID_TF]]))
        idx = int(c[L.PID_IDX])
        a = tf / (tf + T)
        b = kd / (tf + T)
        Ac = np.array([[1.0, 0.0, 0.0], [0.0, a, -b], [0.0, 0.0, 0.0]])
        Bc = np.array([[ki * T], [b], [1.0]])
        Cc = np.array([[1.0, a, -b]])
        Dc = kp + ki * T + b
        C: np.ndarray = np.zeros((1, n))
        C[0, idx] = 1.0  # e = -y
        top = np.hstack([Phi - G * Dc @ C, G @ Cc])
        bot = np.hstack([-Bc @ C, Ac])
        return np.vstack([top, bot])
    if ckind == L.C_RST:
        nr, ns = int(c[L.RST_NR]), int(c[L.RST_NS])
        idx = int(c[L.RST_IDX])
        o = L.RST_COEF
        Rc = rnd(c[o:o + nr])
        Sc = rnd(c[o + nr:o + nr + ns])
        ny, nu = nr - 1, ns - 1
        N = n + ny + nu
        M = np.zeros((N, N))
        C = np.zeros(n)
        C[idx] = 1.0
        # u(k) = (-R0 y(k) - sum_j R_j y(k-j) - sum_j S_j u(k-j)) / S0 as a row on the state
        urow = np.zeros(N)
        urow[:n] = -Rc[0] * C / Sc[0]
        for j in range(1, nr):
            urow[n + j - 1] = -Rc[j] / Sc[0]
        for j in range(1, ns):
            urow[n + ny + j - 1] = -Sc[j] / Sc[0]
        M[:n, :] = G @ urow.reshape(1, N)
        M[:n, :n] += Phi
        if ny:
            M[n, :n] = C
            for j in range(1, ny):
                M[n + j, n + j - 1] = 1.0
        if nu:
            M[n + ny, :] = urow
            for j in range(1, nu):
                M[n + ny + j, n + ny + j - 1] = 1.0
        return M
    if ckind == L.C_LTI:
        nc = int(c[L.LTI_NC])
        oa, ob = L.LTI_AC, L.LTI_AC + nc * nc
        oc, od = ob + nc * n, ob + nc * n + nc
        Ac = rnd(c[oa:ob]).reshape(nc, nc)
        Bc = rnd(c[ob:oc]).reshape(nc, n)
        Cc = rnd(c[oc:od]).reshape(1, nc)
        Dc = rnd(c[od:od + n]).reshape(1, n)
        top = np.hstack([Phi + G @ Dc, G @ Cc])
        bot = np.hstack([Bc, Ac])
        return np.vstack([top, bot])
    return None


def pole_shift(p0: np.ndarray, p1: np.ndarray, dt: float) -> float:
    """Largest relative move of matched poles (continuous-time relative change; ``|dz|`` near 0)."""
    left = list(p1)
    worst = 0.0
    for z in p0:
        j = int(np.argmin([abs(z - w) for w in left]))
        w = left.pop(j)
        if abs(z) > 1e-3 and abs(w) > 1e-3:
            s0, s1 = np.log(complex(z)) / dt, np.log(complex(w)) / dt
            rel = abs(s1 - s0) / max(abs(s0), S_FLOOR)
        else:
            rel = abs(w - z)
        worst = max(worst, rel)
    return float(worst)


def sensitivity(ckind: int, cpar: np.ndarray, Phi: np.ndarray, Gam: np.ndarray, dt: float, *,
                float_type: str, tol: float = 0.05) -> tuple[dict, list[str]]:
    """Pole sensitivity of the sampled loop to the rounding of the stored coefficients.

    Returns ``(info, warnings)``; ``info`` has the exact spectral radius and, per rounding
    (``float32``, ``4 digits``), the radius and the largest relative pole move.
    """
    M0 = closed_loop_matrix(ckind, cpar, Phi, Gam, dt)
    if M0 is None:
        return {}, []
    p0 = np.linalg.eigvals(M0)
    r0 = float(max(abs(p0)))
    info: dict = {"radius": r0, "poles": [complex(z) for z in p0], "tolerance": tol}
    warns: list[str] = []
    if r0 > 1.0 + UNIT_TOL:
        warns.append(f"the sampled closed loop (linear model, exact coefficients) is unstable: "
                     f"spectral radius {r0:.6g} > 1")
    rounding = {"float32": rounder("float32"), "4 digits": lambda a: round_sig(a, 4)}
    if float_type == "float64":
        rounding["float64"] = rounder("float64")
    for label, rnd in rounding.items():
        M1 = closed_loop_matrix(ckind, cpar, Phi, Gam, dt, rnd)
        assert M1 is not None  # same controller kind as M0, which has a linear part
        p1 = np.linalg.eigvals(M1)
        r1 = float(max(abs(p1)))
        shift = pole_shift(p0, p1, dt)
        info[label] = {"radius": r1, "max_relative_pole_shift": shift}
        relevant = label == float_type or label == "4 digits"
        if not relevant:
            continue
        where = (f"with coefficients rounded to {label}" if label != "4 digits" else
                 "with coefficients printed to 4 significant digits (as 002 eq. 53)")
        if r0 <= 1.0 + UNIT_TOL < r1:
            warns.append(f"{where} a closed-loop pole leaves the unit circle (radius {r0:.6g} -> {r1:.6g})")
        elif shift > tol:
            warns.append(f"{where} closed-loop poles move by {shift:.3g} (relative) > {tol:g}: "
                         "the design is ill-conditioned")
    return info, warns
