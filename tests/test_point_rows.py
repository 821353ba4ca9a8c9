"""A point context's sub-contexts (:meth:`PointContext.rows`) hold the floats a context of
those poses computes (what the parent has computed is sliced, whichever it is), and
:meth:`ProblemFunctions.feasible_point` (its costly checks on sub-contexts of the poses the
others leave feasible) gives each constraint's own point check, pose by pose."""

from __future__ import annotations

import numpy as np

from critera.api import load_problem
from critera.evaluation import ProblemFunctions

NAMES = ("R", "C", "CB", "AB", "rho", "M", "det", "det_n", "sigma", "tau")


def _same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    na, nb = np.isnan(a), np.isnan(b)
    return a.shape == b.shape and np.array_equal(na, nb) and \
        np.array_equal(a[~na].view(np.int64), b[~nb].view(np.int64))


def _funcs(path):
    return ProblemFunctions(load_problem(path))


def test_rows_slice_what_is_computed_and_agree_with_fresh_contexts():
    funcs = _funcs("examples/paper/circle.toml")
    rng = np.random.default_rng(5)
    phi, T = rng.uniform(-np.pi, np.pi, 400), rng.uniform(0, 1, 400)
    idx = np.flatnonzero(rng.random(400) < 0.3)
    for computed in ((), ("AB",), ("rho", "det"), NAMES):
        ctx = funcs.point_context(phi, T)
        for name in computed:
            getattr(ctx, name)
        sub = ctx.rows(idx)
        fresh = funcs.point_context(phi[idx], T[idx])
        for name in NAMES:
            assert _same(getattr(sub, name), getattr(fresh, name)), (computed, name)


def test_feasible_point_is_every_constraints_own_check():
    for path in ("examples/nategh2009/pocket.toml", "examples/genhexkins/pocket.toml",
                 "examples/paper/circle.toml"):
        funcs = _funcs(path)
        tr = funcs.problem.trajectory
        rng = np.random.default_rng(6)
        phi = rng.uniform(-np.pi, np.pi, 3000)
        T = rng.uniform(tr.T0, tr.T1, 3000)
        got = funcs.feasible_point(funcs.point_context(phi, T))
        want = np.ones(3000, bool)
        for c in funcs.constraints:
            want &= np.broadcast_to(np.asarray(c.point(funcs.point_context(phi, T)), bool),
                                    (3000,))
        assert np.array_equal(got, want), path
        assert 0 < got.sum() < 3000 or path.endswith("circle.toml")


def test_sigma_of_a_batch_without_singular_poses_is_the_copied_matrices_solve():
    funcs = _funcs("examples/paper/circle.toml")
    rng = np.random.default_rng(7)
    ctx = funcs.point_context(rng.uniform(-np.pi, np.pi, 500), rng.uniform(0, 1, 500))
    assert (np.abs(ctx.det) > 0).all()
    Mt = np.swapaxes(ctx.M, -1, -2)
    ok = np.ones(500, bool)
    ref = np.linalg.solve(Mt[ok], ctx.wrench[ok][..., None])[..., 0]
    assert _same(ctx.sigma, ref)
