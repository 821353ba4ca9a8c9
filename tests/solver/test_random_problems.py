"""Random problems: every certificate checked against dense point sampling (issue 12).

Each case is drawn from numpy's generator seeded with ``(SEED, kind, index)``: the cases
are the same in every run (CI included), a case keeps its draw when cases are added, and
a case can be marked on its own (``KNOWN``).  A case is written out as the files a user
writes (problem TOML with ``[pose]`` or ``[trajectory]`` and ``[wrench]``, a criteria
file, a MAPLE trajectory file) in a temporary folder, read with
:func:`critera.api.load_problem` and solved with :func:`critera.api.solve`.

What is drawn
-------------
- **poses** (``pose00`` …, :data:`N_POSES`): a partial pose near the example robot's
  workspace (``examples/robots/example.toml``, legs 55..59): x, y in [−3, 3], z in
  [55.3, 57.3], ψ in [−180°, 180°], θ in [0°, 15°], two decimals (a few are infeasible);
- **paths** (``path00`` …, :data:`N_PATHS`): a MAPLE path of 2 or 3 steps of dt ∈
  {0.01, 0.02} (dt_min = dt/4) from T0 ∈ {0, 0.3}: x, y a line, a parabola or an arc in
  T, z, ψ and θ drifting linearly;
- **criteria**: a random expression tree (depth ≤ 3) over the DSL's operations
  (``+ − * / ^``, ``abs sqrt exp log sin cos tan atan Max Min``) on the leaves
  ``tau1..tau6`` (/1000), ``rho1..rho6`` (−57), ``det`` (/1e10), ``phi``, ``T`` (paths)
  and decimal constants, times a scale (1, 2.5, 1000, 0.01).  Most operations are
  guarded (``sqrt(abs(·))``, ``log(abs(·) + c)``, ``·/(abs(·) + c)``, ``exp(·/4)``); each
  one is, with probability :data:`RISKY_SHARE`, raw instead (``·/(tau3/1000)``,
  ``log(·)``, ``sqrt(·)``, ``(·)^(-1)``, ``tan(phi/2)`` …): undefined or unbounded
  somewhere, which the solver must handle itself;
- **loads**: a constant ``[wrench]`` with non-integer components (``Fx = -100.4``,
  ``Fz = 871.39``), moments in about one case in three;
- **settings**: ``det_min`` ∈ {1e9, 1e10, 3e10}; the accuracy a fraction (1e-4 … 1e-1;
  paths from 1e-3) of the criterion's median size over a coarse φ sample, written into
  the file with three digits, so that brackets close on criteria of any scale.

What is checked
---------------
Every run (loading included) records every warning: **none may escape** (numpy's
RuntimeWarnings included; the rest of the module runs with warnings as errors).  A run
ends in a :class:`~critera.solver.result.Result` whose status, exit code, reason, JSON
(strict, no NaN) and printed summary agree — a trajectory stopped by its
:data:`TIME_LIMIT_S` is ``partial`` with exit code 1 — or in a
:class:`~critera.errors.CriteraError` with a message (exit code 2); nothing else.

Point values come from :class:`critera.api.ProblemFunctions` (float kinematics, as in
:mod:`solver.trajectory_checks`); a float sample that seems to break a certificate is
recomputed by :class:`MpReference` (mpmath at :data:`MP_DPS` digits, from the geometry
and the sympy expressions, not from critera's compiled code) and counts only if mpmath
confirms it.  So the tolerance :data:`TOL_REL` (1e-9 relative to max(1, |bound|): float
rounding of the kinematics, amplified near sqrt(0) or a singular M) only decides which
samples are recomputed, and a confirmed failure is off by more than 1e-25 relative.

Poses, every answer with a ``phi_range`` (``ok`` or ``partial``):

- ``phi_range`` (its ends, ``phi`` and 2,001 φ between): feasible, LB ≤ C ≤ UB; at
  ``phi`` and the ends also in mpmath (and mpmath agrees with the floats to
  :data:`MP_AGREE`, a check of the reference);
- ``ok``: ``UB − LB ≤ ε``;
- a lower bound given (``lower_bound``, and ``lower_bound_outside_slivers`` where the
  solver reports one): ≤ C at every feasible φ of the circle [−π, π] (ulp-widened, the
  solver's domain): :data:`N_CIRCLE` φ, 201 more around each of the 8 lowest local
  minima, and φ at 2w, 10w, 100w and 1e-3 … 1e-13 on both sides of each reported sliver
  (``dropped_near``) and of ±π, where an unbounded criterion shows.  The only samples
  excused lie within the dropped width w of a reported sliver or of a boundary of the
  point-feasible set (bisected to 1e-15): slivers are undecided constraint boundaries
  and only the first one per constraint is reported.  The lowest sample, in mpmath.

Poses ``infeasible``: no φ of the circle sample is feasible (with both neighbours;
mpmath confirms).

Trajectories (:func:`solver.trajectory_checks.check_tiling` and
:func:`~solver.trajectory_checks.check_certified_steps` first), every ``ok`` step:

- φ ∈ ``phi_range`` ⊆ ``optimal_range`` ⊆ ``feasible_range``, ``UB − LB ≤ ε``;
- 21 φ of each range × :data:`N_T` T of the step (ends included): feasible, and
  C ≤ UB on ``phi_range``, ≤ LB + ε on ``optimal_range``, ≤ ``feasible_upper`` on
  ``feasible_range``;
- LB ≤ the worst C over the step of every constant φ feasible on it: the circle
  (:data:`N_PHI_STEP` φ) and 21 φ of each certified range (they may reach past ±π) ×
  :data:`N_T_LB` T, refined around the 4 best; a φ that seems to beat LB is re-checked
  at 401 T (sampling T underestimates the worst value), then in mpmath at its worst T;
- the smooth law's φ: in the range it names, C ≤ its bound over N_T T;
- ``phi`` × {t0, mid, t1} in mpmath for the first 4 ok steps.

Failed steps whose reason claims a proof ("… for every constant φ …", "no constant φ
keeps every leg …", "… for every φ at T = …"): no constant φ of the circle is feasible at
9, then 401 T of the step (mpmath at 11), or at that T (± 1e-6).

Two more tests feed the checks wrong certificates (a UB below the criterion, a range
with infeasible φ, an honest bracket at a non-optimal φ, a false claim of
infeasibility) and make sure each is caught.

Budget: about a minute on two cores (``time pytest tests/solver/test_random_problems.py``).
"""

