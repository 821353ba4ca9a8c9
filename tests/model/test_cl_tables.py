"""What the CL readers share (critera.model.cl_tables): T along axis-only moves, ψ
unwrapped across ±π and kept continuous through vertical axes, the axis formula."""

from __future__ import annotations

import math

import numpy as np

from critera.model.apt_files import parse_apt
from critera.model.cl_tables import angles_to_axis, axis_to_angles


def test_axis_only_moves():
    # the position never moves: T by the angle turned
    tab = parse_apt("GOTO/0,0,56,0,0,1\nGOTO/0,0,56,1,0,1\nGOTO/0,0,56,1,0,0\n", "a.apt")
    np.testing.assert_allclose(tab.T, [0, 0.5, 1])
    assert tab.info["T"].startswith("cumulative tool-axis angle")
    # one axis-only move in a moving path: T still increases
    tab = parse_apt("GOTO/0,0,56,0,0,1\nGOTO/1,0,56\nGOTO/1,0,56,1,0,1\nGOTO/2,0,56\n", "b.apt")
    assert np.all(np.diff(tab.T) > 0) and tab.n == 4
    # all of the path's turn is in the axis-only move: at the path's mean length per radian
    # of turn, it counts as long as the whole path (length 2)
    np.testing.assert_allclose(np.diff(tab.T), [0.25, 0.5, 0.25])


def test_unwrap_across_pi():
    degs = [170, 179, -179, -170, 175, 100]
    axes = angles_to_axis(np.radians(degs), np.full(len(degs), 0.2))
    rows = [f"GOTO/{n},0,0,{float(a[0])!r},{float(a[1])!r},{float(a[2])!r}" for n, a in enumerate(axes)]
    tab = parse_apt("\n".join(rows), "u.apt")
    np.testing.assert_allclose(np.degrees(tab.psi), [170, 179, 181, 190, 175, 100], atol=1e-9)
    np.testing.assert_allclose(tab.theta, 0.2, atol=1e-12)


def test_vertical_axes_keep_psi_continuous():
    psi_deg = [0, 0, 40, 0, 0, 300, 0]
    theta = [0, 0, 0.1, 0, 1e-12, 0.1, 0]
    axes = angles_to_axis(np.radians(psi_deg), theta)
    psi, th = axis_to_angles(axes)
    # undefined at the start: the first defined ψ; later: the previous one (then unwrapped)
    np.testing.assert_allclose(np.degrees(psi), [40, 40, 40, 40, 40, -60, -60], atol=1e-9)
    np.testing.assert_allclose(th, theta, atol=1e-15)
    psi, _ = axis_to_angles([[0, 0, 1], [0, 0, 2]])
    assert list(psi) == [0, 0]


def test_axis_to_angles_inverts_the_axis_formula():
    rng = np.random.default_rng(0)
    psi = rng.uniform(-math.pi, math.pi, 200)
    theta = rng.uniform(0.01, math.pi - 0.01, 200)
    axes = angles_to_axis(psi, theta) * rng.uniform(0.1, 10, (200, 1))  # not normalised
    p, t = axis_to_angles(axes)
    np.testing.assert_allclose(t, theta, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (p - psi))), 0, atol=1e-12)

