"""The smooth law held through the turns the machine cannot make.

Where the smooth law turns φ at a step boundary through angles that are not proved
feasible at that pose (:mod:`critera.postsolve.turns`), the optimal φ of the next steps
lies in another part of the feasible set.  The smooth law then keeps the φ it had —
on the following steps, one at a time — as long as that constant φ is proved feasible
on the whole step, until the turn from it back to the law is proved feasible (or the
path ends, or a gap) — at the first such turn of at most 5°, so that the platform does
not spin away and back while it cuts, else at the last one reached.  Where that fails
it takes the next φ early instead: held on the steps before the turn, back to one where
the turn to it is proved feasible.  A held step's φ is certified like any other: every constraint
holds on the whole step at that φ and its criterion is at most the step's ``bound``
(interval bounds over T-cells tiling the step).  Where holding cannot be proved, the
law keeps its turn and the summary warns about it.
"""

from __future__ import annotations

import numpy as np

from critera.postsolve.constant_phi import constant_bounds
from critera.postsolve.law_totals import with_steps
from critera.postsolve.smooth_law import SmoothStep
from critera.postsolve.turns import law_turns

#: T-cells a held step is first cut into, and the rounds of halving undecided ones
HOLD_CELLS = 8
HOLD_ROUNDS = 4
#: a held φ goes back to the law at the first proved-feasible turn no larger than this (rad)
SMALL_TURN = 5 * 3.141592653589793 / 180


def hold_through_turns(bounder, steps, law):
    """``(law', held)``: the smooth law ``law`` (of the solver's ``steps``) with φ held
    through each turn not proved feasible where that can be certified (see the module
    docstring), and the indices of the held steps (empty: ``law`` itself is returned)."""
    new = list(law.steps)
    held: list[int] = []
    start = 0
    while True:
        phi = [s.phi for s in new]
        bad = [t for t in law_turns(bounder, steps, phi) if t.verdict != "feasible"
               and t.step >= start]
        if not bad:
            break
        k = bad[0].step
        run = _hold_run(bounder, steps, new, k) or _hold_back(bounder, steps, new, k)
        if run:
            for j, (phi_j, bound) in run.items():
                new[j] = SmoothStep(new[j].t0, new[j].t1, phi_j, "held", bound, phi_j, phi_j)
            held += sorted(run)
        start = k + 1  # this turn is settled (held through, or kept and warned about)
    if not held:
        return law, []
    return with_steps(law, steps, new), held


def _hold_run(bounder, steps, law_steps, k) -> dict:
    """``{j: (φ, bound)}`` for the steps ``k + 1, …`` on which φ_k is held (see
    :func:`_held`); {} when no run ends in a turn proved feasible."""
    order = range(k + 1, len(steps))
    return _held(bounder, steps, law_steps, law_steps[k].phi, order, +1)


def _hold_back(bounder, steps, law_steps, k) -> dict:
    """``{j: (φ, bound)}`` for the steps ``k, k − 1, …`` on which φ_{k+1} is held (the law
    leaves earlier); {} when no run ends in a turn proved feasible."""
    return _held(bounder, steps, law_steps, law_steps[k + 1].phi, range(k, -1, -1), -1)


def _held(bounder, steps, law_steps, phi, order, way) -> dict:
    """Hold ``phi`` on the steps of ``order`` (consecutive, ``way`` = ±1) while it is
    certified there.  The run may end where the turn between ``phi`` and the law's next
    φ is proved feasible: at the first such place where that turn is small
    (:data:`SMALL_TURN`), else at the last one reached; or where the path, or its
    certified run, ends.  {} when it can end nowhere."""
    run, best = {}, None
    for j in order:
        if law_steps[j].phi is None:
            break
        bound = certified_constant(bounder, steps[j].t0, steps[j].t1, phi)
        if bound is None:
            break
        run[j] = (phi, bound)
        nxt = j + way
        if not 0 <= nxt < len(steps) or law_steps[nxt].phi is None or not _adjacent(steps, j, nxt):
            return run  # the path (or its certified run) ends while φ is held
        pair = (j, nxt) if way > 0 else (nxt, j)
        phis = [phi, law_steps[nxt].phi] if way > 0 else [law_steps[nxt].phi, phi]
        turn = law_turns(bounder, [steps[pair[0]], steps[pair[1]]], phis)
        if not turn or turn[0].verdict == "feasible":
            best = dict(run)
            if abs(law_steps[nxt].phi - phi) <= SMALL_TURN:
                return best
    return best or {}


def _adjacent(steps, a, b) -> bool:
    lo, hi = min(a, b), max(a, b)
    return steps[lo].t1 == steps[hi].t0


def certified_constant(bounder, t0: float, t1: float, phi: float) -> float | None:
    """The upper bound of the criterion over ``[t0, t1]`` at the constant ``phi`` when
    every constraint is proved there (``HOLD_CELLS`` T-cells tiling the step, undecided
    ones halved up to ``HOLD_ROUNDS`` times), else None."""
    upper, _ = constant_bounds(bounder, np.array([t0], float), np.array([t1], float),
                               np.array([phi], float), cells=HOLD_CELLS, rounds=HOLD_ROUNDS)
    return float(upper[0]) if np.isfinite(upper[0]) else None
