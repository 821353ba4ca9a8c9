"""Programs for the controller: ``critera solve … --gcode OUT --post NAME``.

A post-processor (a :class:`critera.plugin.specs.Post`, registered through the
``register_posts`` hook; the built-ins are in :mod:`critera.builtin.posts`) writes one
motion block per step boundary of a trajectory result.  The core here does everything
that must not depend on the post:

- the **blocks** (:func:`build_program`): at every step boundary ``T`` with a certified
  φ, the pose ``x y z ψ θ`` of the path there (point evaluation of the problem's
  partial pose), φ of the law (``--law``) — the φ of the step that starts at ``T``
  when that step is certified, else the φ of the certified step that ends there (the
  last block of a certified span is its end, never dropped) — the rotation matrix
  ``R = Rz(ψ)·Rx(θ)·Rz(φ)`` (docs/conventions.md), its roll, pitch and yaw in degrees
  (:func:`rpy_from_matrix`, kept continuous from block to block), the six leg lengths
  of the point kinematics and the feed of the block (length units per minute: the
  programmed feed of the CL data's move that reaches ``T`` — ``FEDRAT``, a CSV
  ``feed`` column, ``rapid_feed`` for a ``RAPID`` move; None where none is known);
- the **header**: the problem file, the sha256 of its bytes, the critera version, the
  certificate summary (status, ε, det_min, steps ok / failed), the units, the path
  mode (``G61``, exact path: the posts set it before the first motion; the certificate
  is for the straight segments, which LinuxCNC's default ``G64`` leaves);
- the **entry** (:attr:`Program.start`, :attr:`Program.entry_certified`): from a start
  pose the verified program begins with approach blocks (``Block.approach``) certified
  from it (:mod:`critera.verify.approach`); otherwise the first motion is preceded by a
  comment and ``M0``: the move from the machine's current pose is not certified;
- the **refusal** (:func:`refusal`): a result with a failed step, or a run that stopped
  before the end of the path, gives no program unless ``allow_partial``; then every
  span without a certificate is written as comments (its boundaries with their x y z,
  no motion), followed by ``M0`` (a program pause) before the next block, so the
  controller never moves across it without the operator knowing.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from critera.errors import CriteraError
from critera.model.tolerance import tolerance_words
from critera.postsolve.blocks import (  # noqa: F401  (re-exported: the program's parts)
    GIMBAL_TOL, Block, block_feeds, rotation, rpy_from_matrix,
)

@dataclass
class Gap:
    """A span ``[t0, t1]`` without a certificate (``why``), and its boundaries ``T``
    with their positions (``xyz``), written as comments."""

    t0: float
    t1: float
    why: str
    T: list = field(default_factory=list)
    xyz: list = field(default_factory=list)


@dataclass
class Program:
    """What a post writes: ``items`` (in path order, :class:`Block` or :class:`Gap`),
    ``header`` (lines of text, written as comments by the core), the problem, the
    result, the law, the length unit (None: not stated) and the feed of the first block
    that has one (None: no block has one; each :class:`Block` carries its own).
    ``start``: the machine's start pose ``(x, y, z, A, B, C)`` the angles are continuous
    from (None: unknown); ``entry``: comment lines written before the first motion;
    ``entry_certified``: whether the first motion is certified from ``start`` (False: it
    is preceded by ``M0``)."""

    items: list
    header: list
    problem: object
    result: object
    law: str
    length_unit: str | None
    feed: float | None
    #: how the blocks follow the path (:class:`~critera.postsolve.path_follow.Following`)
    #: and the tolerances (:class:`~critera.postsolve.path_follow.PathTolerance`)
    following: object = None
    tolerance: object = None
    #: with a tool, how its tip is followed (:class:`~critera.postsolve.path_follow.TipFollowing`)
    tip: object = None
    start: tuple | None = None
    entry: list = field(default_factory=list)
    entry_certified: bool = False

    @property
    def blocks(self) -> list:
        return [b for b in self.items if isinstance(b, Block)]

    @property
    def partial(self) -> bool:
        return any(isinstance(b, Gap) for b in self.items)


class ProgramRefused(CriteraError):
    """A program asked for on a result that is not certified everywhere (exit code 1)."""

    exit_code = 1


def refusal(result, allow_partial: bool = False) -> str | None:
    """Why ``result`` gives no program (None: it gives one).  A pose result never
    does; a trajectory with a failed step or a stopped run only with ``allow_partial``."""
    if result.kind != "trajectory" or not result.steps:
        return "a program is written for trajectory problems only"
    if allow_partial:
        return None
    failed = [s for s in result.steps if s.status != "ok"]
    if not failed and not result.stopped and result.status == "ok":
        return None
    what = []
    if failed:
        what.append(f"{len(failed)} of {len(result.steps)} steps failed (T in "
                    + ", ".join(f"[{s.t0:.6g}, {s.t1:.6g}]" for s in failed[:10])
                    + (", …" if len(failed) > 10 else "") + ")")
    if result.stopped:
        what.append(f"the run stopped before the end of the path ({result.stopped})")
    if not what:
        what.append(f"the result's status is {result.status}")
    return ("the certificate does not cover the whole path: " + "; ".join(what)
            + "; no program is written (--allow-partial writes one with the uncertified "
            "spans commented out)")


def _length_unit(problem) -> str | None:
    unit = problem.robot.units
    return str(unit) if unit else None


def file_sha256(path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except (OSError, TypeError):
        return None


def build_program(problem, result, funcs=None, law: str = "optimal",
                  post_name: str = "", tolerance=None, start=None) -> Program:
    """The :class:`Program` of a trajectory ``result`` of ``problem`` along ``law``
    (blocks, gaps and the header; see the module docstring), following the path within
    ``tolerance`` (a :class:`~critera.postsolve.path_follow.PathTolerance`; None: the
    defaults) or raising :class:`~critera.postsolve.path_follow.PathNotFollowed`.
    ``start``: the machine's start pose (x y z A B C; the blocks' A B C are continuous
    from its)."""
    from critera import __version__
    from critera.evaluation import ProblemFunctions
    from critera.postsolve import path_follow
    from critera.postsolve.smooth_law import law_phi

    start_pose = None if start is None else tuple(float(v) for v in start)

    if funcs is None:
        funcs = ProblemFunctions(problem)
    steps = result.steps or []
    phi_steps = np.asarray(law_phi(result, law), float)
    ok = np.array([s.status == "ok" for s in steps], bool) & np.isfinite(phi_steps)
    table = problem.trajectory.table if problem.trajectory is not None else None
    bounds = path_follow.stations(steps, table.T if table is not None else ())
    T = np.array([b[0] for b in bounds], float)
    use = np.full(T.size, -1)
    for j, (_, start, end) in enumerate(bounds):
        if start is not None and ok[start]:
            use[j] = start
        elif end is not None and ok[end]:
            use[j] = end
    pose = funcs.partial_pose_point(T) if T.size else {}
    good = use >= 0
    rho = np.full((T.size, 6), np.nan)
    if good.any():
        rho[good] = funcs.point_context(phi_steps[use[good]], T[good]).rho
    feeds = block_feeds(problem, T)
    finite = [] if feeds is None else [float(v) for v in feeds[use >= 0] if math.isfinite(v)]
    feed = finite[0] if finite else None  # the first block's (None: no F anywhere)

    items = _program_items(bounds, steps, ok, use, T, pose, phi_steps, rho, feeds,
                           None if start_pose is None else start_pose[3:])
    tr = problem.trajectory
    if steps and tr is not None and steps[-1].t1 < tr.T1:
        items.append(Gap(steps[-1].t1, tr.T1, "not solved (the run stopped)"))
    if tolerance is None:
        tolerance = path_follow.default_tolerance(
            _length_unit(problem), problem.trajectory.path_tolerance)
    program = Program(items, [], problem, result, law, _length_unit(problem), feed,
                      start=start_pose)
    first = len(program.blocks)
    tip = path_follow.tip_following(problem, tolerance)  # a tool: its tip is followed
    program.tip = tip
    following = path_follow.follow_path(program, funcs, tip.tolerance if tip else tolerance,
                                        tip.lengths if tip else 0.0)
    if following.unmet:
        raise path_follow.PathNotFollowed(
            path_follow.unmet_message(following, tolerance, problem))
    program.header = _header(problem, result, law, post_name, feed, __version__, steps, ok)
    program.header.append(_path_line(table, tolerance, following, first, tip))
    program.following = following
    program.tolerance = tolerance
    return program


def _program_items(bounds, steps, ok, use, T, pose, phi_steps, rho, feeds, previous):
    """The program's blocks and gaps in path order: a :class:`Block` at each station whose
    step ``use[j]`` is certified, a :class:`Gap` over each run of spans that are not (with
    the stations it passes and why).  ``previous``: the start pose's A B C (None: none), from
    which the blocks' A B C are continuous."""
    items: list = []
    gap: Gap | None = None
    n_blocks = 0
    for j, (t, start, end) in enumerate(bounds):
        # the span that ends here, when it is not certified
        if j > 0:
            t_prev, start_prev = bounds[j - 1][0], bounds[j - 1][1]
            if start_prev is None or not ok[start_prev]:
                why = "not solved" if start_prev is None else \
                    (steps[start_prev].reason or f"step {start_prev} failed")
                if gap is None:
                    gap = Gap(t_prev, t, why)
                    if use[j - 1] < 0:
                        gap.T.append(float(T[j - 1]))
                        gap.xyz.append(tuple(float(pose[k][j - 1]) for k in "xyz"))
                    items.append(gap)
                else:
                    gap.t1 = t
                    if why not in gap.why.split("; "):
                        gap.why += "; " + why
        if use[j] < 0:
            if gap is not None and (not gap.T or gap.T[-1] != T[j]):
                gap.T.append(float(T[j]))
                gap.xyz.append(tuple(float(pose[k][j]) for k in "xyz"))
            continue
        gap = None
        k = int(use[j])
        psi, theta, phi = float(pose["psi"][j]), float(pose["theta"][j]), float(phi_steps[k])
        R = rotation(psi, theta, phi)
        rpy, gimbal = rpy_from_matrix(R, previous)
        previous = rpy
        items.append(Block(n_blocks, float(t), k,
                           float(pose["x"][j]), float(pose["y"][j]), float(pose["z"][j]),
                           psi, theta, phi, R, rpy, gimbal, rho[j].copy(),
                           None if feeds is None or not math.isfinite(feeds[j]) else float(feeds[j])))
        n_blocks += 1
    return items


