"""Odd input files: byte-order marks, bad encodings, deep nesting, files of the wrong kind."""

from __future__ import annotations

from pathlib import Path

import pytest

from critera.errors import InputError
from critera.model import load_problem, load_robot
from critera.model.loaders import content_kind
from critera.model.tomlsource import read_text

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "examples" / "robots" / "example.toml"
PAPER = ROOT / "examples" / "paper"
CRIT = ROOT / "criteria_files" / "max_abs_tau.crit"


def _problem(tmp_path, **replace) -> Path:
    text = (
        f'robot = "{ROBOT.as_posix()}"\n'
        f'criterion = "{CRIT.as_posix()}"\n'
        "accuracy = 10.0\n"
        "det_min = 1e9\n"
        "[pose]\nx = 0.0\ny = 0.0\nz = 56.0\n"
    )
    for old, new in replace.items():
        text = text.replace(old, new)
    f = tmp_path / "p.toml"
    f.write_text(text)
    return f


def test_byte_order_mark_is_dropped(tmp_path):
    f = tmp_path / "robot.toml"
    f.write_bytes(b"\xef\xbb\xbf" + ROBOT.read_bytes())
    assert load_robot(f).name == "example hexapod"
    assert not read_text(f).startswith("\ufeff")


def test_not_utf8_points_at_the_byte(tmp_path):
    f = tmp_path / "x.crit"
    f.write_bytes(b"abs(tau1)\n+ abs(t\xe9u2)\n")
    with pytest.raises(InputError) as info:
        read_text(f, "criteria file")
    e = info.value
    assert (e.line, e.column) == (2, 8)
    assert "not UTF-8" in e.message
    assert str(e).splitlines()[2] == "    " + " " * 7 + "^"


def test_binary_file(tmp_path):
    f = tmp_path / "x.toml"
    f.write_bytes(b"\x00\x01\x02\xff")
    with pytest.raises(InputError, match="not a text file"):
        load_problem(f)


def test_deeply_nested_toml(tmp_path):
    f = tmp_path / "deep.toml"
    f.write_text("a = " + "[" * 50000 + "]" * 50000 + "\n")
    with pytest.raises(InputError, match="nested too deeply") as info:
        load_robot(f)
    assert info.value.line == 1 and info.value.column is not None


@pytest.mark.parametrize("name", ["robot", "problem"])
def test_empty_toml(tmp_path, name):
    f = tmp_path / f"{name}.toml"
    f.write_text("# nothing here\n")
    loader = load_robot if name == "robot" else load_problem
    with pytest.raises(InputError, match=f"the {name} file is empty") as info:
        loader(f)
    assert (info.value.line, info.value.column) == (1, 1)


def test_content_kind():
    assert content_kind(CRIT) == "criteria file"
    assert content_kind(ROBOT) == "robot file"
    assert content_kind(PAPER / "pose.toml") == "problem file"
    assert content_kind(PAPER / "circle.mpl") == "trajectory file"
    assert content_kind(PAPER / "cone_wrench.mpl") == "wrench file"
    assert content_kind(ROOT / "README.md") is None


@pytest.mark.parametrize("old, new, line, fragment", [
    (ROBOT.as_posix(), CRIT.as_posix(), 1, "'robot' names a criteria file"),
    (ROBOT.as_posix(), (PAPER / "pose.toml").as_posix(), 1, "'robot' names a problem file"),
    (CRIT.as_posix(), ROBOT.as_posix(), 2, "'criterion' names a robot file"),
    (CRIT.as_posix(), (PAPER / "circle.mpl").as_posix(), 2, "'criterion' names a trajectory file"),
])
def test_referenced_file_of_the_wrong_kind(tmp_path, old, new, line, fragment):
    f = _problem(tmp_path, **{old: new})
    with pytest.raises(InputError) as info:
        load_problem(f)
    assert info.value.filename == str(f)
    assert info.value.line == line
    assert fragment in info.value.message


def test_trajectory_and_wrench_files_swapped(tmp_path):
    f = _problem(tmp_path, **{"[pose]\nx = 0.0\ny = 0.0\nz = 56.0\n":
                              f'[trajectory]\nfile = "{(PAPER / "cone_wrench.mpl").as_posix()}"\n'})
    with pytest.raises(InputError, match=r"'file' of \[trajectory\] names a wrench file") as info:
        load_problem(f)
    assert info.value.line == 6
    f = _problem(tmp_path, **{"z = 56.0\n": f'z = 56.0\n[wrench]\nfile = "{(PAPER / "circle.mpl").as_posix()}"\n'})
    with pytest.raises(InputError, match=r"'file' of \[wrench\] names a trajectory file") as info:
        load_problem(f)
    assert info.value.line == 10


def test_robot_or_criteria_file_given_as_problem():
    with pytest.raises(InputError, match="this is a robot file") as info:
        load_problem(ROBOT)
    assert info.value.filename == str(ROBOT) and info.value.line is not None
    with pytest.raises(InputError, match="this is a criteria file, not a problem file") as info:
        load_problem(CRIT)
    assert info.value.line is not None
    with pytest.raises(InputError, match="this is a trajectory file, not a problem file"):
        load_problem(PAPER / "circle.mpl")


def test_key_differing_in_case_is_suggested(tmp_path):
    f = _problem(tmp_path, **{"z = 56.0\n": "z = 56.0\n[wrench]\nfx = 100\n"})
    with pytest.raises(InputError, match=r"unknown key 'fx' in \[wrench\] \(did you mean 'Fx'\?\)"):
        load_problem(f)


def test_wrong_type_says_the_value(tmp_path):
    f = _problem(tmp_path, **{f'criterion = "{CRIT.as_posix()}"': "criterion = 3"})
    with pytest.raises(InputError, match="'criterion' must be a string, got the integer 3"):
        load_problem(f)
