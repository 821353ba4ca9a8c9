"""The DSL layer: criteria files, MAPLE-style files and expression strings -> sympy.

Public API::

    parse_criterion(text, filename, symbols, functions=None) -> ParsedCriterion
    parse_maple(text, filename, symbols, functions=None, *, required=(), allowed=None,
                aliases=None, kind=None) -> ParsedMaple
    parse_expression(text, filename, symbols, functions=None, line=None, column=None,
                     *, file_text=None) -> sympy.Expr

``symbols`` maps every name usable in expressions (aliases included) to its
sympy Symbol (real); the Symbol's own name is the canonical name reported in
``symbols_used``.  ``functions`` maps names (aliases included) to
:class:`critera.plugin.specs.DSLFunction` records — a list of records is
accepted too, and ``None`` means the built-in functions of
:mod:`critera.dsl.functions`.  ``Pi`` and ``E`` are always the constants π and e.

Every problem in the input raises :class:`critera.errors.InputError` with the
file, line, column, source line and a caret; nothing else escapes for any
input text.  The input is never executed (see :mod:`critera.dsl.expr_builder`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from critera.dsl.functions import BUILTIN_FUNCTIONS, function_table
from critera.errors import InputError

# sympy, lark and the builders are imported by the parse functions, when they run: a
# module that only names this package's records (the built-in functions) imports neither
_LAZY = {"MAX_DEPTH": "critera.dsl.expr_builder", "CONSTANTS": "critera.dsl.namespace",
         "MAX_SOURCE_CHARS": "critera.dsl.parser"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "ParsedCriterion",
    "ParsedMaple",
    "parse_criterion",
    "parse_maple",
    "parse_expression",
    "BUILTIN_FUNCTIONS",
    "CONSTANTS",
    "MAX_DEPTH",
    "MAX_SOURCE_CHARS",
]


@dataclass
class ParsedCriterion:
    """A criteria file, built.

    ``expr``: the criterion with every definition substituted.
    ``definitions``: name -> expression (substituted), in file order.
    ``symbols_used``: sorted canonical names of the symbols ``expr`` depends on.
    """

    expr: sympy.Expr
    definitions: dict[str, sympy.Expr]
    symbols_used: list[str]
    source: str
    filename: str


@dataclass
class ParsedMaple:
    """A MAPLE-style file, built.

    ``assignments``: canonical name -> expression, in file order, earlier
    assignments substituted (so each depends only on the caller's symbols).
    ``symbols_used``: sorted canonical names of the caller's symbols used.
    ``positions``: canonical name -> (line, column) of the assigned name.
    """

    assignments: dict[str, sympy.Expr]
    symbols_used: list[str]
    filename: str
    positions: dict[str, tuple[int, int]] = field(default_factory=dict)
    source: str = ""


def _guarded(func):
    """Turn a RecursionError from deep inside sympy into an InputError."""

    @functools.wraps(func)
    def wrapper(text, filename, *args, **kwargs):
        try:
            return func(text, filename, *args, **kwargs)
        except RecursionError:
            raise InputError(
                "the input is nested too deeply to be handled", filename
            ) from None

    return wrapper


def _functions(functions) -> dict:
    return function_table(functions)


def _symbols_used(exprs: Iterable[Any], symbols: Mapping[str, Any]) -> list[str]:
    known = set(symbols.values())
    used: set[str] = set()
    for e in exprs:
        used |= {s.name for s in e.free_symbols if s in known}
    return sorted(used)


@_guarded
def parse_criterion(
    text: str,
    filename: str,
    symbols: Mapping[str, sympy.Symbol],
    functions: Mapping[str, Any] | Iterable[Any] | None = None,
) -> ParsedCriterion:
    """Parse and build a criteria file (docs/formats.md, criteria files)."""
    from critera.dsl.namespace import Namespace
    from critera.dsl.parser import check_source, parse_tree
    from critera.dsl.transformer import build_criterion

    text = check_source(text, filename)
    tree = parse_tree(text, filename, "criteria")
    ns = Namespace(filename, text, dict(symbols), _functions(functions))
    expr, definitions = build_criterion(tree, ns)
    return ParsedCriterion(
        expr=expr,
        definitions=definitions,
        symbols_used=_symbols_used([expr], symbols),
        source=text,
        filename=filename,
    )


def _quoted_list(names: list[str]) -> str:
    q = [f"'{n}'" for n in names]
    return q[0] if len(q) == 1 else ", ".join(q[:-1]) + " and " + q[-1]


@_guarded
def parse_maple(
    text: str,
    filename: str,
    symbols: Mapping[str, sympy.Symbol],
    functions: Mapping[str, Any] | Iterable[Any] | None = None,
    *,
    required: Iterable[str] = (),
    allowed: Iterable[str] | None = None,
    aliases: Mapping[str, str] | None = None,
    kind: str | None = None,
) -> ParsedMaple:
    """Parse and build a MAPLE-style file (docs/formats.md, MAPLE files).

    ``symbols``: the names the right-hand sides may use (``T``; for wrench
    files also the pose variables).  Names assigned in the file are local:
    later assignments use their values, earlier ones may not use them.
    ``required``: canonical names the file must assign (trajectory:
    ``("x", "y", "z", "p", "t")``); ``allowed``: when given, the only
    canonical names it may assign (wrench: ``Fx Fy Fz Mx My Mz``).
    ``aliases``: name as written -> canonical key (``{"psi": "p", "theta": "t"}``);
    the result is keyed by canonical names.  Assigning a name of ``symbols``
    that is neither required nor allowed, a constant or a function is an error.
    ``kind``: how messages name the file ("trajectory" -> "trajectory does not
    define 'z'"); default "the file".
    """
    from critera.dsl.namespace import Namespace
    from critera.dsl.parser import check_source, parse_tree
    from critera.dsl.transformer import build_maple

    text = check_source(text, filename)
    what = kind or "the file"
    required = list(dict.fromkeys(required))
    allowed_set = set(allowed) if allowed is not None else None
    aliases = dict(aliases or {})
    assignable = set(required) | (allowed_set or set())
    tree = parse_tree(text, filename, "maple")
    ns = Namespace(filename, text, dict(symbols), _functions(functions), aliases=aliases,
                   defined_word="assigned")
    assignments, positions = build_maple(tree, ns, allowed_set, assignable, what)
    missing = [r for r in required if r not in assignments]
    if missing:
        lines = text.splitlines()
        while lines and not lines[-1].strip():
            lines.pop()
        line = max(1, len(lines))
        column = len(lines[-1]) + 1 if lines else 1
        msg = f"{what} does not define {_quoted_list(missing)}"
        alt = [a for m in missing for a, c in aliases.items() if c == m and a != m]
        if alt:
            msg += f" (also accepted: {', '.join(repr(a) for a in alt)})"
        raise InputError(msg, filename, line, column, text=text)
    return ParsedMaple(
        assignments=assignments,
        symbols_used=_symbols_used(assignments.values(), symbols),
        filename=filename,
        positions=positions,
        source=text,
    )


@_guarded
def parse_expression(
    text: str,
    filename: str,
    symbols: Mapping[str, sympy.Symbol],
    functions: Mapping[str, Any] | Iterable[Any] | None = None,
    line: int | None = None,
    column: int | None = None,
    *,
    file_text: str | None = None,
) -> sympy.Expr:
    """Parse and build one expression string (e.g. ``phi = "-p"`` of a problem file).

    ``line``/``column`` (1-based): where the string's first character sits in
    ``filename`` (the character after the opening quote).  When given, error
    positions are offset into that file, and ``file_text`` (the whole file)
    supplies the source line shown under the message.  Without them, errors
    point into the expression itself.
    """
    from critera.dsl.namespace import Namespace
    from critera.dsl.parser import check_source, parse_tree
    from critera.dsl.transformer import build_expression

    try:
        text = check_source(text, filename, what="expression")
        tree = parse_tree(text, filename, "expression", what="expression")
        ns = Namespace(filename, text, dict(symbols), _functions(functions))
        return build_expression(tree, ns)
    except InputError as e:
        if line is None:
            raise
        raise _offset_error(e, line, column or 1, file_text) from None


def _offset_error(e: InputError, line: int, column: int, file_text: str | None) -> InputError:
    if e.line is None:
        new_line, new_col = line, column
    elif e.line == 1:
        new_line, new_col = line, column + (e.column or 1) - 1
    else:
        new_line, new_col = line + e.line - 1, e.column
    if file_text is not None:
        return InputError(e.message, e.filename, new_line, new_col, text=file_text)
    # No file text: show the expression's line where it sits in the file.
    src = e.source_line
    if src is not None and e.line == 1:
        src = " " * (column - 1) + src
    return InputError(e.message, e.filename, new_line, new_col, source_line=src)
