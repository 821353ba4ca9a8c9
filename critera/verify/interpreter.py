"""The modal state of LinuxCNC's interpreter and the motions a line's words make
(:func:`interpret`): G and M codes, units, absolute / incremental coordinates, feed,
path control mode, arcs.  The reader (:mod:`critera.verify.reader`) feeds it the words
of one line at a time (:mod:`critera.verify.words`).
"""

from __future__ import annotations

import math
from dataclasses import replace

from critera.verify.moves import DEFAULT_PATH_MODE, Move, PathMode, ReadNotes
from critera.verify.words import line_error as _error

#: millimetres per unit
_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}

#: G codes accepted that move nothing (plane, compensation off, G54, feed modes)
_G_QUIET = {40.0, 49.0, 54.0, 93.0, 94.0, 95.0}
#: the path control modes (modal group 13)
_G_PATH = {61.0: "G61", 61.1: "G61.1", 64.0: "G64"}
#: G codes refused with the reason
_G_REFUSED = {
    41.0: "cutter radius compensation (G41) moves the path: not supported",
    42.0: "cutter radius compensation (G42) moves the path: not supported",
    43.0: "a tool length offset (G43) moves the frame: not supported",
    53.0: "machine coordinates (G53) are not the program's frame: not supported",
    92.0: "a coordinate offset (G92) moves the frame: not supported",
    28.0: "G28 moves to a stored position unknown to the program: not supported",
    30.0: "G30 moves to a stored position unknown to the program: not supported",
}
_M_QUIET = {0, 1, 3, 4, 5, 6, 7, 8, 9, 48, 49}
_M_END = {2, 30}


def _unit_factor(program_unit: str | None, robot_unit: str | None) -> float:
    if program_unit is None or robot_unit is None or robot_unit not in _MM:
        return 1.0
    return _MM[program_unit] / _MM[robot_unit]


class State:
    """The modal state of the interpreter."""

    def __init__(self, axes: str, robot_unit: str | None):
        self.axes = axes
        self.motion: str | None = None
        self.incremental = False
        self.program_unit: str | None = None
        self.robot_unit = robot_unit
        self.factor = 1.0
        self.pos: list = [None] * len(axes)
        self.feed: float | None = None
        self.plane = 17
        self.arc_absolute = False  # G90.1 (absolute I J) / G91.1 (offsets, the default)
        self.spirals = 0  # arcs whose end radius differs from their start radius
        self.path_mode = DEFAULT_PATH_MODE


def _apply_g(state: State, notes: ReadNotes, g: float, where):
    filename, lineno, col, text = where
    g = round(g, 4)
    if g in (0.0, 1.0):
        return "G0" if g == 0.0 else "G1"
    if g in (2.0, 3.0):
        return "G2" if g == 2.0 else "G3"  # the plane is checked once the line is read
    if g in (17.0, 18.0, 19.0):
        state.plane = int(g)
    elif g in (90.1, 91.1):
        state.arc_absolute = g == 90.1
    elif g == 80.0:
        state.motion = None
    elif g in (90.0, 91.0):
        state.incremental = g == 91.0
    elif g in (20.0, 21.0):
        state.program_unit = "in" if g == 20.0 else "mm"
        notes.units.add("G20" if g == 20.0 else "G21")
        state.factor = _unit_factor(state.program_unit, state.robot_unit)
    elif g == 4.0:
        pass  # dwell: its P is checked by the caller
    elif g in _G_PATH:
        state.path_mode = PathMode(_G_PATH[g], lineno, col, text)
    elif g in _G_QUIET:
        pass
    elif g in _G_REFUSED:
        raise _error(_G_REFUSED[g], filename, lineno, col, text)
    else:
        raise _error(f"G{g:g} is not supported by critera verify", filename, lineno, col, text)
    return None


def _path_words(state: State, words, where) -> None:
    """The ``P`` and ``Q`` of a ``G64`` line: its tolerances (the mode is already set)."""
    filename, lineno, text = where
    tol = {}
    for letter, value, col in words:
        if letter in "PQ":
            if not math.isfinite(value):
                raise _error(f"{letter} must be a finite number", filename, lineno, col, text)
            # LinuxCNC: a negative tolerance means the default one
            tol[letter.lower()] = value if value >= 0 else None
    state.path_mode = replace(state.path_mode, **tol)


