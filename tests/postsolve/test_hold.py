"""The smooth law held through turns the machine cannot make, checked by point sampling."""

import math
from pathlib import Path

import numpy as np
import pytest

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions
from critera.postsolve.hold import certified_constant
from critera.postsolve.turns import law_turns
from critera.solver.bounding import Bounder

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def pocket():
    prob = load_problem(EXAMPLES / "genhexkins" / "pocket.toml")
    return prob, solve(prob, smooth_method="taut"), ProblemFunctions(prob)  # the held law


@pytest.mark.slow
def test_the_smooth_law_of_the_genhexkins_pocket_makes_only_feasible_turns(pocket):
    prob, res, funcs = pocket
    assert any(t.verdict != "feasible" for t in res.turns["optimal"])  # the optimal law jumps
    sm = res.smooth
    held = [k for k, s in enumerate(sm.steps) if s.range == "held"]
    assert held
    assert all(t.verdict == "feasible" for t in res.turns["smooth"])
    again = law_turns(Bounder(funcs), res.steps, [s.phi for s in sm.steps])
    assert again and all(t.verdict == "feasible" for t in again)
    # each held step: its constant φ feasible at sampled T with criterion <= its bound
    for k in held:
        s = sm.steps[k]
        T = np.linspace(s.t0, s.t1, 101)
        with np.errstate(all="ignore"):
            ctx = funcs.point_context(np.full(T.size, s.phi), T)
            assert funcs.feasible_point(ctx).all(), k
            assert np.all(funcs.criterion_point(ctx) <= s.bound * (1 + 1e-12)), k
        assert s.lo == s.hi == s.phi
    # the turns the held law makes, sampled at their boundary poses
    phi = sm.phi
    for t in again:
        sweep = np.linspace(t.phi_from, t.phi_to, 2001)
        with np.errstate(all="ignore"):
            ctx = funcs.point_context(sweep, np.full(sweep.size, t.T))
        assert funcs.feasible_point(ctx).all()
    assert res.to_json()["smooth_law"]["held_steps"] == len(held)
    assert math.isfinite(sm.total_variation) and np.isfinite(phi[held]).all()


def test_a_constant_phi_is_certified_only_where_it_is_feasible():
    prob = load_problem(EXAMPLES / "paper" / "circle.toml")
    funcs = ProblemFunctions(prob)
    b = Bounder(funcs)
    assert certified_constant(b, 0.0, 0.05, math.pi) is None  # outside the workspace
    bound = certified_constant(b, 0.0, 0.05, 0.0)
    T = np.linspace(0.0, 0.05, 201)
    with np.errstate(all="ignore"):
        ctx = funcs.point_context(np.zeros(T.size), T)
    assert funcs.feasible_point(ctx).all()
    assert bound is not None and np.all(funcs.criterion_point(ctx) <= bound)


@pytest.mark.slow
def test_the_smooth_program_of_the_genhexkins_pocket_is_verified_and_written(tmp_path):
    from click.testing import CliRunner

    from critera.cli import main

    out = tmp_path / "p.ngc"
    r = CliRunner().invoke(main, ["solve", str(EXAMPLES / "genhexkins" / "pocket.toml"), "-q",
                                  "--law", "smooth", "--smooth-law", "taut", "--gcode", str(out)])
    assert r.exit_code == 0, r.output
    assert "verified as executed" in out.read_text()
    # the header states the tolerances of the shipped robot and problem files
    head = out.read_text().split("\nG")[0]
    assert ("(tolerances: base joints +-0.001, platform joints +-0.001, leg length +-0.002; "
            "tracking: position +-0.0005, angles +-0.0025 deg; leg margin up to 0.007841.") in head
    assert "nominal robot only" not in head
    r = CliRunner().invoke(main, ["solve", str(EXAMPLES / "genhexkins" / "pocket.toml"), "-q",
                                  "--law", "optimal", "--gcode", str(tmp_path / "o.ngc")])
    assert r.exit_code == 1 and "--law smooth holds" in r.output
    r = CliRunner().invoke(main, ["solve", str(EXAMPLES / "genhexkins" / "pocket.toml")])
    assert r.exit_code == 0 and "warning: at T = 0.23" in r.output
    assert "the smooth law (--law smooth) makes no such turn" in r.output
    r = CliRunner().invoke(main, ["solve", str(EXAMPLES / "genhexkins" / "pocket.toml"),
                                  "--law", "smooth"])
    assert r.exit_code == 0 and "warning: at T" not in r.output
