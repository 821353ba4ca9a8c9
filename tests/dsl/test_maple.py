"""MAPLE-style trajectory and wrench files, and expression strings in TOML files."""

from __future__ import annotations

import pytest
import sympy

from critera.dsl import ParsedMaple, parse_expression, parse_maple
from critera.errors import InputError

CIRCLE = """\
p:=0:
t:=5*Pi/180:
x:=3*sin(2*Pi*T):
y:=3*cos(2*Pi*T):
z:=56:
"""


def test_spec_circle(trajectory_symbols, trajectory_options, S):
    r = parse_maple(CIRCLE, "circle.mpl", trajectory_symbols, **trajectory_options)
    assert isinstance(r, ParsedMaple)
    T = S.T
    assert r.assignments == {
        "p": 0,
        "t": sympy.pi / 36,
        "x": 3 * sympy.sin(2 * sympy.pi * T),
        "y": 3 * sympy.cos(2 * sympy.pi * T),
        "z": 56,
    }
    assert list(r.assignments) == ["p", "t", "x", "y", "z"]
    assert r.symbols_used == ["T"]
    assert r.positions == {"p": (1, 1), "t": (2, 1), "x": (3, 1), "y": (4, 1), "z": (5, 1)}
    assert r.filename == "circle.mpl"


def test_long_names_and_semicolons_and_optional_last_terminator(
    trajectory_symbols, trajectory_options, S
):
    text = (
        "# a line, with the long names\n"
        "psi := 0;\n"
        "theta := Pi/10;  # tilt\n"
        "x := T; y := 2*T:\n"
        "z := 56 + T^2"
    )
    r = parse_maple(text, "line.mpl", trajectory_symbols, **trajectory_options)
    assert r.assignments == {
        "p": 0, "t": sympy.pi / 10, "x": S.T, "y": 2 * S.T, "z": 56 + S.T**2
    }
    assert r.positions["t"] == (3, 1)


def test_later_assignments_use_earlier_ones(trajectory_symbols, trajectory_options, S):
    text = (
        "r := 3:          # a helper, not required\n"
        "w := 2*Pi:\n"
        "x := r*sin(w*T):\n"
        "y := r*cos(w*T):\n"
        "z := x + y:\n"
        "p := 0: t := theta0: theta0 := 1:\n"
    )
    with pytest.raises(InputError) as ei:
        parse_maple(text, "c.mpl", trajectory_symbols, **trajectory_options)
    assert "'theta0' is used before it is assigned (line 6)" in str(ei.value)

    text = text.replace("t := theta0: theta0 := 1:", "theta0 := 1/10: t := theta0 + p:")
    r = parse_maple(text, "c.mpl", trajectory_symbols, **trajectory_options)
    T = S.T
    x = 3 * sympy.sin(2 * sympy.pi * T)
    y = 3 * sympy.cos(2 * sympy.pi * T)
    assert r.assignments["z"] == x + y
    assert r.assignments["t"] == sympy.Rational(1, 10)
    assert r.assignments["r"] == 3  # helpers are kept, in order
    assert list(r.assignments) == ["r", "w", "x", "y", "z", "p", "theta0", "t"]


def test_alias_used_after_canonical_assignment(trajectory_symbols, trajectory_options, S):
    text = "p := T/10: psi2 := psi*2: t := 0: x := 0: y := 0: z := 56 + psi2"
    r = parse_maple(text, "a.mpl", trajectory_symbols, **trajectory_options)
    assert r.assignments["z"] == 56 + S.T / 5


def test_wrench_file(wrench_symbols, wrench_options, S):
    text = (
        "# a load that turns with the tool\n"
        "Fx := 100*cos(f):\n"
        "Fy := 100*sin(phi):\n"
        "Fz := 900 + x/10 + 0*p + t:\n"
        "Mz := Fx*2:\n"
    )
    r = parse_maple(text, "w.mpl", wrench_symbols, **wrench_options)
    assert r.assignments == {
        "Fx": 100 * sympy.cos(S.phi),
        "Fy": 100 * sympy.sin(S.phi),
        "Fz": 900 + S.x / 10 + S.theta,
        "Mz": 200 * sympy.cos(S.phi),
    }
    assert r.symbols_used == ["phi", "theta", "x"]