from __future__ import annotations

import io
import json
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy

from critera.api import ProblemFunctions, load_problem, solve
from critera.errors import CriteraError
from solver.trajectory_checks import check_certified_steps, check_tiling, evaluate_points

# any warning outside the solves (recorded there) fails a test too
pytestmark = pytest.mark.filterwarnings("error")

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "examples" / "robots" / "example.toml"

SEED = 20240612
N_POSES = 80
N_PATHS = 16

#: relative tolerance of a point criterion against a bound (point rounding)
TOL_REL = 1e-9
#: φ samples of the whole circle (pose lower bound)
N_CIRCLE = 50_000
#: T samples per step for the upper-bound side of trajectory steps
N_T = 33
#: φ × T samples per step for the lower-bound side of trajectory steps
N_PHI_STEP = 1440
N_T_LB = 9
#: seconds one solve may take before the case fails (they take about 1 s)
BOUND_S = 60
#: ``--time-limit`` of the trajectory solves (most take 1 to 3 s; a draw that takes longer
#: stops with status partial, its unsolved steps failed "not solved", which is checked too)
TIME_LIMIT_S = 10.0
#: digits of the mpmath recomputation
MP_DPS = 40
#: the float point criterion and the mpmath one agree to this (relative to max(1, |C|)): a
#: check of the reference; sqrt near 0 amplifies the floats' rounding, hence not 1e-9
MP_AGREE = 1e-5
#: tolerance of the shared first pass over trajectory steps (float points only)
COARSE_TOL_REL = 1e-6

# Cases that hit a defect listed as known and being fixed: strict xfail, so that the fix
# makes them pass and the marker must go.  (pose62, the lower bound above the criterion at
# the certified φ near a dropped sliver, and path06, ranges widened past -π, were fixed.)
KNOWN: dict[str, str] = {}


# -- drawing the cases -----------------------------------------------------------------


def _num(rng, lo, hi, decimals=2) -> float:
    """A decimal number in [lo, hi] with ``decimals`` digits (exactly written in TOML)."""
    return float(round(rng.uniform(lo, hi), decimals)) + 0.0  # (no -0.0)


def _const(rng) -> str:
    return str(rng.choice(["0.5", "2", "1.5", "0.25", "3", "0.1", "2.75", "1e-3", "10"]))


def _leaf(rng, traj: bool) -> str:
    i = int(rng.integers(1, 7))
    choices = [f"tau{i}/1000", f"tau{i}/1000", f"tau{i}/1000", f"(rho{i} - 57)",
               f"(rho{i} - 57)", "det/1e10", "phi", _const(rng)]
    if traj:
        choices.append("T")
    return str(rng.choice(choices))


RISKY_SHARE = 0.12  # per operation: the raw (unguarded) form


def _expr(rng, depth: int, traj: bool, in_exp: bool = False, top: bool = False) -> str:
    if depth == 0 or (not top and rng.random() < 0.25):
        return _leaf(rng, traj)
    sub = lambda: _expr(rng, depth - 1, traj, in_exp)  # noqa: E731
    risky = rng.random() < RISKY_SHARE
    op = str(rng.choice(["+", "-", "*", "/", "^", "abs", "sqrt", "exp", "log", "sin", "cos",
                         "tan", "atan", "Max", "Min", "Max", "Min"]))
    c = _const(rng)
    if op in "+-*":
        return f"({sub()} {op} {sub()})"
    if op == "/":
        if risky:
            i = int(rng.integers(1, 7))
            return f"({sub()})/({rng.choice([f'tau{i}/1000', sub()])})"
        return f"({sub()})/(abs({sub()}) + {c})"
    if op == "^":
        if risky:
            return f"({sub()})^{rng.choice(['0.5', '(-1)', '1.5'])}"
        return str(rng.choice([f"({sub()})^2", f"({sub()})^3", f"abs({sub()})^0.5",
                               f"(abs({sub()}) + {c})^(-1)", f"(abs({sub()}) + {c})^1.5"]))
    if op == "abs":
        return f"abs({sub()})"
    if op == "sqrt":
        return f"sqrt({sub()})" if risky else f"sqrt(abs({sub()}))"
    if op == "exp":
        if in_exp:
            return f"atan({sub()})"
        return f"exp({_expr(rng, depth - 1, traj, True)}/4)"
    if op == "log":
        if risky:
            return str(rng.choice([f"log({sub()})", f"log(abs({sub()}))"]))
        return f"log(abs({sub()}) + {c})"
    if op in ("sin", "cos", "atan"):
        return f"{op}({sub()})"
    if op == "tan":
        return "tan(phi/2)" if risky else f"tan(atan({sub()})/2)"
    k = int(rng.integers(2, 4))
    return f"{op}({', '.join(sub() for _ in range(k))})"


def _criterion(rng, traj: bool) -> str:
    e = _expr(rng, 3, traj, top=True)
    scale = str(rng.choice(["", "", "1000*", "2.5*", "0.01*"]))
    return f"{scale}({e})" if scale else e


def _wrench(rng) -> dict:
    w = {"Fx": _num(rng, -200, 200, 1), "Fy": _num(rng, -200, 200, 2),
         "Fz": _num(rng, 400, 1200, 2)}
    if rng.random() < 0.35:
        w.update(Mx=_num(rng, -300, 300, 1), My=_num(rng, -300, 300, 1),
                 Mz=_num(rng, -200, 200, 2))
    if all(float(v).is_integer() for v in w.values()):
        w["Fx"] += 0.5  # at least one non-integer component
    return w


def _t(c: float) -> str:
    """``+ c`` or ``- |c|``: a term of a MAPLE sum."""
    return f"+ {c}" if c >= 0 else f"- {-c}"


