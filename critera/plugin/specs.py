"""The records plugins register: quantities, constraints, DSL functions, backends, loaders,
post-processors (and how their programs are read back).

A plugin never touches the registries directly: it implements a ``register_*``
hook (see :mod:`critera.plugin.hookspecs`) and calls ``register(record)`` with
one of the dataclasses below.  The core (compiler, kinematics, solver) only ever
reads these records from :class:`critera.plugin.manager.Registry`.

Tri-state answers (constraint classification, interval comparisons) are int8
arrays with the values of :mod:`critera.intervals.compare`:
``TRUE = 1`` (certainly), ``FALSE = -1`` (certainly not), ``UNDECIDED = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np


@dataclass(frozen=True)
class Quantity:
    """A name usable in criteria files (``tau1``, ``rho3``, ``det``, ``x`` …).

    ``point(ctx)`` returns a float array of shape ``(n,)`` for a
    :class:`critera.kinematics.PointContext` of ``n`` poses.  ``interval(ictx)``
    returns an interval (of the context's backend) of shape ``(n,)`` that
    contains the quantity for every pose of each of the ``n`` boxes of a
    :class:`critera.kinematics.IntervalContext`.  Both may use the context's
    cached kinematic intermediates (legs, M, τ …) so nothing is computed twice.
    ``robot_tables`` / ``problem_tables`` name the tables of the robot / problem
    file the quantity reads (see :class:`Constraint`).
    """

    name: str
    point: Callable[[Any], Any]
    interval: Callable[[Any], Any]
    description: str = ""
    aliases: tuple[str, ...] = ()
    unit: str = ""
    robot_tables: tuple[str, ...] = ()
    problem_tables: tuple[str, ...] = ()


@dataclass(frozen=True)
class Constraint:
    """A feasibility condition every pose of the answer must satisfy.

    ``point(ctx)`` -> bool array ``(n,)``: satisfied at each pose.
    ``classify(ictx)`` -> int8 array ``(n,)``: ``1`` certainly satisfied on the
    whole box, ``-1`` certainly violated on the whole box, ``0`` undecided.
    ``explain(ctx, i)`` -> a sentence saying why pose ``i`` violates it (which
    legs, which limit).
    ``explain_box(ictx, i)`` (optional) -> a sentence saying what the enclosures show
    on box ``i`` (the pair, the leg, the bounds): the reason ``critera verify`` gives for
    a segment's s-box proved violated or left undecided (None: the name only).
    ``enabled(problem)`` says whether the constraint applies to a problem (a
    plugin constraint can depend on a table of the robot or problem file).
    ``costly``: see the field.
    ``robot_tables`` / ``problem_tables`` name the tables of the robot / problem
    file it reads (``("joints",)``): a table that no loaded plugin declares is an
    input error (:mod:`critera.plugin.tables`), so a file never asks in vain.
    """

    name: str
    point: Callable[[Any], Any]
    classify: Callable[[Any], Any]
    explain: Callable[[Any, int], str]
    description: str = ""
    enabled: Callable[[Any], bool] = field(default=lambda problem: True)
    robot_tables: tuple[str, ...] = ()
    problem_tables: tuple[str, ...] = ()
    explain_box: Callable[[Any, int], str] | None = None
    #: a point check that costs more than the others: a problem's feasibility test of
    #: many poses (:meth:`critera.evaluation.ProblemFunctions.feasible_point`) runs it
    #: only at the poses every other constraint leaves feasible (the same answer)
    costly: bool = False


class StatesSoFar:
    """The states of the constraints already classified on a context's boxes, given to
    the next constraint as ``ictx.states_so_far`` by the callers that classify the
    constraints in order (the solver's bounder, ``verify``): ``names`` (a tuple, in the
    order they were classified) and ``states`` (int8 ``(n, len(names))``, read-only;
    column ``i``: the states of ``names[i]`` on every box of the context, answers proved
    on a parent box included).  Guarantee: each state is a valid answer of that
    constraint on that box (``1`` proved, ``-1`` proved violated, ``0`` undecided).
    A constraint may use them (a box another constraint proves violated is infeasible
    whatever it answers there) and must not rely on them being present.  ``todo`` (bool
    ``(n,)``, read-only, or None: every box): the boxes whose answer the caller keeps for
    the constraint being classified (the others have it proved on a parent box); there a
    constraint may answer ``0`` without enclosing anything."""

    def __init__(self, names, states, todo=None):
        self.names = tuple(names)
        view = np.asarray(states).view()
        view.flags.writeable = False
        self.states = view
        if todo is not None:
            todo = np.asarray(todo, bool).view()
            todo.flags.writeable = False
        self.todo = todo

    def get(self, name):
        """The states ``(n,)`` of constraint ``name``, or None where it was not classified
        before."""
        if name not in self.names:
            return None
        return self.states[:, self.names.index(name)]


def classify_in_order(constraints, ictx, states, todo=None):
    """Classify ``constraints`` in order on the boxes of ``ictx``, filling ``states``
    (int8 ``(n, k)``) column by column where ``todo`` (bool ``(n, k)``, default every box)
    and keeping the entries elsewhere; before each constraint, ``ictx.states_so_far``
    holds the columns filled so far and the boxes to do (:class:`StatesSoFar`; set back
    to None at the end).  A constraint with no box to do is not called.  Returns
    ``states``."""
    names = [c.name for c in constraints]
    n = states.shape[0]
    try:
        for j, c in enumerate(constraints):
            need = np.ones(n, bool) if todo is None else todo[:, j]
            if not need.any():
                continue
            try:
                ictx.states_so_far = StatesSoFar(names[:j], states[:, :j],
                                                 None if todo is None else need)
            except AttributeError:  # a context that takes no attribute: nothing handed on
                pass
            new = np.broadcast_to(np.asarray(c.classify(ictx), np.int8), (n,))
            states[:, j] = np.where(need, new, states[:, j])
    finally:  # the context may be used again: nothing handed on outside this loop
        if getattr(ictx, "states_so_far", None) is not None:
            ictx.states_so_far = None
    return states


@dataclass(frozen=True)
class DSLFunction:
    """A function callable in criteria and MAPLE files (``abs``, ``Max``, …).

    ``build(*args)`` turns the parsed sympy arguments into a sympy expression.
    When ``build`` produces an expression whose head (``expr.func``) is not one
    the compiler knows (Add, Mul, Pow, Abs, Max, Min, exp, log, sin, cos, tan,
    atan), ``head`` names that head and ``point`` / ``interval`` implement it:
    ``point(*arrays)`` on float arrays and ``interval(backend, *intervals)`` on
    intervals, rigorously (the result must contain every point value).
    ``max_args=None`` means variadic.

    ``derivative(*args)`` (with ``head`` only): the partial derivatives of the function
    with respect to each of its arguments, a sequence of sympy expressions of ``args``
    built from heads the compiler knows (or other plugin heads).  With it, a tool path or
    wrench using the function keeps its mean-value form in T (tighter bounds); without
    it, that form is left out — the bounds stay rigorous, only looser — and the run says
    so in a note.  A function built from known heads needs none: sympy differentiates it.
    """

    name: str
    min_args: int
    max_args: int | None
    build: Callable[..., Any]
    description: str = ""
    aliases: tuple[str, ...] = ()
    head: Any = None
    point: Callable[..., Any] | None = None
    interval: Callable[..., Any] | None = None
    derivative: Callable[..., Sequence[Any]] | None = None


@dataclass(frozen=True)
class IntervalBackend:
    """An interval arithmetic implementation the compiler and kinematics run on.

    ``module`` exposes the operations listed in ``REQUIRED_OPS`` (see
    :mod:`critera.intervals.backend`); all of them must be rigorous (outward
    rounding, elementary functions widened beyond their error).

    A backend that is costly to build (one that imports a large library) is registered
    by its builder instead: ``IntervalBackend(name, description=..., build=f)``, with
    ``module`` left None and ``f()`` returning the backend.  The core calls ``f`` once
    per registry, the first time a problem or option asks for ``name``
    (:meth:`critera.plugin.manager.Registry.backend`), never at registration: a run
    that does not select it never imports what ``f`` imports.  Exactly one of
    ``module`` and ``build`` is given.
    """

    name: str
    module: Any = None
    description: str = ""
    build: Callable[[], Any] | None = None

    @property
    def lazy(self) -> bool:
        """Whether the backend is built on first use (registered by its ``build``)."""
        return self.module is None


@dataclass(frozen=True)
class Loader:
    """Reads one kind of user file (``kind`` is ``"robot"`` or ``"trajectory"``).

    ``load(path)`` returns the model object (raising
    :class:`critera.errors.InputError` on bad input) for files whose name ends
    with one of ``extensions``; with ``takes_registry=True`` it is called as
    ``load(path, registry)`` with the :class:`~critera.plugin.manager.Registry` the
    problem is read against (its quantities, functions and the tables plugins read).
    ``builtin`` marks critera's own loaders (only the built-in plugins may set it):
    a file that a loader not built in claims is that plugin's to judge, not checked
    against the built-in file kinds.
    """

    name: str
    kind: str
    extensions: Sequence[str]
    load: Callable[..., Any]
    description: str = ""
    takes_registry: bool = False
    builtin: bool = False


def parenthesised(text: str) -> str:
    """``text`` as an RS274/NGC comment: ``(text)``, with any parenthesis in it made a
    bracket (a comment cannot nest)."""
    return "(" + str(text).replace("(", "[").replace(")", "]") + ")"


@dataclass(frozen=True)
class Reader:
    """How the programs of a post are read back, as the controller reads them
    (``critera verify PROGRAM --post NAME``, ``critera solve … --gcode OUT --verify``;
    see :mod:`critera.verify`).

    ``axes``: the six axis letters of a motion block, in the order of the controller's
    world coordinates (``"XYZABC"``).  ``coordinates``: what those six numbers are,
    which fixes how the controller interpolates between two blocks; the verifier
    knows ``"xyz-rpy"``: x y z of the platform origin in the base frame (program
    length units) and roll, pitch, yaw in degrees with ``R = Rz(C)·Ry(B)·Rx(A)``,
    all six linear in the block's parameter (LinuxCNC with ``genhexkins``).  The
    program is read by critera's RS274/NGC reader (modal G0/G1, G20/G21, G90/G91, F,
    comments, line numbers); ``ignored`` lists further word letters the controller
    accepts and that move nothing (``"ST"``: spindle speed, tool number).
    """

    axes: str
    coordinates: str = "xyz-rpy"
    ignored: str = "ST"


@dataclass(frozen=True)
class Post:
    """A post-processor: turns a certified φ law into a program for a controller
    (``critera solve … --gcode OUT --post NAME``; see :mod:`critera.postsolve.gcode`).

    ``block(b, program)`` returns the text of one motion block for the
    :class:`critera.postsolve.gcode.Block` ``b`` (a step boundary with a certified φ);
    ``comment(text)`` one comment line; ``preamble(program)`` /
    ``postamble(program)`` the lines written after the header / at the end (lists of
    strings).  The core writes the header (as comments), calls ``block`` for every
    certified boundary in order, and comments out the failed spans itself: a post
    never sees a boundary without a certified φ.  ``reader`` (a :class:`Reader`, None:
    none) says how its programs are read back for ``critera verify``: a post that
    writes a dialect should also read it.  ``record(rec, program)`` (None: the post
    writes none) returns the line of a CAM record of the CL data (a
    :class:`critera.model.toolpath.CamRecord`: spindle, coolant, tool change), or None
    for one it cannot write; the core places it and lists what was left out in the
    header (:mod:`critera.postsolve.cam_records`).
    """

    name: str
    block: Callable[[Any, Any], str]
    description: str = ""
    comment: Callable[[str], str] = parenthesised
    preamble: Callable[[Any], Sequence[str]] = field(default=lambda program: ())
    postamble: Callable[[Any], Sequence[str]] = field(default=lambda program: ("M2",))
    reader: Reader | None = None
    record: Callable[[Any, Any], str | None] | None = None
