"""The upper-bound finder: candidate points φ₀ and the work-ordering of new ranges.

The finder only *proposes*, with plain point arithmetic (uncertified): candidate
points (zero-width ranges, certified by the loop like any range, never counting for
lower bounds), how many T-cells the first ranges get, which time sample a range
evaluates first, and extra time samples at the worst time of a step's best φ (a time
sample bounds ``max_T C`` from below wherever it lies, so only the choice is
heuristic).  Deterministic.
"""

from __future__ import annotations

import numpy as np

from critera.intervals import compare
from critera.intervals.fpstate import quiet
from critera.solver.arcs import PI_HI
from critera.solver.bisection import spread
from critera.solver.boxes import first_of_groups, lead_cells
from critera.solver.definedness import check_defined, path_str

SCAN_GRID = 128  # point scan: φ per problem (over the initial ranges)
SCAN_GRID_THIN = 256  # … for a problem at a single time (a pose)
SCAN_T = 3  # point scan: T samples per step
TIME_SAMPLES = 5  # time samples (ends included) bounding a range's criterion from below
MAX_POINTS_PER_STEP = 6  # live candidate points per problem
PEAK_SAMPLES = 65  # point samples locating the worst time of a step's best φ
MAX_PEAK_SAMPLES = 4  # time samples added per step at those worst times
MAX_CELL_LEVEL = 6  # the first ranges get at most 2**MAX_CELL_LEVEL T-cells