def _path(rng) -> tuple[str, float, float]:
    """A MAPLE trajectory file's text, T0 and dt."""
    T0 = float(rng.choice([0.0, 0.3]))
    dt = float(rng.choice([0.01, 0.02]))
    x0, y0, z0 = _num(rng, -1.5, 1.5), _num(rng, -1.5, 1.5), _num(rng, 55.8, 56.8)
    lines = []
    shape = rng.choice(["line", "parabola", "arc"])
    if shape == "arc":
        r, w, c = _num(rng, 0.5, 3), _num(rng, 1, 7, 1), _num(rng, -3, 3)
        lines += [f"x:={x0} + {r}*sin({w}*T {_t(c)}):", f"y:={y0} + {r}*cos({w}*T {_t(c)}):"]
    elif shape == "parabola":
        lines += [f"x:={x0} {_t(_num(rng, -3, 3))}*T {_t(_num(rng, -3, 3))}*T^2:",
                  f"y:={y0} {_t(_num(rng, -3, 3))}*T:"]
    else:
        lines += [f"x:={x0} {_t(_num(rng, -4, 4))}*T:", f"y:={y0} {_t(_num(rng, -4, 4))}*T:"]
    lines.append(f"z:={z0} {_t(_num(rng, -1, 1))}*T:")
    lines.append(f"p:=({_num(rng, -180, 180, 1)} {_t(_num(rng, -40, 40, 1))}*T)*Pi/180:")
    lines.append(f"t:=({_num(rng, 0, 12, 1)} {_t(_num(rng, -5, 5, 1))}*T)*Pi/180:")
    return "\n".join(lines) + "\n", T0, dt


@dataclass
class Case:
    name: str
    criterion: str
    wrench: dict
    det_min: float
    frac: float  # accuracy / typical size of the criterion
    pose: dict | None = None
    path: str | None = None
    T: tuple = ()
    dt: float = 0.0


def draw(kind: str, i: int) -> Case:
    rng = np.random.default_rng([SEED, 0 if kind == "pose" else 1, i])
    traj = kind == "path"
    crit = _criterion(rng, traj)
    wrench = _wrench(rng)
    det_min = float(rng.choice([1e9, 1e10, 3e10]))
    frac = float(rng.choice([1e-3, 1e-2, 1e-1] if traj else [1e-4, 1e-3, 1e-2, 1e-1]))
    case = Case(f"{kind}{i:02d}", crit, wrench, det_min, frac)
    if traj:
        case.path, T0, dt = _path(rng)
        n = int(rng.integers(2, 4))
        case.T, case.dt = (T0, round(T0 + n * dt, 10)), dt
    else:
        case.pose = dict(x=_num(rng, -3, 3), y=_num(rng, -3, 3), z=_num(rng, 55.3, 57.3),
                         psi_deg=_num(rng, -180, 180), theta_deg=_num(rng, 0, 15))
    return case


def _toml_table(name: str, d: dict) -> str:
    return f"[{name}]\n" + "".join(f"{k} = {v!r}\n" for k, v in d.items())


def write_case(case: Case, folder: Path, accuracy: float = 1.0) -> Path:
    (folder / "c.crit").write_text(f"# {case.name}\n{case.criterion}\n")
    text = (f'robot = "{ROBOT.as_posix()}"\ncriterion = "c.crit"\naccuracy = {accuracy!r}\n'
            f"det_min = {case.det_min!r}\nseed = 0\n\n")
    if case.pose is not None:
        text += _toml_table("pose", case.pose)
    else:
        (folder / "path.mpl").write_text(case.path)
        text += (f'[trajectory]\nfile = "path.mpl"\nT = [{case.T[0]!r}, {case.T[1]!r}]\n'
                 f"dt = {case.dt!r}\ndt_min = {case.dt / 4!r}\n")
    text += "\n" + _toml_table("wrench", case.wrench)
    path = folder / "problem.toml"
    path.write_text(text)
    return path


def _typical_size(funcs, T0: float) -> float:
    """The median |criterion| over the feasible φ of a coarse sample (1 if none)."""
    phi = np.linspace(-math.pi, math.pi, 256, endpoint=False)
    with np.errstate(all="ignore"):
        crit, feas = evaluate_points(funcs, phi, np.full(phi.shape, T0))
    vals = np.abs(crit[feas & np.isfinite(crit)])
    if vals.size == 0:
        vals = np.abs(crit[np.isfinite(crit)])
    return float(np.median(vals)) if vals.size else 1.0


# -- running a case --------------------------------------------------------------------


from helpers import bounded  # noqa: E402


def _describe(case: Case, problem=None) -> str:
    out = [f"case {case.name}: criterion {case.criterion!r}", f"wrench {case.wrench}",
           f"det_min {case.det_min:g}"]
    if problem is not None:
        out.append(f"accuracy {problem.accuracy!r}")
    if case.pose is not None:
        out.append(f"pose {case.pose}")
    else:
        out.append(f"T {case.T} dt {case.dt}\n{case.path}")
    return "; ".join(out)


