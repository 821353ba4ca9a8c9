"""Replay the calls of one solve: τ's derivative pass and the Krawczyk solve, numpy vs kernel.

    python benchmarks/bench_tau_replay.py PROBLEM ROUNDS

Records the inputs of every ``leg_forces.dtau_magnitude`` and ``PreconditionedSystem.solve``
call of one ``solve(load_problem(PROBLEM))`` (compiled kernel on), then replays them all,
``ROUNDS`` times, the numpy code (the kernel's solve and τ pass switched off, the rest of the
kernel on) and the compiled kernel taking turns; prints the CPU time of a replay (min and
median) for each.  A comparison of the two passes alone, on the load of a real solve, less
exposed to a shared machine's noise than whole solves.
"""
import sys, time, statistics
from types import SimpleNamespace
import numpy as np
from critera.api import load_problem, solve
from critera.kinematics import leg_forces
from critera.intervals import linear_system
from critera.kernel import tau as ktau, systems
p = load_problem(sys.argv[1]); rounds = int(sys.argv[2])
rec_t, rec_s = [], []
orig_d, orig_s = leg_forces.dtau_magnitude, linear_system.PreconditionedSystem.solve
def rd(ctx, *a):
    rec_t.append((SimpleNamespace(B=ctx.B, n=ctx.n, _system=ctx._system), a)); return orig_d(ctx, *a)
def rs(self, *a, **k):
    rec_s.append((self, a, k)); return orig_s(self, *a, **k)
leg_forces.dtau_magnitude = rd; linear_system.PreconditionedSystem.solve = rs
solve(p)
leg_forces.dtau_magnitude = orig_d; linear_system.PreconditionedSystem.solve = orig_s
real_fn, real_solve = ktau._fn, systems.solve
def mode(on):
    ktau._fn = real_fn if on else (lambda: None)
    linear_system.compiled_solve = real_solve if on else None
def run_t():
    for ctx, a in rec_t: orig_d(ctx, *a)
def run_s():
    for sy, a, k in rec_s: orig_s(sy, *a, **k)
res = {}
with np.errstate(all="ignore"):
    for name, f in (("dtau_magnitude", run_t), ("PreconditionedSystem.solve", run_s)):
        T = {False: [], True: []}
        for r in range(rounds):
            for on in ((False, True) if r % 2 == 0 else (True, False)):
                mode(on); t = time.process_time(); f(); T[on].append(time.process_time() - t)
        n_calls = len(rec_t) if name == "dtau_magnitude" else len(rec_s)
        boxes = sum(c.n for c, _ in rec_t) if name == "dtau_magnitude" else sum(s.N for s, _, _ in rec_s)
        print(f"{name}: {n_calls} calls, {boxes} boxes/systems; numpy min {min(T[False])*1e3:.1f} ms median {statistics.median(T[False])*1e3:.1f} ms; "
              f"compiled min {min(T[True])*1e3:.1f} ms median {statistics.median(T[True])*1e3:.1f} ms; ratio of medians {statistics.median(T[True])/statistics.median(T[False]):.2f}")
