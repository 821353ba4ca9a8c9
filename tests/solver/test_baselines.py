"""Regression against the baselines of the shipped examples (tests/data/baselines/).

The baselines are the JSON of ``critera solve`` by the code of an older commit (see
``tests/data/baselines/README.md`` and ``make_baselines.py``).  Every case is solved
again with the current code (``critera.api.solve``, the same problem file and
accuracy) and checked against the baseline and against dense point sampling
(``ProblemFunctions.point_context`` / ``criterion_point`` / ``feasible_point`` only,
never the interval code):

- the status is the baseline's, and the JSON document has the same keys (top level,
  pose, steps, comparisons) and the same comparison laws;
- a pose: both the old and the new ``lower_bound`` are ≤ the least criterion over the
  feasible φ of a grid of 20,001 values on [−π, π] (exactly: the grid's feasible points
  are poses whose criterion the LB must not exceed); for both the old and the new
  answer, points of ``phi_range`` are feasible with criterion ≤ ``upper_bound``;
- a trajectory: the steps tile [T0, T1]; no more failed steps than the baseline; for
  every certified step (new and old), φ ∈ {lo, hi, mid, phi and 3 more points of
  ``phi_range``} × 9 T of [t0, t1] are feasible with criterion ≤ ``upper_bound``; for
  the steps of :func:`_lb_subset` (all of them with ``CRITERA_BASELINES_FULL=1``), the
  new and the old ``lower_bound`` are ≤ the sampled min-max: the least, over a φ grid
  (721 values and 100 more near the best) feasible at all 9 T samples, of the largest
  sampled criterion over the 9 T.  The samples in T may miss an interior maximum
  (see tests/solver/trajectory_checks.py), so that side allows 1e-6·|LB| + 1e-6.

Sampling can only refute a certificate, never prove one.  The whole file runs in
about 30-60 s (each problem is solved once per session, :func:`solved`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions

REPO = Path(__file__).resolve().parents[2]
BASELINES = REPO / "tests" / "data" / "baselines"
INDEX = json.loads((BASELINES / "index.json").read_text())
CASES = INDEX["cases"]
POSES = [n for n, c in CASES.items() if c["kind"] == "pose"]
TRAJECTORIES = [n for n, c in CASES.items() if c["kind"] == "trajectory"]

#: every certified step's lower bound checked (slower) instead of a subset
FULL = bool(os.environ.get("CRITERA_BASELINES_FULL"))

N_POSE_GRID = 20_001
N_T = 9
N_PHI_GRID = 721
N_REFINE = 100
UB_TOL_REL = 1e-9  # floating point noise of the point evaluation, upper-bound side
LB_TOL_REL, LB_TOL_ABS = 1e-6, 1e-6  # the T samples' missed maxima, lower-bound side

#: the JSON keys the current code may add or drop without it counting as a contract change
#: ("provenance" is written by the CLI, "baseline" by make_baselines.py)
NOT_COMPARED = {"provenance", "baseline"}
#: top-level keys added to the contract after the baselines were made (additive, each
#: documented in docs/formats.md): the current document must have them
ADDED = {"turns", "smooth_law_failures"}

_SOLVED: dict = {}


def baseline(name: str) -> dict:
    return json.loads((BASELINES / f"{name}.json").read_text())


def nominal(problem):
    """``problem`` for the nominal robot: the baselines were made before the examples stated
    tolerances, so a ``[tolerance]`` or ``[tracking]`` added since (genhexkins, 2026-12-25;
    tests/data/baselines/README.md) is left out and the problem is the baseline's."""
    robot = problem.robot
    if robot.tolerance is None and robot.tracking is None:
        return problem
    return dataclasses.replace(problem, robot=dataclasses.replace(robot, tolerance=None,
                                                                  tracking=None))


def solved(name: str):
    """``(problem, result, document)``: the case solved by the current code, once (the
    nominal problem: :func:`nominal`)."""
    if name not in _SOLVED:
        case = CASES[name]
        problem = nominal(load_problem(REPO / case["problem"]))
        result = solve(problem, accuracy=case["accuracy"])
        problem = problem.with_overrides(accuracy=case["accuracy"])
        _SOLVED[name] = (problem, result, json.loads(json.dumps(result.to_json())))
    return _SOLVED[name]


def _points(funcs, phi, T=None):
    phi = np.asarray(phi, float).ravel()
    ctx = funcs.point_context(phi) if T is None else funcs.point_context(phi, np.asarray(T, float).ravel())
    return funcs.criterion_point(ctx), funcs.feasible_point(ctx)


# -- both kinds: the inputs, status and the JSON contract ------------------------------------