def _path_line(table, tolerance, following, first, tip=None) -> str:
    """The header's line on how the program follows the path."""
    meant = ("the CL path (a straight line of the tool point between CL points, psi and "
             "theta linear in T)" if table is not None else "the path's formulas")
    if tip is not None:
        meant += (f"; the tool point is the tool tip (X Y Z - L*axis, [tool]): its bound "
                  f"{following.position:.3g} plus {tip.sagitta:.3g} between the platform "
                  "origins' straight line and the CL tip line")
        if tip.changes:
            meant += (f"; {tip.changes} CL segment(s) after a tool change (LOADTL): from the "
                      "new tool's tip at its first point (X Y Z - L_new*axis) to its CL point")
    return (f"path tolerance: {tolerance.describe()}: on every segment between two blocks "
            f"the controller's linear interpolation of X Y Z A B C is proved within it of "
            f"{meant} (interval bound); {first} blocks at the "
            + ("CL points and step boundaries" if table is not None else "step boundaries")
            + f", {following.added} added; largest bounds {following.position:.3g} "
            f"(tool point), {following.axis_deg:.3g} deg (tool axis)")


def _header(problem, result, law, post_name, feed, version, steps, ok) -> list:
    path = problem.path
    digest = file_sha256(path) if path is not None else None
    unit = _length_unit(problem)
    n_ok = int(ok.sum())
    n_failed = len(steps) - n_ok
    eps = float(result.accuracy)
    lines = [
        f"written by critera {version}, post {post_name}" if post_name else
        f"written by critera {version}",
        f"problem: {path if path is not None else '(not from a file)'}",
        f"problem sha256: {digest or '(not read)'}",
        f"certificate: status {result.status}; eps {eps:.9g}; {_threshold(result, problem)}; "
        f"steps {n_ok} ok, {n_failed} failed of {len(steps)}"
        + (f"; stopped: {result.stopped}" if result.stopped else ""),
        tolerance_words(problem.robot, ascii=True),
        f"law: {_law_name(result, law)}; a block at every CL point (phi of the step containing it) "
        "and every step boundary (phi of the step that starts there; of the certified step that "
        "ends there at the end of a certified span)",
        "units: lengths in " + (unit if unit else "the robot file's unit (the robot file "
                                "states none)") + "; angles in degrees; T in [%g, %g]"
        % (problem.trajectory.T0, problem.trajectory.T1),
        "path mode: G61 (exact path), set before the first motion: the certificate is for the "
        "straight segments between blocks; do not run it in G64 (LinuxCNC's default), which "
        "blends the corners off them",
        "feed: " + (f"F per block in length units per minute, the CL data's programmed feed "
                    f"of the move reaching the block (first F {feed:.9g}); a block without "
                    "a known feed (RAPID without rapid_feed) writes no F and keeps the last"
                    if feed is not None else
                    "none in the problem: no F is written; set the feed on the controller"),
    ]
    table = problem.trajectory.table
    info = table.info if table is not None else None
    if isinstance(info, dict) and info.get("units"):
        lines.append(f"tool path units: {info['units']}")
    if isinstance(info, dict) and info.get("arcs"):
        lines.append(f"arcs: {info['arcs']}: their points are CL points of the program "
                     "(the blocks follow the chords within the path tolerance)")
    if n_failed or result.stopped:
        lines.append("PARTIAL PROGRAM (--allow-partial): the spans without a certificate "
                     "are commented out and each is followed by M0 (pause)")
    return lines


