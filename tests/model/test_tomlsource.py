"""Positions of keys and values in TOML text, and TOML syntax errors."""

import tomllib

import pytest

from critera.errors import InputError
from critera.model.tomlsource import TomlSource, decode_error, locate, offset_to_linecol, read_toml

TEXT = '''name = "x" # comment
base = [
  [-9, 9, 0], # A1
  [9, 9, 0],
  [1, 2]]
s = """a
[not_a_table]
b"""
[pose]
x = 1
inl = {a = 1, b = [1, 2]}
"quoted key" = 2
[[compare]]
phi_deg = 0
[[compare]]
phi = "-p"
'''


def test_offset_to_linecol():
    assert offset_to_linecol("ab\ncd", 0) == (1, 1)
    assert offset_to_linecol("ab\ncd", 3) == (2, 1)
    assert offset_to_linecol("ab\ncd", 4) == (2, 2)


def test_keys_values_and_tables():
    src = TomlSource(TEXT)
    assert src.key(("name",)) == (1, 1)
    assert src.value(("name",)) == (1, 8)
    assert src.value(("base",), (2, 1)) == (5, 7)
    assert src.value(("base",), (1,)) == (4, 3)
    assert src.key(("pose", "x")) == (10, 1)
    assert src.value(("pose", "inl", "b"), (1,)) == (11, 23)
    assert src.key(("pose", "quoted key")) == (12, 1)
    assert src.key(("compare", 1, "phi")) == (16, 1)
    assert src.value(("compare", 1, "phi")) == (16, 7)
    assert src.table(("pose",)) == (9, 1)
    # a bracket line inside a multi-line string is not a table
    assert ("not_a_table",) not in src.headers


def test_locate_and_fallbacks():
    assert locate(TEXT, "x", "pose") == (10, 1)
    assert locate(TEXT, "phi_deg", ("compare", 0)) == (14, 1)
    assert locate(TEXT, "missing", "pose") == (9, 1)  # the table header
    assert locate(TEXT, "missing") == (1, 1)  # the first root key
    assert locate("", "anything") == (None, None)
    # an index past the end falls back to the array itself
    assert TomlSource(TEXT).value(("base",), (9,)) == (2, 8)


@pytest.mark.parametrize(
    "text, line, col, fragment",
    [
        ("a = \n", 1, 5, "invalid value"),
        ("a = 1\nb = [1, 2\n", 2, 10, "unclosed array"),
        ("[pose]\nx = 1\n[pose]\n", 3, 6, "twice"),
    ],
)
def test_decode_error(text, line, col, fragment):
    with pytest.raises(tomllib.TOMLDecodeError) as info:
        tomllib.loads(text)
    err = decode_error(info.value, "f.toml", text)
    assert (err.line, err.column) == (line, col)
    assert fragment in err.message
    assert str(err).startswith(f"f.toml:{line}:{col}: TOML syntax error")


def test_read_toml_missing_file(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_toml(tmp_path / "nope.toml")


def test_read_toml_not_utf8(tmp_path):
    p = tmp_path / "bin.toml"
    p.write_bytes(b"a = '\xff'\n")
    with pytest.raises(InputError, match="UTF-8"):
        read_toml(p)
