"""Actuator tables: what the hexapod's controller needs from a φ law.

For a trajectory result and one of its laws (a φ per step):

- at every step boundary ``T`` (the ``t0`` of each step, and the ``t1`` of the last)
  the pose ``x y z ψ θ φ`` — φ being the one of the step that starts at ``T`` (the
  last step's at the end) — and the six leg lengths of the point kinematics there;
- on every step, a **certified** bracket ``[ρ_i min, ρ_i max]`` of each leg length
  over the whole step at the law's φ: the interval kinematics of
  :meth:`critera.evaluation.ProblemFunctions.interval_context` over T-cells that cover
  the step (shared float ends), starting from :data:`CELLS_PER_STEP` equal cells and
  bisected (:func:`critera.postsolve.tight_ranges.tight_bounds`) until each end is
  within :data:`SLACK_FRACTION` of the leg's stroke ``leg_max − leg_min`` of the range
  sampled at the cells' middles; the least lower bound and the largest upper bound
  over the cells.  On a step certified feasible at the law's φ (the step ``ok``, the φ in
  one of its certified ranges), the bracket is then intersected with
  ``[leg_min, leg_max]`` (narrowed by the tolerance margins of a robot with a
  ``[tolerance]``), which the step's certificate proves.  Every leg length of
  the step lies in its bracket, rounding included.  The φ is taken as a tiny interval
  (a few ulps wide) around the law's value, so the bracket (before the intersection)
  also holds for the value read back from the degrees of the CSV.

When T is time in seconds (``[trajectory] time = "feed"`` or ``"seconds"``), the leg
speeds too, in length units per second:

- **sampled** (``rho1_speed_sampled_<unit>_per_s`` … of the boundary table): on each boundary row
  but the last, ``(ρ_{j+1} − ρ_j) / (T_{j+1} − T_j)`` between it and the next row —
  the speed of each leg when the controller goes linearly from row to row (a leg
  program's blocks), from the point kinematics at the two rows (the φ change between
  the rows included);
- **certified** (``rho1_speed_bound_certified_<unit>_per_s`` … of the per-step table): a bound on
  ``|dρ_i/dt|`` over the whole step at its φ (:mod:`critera.postsolve.leg_speeds`):
  ``l_i·l_i'/ρ_i`` enclosed over T-cells bisected until within 1% of the simple bound
  ``|p'| + |ω|·|b_i|`` of the sampled speeds, and at most that simple bound.  Empty
  where the path has no derivative enclosures.  It does not include the φ motion of the
  controller between steps (``|φ'|·|b_i|`` more, at most the law's rate times ``|b_i|``).

Failed steps (and boundaries starting one) have no φ: nan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from critera.postsolve.leg_speeds import leg_speed_bounds

#: equal T-cells per step the bisection of the certified brackets starts from
CELLS_PER_STEP = 8
#: the slack the brackets are bisected down to, at each end: this fraction of the stroke
#: ``leg_max − leg_min`` of the leg, beyond the sampled range
SLACK_FRACTION = 1e-3
#: half-width, in ulps of φ, of the φ-interval of the brackets
_PHI_ULPS = 8
#: steps whose brackets are bisected together (one batch of cells at the start: a path
#: this long or shorter is bisected as one; the memory is one block's)
BRACKET_STEPS = 8_192


@dataclass
class ActuatorTable:
    """Leg lengths along a law.  Boundaries: ``T``, ``step`` (the step whose φ is used),
    ``pose`` (x y z psi theta, radians), ``phi`` and ``rho`` (K + 1 rows, K + 1 × 6).
    Steps: ``t0``, ``t1``, ``step_phi``, ``ok`` and the certified ``rho_min``,
    ``rho_max`` (K × 6).  nan where the step failed."""

    law: str
    T: np.ndarray
    step: np.ndarray
    pose: dict
    phi: np.ndarray
    rho: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    step_phi: np.ndarray
    ok: np.ndarray
    rho_min: np.ndarray
    rho_max: np.ndarray
    #: "s" when T is time in seconds (then the speeds below exist), else None
    time_unit: str | None = None
    #: sampled leg speeds from each boundary row to the next (K + 1 × 6, last row nan)
    speed: np.ndarray | None = None
    #: certified bounds of |dρ/dt| over each step at its φ (K × 6; nan: none)
    speed_bound: np.ndarray | None = None

    def speed_columns(self, length_unit: str | None = None) -> tuple[tuple, tuple]:
        """The columns the two CSVs add for the speeds (``((), ())`` without seconds):
        ``rho1_speed_sampled_<unit>_per_s`` … on the boundary table and
        ``rho1_speed_bound_certified_<unit>_per_s`` … on the per-step one (``<unit>_``
        left out when the robot states no length unit)."""
        if self.speed is None:
            return (), ()
        u = f"{length_unit}_" if length_unit else ""
        return (tuple(f"rho{i}_speed_sampled_{u}per_s" for i in range(1, 7)),
                tuple(f"rho{i}_speed_bound_certified_{u}per_s" for i in range(1, 7)))

    def with_speeds(self, boundary_rows, step_rows, length_unit: str | None = None, cell=repr):
        """The rows of the two actuator CSVs (each a header then one row per boundary or
        step) with the speed columns appended (unchanged without seconds); ``cell``
        formats a number (empty for nan)."""
        cols_b, cols_s = self.speed_columns(length_unit)
        if not cols_b:
            return boundary_rows, step_rows
        return (_append(boundary_rows, cols_b, self.speed, cell),
                _append(step_rows, cols_s, self.speed_bound, cell))


def _append(rows, columns, values, cell):
    it = iter(rows)
    yield tuple(next(it)) + tuple(columns)
    for i, row in enumerate(it):
        yield list(row) + [cell(v) for v in values[i]]


def boundary_legs(funcs, steps, phi_steps):
    """``(T, step, pose, phi, rho)`` at the K + 1 step boundaries (see the module docstring)."""
    K = len(steps)
    phi_steps = np.asarray(phi_steps, float)
    T = np.array([s.t0 for s in steps] + [steps[-1].t1], float) if K else np.zeros(0)
    step = np.minimum(np.arange(K + 1), K - 1) if K else np.zeros(0, int)
    phi = phi_steps[step] if K else np.zeros(0)
    pose = funcs.partial_pose_point(T) if K else {}
    rho = np.full((T.size, 6), np.nan)
    good = np.isfinite(phi)
    if good.any():
        ctx = funcs.point_context(phi[good], T[good])
        rho[good] = ctx.rho
    return T, step, pose, phi, rho


def leg_length_brackets(funcs, steps, phi_steps, cells: int = CELLS_PER_STEP,
                        fraction: float = SLACK_FRACTION, law_steps=None):
    """Certified ``(rho_min, rho_max)`` (K × 6) of every leg over every step at its φ
    (nan on steps without one): T bisected until each end is within ``fraction`` of the
    leg's stroke of the sampled range (:func:`critera.postsolve.tight_ranges.tight_bounds`),
    then, on a step certified feasible at its φ, intersected with the certified leg
    limits ``[cert_leg_min, cert_leg_max]`` (what its certificate proves): the step ``ok`` with the φ in one of its certified
    ranges, or ``law_steps[k]`` (the smooth law's
    :class:`~critera.postsolve.smooth_law.SmoothStep`, certified at its φ with every
    constraint) holding that φ.  The steps are bisected :data:`BRACKET_STEPS` at a time
    (each step's cells on their own), so the memory is one block's."""
    from critera.intervals.rounding import ulps_around
    from critera.postsolve.tight_ranges import tight_bounds

    K = len(steps)
    phi_steps = np.asarray(phi_steps, float)
    lo_out = np.full((K, 6), np.nan)
    hi_out = np.full((K, 6), np.nan)
    idx = np.flatnonzero(np.isfinite(phi_steps))
    if idx.size == 0:
        return lo_out, hi_out
    phi = phi_steps[idx]
    phi_lo, phi_hi = ulps_around(phi, _PHI_ULPS)
    B = funcs.backend

    def evaluate(k, T_lo, T_hi):
        ictx = funcs.interval_context(B.interval(phi_lo[k].copy(), phi_hi[k].copy()),
                                      B.interval(T_lo.copy(), T_hi.copy()))
        rho = ictx.rho
        return (np.broadcast_to(np.asarray(rho.lo, float), (k.size, 6)),
                np.broadcast_to(np.asarray(rho.hi, float), (k.size, 6)))

    def sample(k, T):
        return funcs.point_context(phi[k], T).rho

    robot = funcs.problem.robot
    leg_min = np.broadcast_to(np.asarray(robot.leg_min, float), (6,))
    leg_max = np.broadcast_to(np.asarray(robot.leg_max, float), (6,))
    tol = fraction * (leg_max - leg_min)
    t0 = np.array([steps[k].t0 for k in idx], float)
    t1 = np.array([steps[k].t1 for k in idx], float)
    lo, hi = np.empty((idx.size, 6)), np.empty((idx.size, 6))
    for a in range(0, idx.size, BRACKET_STEPS):  # a block of steps at a time: bounded memory
        b = min(a + BRACKET_STEPS, idx.size)
        lo[a:b], hi[a:b], _ = tight_bounds(lambda k, T_lo, T_hi, a=a: evaluate(k + a, T_lo, T_hi),
                                           lambda k, T, a=a: sample(k + a, T),
                                           t0[a:b], t1[a:b], tol, cells)
    # a non-finite bound proves nothing: no bracket rather than a wrong one
    bad = ~(np.isfinite(lo) & np.isfinite(hi))
    lo[bad], hi[bad] = -np.inf, np.inf
    if any(c.name == "workspace" for c in funcs.constraints):
        proved = np.array([_proved_feasible(steps[k], phi_steps[k])
                           or _law_proves(None if law_steps is None else law_steps[k],
                                          phi_steps[k]) for k in idx], bool)
        # the certified limits (leg_min / leg_max narrowed by the robot's tolerance
        # margins, themselves without a [tolerance]): what the workspace certificate proves
        c_lo = np.broadcast_to(np.asarray(robot.cert_leg_min, float), (6,))
        c_hi = np.broadcast_to(np.asarray(robot.cert_leg_max, float), (6,))
        lo[proved] = np.maximum(lo[proved], c_lo)
        hi[proved] = np.minimum(hi[proved], c_hi)
    lo_out[idx], hi_out[idx] = lo, hi
    return lo_out, hi_out


def _proved_feasible(step, phi) -> bool:
    """Whether the step's certificate proves every constraint (the leg limits among them)
    on the whole step at ``phi``: the step is ``ok`` and ``phi`` lies in one of its
    certified ranges (``phi_range``, ``optimal_range``, ``feasible_range``, each feasible
    on the whole step), on their branch or, a few ulps inside, 2π away."""
    if step.status != "ok" or not np.isfinite(phi):
        return False
    for r in (step.phi_range, step.optimal_range, step.feasible_range):
        if r is None:
            continue
        lo, hi = float(r[0]), float(r[1])
        if lo <= phi <= hi:
            return True
        d = phi - lo
        d -= 2.0 * np.pi * np.round((d - 0.5 * (hi - lo)) / (2.0 * np.pi))
        margin = 1e-12 * max(1.0, abs(phi))  # the 2π shift is rounded
        if lo + margin <= lo + d <= hi - margin:
            return True
    return False


def _law_proves(law_step, phi) -> bool:
    """Whether a smooth law's step certifies every constraint on the whole step at
    ``phi``: it has a certified range (``optimal``, ``feasible``, ``held``, …) and a
    finite bound, and ``phi`` lies in its ``[lo, hi]``."""
    if law_step is None or law_step.range is None or law_step.phi is None:
        return False
    if law_step.bound is None or not np.isfinite(law_step.bound):
        return False
    lo, hi = law_step.lo, law_step.hi
    return lo is not None and hi is not None and lo <= phi <= hi


def boundary_speeds(T, rho) -> np.ndarray:
    """Sampled leg speeds ``(ρ_{j+1} − ρ_j) / (T_{j+1} − T_j)`` on each row (last: nan)."""
    out = np.full(rho.shape, np.nan)
    if T.size > 1:
        with np.errstate(invalid="ignore"):
            out[:-1] = np.diff(rho, axis=0) / np.diff(T)[:, None]
    return out


def actuator_table(funcs, result, law: str = "optimal", cells: int = CELLS_PER_STEP) -> ActuatorTable:
    """The :class:`ActuatorTable` of a trajectory ``result`` along its law ``law``
    (``"optimal"`` or ``"smooth"``)."""
    from critera.postsolve.smooth_law import law_phi

    if result.kind != "trajectory" or result.steps is None:
        raise ValueError("actuator tables are for trajectory results")
    steps = result.steps
    phi_steps = law_phi(result, law)
    T, step, pose, phi, rho = boundary_legs(funcs, steps, phi_steps)
    smooth = result.smooth if law == "smooth" else None
    rho_min, rho_max = leg_length_brackets(funcs, steps, phi_steps, cells,
                                           law_steps=None if smooth is None else smooth.steps)
    tr = funcs.problem.trajectory
    seconds = tr is not None and tr.in_seconds
    return ActuatorTable(law, T, step, pose, phi, rho,
                         np.array([s.t0 for s in steps], float), np.array([s.t1 for s in steps], float),
                         phi_steps, np.isfinite(phi_steps), rho_min, rho_max,
                         time_unit="s" if seconds else None,
                         speed=boundary_speeds(T, rho) if seconds else None,
                         speed_bound=leg_speed_bounds(funcs, steps, phi_steps) if seconds else None)