def run_case(case: Case, folder: Path):
    """Write, load, choose the accuracy, solve: ``(problem, funcs, Result or CriteraError)``
    (``problem`` and ``funcs`` None when the files are refused).  Every warning raised on
    the way (loading included) fails the case."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problem = funcs = None
        try:
            problem = load_problem(write_case(case, folder))
            funcs = ProblemFunctions(problem)
            T0 = case.T[0] if case.T else 0.0
            accuracy = float(f"{case.frac * max(_typical_size(funcs, T0), 1e-6):.3g}")
            # the accuracy in the file, as a user writes it
            problem = load_problem(write_case(case, folder, accuracy))
            funcs = ProblemFunctions(problem)
            with bounded(BOUND_S):
                result = solve(problem, time_limit=TIME_LIMIT_S if case.path else None)
        except CriteraError as exc:  # an input error (the criterion simplifies to 1/0 ...)
            result = exc
    leaked = [f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in caught]
    assert not leaked, f"{_describe(case, problem)}\nwarnings escaped:\n" + "\n".join(leaked)
    return problem, funcs, result


def check_exit_path(case, problem, result) -> None:
    """A Result whose status, exit code, reason and JSON agree, or a CriteraError."""
    if isinstance(result, CriteraError):
        assert "Traceback" not in str(result)
        assert str(result).strip(), f"{_describe(case, problem)}: CriteraError without a message"
        assert getattr(result, "exit_code", 2) == 2
        return
    from rich.console import Console

    from critera.report.summary import print_pose_result, print_trajectory_result

    assert result.kind == problem.kind
    assert result.status in ("ok", "partial", "infeasible"), result.status
    assert result.exit_code == (0 if result.status == "ok" else 1)
    assert not result.interrupted
    if result.stopped is not None:  # the time limit of a trajectory
        assert result.kind == "trajectory" and "time-limit" in result.stopped, result.stopped
        assert result.status == "partial" and result.exit_code == 1
    if result.status == "ok":
        assert result.reason is None, result.reason
    else:
        assert isinstance(result.reason, str) and result.reason.strip()
    data = json.loads(json.dumps(result.to_json(), allow_nan=False))
    assert data["status"] == result.status and data["kind"] == result.kind
    con = Console(file=io.StringIO(), width=160)
    if result.kind == "pose":
        a = result.pose
        if result.status == "ok":
            assert a is not None and a.phi is not None and a.lower_bound is not None
        elif result.status == "infeasible":
            assert a is None or a.phi is None
        print_pose_result(con, result)
    else:
        steps = result.steps
        n_failed = sum(s.status != "ok" for s in steps)
        expect = "ok" if n_failed == 0 else ("infeasible" if n_failed == len(steps) else "partial")
        assert result.status == (expect if result.stopped is None else "partial"), (
            result.status, expect)
        print_trajectory_result(con, result, "optimal")
    assert con.file.getvalue().strip()


# -- independent recomputation with mpmath -----------------------------------------------


class MpReference:
    """Feasibility and criterion at one pose, recomputed with mpmath at MP_DPS digits.

    Independent of critera's compiled code: the leg vectors, M, det M and τ from the
    robot's geometry (``R = Rz(ψ)·Rx(θ)·Rz(φ)``, rows ``(AB_i, CB_i × AB_i)``,
    ``Mᵀσ = W``, ``τ_i = ρ_i σ_i``), the path and the criterion from their sympy
    expressions (``lambdify`` to mpmath).  The inputs are the problem's floats, exactly.
    """

    def __init__(self, problem):
        self.problem = problem
        r = problem.robot
        self.A = [mpmath.matrix([mpmath.mpf(float(v)) for v in row]) for row in r.base]
        self.b = [mpmath.matrix([mpmath.mpf(float(v)) for v in row]) for row in r.platform]
        self.leg_min = [mpmath.mpf(float(v)) for v in r.leg_min]
        self.leg_max = [mpmath.mpf(float(v)) for v in r.leg_max]
        self.det_min = mpmath.mpf(float(problem.det_min))
        with mpmath.workdps(MP_DPS):
            # a constant wrench's components are exact (Fractions or sympy numbers)
            self.W = [mpmath.mpf(sympy.Float(sympy.sympify(problem.wrench.exprs[n]), MP_DPS + 10))
                      for n in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]
        expr = problem.criterion.expr
        self.syms = sorted(expr.free_symbols, key=lambda s: s.name)
        self.crit = sympy.lambdify(self.syms, expr, modules="mpmath")
        self.path = None
        if problem.trajectory is not None:
            self.path = {}
            for k, e in problem.trajectory.exprs.items():
                Ts = [s for s in e.free_symbols if s.name == "T"] or [sympy.Symbol("T")]
                self.path[k] = sympy.lambdify(Ts[:1], e, modules="mpmath")

    def __call__(self, phi: float, T: float = 0.0):
        """``(feasible, criterion)``; the criterion is None where it is undefined."""
        with mpmath.workdps(MP_DPS):
            phi_m, T_m = mpmath.mpf(float(phi)), mpmath.mpf(float(T))
            if self.path is None:
                pp = self.problem.pose
                pose = {k: mpmath.mpf(float(getattr(pp, k))) for k in ("x", "y", "z", "psi", "theta")}
            else:
                pose = {k: mpmath.mpf(f(T_m)) for k, f in self.path.items()}
            cp, sp = mpmath.cos(pose["psi"]), mpmath.sin(pose["psi"])
            ct, st = mpmath.cos(pose["theta"]), mpmath.sin(pose["theta"])
            cf, sf = mpmath.cos(phi_m), mpmath.sin(phi_m)
            R = (mpmath.matrix([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
                 * mpmath.matrix([[1, 0, 0], [0, ct, -st], [0, st, ct]])
                 * mpmath.matrix([[cf, -sf, 0], [sf, cf, 0], [0, 0, 1]]))
            C = mpmath.matrix([pose["x"], pose["y"], pose["z"]])
            M = mpmath.matrix(6, 6)
            rho = []
            for i in range(6):
                CB = R * self.b[i]
                AB = C + CB - self.A[i]
                rho.append(mpmath.sqrt(AB[0] ** 2 + AB[1] ** 2 + AB[2] ** 2))
                cross = (CB[1] * AB[2] - CB[2] * AB[1], CB[2] * AB[0] - CB[0] * AB[2],
                         CB[0] * AB[1] - CB[1] * AB[0])
                for j in range(3):
                    M[i, j], M[i, 3 + j] = AB[j], cross[j]
            det = mpmath.det(M)
            feasible = (all(lo <= r <= hi for r, lo, hi in zip(rho, self.leg_min, self.leg_max))
                        and abs(det) >= self.det_min)
            env = {"det": det, "phi": phi_m, "T": T_m, **pose}
            env.update(zip(("Fx", "Fy", "Fz", "Mx", "My", "Mz"), self.W))
            if det != 0:
                sigma = mpmath.lu_solve(M.T, mpmath.matrix(self.W))
                for i in range(6):
                    env[f"tau{i + 1}"] = rho[i] * sigma[i]
            for i in range(6):
                env[f"rho{i + 1}"] = rho[i]
            try:
                value = self.crit(*(env[s.name] for s in self.syms))
            except (ValueError, ZeroDivisionError, KeyError):
                value = None
            if value is not None:
                if isinstance(value, mpmath.mpc):
                    value = mpmath.mpf(value.real) if value.imag == 0 else None
                elif not isinstance(value, mpmath.mpf):
                    value = mpmath.mpf(value)
            if value is not None and not mpmath.isfinite(value):
                value = None
            return feasible and value is not None, value


def _tiny(v) -> mpmath.mpf:
    """What mpmath's own rounding may be off by (MP_DPS digits)."""
    return mpmath.mpf(10) ** (15 - MP_DPS) * max(1, abs(v))


def _mp_confirms(ref, phi, T, lb=None, ub=None) -> tuple[bool, object]:
    """Whether the pose really is feasible and breaks ``lb ≤ C`` or ``C ≤ ub``
    (mpmath); ``(confirmed, value)``."""
    feasible, v = ref(phi, T)
    if not feasible:
        return False, v
    if ub is not None and v > ub + _tiny(v):
        return True, v
    if lb is not None and v < lb - _tiny(v):
        return True, v
    return False, v


