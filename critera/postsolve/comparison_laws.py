"""Comparison laws against the optimal answer (point arithmetic: sampled, not certified)."""

from __future__ import annotations

import numpy as np

from critera.compiler import compile_form
from critera.postsolve.unwrap import representative, turns_of
from critera.solver.result import Comparison, LawSamples, TrajectorySamples

#: points (samples × laws) per batch of the point kinematics (each point on its own: the
#: batches change no value; about 1.3 kB a point while it is evaluated)
_CHUNK = 65_536


def law_phi(funcs, law, T) -> np.ndarray:
    """φ of a comparison law at times ``T`` (its expression in T, psi, theta)."""
    T = np.atleast_1d(np.asarray(T, float))
    pose = funcs.partial_pose_point(T)
    table = funcs.registry.function_table()
    expr = compile_form(law.form(table), table)
    env = {"T": T, "psi": pose["psi"], "theta": pose["theta"], "x": pose["x"], "y": pose["y"],
           "z": pose["z"]}
    return np.broadcast_to(np.asarray(expr.point(env), float), T.shape)


def compare_pose(funcs, answer) -> list[Comparison]:
    """Each ``[[compare]]`` law at the pose, against the optimal φ's point value
    (all laws evaluated in one batch)."""
    laws = funcs.problem.compare
    if not laws:
        return []
    phi = np.concatenate([law_phi(funcs, law, [0.0]) for law in laws])
    ctx = funcs.point_context(phi)
    feasible = funcs.feasible_point(ctx)
    crit = funcs.criterion_point(ctx)
    c_opt = answer.value
    out = []
    for k, law in enumerate(laws):
        if not (feasible[k] and np.isfinite(crit[k])):  # no numbers: only where and why
            out.append(Comparison(law.label, False, None, None, None, None, None, 1, None,
                                  *_why_infeasible(funcs, float(phi[k]), None)))
            continue
        diff = float(crit[k]) - c_opt
        gain = 100.0 * diff / c_opt if c_opt else None
        out.append(Comparison(law.label, True, diff, diff, c_opt, float(crit[k]), gain, 1))
    return out


def _why_infeasible(funcs, phi: float, T: float | None) -> tuple[str, str]:
    """``(name, why)``: the first constraint violated at (φ, T), with its explanation, or
    ``("criterion", …)`` when every constraint holds and the criterion is not finite."""
    with np.errstate(all="ignore"):
        ctx = funcs.point_context(np.array([phi]), None if T is None else np.array([T]))
        for c in funcs.constraints:
            if not bool(np.asarray(c.point(ctx), bool).reshape(-1)[0]):
                try:
                    why = str(c.explain(ctx, 0))
                except Exception as exc:  # noqa: BLE001 - a plugin's explanation failing: the
                    # name stays, and the text says which plugin's explanation failed and how
                    plugin = funcs.registry.owner.get(("constraints", c.name), "unknown")
                    why = (f"(plugin '{plugin}': constraint '{c.name}': its explanation "
                           f"failed: {type(exc).__name__}: {exc})")
                return c.name, why
        value = funcs.criterion_point(ctx)[0]
    return "criterion", f"the criterion is not a finite number there ({value})"


def _first_failure(funcs, phi, crit, feas, T):
    """``(T, name, why)`` of the first sample where a law is infeasible, or Nones."""
    bad = ~(feas & np.isfinite(crit))
    if not bad.any():
        return None, None, None
    i = int(np.argmax(bad))
    t = None if T is None else float(T[i])
    name, why = _why_infeasible(funcs, float(phi[i]), t)
    return t, name, why


def evaluate_samples(funcs, phi, T):
    """Criterion and feasibility at the points (φ, T), in batches of ``_CHUNK`` points."""
    crit = np.empty(phi.shape)
    feas = np.empty(phi.shape, bool)
    for a in range(0, phi.size, _CHUNK):
        b = min(a + _CHUNK, phi.size)
        with np.errstate(all="ignore"):
            ctx = funcs.point_context(phi[a:b], T[a:b])
            crit[a:b] = funcs.criterion_point(ctx)
            feas[a:b] = funcs.feasible_point(ctx)
    return crit, feas


