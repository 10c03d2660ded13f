"""Linear-system utilities python-control lacks without slycot: minimal realization,
rank tests and clean transfer functions.

All reductions use orthogonal staircase transformations (no controllability-matrix powers), so
they stay accurate for plants whose time scales differ by orders of magnitude (an armature
current at -1000 rad/s next to a pendulum at 5 rad/s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control
    import numpy.typing as npt

__all__ = [
    "staircase",
    "controllable_rank",
    "observable_rank",
    "minimal_realization",
    "minimal_tf",
    "minimal_coeffs",
    "coeff_summary",
    "siso_coeffs",
    "clean_poly",
    "TFSummary",
    "tf_summary",
]

_RTOL = 1e-9


def _tol(*mats: np.ndarray) -> float:
    scale = max((np.linalg.norm(m, 2) for m in mats if m.size), default=1.0)
    return float(_RTOL * max(scale, 1e-300))


def staircase(A: np.ndarray, B: np.ndarray, tol: float | None = None) -> tuple[np.ndarray, int]:
    """Orthogonal controllability staircase.

    Returns ``(Z, nc)`` with ``Z`` orthogonal such that in coordinates ``z = Z x`` the first
    ``nc`` states are the controllable subspace of ``(A, B)``.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    tol = _tol(A, B) if tol is None else tol
    Z = np.eye(n)
    At, Bt = A.copy(), B.copy()
    nc = 0
    block = Bt[:, :]
    while nc < n:
        sub = block[nc:, :]
        if sub.size == 0:
            break
        U, s, _ = np.linalg.svd(sub)
        r = int(np.sum(s > tol))
        if r == 0:
            break
        T = np.eye(n)
        T[nc:, nc:] = U.T
        At = T @ At @ T.T
        Bt = T @ Bt
        Z = T @ Z
        block = At[:, nc : nc + r]
        nc += r
    return Z, nc


def controllable_rank(A: np.ndarray, B: np.ndarray) -> int:
    """Dimension of the controllable subspace of ``(A, B)``."""
    return staircase(A, B)[1]


def observable_rank(A: npt.ArrayLike, C: npt.ArrayLike) -> int:
    """Dimension of the observable subspace of ``(A, C)``."""
    return staircase(np.asarray(A).T, np.asarray(C).T)[1]