def _mp_check(ref, where: str, phi, T, lb, ub, float_value) -> None:
    """At one pose proved feasible: LB ≤ C ≤ UB in mpmath; float criterion near it."""
    feasible, v = ref(phi, T)
    assert feasible, (f"{where}: phi = {phi!r}, T = {T!r} is certified feasible but mpmath finds "
                      f"it infeasible or the criterion undefined ({v})")
    if ub is not None:
        assert v <= ub + _tiny(v), (f"{where}: criterion {mpmath.nstr(v, 20)} (mpmath, {MP_DPS} "
                                    f"digits) > UB {ub!r} at phi = {phi!r}, T = {T!r}")
    if lb is not None:
        assert lb <= v + _tiny(v), (f"{where}: LB {lb!r} > criterion {mpmath.nstr(v, 20)} (mpmath) "
                                    f"at phi = {phi!r}, T = {T!r}")
    # a check of the reference itself (its kinematics agree with critera's point code)
    err = abs(float(v) - float_value)
    assert err <= MP_AGREE * max(1.0, abs(float(v))), (
        f"{where}: point criterion {float_value!r} and mpmath {mpmath.nstr(v, 20)} differ by "
        f"{err:.3g} at phi = {phi!r}, T = {T!r}")


# -- checks of pose answers -------------------------------------------------------------


#: the φ domain of the solver: [−π, π] widened by an ulp (critera.solver.initial)
PHI_LO, PHI_HI = np.nextafter(-math.pi, -math.inf), np.nextafter(math.pi, math.inf)


def _tol(v: float) -> float:
    return TOL_REL * max(1.0, abs(v))


def _circle(n: int) -> np.ndarray:
    return np.concatenate([np.linspace(-math.pi, math.pi, n, endpoint=False), [PHI_LO, PHI_HI]])


def _near(points, w: float) -> np.ndarray:
    """φ at distances 2w, 10w, … and 1e-3 … 1e-13 on both sides of ``points``, in the domain."""
    d = np.concatenate([w * np.array([2.0, 10.0, 100.0]) if w > 0 else [], 10.0 ** -np.arange(3, 14)])
    out = (np.asarray(points, float)[:, None] + np.concatenate([d, -d])[None, :]).ravel()
    return out[(out >= PHI_LO) & (out <= PHI_HI)]


def _feasibility_edge(funcs, a: float, b: float, T: float) -> float:
    """A point within 1e-15 of a feasibility boundary between φ = a (feasible) and b (not)."""
    for _ in range(60):
        m = 0.5 * (a + b)
        _, f = _at(funcs, [m], T)
        a, b = (m, b) if f[0] else (a, m)
        if abs(b - a) < 1e-15:
            break
    return 0.5 * (a + b)


def _at(funcs, phi, T=0.0):
    with np.errstate(all="ignore"):
        return evaluate_points(funcs, np.asarray(phi, float), np.full(np.shape(phi), float(T)))


def check_pose_range(ref, funcs, a, where: str) -> None:
    """Every φ of the certified range: feasible, LB ≤ criterion ≤ UB (suspects confirmed
    with mpmath), and at phi and the ends in mpmath."""
    lo, hi = (float(v) for v in a.phi_range)
    assert math.isfinite(lo) and math.isfinite(hi) and lo <= a.phi <= hi, (where, a)
    phi = np.concatenate([[lo, hi, a.phi], np.linspace(lo, hi, 2001)])
    crit, feas = _at(funcs, phi)
    ub = float(a.upper_bound)
    lb = None if a.lower_bound is None else float(a.lower_bound)
    suspects = ~feas | ~(crit <= ub + _tol(ub))
    if lb is not None:
        suspects |= ~(crit >= lb - _tol(lb))
    for j in np.flatnonzero(suspects)[:20]:
        feasible, v = ref(phi[j], 0.0)
        assert feasible, (f"{where}: phi = {phi[j]!r} of the certified range [{lo!r}, {hi!r}] is "
                          f"infeasible (mpmath confirms): {funcs.evaluate(float(phi[j]))}")
        assert v <= ub + _tiny(v), (f"{where}: the criterion exceeds UB {ub!r} in the certified "
                                    f"range: {mpmath.nstr(v, 17)} (mpmath) at phi = {phi[j]!r}")
        assert lb is None or v >= lb - _tiny(v), (
            f"{where}: LB {lb!r} is above the criterion inside the certified range "
            f"[{lo!r}, {hi!r}]: {mpmath.nstr(v, 17)} (mpmath; {crit[j]!r} in floats) at "
            f"phi = {phi[j]!r}")
    for j in range(3):
        _mp_check(ref, where, phi[j], 0.0, lb, ub, float(crit[j]))


def check_pose_lower_bound(ref, funcs, a, lb: float, where: str) -> None:
    """LB ≤ the criterion at every feasible φ of a dense sample of the circle (refined
    around the lowest minima, and near the reported slivers and the domain's ends),
    outside the dropped slivers; suspects confirmed with mpmath."""
    lb = float(lb)
    w = float(a.dropped_width)
    near = [float(v) for v in (a.dropped_near or {}).values()]
    grid = _circle(N_CIRCLE)
    h = 2 * math.pi / N_CIRCLE
    crit, feas = _at(funcs, grid)
    assert feas.any(), f"{where}: status ok but no sampled φ is feasible"
    val = np.where(feas, crit, np.inf)
    left, right = np.roll(val, 1), np.roll(val, -1)
    minima = np.flatnonzero(feas & (val <= left) & (val <= right))
    minima = minima[np.argsort(val[minima])[:8]]
    extra = (grid[minima, None] + np.linspace(-2 * h, 2 * h, 201)[None, :]).ravel()
    extra = np.concatenate([extra[(extra >= PHI_LO) & (extra <= PHI_HI)],
                            _near(near + [PHI_LO, PHI_HI], w)])
    c2, f2 = _at(funcs, extra)
    phis = np.concatenate([grid, extra])
    crit, feas = np.concatenate([crit, c2]), np.concatenate([feas, f2])
    suspects = np.flatnonzero(feas & ~(crit >= lb - _tol(lb)))

    def in_sliver(p):
        if w <= 0:
            return False
        if any(abs(math.remainder(p - s, 2 * math.pi)) <= w + 1e-12 for s in near):
            return True
        for q in (p - h, p + h, p - 2 * w, p + 2 * w):  # a feasibility boundary within w of p?
            if not _at(funcs, [q])[1][0] and abs(_feasibility_edge(funcs, p, q, 0.0) - p) <= w:
                return True
        return False

    confirmed = []
    for j in suspects[np.argsort(crit[suspects])]:
        if in_sliver(float(phis[j])):
            continue
        yes, v = _mp_confirms(ref, phis[j], 0.0, lb=lb)
        if yes:
            confirmed.append((j, v))
        if len(confirmed) >= 3:
            break
    if confirmed:
        j, v = confirmed[0]
        raise AssertionError(
            f"{where}: LB {lb!r} is above the criterion at feasible φ outside the dropped slivers "
            f"(dropped_width {w:.3g}, near {a.dropped_near}): {mpmath.nstr(v, 17)} (mpmath; "
            f"{crit[j]!r} in floats) at phi = {phis[j]!r}; {len(suspects)} sampled φ below LB "
            f"(UB {a.upper_bound!r}, phi {a.phi!r})")
    order = np.argsort(np.where(feas, crit, np.inf))
    j = next((int(k) for k in order[:50] if feas[k] and not in_sliver(float(phis[k]))), None)
    if j is not None and ref(phis[j], 0.0)[0]:  # the lowest sample, in mpmath
        _mp_check(ref, where, phis[j], 0.0, lb, None, float(crit[j]))


