"""Building the lark parsers of the DSL and turning lark's errors into words.

Three parsers, each built once (``functools.lru_cache``), all LALR with
positions propagated to the tree:

* ``criteria``   — ``grammars/criteria.lark``, start ``criteria``;
* ``maple``      — ``grammars/maple.lark``, start ``maple``;
* ``expression`` — ``grammars/maple.lark``, start ``expression`` (a bare
  expression, e.g. the law ``phi = "-p"`` of a problem file).

Both grammars import the common expression grammar ``grammars/expr.lark``.

A lark exception never leaves this module: :func:`parse_tree` converts every
:class:`lark.exceptions.UnexpectedInput` into a :class:`critera.errors.InputError`
whose message says, in words, what was found and what was expected
("unexpected ')': expected a number, a name, '(' or '-'"), with the file, line,
column, the source line and a caret.  Raw terminal names (``RPAR``,
``__ANON_0``, ``$END``) never reach the user: :data:`TERMINAL_WORDS` maps
them, and an unknown one is called "another symbol".
"""

from __future__ import annotations

import functools
import io
import re
from importlib import resources
from pathlib import Path
from typing import Iterable

from lark import Lark, Token, Tree
from lark.exceptions import (
    LarkError,
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)

from critera import diskcache
from critera.errors import InputError, offset_to_linecol

#: Largest source accepted (characters); larger input is refused up front.
MAX_SOURCE_CHARS = 1_000_000
#: Most tokens (numbers, names, operators, brackets, separators) in one source,
#: counted up front: parsing and building cost up to ~0.1 ms per token, so this
#: keeps any accepted file well under a second.
MAX_TOKENS = 10_000
#: Deepest nesting of parentheses, checked while counting tokens (the expression
#: builder's own limit, :data:`critera.dsl.expr_builder.MAX_DEPTH`, also counts
#: calls, signs and powers).
MAX_PAREN_DEPTH = 200
#: Most lines in one source (comments and blank lines cost the lexer time too).
MAX_LINES = 100_000

_SCAN = re.compile(
    r"#[^\n]*|[A-Za-z_][A-Za-z0-9_]*|(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|\*\*|:=|\S"
)

GRAMMAR_PACKAGE = "critera.grammars"
_GRAMMAR_DIR = Path(__file__).resolve().parents[2] / "grammars"

#: (grammar file, start symbol) of each parser.
PARSERS = {
    "criteria": ("criteria.lark", "criteria"),
    "maple": ("maple.lark", "maple"),
    "expression": ("maple.lark", "expression"),
}

#: Terminal name -> how an error message says it.
TERMINAL_WORDS = {
    "NUMBER": "a number",
    "NAME": "a name",
    "LPAR": "'('",
    "RPAR": "')'",
    "COMMA": "','",
    "PLUS": "'+'",
    "MINUS": "'-'",
    "STAR": "'*'",
    "SLASH": "'/'",
    "POW": "'^'",
    "ASSIGN": "':='",
    "COLON": "':'",
    "SEMI": "';'",
    "$END": "the end of the file",
}

_OPERATORS = ("PLUS", "MINUS", "STAR", "SLASH", "POW")
_OPERAND_START = ("NUMBER", "NAME", "LPAR")

#: The order in which expected things are listed.
_ORDER = (
    "NUMBER", "NAME", "LPAR", "MINUS", "PLUS", "@operator", "STAR", "SLASH",
    "POW", "RPAR", "COMMA", "ASSIGN", "COLON", "SEMI", "$END",
)


# --------------------------------------------------------------------------- building


def _open_grammar(grammar: str, start: str) -> Lark:
    options = dict(parser="lalr", propagate_positions=True, start=start)
    try:
        resources.files(GRAMMAR_PACKAGE)
        return Lark.open_from_package(GRAMMAR_PACKAGE, grammar, **options)
    except (ImportError, OSError):
        # Running from a source checkout that is not installed: the package
        # `critera.grammars` only exists once pyproject's package-dir mapping
        # applies, so read the files from the top-level grammars/ folder.
        return Lark.open(str(_GRAMMAR_DIR / grammar), **options)


def _grammar_texts() -> list[bytes]:
    """The bytes of every grammar file (a grammar imports the others), by name."""
    try:
        files = resources.files(GRAMMAR_PACKAGE)
        items = [(f.name, f.read_bytes()) for f in files.iterdir() if f.name.endswith(".lark")]
    except (ImportError, OSError):
        items = [(f.name, f.read_bytes()) for f in _GRAMMAR_DIR.glob("*.lark")]
    return [b"%s\0%s" % (name.encode(), text) for name, text in sorted(items)]


