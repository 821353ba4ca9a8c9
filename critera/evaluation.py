"""Evaluating a problem's criterion and constraints, at points and over boxes.

:class:`ProblemFunctions` compiles, once per problem, the criterion, the tool
path (for trajectories) and the wrench, and builds the kinematic contexts the
quantities and constraints read.  It sees the plugins only through the
registry.  Point mode gives float arrays; interval mode gives enclosures that
contain the point values at every (T, φ) of each box.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from critera.compiler import CompileError, compile_expression, compile_form
from critera.errors import CriteraError, warn_input
from critera.intervals.backend import complete_backend
from critera.intervals.piecewise import PiecewiseLinear, table_path  # noqa: F401 (importers)
from critera.intervals.piecewise import TablePath as _TablePath
from critera.intervals.piecewise import TableSlope as _TableSlope
from critera.intervals.rounding import nudge_up
from critera.kinematics import (
    POSE_NAMES,
    WRENCH_NAMES,
    IntervalContext,
    PointContext,
    TimeData,
)
from critera.kinematics.thin_times import ThinTimeCache
from critera.model.problem import problem_registry
from critera.model.tolerance import geometry_box
from critera.plugin.manager import Registry

PATH_NAMES = ("x", "y", "z", "psi", "theta")


class QuantityEnv(Mapping):
    """Lazy mapping name -> quantity value for one context (computed once)."""

    def __init__(self, registry: Registry, ctx, mode: str):
        self._reg, self._ctx, self._mode, self._cache = registry, ctx, mode, {}

    def __getitem__(self, name):
        if name not in self._cache:
            q = self._reg.quantities[name]
            self._cache[name] = q.point(self._ctx) if self._mode == "point" else q.interval(self._ctx)
        return self._cache[name]

    def __iter__(self):
        return iter(self._reg.quantities)

    def __len__(self):
        return len(self._reg.quantities)


@dataclass
class PointEvaluation:
    """Everything ``critera eval`` shows for one pose."""

    T: float
    pose: dict
    wrench: np.ndarray
    rho: np.ndarray
    det: float
    tau: np.ndarray
    criterion: float
    constraints: dict  # name -> (satisfied: bool, explanation: str)
    #: the scale-free singularity measure |det J_n| (docs/conventions.md)
    det_n: float = float("nan")
    #: with tolerances: certified ``(lo, hi)`` of "criterion", "det", "det_n" and "tau"
    #: (arrays (6,)) over every robot within them at every pose within the tracking box
    #: (:meth:`ProblemFunctions.tolerance_ranges`); None without
    ranges: dict | None = None


class ProblemFunctions:
    """Compiled criterion, path and wrench of a problem, and context builders."""

    def __init__(self, problem, registry: Registry | None = None, backend: str | None = None):
        self.problem = problem
        self.registry = problem_registry(problem, registry)
        # complete_backend: every optional operation present (B.wrap, B.prepare_trig_forms …)
        self.backend = complete_backend(
            self.registry.backend(backend or problem.backend))
        funcs = self.registry.function_table()
        self.criterion = compile_form(problem.criterion.form(funcs), funcs)
        if problem.trajectory is not None:
            table = problem.trajectory.table
            if table is not None:  # tabulated (CL data): linear in T between knots
                self.path = {k: _TablePath(PiecewiseLinear(table.T, table.coord(k)))
                             for k in PATH_NAMES}
            else:
                self.path = {k: compile_expression(problem.trajectory.exprs[k], funcs)
                             for k in PATH_NAMES}
        else:
            self.path = None
        self.wrench = [compile_expression(problem.wrench.exprs[k], funcs) for k in WRENCH_NAMES]
        self.constraints = [c for c in self.registry.constraints.values() if c.enabled(problem)]
        self._pose_cache: dict = {}
        self._fixed_pose = None  # a fixed pose's intervals (_fixed_pose_intervals)
        # the mean-value form of τ assumes a wrench that does not depend on φ
        self._mean_value = not any(sym.name == "phi" for e in problem.wrench.exprs.values()
                                   for sym in getattr(e, "free_symbols", ()))
        self._constant_wrench = None
        if problem.wrench.is_constant:
            B = self.backend
            self._constant_wrench = [(float(np.asarray(w.lo)), float(np.asarray(w.hi)))
                                     for w in (c.interval({}, B) for c in self.wrench)]
        self.path_derivatives, self.wrench_derivatives = self._time_derivatives(funcs)
        self._thin_times = ThinTimeCache(self)
        #: the box of robots and poses of the tolerances and tracking error (None: none):
        #: the interval contexts carry it (their ``actual`` enclosures hold over it)
        self.geometry_box = geometry_box(problem.robot)

    def clear_time_cache(self) -> None:
        """Forget what is kept per thin time T across batches (the forms, prepared forms
        and det polynomials of :class:`~critera.kinematics.thin_times.ThinTimeCache`): for a solver that moves on to
        other times, to bound the memory.  What a certificate proves never depends on it
        (what was kept is computed again where needed); the floats of a bound may, by an
        ulp, where the boxes then bounded together differ."""
        self._thin_times.clear()

    def _time_derivatives(self, funcs):
        """d/dT of the tool path and the total d/dT of the wrench along it (φ fixed),
        compiled; ``(None, None)`` for a pose problem, or when the expressions use
        functions without a derivative the compiler knows (then no mean-value
        form in T is used: bounds are looser, still rigorous)."""
        tr = self.problem.trajectory
        if tr is None or not self._mean_value:
            return None, None
        if tr.table is not None:
            return self._table_time_derivatives(funcs)
        import sympy  # here: a pose problem has no time derivatives

        T = next((s for e in tr.exprs.values() for s in e.free_symbols if s.name == "T"),
                 sympy.Symbol("T", real=True))
        try:
            dpath = {k: compile_expression(sympy.diff(tr.exprs[k], T), funcs) for k in PATH_NAMES}
            subs = {}
            for e in self.problem.wrench.exprs.values():
                for sym in getattr(e, "free_symbols", ()):
                    if sym.name in PATH_NAMES:
                        subs[sym] = tr.exprs[sym.name]
                    elif sym.name == "T":
                        subs[sym] = T
            dW = [compile_expression(sympy.diff(sympy.sympify(self.problem.wrench.exprs[k]).xreplace(subs), T), funcs)
                  for k in WRENCH_NAMES]
        except (CompileError, TypeError, ValueError) as exc:
            _note_no_time_derivative(exc)
            return None, None
        return dpath, dW

    def path_slopes(self) -> dict | None:
        """d/dT of the tool path, compiled (as :attr:`path`), whatever the load: the
        table's slopes, or the formulas' derivatives; None for a pose problem or
        formulas whose derivative the compiler cannot build."""
        tr = self.problem.trajectory
        if tr is None:
            return None
        if self.path_derivatives is not None:
            return self.path_derivatives
        if tr.table is not None:
            return table_path(tr.table)[1]
        import sympy

        T = next((s for e in tr.exprs.values() for s in e.free_symbols if s.name == "T"),
                 sympy.Symbol("T", real=True))
        try:
            funcs = self.registry.function_table()
            return {k: compile_expression(sympy.diff(tr.exprs[k], T), funcs) for k in PATH_NAMES}
        except (CompileError, TypeError, ValueError):
            return None

    # -- points ---------------------------------------------------------------
    def partial_pose_point(self, T) -> dict:
        T = np.atleast_1d(np.asarray(T, dtype=float))
        if self.path is None:
            pp = self.problem.pose
            return {k: np.full(T.shape, float(getattr(pp, k))) for k in PATH_NAMES}
        return {k: np.broadcast_to(self.path[k].point({"T": T}), T.shape).astype(float)
                for k in PATH_NAMES}

    def point_context(self, phi, T=None) -> PointContext:
        """Point kinematics at the poses (T, φ) (arrays broadcast together)."""
        if T is None:
            T = self.problem.trajectory.T0 if self.problem.trajectory is not None else 0.0
        phi, T = np.broadcast_arrays(np.atleast_1d(np.asarray(phi, float)),
                                     np.atleast_1d(np.asarray(T, float)))
        pose = self.partial_pose_point(T)
        pose["phi"] = phi
        env = dict(pose, T=T)
        W = np.stack([np.broadcast_to(w.point(env), T.shape).astype(float) for w in self.wrench],
                     axis=-1)
        return PointContext(self.problem.robot, pose, W, T, self.problem.det_min, self.problem)

    def criterion_point(self, ctx: PointContext) -> np.ndarray:
        out = self.criterion.point(QuantityEnv(self.registry, ctx, "point"))
        return np.broadcast_to(np.asarray(out, float), (ctx.n,))

    def feasible_point(self, ctx: PointContext) -> np.ndarray:
        """Every constraint's point check at the poses of ``ctx``; a ``costly`` one runs
        only at the poses the others leave feasible (:meth:`PointContext.rows`)."""
        ok = np.ones(ctx.n, dtype=bool)
        costly = []
        for c in self.constraints:
            if c.costly:
                costly.append(c)
            else:
                ok &= np.asarray(c.point(ctx), dtype=bool)
        for c in costly:
            rows = np.flatnonzero(ok)
            if rows.size == ctx.n:
                ok &= np.asarray(c.point(ctx), dtype=bool)
            elif rows.size:
                ok[rows] = np.broadcast_to(np.asarray(c.point(ctx.rows(rows)), dtype=bool),
                                           (rows.size,))
        return ok

    def evaluate(self, phi: float, T: float | None = None) -> PointEvaluation:
        ctx = self.point_context(phi, T)
        crit = float(self.criterion_point(ctx)[0])
        cons = {}
        for c in self.constraints:
            ok = bool(np.asarray(c.point(ctx))[0])
            cons[c.name] = (ok, "" if ok else c.explain(ctx, 0))
        return PointEvaluation(
            T=float(ctx.T[0]),
            pose={k: float(ctx.pose[k][0]) for k in POSE_NAMES},
            wrench=ctx.wrench[0].copy(),
            rho=ctx.rho[0].copy(),
            det=float(ctx.det[0]),
            tau=ctx.tau[0].copy(),
            criterion=crit,
            constraints=cons,
            det_n=float(ctx.det_n[0]),
            ranges=self.tolerance_ranges(phi, float(ctx.T[0])),
        )

    def tolerance_ranges(self, phi: float, T: float) -> dict | None:
        """The certified ranges at (T, φ) over the tolerance and tracking boxes
        (:func:`critera.kinematics.tolerance_box.point_ranges`); None without them."""
        if self.geometry_box is None:
            return None
        from critera.kinematics.tolerance_box import point_ranges

        return point_ranges(self, phi, T)

    # -- boxes ----------------------------------------------------------------
    def _table_time_derivatives(self, funcs):
        """A tabulated path: its slopes, and the wrench's total derivative in T by the
        chain rule ``∂W/∂T + Σ_q ∂W/∂q · q'`` (the path is piecewise linear, so every
        function of it is absolutely continuous in T and the mean-value forms hold
        with the derivative enclosed over the cell)."""
        import sympy

        dpath = {k: _TableSlope(self.path[k].f) for k in PATH_NAMES}
        names = ("T",) + PATH_NAMES
        try:
            dW = []
            for k in WRENCH_NAMES:
                e = sympy.sympify(self.problem.wrench.exprs[k])
                syms = {s.name: s for s in e.free_symbols}
                parts = [(n, compile_expression(sympy.diff(e, syms[n]), funcs))
                         for n in names if n in syms]
                dW.append(_ChainRule(parts))
        except (CompileError, TypeError, ValueError) as exc:
            _note_no_time_derivative(exc)
            return None, None
        return dpath, dW

    def _fixed_pose_intervals(self) -> dict:
        """A fixed pose's partial pose, intervals (1,) built once (read-only numpy arrays:
        no context changes another's); a new dict each call."""
        if self._fixed_pose is None:
            pp, B = self.problem.pose, self.backend
            self._fixed_pose = {k: B.interval(np.full(1, float(getattr(pp, k))),
                                              np.full(1, float(getattr(pp, k)))) for k in PATH_NAMES}
            for a in (a for iv in self._fixed_pose.values() for a in (iv.lo, iv.hi)):
                if isinstance(a, np.ndarray):
                    a.setflags(write=False)
        return dict(self._fixed_pose)

    def interval_context(self, phi, T, mean_value: bool | None = None) -> IntervalContext:
        """Interval kinematics over boxes φ × T (intervals of shape (n,)).

        ``mean_value=False``: τ by its direct enclosure only (cheaper, wider; it contains
        the default one, which intersects it with the mean-value form).

        Boxes with the same T-cell share its partial pose: the path, its
        derivatives and what depends on them only are evaluated once per cell.
        """
        B = self.backend
        n = phi.shape[0]
        wrap = B.wrap
        cells = cell_pose = None
        if self.path is None:
            pose = self._fixed_pose_intervals()
            Tc = T
        else:
            T_lo = np.broadcast_to(np.asarray(T.lo, float), (n,))
            T_hi = np.broadcast_to(np.asarray(T.hi, float), (n,))
            keys, first, cells = np.unique(np.stack([T_lo, T_hi], axis=1), axis=0,
                                           return_index=True, return_inverse=True)
            cells = cells.ravel()
            Tc = wrap(keys[:, 0].copy(), keys[:, 1].copy())  # the distinct cells
            u = keys.shape[0]
            cell_pose = {k: broadcast_interval(B, self.path[k].interval({"T": Tc}, B), u) for k in PATH_NAMES}
            pose = {k: v[cells] for k, v in cell_pose.items()}
        pose["phi"] = phi
        if self._constant_wrench is not None:
            W = [wrap(np.broadcast_to(lo, (n,)), np.broadcast_to(hi, (n,)))
                 for lo, hi in self._constant_wrench]
        elif cells is not None and self._mean_value:  # no φ in the wrench: once per cell
            env = dict(cell_pose, T=Tc)
            W = [broadcast_interval(B, w.interval(env, B), Tc.shape[0])[cells] for w in self.wrench]
        else:
            env = dict(pose, T=T)
            W = [broadcast_interval(B, w.interval(env, B), n) for w in self.wrench]
        # a fixed partial pose: the forms and det M(φ) are the same for every box and
        # are computed once (the shared cache); a trajectory's depend on the T-cells
        shared = self._pose_cache if self.path is None else None
        time = None
        if self.path_derivatives is not None and np.any(Tc.hi > Tc.lo):
            time = self._time_data(Tc, cells)
        known = {}  # thin times: what depends on the partial pose only, kept across batches
        if cells is not None and time is None and B.prepare_trig_forms is not None \
                and np.all(Tc.lo == Tc.hi):
            known = self._thin_times.lookup(B, np.asarray(Tc.lo, float), cell_pose, cells)
        return IntervalContext(self.problem.robot, pose, W, T, B, self.problem.det_min,
                               self.problem, shared=shared,
                               mean_value=self._mean_value and mean_value is not False, time=time,
                               cells=cells, cell_pose=cell_pose, tolerance_box=self.geometry_box,
                               **known)

    def _path_env(self, Tc, u):
        """The partial pose over the distinct cells (for the chain rule of the wrench)."""
        if self.problem.trajectory is None or self.problem.trajectory.table is None:
            return {}
        B = self.backend
        return {k: broadcast_interval(B, self.path[k].interval({"T": Tc}, B), u) for k in PATH_NAMES}

    def _time_data(self, Tc, cells) -> TimeData:
        """Derivatives in T over the distinct cells ``Tc`` and values at their centres
        (see TimeData); per-box entries are indexed by ``cells``."""
        B = self.backend
        u = Tc.shape[0]
        T_lo, T_hi = np.asarray(Tc.lo, float), np.asarray(Tc.hi, float)
        mid = 0.5 * T_lo + 0.5 * T_hi
        T_rad = nudge_up(np.maximum(mid - T_lo, T_hi - mid))
        mid_iv = B.interval(mid.copy(), mid.copy())
        centre = {k: broadcast_interval(B, self.path[k].interval({"T": mid_iv}, B), u) for k in PATH_NAMES}
        dpose = {k: broadcast_interval(B, self.path_derivatives[k].interval({"T": Tc}, B), u)
                 for k in PATH_NAMES}
        n = cells.size
        if self._constant_wrench is not None:
            wrap = B.wrap
            Wc = [wrap(np.broadcast_to(lo, (n,)), np.broadcast_to(hi, (n,)))
                  for lo, hi in self._constant_wrench]
        else:
            env = dict(centre, T=mid_iv)
            Wc = [broadcast_interval(B, w.interval(env, B), u)[cells] for w in self.wrench]
        denv = dict(self._path_env(Tc, u), T=Tc, **{"d_" + k: v for k, v in dpose.items()})
        dW = [broadcast_interval(B, w.interval(denv, B), u)[cells] for w in self.wrench_derivatives]
        return TimeData(dpose, centre, T_rad[cells], Wc, dW)

    def pose_box_context(self, lo, hi, phi_lo, phi_hi) -> IntervalContext:
        """Interval kinematics over boxes of partial poses × φ: ``lo``, ``hi`` (n, 5) bound
        x, y, z, ψ, θ of each box, ``phi_lo``, ``phi_hi`` (n,) its φ.  For problems whose
        load does not depend on the pose (a constant ``[wrench]``); otherwise a
        :class:`CriteraError`.  Every enclosure holds for every pose of each box."""
        if self._constant_wrench is None:
            raise CriteraError("boxes of poses need a load that does not depend on the pose")
        B = self.backend
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        n = lo.shape[0]
        pose = {k: B.wrap(lo[:, j].copy(), hi[:, j].copy()) for j, k in enumerate(PATH_NAMES)}
        pose["phi"] = B.wrap(np.asarray(phi_lo, float).copy(), np.asarray(phi_hi, float).copy())
        W = [B.wrap(np.full(n, a), np.full(n, b)) for a, b in self._constant_wrench]
        T = B.wrap(np.zeros(n), np.zeros(n))
        return IntervalContext(self.problem.robot, pose, W, T, B, self.problem.det_min,
                               self.problem, mean_value=self._mean_value,
                               tolerance_box=self.geometry_box)

    def criterion_interval(self, ictx: IntervalContext, actual: bool = False):
        """The criterion over the boxes of ``ictx``: for the nominal robot at the commanded
        poses, or with ``actual`` for every robot within the tolerances and every pose
        within the tracking box (``ictx.actual``; the same where none is given)."""
        env = QuantityEnv(self.registry, ictx.actual if actual else ictx, "interval")
        return broadcast_interval(self.backend, self.criterion.interval(env, self.backend), ictx.n)


