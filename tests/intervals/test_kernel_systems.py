"""The compiled Krawczyk solve (critera.kernel.systems, krawczyk.h): PreconditionedSystem.solve's
enclosures and ``ok`` bit for bit on the numpy path's, on random systems of several batch
shapes, iteration counts, own and other matrices, point and interval right-hand sides and
special values; exact solutions (mpmath) inside; the numpy path where the kernel is off.
Skipped where the kernel is not built."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import agrees_or_skip
from interval_matrices import boxes, inside, mp_solve, random_matrices, sample_in_box, vec_boxes

from critera import kernel
from critera.intervals import linear_system
from critera.intervals.linear_system import PreconditionedSystem
from critera.kernel import systems

pytest.importorskip("critera.kernel._bounds", reason="the compiled kernel is not built")

SPECIAL = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -1e-310])


@pytest.fixture
def compiled(monkeypatch):
    import critera.kinematics  # noqa: F401  (installs the hooks)

    monkeypatch.setenv(kernel.ENV, "compiled")
    kernel.reset()
    assert linear_system.compiled_solve is systems.solve
    yield
    kernel.reset()


def _both(monkeypatch, system, *args, **kw):
    """``system.solve`` on the compiled path (checked to be taken) and on the numpy path."""
    calls = []
    real = systems._call

    def counting(*a):
        calls.append(1)
        return real(*a)

    with np.errstate(all="ignore"):
        with monkeypatch.context() as m:
            m.setattr(systems, "_call", counting)
            got = system.solve(*args, **kw)
        assert calls, "the compiled solve did not run"
        with monkeypatch.context() as m:
            m.setattr(linear_system, "compiled_solve", None)
            want = system.solve(*args, **kw)
    return got, want


def _assert_same(got, want):
    for g, w in zip(got, want):
        g, w = np.asarray(g), np.asarray(w)
        assert g.shape == w.shape and g.dtype == w.dtype
        np.testing.assert_array_equal(g, w)
        assert np.array_equal(np.signbit(g), np.signbit(w))


@pytest.mark.parametrize("batch", [(), (1,), (2,), (7,), (3, 4), (300,)])
@pytest.mark.parametrize("rel", [0.0, 1e-9, 1e-3])
def test_the_solve_is_the_numpy_codes_bit_for_bit(compiled, monkeypatch, batch, rel):
    rng = np.random.default_rng(len(batch) * 100 + int(rel * 1e3) + sum(batch))
    N = int(np.prod(batch))
    A = random_matrices(rng, N, cond=30.0).reshape(batch + (6, 6))
    A_lo, A_hi = (A, A) if rel == 0 else boxes(A, rel)
    system = PreconditionedSystem(A_lo, A_hi)
    b = rng.standard_normal(batch + (6,)) * 10.0 ** rng.integers(-3, 3, batch + (6,))
    b_lo, b_hi = vec_boxes(b, 1e-6)
    Ac = 0.5 * A_lo + 0.5 * A_hi
    for it in (0, 1, 2, 3, 4):
        _assert_same(*_both(monkeypatch, system, b, b, iterations=it))
        _assert_same(*_both(monkeypatch, system, b_lo, b_hi, iterations=it))
        _assert_same(*_both(monkeypatch, system, b_lo, b_hi, iterations=it, A_lo=Ac, A_hi=Ac))
        _assert_same(*_both(monkeypatch, system, b, b, iterations=it,
                            A_lo=0.75 * A_lo + 0.25 * A_hi, A_hi=0.25 * A_lo + 0.75 * A_hi))
    # a right-hand side that broadcasts (one for the whole batch)
    _assert_same(*_both(monkeypatch, system, b_lo.reshape(-1, 6)[0], b_hi.reshape(-1, 6)[0]))


def test_special_values_and_singular_systems(compiled, monkeypatch):
    """NaN, infinities, huge and subnormal entries, exactly singular and nearly singular
    matrices: the numpy code's enclosures and ok, bit for bit; ok False where a matrix or a
    right-hand side is not finite or a matrix singular, with the entire line there."""
    rng = np.random.default_rng(5)
    N = 40
    A = random_matrices(rng, N, cond=10.0)
    A[0] = 0.0
    A[1, 0] = A[1, 1]
    A[2, 3, 3] = np.nan
    A[3, 0, 5] = np.inf
    A[4] = random_matrices(rng, 1, cond=1e15)[0]
    A[5] *= 1e300
    A[6] *= 1e-300
    with np.errstate(all="ignore"):
        A_lo, A_hi = boxes(A, 1e-8)
    A_hi[7, 2, 2] = A_lo[7, 2, 2] + 1e3   # wide: not verified
    system = PreconditionedSystem(A_lo, A_hi)
    b = rng.standard_normal((N, 6))
    b.reshape(-1)[::13] = SPECIAL[np.arange(b.size)[::13] % SPECIAL.size]
    b[8] = -0.0
    b[9, 2] = np.nan
    b[10, 1] = np.inf
    for it in (0, 1, 3):
        for args in ((b, b), (b - 1e-9, b + 1e-9)):
            got, want = _both(monkeypatch, system, *args, iterations=it)
            _assert_same(got, want)
            x_lo, x_hi, ok = got
            assert not ok[[0, 1, 2, 3, 7, 9, 10]].any()
            assert ok[8] and ok[11:].sum() >= 20
            assert np.all(x_lo[~ok] == -np.inf) and np.all(x_hi[~ok] == np.inf)


def test_exact_solutions_inside(compiled):
    """Every sampled matrix and right-hand side of the boxes: the exact solution (mpmath)
    lies in the compiled enclosure (with the box's own matrices and with a centre's)."""
    rng = np.random.default_rng(11)
    A = random_matrices(rng, 6, cond=100.0)
    A_lo, A_hi = boxes(A, 1e-4)
    b = rng.standard_normal((6, 6))
    b_lo, b_hi = vec_boxes(b, 1e-4)
    system = PreconditionedSystem(A_lo, A_hi)
    for it in (0, 1, 3):
        x_lo, x_hi, ok = system.solve(b_lo, b_hi, iterations=it)
        assert ok.all()
        As = sample_in_box(rng, A_lo, A_hi, 3)
        bs = sample_in_box(rng, b_lo, b_hi, 3)
        for k in range(3):
            for i in range(6):
                x = mp_solve(As[k, i], bs[k, i])
                assert all(inside(x_lo[i, j], x[j], x_hi[i, j]) for j in range(6))
        xc_lo, xc_hi, okc = system.solve(b, b, iterations=it, A_lo=A, A_hi=A)
        assert okc.all()
        for i in range(6):
            x = mp_solve(A[i], b[i])
            assert all(inside(xc_lo[i, j], x[j], xc_hi[i, j]) for j in range(6))


def test_the_numpy_path_without_the_kernel(monkeypatch):
    """CRITERA_KERNEL=numpy: the compiled solve declines and the numpy code runs."""
    import critera.kinematics  # noqa: F401

    monkeypatch.setenv(kernel.ENV, "numpy")
    kernel.reset()
    try:
        system = PreconditionedSystem(np.eye(6)[None], np.eye(6)[None])
        assert systems.solve(system, np.ones(6), np.ones(6)) is None
        x_lo, x_hi, ok = system.solve(np.ones(6), np.ones(6))
        assert ok.all() and np.all(x_lo <= 1.0) and np.all(x_hi >= 1.0)
    finally:
        kernel.reset()


def test_the_check_finds_a_disagreement(compiled, monkeypatch):
    """The run-time check compares the whole solve with the numpy code: a kernel that is
    one float off somewhere fails it (and the numpy code is then used)."""
    fn = systems._fn()
    agrees_or_skip(systems._check(fn), "the Krawczyk solve's sums")

    def off(*args):
        fn(*args)
        x_hi = args[-2]
        x_hi[-1, -1] = np.nextafter(x_hi[-1, -1], np.inf)

    assert not systems._check(off)
    monkeypatch.setattr(systems, "_agrees", None)
    monkeypatch.setattr(systems, "_fn", lambda: off)
    system = PreconditionedSystem(np.eye(6)[None] * 2.0, np.eye(6)[None] * 2.0)
    assert systems.solve(system, np.ones(6), np.ones(6)) is None
    assert systems._agrees is False


def test_larger_systems_are_left_to_numpy(compiled):
    system = PreconditionedSystem(np.eye(9)[None], np.eye(9)[None])
    assert systems.solve(system, np.ones(9), np.ones(9)) is None
    x_lo, x_hi, ok = system.solve(np.ones(9), np.ones(9))
    assert ok.all()