def _cache_name(kind: str) -> str:
    """The name of parser ``kind``'s entry in the cache on disk: a hash of the grammars'
    bytes, the start symbol, lark's and critera's versions and this module's source (where
    the options are), so that any change to them makes another entry."""
    import lark

    from critera import __version__

    grammar, start = PARSERS[kind]
    parts = [kind, grammar, start, f"lark {lark.__version__}", f"critera {__version__}",
             Path(__file__).read_bytes(), *_grammar_texts()]
    return f"lark-{kind}-{diskcache.key(*parts)}.pickle"


def _build_cached(kind: str) -> Lark:
    """Parser ``kind`` from the cache on disk where an entry loads, else built from the
    grammar (and stored there).  A loaded parser is lark's own serialisation of the built
    one (``Lark.save`` / ``Lark.load``: the same terminals, rules and LALR tables), so it
    parses and fails exactly as the built one does; an entry that does not load is ignored."""
    grammar, start = PARSERS[kind]
    if diskcache.directory() is None:
        return _open_grammar(grammar, start)
    try:
        name = _cache_name(kind)
    except OSError:  # a grammar file that cannot be read: build, and let lark say why
        return _open_grammar(grammar, start)
    data = diskcache.read(name)
    if data is not None:
        try:
            parser = Lark.load(io.BytesIO(data))
            if parser.options.propagate_positions is True and parser.options.start == [start]:
                return parser
        except Exception:  # noqa: BLE001 - a corrupt or foreign entry: rebuilt below
            pass
    parser = _open_grammar(grammar, start)
    buf = io.BytesIO()
    parser.save(buf)
    diskcache.write(name, buf.getvalue())
    return parser


@functools.lru_cache(maxsize=None)
def get_parser(kind: str) -> Lark:
    """The cached lark parser ``kind`` (``"criteria"``, ``"maple"`` or ``"expression"``):
    read from the cache on disk (:mod:`critera.diskcache`) where it is there, built from
    the grammar otherwise."""
    return _build_cached(kind)


# --------------------------------------------------------------------------- words


def _base_name(name: str) -> str:
    name = str(name)
    # lark namespaces imported terminals as `expr__NAME`
    return name.rsplit("__", 1)[-1] if "__" in name.strip("_") else name


def terminal_word(name: str, eof: str = "the end of the file") -> str:
    """How an error message names terminal ``name`` (never the raw name)."""
    base = _base_name(name)
    if base == "$END":
        return eof
    return TERMINAL_WORDS.get(base, "another symbol")


def _join(words: list[str]) -> str:
    if not words:
        return ""
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def describe_expected(names: Iterable[str], eof: str = "the end of the file") -> str:
    """The expected terminals ``names`` in words, e.g. "a number, a name, '(' or '-'".

    All five operators together read "an operator"; when an operand may start
    here the unary '+' is left out (it is allowed, but listing it only adds noise).
    """
    bases = {_base_name(n) for n in names}
    keys: set[str] = set(bases)
    if all(op in keys for op in _OPERATORS):
        keys -= set(_OPERATORS)
        keys.add("@operator")
    if all(k in keys for k in _OPERAND_START):
        keys.discard("PLUS")
    words = []
    for k in _ORDER:
        if k in keys:
            words.append("an operator" if k == "@operator" else terminal_word(k, eof))
    unknown = keys - set(_ORDER)
    if unknown and not words:
        words.append("something else")
    return _join(words)


def describe_token(token: Token, eof: str = "end of file") -> str:
    """What was found, in words: "name 'y'", "number '2'", "')'", "end of file"."""
    base = _base_name(token.type)
    if base == "$END":
        return eof
    if base == "NUMBER":
        return f"number '{token}'"
    if base == "NAME":
        return f"name '{token}'"
    word = TERMINAL_WORDS.get(base)
    if word is not None:
        return word
    return _quote_char(str(token)[:20])


def _quote_char(ch: str) -> str:
    if ch and all(c.isprintable() and not c.isspace() for c in ch):
        return f"'{ch}'"
    return " ".join(f"U+{ord(c):04X}" for c in ch) or "nothing"


# --------------------------------------------------------------------------- limits


