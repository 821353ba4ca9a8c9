"""Tests of the certified closed-form workspace φ-ranges (critera.solver.arcs).

The references here are independent of the module: leg lengths are computed
directly from the rotation matrices of SPEC §1 for dense φ samples, and the
coefficients U, V, W of ρ² = U cos φ + V sin φ + W are derived in the test
(in mpmath, then rounded outward to float intervals).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from critera.solver.arcs import (
    EMPTY,
    PI_HI,
    WHOLE,
    WorkspaceArcs,
    arc_set_contains,
    arc_set_measure,
    intersect_arc_sets,
    intersect_two,
    leg_arc_set,
    union_arc_sets,
    workspace_arcs,
)

BASE = np.array([[-9, 9, 0], [9, 9, 0], [12, -3, 0], [3, -13, 0], [-3, -13, 0], [-12, -3, 0]], float)
PLAT = np.array([[-3, 7, 0], [3, 7, 0], [7, -1, 0], [4, -6, 0], [-4, -6, 0], [-7, -1, 0]], float)
RHO_MIN, RHO_MAX = 55.0, 59.0
N_PHI = 100_001


# ----------------------------------------------------------------------------
# independent point computations
# ----------------------------------------------------------------------------

def leg_lengths(x, y, z, psi, theta, phi):
    """ρ_i(φ) for an array of φ, straight from R = Rz(ψ) Rx(θ) Rz(φ),
    AB_i = C + R b_i − A_i.  Shape (len(phi), 6)."""
    phi = np.asarray(phi, dtype=float)
    cps, sps = math.cos(psi), math.sin(psi)
    cth, sth = math.cos(theta), math.sin(theta)
    Q = np.array([[cps, -sps, 0.0], [sps, cps, 0.0], [0.0, 0.0, 1.0]]) @ \
        np.array([[1.0, 0.0, 0.0], [0.0, cth, -sth], [0.0, sth, cth]])
    c, s = np.cos(phi), np.sin(phi)
    C = np.array([x, y, z])
    out = np.empty(phi.shape + (6,))
    for i in range(6):
        bx, by, bz = PLAT[i]
        rb = (c * bx - s * by, s * bx + c * by, bz)          # Rz(φ) b_i
        sq = 0.0
        for k in range(3):                                    # (C + Q Rz b − A)_k
            comp = C[k] - BASE[i, k] + Q[k, 0] * rb[0] + Q[k, 1] * rb[1] + Q[k, 2] * rb[2]
            sq = sq + comp * comp
        out[..., i] = np.sqrt(sq)
    return out


def uvw_mp(x, y, z, psi, theta):
    """Exact-ish (40 digits) U, V, W of every leg: with d = Qᵀ (C − A_i),
    ρ² = |C − A|² + |b|² + 2 d·Rz(φ) b."""
    with mpmath.workdps(40):
        cps, sps = mpmath.cos(psi), mpmath.sin(psi)
        cth, sth = mpmath.cos(theta), mpmath.sin(theta)
        Q = mpmath.matrix([[cps, -sps, 0], [sps, cps, 0], [0, 0, 1]]) * \
            mpmath.matrix([[1, 0, 0], [0, cth, -sth], [0, sth, cth]])
        out = []
        for i in range(6):
            ca = mpmath.matrix([x - BASE[i, 0], y - BASE[i, 1], z - BASE[i, 2]])
            d = Q.T * ca
            bx, by, bz = (mpmath.mpf(float(v)) for v in PLAT[i])
            Ui = 2 * (d[0] * bx + d[1] * by)
            Vi = 2 * (d[1] * bx - d[0] * by)
            Wi = (ca.T * ca)[0] + bx ** 2 + by ** 2 + bz ** 2 + 2 * d[2] * bz
            out.append((Ui, Vi, Wi))
        return out


def outward(v):
    f = float(v)
    return float(np.nextafter(f, -np.inf)), float(np.nextafter(f, np.inf))


def uvw_intervals(pose):
    coeffs = uvw_mp(*pose)
    arr = np.array([[outward(c) for c in leg] for leg in coeffs])   # (6, 3, 2)
    return (arr[:, 0, 0], arr[:, 0, 1], arr[:, 1, 0], arr[:, 1, 1],
            arr[:, 2, 0], arr[:, 2, 1]), coeffs


def random_poses(rng, k):
    poses = []
    for _ in range(k):
        poses.append((rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(54.0, 58.5),
                      rng.uniform(-math.pi, math.pi), rng.uniform(0.0, 0.35)))
    return poses


PHI = np.concatenate([np.linspace(-math.pi, math.pi, N_PHI),
                      np.random.default_rng(99).uniform(-math.pi, math.pi, 20_000)])


# ----------------------------------------------------------------------------
# sanity of the test's own derivation
# ----------------------------------------------------------------------------

def test_uvw_derivation_matches_direct_leg_lengths():
    rng = np.random.default_rng(0)
    for pose in random_poses(rng, 5):
        coeffs = uvw_mp(*pose)
        phi = rng.uniform(-math.pi, math.pi, 50)
        rho = leg_lengths(*pose, phi)
        for i, (Ui, Vi, Wi) in enumerate(coeffs):
            r2 = float(Ui) * np.cos(phi) + float(Vi) * np.sin(phi) + float(Wi)
            np.testing.assert_allclose(r2, rho[:, i] ** 2, rtol=1e-12)


# ----------------------------------------------------------------------------
# containment and tightness against dense sampling
# ----------------------------------------------------------------------------

def _poses_with_variety(rng, k):
    """Random poses plus the SPEC reference poses."""
    poses = [(0.0, 0.0, 56.0, 0.0, 0.0), (0.0, 3.0, 56.0, 0.0, math.radians(5)),
             (3.0, 0.0, 56.0, 0.0, math.radians(5)), (0.0, -3.0, 56.0, math.pi, math.radians(5))]
    return poses + random_poses(rng, k)


def test_dense_sampling_containment_and_exclusion():
    rng = np.random.default_rng(1)
    n_nonempty = n_partial = 0
    for pose in _poses_with_variety(rng, 26):
        bounds, _ = uvw_intervals(pose)
        res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
        assert isinstance(res, WorkspaceArcs)
        rho = leg_lengths(*pose, PHI)
        inside_all = arc_set_contains(res.arcs, PHI)
        # every sampled φ feasible with a relative margin of 1e-9 is inside
        strict = (rho >= RHO_MIN * (1 + 1e-9)) & (rho <= RHO_MAX * (1 - 1e-9))
        assert np.all(inside_all[np.all(strict, axis=1)])
        for i in range(6):
            assert np.all(arc_set_contains(res.legs[i], PHI)[strict[:, i]])
        # every φ violating some limit by a relative margin of 1e-9 is outside
        viol = (rho < RHO_MIN * (1 - 1e-9)) | (rho > RHO_MAX * (1 + 1e-9))
        assert not np.any(inside_all[np.any(viol, axis=1)])
        for i in range(6):
            assert not np.any(arc_set_contains(res.legs[i], PHI)[viol[:, i]])
        # well-formed: sorted, disjoint, inside [-PI_HI, PI_HI]
        a = res.arcs
        assert np.all(a[:, 0] <= a[:, 1])
        assert np.all(a[1:, 0] > a[:-1, 1])
        assert a.size == 0 or (a[0, 0] >= -PI_HI and a[-1, 1] <= PI_HI)
        frac = np.mean(np.all(strict, axis=1))
        n_nonempty += frac > 0
        n_partial += 0 < frac < 0.999
        if res.empty:
            assert res.emptied_by is not None
            assert intersect_arc_sets(res.legs[:res.emptied_by + 1]).shape[0] == 0
    assert n_nonempty >= 8 and n_partial >= 5      # the sample is not trivial


def _exact_feasible(coeffs, phi):
    """Exact (40-digit) check that every leg is within limits at float φ."""
    with mpmath.workdps(40):
        p = mpmath.mpf(float(phi))
        c, s = mpmath.cos(p), mpmath.sin(p)
        return all(RHO_MIN ** 2 <= U * c + V * s + W <= RHO_MAX ** 2 for U, V, W in coeffs)


def _tangency(coeffs, phi):
    """How close the ends near φ are to a tangency: min over legs and limits
    of sqrt(1 - c²) with c = (ρ_lim² − W)/R (the end's sensitivity)."""
    best = 1.0
    for U, V, W in coeffs:
        R = float(mpmath.sqrt(U * U + V * V))
        for lim in (RHO_MIN, RHO_MAX):
            c = (lim * lim - float(W)) / R
            if abs(c) <= 1:
                best = min(best, math.sqrt(max(1 - c * c, 0.0)))
    return best


def test_ends_are_tight():
    """Each returned end is at most 5e-12 rad outside the exact set: moving it
    inward by 5e-12 gives an exactly feasible φ (checked in 40-digit
    arithmetic), except at the ±PI_HI seam and at (measure-zero) tangencies."""
    rng = np.random.default_rng(2)
    checked = 0
    for pose in _poses_with_variety(rng, 40):
        bounds, coeffs = uvw_intervals(pose)
        res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
        for lo, hi in res.arcs:
            if hi - lo < 1e-10:
                continue
            for end, inward in ((lo, 5e-12), (hi, -5e-12)):
                if abs(end) == PI_HI:
                    continue
                if _tangency(coeffs, end) < 1e-3:
                    continue
                assert _exact_feasible(coeffs, end + inward), (pose, end)
                checked += 1
    assert checked >= 20


def _exact_boundary_points(coeffs):
    """Exact (40-digit) φ in [-π, π] where some leg is exactly at a limit:
    β ± acos((ρ_lim² − W)/R)."""
    pts = []
    with mpmath.workdps(40):
        for i, (U, V, W) in enumerate(coeffs):
            R = mpmath.sqrt(U * U + V * V)
            beta = mpmath.atan2(V, U)
            for lim in (RHO_MIN, RHO_MAX):
                c = (mpmath.mpf(lim) ** 2 - W) / R
                if abs(c) <= 1:
                    a = mpmath.acos(c)
                    for p in (beta - a, beta + a):
                        while p > mpmath.pi:
                            p -= 2 * mpmath.pi
                        while p < -mpmath.pi:
                            p += 2 * mpmath.pi
                        pts.append((i, p))
    return pts


def test_exact_boundary_points_are_inside():
    """The exact ends of every leg's set (no margin at all) lie in that leg's
    returned set, and in the workspace set when the other legs are feasible
    there (checked exactly): the outward rounding really is outward."""
    rng = np.random.default_rng(4)
    n_ws = 0
    for pose in _poses_with_variety(rng, 30):
        bounds, coeffs = uvw_intervals(pose)
        res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
        for i, p in _exact_boundary_points(coeffs):
            def contained(arcs):
                return any(mpmath.mpf(float(lo)) <= p <= mpmath.mpf(float(hi)) for lo, hi in arcs)
            assert contained(res.legs[i])
            with mpmath.workdps(40):
                c, s = mpmath.cos(p), mpmath.sin(p)
                others = all(RHO_MIN ** 2 <= U * c + V * s + W <= RHO_MAX ** 2
                             for j, (U, V, W) in enumerate(coeffs) if j != i)
            if others:
                assert contained(res.arcs)
                n_ws += 1
    assert n_ws >= 10


def test_spec_pose_one_contains_reference_angles():
    bounds, _ = uvw_intervals((0.0, 0.0, 56.0, 0.0, 0.0))
    res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
    assert arc_set_contains(res.arcs, np.array([0.0, math.radians(30.0)])).all()


# ----------------------------------------------------------------------------
# interval (wide) coefficients: sampled parameters inside the boxes
# ----------------------------------------------------------------------------

def test_wide_coefficient_boxes_contain_every_sampled_feasible_phi():
    rng = np.random.default_rng(3)
    phi = np.linspace(-math.pi, math.pi, 20_001)
    for trial in range(30):
        Uc = rng.uniform(-300, 300, 6)
        Vc = rng.uniform(-300, 300, 6)
        if trial % 5 == 0:                 # boxes across the negative U axis
            Uc = -np.abs(Uc) - 50.0
            Vc = rng.uniform(-5, 5, 6)
        Wc = rng.uniform(3000, 3400, 6)
        ru = rng.uniform(0, 30, 6)
        rv = rng.uniform(0, 30, 6)
        rw = rng.uniform(0, 40, 6)
        bounds = (Uc - ru, Uc + ru, Vc - rv, Vc + rv, Wc - rw, Wc + rw)
        res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
        for i in range(6):
            leg = res.legs[i]
            member = arc_set_contains(leg, phi)
            for _ in range(15):
                t = rng.random(3)
                t[rng.random(3) < 0.3] = 0.0
                t[rng.random(3) < 0.3] = 1.0
                U = bounds[0][i] + t[0] * 2 * ru[i]
                V = bounds[2][i] + t[1] * 2 * rv[i]
                W = bounds[4][i] + t[2] * 2 * rw[i]
                r2 = U * np.cos(phi) + V * np.sin(phi) + W
                ok = (r2 >= RHO_MIN ** 2 * (1 + 1e-12)) & (r2 <= RHO_MAX ** 2 * (1 - 1e-12))
                assert np.all(member[ok])


def test_seam_wraparound_and_degenerate_cases():
    # arc centred on ±π: two pieces touching the seam, both ±π inside
    s = leg_arc_set(-100, -100, 0, 0, 3000, 3000, 55, 59)
    assert s.shape == (2, 2) and s[0, 0] == -PI_HI and s[1, 1] == PI_HI
    assert arc_set_contains(s, np.array([math.pi, -math.pi, 2.0])).tolist() == [True, True, True]
    assert not arc_set_contains(s, np.array([0.0]))[0]
    # the exact ends: -100 cos φ >= 25, i.e. |φ| >= acos(-0.25)
    np.testing.assert_allclose(s[0, 1], -math.acos(-0.25), rtol=0, atol=5e-14)
    np.testing.assert_allclose(s[1, 0], math.acos(-0.25), rtol=0, atol=5e-14)
    assert s[0, 1] >= -math.acos(-0.25) and s[1, 0] <= math.acos(-0.25)
    # R = 0: constant length
    np.testing.assert_array_equal(leg_arc_set(0, 0, 0, 0, 3200, 3200, 55, 59), WHOLE)
    assert leg_arc_set(0, 0, 0, 0, 3000, 3000, 55, 59).shape == (0, 2)
    # (U, V) box containing the origin: β unknown
    np.testing.assert_array_equal(leg_arc_set(-1, 1, -1, 1, 3100, 3100, 55, 59), WHOLE)
    assert leg_arc_set(-1, 1, -1, 1, 2000, 2000, 55, 59).shape == (0, 2)
    # always too long / always too short
    assert leg_arc_set(100, 100, 50, 50, 4000, 4000, 55, 59).shape == (0, 2)
    assert leg_arc_set(100, 100, 50, 50, 2000, 2000, 55, 59).shape == (0, 2)
    # an infinite coefficient: nothing is known, the whole circle
    np.testing.assert_array_equal(leg_arc_set(-np.inf, 1, 0, 0, 3000, 3000, 55, 59), WHOLE)
    # emptied_by names the first leg that empties the running intersection
    U = np.array([100.0, -100.0, 0, 0, 0, 0])
    bounds = (U, U, np.zeros(6), np.zeros(6), np.full(6, 3010.0), np.full(6, 3010.0))
    res = workspace_arcs(*bounds, RHO_MIN, RHO_MAX)
    assert res.empty and res.emptied_by == 1
    # per-leg limits and a batch of poses
    res2 = workspace_arcs(*(np.stack([b, b]) for b in bounds),
                          np.array([55.0] * 6), np.array([59.0] * 6))
    assert isinstance(res2, list) and len(res2) == 2 and res2[0].emptied_by == 1


# ----------------------------------------------------------------------------
# arc-set algebra
# ----------------------------------------------------------------------------

def _random_set(draw_pts):
    pts = np.sort(np.asarray(draw_pts))
    return union_arc_sets(pts.reshape(-1, 2))


@settings(max_examples=80, deadline=None)
@given(st.lists(st.lists(st.floats(-3.14, 3.14), min_size=2, max_size=10)
                .map(lambda l: l[: len(l) // 2 * 2]), min_size=1, max_size=4),
       st.lists(st.floats(-3.14, 3.14), min_size=1, max_size=30))
def test_intersection_is_pointwise_and(raw_sets, probes):
    sets = [_random_set(r) for r in raw_sets]
    probes = np.array(probes + [s[0] for s in (np.concatenate(sets) if any(len(s) for s in sets)
                                                 else np.zeros((0, 2)))])
    inter = intersect_arc_sets(sets)
    expected = np.ones(probes.shape, dtype=bool)
    for s in sets:
        expected &= arc_set_contains(s, probes)
    assert np.array_equal(arc_set_contains(inter, probes), expected)
    assert np.all(inter[:, 0] <= inter[:, 1])
    assert np.all(inter[1:, 0] > inter[:-1, 1])


def test_union_and_measure():
    u = union_arc_sets([(0.0, 1.0), (0.5, 2.0), (-1.0, -0.5), (2.0, 2.5)])
    np.testing.assert_array_equal(u, [[-1.0, -0.5], [0.0, 2.5]])
    assert arc_set_measure(u) == pytest.approx(3.0)
    assert intersect_two(u, EMPTY).shape == (0, 2)
    np.testing.assert_array_equal(intersect_arc_sets([]), WHOLE)
    np.testing.assert_array_equal(intersect_two([[0.0, 1.0]], [[1.0, 2.0]]), [[1.0, 1.0]])
