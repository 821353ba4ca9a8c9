"""The corpus of broken files (tests/dsl/broken/) and what the user is told about each."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from critera.dsl import parse_criterion, parse_expression, parse_maple
from critera.dsl.parser import MAX_SOURCE_CHARS
from critera.errors import InputError

BROKEN = Path(__file__).parent / "broken"
EXPECTED = tomllib.loads((BROKEN / "expected.toml").read_text(encoding="utf-8"))
FILES = sorted(p.name for p in BROKEN.iterdir() if p.suffix in (".crit", ".mpl"))

#: Things lark calls its terminals; none may reach a user.
RAW_NAMES = re.compile(
    r"__ANON|\$END|\b(RPAR|LPAR|NUMBER|NAME|COMMA|SEMI|COLON|ASSIGN|STAR|SLASH|POW|PLUS|MINUS"
    r"|WS|COMMENT)\b|Token\(|Tree\(|expr__"
)


def unquoted(message: str) -> str:
    """The message without the quoted user text ('COLON' may well be a user's name)."""
    return re.sub(r"'[^']*'", "''", message)

TRAJECTORY = dict(required=("x", "y", "z", "p", "t"), aliases={"psi": "p", "theta": "t"},
                  kind="trajectory")
WRENCH = dict(allowed=("Fx", "Fy", "Fz", "Mx", "My", "Mz"), kind="wrench")


def parse_as(mode, text, filename, symbols):
    if mode == "criterion":
        return parse_criterion(text, filename, symbols)
    if mode == "trajectory":
        return parse_maple(text, filename, {"T": symbols["T"]}, **TRAJECTORY)
    if mode == "wrench":
        names = ["T", "x", "y", "z", "psi", "theta", "phi", "p", "t", "f"]
        return parse_maple(text, filename, {n: symbols[n] for n in names}, **WRENCH)
    raise AssertionError(mode)


def test_corpus_is_large_and_complete():
    assert len(FILES) >= 20
    assert sorted(EXPECTED) == FILES
    assert sum(f.endswith(".mpl") for f in FILES) >= 5


def check_rendering(err: InputError, text: str, line: int, column: int) -> None:
    rendered = str(err)
    lines = rendered.splitlines()
    assert lines[0].startswith(f"{err.filename}:{line}:{column}: "), rendered
    source = text.splitlines()[line - 1].expandtabs(1) if text.splitlines() else ""
    if text.strip():
        assert lines[1] == "    " + source, rendered
        assert lines[2] == "    " + " " * (column - 1) + "^", rendered
    assert not RAW_NAMES.search(unquoted(err.message)), err.message


@pytest.mark.parametrize("name", FILES)
def test_broken_file(name, symbols):
    exp = EXPECTED[name]
    text = (BROKEN / name).read_text(encoding="utf-8")
    with pytest.raises(InputError) as ei:
        parse_as(exp["mode"], text, name, symbols)
    err = ei.value
    assert (err.line, err.column) == (exp["line"], exp["column"]), str(err)
    assert exp["message"] in err.message, str(err)
    check_rendering(err, text, exp["line"], exp["column"])


def test_unknown_names_list_the_known_ones(symbols):
    text = (BROKEN / "unknown_symbol.crit").read_text()
    with pytest.raises(InputError) as ei:
        parse_criterion(text, "unknown_symbol.crit", symbols)
    msg = ei.value.message
    assert "known names:" in msg
    for n in ("tau1", "rho6", "det", "psi", "p", "Pi", "E", "Fx", "T"):
        assert re.search(rf"\b{re.escape(n)}\b", msg.split("known names:")[1])
    text = (BROKEN / "unknown_function.crit").read_text()
    with pytest.raises(InputError) as ei:
        parse_criterion(text, "unknown_function.crit", symbols)
    tail = ei.value.message.split("known functions:")[1]
    for n in ("Max", "Min", "abs", "sqrt", "sqr", "exp", "log", "ln", "sin", "cos", "tan",
              "atan", "pow"):
        assert re.search(rf"\b{n}\b", tail)


def test_source_too_large(symbols):
    text = "1+" * (MAX_SOURCE_CHARS // 2) + "1"
    with pytest.raises(InputError) as ei:
        parse_criterion(text, "big.crit", symbols)
    assert "too large" in ei.value.message and "big.crit" in str(ei.value)


@pytest.mark.parametrize(
    "text",
    [
        "(" * 5000 + "tau1" + ")" * 5000,
        "-" * 5000 + "tau1",
        "2^" * 5000 + "2",
        "abs(" * 3000 + "tau1" + ")" * 3000,
        "(" * 100000,
    ],
)
def test_deep_nesting_is_refused_cleanly(symbols, text):
    with pytest.raises(InputError) as ei:
        parse_criterion(text, "deep.crit", symbols)
    msg = ei.value.message
    assert "nested too deeply" in msg or "unexpected end of file" in msg or "too long" in msg


def test_nesting_within_the_limit_is_fine(symbols):
    e = parse_criterion("(" * 150 + "tau1" + ")" * 150, "ok.crit", symbols).expr
    assert e == symbols["tau1"]
    text = "tau1" + "".join(f" + {i}*tau2" for i in range(2000))  # long, but flat
    parse_criterion(text, "long.crit", symbols)


def test_definitions_that_blow_up_are_refused(symbols):
    lines = ["a0 := x + 1;"] + [f"a{i} := a{i-1} + sin(a{i-1});" for i in range(1, 40)]
    with pytest.raises(InputError) as ei:
        parse_criterion("\n".join(lines) + "\na39", "blow.crit", symbols)
    assert "too large" in ei.value.message


def test_maple_errors_in_an_expression_string_point_into_the_toml(symbols):
    toml = '[[compare]]\nphi = "-p +* 2"\n'
    with pytest.raises(InputError) as ei:
        parse_expression("-p +* 2", "problem.toml", symbols, line=2, column=8, file_text=toml)
    err = ei.value
    assert (err.line, err.column) == (2, 12)
    check_rendering(err, toml, 2, 12)
