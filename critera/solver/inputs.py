"""Checks of a problem's numbers before a solve: a pose or a tool path that floating
point cannot follow is an input error naming the culprit, not a search that never ends.

:func:`check_path` samples the partial pose (the tool path at the step grid's times
and midpoints) and its leg lengths at φ = 0 in point arithmetic.  A coordinate that
is not a real number (``sqrt(0.5 - T)`` past T = 0.5) or overflows (``exp(1000*T)``,
``x = 1e308``) at a sampled time, or legs whose length overflows, make an
:class:`~critera.errors.InputError` (exit code 2) that says which coordinate, at
which T, in which file.  Sampling proves nothing between the samples; the solver's
interval enclosures stay rigorous there whatever this check saw.
"""

from __future__ import annotations

import numpy as np

from critera.errors import InputError
from critera.intervals.fpstate import quiet

#: Most times sampled along a path (the grid's boundaries and midpoints, thinned).
MAX_PATH_SAMPLES = 20_001
_NAMES = {"x": "x", "y": "y", "z": "z", "psi": "ψ (p)", "theta": "θ (t)"}


def _sample_times(tr) -> np.ndarray:
    n = min(2 * tr.n_steps + 1, MAX_PATH_SAMPLES)
    T = np.linspace(tr.T0, tr.T1, n)
    T[-1] = tr.T1
    return T


def check_path(funcs) -> None:
    """Raise :class:`InputError` when the partial pose is not a finite number, or the
    legs' lengths overflow, at a sampled time (or at the fixed pose)."""
    problem = funcs.problem
    tr = problem.trajectory
    T = np.zeros(1) if tr is None else _sample_times(tr)
    filename = str(problem.path) if problem.path else None
    if tr is not None:
        filename = tr.filename or filename
    with quiet():
        pose = funcs.partial_pose_point(T)
        for key, values in pose.items():
            bad = ~np.isfinite(values)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                what = "is not a real number" if np.isnan(values[i]) else "overflows"
                at = "" if tr is None else f" at T = {T[i]:.6g}"
                hint = "" if tr is None else (
                    f"; the tool path must be defined on the whole T range "
                    f"[{tr.T0:g}, {tr.T1:g}]")
                raise InputError(f"the partial pose's {_NAMES[key]} {what}{at} "
                                 f"({values[i]}){hint}", filename)
        rho = np.asarray(funcs.point_context(np.zeros(T.size), T if tr is not None else None).rho,
                         float)
    bad = ~np.isfinite(rho).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        at = "" if tr is None else f" at T = {T[i]:.6g}"
        coords = ", ".join(f"{k} = {float(v[i]):.6g}" for k, v in pose.items()
                           if k in ("x", "y", "z"))
        raise InputError(f"the leg lengths overflow the floating-point range{at} ({coords}): "
                         "the pose is too far from the base for any certified bound", filename)
