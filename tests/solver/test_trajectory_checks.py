"""The sampling checks of certified trajectory steps, checked on fabricated steps.

The steps here are built by hand from the point kinematics (no solver): a correct
set must pass, and each kind of wrong certificate must be caught.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from critera.api import load_problem
from critera.evaluation import ProblemFunctions
from critera.solver.result import TrajectoryStep
from solver.trajectory_checks import (
    check_certified_steps,
    check_lower_bounds,
    check_tiling,
    evaluate_points,
)

CIRCLE50 = Path(__file__).resolve().parents[2] / "examples" / "paper" / "circle_eps50.toml"
N_STEPS = 5  # the circle's first five steps: T in [0, 0.05]
N_T = 7  # check_lower_bounds' default T samples


@pytest.fixture(scope="module")
def funcs():
    problem = load_problem(CIRCLE50)
    traj = replace(problem.trajectory, T1=N_STEPS * problem.trajectory.dt)
    return ProblemFunctions(replace(problem, trajectory=traj))


def _worst(funcs, phi, T):
    """Worst sampled criterion over the times T of each φ (inf unless feasible at all)."""
    P, TT = np.meshgrid(phi, T, indexing="ij")
    crit, feas = evaluate_points(funcs, P.ravel(), TT.ravel())
    crit, feas = crit.reshape(P.shape), feas.reshape(P.shape)
    return np.where(feas.all(axis=1), crit.max(axis=1), np.inf), crit.max(axis=1)


@pytest.fixture(scope="module")
def truth(funcs):
    """Per step: the best φ over the 7 T samples (dense grid + local refinement)."""
    dt = funcs.problem.trajectory.dt
    out = []
    for k in range(N_STEPS):
        t0, t1 = k * dt, (k + 1) * dt
        T = np.linspace(t0, t1, N_T)
        grid = np.linspace(-math.pi, math.pi, 3600, endpoint=False)
        w, w_any = _worst(funcs, grid, T)
        j = int(np.argmin(w))
        loc = grid[j] + np.linspace(-2e-3, 2e-3, 2001)
        wl, _ = _worst(funcs, loc, T)
        i = int(np.argmin(wl))
        out.append(dict(t0=t0, t1=t1, T=T, phi=float(loc[i]), value=float(wl[i]),
                        grid=grid, w=w, w_any=w_any))
    return out


def _good_steps(funcs, truth, half_width=1e-3, margin=2.0, lb_below=30.0):
    """Honest steps: a small range around the best φ, UB above a dense sample of it."""
    steps = []
    for tr in truth:
        lo, hi = tr["phi"] - half_width, tr["phi"] + half_width
        P, TT = np.meshgrid(np.linspace(lo, hi, 11), np.linspace(tr["t0"], tr["t1"], 41))
        crit, feas = evaluate_points(funcs, P.ravel(), TT.ravel())
        assert feas.all()
        ub = float(crit.max()) + margin
        steps.append(TrajectoryStep(t0=tr["t0"], t1=tr["t1"], phi=tr["phi"], phi_range=(lo, hi),
                                    lower_bound=tr["value"] - lb_below, upper_bound=ub,
                                    status="ok", reason=None))
    return steps


def test_good_steps_pass(funcs, truth):
    steps = _good_steps(funcs, truth)
    s = check_certified_steps(funcs, steps)
    assert s["steps"] == s["ok"] == N_STEPS and s["failed"] == 0
    assert s["points"] == N_STEPS * 4 * 20
    assert s["ok_duration"] == pytest.approx(N_STEPS * 0.01)
    assert -3.0 < s["max_excess"] < 0
    lb = check_lower_bounds(funcs, steps)
    assert lb["checked"] == N_STEPS
    assert lb["min_slack"] == pytest.approx(30.0, abs=1e-3)
    # the grid search finds the best φ of each step (to the refinement's resolution)
    for tr, v, p in zip(truth, lb["grid_value"], lb["grid_phi"]):
        assert v == pytest.approx(tr["value"], abs=1e-3)
        assert p == pytest.approx(tr["phi"], abs=1e-3)
    assert lb["max_above_ub"] < 0


def test_lower_bound_slightly_too_high_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    k = 2
    v = truth[k]["value"]
    steps[k] = replace(steps[k], lower_bound=v - 0.01)
    check_lower_bounds(funcs, steps)  # just below the best: fine
    steps[k] = replace(steps[k], lower_bound=v + 0.01)
    check_certified_steps(funcs, steps)  # the upper-bound side cannot see it
    with pytest.raises(AssertionError, match=r"step 2 \[0.02, 0.03\].*LB"):
        check_lower_bounds(funcs, steps)


def test_lower_bound_far_too_high_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    k = 0
    steps[k] = replace(steps[k], lower_bound=steps[k].upper_bound - 1e-3)  # UB is honest
    check_certified_steps(funcs, steps)
    with pytest.raises(AssertionError, match="1 certified lower bounds are beaten"):
        check_lower_bounds(funcs, steps)


def test_refinement_catches_what_a_coarse_grid_misses(funcs, truth):
    k = 1
    tr = truth[k]
    coarse_phi = np.linspace(-math.pi, math.pi, 40, endpoint=False)
    coarse, _ = _worst(funcs, coarse_phi, tr["T"])
    lb = 0.5 * (coarse.min() + tr["value"])
    assert coarse.min() - lb > 1.0  # the coarse grid alone is well above this LB
    steps = _good_steps(funcs, truth)
    steps[k] = replace(steps[k], lower_bound=lb, upper_bound=lb + 50.0)
    # (without the step's own φ among the candidates, which would find it directly)
    steps[k] = replace(steps[k], phi=-2.0, phi_range=(-2.0, -2.0))
    check_lower_bounds(funcs, steps, n_phi=40, n_refine=0)
    with pytest.raises(AssertionError, match="step 1"):
        check_lower_bounds(funcs, steps, n_phi=40)


def test_infeasible_phi_is_not_a_counterexample(funcs, truth):
    """φ infeasible somewhere in the step may have a lower criterion; they do not count."""
    k = 0
    tr = truth[k]
    lowest_any = float(np.nanmin(tr["w_any"]))
    assert lowest_any < tr["value"] - 10  # the unconstrained minimum is infeasible
    steps = _good_steps(funcs, truth)
    steps[k] = replace(steps[k], lower_bound=tr["value"] - 1.0)
    check_lower_bounds(funcs, steps)


def test_infeasible_end_of_range_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    k = 3
    tr = truth[k]
    # the first φ above the optimum infeasible at some T of the step (leg limits)
    above = (tr["grid"] > tr["phi"]) & ~np.isfinite(tr["w"])
    bad_phi = float(tr["grid"][above][0])
    steps[k] = replace(steps[k], phi_range=(steps[k].phi_range[0], bad_phi))
    with pytest.raises(AssertionError, match=r"infeasible.*\n.*step 3.*\(hi\).*workspace"):
        check_certified_steps(funcs, steps)


def test_infeasible_midpoint_is_caught(funcs, truth):
    """A range whose ends are feasible but which contains the infeasible φ = π."""
    steps = _good_steps(funcs, truth)
    k = 4
    lo, hi = 1.0, 2 * math.pi - 1.0  # both feasible (≡ ±1 rad); the middle is π
    ctx = funcs.point_context(np.array([lo, hi]), np.array([steps[k].t0, steps[k].t1]))
    assert funcs.feasible_point(ctx).all()
    steps[k] = replace(steps[k], phi=lo, phi_range=(lo, hi), lower_bound=0.0, upper_bound=1e9)
    with pytest.raises(AssertionError, match=r"step 4.*\(mid\)"):
        check_certified_steps(funcs, steps, accuracy=2e9)


def test_upper_bound_too_low_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth, margin=-0.5)
    with pytest.raises(AssertionError, match="exceed the upper bound"):
        check_certified_steps(funcs, steps)
    steps = _good_steps(funcs, truth, margin=0.0)  # UB = the largest sample: fine
    check_certified_steps(funcs, steps, n_T=41)


def test_bracket_wider_than_accuracy_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    steps[1] = replace(steps[1], lower_bound=steps[1].upper_bound - 50.5)
    with pytest.raises(AssertionError, match=r"step 1 .*UB - LB = 50.5.* > accuracy 50"):
        check_certified_steps(funcs, steps)
    check_certified_steps(funcs, steps, accuracy=51.0)


def test_inconsistent_step_fields_are_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    bad = replace(steps[0], phi=steps[0].phi_range[1] + 1e-6)
    with pytest.raises(AssertionError, match="outside phi_range"):
        check_certified_steps(funcs, [bad] + steps[1:])
    bad = replace(steps[0], lower_bound=steps[0].upper_bound + 1.0)
    with pytest.raises(AssertionError, match="lower_bound .* > upper_bound"):
        check_certified_steps(funcs, [bad] + steps[1:])
    bad = replace(steps[0], upper_bound=None)
    with pytest.raises(AssertionError, match="is None"):
        check_certified_steps(funcs, [bad] + steps[1:])
    bad = replace(steps[0], upper_bound=math.nan)
    with pytest.raises(AssertionError, match="non-finite"):
        check_certified_steps(funcs, [bad] + steps[1:])
    bad = replace(steps[0], status="maybe")
    with pytest.raises(AssertionError, match="neither"):
        check_certified_steps(funcs, [bad] + steps[1:])


def test_tiling_is_checked(funcs, truth):
    steps = _good_steps(funcs, truth)
    with pytest.raises(AssertionError, match="gap"):
        check_certified_steps(funcs, steps[:2] + steps[3:])
    with pytest.raises(AssertionError, match="overlap"):
        check_certified_steps(funcs, steps[:2] + [steps[1]] + steps[2:])
    with pytest.raises(AssertionError, match="gap|overlap"):
        check_certified_steps(funcs, [steps[1], steps[0]] + steps[2:])
    with pytest.raises(AssertionError, match="end at T = 0.04"):
        check_certified_steps(funcs, steps[:-1])
    with pytest.raises(AssertionError, match="no steps"):
        check_tiling([], 0.0, 1.0)
    nudged = replace(steps[2], t0=steps[2].t0 + 1e-9)
    with pytest.raises(AssertionError, match="gap of 1e-09"):
        check_certified_steps(funcs, steps[:2] + [nudged] + steps[3:])


def test_failed_and_halved_steps(funcs, truth):
    """Failed steps are not sampled but count in the tiling; halves tile like steps."""
    steps = _good_steps(funcs, truth)
    a, b = steps[2].t0, steps[2].t1
    m = 0.5 * (a + b)
    halves = [replace(steps[2], t1=m),
              TrajectoryStep(t0=m, t1=b, phi=None, phi_range=None, lower_bound=None,
                             upper_bound=None, status="failed",
                             reason="workspace: leg 1 > leg_max 59")]
    mixed = steps[:2] + halves + steps[3:]
    s = check_certified_steps(funcs, mixed)
    assert (s["steps"], s["ok"], s["failed"]) == (6, 5, 1)
    assert s["failed_duration"] == pytest.approx(0.005)
    assert s["failed_steps"] == [(m, b, "workspace: leg 1 > leg_max 59")]
    assert check_lower_bounds(funcs, mixed)["checked"] == 5
    silent = replace(halves[1], reason=None)
    with pytest.raises(AssertionError, match="failed without a reason"):
        check_certified_steps(funcs, steps[:2] + [halves[0], silent] + steps[3:])


def test_value_above_upper_bound_is_caught(funcs, truth):
    steps = _good_steps(funcs, truth)
    steps[0] = replace(steps[0], value=steps[0].upper_bound + 1.0)
    with pytest.raises(AssertionError, match="value .* > upper_bound"):
        check_certified_steps(funcs, steps)
