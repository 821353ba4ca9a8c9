"""What critera solves: a robot, a criterion, a pose or a trajectory, a load, settings.

The objects here are plain frozen dataclasses built by the loaders of
:mod:`critera.model.problem_files` (or by hand in scripts and tests).  Angles are in
radians everywhere in this module; the TOML files use degrees and the loaders
convert.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

from critera.errors import CriteraError, InputError
from critera.model.exact_numbers import (  # noqa: F401 - their home before, kept for importers
    _number,
    angle_to_radians,
    angle_to_radians_float,
    degrees_to_radians,
    exact_fraction,
    exact_rational,
    format_number,
    reduce_degrees,
    reduce_degrees_fraction,
)
from critera.model.robot import Robot, type_name

POSE_NAMES = ("x", "y", "z", "psi", "theta")
WRENCH_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")

# Defaults of the problem file (documented in docs/formats.md).
DEFAULT_SEED = 0
DEFAULT_WIDTH_MIN = 1e-7  # rad; undecided boxes narrower than this are dropped (ε_S)
DEFAULT_BACKEND = "numpy"
DEFAULT_T = (0.0, 1.0)
DEFAULT_DT = 0.01
DEFAULT_DT_MIN = 1e-4
#: the smooth law written to a program stays within this fraction above the optimal
#: law's largest certified bound (``law_slack``)
DEFAULT_LAW_SLACK = 0.05
#: The singularity threshold of a problem whose problem and robot files set neither
#: ``det_min`` nor ``det_rel_min``: ``|det J_n| ≥ 1e-4``, the scale-free measure of
#: docs/conventions.md ("A scale-free singularity measure"), the same on any robot in any unit.
DEFAULT_DET_REL_MIN = 1e-4
#: Most nominal steps of a trajectory ((T_end - T_start) / dt): what a 24 GB, 2-core
#: machine holds with every output (200,000 certified steps peak at 4.0 GB with --json
#: --csv --actuators, growing by about 12 kB a step: a million near 14 GB, estimated;
#: benchmarks/bench_many_steps.py, docs/formats.md).
MAX_STEPS = 1_000_000


#: the ways the smooth law can be built (``[trajectory] smooth_law``, ``--smooth-law``)
SMOOTH_LAWS = ("slack", "taut", "minimax")


def periodic_in_phi(criterion, wrench) -> bool:
    """True when a problem with this criterion and load is 2π-periodic in φ: neither uses
    φ itself (the kinematics depend on φ through cos φ and sin φ only)."""
    names = criterion.symbol_names() if isinstance(criterion, Criterion) else \
        {getattr(s, "name", None) for s in free_symbols(criterion.expr)}
    return "phi" not in names and not any(getattr(sym, "name", None) == "phi"
                                          for e in wrench.exprs.values() for sym in free_symbols(e))


def steps_error(T0: float, T1: float, dt: float) -> str | None:
    """Why ``[T0, T1]`` with steps of ``dt`` is too many steps, or None."""
    n = (T1 - T0) / dt
    if math.isfinite(n) and n <= MAX_STEPS:
        return None
    many = f"{n:.3g}" if math.isfinite(n) else "too many"
    return (f"T = [{format_number(T0)}, {format_number(T1)}] with dt = {format_number(dt)} "
            f"makes {many} steps; at most {MAX_STEPS:,} are accepted (what a 24 GB machine "
            "holds with every output; docs/formats.md)")


@dataclass(frozen=True)
class PartialPose:
    """Position of C and the tool axis angles ψ, θ (radians); φ is free."""

    x: float
    y: float
    z: float
    psi: float = 0.0
    theta: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {n: getattr(self, n) for n in POSE_NAMES}


@dataclass(frozen=True)
class Trajectory:
    """A tool path: ``exprs[name]`` for name in x y z psi theta, sympy in ``T``;
    or, for tabulated data (CL files), ``table`` (a
    :class:`critera.model.toolpath.ToolPathTable`, linear in T between its
    knots) and ``exprs`` empty.

    The path is followed for T in ``[T0, T1]``; the φ law is constant on steps
    of ``dt``, halved on failure down to ``dt_min``.  ``phi_rate_max`` (radians
    per unit T, None: no limit) bounds the rate of the smooth law
    (:mod:`critera.postsolve.smooth_law`); ``phi_accel_max`` (radians per unit T², None:
    none) is the acceleration it is checked against.

    ``time`` is the time base (docs/formats.md, *The path parameter T*):
    ``"parameter"`` (T is the path's own parameter, no seconds), ``"feed"`` (T is
    the time in seconds along the path, from the feeds of CL data) or ``"seconds"``
    (T already is time in seconds: a MAPLE path written in seconds, a CSV ``t``
    column).  With either of the last two one unit of T is one second.
    ``rapid_feed`` (length units per minute, None: not given) is the feed of APT
    ``RAPID`` moves.  ``smooth_law`` is how the smooth law is built: ``"slack"``
    (:mod:`critera.postsolve.slack_law`), ``"taut"`` or ``"minimax"``
    (:mod:`critera.postsolve.minimax_law`); None: the default (``"slack"``, or ``"taut"``
    for a problem not 2π-periodic in φ).
    """

    exprs: dict[str, Any]  # sympy expressions
    filename: str | None = None
    T0: float = DEFAULT_T[0]
    T1: float = DEFAULT_T[1]
    dt: float = DEFAULT_DT
    dt_min: float = DEFAULT_DT_MIN
    table: Any = None
    phi_rate_max: float | None = None
    phi_accel_max: float | None = None
    time: str = "parameter"
    rapid_feed: float | None = None
    #: how the smooth law is built (``[trajectory] smooth_law``): one of :data:`SMOOTH_LAWS`
    smooth_law: str | None = None
    #: the path tolerance (the robot's length unit; ``[trajectory] path_tolerance``, None:
    #: the default of :func:`critera.model.toolpath.default_path_tolerance`): APT ``CIRCLE``
    #: arcs are followed within it
    path_tolerance: float | None = None

    @property
    def in_seconds(self) -> bool:
        """True when T is time in seconds (``time`` is ``"feed"`` or ``"seconds"``)."""
        return self.time in ("feed", "seconds")

    def feed_at(self, T):
        """The programmed feed (length units per minute) of the move reaching each time
        ``T`` (array), nan where none is known; None when the path has no feeds."""
        if self.table is None:
            return None
        return self.table.feed_at(T, self.rapid_feed)

    @property
    def n_steps(self) -> int:
        """Number of nominal steps of ``dt`` that tile ``[T0, T1]`` (the last may be shorter)."""
        return max(1, math.ceil((self.T1 - self.T0) / self.dt - 1e-9))


@dataclass(frozen=True)
class Wrench:
    """The external wrench (Fx, Fy, Fz, Mx, My, Mz) on the platform, base frame, about C.

    ``exprs`` has all six keys; each value is an exact number (a ``Fraction`` of the
    decimal written, or a sympy number) for a constant load, or a sympy expression in
    ``T`` and the pose symbols ``x y z psi theta phi`` when read from a MAPLE wrench file.
    """

    exprs: dict[str, Any]
    filename: str | None = None

    @classmethod
    def zero(cls) -> "Wrench":
        return cls({n: Fraction(0) for n in WRENCH_NAMES}, None)

    @classmethod
    def constant(cls, values: dict[str, float], filename: str | None = None) -> "Wrench":
        """A constant wrench from numbers (missing components are 0)."""
        exprs = {n: _number(values.get(n, 0)) for n in WRENCH_NAMES}
        return cls(exprs, filename)

    @property
    def is_constant(self) -> bool:
        """True when no component depends on time or on the pose."""
        return all(not free_symbols(e) for e in self.exprs.values())

    def values(self) -> tuple[float, ...]:
        """The six components as floats (only for a constant wrench)."""
        if not self.is_constant:
            raise ValueError("the wrench depends on T or on the pose")
        return tuple(float(self.exprs[n]) for n in WRENCH_NAMES)


def free_symbols(e) -> set:
    """The free symbols of ``e``: a sympy expression's, none for a plain number."""
    return set(getattr(e, "free_symbols", ()))