def check_pose(case, problem, funcs, result) -> str:
    where = _describe(case, problem)
    a = result.pose
    ref = MpReference(problem)
    if result.status == "infeasible":
        grid = _circle(N_CIRCLE)
        _, feas = _at(funcs, grid)
        solid = np.flatnonzero(feas & np.roll(feas, 1) & np.roll(feas, -1))
        for j in solid[:5]:
            assert not ref(grid[j], 0.0)[0], (
                f"{where}: status infeasible ({result.reason}), yet phi = {grid[j]!r} is feasible "
                f"(with its neighbours; mpmath confirms)")
        return "infeasible"
    if a is None or a.phi_range is None:
        return result.status
    assert a.lower_bound is None or a.lower_bound <= a.upper_bound, (where, a)
    check_pose_range(ref, funcs, a, where)
    if result.status == "ok":
        assert a.upper_bound - a.lower_bound <= problem.accuracy, (where, a)
    if a.lower_bound is not None:
        check_pose_lower_bound(ref, funcs, a, a.lower_bound, where)
    outside = getattr(a, "lower_bound_outside_slivers", None)
    if outside is not None:
        check_pose_lower_bound(ref, funcs, a, outside, where + " (lower_bound_outside_slivers)")
    return result.status


# -- checks of trajectory steps -----------------------------------------------------------


def _grid(funcs, phis, Ts):
    """crit, feas of shape (len(phis), len(Ts))."""
    P, TT = np.meshgrid(phis, Ts, indexing="ij")
    with np.errstate(all="ignore"):
        crit, feas = evaluate_points(funcs, P.ravel(), TT.ravel())
    return crit.reshape(P.shape), feas.reshape(P.shape)


def _times(t0, t1, n):
    T = np.linspace(t0, t1, n)
    T[0], T[-1] = t0, t1
    return T


def _step(s) -> str:
    return f"step [{s.t0!r}, {s.t1!r}]"


def check_step_ranges(ref, where, funcs, s, eps) -> None:
    """The nested certified ranges of an ok step over a T×φ grid (suspects by mpmath)."""
    lo, hi = s.phi_range
    lb, ub = float(s.lower_bound), float(s.upper_bound)
    T = _times(s.t0, s.t1, N_T)
    ranges = [("phi_range", s.phi_range, ub)]
    if s.optimal_range is not None:
        ol, oh = s.optimal_range
        assert ol <= lo and hi <= oh, f"{where}: {_step(s)}: phi_range not inside optimal_range: {s}"
        ranges.append(("optimal_range", s.optimal_range, lb + eps))
    if s.feasible_range is not None:
        fl, fh = s.feasible_range
        inner = s.optimal_range or s.phi_range
        assert fl <= inner[0] and inner[1] <= fh, f"{where}: {_step(s)}: ranges not nested: {s}"
        ranges.append(("feasible_range", s.feasible_range, float(s.feasible_upper)))
    for name, (a, b), bound in ranges:
        phis = np.linspace(float(a), float(b), 21)
        crit, feas = _grid(funcs, phis, T)
        bad = np.argwhere(~feas | ~(crit <= bound + _tol(bound)))
        for i, k in bad[:10]:
            feasible, v = ref(phis[i], T[k])
            assert feasible, (f"{where}: {_step(s)}: phi = {phis[i]!r} of {name} [{a!r}, {b!r}] is "
                              f"infeasible at T = {T[k]!r} (mpmath confirms): "
                              f"{funcs.evaluate(float(phis[i]), float(T[k]))}")
            assert v <= bound + _tiny(v), (
                f"{where}: {_step(s)}: criterion {mpmath.nstr(v, 17)} (mpmath) > {bound!r} (the "
                f"bound of {name} [{a!r}, {b!r}]) at phi = {phis[i]!r}, T = {T[k]!r}")


def _worst(funcs, phis, T):
    crit, feas = _grid(funcs, phis, T)
    w = np.where(feas.all(axis=1), crit.max(axis=1), np.inf)
    w[np.isnan(w)] = np.inf
    return w, crit.argmax(axis=1)


