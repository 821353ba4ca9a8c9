"""The words of one RS274/NGC line, as LinuxCNC's interpreter reads them: comments
blanked, each word a letter and a number with the column of its letter.

:func:`line_words` gives ``[(letter, value, column)]`` for a line.  A plain line — words
of known letters and decimal numbers separated by spaces or tabs, nothing else — is
read by one regular expression (:data:`_PLAIN`, the fast path of the long programs);
any other line by the character-by-character scanner (:func:`_scan_words`), which also
positions every error.  Both give the same words for a plain line: the same number
pattern (its text, spaces and tabs removed, through :func:`float`), the same columns,
and a plain line with a word the scanner would refuse (an unknown letter, a letter
given twice) goes to the scanner to be refused there.
"""

from __future__ import annotations

import re

from critera.errors import InputError

_SPACE = re.compile(r"\s+")
_NUMBER = re.compile(r"\s*([+-]?\s*(?:\d+(?:\.\d*)?|\.\d+))")
#: a plain line: ASCII letters, each followed by a number of :data:`_NUMBER`'s form
#: (ASCII digits), separated by spaces and tabs; nothing else
_PLAIN = re.compile(r"[ \t]*+(?:[A-Za-z][ \t]*+[+-]?+[ \t]*+(?:[0-9]++(?:\.[0-9]*+)?+|\.[0-9]++)"
                    r"[ \t]*+)++")
#: one word of a plain line: its letter and its number
_PLAIN_WORD = re.compile(r"([A-Za-z])[ \t]*([+-]?[ \t]*(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+))")


def line_error(message, filename, line, column, text) -> InputError:
    """An :class:`~critera.errors.InputError` at ``FILE:LINE:COL`` of the program, with
    the line shown."""
    return InputError(message, filename, line, column, source_line=text)


def line_words(text: str, filename: str, lineno: int, letters: str) -> list:
    """``[(letter, value, column)]`` of the line ``text`` (its letters upper case, the
    columns 1-based); comments are skipped.  ``letters``: the letters the dialect reads.
    Bad characters, an unknown letter, a word without a number, a letter other than G
    and M given twice are :class:`~critera.errors.InputError` positioned on the line."""
    if _PLAIN.fullmatch(text) is not None:
        words = []
        seen = set()
        for m in _PLAIN_WORD.finditer(text):
            up = m.group(1).upper()
            num = m.group(2)
            if up not in letters or up == "O" or (up not in "GM" and up in seen):
                return _scan_words(text, filename, lineno, letters)  # refused there
            seen.add(up)
            if " " in num or "\t" in num:
                num = num.replace(" ", "").replace("\t", "")
            words.append((up, float(num), m.start() + 1))
        return words
    return _scan_words(text, filename, lineno, letters)


_error = line_error


def _next_special(text: str, i: int) -> int:
    """The index of the next '(' ')' or ';' from ``i`` (−1: none)."""
    found = [j for j in (text.find("(", i), text.find(")", i), text.find(";", i)) if j >= 0]
    return min(found) if found else -1


def _strip_comments(text: str, filename: str, lineno: int) -> str:
    """``text`` with comments replaced by spaces (columns kept)."""
    if "(" not in text and ";" not in text and ")" not in text:
        return text
    out = []
    i, n = 0, len(text)
    while i < n:
        j = _next_special(text, i)
        if j < 0:
            out.append(text[i:])
            break
        out.append(text[i:j])
        ch = text[j]
        if ch == ";":
            break
        if ch == ")":
            raise _error("')' without '(' (comments are '( … )')", filename, lineno, j + 1, text)
        k = text.find(")", j + 1)
        if k < 0:
            raise _error("unclosed comment: '(' without ')' on this line", filename, lineno,
                         j + 1, text)
        inner = text.find("(", j + 1, k)
        if inner >= 0:
            raise _error("nested comment: '(' inside a comment", filename, lineno, inner + 1,
                         text)
        out.append(" " * (k + 1 - j))
        i = k + 1
    return "".join(out)


def _scan_words(text: str, filename: str, lineno: int, letters: str) -> list:
    """``[(letter, value, column)]`` of a line without comments; bad characters,
    words without a number and words given twice are positioned errors."""
    body = _strip_comments(text, filename, lineno)
    words = []
    seen = {}
    i, n = 0, len(body)
    while i < n:
        ch = body[i]
        if ch.isspace():
            i = _SPACE.match(body, i).end()
            continue
        col = i + 1
        up = ch.upper()
        if ch == "%" and not body.strip(" \t%"):
            break
        if ch == "/" and not body[:i].strip():
            raise _error("block delete ('/') is not supported", filename, lineno, col, text)
        if ch in "#[":
            raise _error("parameters and expressions (#, [ ]) are not supported: write numbers",
                         filename, lineno, col, text)
        if not up.isalpha():
            raise _error(f"unexpected character '{ch}'", filename, lineno, col, text)
        if up == "O":
            raise _error("O-words (subroutines, loops) are not supported", filename, lineno, col,
                         text)
        if up not in letters:
            raise _error(f"unknown word '{up}' (this dialect reads "
                         f"{', '.join(sorted(set(letters)))})", filename, lineno, col, text)
        m = _NUMBER.match(body, i + 1)
        if m is None:
            rest = body[i + 1:].lstrip()
            if rest[:1] in ("#", "["):
                at = len(body) - len(rest) + 1
                raise _error("parameters and expressions (#, [ ]) are not supported: write "
                             "numbers", filename, lineno, at, text)
            raise _error(f"the word '{up}' needs a number", filename, lineno, col, text)
        value = float(m.group(1).replace(" ", "").replace("\t", ""))
        if up not in "GM":
            if up in seen:
                raise _error(f"'{up}' given twice on one line (first at column {seen[up]})",
                             filename, lineno, col, text)
            seen[up] = col
        words.append((up, value, col))
        i = m.end()
    return words
