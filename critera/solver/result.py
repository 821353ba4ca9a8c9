"""Results of the solvers and their JSON form (docs/formats.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from critera.solver.bnb.closing import Status


def _num(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class PoseAnswer:
    """The certified answer at one pose.

    Every φ of ``phi_range`` is feasible and its criterion ≤ ``upper_bound``;
    ``lower_bound`` ≤ the criterion of every feasible φ, the dropped undecided
    slivers (of total width ``dropped_width`` rad) included.  ``value`` is the
    (uncertified, point-arithmetic) criterion at ``phi``.
    """

    phi: float | None
    phi_range: tuple[float, float] | None
    value: float | None
    lower_bound: float | None
    upper_bound: float | None
    boxes: int
    dropped_width: float = 0.0
    iterations: int = 0
    #: per constraint left undecided on the dropped slivers: the width (rad) it was
    #: undecided on (a sliver undecided for two counts for both) and the φ (rad) of the
    #: first such sliver
    dropped_by: dict | None = None
    dropped_near: dict | None = None
    #: when the bracket closes only outside the dropped slivers (status not_closed):
    #: the lower bound over the rest of the feasible set; None otherwise
    lower_bound_outside_slivers: float | None = None
    #: with tolerances (:mod:`critera.postsolve.tolerance_bounds`): the criterion of every
    #: robot within them, at every pose within the tracking box, is at most this on
    #: ``phi_range`` (the bracket above is the nominal robot's); None: none given
    upper_bound_tolerances: float | None = None

    def to_json(self) -> dict:
        return _with_tolerance_bound(self, {
            "phi": _num(self.phi),
            "phi_range": None if self.phi_range is None else [float(v) for v in self.phi_range],
            "value": _num(self.value),
            "lower_bound": _num(self.lower_bound),
            "upper_bound": _num(self.upper_bound),
            "boxes": int(self.boxes),
            "dropped_width": float(self.dropped_width),
            "dropped_by": {k: float(v) for k, v in (self.dropped_by or {}).items()},
            "dropped_near_phi": {k: float(v) for k, v in (self.dropped_near or {}).items()},
            "lower_bound_outside_slivers": _num(self.lower_bound_outside_slivers),
        })


@dataclass
class TrajectoryStep:
    """The certified answer on one step ``[t0, t1]`` of a trajectory (docs/solver.md).

    When ``status == "ok"``: every φ of ``phi_range`` is feasible at every T of
    the step and ``C(T, φ) ≤ upper_bound`` there; ``lower_bound`` ≤ the best
    constant φ's worst criterion over the step (outside the dropped undecided
    slivers); ``upper_bound − lower_bound ≤ accuracy``.  These hold for the φ of
    ``phi_range − 2π·turns`` (the certified representative, in ``[-π, π]``; ``turns``
    is 0 as the solver returns the step, and set when the steps are lifted to the
    continuous branch, :mod:`critera.postsolve.unwrap`): the same poses.  When ``"failed"``,
    ``reason`` says why (which constraint; for the workspace, which legs and
    which limit) and the other fields are None.  ``value`` is the sampled
    (uncertified) worst criterion at ``phi`` over the step.
    """

    t0: float
    t1: float
    phi: float | None
    phi_range: tuple[float, float] | None
    lower_bound: float | None
    upper_bound: float | None
    status: str  # "ok" or "failed"
    reason: str | None = None
    boxes: int = 0
    dropped_width: float = 0.0
    value: float | None = None
    # wider certified ranges around phi, for smoothing the law (None when not computed):
    # every φ of ``optimal_range`` is feasible on the whole step with C ≤ lower_bound +
    # accuracy (ε-optimal); every φ of ``feasible_range`` is feasible on the whole step
    # with C ≤ ``feasible_upper``
    optimal_range: tuple[float, float] | None = None
    feasible_range: tuple[float, float] | None = None
    feasible_upper: float | None = None
    #: per constraint left undecided on the step's dropped slivers, their φ-width (rad);
    #: None when nothing was dropped
    dropped_by: dict | None = None
    #: the multiple of 2π added to the certified representative (in [-π, π]) to put
    #: ``phi`` and the three ranges on the continuous branch
    #: (:func:`critera.postsolve.unwrap.lift_steps`); 0 as the solver returns the step
    turns: int = 0
    #: False for a span a limit or an interrupt left unsolved (the run stopped before
    #: it: nothing was tried there), True for every step the solver settled
    solved: bool = True
    #: with tolerances (:mod:`critera.postsolve.tolerance_bounds`): the criterion of every
    #: robot within them, at every pose within the tracking box, is at most this for every
    #: φ of ``phi_range`` at every T of the step; None: none given
    upper_bound_tolerances: float | None = None

    def to_json(self) -> dict:
        return _with_tolerance_bound(self, {
            "t0": float(self.t0),
            "t1": float(self.t1),
            "phi": _num(self.phi),
            "phi_range": None if self.phi_range is None else [float(v) for v in self.phi_range],
            "lower_bound": _num(self.lower_bound),
            "upper_bound": _num(self.upper_bound),
            "status": self.status,
            "reason": self.reason,
            "boxes": int(self.boxes),
            "dropped_width": float(self.dropped_width),
            "optimal_range": _range(self.optimal_range),
            "feasible_range": _range(self.feasible_range),
            "feasible_upper": _num(self.feasible_upper),
            "dropped_by": None if self.dropped_by is None else {
                k: float(v) for k, v in self.dropped_by.items()},
            "turns": int(self.turns),
        })


def _with_tolerance_bound(answer, d: dict) -> dict:
    """``d`` with ``upper_bound_tolerances`` where the answer has one (the JSON of a run
    without tolerances is unchanged)."""
    if answer.upper_bound_tolerances is not None:
        d["upper_bound_tolerances"] = float(answer.upper_bound_tolerances)
    return d


def _range(r):
    return None if r is None else [float(v) for v in r]


@dataclass
class Comparison:
    """A reference law against the optimal one (sampled, not certified)."""

    law: str
    feasible: bool
    min_diff: float | None
    max_diff: float | None
    A_o: float | None
    A_f: float | None
    gain_percent: float | None
    samples: int = 1
    #: an infeasible law: the first sample where it fails (None for a pose), the
    #: constraint that fails there (or "criterion" where the criterion is not finite)
    #: and why (the constraint's explanation)
    infeasible_T: float | None = None
    infeasible_by: str | None = None
    infeasible_why: str | None = None

    def to_json(self) -> dict:
        return {"law": self.law, "feasible": bool(self.feasible), "min_diff": _num(self.min_diff),
                "max_diff": _num(self.max_diff), "A_o": _num(self.A_o), "A_f": _num(self.A_f),
                "gain_percent": _num(self.gain_percent), "sampled": True,
                "samples": int(self.samples), "infeasible_at_T": _num(self.infeasible_T),
                "infeasible_by": self.infeasible_by, "infeasible_why": self.infeasible_why}


@dataclass
class LawSamples:
    """One comparison law sampled along the path (arrays of the shape of ``T``)."""

    label: str
    phi: np.ndarray  # rad
    crit: np.ndarray  # point criterion (nan where not finite)
    feasible: np.ndarray  # bool, point feasibility


@dataclass
class TrajectorySamples:
    """The dense (uncertified) sampling of a trajectory behind the comparisons and plots.

    ``T`` holds ``samples_per_step`` times of each step, ends included, step by
    step in order (a step boundary appears twice: once per step).  ``step`` is the
    index of each sample's step and ``ok`` whether that step is certified; the
    optimal law is ``phi_opt`` (the step's φ, nan on failed steps, where
    ``crit_opt`` is nan and ``feasible_opt`` False).
    """

    T: np.ndarray
    step: np.ndarray  # int, index into Result.steps
    ok: np.ndarray  # bool, the sample's step is certified
    phi_opt: np.ndarray  # rad
    crit_opt: np.ndarray
    feasible_opt: np.ndarray
    laws: list[LawSamples] = field(default_factory=list)
    #: the smooth law at the same samples (None when not computed)
    smooth: LawSamples | None = None
    #: the ``turns`` of each sample's step (None: all 0): the per-step laws are
    #: evaluated at ``phi − 2π·turns``, the certified representative
    turns: np.ndarray | None = None


@dataclass
class Result:
    """What ``critera solve`` reports; ``to_json()`` is the docs/formats.md contract."""

    kind: str
    status: str  # "ok", "partial", "infeasible"
    criterion: str
    accuracy: float
    elapsed_s: float
    pose: PoseAnswer | None = None
    steps: list | None = None
    comparisons: list[Comparison] = field(default_factory=list)
    reason: str | None = None
    det_min: float | None = None
    seed: int | None = None
    #: the scale-free singularity threshold on |det J_n| (None or 0: det_min was used)
    det_rel_min: float | None = None
    backend: str = "numpy"
    stopped: str | None = None  # why the run stopped early (interrupt or a limit), or None
    interrupted: bool = False  # stopped by Ctrl-C / SIGTERM (exit code 130)
    #: the smooth φ law of a trajectory (:class:`critera.postsolve.smooth_law.SmoothLaw`), None for a pose
    smooth: object | None = None
    #: the sampling behind the comparisons of a trajectory (for plots; not in the JSON)
    samples: TrajectorySamples | None = field(default=None, repr=False, compare=False)
    #: per law ("optimal", "smooth"): its turns at the step boundaries
    #: (:class:`critera.postsolve.turns.Turn`), None for a pose
    turns: dict | None = None
    #: where the smooth law breaks what a program needs
    #: (:class:`critera.postsolve.law_checks.LawFailure`; empty: none, or a pose)
    law_failures: list = field(default_factory=list)
    #: a pose refused under the robot's tolerances but certified for the nominal robot: the
    #: largest scale of the tolerance box that still certifies it (None: not computed; not
    #: in the JSON, the provenance records it)
    tolerance_scale: float | None = field(default=None, repr=False, compare=False)

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return 130
        return 0 if self.status == Status.OK else 1

    def to_json(self) -> dict:
        from critera import __version__

        return {
            "critera_version": __version__,
            "kind": self.kind,
            "status": self.status,
            "criterion": self.criterion,
            "accuracy": float(self.accuracy),
            "elapsed_s": float(self.elapsed_s),
            "pose": None if self.pose is None else self.pose.to_json(),
            "steps": None if self.steps is None else [s.to_json() for s in self.steps],
            "comparisons": [c.to_json() for c in self.comparisons],
            "smooth_law": None if self.smooth is None else self.smooth.to_json(),
            "turns": None if self.turns is None else {
                law: _turns_json(t) for law, t in self.turns.items()},
            "smooth_law_failures": [f.to_json() for f in self.law_failures],
            "reason": self.reason,
            "det_min": self.det_min,
            "det_rel_min": self.det_rel_min,
            "seed": self.seed,
            "backend": self.backend,
            "stopped": self.stopped,
        }


def _turns_json(turns) -> dict:
    """A law's turns (:class:`critera.postsolve.turns.Turn`): how many were checked and
    proved feasible, and every turn that was not (infeasible or undecided)."""
    return {"checked": len(turns), "feasible": sum(t.verdict == "feasible" for t in turns),
            "not_feasible": [t.to_json() for t in turns if t.verdict != "feasible"]}
