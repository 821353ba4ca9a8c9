"""The public Python API: what scripts and the CLI both call.

>>> from critera.api import load_problem, evaluate
>>> problem = load_problem("examples/paper/pose.toml")      # doctest: +SKIP
>>> round(evaluate(problem, phi=0.0).criterion, 2)          # doctest: +SKIP
908.07
"""

from __future__ import annotations

from pathlib import Path

from critera.evaluation import PointEvaluation, ProblemFunctions
from critera.model.loaders import (
    detect_kind,
    load_criterion,
    load_problem,
    load_trajectory_file,
    load_wrench_file,
)
from critera.model.robot import load_robot

__all__ = ["load_problem", "evaluate", "solve", "check_file", "ProblemFunctions", "PointEvaluation"]


def criterion_text(source: str) -> str:
    """The criteria file's text without comments, on one line (for reports)."""
    lines = [line.split("#", 1)[0].strip() for line in source.splitlines()]
    return " ".join(line for line in lines if line)


def evaluate(problem, phi: float, T: float | None = None) -> PointEvaluation:
    """Point evaluation of ``problem`` at rotation ``phi`` (radians) and time ``T``."""
    return ProblemFunctions(problem).evaluate(phi, T)


def check_file(path) -> dict:
    """Parse and validate one user file; return a summary of what it holds.

    Raises :class:`critera.errors.InputError` on bad input.
    """
    path = Path(path)
    kind = detect_kind(path)
    if kind == "criteria":
        c = load_criterion(path)
        return {"kind": "criteria file", "expression": str(c.expr),
                "symbols used": ", ".join(c.symbols_used) or "none",
                "definitions": ", ".join(c.definitions) or "none"}
    if kind == "maple":
        try:
            t = load_trajectory_file(path)
            return {"kind": "trajectory file",
                    **{k: str(v) for k, v in t.exprs.items()}}
        except Exception as traj_error:  # maybe a wrench file
            try:
                w = load_wrench_file(path)
            except Exception:
                raise traj_error from None
            return {"kind": "wrench file", **{k: str(v) for k, v in w.exprs.items()}}
    if kind == "robot":
        r = load_robot(path)
        return {"kind": "robot file", "name": r.name,
                "leg limits": f"[{r.leg_min.min():g}, {r.leg_max.max():g}]",
                "extra tables": ", ".join(r.tables) or "none"}
    p = load_problem(path)
    out = {"kind": f"{p.kind} problem", "robot": p.robot.name,
           "criterion": str(p.criterion.expr), "accuracy": f"{p.accuracy:g}",
           "det_min": f"{p.det_min:g}"}
    if p.pose is not None:
        out["pose"] = (f"x={p.pose.x:g} y={p.pose.y:g} z={p.pose.z:g} "
                       f"psi={p.pose.psi:g} rad theta={p.pose.theta:g} rad")
    if p.trajectory is not None:
        tr = p.trajectory
        out["trajectory"] = f"{tr.filename}, T in [{tr.T0:g}, {tr.T1:g}], dt={tr.dt:g}"
    out["comparison laws"] = ", ".join(c.label for c in p.compare) or "none"
    return out


def solve(problem, accuracy: float | None = None, det_min: float | None = None,
          seed: int | None = None, backend: str | None = None, progress=None):
    """Solve a pose problem; return a :class:`critera.solver.result.Result`.

    ``progress``, if given, is called with each progress event the solver
    yields (see :mod:`critera.solver.events`).  Overrides replace the values of
    the problem file.
    """
    import time

    from critera.solver.compare import compare_pose
    from critera.solver.pose import solve_pose
    from critera.solver.result import Result

    problem = problem.with_overrides(accuracy=accuracy, det_min=det_min, seed=seed)
    if problem.kind != "pose":
        from critera.errors import CriteraError

        raise CriteraError("trajectory problems are not solved yet by this version")
    t0 = time.perf_counter()
    funcs = ProblemFunctions(problem, backend=backend)
    status, answer, reason = solve_pose(funcs, problem.accuracy, problem.seed, progress=progress)
    comparisons = compare_pose(funcs, answer) if answer is not None and answer.phi is not None else []
    return Result(
        kind="pose",
        status="ok" if status == "ok" else ("infeasible" if status == "infeasible" else "partial"),
        criterion=criterion_text(problem.criterion.text),
        accuracy=problem.accuracy,
        elapsed_s=time.perf_counter() - t0,
        pose=answer,
        comparisons=comparisons,
        reason=reason,
        det_min=problem.det_min,
        seed=problem.seed,
        backend=funcs.backend.name,
    )
