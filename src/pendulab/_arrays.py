"""Array checks shared by the estimation filters and the identifiers."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .errors import DataError

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["as_1d"]


def as_1d(x: npt.ArrayLike, name: str) -> np.ndarray:
    """A finite float 1-D array, or a :class:`~pendulab.errors.DataError` naming *name*."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        raise DataError(f"{name} must be one-dimensional, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        k = int(np.flatnonzero(~np.isfinite(a))[0])
        raise DataError(f"{name} has a non-finite value at sample {k}")
    return a
