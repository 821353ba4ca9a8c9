"""The shortcuts of ``critera verify``'s hot path give the floats of the general code they
stand for: the forms constant in φ prepared and bounded without trigonometry
(:func:`~critera.intervals.trigforms.prepare_constant`, ``constant_over``) against
:func:`~critera.intervals.trigforms.prepare` and ``PreparedForms.over`` (numpy and, where
built, the compiled kernel), and a segment context's forms, legs and det M against the
base class's computation of the same quantities."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from critera.intervals import rounding
from critera.intervals.trigforms import constant_over, prepare, prepare_constant
from critera.kinematics import IntervalContext

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "examples" / "robots" / "example.toml"
SPECIAL = [0.0, -0.0, 5e-324, -5e-324, 2.0**-1022, 1.0, -1.0, 1e300, -1e300, rounding.MAX,
           -rounding.MAX, math.inf, -math.inf, 3.25e-7, 57.0]


def _gammas(rng, n=400):
    g = np.concatenate([np.array(SPECIAL), rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, n)])
    w = np.abs(rng.normal(size=g.size)) * np.where(rng.random(g.size) < 0.3, 0.0, 1.0)
    with np.errstate(all="ignore"):
        hi = np.where(np.isfinite(g), g + w * np.abs(g), g)
    return g, np.maximum(g, hi)


def _same(a, b):
    np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_prepare_constant_is_prepare_of_zero_coefficients_bit_for_bit():
    g_lo, g_hi = _gammas(np.random.default_rng(1))
    zeros = np.zeros(g_lo.shape)
    want = prepare(zeros, zeros, -zeros, -zeros, g_lo, g_hi)
    got = prepare_constant(g_lo, g_hi)
    for f in ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi"):
        _same(getattr(got, f), getattr(want, f))


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_constant_over_is_over_bit_for_bit(path, monkeypatch):
    from critera import kernel

    if path == "compiled" and not kernel.built():
        pytest.skip("the compiled kernel is not built")
    monkeypatch.setenv(kernel.ENV, path)
    kernel.reset()
    try:
        rng = np.random.default_rng(2)
        g_lo, g_hi = _gammas(rng)
        prep = prepare_constant(g_lo.reshape(-1, 1), g_hi.reshape(-1, 1))
        for a, b in ((-math.pi, math.pi), (0.3, 0.3), (-10.0, 25.0), (2.0, 2.0 + 1e-9)):
            phi_lo = np.full((g_lo.size, 1), a)
            phi_hi = np.full((g_lo.size, 1), b)
            want = prep.over(phi_lo, phi_hi)
            got = constant_over(prep)
            _same(got[0], want[0])
            _same(got[1], want[1])
            # every value of the forms (γ itself) inside
            assert np.all(got[0][:, 0] <= g_lo) and np.all(g_hi <= got[1][:, 0])
    finally:
        kernel.reset()


def _funcs():
    from critera.api import default_registry, load_robot
    from critera.evaluation import ProblemFunctions
    from critera.verify.program import verify_problem

    reg = default_registry()
    problem = verify_problem(load_robot(ROBOT, reg), reg, det_min=1e9)
    return ProblemFunctions(problem, reg)


@pytest.mark.parametrize("centred", [False, True])
def test_a_segment_context_is_its_base_class_bit_for_bit(centred):
    from critera.verify.segments import segment_context

    rng = np.random.default_rng(4)
    n = 64
    q0 = np.column_stack([rng.normal(0, 3, (n, 3)), rng.normal(0, 5, (n, 3))])
    q0[:, 2] += 50.0
    q1 = q0 + rng.normal(0, 0.5, (n, 6))
    lo = rng.random(n) * 0.5
    hi = np.where(rng.random(n) < 0.2, lo, lo + rng.random(n) * 0.5)
    funcs = _funcs()
    fast = segment_context(funcs, q0, q1, lo, hi, centred=centred)
    ref = segment_context(funcs, q0, q1, lo, hi, centred=centred)
    assert fast._constant_forms
    # the base class's general code on the same forms
    for name in ("prepared_forms", "prepared_derivatives", "_trig_all"):
        ref.__dict__[name] = getattr(IntervalContext, name).func(ref)
    for name in ("prepared_forms", "prepared_derivatives"):
        f, r = getattr(fast, name), getattr(ref, name)
        for part in ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi"):
            _same(getattr(f, part), getattr(r, part))
    for name in ("_trig_all", "rho2", "det"):
        f, r = getattr(fast, name), getattr(ref, name)
        _same(f.lo, r.lo)
        _same(f.hi, r.hi)
