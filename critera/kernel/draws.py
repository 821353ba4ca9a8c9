"""Deterministic draws for the kernel's one-time checks, without :mod:`numpy.random`.

The compiled kernel checks once per process that it computes this numpy's floats (the
order in which BLAS and einsum sum, :mod:`critera.kernel.points`, :mod:`.det`,
:mod:`.systems`, :mod:`.tau`) on many made-up inputs.  Importing :mod:`numpy.random` for
them cost about 11 ms of every cold run; these draws need only the SplitMix64 sequence
(Steele, Lea and Flood, 2014) on numpy's unsigned integers.  They certify nothing: they
only make inputs of varied sign, magnitude and pattern, the same in every process.
"""

from __future__ import annotations

import math

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


class Draws:
    """A reproducible stream of draws from ``seed`` with the three kinds the checks use
    (:meth:`random`, :meth:`integers`, :meth:`standard_normal`), shaped like numpy's."""

    def __init__(self, seed: int):
        self._state = np.uint64(seed % 2**64)

    def _bits(self, n: int) -> np.ndarray:
        """``n`` SplitMix64 outputs (uint64) following the stream's state."""
        k = np.arange(1, n + 1, dtype=np.uint64)
        with np.errstate(over="ignore"):
            z = self._state + k * _GOLDEN  # wraps modulo 2**64, as SplitMix64 does
            self._state = z[-1] if n else self._state
            z = (z ^ (z >> np.uint64(30))) * _M1
            z = (z ^ (z >> np.uint64(27))) * _M2
        return z ^ (z >> np.uint64(31))

    def random(self, shape) -> np.ndarray:
        """Floats in [0, 1): the top 53 bits of each draw."""
        n = math.prod(np.atleast_1d(shape)) if np.ndim(shape) else int(shape)
        u = (self._bits(n) >> np.uint64(11)).astype(np.float64) * 2.0**-53
        return u.reshape(shape)

    def integers(self, low: int, high: int, shape) -> np.ndarray:
        """Integers in ``[low, high)`` (int64)."""
        u = self.random(shape)
        return np.minimum(low + np.floor(u * (high - low)), high - 1).astype(np.int64)

    def standard_normal(self, shape) -> np.ndarray:
        """Normally distributed floats (Box–Muller on two uniform draws)."""
        u1 = 1.0 - self.random(shape)  # in (0, 1]: the logarithm is finite
        u2 = self.random(shape)
        return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)