def minimal_realization(
    A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike, D: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Remove uncontrollable then unobservable modes.

    Returns
    -------
    (Am, Bm, Cm, Dm) : tuple of ndarray
        A minimal realization with the same transfer function.
    """
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C, D))
    nz = np.abs(A[A != 0])
    if nz.size and nz.max() > 1e6 * nz.min():
        # balance first (a diagonal similarity, exact in binary): a realization of a transfer
        # function whose coefficients span 1e0..1e12 (000's Table 8 loop) otherwise has its
        # unit couplings fall under the rank tolerance, and real states would be dropped
        from scipy.linalg import matrix_balance

        scale: npt.NDArray[np.float64]
        _, (scale, perm) = matrix_balance(A, permute=False, separate=True)
        A = A * (1.0 / scale)[:, None] * scale[None, :]
        B = B / scale[:, None]
        C = C * scale[None, :]
    Z, nc = staircase(A, B)
    A1 = (Z @ A @ Z.T)[:nc, :nc]
    B1 = (Z @ B)[:nc]
    C1 = (C @ Z.T)[:, :nc]
    if nc == 0:
        return A1, B1, C1, D
    W, no = staircase(A1.T, C1.T)
    A2 = (W @ A1 @ W.T)[:no, :no]
    B2 = (W @ B1)[:no]
    C2 = (C1 @ W.T)[:, :no]
    return A2, B2, C2, D


def clean_poly(c: np.ndarray, scale: float, rtol: float = 1e-9) -> np.ndarray:
    """Zero coefficients that are rounding residue, judged at frequency *scale*.

    For ``c = [c_n, ..., c_0]`` (descending powers), ``c_k`` is dropped when
    ``|c_k| scale**k < rtol * max_j |c_j| scale**j``; leading zeros are stripped.
    """
    c = np.array(c, dtype=float)
    n = len(c) - 1
    w = np.abs(c) * scale ** np.arange(n, -1, -1, dtype=float)
    if w.max() == 0:
        return np.array([0.0])
    c[w < rtol * w.max()] = 0.0
    nz = np.flatnonzero(c)
    return c[nz[0] :] if nz.size else np.array([0.0])


def minimal_tf(
    sys: control.StateSpace, *, input: int = 0, output: int = 0, name: str | None = None
) -> control.TransferFunction:
    """SISO transfer function of a state-space channel after minimal realization.

    Exact pole–zero cancellations (uncontrollable or unobservable modes) are removed by the
    staircase reduction, and numerator coefficients that are rounding residue of an exact
    structural zero are set to zero, so no "ghost" zero near a cancelled pole survives.

    Returns
    -------
    control.TransferFunction
    """
    import control

    num, den = minimal_coeffs(sys.A, sys.B, sys.C, sys.D, input=input, output=output)
    dt = sys.dt if getattr(sys, "dt", 0) else 0
    labels = dict(
        inputs=[sys.input_labels[input]], outputs=[sys.output_labels[output]], name=name
    )
    return control.tf(num, den, dt, **labels)


def minimal_coeffs(
    A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike, D: npt.ArrayLike, *, input: int = 0,
    output: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending powers) of one channel after minimal realization
    (numpy only: what :func:`minimal_tf` wraps in a ``control.TransferFunction``)."""
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C, D))
    Am, Bm, Cm, Dm = minimal_realization(A, B[:, [input]], C[[output], :], D[[output]][:, [input]])
    if Am.shape[0] == 0:
        return np.array([float(Dm[0, 0])]), np.array([1.0])
    return siso_coeffs(Am, Bm, Cm, Dm)


def siso_coeffs(
    A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike, D: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending powers) of a SISO state-space model.

    ``num = det(sI - A + B C) - det(sI - A) + D det(sI - A)``; coefficients that are rounding
    residue at the model's frequency scale are zeroed (:func:`clean_poly`).
    """
    A, B, C = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C))
    d = float(np.asarray(D, dtype=float).ravel()[0]) if np.size(D) else 0.0
    if A.shape[0] == 0:
        return np.array([d]), np.array([1.0])
    den = np.real(np.poly(A))
    num = np.real(np.poly(A - B @ C)) - den + d * den
    scale = float(max(1.0, np.max(np.abs(np.linalg.eigvals(A)))))
    return clean_poly(num, scale), clean_poly(den, scale)


@dataclass(frozen=True)
class TFSummary:
    """Numerator, denominator, zeros, poles and DC gain of a SISO transfer function."""

    num: list[float]
    den: list[float]
    zeros: list[complex]
    poles: list[complex]
    dc_gain: float


def tf_summary(tf: control.TransferFunction) -> TFSummary:
    """Plain-number summary of a SISO ``control.TransferFunction`` (continuous time).

    The DC gain is ``inf`` (signed) when the plant has a pole at ``s = 0`` that is not cancelled.
    """
    return coeff_summary(np.squeeze(tf.num[0][0]), np.squeeze(tf.den[0][0]))


def coeff_summary(num: npt.ArrayLike, den: npt.ArrayLike) -> TFSummary:
    """:func:`tf_summary` of numerator/denominator coefficients (descending powers)."""
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    lead: float = den[0]
    num, den = num / lead, den / lead
    zeros = list(np.roots(num)) if len(num) > 1 else []
    poles = list(np.roots(den))
    if den[-1] != 0:
        dc = float(num[-1] / den[-1]) + 0.0
    elif num[-1] == 0:  # pragma: no cover - a minimal TF cannot have a common root
        dc = float("nan")
    else:
        dc = float(np.sign(num[-1])) * float("inf")
    return TFSummary(list(num), list(den), zeros, poles, dc)
