"""Private LTI helpers shared by :mod:`pendulab.analysis` and :mod:`pendulab.design`.

Everything here works on plain numpy matrices ``(A, B, C, D)`` of a SISO channel so that the
public functions can accept ``control.StateSpace``, ``control.TransferFunction`` or
``(num, den)`` coefficient pairs alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DimensionError, ParameterError, unknown

if TYPE_CHECKING:
    import control
    import numpy.typing as npt

__all__ = [
    "SisoModel",
    "to_statespace",
    "siso_model",
    "minimal_siso",
    "pole_is_stable",
    "channel_index",
]


@dataclass(frozen=True, eq=False)
class SisoModel:
    """One input→output channel as matrices; ``dt = 0`` means continuous time."""

    A: np.ndarray
    B: np.ndarray  # (n, 1)
    C: np.ndarray  # (1, n)
    D: float
    dt: float = 0.0

    @property
    def n(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    @property
    def continuous(self) -> bool:
        """True for a continuous-time model."""
        return self.dt == 0.0

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A``."""
        if self.n == 0:
            return np.zeros(0, dtype=complex)
        return np.linalg.eigvals(self.A)

    def to_control(self) -> control.StateSpace:
        """The model as ``control.StateSpace``."""
        import control

        return control.ss(self.A, self.B, self.C, [[self.D]], self.dt)


def to_statespace(sys: Any) -> control.StateSpace:
    """Convert a TF, SS or ``(num, den)`` pair to ``control.StateSpace``.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or tuple
        The system; a tuple is ``(num, den)`` in descending powers of ``s``.
    """
    import control

    if isinstance(sys, tuple) and len(sys) == 2:
        num = np.atleast_1d(np.asarray(sys[0], dtype=float))
        den = np.atleast_1d(np.asarray(sys[1], dtype=float))
        sys = make_tf(num, den)
    if isinstance(sys, control.TransferFunction):
        import warnings

        from scipy.signal import BadCoefficients

        with warnings.catch_warnings():
            # leading numerator coefficients ~1e-16 after cancellation; harmless here
            warnings.simplefilter("ignore", BadCoefficients)
            return control.tf2ss(sys)
    if isinstance(sys, control.StateSpace):
        return sys
    raise TypeError(
        f"expected control.StateSpace, control.TransferFunction or (num, den), got "
        f"{type(sys).__name__}"
    )


def make_tf(num: npt.ArrayLike, den: npt.ArrayLike, dt: float = 0.0) -> control.TransferFunction:
    """Build a ``control.TransferFunction`` with validation of the coefficients."""
    import control

    num = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    if den.size == 0:
        raise ParameterError("denominator is zero; give at least one nonzero coefficient")
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ParameterError("transfer-function coefficients must be finite numbers")
    if num.size == 0:
        num = np.zeros(1)
    if num.size > den.size:
        raise ParameterError(
            f"improper transfer function: numerator degree {num.size - 1} exceeds "
            f"denominator degree {den.size - 1}"
        )
    return control.tf(num, den, dt)


def channel_index(sys: control.StateSpace, which: int | str | None, kind: str) -> int:
    """Resolve an input/output given by index or name to an index."""
    labels = list(sys.input_labels if kind == "input" else sys.output_labels)
    count = len(labels)
    if which is None:
        if count != 1:
            raise DimensionError(
                f"the system has {count} {kind}s ({', '.join(labels)}); choose one by name "
                "or index"
            )
        return 0
    if isinstance(which, str):
        if which not in labels:
            raise unknown(kind, which, labels)
        return labels.index(which)
    idx = int(which)
    if not 0 <= idx < count:
        raise DimensionError(f"{kind} index {idx} out of range 0..{count - 1}")
    return idx


def siso_model(
    sys: Any, *, input: int | str | None = None, output: int | str | None = None
) -> SisoModel:
    """Extract one channel of *sys* as a :class:`SisoModel` (not reduced)."""
    ss = to_statespace(sys)
    i = channel_index(ss, input, "input")
    o = channel_index(ss, output, "output")
    A = np.asarray(ss.A, dtype=float)
    B = np.asarray(ss.B, dtype=float)[:, [i]]
    C = np.asarray(ss.C, dtype=float)[[o], :]
    D = float(np.asarray(ss.D, dtype=float)[o, i])
    dt = 0.0 if ss.dt in (0, None) else float(ss.dt)
    if ss.dt is True:
        dt = 1.0
    return SisoModel(A=A, B=B, C=C, D=D, dt=dt)


def minimal_siso(model: SisoModel) -> SisoModel:
    """Remove uncontrollable and unobservable states (orthogonal staircase, see
    :func:`pendulab.lti.minimal_realization`)."""
    from ..lti import minimal_realization

    if model.n == 0:
        return model
    Am, Bm, Cm, _ = minimal_realization(model.A, model.B, model.C, np.array([[model.D]]))
    if Am.shape[0] == 0:
        return SisoModel(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), model.D, model.dt)
    return SisoModel(A=Am, B=Bm, C=Cm, D=model.D, dt=model.dt)


def pole_is_stable(p: complex, dt: float, *, tol: float = 1e-9) -> bool:
    """Strict stability of one pole: ``Re p < 0`` (continuous) or ``|p| < 1`` (discrete)."""
    if dt == 0.0:
        return p.real < -tol * max(1.0, abs(p))
    return abs(p) < 1.0 - tol