@dataclass(frozen=True, eq=False)
class Criterion:
    """The parsed criteria file: its text, sympy expression and the symbols it uses.

    ``compiled`` (not an argument: set by the loader, and dropped by
    ``dataclasses.replace``) is its :class:`critera.model.criterion_cache.CriterionForm`,
    what the pose path reads instead of ``expr`` (None: the expression itself is compiled).
    Two criteria are equal when their text, expression, symbols, file and definitions are.
    """

    text: str
    expr: Any  # a sympy expression
    symbols_used: Any  # names (or sympy Symbols) as reported by the DSL
    filename: str | None = None
    definitions: dict = field(default_factory=dict)
    compiled: Any = field(default=None, init=False, repr=False)

    def _fields(self) -> tuple:
        return (self.text, self.expr, self.symbols_used, self.filename, self.definitions)

    def __eq__(self, other):
        if not isinstance(other, Criterion):
            return NotImplemented
        return self is other or self._fields() == other._fields()

    __hash__ = None  # as before: its definitions are a dict

    def __str__(self) -> str:
        return self.compiled.label if self.compiled is not None else str(self.expr)

    def form(self, functions):
        """The compiler form of the criterion (:func:`critera.compiler.form_of`): the
        cached one where the loader set ``compiled``, else that of ``expr``."""
        if self.compiled is not None:
            return self.compiled.form
        from critera.compiler import form_of

        return form_of(self.expr, functions)

    def symbol_names(self) -> set:
        """The names of the symbols the expression depends on."""
        if self.compiled is not None:
            from critera.compiler import form_symbols

            return set(form_symbols(self.compiled.form))
        return {s.name for s in free_symbols(self.expr)}