def check_source(text: str, filename: str, what: str = "file") -> str:
    """Refuse oversized input; drop a leading byte-order mark."""
    if not isinstance(text, str):
        raise InputError(f"the {what} is not text", filename)
    if len(text) > MAX_SOURCE_CHARS:
        raise InputError(
            f"the {what} is too large ({len(text)} characters; at most "
            f"{MAX_SOURCE_CHARS} are accepted)",
            filename,
        )
    if text.startswith("\ufeff"):
        text = text[1:]
    lines = text.count("\n") + 1
    if lines > MAX_LINES:
        raise InputError(
            f"the {what} has too many lines ({lines}; at most {MAX_LINES} are accepted)",
            filename, MAX_LINES + 1, 1, text=text,
        )
    _check_tokens(text, filename, what)
    return text


def _check_tokens(text: str, filename: str, what: str) -> None:
    """Refuse a source of more than :data:`MAX_TOKENS` tokens, or nested deeper than
    :data:`MAX_PAREN_DEPTH` parentheses, at the first token too many."""
    count = depth = 0
    for m in _SCAN.finditer(text):
        token = m.group()
        if token.startswith("#"):
            continue
        count += 1
        depth = depth + 1 if token == "(" else max(0, depth - 1) if token == ")" else depth
        if depth > MAX_PAREN_DEPTH:
            message = (f"the expression is nested too deeply (more than {MAX_PAREN_DEPTH} levels "
                       "of parentheses, calls, signs or powers)")
        elif count > MAX_TOKENS:
            message = (f"the {what} is too long (more than {MAX_TOKENS} numbers, names, "
                       "operators and brackets)")
        else:
            continue
        raise InputError(message, filename, *offset_to_linecol(text, m.start()), text=text)


# --------------------------------------------------------------------------- parsing


def _tokens_before(parser: Lark, text: str, pos: int) -> list[Token]:
    """The significant tokens of ``text`` that start before offset ``pos``."""
    out: list[Token] = []
    try:
        for tok in parser.lex(text):
            if tok.start_pos is None or tok.start_pos >= pos:
                break
            out.append(tok)
    except LarkError:
        pass
    return out


def _accepts_after(parser: Lark, tokens: list[Token]) -> set[str] | None:
    """The terminals the parser accepts after ``tokens`` (None if they do not parse)."""
    try:
        ip = parser.parse_interactive("")
        for tok in tokens:
            ip.feed_token(tok)
        return set(ip.accepts())
    except LarkError:
        return None


def _unclosed_lpar(tokens: list[Token]) -> Token | None:
    stack: list[Token] = []
    for tok in tokens:
        base = _base_name(tok.type)
        if base == "LPAR":
            stack.append(tok)
        elif base == "RPAR" and stack:
            stack.pop()
    return stack[-1] if stack else None


def _count_lpar_balance(tokens: list[Token]) -> int:
    depth = 0
    for tok in tokens:
        base = _base_name(tok.type)
        if base == "LPAR":
            depth += 1
        elif base == "RPAR":
            depth -= 1
    return depth


def _error_offset(text: str, line: int, column: int) -> int:
    """0-based character offset of 1-based (line, column) in ``text``."""
    lines = text.splitlines(keepends=True)
    off = sum(len(s) for s in lines[: max(0, line - 1)])
    return off + max(0, column - 1)


def _hints(
    kind: str,
    parser: Lark,
    text: str,
    found: Token | None,
    found_pos: int,
    found_line: int,
    expected: set[str],
) -> str:
    tokens = _tokens_before(parser, text, found_pos)
    prev = tokens[-1] if tokens else None
    base = _base_name(found.type) if found is not None else None
    hints: list[str] = []
    prev_base = _base_name(prev.type) if prev is not None else None
    operand_end = prev_base in ("NUMBER", "NAME", "RPAR")
    if base in ("$END", "COLON", "SEMI", "ASSIGN") and "RPAR" in expected:
        lpar = _unclosed_lpar(tokens)
        if lpar is not None:
            hints.append(f"the '(' at line {lpar.line}, column {lpar.column} is never closed")
    elif base == "RPAR" and _count_lpar_balance(tokens) <= 0:
        hints.append("there is no '(' to close")
    elif (
        base in ("NUMBER", "NAME", "LPAR")
        and prev is not None
        and operand_end
        and "STAR" in expected
    ):
        terminators = [t for t in ("SEMI", "COLON") if t in expected]
        if kind == "criteria" and "$END" in expected and prev.line != found_line:
            hints.append(
                "a criteria file holds one expression after its definitions; "
                "is an operator missing?"
            )
        elif prev.line != found_line and terminators:
            which = " or ".join(terminal_word(t) for t in terminators)
            hints.append(f"is a {which} missing at the end of line {prev.line}?")
        elif prev.line == found_line:
            hints.append("write '*' to multiply")
    elif (
        base == "COMMA"
        and prev_base == "NUMBER"
        and 0 < found_pos < len(text) - 1
        and text[found_pos - 1].isdigit()
        and text[found_pos + 1].isdigit()
    ):
        hints.append("decimal numbers are written with '.'")
    return f" ({'; '.join(hints)})" if hints else ""