def check_step_lower_bound(ref, where, funcs, s) -> None:
    """LB ≤ the worst criterion over the step of every constant φ feasible on it."""
    lb = float(s.lower_bound)
    tol = _tol(lb)
    T = _times(s.t0, s.t1, N_T_LB)
    # the circle, and the step's own certified ranges (which may reach past ±π: a constant φ
    # certified feasible on the whole step is one the lower bound must cover too)
    own = [np.linspace(float(r[0]), float(r[1]), 21)
           for r in (s.phi_range, s.optimal_range, s.feasible_range) if r is not None]
    grid = np.concatenate([_circle(N_PHI_STEP), [s.phi], *own])
    w, _ = _worst(funcs, grid, T)
    h = 2 * math.pi / N_PHI_STEP
    order = np.argsort(w)[:4]
    extra = (grid[order, None] + np.linspace(-2 * h, 2 * h, 101)[None, :]).ravel()
    extra = extra[(extra >= PHI_LO) & (extra <= PHI_HI)]
    phis = np.concatenate([grid, extra])
    w = np.concatenate([w, _worst(funcs, extra, T)[0]])
    suspects = np.flatnonzero(~(w >= lb - tol))
    if not suspects.size:
        return
    # T-sampling underestimates the worst value: re-check with dense T, then in mpmath at
    # the worst sampled T
    Td = _times(s.t0, s.t1, 401)
    wd, kd = _worst(funcs, phis[suspects], Td)
    for j in np.argsort(wd)[:5]:
        if wd[j] >= lb - tol:
            break
        p, t = phis[suspects[j]], Td[kd[j]]
        feasible, v = ref(p, t)
        if feasible and v < lb - _tiny(v):
            raise AssertionError(
                f"{where}: {_step(s)}: LB {lb!r} is above the worst criterion {wd[j]!r} of the "
                f"constant phi = {p!r} (feasible at 401 T of the step; at its worst T = {t!r} "
                f"{mpmath.nstr(v, 17)} in mpmath); dropped_width {s.dropped_width:.3g}, dropped_by "
                f"{s.dropped_by}; UB {s.upper_bound!r}, phi {s.phi!r}")


def check_smooth_step(ref, where, funcs, s, law, eps, smooth=None, k=None,
                      failures=()) -> None:
    """The smooth law's φ of an ok step: in the certified range it names, C ≤ its bound.
    The default law (slack; minimax likewise) certifies its own constant φ within its
    budget: a step it leaves without φ is one of its failures, named."""
    assert law.t0 == s.t0 and law.t1 == s.t1, (where, law, s)
    own = smooth is not None and smooth.method in ("slack", "minimax")
    if law.phi is None:
        assert own and k in {f.step for f in failures}, (where, law, s, failures)
        return
    assert law.lo <= law.phi <= law.hi, (where, law)
    if law.range == "optimal":
        assert s.optimal_range is not None and law.bound <= s.lower_bound + eps + _tol(law.bound)
        assert s.optimal_range[0] <= law.lo and law.hi <= s.optimal_range[1], (where, law, s)
    elif own:
        # a φ certified on its own by the law (a constant-φ bound within its budget);
        # the point and mpmath checks below hold it to that bound
        assert law.range == "feasible" and law.bound is not None, (where, law)
        if smooth.budget is not None:
            assert law.bound <= smooth.budget * (1 + 1e-12), (where, law, smooth.budget)
    else:
        assert law.range == "feasible" and s.feasible_range is not None, (where, law, s)
        assert law.bound <= s.feasible_upper + _tol(law.bound), (where, law, s)
        assert s.feasible_range[0] <= law.lo and law.hi <= s.feasible_range[1], (where, law, s)
    T = _times(s.t0, s.t1, N_T)
    crit, feas = _grid(funcs, np.array([law.phi]), T)
    for k in np.flatnonzero(~feas[0] | ~(crit[0] <= law.bound + _tol(law.bound)))[:5]:
        feasible, v = ref(law.phi, T[k])
        assert feasible and v <= law.bound + _tiny(v), (
            f"{where}: {_step(s)}: the smooth law's phi = {law.phi!r} ({law.range} range, bound "
            f"{law.bound!r}) has criterion {v} (mpmath; feasible: {feasible}) at T = {T[k]!r}")


_CLAIMS = ("for every constant φ", "no constant φ keeps every leg")
_AT_T = re.compile(r"for every φ at T = ([-+0-9.e]+)|no φ keeps every leg within its limits at "
                   r"T = ([-+0-9.e]+)")


def _margins(funcs, phi, T) -> str:
    """How feasible a constant φ is over the times T: the smallest |det M|, the legs' range."""
    ctx = funcs.point_context(np.full(T.shape, float(phi)), T)
    return (f"min |det M| {np.abs(ctx.det).min():.4g} (det_min {funcs.problem.det_min:g}), "
            f"legs in [{ctx.rho.min():.6g}, {ctx.rho.max():.6g}]")


