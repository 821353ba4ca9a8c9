"""The compiled point kinematics' leg vectors (critera/kernel/point_legs.h) give the floats of
:class:`critera.kinematics.point.PointContext`'s numpy code bit for bit: ``R·b_i`` (numpy's
einsum), the leg vectors, their lengths (numpy's norm) and the rows of M (numpy's cross), on
random poses of the example robot and on operands with zeros of both signs, infinities,
NaNs, subnormals and huge values; and a context on the compiled path holds the numpy
path's arrays."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import agrees_or_skip

from critera.kernel import kernel, points
from critera.kinematics.point import PointContext
from critera.kinematics.rotation import rotation_matrices


@pytest.fixture(autouse=True)
def _compiled():
    if kernel() is None or not hasattr(kernel(), "point_legs"):
        pytest.skip("the compiled kernel is not in use")


def _same(a, b):
    """The same floats, the sign of zero included (NaNs: the same places)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    na, nb = np.isnan(a), np.isnan(b)
    return np.array_equal(na, nb) and np.array_equal(a[~na].view(np.int64), b[~nb].view(np.int64))


def _reference(R, C, b, A):
    CB = np.einsum("njk,ik->nij", R, b)
    AB = C[:, None, :] + CB - A[None, :, :]
    return CB, AB, np.linalg.norm(AB, axis=-1), np.concatenate([AB, np.cross(CB, AB)], axis=-1)


def _check(R, C, b, A):
    with np.errstate(all="ignore"):
        ref = _reference(R, C, b, A)
        CB, AB = points.legs(R, C, b, A)
        got = (CB, AB, points.lengths(AB), points.m_rows(CB, AB))
    for g, r in zip(got, ref):
        assert _same(g, r)


def _robot_like(rng):
    ang = np.linspace(0, 2 * np.pi, 7)[:-1]
    b = np.stack([10 * np.cos(ang + 0.3), 10 * np.sin(ang + 0.3), np.zeros(6)], -1)
    A = np.stack([20 * np.cos(ang), 20 * np.sin(ang), np.zeros(6)], -1)
    return np.ascontiguousarray(b), np.ascontiguousarray(A)


def test_random_poses_give_the_numpy_floats():
    rng = np.random.default_rng(11)
    b, A = _robot_like(rng)
    for n in (0, 1, 2, 3, 7, 1000, 20001):
        R = rotation_matrices(rng.uniform(-np.pi, np.pi, n), rng.uniform(0, 0.3, n),
                              rng.uniform(-np.pi, np.pi, n))
        C = rng.normal(size=(n, 3)) * [4, 4, 1] + [0, 0, 55]
        _check(R, np.ascontiguousarray(C), b, A)


def test_special_values_give_the_numpy_floats():
    rng = np.random.default_rng(12)
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, -5e-324, 1e308, -1e308,
                        1e-160, 2.0 ** -1022])
    for _ in range(20):
        R = rng.choice(special, size=(500, 3, 3))
        keep = rng.random(R.shape) < 0.5
        R[keep] = rng.normal(size=keep.sum()) * 10.0 ** rng.integers(-5, 6, keep.sum())
        C = rng.choice(special, size=(500, 3))
        b = rng.choice(special, size=(6, 3))
        b[rng.random(b.shape) < 0.5] = 1.5
        A = rng.choice(special, size=(6, 3))
        _check(R, C, b, A)
    z = np.zeros((4, 3, 3))
    z[1] = -0.0
    _check(z, np.full((4, 3), -0.0), np.full((6, 3), -0.0), np.zeros((6, 3)))


def test_operands_the_kernel_cannot_follow_are_left_to_numpy():
    b, A = _robot_like(None)
    R = rotation_matrices(np.zeros(4), np.zeros(4), np.zeros(4))
    C = np.zeros((4, 3))
    assert points.legs(R[:, :, ::-1], C, b, A) is None  # not C-contiguous
    assert points.legs(R, C, np.asfortranarray(b), A) is None
    assert points.legs(R.astype(np.float32), C, b, A) is None
    assert points.legs(R, C[:3], b, A) is None
    assert points.lengths(np.zeros((4, 6, 3))[:, :, ::-1]) is None
    assert points.m_rows(np.zeros((4, 6, 3)), np.zeros((3, 6, 3))) is None


def test_the_kernel_checks_numpy_einsum_once():
    agrees_or_skip(points._check(kernel().point_legs), "the leg vectors' einsum")


def test_sizes_are_checked():
    k = kernel()
    with pytest.raises(ValueError):
        k.point_legs(2, np.zeros(18), np.zeros(3), np.zeros(18), np.zeros(18), np.empty(36),
                     np.empty(36))
    with pytest.raises(ValueError):
        k.point_rho(-1, np.zeros(0), np.empty(0))
    with pytest.raises(TypeError):
        k.point_m(1, np.zeros(18, np.float32), np.zeros(18), np.empty(36))


def test_a_context_holds_the_numpy_paths_arrays(monkeypatch):
    from critera.api import load_problem
    from critera.evaluation import ProblemFunctions

    problem = load_problem("examples/paper/circle.toml")
    funcs = ProblemFunctions(problem)
    rng = np.random.default_rng(3)
    phi, T = rng.uniform(-np.pi, np.pi, 300), rng.uniform(0, 1, 300)
    got = funcs.point_context(phi, T)
    arrays = {k: getattr(got, k) for k in ("CB", "AB", "rho", "M", "det", "tau")}
    sub = got.rows(np.arange(0, 300, 7))
    monkeypatch.setattr(points, "_fn", lambda name: None)  # the numpy code
    ref = funcs.point_context(phi, T)
    for k, v in arrays.items():
        assert _same(v, getattr(ref, k)), k
    ref_sub = ref.rows(np.arange(0, 300, 7))
    for k in ("AB", "rho", "M"):
        assert _same(getattr(sub, k), getattr(ref_sub, k)), k