def parse_tree(text: str, filename: str, kind: str, what: str = "file") -> Tree:
    """Parse ``text`` with parser ``kind``; every syntax error becomes an InputError.

    ``what`` names the input in messages ("file", "expression").
    """
    parser = get_parser(kind)
    eof_found = "end of file" if what == "file" else f"end of the {what}"
    eof_expected = "the end of the file" if what == "file" else f"the end of the {what}"
    try:
        return parser.parse(text)
    except UnexpectedCharacters as e:
        line, column = _pos(e, text)
        ch = text[e.pos_in_stream] if 0 <= e.pos_in_stream < len(text) else ""
        # The contextual lexer's `allowed` is the lookahead set of a (possibly
        # merged) LALR state; replaying the tokens before the error gives the
        # exact set of what may come next.
        expected = _accepts_after(parser, _tokens_before(parser, text, e.pos_in_stream))
        if expected is None:
            expected = set(e.allowed or ())
        msg = f"unexpected character {_quote_char(ch)}"
        exp = describe_expected(expected, eof_expected)
        if exp:
            msg += f": expected {exp}"
        if ch == "=":
            msg += " (definitions and assignments are written ':='; there is no '=' operator)"
        elif ch and ch in "[]{}":
            msg += " (use '(' and ')' to group)"
        elif ch == ":" and kind == "criteria":
            msg += " (definitions in a criteria file end with ';')"
        elif ch == '"' or ch == "'":
            msg += " (there are no strings in expressions)"
        raise InputError(msg, filename, line, column, text=text) from None
    except UnexpectedToken as e:
        tok = e.token
        expected = set(e.accepts or e.expected or ())
        base = _base_name(tok.type)
        tokens_before_any = base == "$END" and not _tokens_before(parser, text, len(text))
        if tokens_before_any:
            if kind == "criteria":
                msg = "the file is empty: a criteria file must contain an expression"
            else:
                msg = f"the {what} is empty"
            raise InputError(msg, filename, 1, 1, text=text) from None
        if base == "$END":
            line = getattr(tok, "end_line", None) or tok.line
            column = getattr(tok, "end_column", None) or tok.column
            pos = len(text)
        else:
            line, column = tok.line, tok.column
            pos = tok.start_pos if tok.start_pos is not None else _error_offset(text, line, column)
        msg = f"unexpected {describe_token(tok, eof_found)}"
        exp = describe_expected(expected, eof_expected)
        if exp:
            msg += f": expected {exp}"
        msg += _hints(kind, parser, text, tok, pos, line, {_base_name(n) for n in expected})
        raise InputError(msg, filename, _int(line), _int(column), text=text) from None
    except UnexpectedEOF as e:  # not raised by LALR, kept for safety
        exp = describe_expected(set(e.expected or ()), eof_expected)
        msg = f"unexpected {eof_found}" + (f": expected {exp}" if exp else "")
        lines = text.splitlines() or [""]
        raise InputError(msg, filename, len(lines), len(lines[-1]) + 1, text=text) from None
    except UnexpectedInput as e:  # any other lark input error
        line, column = _pos(e, text)
        raise InputError("syntax error", filename, line, column, text=text) from None
    except LarkError:
        raise InputError("syntax error", filename, text=text) from None
    except RecursionError:
        raise InputError(f"the {what} is nested too deeply", filename) from None


def _int(v) -> int | None:
    return v if isinstance(v, int) and v > 0 else None


def _pos(e: UnexpectedInput, text: str) -> tuple[int | None, int | None]:
    return _int(getattr(e, "line", None)), _int(getattr(e, "column", None))