def interpret(state: State, notes: ReadNotes, words, where, count) -> Move | None:
    """Apply one line's words to ``state``; the :class:`Move` it makes, or None."""
    filename, lineno, text = where
    motion_here = motion_col = None
    axis_words = {}
    arc_words = {}
    dwell = False
    g64 = any(letter == "G" and round(value, 4) == 64.0 for letter, value, _ in words)
    for letter, value, col in words:
        if letter in "PQ" and g64:
            continue  # the tolerances of G64 (below)
        if letter == "Q" and letter not in state.axes:
            raise _error("a Q word outside G64 (the naive-cam tolerance) is not supported",
                         filename, lineno, col, text)
        if letter == "G":
            m = _apply_g(state, notes, value, (filename, lineno, col, text))
            if round(value, 4) == 4.0:
                dwell = True
            if m is not None:
                if motion_here is not None and motion_here != m:
                    raise _error(f"{motion_here} and {m} on one line", filename, lineno, col, text)
                motion_here, motion_col = m, col
        elif letter == "M":
            if value != int(value) or (int(value) not in _M_QUIET and int(value) not in _M_END):
                raise _error(f"M{value:g} is not supported by critera verify", filename, lineno,
                             col, text)
            if int(value) in _M_END:
                notes.ended = True
        elif letter == "F":
            if not (value >= 0 and math.isfinite(value)):
                raise _error(f"F must be >= 0, got {value:g}", filename, lineno, col, text)
            state.feed = value
        elif letter in "IJKRP" and letter not in state.axes:
            arc_words[letter] = (value, col)
        elif letter in state.axes:
            axis_words[letter] = (value, col)
        # N and the ignored letters: nothing to do
    if g64:
        _path_words(state, words, where)
    if motion_here is not None:
        state.motion = motion_here
    arc = state.motion in ("G2", "G3") and bool(axis_words)
    if arc and state.plane != 17:
        col = motion_col or min(c for v, c in axis_words.values())
        raise _error(f"arcs in the plane G{state.plane} are not supported (G17, the XY plane, "
                     "only)", filename, lineno, col, text)
    for letter, (value, col) in arc_words.items():
        if letter == "P" and dwell:
            continue
        if not arc:
            what = "a P word outside G4 (dwell) and arcs" if letter == "P" else \
                f"an {letter} word outside an arc (G2/G3 with axis words)"
            raise _error(f"{what} is not supported", filename, lineno, col, text)
        if letter == "K":
            raise _error("a K word in an arc of the XY plane (G17)", filename, lineno, col, text)
    if not axis_words:
        return None
    if dwell:
        col = next(c for _, (v, c) in axis_words.items())
        raise _error("axis words on a G4 (dwell) line", filename, lineno, col, text)
    if state.motion is None:
        col = min(c for v, c in axis_words.values())
        raise _error("axis words without a motion mode (G0, G1, G2, G3)", filename, lineno, col,
                     text)
    move = _move(state, axis_words, (filename, lineno, text), count)
    if arc:
        move = _arc_move(state, move, arc_words, (filename, lineno, text, motion_col))
    return move


def _arc_move(state: State, move: Move, words, where) -> Move:
    """The arc of a G2/G3 block (:func:`critera.verify.arcs.arc_geometry`) on ``move``."""
    from critera.verify.arcs import arc_geometry, radius_mismatch

    filename, lineno, text, col = where
    col = col or 1
    if move.start is None:
        raise _error("an arc as the first move: its start (the machine's position before the "
                     "program) is unknown", filename, lineno, col, text)
    f = state.factor
    has_ij = "I" in words or "J" in words
    if has_ij and "R" in words:
        raise _error("an arc with both I/J and R", filename, lineno, words["R"][1], text)
    if not has_ij and "R" not in words:
        raise _error("an arc needs I and J (its centre) or R (its radius)", filename, lineno,
                     col, text)
    turns = 1
    if "P" in words:
        p, pc = words["P"]
        if p != int(p) or p < 1:
            raise _error(f"P (the turns of an arc) must be a whole number >= 1, got {p:g}",
                         filename, lineno, pc, text)
        turns = int(p)
    x0, y0 = move.start[0], move.start[1]
    if has_ij:
        i, j = (words[k][0] * f if k in words else 0.0 for k in "IJ")
        centre = (i, j) if state.arc_absolute else (x0 + i, y0 + j)
        geo = arc_geometry((x0, y0), move.end[:2], move.motion == "G2", centre=centre,
                           turns=turns)
    else:
        geo = arc_geometry((x0, y0), move.end[:2], move.motion == "G2",
                           radius=words["R"][0] * f, turns=turns)
    if isinstance(geo, str):
        raise _error(geo, filename, lineno, col, text)
    unit_mm = _MM.get(state.robot_unit or "", 1.0)
    if has_ij and radius_mismatch(geo[2], geo[3], unit_mm):
        raise _error(f"the radius to the end of the arc ({geo[3]:.6g}) differs from the radius "
                     f"to its start ({geo[2]:.6g})", filename, lineno, col, text)
    if abs(geo[3] - geo[2]) > 1e-9 * max(geo[2], geo[3]):
        state.spirals += 1
    return replace(move, arc=geo)