@pytest.mark.parametrize("name", list(CASES))
def test_baseline_inputs_unchanged(name):
    """The example files are those the baseline was made from (else remake it:
    tests/data/baselines/README.md)."""
    import hashlib

    old = baseline(name)
    for item in old["provenance"]["inputs"]:
        path = REPO / item["path"]
        assert path.exists(), f"{name}: input {item['path']} ({item['role']}) is gone"
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        assert digest == item["sha256"], (
            f"{name}: {item['path']} changed since the baseline was made: remake it "
            "(tests/data/baselines/README.md) or restore the file")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_status_and_json_keys(name):
    old = baseline(name)
    _, result, doc = solved(name)
    assert result.status == old["status"], (
        f"{name}: status {result.status!r}, baseline {old['status']!r} ({result.reason})")
    assert doc["kind"] == old["kind"]
    old_keys = old["keys"] if old["baseline"]["reduced"] else sorted(old)
    assert ADDED <= set(doc)
    assert set(doc) - NOT_COMPARED - ADDED == set(old_keys) - NOT_COMPARED, \
        "top-level JSON keys changed"
    if old["kind"] == "pose":
        assert (old["pose"] is None) == (doc["pose"] is None)
        if old["pose"] is not None:
            assert set(doc["pose"]) == set(old["pose"]), "pose JSON keys changed"
    else:
        old_step_keys = old["step_keys"] if old["baseline"]["reduced"] else sorted(old["steps"][0])
        assert all(set(s) == set(old_step_keys) for s in doc["steps"]), "step JSON keys changed"
    if not old["baseline"]["reduced"]:
        assert [c["law"] for c in doc["comparisons"]] == [c["law"] for c in old["comparisons"]]
        for new_c, old_c in zip(doc["comparisons"], old["comparisons"]):
            assert set(new_c) == set(old_c), "comparison JSON keys changed"


# -- poses ------------------------------------------------------------------------------------


def _check_pose_range(funcs, pose: dict, who: str):
    lo, hi = pose["phi_range"]
    assert lo <= pose["phi"] <= hi, f"{who}: phi outside phi_range"
    inside = np.concatenate([[lo, hi, pose["phi"]], np.linspace(lo, hi, 101)])
    crit, feas = _points(funcs, inside)
    assert feas.all(), f"{who}: a sampled φ of phi_range is infeasible"
    ub = pose["upper_bound"]
    assert np.all(crit <= ub + UB_TOL_REL * max(1.0, abs(ub))), (
        f"{who}: criterion {crit.max()!r} in phi_range above upper_bound {ub!r}")


@pytest.mark.parametrize("name", POSES)
def test_pose_brackets_hold_the_sampled_optimum(name):
    old = baseline(name)
    problem, result, doc = solved(name)
    funcs = ProblemFunctions(problem)
    grid = np.linspace(-math.pi, math.pi, N_POSE_GRID)
    crit, feas = _points(funcs, grid)
    if result.status == "infeasible":
        assert not feas.any(), f"{name}: proved infeasible, but a sampled φ is feasible"
        return
    assert feas.any()
    sampled_min = float(crit[feas].min())
    for who, pose in (("new", doc["pose"]), ("old", old["pose"])):
        if pose is None or pose["lower_bound"] is None:
            continue
        assert pose["lower_bound"] <= sampled_min, (
            f"{name} ({who}): lower_bound {pose['lower_bound']!r} > sampled min {sampled_min!r}")
        if pose["phi_range"] is not None:
            _check_pose_range(funcs, pose, f"{name} ({who})")
    if result.status == "ok":
        a = doc["pose"]
        assert a["upper_bound"] - a["lower_bound"] <= problem.accuracy


# -- trajectories --------------------------------------------------------------------------


def _rep(step: dict, phi):
    """The certified representative of a (lifted) φ of the step."""
    return np.asarray(phi, float) - 2 * math.pi * int(step.get("turns") or 0)


def _times(step: dict) -> np.ndarray:
    T = np.linspace(step["t0"], step["t1"], N_T)
    T[0], T[-1] = step["t0"], step["t1"]
    return T


def _check_upper_side(funcs, steps: list, who: str) -> None:
    """Points of every certified step's phi_range over its [t0, t1]: feasible, ≤ UB."""
    ok = [s for s in steps if s["status"] == "ok"]
    if not ok:
        return
    P, TT, UB = [], [], []
    for s in ok:
        lo, hi = s["phi_range"]
        assert lo <= s["phi"] <= hi, f"{who}: phi outside phi_range on [{s['t0']}, {s['t1']}]"
        phis = _rep(s, np.concatenate([[lo, hi, 0.5 * (lo + hi), s["phi"]],
                                       lo + (hi - lo) * np.array([0.2, 0.4, 0.8])]))
        Pm, Tm = np.meshgrid(phis, _times(s))
        P.append(Pm.ravel())
        TT.append(Tm.ravel())
        UB.append(np.full(Pm.size, s["upper_bound"]))
    P, TT, UB = np.concatenate(P), np.concatenate(TT), np.concatenate(UB)
    crit, feas = _points(funcs, P, TT)
    bad = np.flatnonzero(~feas)
    assert not bad.size, (f"{who}: {bad.size} sampled poses of certified ranges infeasible, "
                          f"first at T = {TT[bad[0]]!r}, phi = {P[bad[0]]!r}")
    over = np.flatnonzero(~(crit <= UB + UB_TOL_REL * np.maximum(1.0, np.abs(UB))))
    assert not over.size, (f"{who}: {over.size} sampled criteria above the upper bound, first "
                           f"{crit[over[0]]!r} > {UB[over[0]]!r} at T = {TT[over[0]]!r}")


