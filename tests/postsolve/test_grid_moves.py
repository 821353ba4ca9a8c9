"""The grid moves of a boundary (:func:`critera.postsolve.minimax_law.grid_moves`, its grid's
geometry computed once and the last boundary's arrays given again) are those of the direct
computation, for random and extreme cells and limits, called in any order."""

from __future__ import annotations

import numpy as np
import pytest

from critera.postsolve.minimax_law import grid_moves


def _direct(cells, limit_cells):
    """grid_moves as it was written first: everything from the cells."""
    m = cells.size
    bad = np.concatenate([~cells, ~cells]).astype(np.int64)
    P = np.concatenate([[0], np.cumsum(bad)])
    a = np.arange(m)[:, None]
    b = np.arange(m)[None, :]
    up = (b - a) % m
    down = (a - b) % m
    up_ok = (P[a + up] - P[a]) == 0
    down_ok = (P[b + down] - P[b]) == 0
    d_up = np.where(up_ok, up, np.inf)
    d_down = np.where(down_ok, down, np.inf)
    d = np.minimum(d_up, d_down)
    s = np.where(d_up <= d_down, 1, -1)
    s[up == 0] = 0
    d[up == 0] = 0
    if limit_cells is not None:
        d = np.where(d <= limit_cells, d, np.inf)
    return d, s


def _same(x, y):
    return x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y)


def test_moves_are_the_direct_computations():
    rng = np.random.default_rng(8)
    cases = [(np.ones(180, bool), None), (np.zeros(180, bool), 3), (np.ones(1, bool), None),
             (np.zeros(2, bool), None), (np.ones(7, bool), 0)]
    for _ in range(60):
        m = int(rng.choice([3, 12, 180]))
        cells = rng.random(m) < rng.uniform(0.2, 1.0)
        limit = None if rng.random() < 0.3 else int(rng.integers(0, m))
        cases.append((cells, limit))
        cases.append((cells, limit))  # the same boundary again: the kept arrays
        cases.append((cells.copy(), None if limit is None else limit + 1))
    for cells, limit in cases:
        d, s = grid_moves(cells, limit)
        rd, rs = _direct(cells, limit)
        assert _same(d, rd) and _same(s, rs)


def test_moves_are_read_only():
    d, s = grid_moves(np.ones(10, bool), 2)
    with pytest.raises(ValueError):
        d[0, 0] = 1.0
    with pytest.raises(ValueError):
        s[0, 0] = 1
