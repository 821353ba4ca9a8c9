"""The one error type for bad user input, and the rendering of it.

Every file the user gives (criteria, MAPLE, robot TOML, problem TOML, …) reports
its problems as :class:`InputError`.  The message reads::

    FILE:LINE:COL: what is wrong
        offending source line
              ^

The CLI prints ``str(error)`` to stderr and exits with code 2; no traceback.
"""

from __future__ import annotations

from collections.abc import Iterable


class CriteraError(Exception):
    """Base class of critera's own errors."""


class SourceLocation:
    """A place in a user file: 1-based line and column, with the file's text.  (A plain
    class, not a dataclass: this module is imported by ``critera --version``, and
    dataclasses costs a cold start about 10 ms.)"""

    __slots__ = ("filename", "line", "column", "text")

    def __init__(self, filename: str, line: int | None = None, column: int | None = None,
                 text: str | None = None):  # text: the whole file, to show the offending line
        self.filename, self.line, self.column, self.text = filename, line, column, text

    def _fields(self):
        return (self.filename, self.line, self.column, self.text)

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._fields() == other._fields()

    __hash__ = None  # as a dataclass with eq and not frozen

    def __repr__(self) -> str:
        return (f"SourceLocation(filename={self.filename!r}, line={self.line!r}, "
                f"column={self.column!r}, text={self.text!r})")

    def source_line(self) -> str | None:
        if self.text is None or self.line is None:
            return None
        lines = self.text.splitlines()
        if 1 <= self.line <= len(lines):
            return lines[self.line - 1]
        return None


class InputError(CriteraError):
    """Bad user input: a file, line, column, message, the source line and a caret.

    ``filename`` may be ``"<string>"`` for expressions that do not come from a
    file.  ``line``/``column`` are 1-based; either may be ``None`` when the
    problem concerns the whole file (for example a missing file).
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        filename: str | None = None,
        line: int | None = None,
        column: int | None = None,
        text: str | None = None,
        source_line: str | None = None,
    ):
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        self.text = text
        if source_line is None and text is not None and line is not None:
            lines = text.splitlines()
            if 1 <= line <= len(lines):
                source_line = lines[line - 1]
        self.source_line = source_line
        super().__init__(self.render())

    def render(self) -> str:
        where = self.filename or "<input>"
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        out = f"{where}: {self.message}"
        if self.source_line is not None:
            src = self.source_line.expandtabs(1).rstrip("\n")
            out += "\n    " + src
            if self.column is not None:
                col = max(1, min(self.column, len(src) + 1))
                out += "\n    " + " " * (col - 1) + "^"
        return out

    def __str__(self) -> str:  # keep in sync if attributes are edited
        return self.render()


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to ``name`` (for 'did you mean …?' hints), or None."""
    candidates = list(candidates)
    for c in candidates:  # a difference of case only comes first
        if c.lower() == name.lower():
            return c
    import difflib  # only for a hint: not on every start-up

    matches = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    return matches[0] if matches else None


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'X'?)' or '' — appended to unknown-name messages."""
    best = closest(name, candidates)
    return f" (did you mean '{best}'?)" if best else ""


def suggest(name: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'X'?)' or '': a different case first (``fx`` -> ``Fx``), then a
    close spelling; never ``name`` itself."""
    candidates = list(dict.fromkeys(candidates))
    for c in candidates:
        if c != name and c.lower() == name.lower():
            return f" (did you mean '{c}'?)"
    return did_you_mean(name, candidates)


def offset_to_linecol(text: str, offset: int) -> tuple[int, int]:
    """1-based (line, column) of a 0-based character offset into ``text`` (clamped to it)."""
    offset = max(0, min(offset, len(text)))
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, col


class InputWarning(UserWarning):
    """Input that is probably a mistake but is not refused (an angle that looks like
    degrees, a CSV column that is ignored, a file skipped).  Issued with
    :func:`warn_input`; the CLI prints ``str(warning)`` on stderr — ``FILE:LINE:COL:
    warning: message`` with the source line and a caret, like :class:`InputError` — and
    the exit code does not change.  ``kind`` is ``"warning"`` or ``"note"``."""

    def __init__(self, message: str, filename: str | None = None, line: int | None = None,
                 column: int | None = None, text: str | None = None, kind: str = "warning"):
        self.message = message
        self.kind = kind
        self.location = InputError(f"{kind}: {message}", filename, line, column, text)
        super().__init__(self.location.render())

    def __str__(self) -> str:
        if self.location.filename is None:
            return f"{self.kind}: {self.message}"
        return self.location.render()


def warn_input(message: str, filename: str | None = None, line: int | None = None,
               column: int | None = None, text: str | None = None, kind: str = "warning") -> None:
    """Issue an :class:`InputWarning` (Python's :mod:`warnings`: scripts may filter it)."""
    import warnings

    warnings.warn(InputWarning(message, filename, line, column, text, kind), stacklevel=2)