def _sampled_minmax(funcs, step: dict, extra_phi=()) -> float:
    """min over sampled φ feasible at all N_T times of max over them of the criterion."""
    T = _times(step)

    def best(phis):
        P, TT = np.meshgrid(phis, T, indexing="ij")
        crit, feas = _points(funcs, P, TT)
        crit, feas = crit.reshape(P.shape), feas.reshape(P.shape)
        worst = np.where(feas.all(axis=1), crit.max(axis=1), np.inf)
        worst[np.isnan(worst)] = np.inf
        j = int(np.argmin(worst))
        return float(worst[j]), float(phis[j])

    grid = np.concatenate([np.linspace(-math.pi, math.pi, N_PHI_GRID, endpoint=False),
                           np.asarray(extra_phi, float)])
    value, where = best(grid)
    if math.isfinite(value):
        h = 2 * math.pi / N_PHI_GRID
        value = min(value, best(where + np.linspace(-2 * h, 2 * h, N_REFINE))[0])
    return value


def _lb_subset(steps: list) -> list[int]:
    """The step indices whose lower bound is checked: every one with
    CRITERA_BASELINES_FULL=1, else every 2nd, the last, and the neighbours of failed steps."""
    n = len(steps)
    if FULL:
        return list(range(n))
    keep = set(range(0, n, 2)) | {n - 1}
    for k, s in enumerate(steps):
        if s["status"] != "ok":
            keep |= {k - 1, k + 1}
    return sorted(k for k in keep if 0 <= k < n)


def _step_phis(s: dict):
    if s["status"] != "ok":
        return []
    lo, hi = s["phi_range"]
    return list(_rep(s, [lo, hi, s["phi"]]))


@pytest.mark.slow
@pytest.mark.parametrize("name", TRAJECTORIES)
def test_trajectory_certificates(name):
    old = baseline(name)
    problem, result, doc = solved(name)
    funcs = ProblemFunctions(problem)
    new_steps, old_steps = doc["steps"], old["steps"]
    tr = problem.trajectory

    for who, steps in (("new", new_steps), ("old", old_steps)):
        assert steps, f"{name} ({who}): no steps"
        assert steps[0]["t0"] == pytest.approx(tr.T0, abs=1e-12)
        assert steps[-1]["t1"] == pytest.approx(tr.T1, abs=1e-12)
        for a, b in zip(steps, steps[1:]):
            assert b["t0"] == pytest.approx(a["t1"], abs=1e-12), f"{name} ({who}): gap or overlap"
        _check_upper_side(funcs, steps, f"{name} ({who})")

    n_failed_new = sum(s["status"] != "ok" for s in new_steps)
    n_failed_old = sum(s["status"] != "ok" for s in old_steps)
    assert n_failed_new <= n_failed_old, (
        f"{name}: {n_failed_new} failed steps, baseline {n_failed_old}")

    # the lower bounds: new steps of the subset, and the old steps of the same T-intervals
    # (or of the subset of the old steps, where the steps differ)
    old_by_interval = {(s["t0"], s["t1"]): s for s in old_steps}
    checked = []
    for k in _lb_subset(new_steps):
        s = new_steps[k]
        o = old_by_interval.get((s["t0"], s["t1"]))
        pair = [("new", s)] + ([("old", o)] if o is not None else [])
        checked += [(who, st) for who, st in pair]
    if len(old_by_interval) != len(new_steps) or any(
            (s["t0"], s["t1"]) not in old_by_interval for s in new_steps):
        checked += [("old", old_steps[k]) for k in _lb_subset(old_steps)]
    values: dict = {}
    bad = []
    for who, s in checked:
        if s["status"] != "ok":
            continue
        key = (s["t0"], s["t1"])
        same = [st for _, st in checked if (st["t0"], st["t1"]) == key]
        if key not in values:
            values[key] = _sampled_minmax(funcs, s, [p for st in same for p in _step_phis(st)])
        v, lb = values[key], s["lower_bound"]
        if not lb <= v + LB_TOL_REL * abs(lb) + LB_TOL_ABS:
            bad.append(f"  {who} step [{s['t0']:.6g}, {s['t1']:.6g}]: LB {lb!r} > sampled {v!r}")
    assert values, f"{name}: no certified step checked"
    assert not bad, f"{name}: lower bounds beaten by sampled constant φ:\n" + "\n".join(bad)