def test_empty_maple_file_without_requirements(wrench_symbols, wrench_options):
    r = parse_maple("# no load\n", "w.mpl", wrench_symbols, **wrench_options)
    assert r.assignments == {} and r.symbols_used == []


def test_missing_names_are_all_listed(trajectory_symbols, trajectory_options):
    with pytest.raises(InputError) as ei:
        parse_maple("x := 1:\n\n", "a.mpl", trajectory_symbols, **trajectory_options)
    err = ei.value
    assert err.message.startswith("trajectory does not define 'y', 'z', 'p' and 't'")
    assert "'psi'" in err.message and "'theta'" in err.message
    assert (err.line, err.column) == (1, 8)


def test_default_kind_wording(trajectory_symbols):
    with pytest.raises(InputError) as ei:
        parse_maple("x := 1", "a.mpl", trajectory_symbols, required=["y"])
    assert "the file does not define 'y'" in ei.value.message


def test_any_name_may_be_assigned_when_not_restricted(trajectory_symbols, S):
    r = parse_maple("a := 1: b := a*T", "a.mpl", trajectory_symbols)
    assert r.assignments == {"a": 1, "b": S.T}


def test_cannot_assign_a_symbol_function_or_constant(trajectory_symbols):
    for text, word in [("T := 1", "a known symbol"), ("sin := 1", "a function"),
                       ("Pi := 3", "a constant")]:
        with pytest.raises(InputError) as ei:
            parse_maple(text, "a.mpl", trajectory_symbols)
        assert word in ei.value.message and ei.value.column == 1


def test_duplicate_assignments(trajectory_symbols, trajectory_options):
    with pytest.raises(InputError) as ei:
        parse_maple("x := 1:\nx := 2:", "a.mpl", trajectory_symbols, **trajectory_options)
    assert "'x' is assigned twice (first on line 1)" in ei.value.message
    with pytest.raises(InputError) as ei:
        parse_maple("p := 1:\npsi := 2:", "a.mpl", trajectory_symbols, **trajectory_options)
    assert "'psi' is the same as 'p', already assigned on line 1" in ei.value.message
    assert (ei.value.line, ei.value.column) == (2, 1)


# ----------------------------------------------------------------- expressions in TOML


def test_expression_law(symbols, S):
    assert parse_expression("-p", "problem.toml", symbols) == -S.psi
    assert parse_expression("-p", "problem.toml", symbols, line=3, column=8) == -S.psi


def test_expression_errors_point_into_the_toml_file(symbols):
    toml = 'robot = "r.toml"\n[[compare]]\nphi = "-p + q"\n'
    col = toml.splitlines()[2].index('"') + 2  # first character inside the quotes
    with pytest.raises(InputError) as ei:
        parse_expression("-p + q", "problem.toml", symbols, line=3, column=col, file_text=toml)
    err = ei.value
    assert (err.line, err.column) == (3, 13)
    lines = str(err).splitlines()
    assert lines[0].startswith("problem.toml:3:13: unknown name 'q'")
    assert lines[1] == '    phi = "-p + q"'
    assert lines[2] == "    " + " " * 12 + "^"


def test_expression_errors_without_file_text(symbols):
    with pytest.raises(InputError) as ei:
        parse_expression("-p +", "problem.toml", symbols, line=5, column=8)
    err = ei.value
    assert (err.line, err.column) == (5, 12)
    lines = str(err).splitlines()
    assert "unexpected end of the expression" in lines[0]
    assert lines[2].index("^") == lines[1].index("+") + 1


def test_expression_errors_inside_the_string(symbols):
    with pytest.raises(InputError) as ei:
        parse_expression("-p ^", "<string>", symbols)
    assert (ei.value.line, ei.value.column) == (1, 5)
    with pytest.raises(InputError) as ei:
        parse_expression("", "<string>", symbols)
    assert "the expression is empty" in ei.value.message
