"""The noise generator of the compiled kernels, with its state in an explicit array.

The simulator used to draw its sensor noise and random disturbances from numba's global
``np.random`` (one hidden Mersenne Twister per thread, seeded with ``np.random.seed(seed)``).
A batch kernel that steps many trials in lock-step cannot do that: every trial needs a stream of
its own.  These functions are numba's generator written out -- MT19937 seeded as numba's
``numba_rnd_init`` does, doubles as ``(a >> 5, b >> 6)`` 53-bit fractions, normals by the polar
method with the second deviate cached -- on a state vector laid out in :mod:`pendulab.layout`
(``RNG_*``).  Trial ``i`` seeded with ``seed + i`` therefore draws exactly the numbers it drew
from ``np.random`` before, whether it runs alone or as one lane of a batch
(``tests/sim/test_batch.py`` checks the streams against numba's own).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..layout import RNG_GAUSS, RNG_HAS_GAUSS, RNG_INDEX, RNG_SIZE

__all__ = ["rng_seed", "std_normal", "new_state"]

_N = 624
_M = 397


def new_state(seed: int) -> np.ndarray:
    """A generator state seeded with ``seed`` (as ``np.random.seed(seed)`` in numba)."""
    st = np.zeros(RNG_SIZE)
    rng_seed(st, seed)
    return st


@kernel()
def rng_seed(st, seed):
    """Seed like numba's ``np.random.seed(seed)`` (Knuth's initialisation, seed mod 2**32)."""
    s = int(seed) & 0xFFFFFFFF
    for pos in range(_N):
        st[pos] = s
        s = (1812433253 * (s ^ (s >> 30)) + pos + 1) & 0xFFFFFFFF
    st[RNG_INDEX] = _N
    st[RNG_HAS_GAUSS] = 0.0
    st[RNG_GAUSS] = 0.0


@kernel()
def _twist(st):
    """Regenerate the 624 words (numba_rnd_shuffle)."""
    for i in range(_N):
        y = (int(st[i]) & 0x80000000) | (int(st[(i + 1) % _N]) & 0x7FFFFFFF)
        v = int(st[(i + _M) % _N]) ^ (y >> 1)
        if y & 1:
            v ^= 0x9908B0DF
        st[i] = v


@kernel(inline=True)
def _next32(st):
    idx = int(st[RNG_INDEX])
    if idx >= _N:
        _twist(st)
        idx = 0
    y = int(st[idx])
    st[RNG_INDEX] = idx + 1
    y ^= y >> 11
    y ^= (y << 7) & 0x9D2C5680
    y ^= (y << 15) & 0xEFC60000
    y ^= y >> 18
    return y


@kernel(inline=True)
def _next_double(st):
    a = _next32(st) >> 5
    b = _next32(st) >> 6
    return (b + a * 67108864.0) / 9007199254740992.0


@kernel()
def std_normal(st):
    """One standard normal deviate (numba's ``np.random.standard_normal()``)."""
    if st[RNG_HAS_GAUSS] != 0.0:
        st[RNG_HAS_GAUSS] = 0.0
        return st[RNG_GAUSS]
    while True:
        x1 = 2.0 * _next_double(st) - 1.0
        x2 = 2.0 * _next_double(st) - 1.0
        r2 = x1 * x1 + x2 * x2
        if r2 < 1.0 and r2 != 0.0:
            break
    f = math.sqrt(-2.0 * math.log(r2) / r2)
    st[RNG_GAUSS] = f * x1
    st[RNG_HAS_GAUSS] = 1.0
    return f * x2