def compare_trajectory(funcs, steps, samples_per_step: int = 20):
    """Each ``[[compare]]`` law along the path against the optimal law (docs/solver.md).

    The optimal law is φ(T) = ``steps[k].phi`` on step k.  Every step is sampled
    at ``samples_per_step`` times, both ends included; the optimal law and all
    the laws are evaluated in one batch of the point kinematics.  A law is
    feasible when it is feasible, with a finite criterion, at every sample.
    ``min_diff``/``max_diff`` of ``C_law − C_opt``, ``A_o``/``A_f`` (the means of
    ``C_opt`` and ``C_law``) and ``gain_percent = 100·mean(C_law − C_opt)/A_o``
    are taken over the samples of the certified steps where both criteria are
    finite (their number is ``Comparison.samples``); samples of failed steps are
    left out.  An infeasible law gets no numbers (None): only the first sample where
    it fails, the constraint and why (a criterion past a singularity or a leg limit
    means nothing).  Sampled, not certified.

    Returns ``(comparisons, samples)``: a list of :class:`Comparison` in the
    order of the laws, and the :class:`TrajectorySamples` (for plots).
    """
    n = max(2, int(samples_per_step))
    laws = funcs.problem.compare
    if steps:
        T = np.concatenate([np.linspace(s.t0, s.t1, n) for s in steps])
    else:
        T = np.zeros(0)
    step = np.repeat(np.arange(len(steps)), n)
    ok_step = np.array([s.status == "ok" and s.phi is not None for s in steps], bool)
    ok = ok_step[step] if steps else np.zeros(0, bool)
    phi_step = np.array([s.phi if ok_step[k] else np.nan for k, s in enumerate(steps)], float)
    phi_opt = phi_step[step] if steps else np.zeros(0)
    phi_laws = [np.array(law_phi(funcs, law, T), float) if T.size else np.zeros(0) for law in laws]
    # steps lifted to the continuous branch are evaluated at their certified
    # representative (the same pose; a criterion or load in ``phi`` is defined there)
    turns = turns_of(steps)[step] if steps else np.zeros(0, np.int64)

    # one batch: the optimal law (φ = 0 stands in on failed steps), then each law
    phi_all = np.concatenate([np.where(ok, representative(phi_opt, turns), 0.0), *phi_laws])
    T_all = np.tile(T, 1 + len(laws))
    if phi_all.size:
        crit_all, feas_all = evaluate_samples(funcs, phi_all, T_all)
    else:
        crit_all, feas_all = np.zeros(0), np.zeros(0, bool)
    crit_all = np.where(np.isfinite(crit_all), crit_all, np.nan)
    N = T.size
    crit_opt = np.where(ok, crit_all[:N], np.nan)
    feas_opt = feas_all[:N] & ok

    comparisons, law_samples = [], []
    for k, law in enumerate(laws):
        sl = slice((k + 1) * N, (k + 2) * N)
        crit, feas = crit_all[sl], feas_all[sl]
        feasible = bool(N > 0 and feas.all() and np.isfinite(crit).all())
        used = ok & np.isfinite(crit) & np.isfinite(crit_opt)
        m = int(used.sum())
        if m and feasible:
            diff = crit[used] - crit_opt[used]
            A_o, A_f = float(crit_opt[used].mean()), float(crit[used].mean())
            gain = 100.0 * float(diff.mean()) / A_o if A_o else None
            stats = (float(diff.min()), float(diff.max()), A_o, A_f, gain)
        else:
            stats = (None,) * 5
        failure = _first_failure(funcs, phi_laws[k], crit, feas, T) if N and not feasible else ()
        comparisons.append(Comparison(law.label, feasible, *stats, m, *failure))
        law_samples.append(LawSamples(law.label, phi_laws[k], crit, feas))
    samples = TrajectorySamples(T=T, step=step, ok=ok, phi_opt=phi_opt, crit_opt=crit_opt,
                                feasible_opt=feas_opt, laws=law_samples,
                                turns=turns if turns.any() else None)  # None: all 0 (8 B a sample)
    return comparisons, samples