def check_failed_step(ref, where, funcs, s) -> None:
    """A failure reason that claims a proof is not refuted by sampling."""
    grid = _circle(N_PHI_STEP)
    if any(c in s.reason for c in _CLAIMS):
        w, _ = _worst(funcs, grid, _times(s.t0, s.t1, 9))
        cand = np.flatnonzero(np.isfinite(w))
        cand = cand[np.linspace(0, cand.size - 1, min(cand.size, 40)).astype(int)] if cand.size else cand
        if cand.size:
            Td = _times(s.t0, s.t1, 401)
            wd, _ = _worst(funcs, grid[cand], Td)
            real = cand[np.isfinite(wd)]
            if real.size:
                p = grid[real[len(real) // 2]]
                assert not all(ref(p, t)[0] for t in Td[::40]), (
                    f"{where}: failed {_step(s)} says {s.reason!r}, yet the constant phi = {p!r} "
                    f"is feasible at 401 T of the step (11 of them in mpmath; "
                    f"{_margins(funcs, p, Td)}); {real.size} of {grid.size} sampled φ are")
    m = _AT_T.search(s.reason)
    if m:
        t = float(m.group(1) or m.group(2))
        dT = 1e-6 * max(1.0, abs(t))
        w, _ = _worst(funcs, grid, np.array([t - dT, t, t + dT]))
        real = np.flatnonzero(np.isfinite(w))
        assert not real.size or not ref(grid[real[0]], t)[0], (
            f"{where}: failed {_step(s)} says {s.reason!r}, yet phi = {grid[real[0]]!r} is "
            f"feasible at T = {t!r} (± {dT:.1g}; mpmath confirms)")


def check_trajectory(case, problem, funcs, result) -> str:
    where = _describe(case, problem)
    steps = result.steps
    eps = float(problem.accuracy)
    tr = problem.trajectory
    check_tiling(steps, tr.T0, tr.T1)
    # the shared first pass (float points, a coarse tolerance); then denser, with mpmath
    check_certified_steps(funcs, steps, n_T=N_T, tol_rel=COARSE_TOL_REL)
    ref = MpReference(problem)
    n_mp = 0
    if result.smooth is not None:
        assert len(result.smooth.steps) == len(steps)
    for k, s in enumerate(steps):
        if s.status != "ok":
            check_failed_step(ref, where, funcs, s)
            continue
        assert s.upper_bound - s.lower_bound <= eps, (where, s)
        check_step_ranges(ref, where, funcs, s, eps)
        check_step_lower_bound(ref, where, funcs, s)
        if result.smooth is not None:
            check_smooth_step(ref, where, funcs, s, result.smooth.steps[k], eps, result.smooth,
                              k, result.law_failures)
        if n_mp < 4:
            n_mp += 1
            for T in (s.t0, 0.5 * (s.t0 + s.t1), s.t1):
                v = float(funcs.criterion_point(funcs.point_context(s.phi, T))[0])
                _mp_check(ref, f"{where}: {_step(s)}", s.phi, T, None, s.upper_bound, v)
    return result.status


# -- the tests -----------------------------------------------------------------------------


def _params(kind, n):
    out = []
    for i in range(n):
        name = f"{kind}{i:02d}"
        marks = [pytest.mark.xfail(reason=KNOWN[name], strict=True)] if name in KNOWN else []
        out.append(pytest.param(kind, i, id=name, marks=marks))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind,i", _params("pose", N_POSES) + _params("path", N_PATHS))
def test_random_problem(kind, i, tmp_path):
    case = draw(kind, i)
    problem, funcs, result = run_case(case, tmp_path)
    check_exit_path(case, problem, result)
    if isinstance(result, CriteraError):
        return
    with np.errstate(all="ignore"):  # the checks sample undefined poses too
        if kind == "pose":
            check_pose(case, problem, funcs, result)
        else:
            check_trajectory(case, problem, funcs, result)


def test_the_draws_cover_the_dsl():
    """The cases use every operation of the DSL, raw forms, moments and non-integer loads."""
    cases = [draw("pose", i) for i in range(N_POSES)] + [draw("path", i) for i in range(N_PATHS)]
    text = " ".join(c.criterion for c in cases)
    for op in ("+", "-", "*", "/", "^", "abs(", "sqrt(", "exp(", "log(", "sin(", "cos(", "tan(",
               "atan(", "Max(", "Min(", "tau", "rho", "det", "phi", "T"):
        assert op in text, op
    assert any(re.search(r"(?<!abs\()\b(log|sqrt)\((?!abs)", c.criterion) for c in cases)
    assert all(any(not float(v).is_integer() for v in c.wrench.values()) for c in cases)
    assert any("Mx" in c.wrench for c in cases)
    assert len({c.criterion for c in cases}) >= 0.9 * len(cases)



# -- the checks themselves catch wrong certificates -----------------------------------------

FIXED_POSE = Case("fixed-pose", "Max(abs(tau1), abs(tau3), abs(tau5))/1000 + (rho2 - 57)^2",
                  {"Fx": 100.5, "Fy": -20.25, "Fz": 900.75}, 1e9, 1e-3,
                  pose=dict(x=0.5, y=-1.0, z=56.3, psi_deg=20.0, theta_deg=5.0))
FIXED_PATH = Case("fixed-path", "Max(abs(tau1), abs(tau3), abs(tau5))/1000 + (rho2 - 57)^2",
                  {"Fx": 100.5, "Fy": -20.25, "Fz": 900.75}, 1e9, 1e-2,
                  path=("x:=0.5 + 2*sin(3*T):\ny:=-1 + 2*cos(3*T):\nz:=56.3 - 0.5*T:\n"
                        "p:=(20 + 10*T)*Pi/180:\nt:=(5 - 2*T)*Pi/180:\n"),
                  T=(0.0, 0.03), dt=0.01)


def _raises(check, *args):
    with pytest.raises(AssertionError), np.errstate(all="ignore"):
        check(*args)


def test_the_pose_checks_catch_wrong_certificates(tmp_path):
    from dataclasses import replace

    problem, funcs, result = run_case(FIXED_POSE, tmp_path)
    assert result.status == "ok"
    with np.errstate(all="ignore"):
        check_pose(FIXED_POSE, problem, funcs, result)  # the honest answer passes
    a = result.pose
    eps = problem.accuracy

    def wrong(**changes):
        return replace(result, pose=replace(a, **changes))

    # UB below the criterion at phi
    _raises(check_pose, FIXED_POSE, problem, funcs, wrong(upper_bound=a.value - 1e-6,
                                                          lower_bound=a.value - 1e-6 - eps / 2))
    # a range with infeasible φ
    _raises(check_pose, FIXED_POSE, problem, funcs, wrong(phi_range=(-math.pi, math.pi)))
    # a φ that is feasible and bracketed honestly but not optimal: LB above the minimum
    phi = np.linspace(-math.pi, math.pi, 3600, endpoint=False)
    crit, feas = _at(funcs, phi)
    far = np.flatnonzero(feas & (crit > a.upper_bound + 2 * eps))
    p = float(phi[far[0]])
    c = float(crit[far[0]])
    _raises(check_pose, FIXED_POSE, problem, funcs,
            wrong(phi=p, phi_range=(p, p), value=c, upper_bound=c * (1 + 1e-12) + 1e-12,
                  lower_bound=c - eps / 2))
    # a claim of infeasibility
    _raises(check_pose, FIXED_POSE, problem, funcs, replace(result, status="infeasible"))


@pytest.mark.slow
def test_the_trajectory_checks_catch_wrong_certificates(tmp_path):
    from dataclasses import replace

    problem, funcs, result = run_case(FIXED_PATH, tmp_path)
    assert result.status == "ok" and len(result.steps) >= 2
    with np.errstate(all="ignore"):
        check_trajectory(FIXED_PATH, problem, funcs, result)  # the honest steps pass
    s = result.steps[1]

    def wrong(**changes):
        steps = list(result.steps)
        steps[1] = replace(s, **changes)
        return replace(result, steps=steps)

    _raises(check_trajectory, FIXED_PATH, problem, funcs,
            wrong(upper_bound=s.value - 1e-6, lower_bound=s.value - 1e-6 - problem.accuracy / 2))
    _raises(check_trajectory, FIXED_PATH, problem, funcs, wrong(lower_bound=s.upper_bound))
    _raises(check_trajectory, FIXED_PATH, problem, funcs,
            wrong(feasible_range=(-math.pi, math.pi)))
    _raises(check_trajectory, FIXED_PATH, problem, funcs,
            wrong(status="failed", phi=None, phi_range=None, lower_bound=None, upper_bound=None,
                  reason=f"T in [{s.t0:g}, {s.t1:g}]: singularity: |det M| < det_min 1e+09 for "
                         "every constant φ with the legs within limits"))
