"""The reference pose solved with ``backend="arb"``: status ok, and its bracket and the
numpy backend's both contain the sampled truth; the speed ratio arb / numpy is printed.
Also: the plugin is found through its entry point, and ``critera solve --backend arb``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from types import SimpleNamespace

import numpy as np
import pytest

import critera_arb as A
from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions
from critera.intervals.backend import NUMPY_BACKEND, REQUIRED_OPS
from critera.plugin.manager import load_plugins
from critera.plugin.specs import IntervalBackend


def test_the_entry_point_registers_the_backend():
    reg = load_plugins()
    assert "arb" in reg.backends and reg.backends["arb"].lazy  # registered by its builder
    assert reg.backend("arb") is A.ARB_BACKEND and reg.backend("arb") is A.ARB_BACKEND
    assert any(p.name == "arb" and p.version == "0.1.0" and "register_backends" in p.hooks
               for p in reg.plugins)


@pytest.fixture(scope="module")
def sampled_truth(pose_toml):
    """min of the criterion over the feasible samples of a dense φ grid, refined around
    its minimum, and a bound of the sampling error there (twice the largest change
    between neighbouring samples of the fine grid)."""
    funcs = ProblemFunctions(load_problem(pose_toml), backend="numpy")

    def crit(grid):
        ctx = funcs.point_context(grid)
        return np.where(funcs.feasible_point(ctx), funcs.criterion_point(ctx), np.inf)

    grid = np.linspace(-np.pi, np.pi, 200_001)
    c = crit(grid)
    i = int(np.argmin(c))
    assert np.isfinite(c[i])
    fine = np.linspace(grid[max(i - 2, 0)], grid[min(i + 2, grid.size - 1)], 40_001)
    cf = crit(fine)
    j = int(np.argmin(cf))
    near = cf[max(j - 2, 0):j + 3]
    near = near[np.isfinite(near)]
    err = float(np.max(np.abs(np.diff(near)))) if near.size > 1 else 0.0
    return float(min(cf[j], c[i])), 2.0 * err + 1e-9 * abs(cf[j])


def _timed(problem, backend, repeat):
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = solve(problem, backend=backend)
        best = min(best, time.perf_counter() - t0)
    return result, best


def test_arb_and_numpy_brackets_contain_the_sampled_truth(pose_toml, sampled_truth, capsys):
    problem = load_problem(pose_toml)  # the file's accuracy (0.001)
    reg = load_plugins()
    # the numpy backend through the same generic path (no fast kernels), for a fair ratio
    plain = SimpleNamespace(name="numpy-generic",
                            **{op: getattr(NUMPY_BACKEND, op) for op in REQUIRED_OPS})
    reg.backends.setdefault("numpy-generic", IntervalBackend("numpy-generic", plain))
    solve(problem, backend="numpy")  # warm-up (imports, caches)
    r_np, t_np = _timed(problem, "numpy", 3)
    r_gen, t_gen = _timed(problem, "numpy-generic", 3)
    r_arb, t_arb = _timed(problem, "arb", 1)
    truth, err = sampled_truth
    for r in (r_np, r_gen, r_arb):
        assert r.status == "ok", (r.backend, r.reason)
        lb, ub = r.pose.lower_bound, r.pose.upper_bound
        assert ub - lb <= problem.accuracy
        # min over the feasible φ lies in [LB, UB]: the sampled min is >= the true min
        assert lb <= truth + 1e-9 * abs(truth), (r.backend, lb, truth)
        assert ub >= truth - err, (r.backend, ub, truth, err)
    assert r_arb.backend == "arb"
    # the brackets overlap (both contain the true minimum)
    assert max(r_np.pose.lower_bound, r_arb.pose.lower_bound) <= min(r_np.pose.upper_bound,
                                                                     r_arb.pose.upper_bound)
    with capsys.disabled():
        print(f"\n[critera-arb] pose.toml, accuracy {problem.accuracy:g}: "
              f"numpy {t_np:.3f} s ({r_np.pose.boxes} boxes), "
              f"numpy generic path {t_gen:.3f} s ({r_gen.pose.boxes} boxes), "
              f"arb {t_arb:.3f} s ({r_arb.pose.boxes} boxes); "
              f"speed ratio arb/numpy = {t_arb / t_np:.0f}, "
              f"arb/numpy-generic = {t_arb / t_gen:.0f}; "
              f"brackets numpy [{r_np.pose.lower_bound:.6f}, {r_np.pose.upper_bound:.6f}], "
              f"arb [{r_arb.pose.lower_bound:.6f}, {r_arb.pose.upper_bound:.6f}], "
              f"sampled min {truth:.6f} (± {err:.2g})")


def test_cli_solve_backend_arb(pose_toml, tmp_path):
    out = tmp_path / "r.json"
    env = dict(os.environ, CRITERA_PLUGINS="arb")
    r = subprocess.run([sys.executable, "-m", "critera", "solve", str(pose_toml), "--backend",
                        "arb", "--accuracy", "1", "--json", str(out), "--quiet"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "ok" and data["backend"] == "arb"
    assert data["pose"]["upper_bound"] - data["pose"]["lower_bound"] <= 1.0


def test_a_short_trajectory_on_arb_agrees_with_numpy(repo, tmp_path):
    """Five steps of the reference circle: every step ok on both backends, and each step's
    brackets overlap (both contain the step's optimum)."""
    src = repo / "examples" / "paper" / "circle_eps50.toml"
    if not src.is_file():
        pytest.skip("no examples/paper/circle_eps50.toml")
    text = src.read_text().replace("T = [0.0, 1.0]", "T = [0.0, 0.05]")
    for rel in ("../robots/example.toml", "../../criteria_files/max_abs_tau.crit", "circle.mpl"):
        text = text.replace(f'"{rel}"', json.dumps(str((src.parent / rel).resolve())))
    path = tmp_path / "short.toml"
    path.write_text(text)
    problem = load_problem(path)
    a, b = solve(problem, backend="arb"), solve(problem, backend="numpy")
    assert a.status == "ok" and b.status == "ok", (a.reason, b.reason)
    assert len(a.steps) == len(b.steps) == 5
    for sa, sb in zip(a.steps, b.steps):
        assert sa.status == sb.status == "ok"
        assert sa.upper_bound - sa.lower_bound <= problem.accuracy
        assert max(sa.lower_bound, sb.lower_bound) <= min(sa.upper_bound, sb.upper_bound)
