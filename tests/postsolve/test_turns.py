"""Turns of a φ law at its step boundaries, against dense point sampling of the sweep."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions
from critera.postsolve.turns import law_turns
from critera.solver.bounding import Bounder

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _sampled(funcs, T, a, b, n=4001):
    phi = np.linspace(min(a, b), max(a, b), n)
    with np.errstate(all="ignore"):
        return funcs.feasible_point(funcs.point_context(phi, np.full(n, T)))


@pytest.fixture(scope="module")
def circle():
    return ProblemFunctions(load_problem(EXAMPLES / "paper" / "circle.toml"))


def test_verdicts_agree_with_sampling_of_the_sweep(circle):
    rng = np.random.default_rng(2)
    n = 24
    t = np.linspace(0.0, 1.0, n + 1)
    steps = [SimpleNamespace(t0=t[i], t1=t[i + 1]) for i in range(n)]
    phi = rng.choice([-0.3, 0.0, 0.2, 0.4, math.pi, -2.5, 2.5], n)
    turns = law_turns(Bounder(circle), steps, list(phi))
    assert {tr.verdict for tr in turns} >= {"feasible", "infeasible"}
    for tr in turns:
        ok = _sampled(circle, tr.T, tr.phi_from, tr.phi_to)
        if tr.verdict == "feasible":
            assert ok.all(), tr
        elif tr.verdict == "infeasible":
            assert not ok.all() and tr.constraint, tr


def test_no_turn_is_checked_across_a_gap_or_a_failed_step(circle):
    steps = [SimpleNamespace(t0=0.0, t1=0.1), SimpleNamespace(t0=0.1, t1=0.2),
             SimpleNamespace(t0=0.3, t1=0.4), SimpleNamespace(t0=0.4, t1=0.5)]
    turns = law_turns(Bounder(circle), steps, [0.0, None, 0.1, 0.1])
    assert turns == []


@pytest.mark.slow
def test_the_genhexkins_pocket_law_turns_through_the_workspace_edge():
    """The shipped pocket's certified law turns φ by about 91° at T = 0.23 and back at
    0.28, through φ where a leg is out of its limits; the result says so (JSON, per law)."""
    prob = load_problem(EXAMPLES / "genhexkins" / "pocket.toml")
    res = solve(prob)
    assert res.status == "ok"
    bad = [t for t in res.turns["optimal"] if t.verdict != "feasible"]
    assert bad and all(t.verdict == "infeasible" and t.constraint == "workspace" for t in bad)
    funcs = ProblemFunctions(prob)
    for t in bad:
        assert abs(math.degrees(t.phi_to - t.phi_from)) > 45
        assert not _sampled(funcs, t.T, t.phi_from, t.phi_to).all()
    doc = res.to_json()["turns"]
    assert doc["optimal"]["checked"] == len(res.turns["optimal"])
    assert len(doc["optimal"]["not_feasible"]) == len(bad)
    assert "smooth" in doc


class _Counting:
    """A bounder that counts the boxes it is asked to bound."""

    def __init__(self, bounder):
        self.bounder, self.funcs, self.boxes = bounder, bounder.funcs, 0

    def __call__(self, lo, hi, *args, **kwargs):
        self.boxes += np.size(lo)
        return self.bounder(lo, hi, *args, **kwargs)


def _cell_sweeps(funcs, feasible_only):
    from critera.postsolve.turns import sweep_verdicts
    grid = np.radians(np.arange(-180.0, 180.0, 2.0))
    T = np.repeat([0.2, 0.55, 0.9], grid.size)
    lo, hi = np.tile(grid, 3), np.tile(grid + math.radians(2.0), 3)
    counting = _Counting(Bounder(funcs))
    verdict, _ = sweep_verdicts(counting, lo, hi, T, feasible_only=feasible_only)
    return verdict == "feasible", counting.boxes


def test_feasible_only_changes_nothing_without_tolerances(circle):
    a, _ = _cell_sweeps(circle, False)
    b, _ = _cell_sweeps(circle, True)
    assert a.any() and (a == b).all()


def test_feasible_only_gives_up_the_tolerance_band_early():
    """Under tolerances the band of φ that is feasible nominally but not proved over the
    tolerance box is given up instead of halved to the last level: far fewer boxes, and
    never a cell called feasible that the full halving does not prove."""
    import dataclasses

    from critera.model.tolerance import Tolerance, Tracking
    p = load_problem(EXAMPLES / "paper" / "circle.toml")
    robot = dataclasses.replace(p.robot, tolerance=Tolerance((0.05,) * 6, (0.05,) * 6, 0.02),
                                tracking=Tracking(0.01, 0.005))
    funcs = ProblemFunctions(dataclasses.replace(p, robot=robot))
    full, full_boxes = _cell_sweeps(funcs, False)
    quick, quick_boxes = _cell_sweeps(funcs, True)
    assert quick.any() and not (quick & ~full).any()
    assert quick_boxes < full_boxes / 3
