"""The reader's fast paths (a plain line's words by one regular expression, a plain
motion line straight to its move) against the general reader: the same moves, the same
notes, the same errors at the same line and column, on programs written to mix plain
lines with everything the general reader handles; and a program read in pieces gives
the moves of the whole."""

from __future__ import annotations

import random

import pytest

from critera.errors import InputError
from critera.plugin.specs import Reader
from critera.verify import interpreter, reader, words
from critera.verify.reader import ReadNotes, read_moves

GENHEX = Reader("XYZABC", "xyz-rpy")


def _read(path, unit="mm", start=None):
    notes = ReadNotes()
    try:
        got = list(read_moves(path, GENHEX, unit, notes, start))
    except InputError as e:
        return ("error", e.message, e.line, e.column)
    return got, notes


def _general(monkeypatch, path, unit="mm", start=None):
    """The same read with both fast paths off."""
    with monkeypatch.context() as m:
        m.setattr(reader, "plain_motion_pattern", lambda axes: None)
        m.setattr(words, "_PLAIN", _Never())
        return _read(path, unit, start)


class _Never:
    def fullmatch(self, text):
        return None


def _number(rng):
    v = rng.uniform(-500, 500)
    form = rng.choice(["{:.9f}", "{:.3f}", "{:.0f}", "{:.0f}.", "{:g}", "{:+.4f}"])
    s = form.format(v)
    if rng.random() < 0.1 and s.lstrip("+-").startswith("0."):
        s = s.replace("0.", ".", 1)
    if rng.random() < 0.05:
        s = s[0] + " " + s[1:] if s[0] in "+-" else s
    return s


def _line(rng):
    kind = rng.random()
    axes = [a for a in "XYZABC" if rng.random() < 0.7] or ["X"]
    sep = rng.choice([" ", "", "\t", "  "])
    body = sep.join(f"{a if rng.random() < 0.9 else a.lower()}{_number(rng)}" for a in axes)
    pre = rng.choice(["", "G1 ", "G0 ", "G01 ", "N12 G1 ", "g1 ", "G1.0 "])
    post = rng.choice(["", "", " F40.000000", " F100", " F.5", " (c)", " ; x", "  "])
    if kind < 0.05:
        return rng.choice(["G91", "G90", "G20", "G21", "G61", "G64 P0.01", "M5", "(only)", "",
                           "   ", "%", "F30", "N5", "G4 P1", "G17"])
    return pre + body + post


@pytest.mark.parametrize("seed", range(12))
def test_fast_paths_read_what_the_general_reader_reads(tmp_path, monkeypatch, seed):
    rng = random.Random(seed)
    lines = ["G21 G90 G61", "G1 X1 Y2 Z3 A4 B5 C6 F10"]
    lines += [_line(rng) for _ in range(300)]
    if seed % 3 == 1:  # an error somewhere: the same message, line and column
        lines.insert(rng.randrange(2, len(lines)), rng.choice(
            ["G1 X1 X2", "G1 X1 E5", "G1 X1 O3", "G1 X#1", "G1 Q2 X1", "G1 F-1 X2",
             "G1 X" + "9" * 240, "G1 X1..2"]))
    if seed % 4 == 2:
        lines.append("M2")
        lines.append("G1 X99")
    p = tmp_path / "p.ngc"
    p.write_text("\n".join(lines) + "\n")
    unit = "in" if seed % 2 else "mm"
    fast, general = _read(p, unit), _general(monkeypatch, p, unit)
    assert fast[0] == general[0] and (fast[0] == "error" or len(fast[0]) > 200)
    assert fast[1] == general[1]
    if fast[0] != "error":
        assert fast[2:] == general[2:]


def test_a_first_move_that_leaves_an_axis_unknown_is_refused_on_both_paths(tmp_path,
                                                                          monkeypatch):
    p = tmp_path / "p.ngc"
    p.write_text("G1 X1 Y2\n")
    fast, general = _read(p), _general(monkeypatch, p)
    assert fast == general and fast[0] == "error" and "unknown" in fast[1]
    fast, general = _read(p, start=(0, 0, 20, 0, 0, 0)), _general(monkeypatch, p,
                                                                  start=(0, 0, 20, 0, 0, 0))
    assert fast[0] == general[0] and fast[0][0].start == (0.0, 0.0, 20.0, 0.0, 0.0, 0.0)


def test_the_plain_pattern_is_off_where_an_axis_is_a_word_letter():
    assert interpreter.plain_motion_pattern("XYZABC") is not None
    assert interpreter.plain_motion_pattern("XYZIJK") is None
    assert interpreter.plain_motion_pattern("XYZABF") is None


def test_a_program_read_in_pieces_gives_the_moves_of_the_whole(tmp_path):
    """The reader streams: the moves of the pieces of a program (each piece with the
    modal state and the position the previous one left) are the moves of the whole."""
    rng = random.Random(7)
    body = ["G1 X1 Y2 Z3 A4 B5 C6 F10"] + [_line(rng) for _ in range(400)]
    body = [ln for ln in body if ln.strip() not in ("%", "G91", "G20")]
    whole = tmp_path / "whole.ngc"
    whole.write_text("G21 G90 G61\n" + "\n".join(body) + "\n")
    moves = list(read_moves(whole, GENHEX, "mm"))
    cut = len(body) // 2
    first = tmp_path / "a.ngc"
    first.write_text("G21 G90 G61\n" + "\n".join(body[:cut]) + "\n")
    a = list(read_moves(first, GENHEX, "mm"))
    second = tmp_path / "b.ngc"
    feed = next(m.feed for m in reversed(a))
    second.write_text(f"G21 G90 G61 G1 F{feed!r}\n" + "\n".join(body[cut:]) + "\n")
    b = list(read_moves(second, GENHEX, "mm", start=a[-1].end))
    assert [m.end for m in a + b] == [m.end for m in moves]
    assert [m.start for m in b] == [m.start for m in moves[len(a):]]
    assert [m.feed for m in b] == [m.feed for m in moves[len(a):]]


def test_the_canonical_expression_gives_the_general_ones_groups():
    """The shorter expression tried first matches only lines the full one matches, with
    the same groups (random lines, and the canonical form with numbers of every shape)."""
    pat = interpreter.plain_motion_pattern("XYZABC")
    rng = random.Random(11)
    lines = [_line(rng) for _ in range(3000)]
    lines += ["G1 " + " ".join(f"{a}{_number(rng)}" for a in "XYZABC")
              + rng.choice(["", " F10", " F.5", " F12.", "  F1", " F-1", " F1e3", " "])
              for _ in range(3000)]
    canonical = 0
    for text in lines:
        m = pat.canonical.fullmatch(text)
        g = pat.general.fullmatch(text)
        if m is not None:
            canonical += 1
            assert g is not None and m.groups() == g.groups(), text
        got = pat.fullmatch(text)
        assert (got is None) == (g is None) and (got is None or got.groups() == g.groups())
    assert canonical > 1000
