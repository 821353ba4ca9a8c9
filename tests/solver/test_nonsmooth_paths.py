"""Paths and loads that are not smooth: a kink in the load, an infinite derivative.

Each certificate is checked by dense point sampling (``trajectory_checks``), never by
the solver's interval code.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import sympy

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions
from critera.compiler import compile_expression
from solver.trajectory_checks import check_certified_steps, check_lower_bounds

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "examples" / "robots" / "example.toml"
CRIT = ROOT / "criteria_files" / "max_abs_tau.crit"
CIRCLE = ROOT / "examples" / "paper" / "circle.mpl"


def _problem(tmp_path, path_file: Path, T: str, wrench: str, dt: float = 0.01,
             accuracy: float = 10.0) -> Path:
    f = tmp_path / "p.toml"
    f.write_text(f'robot = "{ROBOT.as_posix()}"\ncriterion = "{CRIT.as_posix()}"\n'
                 f"accuracy = {accuracy}\ndet_min = 1e9\n[trajectory]\n"
                 f'file = "{path_file.as_posix()}"\nT = {T}\ndt = {dt}\ndt_min = 1e-4\n'
                 f"[wrench]\n{wrench}\n")
    return f


def _check(prob, result, peak_T=None):
    funcs = ProblemFunctions(prob)
    check_certified_steps(funcs, result.steps, n_T=40)
    if peak_T is None:
        check_lower_bounds(funcs, result.steps, n_phi=720, n_T=41)
    else:  # uniform T samples would miss the peak: sample it too
        _lower_bounds_with_peak(funcs, result.steps, peak_T)


def _lower_bounds_with_peak(funcs, steps, peak_T, n_phi=1440, n_T=41):
    """No constant φ feasible at the samples has a worst sampled value below LB; the
    samples of each step include ``peak_T`` when it lies in the step."""
    phi = np.linspace(-math.pi, math.pi, n_phi, endpoint=False)
    for s in steps:
        if s.status != "ok":
            continue
        T = np.linspace(s.t0, s.t1, n_T)
        if s.t0 <= peak_T <= s.t1:
            T = np.append(T, peak_T)
        P, TT = np.meshgrid(phi, T, indexing="ij")
        ctx = funcs.point_context(P.ravel(), TT.ravel())
        c = funcs.criterion_point(ctx).reshape(P.shape)
        ok = funcs.feasible_point(ctx).reshape(P.shape).all(axis=1)
        worst = np.where(ok, c.max(axis=1), np.inf)
        assert worst.min() >= s.lower_bound * (1 - 1e-9), (s.t0, s.t1, worst.min(), s.lower_bound)


def test_a_kink_in_the_load_is_certified(tmp_path):
    """A load peak of width 0.005 (3000 N at T = 0.3033): the step holding it used to
    fail at dt_min with the bracket [-inf, UB] (no mean-value form in T for abs/Max, and
    lower bounds from the five uniform time samples only, which miss the peak)."""
    (tmp_path / "kink.mpl").write_text(
        "Fx:=100:\nFz:=900 + 3000*Max(0, 1 - 400*abs(T - 0.3033)):\n")
    prob = load_problem(_problem(tmp_path, CIRCLE, "[0.3025, 0.305]", 'file = "kink.mpl"',
                                 dt=0.0025))
    r = solve(prob)
    assert r.status == "ok", [s.reason for s in r.steps if s.status != "ok"]
    _check(prob, r, peak_T=0.3033)
    # the peak is inside the certified step: its UB is above the load's peak effect
    peak = max(s.upper_bound for s in r.steps)
    funcs = ProblemFunctions(prob)
    s = r.steps[0]
    T = np.linspace(s.t0, s.t1, 2001)
    c = funcs.criterion_point(funcs.point_context(np.full(T.size, s.phi), T))
    assert float(np.max(c)) <= peak


def test_sign_and_heaviside_enclose_every_one_sided_value():
    """The derivatives sympy writes for abs and Max compile; over an interval that holds
    0 their enclosure is the hull of the one-sided values."""
    from critera.plugin.manager import get_registry, load_plugins

    load_plugins()
    B = get_registry().backend("numpy")
    x = sympy.Symbol("x", real=True)
    for expr, want in [(sympy.sign(x), {(-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)}),
                       (sympy.Heaviside(x), {(0.0, 0.0), (0.0, 1.0), (1.0, 1.0)})]:
        c = compile_expression(expr)
        lo = np.array([-2.0, -1.0, 0.0, 0.5, 0.0])
        hi = np.array([-1.0, 1.0, 0.0, 2.0, 3.0])
        iv = c.interval({"x": B.interval(lo, hi)}, B)
        got = set(zip(np.asarray(iv.lo).tolist(), np.asarray(iv.hi).tolist()))
        assert got <= want
        pts = c.point({"x": np.linspace(-2, 3, 501)})
        for a, b, l_, h_ in zip(lo, hi, np.asarray(iv.lo), np.asarray(iv.hi)):
            inside = np.linspace(-2, 3, 501)
            sel = (inside >= a) & (inside <= b)
            assert np.all((pts[sel] >= l_) & (pts[sel] <= h_))


def test_mean_value_form_of_abs_and_max_compiles():
    """The derivative in T of a load with abs and Max is compiled (a mean-value form in T)."""

    T = sympy.Symbol("T", real=True)
    d = sympy.diff(3000 * sympy.Max(0, 1 - 400 * sympy.Abs(T - sympy.Rational(3033, 10000))), T)
    c = compile_expression(d)
    Ts = np.array([0.30, 0.3030, 0.3036, 0.31])
    want = [0.0, 1.2e6, -1.2e6, 0.0]
    assert np.allclose(c.point({"T": Ts}), want)


def test_infinite_derivative_at_the_end_of_a_path(tmp_path):
    """y = sqrt(0.5 - T) on [0.49875, 0.5]: the derivative is infinite at T = 0.5.
    The step used to fail with a false reason ("singularity ... for every constant φ")
    although thousands of constant φ are feasible: the mean-value form was NaN (0·∞)
    and poisoned the direct enclosure it was intersected with."""
    (tmp_path / "sq.mpl").write_text("p:=0:\nt:=5*Pi/180:\nx:=0:\ny:=sqrt(0.5 - T):\nz:=56:\n")
    prob = load_problem(_problem(tmp_path, tmp_path / "sq.mpl", "[0.49875, 0.5]",
                                 "Fx = 100.0\nFz = 900.0"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning either
        r = solve(prob)
    assert r.status == "ok", [s.reason for s in r.steps if s.status != "ok"]
    _check(prob, r)


def test_tau_enclosure_is_finite_where_the_mean_value_form_is_not(tmp_path):
    (tmp_path / "sq.mpl").write_text("p:=0:\nt:=5*Pi/180:\nx:=0:\ny:=sqrt(0.5 - T):\nz:=56:\n")
    prob = load_problem(_problem(tmp_path, tmp_path / "sq.mpl", "[0.49, 0.5]",
                                 "Fx = 100.0\nFz = 900.0"))
    funcs = ProblemFunctions(prob)
    from critera.solver.bounding import Bounder

    b = Bounder(funcs)
    phi = np.radians(np.array([5.70]))
    out = b(phi, phi + 1e-3, np.array([0.49984375]), np.array([0.5]))
    assert np.isfinite(out.L).all() and np.isfinite(out.U).all()
    # it contains the point values on the box
    P, T = np.meshgrid(np.linspace(phi[0], phi[0] + 1e-3, 9), np.linspace(0.49984375, 0.5, 33))
    c = funcs.criterion_point(funcs.point_context(P.ravel(), T.ravel()))
    assert out.L[0] <= c.min() and c.max() <= out.U[0]
    assert math.isfinite(float(c.max()))
