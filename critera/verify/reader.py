"""Reading a program as the controller reads it: RS274/NGC motion blocks, streamed.

:func:`read_moves` reads a program line by line (bounded memory: one line at a time,
at most :data:`MAX_LINE` characters) and yields one :class:`Move` per motion block, in
the world coordinates of the post's :class:`~critera.plugin.specs.Reader` (six numbers,
lengths converted to the robot's unit, angles in degrees as written).  What it follows,
as LinuxCNC's interpreter does:

- modal motion ``G0`` / ``G1`` (a block with axis words and no G word moves in the
  current mode; axis words with no motion mode are an error), ``G80`` cancels it;
- arcs ``G2`` / ``G3`` in the XY plane (``G17``): ``I J`` (offsets under ``G91.1``, the
  default, absolute under ``G90.1``) or ``R``, ``P`` turns; the geometry of
  :mod:`critera.verify.arcs` on the :class:`Move`;
- ``G20`` / ``G21`` (inch / mm: the program's lengths converted to the robot file's
  unit; angles are never converted), ``G90`` / ``G91`` (absolute / incremental: an
  incremental axis needs a known start), ``F`` (kept per move), ``N`` line numbers,
  ``( … )`` and ``;`` comments, ``%`` lines, ``M2`` / ``M30`` (the end: nothing after is
  read);
- the path control mode (:class:`PathMode`): ``G61`` (exact path), ``G61.1`` (exact
  stop), ``G64`` with its optional ``P`` (path tolerance) and ``Q`` (naive-cam
  tolerance), applied before the motion of its line as LinuxCNC does; a motion before
  any of them runs in LinuxCNC's default, ``G64`` without tolerance.  Each
  :class:`Move` carries the mode it is issued in; :class:`ReadNotes` the first motion
  that may be blended;
- the words and codes that move nothing (``G17`` … ``G19``, ``G40``, ``G49``, ``G54``,
  ``G90.1`` / ``G91.1``, ``G93`` / ``G94`` / ``G95``, ``G4 P``, ``M0`` / ``M1``,
  spindle, coolant, the reader's ``ignored`` letters) are accepted.

Refused, each with ``FILE:LINE:COL`` and a caret (:class:`~critera.errors.InputError`):
arcs outside the XY plane, an arc the interpreter refuses (no centre or radius, both, a
radius too short, end and start radii that differ), an unknown word or G/M code, a word
given twice, a code that moves the frame (tool length and work offsets, ``G92``, ``G53``,
homing), parameters, expressions, O-words, block delete, an unclosed comment, a line over
:data:`MAX_LINE` characters, a first move that leaves an axis unknown, ``G91`` before a
start.

The reading is in three modules: :mod:`critera.verify.words` (a line's words),
:mod:`critera.verify.interpreter` (the modal state and the moves the words make, with
the fast path of a plain motion line) and :mod:`critera.verify.moves` (the data
yielded); this one holds the line loop and its limits.
"""

from __future__ import annotations

from typing import Iterator

from critera.errors import InputError
from critera.verify.interpreter import State, interpret, plain_motion, plain_motion_pattern
from critera.verify.moves import DEFAULT_PATH_MODE, Move, PathMode, ReadNotes
from critera.verify.words import line_error as _error
from critera.verify.words import line_words

__all__ = ["CONTROLLER_LINE_MAX", "DEFAULT_PATH_MODE", "MAX_LINE", "Move", "PathMode",
           "ReadNotes", "read_moves"]

#: the longest line read at all (the reader's memory bound)
MAX_LINE = 4096
#: the longest line LinuxCNC's interpreter reads: it refuses one of 253 characters or more
#: ("Command too long", LINELEN 255 with its terminator), and a motion on it never runs
CONTROLLER_LINE_MAX = 252


def read_moves(path, reader, robot_unit: str | None = None,
               notes: ReadNotes | None = None, start=None) -> Iterator[Move]:
    """The motion blocks of the program at ``path`` (``reader``: the post's
    :class:`~critera.plugin.specs.Reader`), read one line at a time (see the module).
    ``robot_unit``: the robot file's length unit, that lengths are converted to (None:
    lengths as written).  ``notes`` (a :class:`ReadNotes`) is filled while reading.
    ``start``: the machine's pose before the program (its coordinates, in the robot's
    unit), the start of the first move (None: unknown, the first move has none)."""
    notes = ReadNotes() if notes is None else notes
    filename = str(path)
    try:
        f = open(path, encoding="utf-8", errors="replace", newline="")
    except OSError as exc:
        raise InputError(f"cannot read the program: {exc.strerror or exc}", filename) from None
    with f:
        yield from _read_lines(f, filename, reader, robot_unit, notes, start)


def _read_lines(f, filename, reader, robot_unit, notes, start=None) -> Iterator[Move]:
    axes = reader.axes.upper()
    letters = "GMNFPQIJKR" + axes + reader.ignored.upper()
    state = State(axes, robot_unit)
    if start is not None:
        state.pos = [float(v) for v in start]
    plain = plain_motion_pattern(axes) if set(reader.ignored.upper()).isdisjoint(axes) else None
    count = 0
    lineno = 0
    while True:
        raw = f.readline(MAX_LINE + 2)
        if not raw:
            break
        lineno += 1
        text = raw.rstrip("\r\n")
        if len(text) > MAX_LINE:
            raise _error(f"a line longer than {MAX_LINE} characters", filename, lineno, MAX_LINE,
                         text[:80] + " …")
        if len(text) > CONTROLLER_LINE_MAX:
            raise _error(f"a line of {len(text)} characters: LinuxCNC's interpreter refuses a "
                         f"line of {CONTROLLER_LINE_MAX + 1} characters or more ('Command too "
                         "long'; what is on it never runs): cut it", filename, lineno,
                         CONTROLLER_LINE_MAX + 1, text[:80] + " …")
        notes.lines = lineno
        if plain is not None:
            move = plain_motion(state, plain, text, lineno, count)
            if move is not None:
                count += 1
                _note_mode(notes, move)
                yield move
                continue
        if not text.strip():
            continue
        words = line_words(text, filename, lineno, letters)
        if not words:
            continue
        move = interpret(state, notes, words, (filename, lineno, text), count)
        if move is not None:
            count += 1
            _note_mode(notes, move)
            yield move
        if notes.ended:
            break
    if state.program_unit is None and count and robot_unit is not None:
        notes.notes.append(f"no G20/G21 before the first move: lengths taken in the robot "
                           f"file's unit ({robot_unit})")
    if state.spirals:
        notes.notes.append(f"{state.spirals} arcs end at another radius than they start (a "
                           "spiral, within the interpreter's tolerance): the rotary axes are "
                           "taken linear in the arc's angle, where LinuxCNC moves them with "
                           "the arc length (the same on a circle)")
    if robot_unit is None and notes.units:
        notes.notes.append("the robot file states no length unit: the program's lengths are "
                           "taken as written (" + "/".join(sorted(notes.units)) + " ignored)")


def _note_mode(notes: ReadNotes, move: Move) -> None:
    if notes.first_mode is None:
        notes.first_mode = move.path_mode
    if not move.path_mode.exact:
        notes.blended_moves += 1
        if notes.blended is None:
            notes.blended = (move.line, move.path_mode)