def _move(state: State, axis_words, where, count) -> Move:
    filename, lineno, text = where
    start = state.pos
    new = list(start)
    for k, letter in enumerate(state.axes):
        if letter not in axis_words:
            continue
        value, col = axis_words[letter]
        scale = state.factor if k < 3 else 1.0  # lengths converted, angles never
        if state.incremental:
            if start[k] is None:
                raise _error(f"G91 (incremental) move of {letter} before any absolute "
                             f"position of {letter}: its start is unknown", filename, lineno, col,
                             text)
            new[k] = start[k] + value * scale
        else:
            new[k] = value * scale
        if not math.isfinite(new[k]):
            raise _error(f"{letter} is not a finite number", filename, lineno, col, text)
    missing = [letter for k, letter in enumerate(state.axes) if new[k] is None]
    if missing:
        col = min(c for v, c in axis_words.values())
        raise _error(f"the first move leaves {', '.join(missing)} unknown: the first motion "
                     f"block must give all of {' '.join(state.axes)} (the pose would depend on "
                     "the machine's position before the program)", filename, lineno, col, text)
    first = any(v is None for v in start)
    state.pos = new
    return Move(lineno, text, state.motion, None if first else tuple(start), tuple(new),
                state.feed, count, path_mode=state.path_mode)


#: letters that are never axis letters of the plain-motion fast path
_WORD_LETTERS = set("GMNFPQIJKRO")
_PLAIN_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)"


def plain_motion_pattern(axes: str):
    """The regular expression of a *plain motion line* for the axis letters ``axes``
    (None where an axis letter is also a word letter: no fast path): an optional ``N``
    number, an optional ``G0`` / ``G1``, axis words in the order of ``axes``, an
    optional unsigned ``F``, upper case, separated by spaces or tabs (or nothing), and
    nothing else.  Group 1 is the motion digit, groups 2 … 7 the axes, 8 the feed."""
    import re

    if set(axes) & _WORD_LETTERS or len(set(axes)) != len(axes):
        return None
    sep = r"[ \t]*"
    parts = [sep, rf"(?:N[0-9]+{sep})?", rf"(?:G([01])(?![.0-9]){sep})?"]
    parts += [rf"(?:{a}({_PLAIN_NUMBER}){sep})?" for a in axes]
    parts.append(r"(?:F([0-9]+(?:\.[0-9]*)?|\.[0-9]+)[ \t]*)?")
    # the lines a post writes (``G1 X… Y… Z… A… B… C…``, single spaces, every axis, an
    # optional feed): a shorter expression tried first, with the same groups on them
    canonical = (r"G([01]) " + " ".join(f"{a}({_PLAIN_NUMBER})" for a in axes)
                 + r"(?: F([0-9]+(?:\.[0-9]*)?|\.[0-9]+))?")
    return _PlainPattern(re.compile(canonical), re.compile("".join(parts)))


class _PlainPattern:
    """The plain motion line's expression (:func:`plain_motion_pattern`), matched through
    a shorter one first: every line the shorter one matches, the full one matches with
    the same groups (a subset of its lines: every word present, one space between)."""

    __slots__ = ("canonical", "general")

    def __init__(self, canonical, general):
        self.canonical, self.general = canonical, general

    def fullmatch(self, text):
        """The match of ``text`` (None: not a plain motion line)."""
        m = self.canonical.fullmatch(text)
        return m if m is not None else self.general.fullmatch(text)


def plain_motion(state: State, pattern, text: str, lineno: int, count: int) -> Move | None:
    """The :class:`Move` of ``text`` when it is a plain motion line (see
    :func:`plain_motion_pattern`) that :func:`interpret` would read without a question:
    a straight move (``G0`` / ``G1`` given or modal), at least one axis word, every
    axis's start known, every new coordinate finite.  It is then exactly the move
    :func:`interpret` makes from the line's words (the same numbers through
    :func:`float`, the same unit factor and incremental sum, the same state after it).
    None, with ``state`` untouched, for any other line: the caller reads it the general
    way (which also positions any error)."""
    m = pattern.fullmatch(text)
    if m is None:
        return None
    g, *words, feed = m.groups()
    motion = state.motion if g is None else ("G0" if g == "0" else "G1")
    start = state.pos
    if motion not in ("G0", "G1") or None in start:
        return None
    new = list(start)
    factor, incremental = state.factor, state.incremental
    moved = False
    for k, word in enumerate(words):
        if word is None:
            continue
        moved = True
        value = float(word) * (factor if k < 3 else 1.0)  # lengths converted, angles never
        v = start[k] + value if incremental else value
        if not math.isfinite(v):
            return None
        new[k] = v
    if not moved:
        return None
    if feed is not None:
        value = float(feed)
        if not math.isfinite(value):
            return None
        state.feed = value
    state.motion = motion
    state.pos = new
    return Move.line_move(lineno, text, motion, tuple(start), tuple(new), state.feed, count,
                          state.path_mode)
