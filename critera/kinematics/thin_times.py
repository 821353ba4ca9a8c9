"""Per thin time T, what depends only on the partial pose at T — the 42 forms, prepared (and
their φ-derivatives), and det M(φ) as a trigonometric polynomial — kept across batches:
the solver evaluates the same time samples of a step at every iteration, and the post-solve
sweeps the same boundary times.  A cache only: what is kept is computed again where it is
missing, so no certificate depends on it (:meth:`critera.evaluation.ProblemFunctions.
clear_time_cache` forgets it)."""

from __future__ import annotations

import numpy as np

from critera.intervals.determinant import det_enclosure
from critera.intervals.trigforms import (
    PreparedForms,
    TrigPolynomial,
    trig_polynomials_from_samples,
)
from critera.kinematics.forms import trig_forms

__all__ = ["ThinTimeCache"]


class ThinTimeCache:
    """What depends only on the partial pose at one time T — the 42 forms, prepared
    (and their φ-derivatives), and det M(φ) as a trigonometric polynomial — kept
    per time across batches: the solver evaluates the same time samples of a step
    at every iteration.  Rows of one table per quantity, found by T."""

    MAX_ROWS = 200_000

    def __init__(self, funcs: "ProblemFunctions"):
        self.funcs = funcs
        self.row: dict[float, int] = {}
        self.table: dict[str, np.ndarray] = {}

    def clear(self) -> None:
        self.row, self.table = {}, {}

    def lookup(self, B, times: np.ndarray, cell_pose, cells) -> dict:
        """The cached forms, prepared forms (one row per box: ``cells`` gives each box's
        cell; :class:`~critera.intervals.trigforms.IndexedForms` of the tables, not copied)
        and det polynomials of the cells at the thin ``times`` (computed here for
        the new ones), as the keyword arguments of :class:`IntervalContext`."""
        missing = np.array([t not in self.row for t in times.tolist()], bool)
        if missing.any():
            if len(self.row) + int(missing.sum()) > self.MAX_ROWS:
                self.row, self.table = {}, {}
                missing[:] = True
            self._add(times[missing], {k: v[np.flatnonzero(missing)] for k, v in cell_pose.items()})
        rows = np.array([self.row[t] for t in times.tolist()], dtype=np.intp)
        box_rows = rows[cells]  # each box's row of the tables: the prepared forms are not copied
        t = self.table
        prep, dprep, harm = (PreparedForms(*(t[f"{key}{i}"] for i in range(6))).take(box_rows)
                             for key in ("p", "d", "h"))
        return {"forms": tuple(B.wrap(t[f"f{i}_lo"][rows], t[f"f{i}_hi"][rows]) for i in range(3)),
                "prepared_forms": prep, "prepared_derivatives": dprep,
                "det_polynomials": TrigPolynomial(t["c0_lo"][box_rows], t["c0_hi"][box_rows],
                                                  harm, 6)}

    def _add(self, times, pose) -> None:
        B = self.funcs.backend
        (a, b, g), _ = trig_forms(B, self.funcs.problem.robot, pose)
        prep = B.prepare_trig_forms(a, b, g)
        dprep = B.prepare_trig_forms(b, -a, g * 0.0)
        m = times.size

        def sample(phi_lo, phi_hi):  # det M at the nodes, for each time: (m, N)
            N = phi_lo.size
            lo, hi = _over_nodes(prep, phi_lo, phi_hi)
            d_lo, d_hi = det_enclosure(np.ascontiguousarray(lo[:, :, :6, :].transpose(0, 1, 3, 2)),
                                       np.ascontiguousarray(hi[:, :, :6, :].transpose(0, 1, 3, 2)))
            return d_lo.reshape(m, N), d_hi.reshape(m, N)

        c0_lo, c0_hi, harm = trig_polynomials_from_samples(sample, 6)
        new = {"c0_lo": c0_lo, "c0_hi": c0_hi}
        for i, (f, name) in enumerate(zip((a, b, g), ("f0", "f1", "f2"))):
            new[f"{name}_lo"] = np.broadcast_to(np.asarray(f.lo, float), (m, 7, 6))
            new[f"{name}_hi"] = np.broadcast_to(np.asarray(f.hi, float), (m, 7, 6))
        for key, pf in (("p", prep), ("d", dprep), ("h", harm)):
            for i, arr in enumerate((pf.r_lo, pf.r_hi, pf.s_lo, pf.s_hi, pf.g_lo, pf.g_hi)):
                new[f"{key}{i}"] = np.asarray(arr, float)
        start = len(self.row)
        for k, v in new.items():
            self.table[k] = v.copy() if k not in self.table else np.concatenate([self.table[k], v])
        for i, t in enumerate(times.tolist()):
            self.row[t] = start + i


def _over_nodes(prep, phi_lo, phi_hi):
    """The prepared forms of m poses (m, 7, 6) over N thin φ: (m, N, 7, 6)."""
    P = PreparedForms(*(np.asarray(a)[:, None] for a in (prep.r_lo, prep.r_hi, prep.s_lo,
                                                          prep.s_hi, prep.g_lo, prep.g_hi)))
    return P.over(phi_lo[None, :, None, None], phi_hi[None, :, None, None])