@dataclass(frozen=True)
class CompareLaw:
    """A reference law φ(T, ψ, θ) to compare the optimal law with.

    ``expr`` is a sympy expression in ``T``, ``psi``, ``theta`` (radians);
    ``label`` is how reports name it ("φ = -10°", "φ = -p"); ``source`` is
    where it was written (``FILE:LINE``).
    """

    label: str
    expr: Any  # a sympy expression
    source: str = ""

    @property
    def is_constant(self) -> bool:
        return not free_symbols(self.expr)

    def form(self, functions):
        """The compiler form of the law (:func:`critera.compiler.form_of`)."""
        from critera.compiler import form_of

        return form_of(self.expr, functions)

    @classmethod
    def from_degrees(cls, value: float, source: str = "", label: str | None = None) -> "CompareLaw":
        """φ = value° exactly: ``r·π/180`` with ``r ≡ value (mod 360)`` an exact rational
        (an :class:`AngleLaw`: no sympy until its ``expr`` is read)."""
        return AngleLaw(label or f"φ = {format_number(value)}°", reduce_degrees_fraction(value) / 180,
                        source)


class AngleLaw(CompareLaw):
    """The constant law ``φ = ratio·π`` (``ratio`` a ``Fraction``): its form is written
    without sympy, the one :func:`critera.compiler.form_of` gives of ``expr`` (the sympy
    ``Rational(ratio)·π``, built when first read), so it computes the same floats."""

    def __init__(self, label: str, ratio: Fraction, source: str = ""):
        object.__setattr__(self, "ratio", Fraction(ratio))
        super().__init__(label, None, source)

    @property
    def expr(self):
        e = self.__dict__.get("_expr")
        if e is None:
            import sympy

            e = sympy.Rational(self.ratio.numerator, self.ratio.denominator) * sympy.pi
            self.__dict__["_expr"] = e
        return e

    @expr.setter
    def expr(self, value):
        if value is not None:
            self.__dict__["_expr"] = value

    @property
    def is_constant(self) -> bool:
        return True

    def form(self, functions):
        q = self.ratio
        pi = ("const", "pi")
        if q == 0:
            return ("const", (0, 1))
        if q == 1:
            return pi
        if q == -1:
            return ("neg", (pi,))
        return ("mul", (("const", (q.numerator, q.denominator)), pi))

    def __reduce__(self):
        return (AngleLaw, (self.label, self.ratio, self.source))


