"""``critera verify``: a program certified as the controller executes it.

:func:`verify_program` reads a program with its post's reader
(:mod:`critera.verify.reader`, streamed in chunks of :data:`CHUNK` moves: memory is
bounded by the chunk and the per-move verdicts, never by the file) and certifies every
segment between two blocks as executed — the linear interpolation of the controller's
coordinates (:mod:`critera.verify.segments`) — by bisection
(:mod:`critera.verify.certify`).  The first move starts from the machine's start pose
when one is given (``start``: the robot file's ``[machine] start`` or ``--from``), and
is then certified like the others; otherwise from wherever the machine is before the
program, and only its end pose is certified (:func:`first_move_report`).

The path control mode is tracked as LinuxCNC does (:class:`~critera.verify.reader.
PathMode`): the segments are what the controller executes only in ``G61`` / ``G61.1``.
A motion in ``G64`` (or before any mode: LinuxCNC's default is ``G64``) may be blended
with its neighbours, and the deviation is not bounded where the rotary axes move: the
planner's tolerance ``P`` limits its blend from the X Y Z directions only
(``tpComputeBlendVelocity``; with A B C moving it never makes a blend arc).  Such a
program is not proved (status ``"blending"``, :func:`path_mode_report`).

:func:`verify_problem` builds the problem that carries what is checked: the robot (leg
limits), the singularity threshold, the criterion and the load.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from critera.errors import CriteraError, InputError
from critera.verify.certify import OK, TIMED_OUT, UNDECIDED, VIOLATED, certify_segments
from critera.verify.reader import ReadNotes, read_moves
from critera.verify.segments import segment_context

#: moves certified together (bounded memory)
CHUNK = 4096
#: violating / undecided segments described in full (the others are counted)
MAX_DETAILS = 1000
#: the criterion's bounds without an accuracy: within this fraction of the value
RELATIVE_ACCURACY = 1e-3


class NoReader(CriteraError):
    """The post has no reader (exit code 2)."""

    exit_code = 2


@dataclass
class VerifyResult:
    """What :func:`verify_program` proved.

    ``status``: ``"ok"`` (every segment proved, every motion in an exact path mode),
    ``"violated"`` (at least one segment proved to break a constraint), ``"undecided"``
    (none proved violated, some not proved), ``"blending"`` (every segment proved, but a
    motion is issued in ``G64`` or before any path mode: the controller may leave the
    segments; ``path_mode`` says where).  ``moves`` the motion blocks read; ``line``, ``seg_status`` (1 / −1 / 0),
    ``upper``, ``lower`` arrays per move (the criterion's certified bounds on the segment
    ending at that block, nan where not proved; without a criterion one read-only nan
    for every move); ``details``: the
    first :data:`MAX_DETAILS` violating or undecided segments (dicts), ``counts``;
    ``worst``: the largest certified upper bound of the criterion over the program and
    the line of its segment (None without a criterion or where a segment is not ok).
    ``path_mode``: the path mode (:func:`path_mode_report`); ``first_move``: whether the
    move from the machine's start pose is certified (:func:`first_move_report`);
    ``tolerances``: whether the robot has tolerances or the problem a tracking error (the
    upper bounds then hold for every robot and pose of their boxes, the lower ones are the
    nominal robot's)."""

    program: str
    post: str
    status: str
    moves: int
    line: np.ndarray
    seg_status: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    details: list
    counts: dict
    worst: dict | None
    constraints: list
    notes: list = field(default_factory=list)
    boxes: int = 0
    seconds: float = 0.0
    criterion: str | None = None
    accuracy: float = 0.0
    path_mode: dict = field(default_factory=dict)
    first_move: dict = field(default_factory=dict)
    tolerances: bool = False

    @property
    def exit_code(self) -> int:
        return 0 if self.status == "ok" else 1

    @property
    def first(self) -> dict | None:
        return self.details[0] if self.details else None


def post_reader(registry, post_name: str):
    """The :class:`~critera.plugin.specs.Reader` of the post ``post_name``, or a
    :class:`NoReader` / :class:`~critera.errors.InputError` saying why there is none."""
    if post_name not in registry.posts:
        raise InputError(f"--post: unknown post-processor '{post_name}' (known: "
                         f"{', '.join(sorted(registry.posts))})", "<command line>")
    post = registry.post(post_name)
    reader = post.reader
    with_reader = sorted(n for n, p in registry.posts.items() if p.reader)
    if reader is None:
        raise NoReader(f"--post: the post '{post_name}' has no reader: its programs cannot be "
                       f"verified (posts with a reader: {', '.join(with_reader) or 'none'})")
    if reader.coordinates != "xyz-rpy":
        raise NoReader(f"--post: the post '{post_name}' reads coordinates "
                       f"'{reader.coordinates}', which critera verify does not know (it knows "
                       "'xyz-rpy')")
    return reader


def verify_problem(robot, registry, criterion=None, wrench=None, det_min=None,
                   det_rel_min=None, accuracy: float = 1.0):
    """The :class:`~critera.model.problem.Problem` a program is verified against: the
    robot, its singularity threshold (``det_min`` / ``det_rel_min`` given, else the
    robot file's, else the default), the criterion (None: none, the constant 0) and the
    load (None: zero).  A criterion or load that depends on T is refused: a program has
    no T."""
    import sympy

    from critera.model import problem as pm

    if criterion is None:
        criterion = pm.Criterion("0", sympy.Integer(0), set())
    for what, exprs, where in (("criterion", [criterion.expr], criterion.filename),
                               ("load", list((wrench.exprs if wrench else {}).values()),
                                wrench.filename if wrench is not None else None)):
        if any(s.name == "T" for e in exprs for s in sympy.sympify(e).free_symbols):
            raise InputError(f"the {what} depends on T, which a program does not have "
                             "(critera verify evaluates it at the poses of the program)",
                             where or "<command line>")
    if det_min is None and det_rel_min is None:
        det_min, det_rel_min = robot.det_min, robot.det_rel_min
        if det_min is None and det_rel_min is None:
            det_rel_min = pm.DEFAULT_DET_REL_MIN
    return pm.Problem(path=None, robot=robot, criterion=criterion, accuracy=float(accuracy),
                      det_min=float(det_min or 0.0), det_rel_min=float(det_rel_min or 0.0),
                      pose=pm.PartialPose(0.0, 0.0, 0.0),
                      wrench=wrench if wrench is not None else pm.Wrench.zero(),
                      registry=registry)


def verify_program(path, problem, post_name: str = "linuxcnc-genhexkins",
                   with_criterion: bool = False, accuracy: float | None = None,
                   backend: str | None = None, deadline: float | None = None,
                   start=None) -> VerifyResult:
    """Certify the program at ``path`` against ``problem`` (its robot, thresholds,
    criterion and load; see :func:`verify_problem`), read with the reader of the post
    ``post_name``.  ``with_criterion``: also bound the criterion on every segment, to
    ``accuracy`` (default: the problem's).  Past ``deadline`` (:func:`time.monotonic`)
    the segments not yet decided are ``undecided`` ("time limit reached").  ``start``:
    the machine's pose before the program (x y z A B C, the robot's unit and degrees;
    None: unknown), the start of the first move.  Bad input raises
    :class:`~critera.errors.InputError` (positioned in the program)."""
    from critera.evaluation import ProblemFunctions
    from critera.model.problem import problem_registry

    registry = problem_registry(problem)
    reader = post_reader(registry, post_name)
    funcs = ProblemFunctions(problem, registry, backend=backend)
    acc = 0.0 if accuracy is None else float(accuracy)
    rel = RELATIVE_ACCURACY if accuracy is None else 0.0
    notes = ReadNotes()
    t_start = time.perf_counter()
    acc_state = _Accumulator(funcs, with_criterion, deadline)
    chunk: list = []
    first = None
    for move in read_moves(path, reader, problem.robot.units, notes, start):
        first = move if first is None else first
        chunk.append(move)
        if len(chunk) >= CHUNK:
            acc_state.add(chunk, certify_chunk(funcs, chunk, with_criterion, acc, rel, deadline))
            chunk = []
    if chunk:
        acc_state.add(chunk, certify_chunk(funcs, chunk, with_criterion, acc, rel, deadline))
    if acc_state.moves == 0:
        raise InputError("the program has no motion block (G0/G1 with axis words)", str(path))
    extra = list(notes.notes)
    mode = path_mode_report(notes)
    if not mode["exact"]:
        extra.append("not proved as executed: " + mode["why"])
    first_move = first_move_report(first, start)
    if start is None:
        extra.append(first_move["why"])
    if with_criterion and any(s.name in ("psi", "theta", "phi")
                              for s in problem.criterion.expr.free_symbols):
        extra.append("the criterion reads psi, theta or phi: a program fixes them only through "
                     "R, so they are enclosed by [-pi, pi] / [0, pi] (bounds hold, loosely)")
    out = acc_state.result(str(path), post_name, time.perf_counter() - t_start, extra,
                           problem, with_criterion, acc if accuracy is not None else None)
    out.path_mode = mode
    out.tolerances = bool(problem.robot.has_tolerances)
    if out.status == "ok" and not mode["exact"]:
        out.status = "blending"
    if start is not None:
        ok = bool(out.moves and out.seg_status[0] == 1)
        first_move["certified"] = ok
        first_move["why"] = (f"the first move (line {first_move['line']}) is "
                             + ("certified" if ok else "NOT proved") + " from the start pose "
                             + " ".join(f"{k}{v:g}" for k, v in zip("XYZABC", first_move["from"])))
    out.first_move = first_move
    return out


def first_move_report(first, start) -> dict:
    """Whether the first move is certified: ``from`` the start pose (None: unknown),
    ``line`` of the first motion, ``certified`` (set once it is verified) and ``why``."""
    line = None if first is None else first.line
    if start is None:
        return {"from": None, "line": line, "certified": False,
                "why": (f"the first move (line {line}) starts from the machine's pose before "
                        "the program, which is not known: only its end pose is certified "
                        "(give the start pose: the robot file's [machine] start, or --from)")}
    return {"from": [float(v) for v in start], "line": line, "certified": False, "why": None}


def path_mode_report(notes) -> dict:
    """The path mode of a program read into ``notes`` (a
    :class:`~critera.verify.reader.ReadNotes`), for the report and the JSON: ``mode``
    (the words in force at the first motion; ``"G64"`` when none is set, LinuxCNC's
    default), ``line`` (where it was set; None: never), ``exact`` (every motion in G61 or
    G61.1: the controller follows the segments), ``blended_moves``, and where not exact
    ``blended`` (the first motion that may be blended and the line of its mode), ``why``
    and ``fix``."""
    first = notes.first_mode
    out = {"mode": None if first is None else first.words,
           "line": None if first is None else first.line,
           "exact": notes.blended is None, "blended_moves": notes.blended_moves,
           "blended": None, "why": None, "fix": None}
    if notes.blended is None:
        return out
    line, mode = notes.blended
    out["blended"] = {"motion_line": line, "mode": mode.words, "set_at": mode.line,
                      "text": mode.text}
    out["fix"] = "add G61 (exact path) before the first motion" if mode.line is None else \
        f"set G61 (exact path) instead of {mode.words} at line {mode.line}"
    if mode.line is None:
        why = (f"the program sets no path mode before its motion at line {line}: LinuxCNC "
               "then runs in its default G64, blending corners with no tolerance, so it does "
               "not follow the programmed segments")
    elif mode.p is None or mode.p == 0:
        why = (f"line {mode.line} sets {mode.words} ('{mode.text.strip()}'), blending without "
               f"a tolerance ({notes.blended_moves} motions, the first at line {line}): the "
               "deviation from the programmed segments is not bounded")
    else:
        why = (f"line {mode.line} sets {mode.words} ('{mode.text.strip()}'), blending "
               f"({notes.blended_moves} motions, the first at line {line}): LinuxCNC's planner bounds a blend by P only through "
               "the X Y Z directions, not the rotary axes A B C, so the executed path is not "
               "certified")
    out["why"] = f"{why}; {out['fix']}"
    return out


def certify_chunk(funcs, moves, with_criterion, accuracy, relative=0.0, deadline=None):
    """Certify the segments ending at ``moves`` (see :func:`certify_segments`)."""
    q1 = np.array([m.end for m in moves], float)
    q0 = np.array([m.start if m.start is not None else m.end for m in moves], float)
    point = np.array([m.start is None or (m.start == m.end and m.arc is None) for m in moves],
                     bool)
    arcs = None
    if any(m.arc is not None for m in moves):
        arcs = np.array([m.arc if m.arc is not None else (np.nan,) * 6 for m in moves], float)
    return certify_segments(funcs, q0, q1, point, with_criterion, accuracy, relative, arcs,
                            deadline)


class _Accumulator:
    """The verdicts of the chunks, kept per move (a few numbers each: the line, in 4 bytes
    where it fits, the status, and with a criterion its two bounds) and in detail for
    the first :data:`MAX_DETAILS` segments that are not ok (past ``deadline``, without
    the enclosures on their boxes: those cost a segment's interval kinematics each)."""

    def __init__(self, funcs, with_criterion, deadline=None):
        self.funcs = funcs
        self.deadline = deadline
        self.with_criterion = with_criterion
        self.lines, self.status, self.upper, self.lower = [], [], [], []
        self.details: list = []
        self.counts = {"ok": 0, "violated": 0, "undecided": 0}
        self.moves = 0
        self.boxes = 0
        self.names: list = []

    def add(self, moves, res) -> None:
        self.names = res.names
        self.moves += len(moves)
        self.boxes += res.boxes
        # line numbers in 4 bytes where they fit; no criterion: no bounds kept (all nan)
        lines = [m.line for m in moves]
        self.lines.append(np.array(lines, np.int32 if lines[-1] < 2**31 - 1 else np.int64))
        self.status.append(res.status)
        if self.with_criterion:
            self.upper.append(res.upper)
            self.lower.append(res.lower)
        for word, code in (("ok", OK), ("violated", VIOLATED), ("undecided", UNDECIDED)):
            self.counts[word] += int(np.count_nonzero(res.status == code))
        for i in np.flatnonzero(res.status != OK):
            if len(self.details) >= MAX_DETAILS:
                break
            late = self.deadline is not None and time.monotonic() > self.deadline
            self.details.append(describe(self.funcs, moves[i], res, i, brief=late))

    def result(self, program, post, seconds, notes, problem, with_criterion, accuracy):
        status = np.concatenate(self.status)
        if self.with_criterion:
            upper, lower = np.concatenate(self.upper), np.concatenate(self.lower)
        else:  # nan for every move, held once (read-only views)
            upper = lower = np.broadcast_to(np.float64(np.nan), status.shape)
        line = np.concatenate(self.lines)
        word = "violated" if self.counts["violated"] else \
            "undecided" if self.counts["undecided"] else "ok"
        worst = None
        if with_criterion and word == "ok" and upper.size:
            k = int(np.nanargmax(upper))
            worst = {"upper_bound": float(upper[k]), "line": int(line[k]), "move": k,
                     "lower_bound": float(np.nanmax(lower))}
        crit = problem.criterion.filename if with_criterion else None
        return VerifyResult(program, post, word, self.moves, line, status, upper, lower,
                            self.details, dict(self.counts), worst, list(self.names), notes,
                            self.boxes, seconds, crit, accuracy)


def describe(funcs, move, res, i, brief: bool = False) -> dict:
    """A violating or undecided segment in words: where (line, s-box), which constraint,
    and for the legs / the singularity measure their enclosures on the box (not with
    ``brief``, nor for a segment left open by the time limit)."""
    s_lo, s_hi = float(res.s_lo[i]), float(res.s_hi[i])
    c = int(res.constraint[i])
    name = res.names[c] if c >= 0 else \
        "(time limit reached)" if c == TIMED_OUT else "(too many open boxes)"
    verdict = "violated" if res.status[i] == VIOLATED else "undecided"
    out = {"move": move.number, "line": move.line, "text": move.text, "status": verdict,
           "motion": move.motion,
           "constraint": name, "s": [s_lo, s_hi],
           "from": None if move.start is None else list(move.start), "to": list(move.end)}
    if c == TIMED_OUT or brief:
        out["why"] = _why(funcs, None, name, verdict)
        return out
    q1 = np.array([move.end], float)
    q0 = q1 if move.start is None else np.array([move.start], float)
    arcs = None if move.arc is None else np.array([move.arc], float)
    ctx = segment_context(funcs, q0, q1, np.array([s_lo]), np.array([s_hi]), arcs=arcs)
    out["why"] = _why(funcs, ctx, name, verdict)
    return out


def _why(funcs, ctx, name, verdict) -> str:
    robot = funcs.problem.robot
    proved = "proved" if verdict == "violated" else "not excluded"
    if name == "(time limit reached)":
        return "the time limit was reached before the segment was decided"
    if ctx is None:  # past the time limit: the verdict alone
        return f"{name} ({proved})"
    if name == "workspace":
        r_lo = np.asarray(ctx.rho.lo, float)[0]
        r_hi = np.asarray(ctx.rho.hi, float)[0]
        parts = []
        for leg in range(6):
            lo, hi = robot.cert_leg_min[leg], robot.cert_leg_max[leg]
            if r_hi[leg] > hi or r_lo[leg] < lo:
                side = (f"> {robot.limit_words(leg, 'max')}" if r_hi[leg] > hi
                        else f"< {robot.limit_words(leg, 'min')}")
                parts.append(f"leg {leg + 1} in [{_num(r_lo[leg])}, {_num(r_hi[leg])}] {side}")
        return f"workspace ({proved}): " + ("; ".join(parts) or "legs near their limits")
    if name == "singularity":
        th_name, th = funcs.problem.singularity_threshold
        measure = "det J_n" if th_name == "det_rel_min" else "det M"
        text = f"singularity ({proved}): {measure} in {_range(ctx, th_name)}"
        if ctx.actual is not ctx:  # the robots and poses of the tolerance and tracking boxes
            text += f" (nominal), in {_range(ctx.actual, th_name)} over the tolerance box"
        return text + f", threshold |{measure}| >= {th:g}"
    for c in funcs.constraints:
        if c.name == name and c.explain_box is not None:
            return c.explain_box(ctx, 0)
    return f"{name} ({proved})"


def _range(ctx, th_name) -> str:
    """``[lo, hi]`` of the measure in force (det J_n or det M) on the context's box."""
    iv = ctx.det_n if th_name == "det_rel_min" else ctx.det
    return f"[{_num(float(np.asarray(iv.lo)[0]))}, {_num(float(np.asarray(iv.hi)[0]))}]"


def _num(v: float) -> str:
    return f"{v:.10g}" if math.isfinite(v) else str(v)
