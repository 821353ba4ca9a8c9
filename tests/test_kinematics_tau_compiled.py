"""τ's mean-value form through the compiled kernel (critera/kernel/tau.h, critera.kernel.tau):
the derivative magnitudes of leg_forces.dtau_magnitude bit for bit on the numpy code's, on
random inputs with special values and on the interval contexts of the paper's trajectories
(φ and T forms); the contexts' τ and σ the same floats with and without the kernel's solve and
τ pass; the point kinematics' τ at sampled poses inside.  Skipped where the kernel is not
built."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import agrees_or_skip

from critera import kernel
from critera.api import load_problem
from critera.evaluation import ProblemFunctions
from critera.intervals import linear_system
from critera.kernel import tau as ktau
from critera.kinematics import leg_forces

pytest.importorskip("critera.kernel._bounds", reason="the compiled kernel is not built")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "paper"


@pytest.fixture
def compiled(monkeypatch):
    monkeypatch.setenv(kernel.ENV, "compiled")
    kernel.reset()
    if ktau._fn() is None:
        pytest.skip("this build has no tau_dmag")
    yield
    kernel.reset()


def _numpy_only(monkeypatch):
    """The numpy code for the solve and the τ pass (the rest of the kernel left on)."""
    monkeypatch.setattr(ktau, "_fn", lambda: None)
    monkeypatch.setattr(linear_system, "compiled_solve", None)


@pytest.mark.parametrize("n", [1, 2, 3, 17, 250])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_magnitudes_are_the_numpy_codes(compiled, n, seed):
    """Random boxes with signed zeros, infinities, NaNs, empty and unbounded intervals and
    unverified systems: the kernel's three magnitudes, bit for bit, with and without a
    derivative of the wrench."""
    fn = ktau._fn()
    rng = np.random.default_rng(seed)
    with np.errstate(all="ignore"):
        ctx, d_lo, d_hi, dW, s, rho, h = ktau._case(rng, n)
        for w in (None, dW):
            got = ktau._call(fn, ctx, d_lo, d_hi, w, s, rho, h)
            with pytest.MonkeyPatch.context() as m:
                _numpy_only(m)
                want = leg_forces.dtau_magnitude(ctx, d_lo, d_hi, w, s, rho, h)
            for g, x in zip(got, want):
                assert g.shape == x.shape == (n, 6)
                np.testing.assert_array_equal(g, x)
            assert np.isfinite(want[0]).any()


def _boxes(seed, n):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-np.pi, np.pi - 0.05, n)
    hi = lo + 10 ** rng.uniform(-5, -1.5, n)
    Tl = rng.uniform(0.0, 0.99, n)
    Th = Tl + 10 ** rng.uniform(-5, -2, n)
    return lo, hi, Tl, Th


@pytest.mark.parametrize("name", ["circle.toml", "cone.toml"])
def test_contexts_tau_is_the_same_floats_and_holds_the_samples(compiled, monkeypatch, name):
    """The paper's trajectories over random boxes φ × T-cell: τ, σ and the smear of the
    compiled path are the floats of the numpy solve and τ pass (the forms on the kernel in
    both), the compiled pass ran, and τ holds the point kinematics' values at samples."""
    funcs = ProblemFunctions(load_problem(EXAMPLES / name))
    B = funcs.backend
    n = 120
    lo, hi, Tl, Th = _boxes(3, n)
    calls = []
    real = ktau._call
    monkeypatch.setattr(ktau, "_call", lambda *a: calls.append(1) or real(*a))
    ictx = funcs.interval_context(B.interval(lo, hi), B.interval(Tl, Th))
    got = (ictx.tau, ictx.sigma, ictx.smear())
    assert calls
    with monkeypatch.context() as m:
        _numpy_only(m)
        ref = funcs.interval_context(B.interval(lo, hi), B.interval(Tl, Th))
        want = (ref.tau, ref.sigma, ref.smear())
    for g, w in zip(got[:2], want[:2]):
        np.testing.assert_array_equal(np.asarray(g.lo), np.asarray(w.lo))
        np.testing.assert_array_equal(np.asarray(g.hi), np.asarray(w.hi))
    for g, w in zip(got[2], want[2]):
        np.testing.assert_array_equal(g, w)
    rng = np.random.default_rng(4)
    u, v = rng.random((n, 12)), rng.random((n, 12))
    u[:, :4], v[:, :4] = [0, 1, 0, 1], [0, 0, 1, 1]
    PH = np.minimum(lo[:, None] + u * (hi - lo)[:, None], hi[:, None])
    TT = np.minimum(Tl[:, None] + v * (Th - Tl)[:, None], Th[:, None])
    t = funcs.point_context(PH.ravel(), TT.ravel()).tau.reshape(n, 12, 6)
    t_lo, t_hi = np.asarray(got[0].lo)[:, None], np.asarray(got[0].hi)[:, None]
    ok = np.isfinite(t)
    assert ok.mean() > 0.5
    assert np.all((t >= t_lo) | ~ok) and np.all((t <= t_hi) | ~ok)


def test_the_numpy_path_without_the_kernel(monkeypatch):
    monkeypatch.setenv(kernel.ENV, "numpy")
    kernel.reset()
    try:
        rng = np.random.default_rng(0)
        with np.errstate(all="ignore"):
            ctx, d_lo, d_hi, dW, s, rho, h = ktau._case(rng, 4)
            assert ktau.dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, h,
                                       leg_forces.dtau_magnitude) is None
            mags = leg_forces.dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, h)
        assert all(m.shape == (4, 6) for m in mags)
    finally:
        kernel.reset()


def test_the_check_finds_a_disagreement(compiled, monkeypatch):
    """A kernel one float off somewhere fails the run-time check, and the numpy code runs."""
    fn = ktau._fn()
    agrees_or_skip(ktau._check(fn, leg_forces.dtau_magnitude), "τ's derivative products")

    def off(*args):
        fn(*args)
        mt = args[-3]
        k = np.flatnonzero(np.isfinite(mt))[-1]
        mt.reshape(-1)[k] = np.nextafter(mt.reshape(-1)[k], np.inf)

    monkeypatch.setattr(ktau, "_agrees", None)
    assert not ktau._check(off, leg_forces.dtau_magnitude)
    monkeypatch.setattr(ktau, "_fn", lambda: off)
    rng = np.random.default_rng(1)
    with np.errstate(all="ignore"):
        ctx, d_lo, d_hi, dW, s, rho, h = ktau._case(rng, 5)
    assert ktau.dtau_magnitude(ctx, d_lo, d_hi, None, s, rho, h,
                               leg_forces.dtau_magnitude) is None
    assert ktau._agrees is False