# -- writing ----------------------------------------------------------------------------

def program_lines(program: Program, post):
    """The lines of the program of ``post`` (a :class:`critera.plugin.specs.Post`):
    the header as comments, the post's preamble, one block per :class:`Block`, each
    :class:`Gap` as comments (then ``M0`` before the next block), the postamble; the CL
    data's CAM records at their place (:mod:`critera.postsolve.cam_records`).  One line
    per item: a long comment is several (:func:`wrapped_comment`)."""
    for text in _program_text(program, post):
        yield from text.split("\n")


def _program_text(program: Program, post):
    from critera.postsolve.cam_records import CamPass

    c = wrapped_comment(post.comment)
    cam = CamPass(program, post)  # the CL data's SPINDL, COOLNT, LOADTL; the tool
    for line in [*program.header, *cam.header()]:
        yield c(line)
    yield from post.preamble(program)
    pause = False
    written = False
    for item in program.items:
        if not written and isinstance(item, Block):
            yield from entry_lines(program, c)
        if isinstance(item, Gap):
            yield c(f"NOT CERTIFIED: T in [{item.t0:.9g}, {item.t1:.9g}]: {item.why}")
            for t, (x, y, z) in zip(item.T, item.xyz):
                yield c(f"  left out: T {t:.9g} X {x:.6f} Y {y:.6f} Z {z:.6f} "
                        "(no certified phi)")
            pause = True
            continue
        if pause and written:
            yield "M0 " + c("pause: the next block moves across a span without a certificate")
        pause = False
        yield from cam.before(item)
        if item.gimbal:
            yield c(f"pitch B = {item.rpy_deg[1]:.6f} deg: gimbal lock, yaw C kept")
        yield post.block(item, program)
        written = True
    yield from cam.rest()
    yield from post.postamble(program)


