"""critera.kernel.draws: the SplitMix64 stream the kernel's one-time checks draw from —
its outputs against the published reference values, computed here with Python's integers,
and the three kinds of draws in their ranges, reproducible and varied."""

from __future__ import annotations

import numpy as np

from critera.kernel.draws import Draws

MASK = 2**64 - 1


def _splitmix64(seed, n):
    """SplitMix64 written with Python's integers (Steele, Lea and Flood, 2014)."""
    out, state = [], seed
    for _ in range(n):
        state = (state + 0x9E3779B97F4A7C15) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        out.append(z ^ (z >> 31))
    return out


def test_the_bits_are_splitmix64():
    # the first output from seed 0 is the value the algorithm's authors and its
    # reference implementation give
    assert _splitmix64(0, 1) == [0xE220A8397B1DCDAF]
    for seed in (0, 1, 20261225, 2**64 - 1):
        d = Draws(seed)
        got = [int(v) for v in d._bits(5)] + [int(v) for v in d._bits(3)]
        assert got == _splitmix64(seed, 8)


def test_the_kinds_of_draws():
    d = Draws(7)
    u = d.random((200, 50))
    assert u.shape == (200, 50) and u.dtype == np.float64
    assert u.min() >= 0.0 and u.max() < 1.0 and abs(u.mean() - 0.5) < 0.01
    k = d.integers(-16, 0, (10_000,))
    assert k.dtype == np.int64 and set(np.unique(k)) == set(range(-16, 0))
    z = d.standard_normal((100_000,))
    assert np.all(np.isfinite(z)) and abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02
    assert np.array_equal(Draws(7).random((200, 50)), u)  # reproducible
    assert not np.array_equal(Draws(8).random((200, 50)), u)