class CandidateFinder:
    """Proposals for the problems ``[t0[p], t1[p]]`` (``thin``: t0 == t1).

    ``neighbours``: the problems are consecutive steps of one path, so a step's
    certified φ is proposed to the steps beside it (not for independent poses).
    """

    def __init__(self, funcs, bounder, t0, t1, neighbours: bool = True, check_domain=True,
                 scan_grid: int | None = None):
        self.funcs, self.bounder = funcs, bounder
        self.t0, self.t1 = t0, t1
        self.thin = t0 == t1
        self.all_thin = bool(self.thin.all())
        self.neighbours = neighbours and not self.all_thin
        self.check_domain = check_domain
        self.scan_grid = scan_grid or (SCAN_GRID_THIN if self.all_thin else SCAN_GRID)
        n = t0.size
        self.n_cells0 = np.ones(n, np.int64)
        self.lead0 = np.zeros(n, np.int64)
        self.sample_lead = np.full(n, TIME_SAMPLES - 1)

    # -- the point scan -------------------------------------------------------------
    def scan(self, step_lo, step_hi) -> list:
        """Per problem, candidates from a grid over its ranges × SCAN_T times: the φ
        feasible at every sample with the smallest worst criterion, refined around the
        best (once; for a lone problem at a single time — one pose — three times ever
        finer, all the rounds' best kept).  Uncertified proposals."""
        nsteps = self.t0.size
        best = [np.empty(0) for _ in range(nsteps)]
        thin = self.all_thin
        grid = self.scan_grid
        keep, rounds, n_off = (4, 3, 32) if thin and nsteps == 1 else (2, 1, 9)
        counts = np.array([lo.size for lo in step_lo])
        has = np.flatnonzero(counts > 0)
        if has.size == 0:
            return best
        phi = np.concatenate([spread(step_lo[j], step_hi[j], grid) for j in has])
        owner = np.repeat(has, grid)
        score = self._worst_sampled(phi, owner)
        spacing = np.zeros(nsteps)
        spacing[has] = [(step_hi[j] - step_lo[j]).sum() / grid for j in has]
        top = _top_k(score, owner, keep)
        found = [(phi[top], owner[top])]
        offs = np.linspace(-1.0, 1.0, n_off)
        for _ in range(rounds):
            ref_phi = (phi[top][:, None] + spacing[owner[top]][:, None] * offs[None, :]).ravel()
            ref_owner = np.repeat(owner[top], offs.size)
            inside = _inside_ranges(ref_phi, ref_owner, step_lo, step_hi) if thin else \
                np.ones(ref_phi.size, bool)
            ref_phi, ref_owner = ref_phi[inside], ref_owner[inside]
            phi = np.concatenate([phi[top], ref_phi])
            owner = np.concatenate([owner[top], ref_owner])
            score = np.concatenate([score[top], self._worst_sampled(ref_phi, ref_owner,
                                                                    check=False)])
            top = _top_k(score, owner, keep)
            found.append((phi[top], owner[top]))
            spacing *= 2.0 / n_off
        pts, own = (np.concatenate([f[0] for f in found]), np.concatenate([f[1] for f in found])) \
            if thin else found[-1]
        order = np.argsort(own, kind="stable")
        pts, own = pts[order], own[order]
        starts = np.searchsorted(own, np.arange(nsteps))
        ends = np.searchsorted(own, np.arange(nsteps), side="right")
        # the distinct owners of the sorted ``own`` (np.unique's, without its import of numpy.ma)
        for j in own[np.concatenate(([True], own[1:] != own[:-1]))[:own.size]].tolist():
            best[j] = pts[starts[j]:ends[j]]
        return best

    def _worst_sampled(self, phi, owner, check=True):
        """max over the scan's times of the problem of C(T, φ); inf where infeasible at one."""
        S = 1 if self.all_thin else SCAN_T
        s = np.linspace(0.0, 1.0, S)
        T = self.t0[owner][:, None] + (self.t1 - self.t0)[owner][:, None] * s[None, :]
        P = np.broadcast_to(phi[:, None], T.shape)
        with quiet():
            ctx = self.funcs.point_context(P.ravel(), T.ravel())
            ok = np.broadcast_to(self.funcs.feasible_point(ctx), (P.size,)).reshape(T.shape)
            c = np.broadcast_to(np.asarray(self.funcs.criterion_point(ctx), float),
                                (P.size,)).reshape(T.shape)
        # feasible poses exist but the criterion is a number at none of them: it is
        # undefined there (a domain error of the criteria file), not a hard problem
        if check and self.check_domain:
            check_defined(ok, c, P, None if self.all_thin else T,
                          self.funcs.problem.criterion.filename, ctx,
                          path_str(self.funcs.problem))
        c = np.where(ok & np.isfinite(c), c, np.inf)
        return c.max(axis=1)

    # -- cells of new ranges ----------------------------------------------------------
    def probe_cells(self, cands) -> None:
        """Per problem, how many equal T-cells the first candidate points get: the
        fewest (a power of two) over which its best scanned point is proved feasible
        with a finite criterion bound — a probe of how fast the pose moves in the step
        (one batch per level, for the problems not settled yet; one cell for a thin
        problem).  Also the time sample each problem's ranges evaluate first."""
        t0, t1 = self.t0, self.t1
        nsteps = t0.size
        out = np.ones(nsteps, np.int64)
        todo = np.array([np.size(c) > 0 for c in cands], bool) & ~self.thin
        phi0 = np.array([c[0] if np.size(c) else 0.0 for c in cands], float)
        for level in range(MAX_CELL_LEVEL + 1):
            steps = np.flatnonzero(todo)
            if steps.size == 0:
                break
            m = 2 ** level
            st = np.repeat(steps, m)
            k = np.tile(np.arange(m), steps.size)
            dt = (t1 - t0)[st]
            lo = t0[st] + dt * k / m
            hi = np.where(k == m - 1, t1[st], t0[st] + dt * (k + 1) / m)
            b = self.bounder(phi0[st], phi0[st].copy(), lo, hi)
            good = (b.status == compare.TRUE) & np.isfinite(b.U)
            all_good = np.ones(nsteps, bool)
            np.logical_and.at(all_good, st, good)
            done = todo & all_good
            out[done] = m
            sel = done[st]  # the cell where the point's criterion is largest leads
            if sel.any():
                lead = lead_cells(b.L[sel], st[sel], nsteps)
                ok = lead >= 0
                self.lead0[ok] = k[sel][lead[ok]]
            todo &= ~all_good
            out[todo] = 2 * m
        self.n_cells0 = np.minimum(out, 2 ** MAX_CELL_LEVEL)
        self._probe_sample_lead(cands)

    def _probe_sample_lead(self, cands) -> None:
        """Per problem, the time sample where its best scanned point's criterion is
        largest (the last one for a problem without candidates)."""
        S = TIME_SAMPLES
        has = np.flatnonzero([np.size(c) > 0 for c in cands] & ~self.thin)
        if has.size:
            phi = np.array([cands[j][0] for j in has])
            T = self.t0[has][:, None] + (self.t1 - self.t0)[has][:, None] \
                * np.linspace(0, 1, S)[None, :]
            with quiet():
                ctx = self.funcs.point_context(np.repeat(phi, S), T.ravel())
                c = np.asarray(self.funcs.criterion_point(ctx), float).reshape(T.shape)
            self.sample_lead[has] = np.argmax(np.where(np.isfinite(c), c, -np.inf), axis=1)

    def add_ranges(self, F, step, lo, hi) -> None:
        """New ranges of the problems ``step`` with their time samples (degenerate
        cells): a constant φ's worst criterion over the step is at least its value at
        each, and a constraint violated for every φ of a range at one of them rules
        the range out.  A thin problem's single time is its only sample (and tiles
        it).  The sample where the problem's best scanned point is worst is evaluated
        first, the others once the range has survived it."""
        ranges = F.add_ranges(step, lo, hi, False)
        thin = self.thin[step]
        S = np.where(thin, 1, TIME_SAMPLES)
        owner = np.repeat(ranges, S)
        k = np.arange(owner.size) - np.repeat(np.cumsum(S) - S, S)
        st = step[owner - ranges[0]] if ranges.size else owner
        a, b = self.t0[st], self.t1[st]
        ts = np.where(k == TIME_SAMPLES - 1, b, a + (b - a) * k / (TIME_SAMPLES - 1))
        lead = thin[owner - ranges[0]] | (k == self.sample_lead[st])
        F.add_cells(owner, ts, ts.copy(), active=lead, deferred=~lead)

    def add_points(self, F, step, phi) -> None:
        """Candidate points of the problems ``step`` as zero-width ranges with their
        problem's initial cells (each φ taken in [-π, π], where the ranges and so the
        lower bounds live)."""
        if np.size(phi) == 0:
            return
        phi = np.asarray(phi, float)
        out = (phi < -PI_HI) | (phi > PI_HI)
        phi = np.where(out, np.remainder(phi + np.pi, 2 * np.pi) - np.pi, phi)
        ranges = F.add_ranges(step, phi, phi.copy(), True)
        m = self.n_cells0[step]
        owner = np.repeat(ranges, m)
        k = np.arange(owner.size) - np.repeat(np.cumsum(m) - m, m)
        st = np.repeat(step, m)
        mm = m[owner - ranges[0]]
        a, b = self.t0[st], self.t1[st]
        lo = a + (b - a) * k / mm
        hi = np.where(k == mm - 1, b, a + (b - a) * (k + 1) / mm)
        lead = (mm == 1) | (k == np.minimum(self.lead0[st], mm - 1))
        F.add_cells(owner, lo, hi, active=lead, deferred=~lead)

    def score_samples(self, F) -> None:
        """Order each range's time samples by the point criterion at the range's
        midpoint (a sample where that point is infeasible first: it may rule the range
        out): the best-scored sample is evaluated first, the others one at a time while
        the range survives (uncertified: it only orders the work)."""
        cells = np.flatnonzero(F.c_deferred | F.c_active)
        cells = cells[~F.r_point[F.c_owner[cells]] & (F.c_Tlo[cells] == F.c_Thi[cells])]
        cells = cells[~self.thin[F.r_step[F.c_owner[cells]]]]
        if cells.size == 0:
            return
        own = F.c_owner[cells]
        with quiet():
            ctx = self.funcs.point_context(0.5 * (F.r_lo[own] + F.r_hi[own]), F.c_Tlo[cells])
            c = self.funcs.criterion_point(ctx)
            ok = self.funcs.feasible_point(ctx) & np.isfinite(c)
        F.c_score[cells] = np.where(ok, c, np.inf)
        order = cells[np.lexsort((-F.c_score[cells], own))]
        chosen = order[first_of_groups(F.c_owner[order])]
        F.c_active[cells] = False
        F.c_deferred[cells] = True
        F.c_active[chosen] = True
        F.c_deferred[chosen] = False

    # -- during the search --------------------------------------------------------------
    def more(self, F, closing) -> None:
        """Propose the midpoint of each problem's most promising range (lowest lower
        bound) and, along a path, the neighbours' certified φ as new candidate points."""
        if F.n_ranges == 0:
            return
        nsteps = self.t0.size
        pts = np.bincount(F.r_step[F.r_point], minlength=nsteps)
        real = np.flatnonzero(~F.r_point)
        if real.size == 0:
            return
        step = F.r_step[real]
        order = real[np.lexsort((F.r_lb[real], step))]
        top = order[first_of_groups(F.r_step[order])]
        s = F.r_step[top]
        room = pts[s] < MAX_POINTS_PER_STEP
        top, s = top[room], s[room]
        new_step, new_phi = [s], [0.5 * (F.r_lo[top] + F.r_hi[top])]
        if self.neighbours:  # a step still open next to a step with a certified answer
            has = np.isfinite(closing.best)
            live = np.zeros(nsteps, bool)
            live[step] = True
            mid = 0.5 * (closing.best_lo + closing.best_hi)
            for d in (-1, 1):
                src = np.arange(nsteps) - d
                ok = (src >= 0) & (src < nsteps)
                j = np.flatnonzero(ok & live & ~has & (pts < MAX_POINTS_PER_STEP))
                j = j[has[src[j]]]
                new_step.append(j)
                new_phi.append(mid[src[j]])
        step_all = np.concatenate(new_step)
        order = np.argsort(step_all, kind="stable")
        self.add_points(F, step_all[order], np.concatenate(new_phi)[order])

    def peak_samples(self, F, steps, closing, peaks) -> None:
        """A time sample at the worst time of each step's best φ, for its real ranges.

        For each step of ``steps`` (whose best certified φ just improved) the criterion
        of that φ is sampled at PEAK_SAMPLES times; the time where it is largest becomes
        a new time sample of every real range of the step (at most MAX_PEAK_SAMPLES per
        step): it lets the lower bounds reach a sharp peak between the uniform samples
        (a load with a kink), which splitting φ never would.
        """
        t0, t1, best_phi = self.t0, self.t1, closing.best_lo
        if F.n_ranges == 0 or steps.size == 0:
            return
        steps = steps[(peaks[steps] < MAX_PEAK_SAMPLES) & np.isfinite(best_phi[steps])
                      & ~self.thin[steps]]
        if steps.size == 0:
            return
        S = PEAK_SAMPLES
        T = t0[steps][:, None] + (t1 - t0)[steps][:, None] * np.linspace(0.0, 1.0, S)[None, :]
        T[:, -1] = t1[steps]
        with quiet():
            ctx = self.funcs.point_context(np.repeat(best_phi[steps], S), T.ravel())
            c = np.asarray(self.funcs.criterion_point(ctx), float).reshape(T.shape)
        c = np.where(np.isfinite(c), c, -np.inf)
        k = np.argmax(c, axis=1)
        uniform = k % ((S - 1) // (TIME_SAMPLES - 1)) == 0  # already one of the samples
        steps, Ts = steps[~uniform], T[np.flatnonzero(~uniform), k[~uniform]]
        if steps.size == 0:
            return
        at = np.full(t0.size, np.nan)
        at[steps] = Ts
        peaks[steps] += 1
        ranges = np.flatnonzero(~F.r_point & np.isfinite(at[F.r_step]))
        if ranges.size:
            T_new = at[F.r_step[ranges]]
            F.add_cells(ranges, T_new, T_new.copy())  # active: evaluated next iteration


def _top_k(score, owner, k) -> np.ndarray:
    """Indices of the ``k`` smallest finite scores of each owner."""
    order = np.lexsort((score, owner))
    first = first_of_groups(owner[order])
    idx = np.arange(order.size)
    rank = idx - np.maximum.accumulate(np.where(first, idx, 0))
    return order[(rank < k) & np.isfinite(score[order])]


def _inside_ranges(phi, owner, step_lo, step_hi) -> np.ndarray:
    """Which φ lie in their owner's ranges (each owner's disjoint and sorted)."""
    sizes = np.array([lo.size for lo in step_lo])
    r_own = np.repeat(np.arange(sizes.size), sizes)
    lo, hi = np.concatenate(step_lo), np.concatenate(step_hi)
    # one sorted key over all owners (φ lies in (-4, 4)); the key only finds the
    # candidate range, the test itself is exact
    k = np.searchsorted(r_own * 10.0 + lo, owner * 10.0 + phi, side="right") - 1
    k = np.clip(k, 0, lo.size - 1)
    return (r_own[k] == owner) & (phi >= lo[k]) & (phi <= hi[k])