#: the longest comment line written: LinuxCNC's interpreter refuses a line of 253
#: characters or more ("Command too long", LINELEN 255 with its terminator), and the
#: standalone rs274 can hang on one
COMMENT_LINE_MAX = 200


#: what a comment's non-ASCII characters are written as (controllers read bytes: a
#: UTF-8 character is two or three of LinuxCNC's line length, and some controllers
#: refuse them); any other becomes its NFKD decomposition's ASCII, else '?'
ASCII_WORDS = {"×": "x", "φ": "phi", "ψ": "psi", "θ": "theta", "τ": "tau", "ρ": "rho",
               "σ": "sigma", "ε": "eps", "π": "pi", "Δ": "delta", "δ": "delta", "°": " deg",
               "±": "+/-", "≤": "<=", "≥": ">=", "≠": "!=", "≈": "~", "−": "-", "–": "-",
               "—": "-", "…": "...", "→": "->", "‘": "'", "’": "'", "“": '"', "”": '"',
               "√": "sqrt", "∞": "inf", "·": "*", "²": "^2", "³": "^3", "µ": "u", "μ": "u"}


def ascii_text(text: str) -> str:
    """``text`` in ASCII (:data:`ASCII_WORDS`; unchanged when it is ASCII already)."""
    if text.isascii():
        return text
    import unicodedata

    out = []
    for ch in text:
        if ch.isascii():
            out.append(ch)
        elif ch in ASCII_WORDS:
            out.append(ASCII_WORDS[ch])
        else:
            plain = unicodedata.normalize("NFKD", ch).encode("ascii", "ignore").decode()
            out.append(plain or "?")
    return "".join(out)


