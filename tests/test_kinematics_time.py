"""Interval kinematics over boxes φ × T-cell of a trajectory (mean-value forms in T and
φ for τ, Jacobi's formula for det M): every enclosure must contain the point values
at sampled (T, φ) of its box, corners included, and the forms must be tighter than
the plain interval evaluation they refine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from critera.api import load_problem
from critera.evaluation import ProblemFunctions
from critera.kinematics import trig_forms

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "paper"


def _boxes(seed, n, w_phi=(-5, -1.5), w_T=(-5, -2)):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-np.pi, np.pi - 0.05, n)
    hi = lo + 10 ** rng.uniform(*w_phi, n)
    Tl = rng.uniform(0.0, 0.99, n)
    Th = Tl + 10 ** rng.uniform(*w_T, n)
    # some boxes share their T-cell (as ranges of one step do)
    Tl[: n // 4], Th[: n // 4] = Tl[n // 4: n // 2], Th[n // 4: n // 2]
    return lo, hi, Tl, Th


def _samples(seed, lo, hi, Tl, Th, k=40):
    rng = np.random.default_rng(seed + 1)
    u, v = rng.random((lo.size, k)), rng.random((lo.size, k))
    u[:, :4] = [0, 1, 0, 1]
    v[:, :4] = [0, 0, 1, 1]  # the four corners
    PH = lo[:, None] + u * (hi - lo)[:, None]
    TT = Tl[:, None] + v * (Th - Tl)[:, None]
    PH = np.minimum(PH, hi[:, None])
    TT = np.minimum(TT, Th[:, None])
    return PH, TT


@pytest.mark.parametrize("name", ["circle.toml", "cone.toml"])
@pytest.mark.parametrize("seed", [0, 1])
def test_enclosures_contain_sampled_points(name, seed):
    funcs = ProblemFunctions(load_problem(EXAMPLES / name))
    B = funcs.backend
    n = 300
    lo, hi, Tl, Th = _boxes(seed, n)
    ictx = funcs.interval_context(B.interval(lo, hi), B.interval(Tl, Th))
    assert ictx.time is not None  # the mean-value form in T is in use
    tau, det, rho = ictx.tau, ictx.det, ictx.rho
    crit = funcs.criterion_interval(ictx)
    PH, TT = _samples(seed, lo, hi, Tl, Th)
    k = PH.shape[1]
    ctx = funcs.point_context(PH.ravel(), TT.ravel())
    t = ctx.tau.reshape(n, k, 6)
    d = ctx.det.reshape(n, k)
    r = ctx.rho.reshape(n, k, 6)
    c = funcs.criterion_point(ctx).reshape(n, k)
    ok = ictx.sigma_ok
    assert ok.mean() > 0.5
    assert not np.any((t < tau.lo[:, None, :]) | (t > tau.hi[:, None, :]))
    assert not np.any((r < rho.lo[:, None, :]) | (r > rho.hi[:, None, :]))
    assert not np.any((d < det.lo[:, None]) | (d > det.hi[:, None]))
    assert not np.any((c < crit.lo[:, None]) | (c > crit.hi[:, None]))


@pytest.mark.parametrize("name", ["circle.toml", "cone.toml"])
def test_mean_value_in_time_is_tighter_than_the_plain_enclosure(name):
    funcs = ProblemFunctions(load_problem(EXAMPLES / name))
    B = funcs.backend
    n = 200
    lo, hi, Tl, Th = _boxes(3, n, w_phi=(-4, -3), w_T=(-3.5, -3))
    ictx = funcs.interval_context(B.interval(lo, hi), B.interval(Tl, Th))
    tau = ictx.tau
    plain = ictx.rho * ictx.sigma
    ok = ictx.sigma_ok
    w_mv = (tau.hi - tau.lo)[ok]
    w_plain = (plain.hi - plain.lo)[ok]
    assert np.all(w_mv <= w_plain)
    assert np.median(w_mv / w_plain) < 0.5


def test_det_by_jacobi_is_tighter_than_elimination_on_the_box():
    """Over a T-cell, interval elimination on the box's matrix loses the correlation of
    its entries; det M(c)·exp(tr(M⁻¹∂M)·Δ) keeps it: the singularity constraint is
    decided on boxes where elimination alone leaves it open."""
    from critera.intervals.determinant import det_enclosure

    funcs = ProblemFunctions(load_problem(EXAMPLES / "circle.toml"))
    B = funcs.backend
    lo = np.array([0.03, 1.0, -0.5])
    hi = lo + 0.05
    Tl = np.full(3, 0.61)
    Th = Tl + 0.001
    ictx = funcs.interval_context(B.interval(lo, hi), B.interval(Tl, Th))
    e_lo, e_hi = det_enclosure(*ictx.M_arrays)
    m = funcs.problem.det_min
    assert np.all((e_lo < m) & (e_hi > -m))  # elimination: undecided
    mv_lo, mv_hi = ictx._det_mean_value()
    assert np.all(mv_hi - mv_lo < 0.5 * (e_hi - e_lo))
    d = ictx.det  # the enclosure the constraint sees uses the mean-value form
    assert np.all((d.lo >= m) | (d.hi <= -m))  # decided
    PH, TT = _samples(5, lo, hi, Tl, Th)
    pd = funcs.point_context(PH.ravel(), TT.ravel()).det.reshape(PH.shape)
    assert np.all((pd >= d.lo[:, None]) & (pd <= d.hi[:, None]))


def test_time_derivative_forms_match_finite_differences():
    """∂/∂T of the 42 trigonometric forms (chain and product rules in trig_forms)
    against central differences of the forms at thin times (cone: ψ, x, y move)."""
    funcs = ProblemFunctions(load_problem(EXAMPLES / "cone.toml"))
    B = funcs.backend
    T = np.array([0.13, 0.5, 0.77])
    h = 1e-6

    def forms_at(t):
        iv = B.interval(t, t)
        pose = {k: funcs.path[k].interval({"T": iv}, B) for k in ("x", "y", "z", "psi", "theta")}
        pose = {k: B.interval(np.broadcast_to(v.lo, t.shape).copy(), np.broadcast_to(v.hi, t.shape).copy())
                for k, v in pose.items()}
        dpose = {k: funcs.path_derivatives[k].interval({"T": iv}, B) for k in pose}
        dpose = {k: B.interval(np.broadcast_to(v.lo, t.shape).copy(), np.broadcast_to(v.hi, t.shape).copy())
                 for k, v in dpose.items()}
        return trig_forms(B, funcs.problem.robot, pose, dpose)

    f_plus, _ = forms_at(T + h)
    f_minus, _ = forms_at(T - h)
    _, d = forms_at(T)
    for fp, fm, dd in zip(f_plus, f_minus, d):
        fd = (0.5 * (fp.lo + fp.hi) - 0.5 * (fm.lo + fm.hi)) / (2 * h)
        mid = 0.5 * (dd.lo + dd.hi)
        assert np.allclose(fd, mid, rtol=1e-5, atol=1e-4)


def test_thin_time_cache_goes_through_the_public_api_and_can_be_cleared():
    """Thin T cells: ProblemFunctions hands the cached forms, prepared forms and det
    polynomials to the context (IntervalContext's constructor arguments); the bounds are
    the same with the cache, without it (a context computing everything itself) and
    after clear_time_cache(); and they contain the point values."""
    from critera.kinematics import IntervalContext

    funcs = ProblemFunctions(load_problem(EXAMPLES / "circle.toml"))
    B = funcs.backend
    rng = np.random.default_rng(3)
    n = 12
    T = np.repeat(rng.uniform(0.0, 1.0, 3), 4)
    lo = rng.uniform(-1.0, 1.0, n)
    hi = lo + rng.uniform(0.0, 0.05, n)
    ictx = funcs.interval_context(B.interval(lo, hi), B.interval(T, T))
    assert ictx.det_poly_boxes is not None and len(funcs._thin_times.row) == 3
    own = IntervalContext(ictx.robot, ictx.pose, ictx.wrench, ictx.T, B, ictx.det_min,
                          ictx.problem, mean_value=ictx.mean_value, cells=ictx.cells,
                          cell_pose=ictx.cell_pose)
    assert own.det_poly_boxes is None
    for name in ("rho", "tau"):
        a, b = getattr(ictx, name), getattr(own, name)
        assert np.array_equal(a.lo, b.lo) and np.array_equal(a.hi, b.hi), name
    funcs.clear_time_cache()
    assert funcs._thin_times.row == {}
    again = funcs.interval_context(B.interval(lo, hi), B.interval(T, T))
    assert np.array_equal(again.det.lo, ictx.det.lo) and np.array_equal(again.det.hi, ictx.det.hi)
    phi = 0.5 * lo + 0.5 * hi
    pctx = funcs.point_context(phi, T)
    assert np.all((again.det.lo <= pctx.det) & (pctx.det <= again.det.hi))