# -- settings validation (shared by the loader and with_overrides) -----------


def setting_error(name: str, value: Any) -> str | None:
    """Why ``value`` is not a valid value for setting ``name``, or None if it is."""
    if name == "seed":
        if isinstance(value, bool) or not isinstance(value, int):
            got = format_number(value) if isinstance(value, float) else type_name(value)
            return f"'seed' must be an integer, got {got}"
        if value < 0:
            return f"'seed' must be >= 0, got {value}"
        if value >= 2**64:
            return "'seed' must be below 2^64"
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"'{name}' must be a number, got {type_name(value)}"
    if not math.isfinite(value):
        return f"'{name}' must be a finite number, got {value}"
    if name == "law_slack" and value < 0:
        return (f"'law_slack' (the smooth law's allowance above the optimal law's largest "
                f"bound, a fraction: 0.05 is 5 %) must be >= 0, got {format_number(value)}")
    if name in ("accuracy", "det_min", "det_rel_min", "width_min", "dt", "dt_min") and value <= 0:
        meaning = {
            "accuracy": "the accuracy ε",
            "det_min": "the singularity threshold on |det M|",
            "det_rel_min": "the scale-free singularity threshold on |det J_n|",
            "width_min": "the smallest box width, in radians",
            "dt": "the time step",
            "dt_min": "the smallest time step",
        }[name]
        return f"'{name}' ({meaning}) must be > 0, got {format_number(value)}"
    return None