def wrapped_comment(comment, width: int = COMMENT_LINE_MAX):
    """``comment`` (a post's, text -> one comment line) made to write a long text as
    several comment lines of at most ``width`` characters (cut between words, the
    continuations indented by two spaces; a single word longer than that is cut),
    joined by newlines; a short text is one line, as ``comment`` writes it.  The text is
    written in ASCII (:func:`ascii_text`)."""
    def c(text: str) -> str:
        text = ascii_text(str(text))
        line = comment(text)
        if len(line) <= width:
            return line
        lead = " " * (len(text) - len(text.lstrip(" ")))  # an indented text stays indented
        room = width - (len(comment("")) + len(lead) + 2)  # the comment's own, the indents
        out, cur = [], ""
        for word in text.lstrip(" ").split(" "):
            while len(word) > room:  # a word longer than a line: cut
                if cur:
                    out.append(cur)
                    cur = ""
                out.append(word[:room])
                word = word[room:]
            if cur and len(cur) + 1 + len(word) > room:
                out.append(cur)
                cur = word
            else:
                cur = f"{cur} {word}" if cur else word
        if cur:
            out.append(cur)
        return "\n".join(comment(lead + ("  " if k else "") + piece)
                         for k, piece in enumerate(out))
    return c


def entry_lines(program: Program, c):
    """The lines before the first motion: the program's ``entry`` comments, and unless
    the first motion is certified from a start pose, a comment and ``M0`` (pause)."""
    for line in program.entry:
        yield c(line)
    if not program.entry_certified:
        yield c("the first move, from the machine's current pose to the first block, is NOT "
                "certified: give the machine's start pose ([machine] start in the robot file, "
                "or --from) for a certified approach")
        yield "M0 " + c("pause: check the machine's pose before the first move")


def write_program(path, program: Program, post) -> None:
    """Write the program to ``path`` (``-``: standard output; see
    :func:`critera.output_files.open_output`: a regular file is never half-written)."""
    from critera.output_files import open_output

    with open_output(path) as f:
        for line in program_lines(program, post):
            f.write(line + "\n")


def _law_name(result, law: str) -> str:
    """``law`` as the header names it: the smooth law with the method that built it."""
    method = result.smooth.method if result.smooth is not None else None
    return f"{law} ({method})" if law == "smooth" and method else law


def gcode_output(path, result, problem, post_name: str, law: str = "optimal",
                 allow_partial: bool = False, backend: str | None = None,
                 tolerance=None, start=None) -> list:
    """``--gcode PATH --post NAME`` of ``critera solve``: write the program, or say on
    standard error why not (:func:`refusal`; the run's exit code is then 1, that of a
    result not certified everywhere).  Returns the errors of writing
    (``<command line>: --gcode: cannot write …``, exit code 2)."""
    import click

    from critera.errors import InputError
    from critera.evaluation import ProblemFunctions
    from critera.model.problem import problem_registry

    why = refusal(result, allow_partial)
    if why is not None:
        click.echo(f"error: --gcode: {why}", err=True)
        return []
    post = problem_registry(problem).post(post_name)
    program = build_program(problem, result, ProblemFunctions(problem, backend=backend), law,
                            post_name, tolerance, start)
    try:
        write_program(path, program, post)
    except OSError as exc:
        where = "to standard output" if path == "-" else f"'{path}'"
        return [InputError(f"--gcode: cannot write {where}: {exc.strerror or exc}",
                           "<command line>")]
    return []


def _threshold(result, problem) -> str:
    """The singularity threshold of the certificate line: ``det_min 1e+09`` or
    ``det_rel_min 0.0001`` (the scale-free one, when it was in force)."""
    rel = result.det_rel_min or problem.det_rel_min
    det_min = result.det_min if result.det_min is not None else problem.det_min
    if rel and not det_min:
        return f"det_rel_min {float(rel):.9g}"
    return f"det_min {float(det_min):.9g}"