def _note_no_time_derivative(exc: Exception) -> None:
    """Say (a note, :func:`critera.errors.warn_input`) that the mean-value forms in T are
    left out because the path's or the wrench's derivative in T could not be compiled:
    the run stays rigorous, its bounds over T are only looser."""
    warn_input("the tool path's or the wrench's derivative in T could not be built "
               f"({exc}); the mean-value forms in T are left out: the bounds stay rigorous, "
               "only looser (a plugin function can give its derivative: DSLFunction's "
               "'derivative')", kind="note")


def broadcast_interval(B, iv, n):
    lo = np.broadcast_to(np.asarray(iv.lo, float), (n,))
    hi = np.broadcast_to(np.asarray(iv.hi, float), (n,))
    return B.interval(lo.copy(), hi.copy())


class _ChainRule:
    """``∂W/∂T + Σ_q ∂W/∂q · dq/dT`` from compiled partial derivatives; the environment
    holds the pose, ``T`` and the path derivatives as ``d_x`` … ``d_theta``."""

    def __init__(self, parts):
        self.parts = parts

    def interval(self, env, B):
        total = None
        for name, expr in self.parts:
            term = expr.interval(env, B)
            if name != "T":
                term = term * env["d_" + name]
            total = term if total is None else total + term
        if total is None:
            return B.interval(np.zeros(1), np.zeros(1))
        return total