@dataclass(frozen=True)
class Problem:
    """A pose or a trajectory problem (exactly one of ``pose`` and ``trajectory`` is set).

    ``extra`` holds the problem file's additional tables (for plugins).

    The singularity constraint is ``|det M| ≥ det_min`` when ``det_min > 0`` and
    ``|det J_n| ≥ det_rel_min`` when ``det_rel_min > 0`` (docs/conventions.md); a problem
    loaded from files has exactly one of them > 0 and the other 0.0.

    ``registry`` is the :class:`~critera.plugin.manager.Registry` the problem was read
    against (its quantities, functions, constraints, backends): what evaluates it
    (:func:`problem_registry`).  It takes no part in comparisons and pickles as a
    reference to the default registry of the process that unpickles it.
    """

    path: Path | None
    robot: Robot
    criterion: Criterion
    accuracy: float
    det_min: float
    seed: int = DEFAULT_SEED
    width_min: float = DEFAULT_WIDTH_MIN
    pose: PartialPose | None = None
    trajectory: Trajectory | None = None
    wrench: Wrench = field(default_factory=Wrench.zero)
    compare: list[CompareLaw] = field(default_factory=list)
    backend: str = DEFAULT_BACKEND
    extra: dict = field(default_factory=dict)
    #: the ``[placement]`` table (:class:`critera.model.placement.Placement`), already
    #: applied to ``pose`` / ``trajectory``; kept for reports (None: none given)
    placement: Any = None
    #: the scale-free singularity threshold on |det J_n| (0.0: not used)
    det_rel_min: float = 0.0
    #: the plugins' registry the problem was read against (None: built by hand)
    registry: Any = field(default=None, compare=False, repr=False)
    #: a hard limit on the criterion, a constraint like the others (None: none)
    criterion_max: float | None = None
    #: the ``[tool]`` table (:class:`critera.model.tool.Tool`), already applied to
    #: ``pose`` / ``trajectory`` (their x y z are the platform origin C); None: none given,
    #: the CL points are C
    tool: Any = None
    #: how far above the optimal law's largest certified bound the smooth law written
    #: to a program may go, as a fraction of it (0.05: 5 %)
    law_slack: float = DEFAULT_LAW_SLACK

    @property
    def singularity_threshold(self) -> tuple[str, float]:
        """``("det_rel_min", value)`` when the scale-free threshold is in force, otherwise
        ``("det_min", value)``: the name and value the reports print."""
        if self.det_rel_min > 0 and not self.det_min > 0:
            return "det_rel_min", float(self.det_rel_min)
        return "det_min", float(self.det_min)

    def __post_init__(self):
        if (self.pose is None) == (self.trajectory is None):
            raise ValueError("a Problem needs exactly one of pose and trajectory")

    @property
    def kind(self) -> str:
        """``"pose"`` or ``"trajectory"``."""
        return "pose" if self.pose is not None else "trajectory"

    def with_overrides(
        self,
        accuracy: float | None = None,
        det_min: float | None = None,
        seed: int | None = None,
        dt: float | None = None,
        det_rel_min: float | None = None,
        criterion_max: float | None = None,
        law_slack: float | None = None,
    ) -> "Problem":
        """A copy with command-line overrides (``--accuracy``, ``--det-min``, ``--seed``,
        ``--dt``, ``--criterion-max``, ``--law-slack``).

        ``det_min`` replaces the files' singularity threshold, whichever it was, by an
        absolute one (``det_rel_min`` becomes 0); ``det_rel_min`` likewise by a scale-free
        one.  Values are validated like the file's; a bad one raises
        :class:`InputError` naming the option.  ``dt`` is ignored for a pose
        problem.
        """
        changes: dict[str, Any] = {}
        for name, value, option in (
            ("accuracy", accuracy, "--accuracy"),
            ("det_min", det_min, "--det-min"),
            ("det_rel_min", det_rel_min, "--det-rel-min"),
            ("seed", seed, "--seed"),
            ("criterion_max", criterion_max, "--criterion-max"),
            ("law_slack", law_slack, "--law-slack"),
        ):
            if value is None:
                continue
            if name != "seed" and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            err = setting_error(name, value)
            if err:
                raise InputError(f"{option}: {err}", "<command line>")
            changes[name] = value
            if name == "det_min":
                changes["det_rel_min"] = 0.0
            elif name == "det_rel_min":
                changes["det_min"] = 0.0
        if dt is not None and self.trajectory is not None:
            dt = float(dt) if isinstance(dt, int) and not isinstance(dt, bool) else dt
            err = setting_error("dt", dt)
            if err:
                raise InputError(f"--dt: {err}", "<command line>")
            if dt < self.trajectory.dt_min:
                raise InputError(
                    f"--dt: 'dt' ({format_number(dt)}) must be >= 'dt_min' "
                    f"({format_number(self.trajectory.dt_min)}) of the problem file",
                    "<command line>",
                )
            tr = self.trajectory
            err = steps_error(tr.T0, tr.T1, dt)
            if err:
                raise InputError(f"--dt: {err}", "<command line>")
            changes["trajectory"] = dataclasses.replace(tr, dt=dt)
        return dataclasses.replace(self, **changes)


def problem_registry(problem, registry=None):
    """The registry to evaluate ``problem`` with: ``registry`` when given, else the one
    the problem was read against (:attr:`Problem.registry`).  A problem built by hand
    without one is a :class:`~critera.errors.CriteraError` (no global is consulted)."""
    if registry is not None:
        return registry
    found = problem.registry
    if found is None:
        raise CriteraError("this problem has no plugin registry: load it with "
                           "critera.api.load_problem, or build it with registry= (the "
                           "default one is critera.api.default_registry)")
    return found
