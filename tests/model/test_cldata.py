"""CL data (APT/CLDATA and CSV pose tables) and the [placement] table."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy

from critera.errors import InputError
from critera.model import load_problem
from critera.model.cldata import (
    angles_to_axis,
    axis_to_angles,
    describe_table,
    load_cl_trajectory,
    parse_apt,
    parse_pose_csv,
    read_apt,
    read_cl_file,
    read_pose_csv,
)
from critera.model.loaders import detect_kind, load_toolpath_file
from critera.model.placement import Placement
from critera.model.problem import PartialPose

ROOT = Path(__file__).resolve().parents[2]
CL = ROOT / "examples" / "cl"
PAPER = ROOT / "examples" / "paper"
ROBOT = ROOT / "examples" / "robots" / "example.toml"
CRIT = ROOT / "criteria_files" / "max_abs_tau.crit"
BROKEN = Path(__file__).resolve().parent / "broken_cl"
THETA = 5 * math.pi / 180


def _cone_check(tab, T_tol):
    T = np.arange(1001) / 1000
    assert tab.n == 1001
    assert tab.T[0] == 0.0 and tab.T[-1] == 1.0
    assert np.all(np.diff(tab.T) > 0)
    np.testing.assert_allclose(tab.T, T, rtol=0, atol=T_tol)
    # at the knots, the table holds the formulas of cone.mpl at its own T
    np.testing.assert_allclose(tab.psi, 2 * np.pi * tab.T, rtol=0, atol=1e-7)  # unwrapped: 0 .. 2π
    np.testing.assert_allclose(tab.theta, THETA, rtol=0, atol=1e-8)
    np.testing.assert_allclose(tab.x, 3 * np.sin(2 * np.pi * tab.T), rtol=0, atol=1e-7)
    np.testing.assert_allclose(tab.y, -3 * np.cos(2 * np.pi * tab.T), rtol=0, atol=1e-7)
    np.testing.assert_allclose(tab.z, 56.0, rtol=0, atol=0)


# -- the shipped examples ----------------------------------------------------------


def test_cone_apt_matches_the_formulas():
    tab = read_apt(CL / "cone.apt")
    _cone_check(tab, 1e-9)  # constant speed: path length ∝ the original T
    assert tab.ignored == {"PARTNO": 1, "FINI": 1}
    assert tab.info["units"] == "mm" and tab.info["T"].startswith("cumulative path length")
    text = (CL / "cone.apt").read_text().splitlines()
    assert all(text[n - 1].startswith("GOTO/") for n in tab.lines)
    assert tab.lines[0] == 8 and tab.lines[-1] == 1008
    assert tab.source == str(CL / "cone.apt")


def test_cone_csv_matches_the_formulas():
    tab = read_pose_csv(CL / "cone.csv")
    _cone_check(tab, 0.0)  # T is the t column, exactly
    assert tab.ignored == {} and tab.info["T"] == "the t column"
    assert list(tab.lines[:2]) == [2, 3]


def test_the_script_writes_the_committed_files(tmp_path):
    proc = subprocess.run([sys.executable, str(CL / "make_cone_cl.py"), "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    for name in ("cone.apt", "cone.csv"):
        assert (tmp_path / name).read_text() == (CL / name).read_text(), name


def test_the_loaders_and_the_example_problem():
    traj = load_toolpath_file(CL / "cone.apt")
    assert traj.exprs == {} and traj.table is not None and traj.table.n == 1001
    assert load_cl_trajectory(CL / "cone.csv").table.n == 1001
    assert detect_kind(CL / "cone.apt") == "toolpath" and detect_kind(CL / "cone.csv") == "toolpath"
    pb = load_problem(CL / "cone_apt.toml")
    tr = pb.trajectory
    assert tr.table is not None and tr.exprs == {}
    assert (tr.T0, tr.T1, tr.dt, tr.dt_min) == (0.0, 1.0, 0.01, 1e-4)
    assert tr.filename == str(CL / "cone.apt")
    assert pb.accuracy == 50.0 and pb.det_min == 1e9
    assert [c.label for c in pb.compare] == ["φ = -p"]
    assert pb.wrench.filename.endswith("cone_wrench.mpl")


def test_registry_has_the_cl_loaders():
    from critera.plugin.manager import get_registry

    names = {ld.name: ld for ld in get_registry().loaders_for("trajectory")}
    assert ".apt" in names["apt-cldata"].extensions and ".cldata" in names["apt-cldata"].extensions
    assert names["csv-poses"].extensions == (".csv",)


def test_describe_table():
    d = describe_table(read_apt(CL / "cone.apt"))
    assert d["points"] == "1001 (lines 8-1008)"
    assert d["T"].startswith("[0, 1], cumulative path length")
    assert d["ignored"] == "PARTNO ×1, FINI ×1"
    assert d["z"] == "56" and d["psi (deg)"] == "[0, 360]"


# -- APT records ----------------------------------------------------------------------


def test_inches_are_converted_to_mm():
    tab = parse_apt("UNITS/INCHES\nGOTO/0,0,0,0,0,1\nGOTO/1,2,-1\n", "a.apt")
    np.testing.assert_allclose([tab.x[1], tab.y[1], tab.z[1]], [25.4, 50.8, -25.4])
    assert tab.info["units"].startswith("inches")
    mixed = parse_apt("GOTO/0,0,0\nunits/inches\nGOTO/1,0,0\nUNITS/MM\nGOTO/26.4,0,0\n", "b.apt")
    np.testing.assert_allclose(mixed.x, [0, 25.4, 26.4])
    np.testing.assert_allclose(mixed.T, [0, 25.4 / 26.4, 1])
    assert "mm and inches" in mixed.info["units"]
    assert parse_apt("GOTO/0,0,0\nGOTO/1,0,0\n").info["units"] == "mm (no UNITS record)"


def test_three_value_goto_keeps_the_last_axis():
    s = math.sin(0.3)
    text = (
        "GOTO/0,0,50\n"                      # before any axis: vertical
        f"MULTAX/ON\nGOTO/1,0,50,{s},0,{math.cos(0.3)}\n"
        "MULTAX/OFF\nGOTO/2,0,50\n"          # keeps the tilted axis
        "GOTO/3,0,50,0,0,2\n"                # six values set the axis even under MULTAX/OFF
        "MULTAX\nGOTO/4,0,50\n"
    )
    tab = parse_apt(text, "m.apt")
    np.testing.assert_allclose(tab.theta, [0, 0.3, 0.3, 0, 0], atol=1e-15)
    # ψ of the tilted axis (i > 0, j = 0) is π/2; vertical axes keep their neighbour's ψ
    np.testing.assert_allclose(tab.psi, [math.pi / 2] * 5)
    np.testing.assert_allclose(tab.T, [0, 0.25, 0.5, 0.75, 1])


def test_continuation_lines_and_comments():
    text = (
        "$$ header comment\n"
        "GOTO/0,0,56,$   $$ continued\n"
        "\n"
        "$$ a comment line inside the record\n"
        "   0,0,1\n"
        "GOTO/1,$\n"
        "2,$\n"
        "56,0,0,1  $$ trailing comment\n"
        "GOTO/2,2,56,0,0,1$$ no space before the comment\n"
    )
    tab = parse_apt(text, "c.apt")
    np.testing.assert_allclose(tab.x, [0, 1, 2])
    np.testing.assert_allclose(tab.y, [0, 2, 2])
    assert list(tab.lines) == [2, 6, 9]  # the line each record starts on


def test_ignored_records_are_counted_and_duplicates_dropped():
    text = (
        "PARTNO test part\npartno again\nTLAXIS/0,0,1\nSPINDL/3000,CLW\nCOOLNT/ON\nLOADTL/1\n"
        "FEDRAT/MMPM,500\nRAPID\nGOTO/0,0,56,0,0,1\nGOTO/0,0,56,0,0,1\nGOTO/0,0,56,0,0,2\n"
        "FeDrAt/200\nGOTO/1,0,56,0,0,1\nGOTO/1,0,56\nFINI\n"
    )
    tab = parse_apt(text, "i.apt")
    assert tab.n == 2 and list(tab.lines) == [9, 13]
    assert tab.ignored == {"PARTNO": 2, "TLAXIS": 1, "SPINDL": 1, "COOLNT": 1, "LOADTL": 1,
                           "FINI": 1, "duplicate point": 3}


def test_numbers_with_signs_and_exponents():
    tab = parse_apt("GOTO/ +1.5e1 , -.5, 5.6E+01, 0, 0, 1.\nGOTO/1E1,2.,-3e-1\n", "n.apt")
    np.testing.assert_allclose([tab.x[0], tab.y[0], tab.z[0]], [15, -0.5, 56])
    np.testing.assert_allclose([tab.x[1], tab.y[1], tab.z[1]], [10, 2, -0.3])


def test_axis_only_moves():
    # the position never moves: T by the angle turned
    tab = parse_apt("GOTO/0,0,56,0,0,1\nGOTO/0,0,56,1,0,1\nGOTO/0,0,56,1,0,0\n", "a.apt")
    np.testing.assert_allclose(tab.T, [0, 0.5, 1])
    assert tab.info["T"].startswith("cumulative tool-axis angle")
    # one axis-only move in a moving path: T still increases
    tab = parse_apt("GOTO/0,0,56,0,0,1\nGOTO/1,0,56\nGOTO/1,0,56,1,0,1\nGOTO/2,0,56\n", "b.apt")
    assert np.all(np.diff(tab.T) > 0) and tab.n == 4
    # all of the path's turn is in the axis-only move: at the path's mean length per radian
    # of turn, it counts as long as the whole path (length 2)
    np.testing.assert_allclose(np.diff(tab.T), [0.25, 0.5, 0.25])


def test_unwrap_across_pi():
    degs = [170, 179, -179, -170, 175, 100]
    axes = angles_to_axis(np.radians(degs), np.full(len(degs), 0.2))
    rows = [f"GOTO/{n},0,0,{float(a[0])!r},{float(a[1])!r},{float(a[2])!r}" for n, a in enumerate(axes)]
    tab = parse_apt("\n".join(rows), "u.apt")
    np.testing.assert_allclose(np.degrees(tab.psi), [170, 179, 181, 190, 175, 100], atol=1e-9)
    np.testing.assert_allclose(tab.theta, 0.2, atol=1e-12)


def test_vertical_axes_keep_psi_continuous():
    psi_deg = [0, 0, 40, 0, 0, 300, 0]
    theta = [0, 0, 0.1, 0, 1e-12, 0.1, 0]
    axes = angles_to_axis(np.radians(psi_deg), theta)
    psi, th = axis_to_angles(axes)
    # undefined at the start: the first defined ψ; later: the previous one (then unwrapped)
    np.testing.assert_allclose(np.degrees(psi), [40, 40, 40, 40, 40, -60, -60], atol=1e-9)
    np.testing.assert_allclose(th, theta, atol=1e-15)
    psi, _ = axis_to_angles([[0, 0, 1], [0, 0, 2]])
    assert list(psi) == [0, 0]


def test_axis_to_angles_inverts_the_axis_formula():
    rng = np.random.default_rng(0)
    psi = rng.uniform(-math.pi, math.pi, 200)
    theta = rng.uniform(0.01, math.pi - 0.01, 200)
    axes = angles_to_axis(psi, theta) * rng.uniform(0.1, 10, (200, 1))  # not normalised
    p, t = axis_to_angles(axes)
    np.testing.assert_allclose(t, theta, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (p - psi))), 0, atol=1e-12)


# -- CSV -------------------------------------------------------------------------------


def test_csv_with_angles_any_order_and_case():
    text = ("# a comment\n\nTheta_Deg, T, X, PSI_DEG, y, z\n"
            "5, 2, 0, 170, 0, 56\n5, 2.5, 1, -170, 0, 56\n6, 4, 2, -160, 0, 56,\n")
    tab = parse_pose_csv(text, "a.csv")
    np.testing.assert_allclose(np.degrees(tab.psi), [170, 190, 200])
    np.testing.assert_allclose(np.degrees(tab.theta), [5, 5, 6])
    np.testing.assert_allclose(tab.T, [2, 2.5, 4])
    np.testing.assert_allclose(tab.x, [0, 1, 2])
    assert list(tab.lines) == [4, 5, 6]


def test_csv_without_t_and_other_delimiters():
    tab = parse_pose_csv("x;y;z;i;j;k\n0;0;0;0;0;1\n3;4;0;0;0;1\n3;4;0;0;0;1\n3;4;5;0;0;1\n", "b.csv")
    np.testing.assert_allclose(tab.T, [0, 0.5, 1])
    assert tab.ignored == {"duplicate point": 1}
    tab = parse_pose_csv('"x"\t"y"\t"z"\t"i"\t"j"\t"k"\n0\t0\t0\t0\t-1\t1\n1\t0\t0\t0\t-1\t1\n', "c.csv")
    np.testing.assert_allclose(tab.theta, math.pi / 4)
    np.testing.assert_allclose(tab.psi, 0)


def test_csv_with_t_keeps_a_dwell():
    tab = parse_pose_csv("x,y,z,i,j,k,t\n0,0,0,0,0,1,0\n0,0,0,0,0,1,1\n1,0,0,0,0,1,3\n", "d.csv")
    assert tab.n == 3 and tab.ignored == {}


def test_table_range_is_the_default_time_range(tmp_path):
    csv_file = tmp_path / "path.csv"
    csv_file.write_text("x,y,z,i,j,k,t\n0,0,56,0,0,1,2\n1,0,56,0,0,1,5\n")
    problem = _problem(tmp_path, "path.csv")
    tr = load_problem(problem).trajectory
    assert (tr.T0, tr.T1) == (2.0, 5.0)
    problem = _problem(tmp_path, "path.csv", "T = [2.5, 5.0]\n")
    tr = load_problem(problem).trajectory
    assert (tr.T0, tr.T1) == (2.5, 5.0)
    problem = _problem(tmp_path, "path.csv", "T = [0.0, 1.0]\n")
    with pytest.raises(InputError, match=r"outside the tool path: its knots span \[2, 5\]") as info:
        load_problem(problem)
    assert (info.value.line, info.value.column) == (7, 6)


# -- placement ---------------------------------------------------------------------------


def _problem(tmp_path, traj_file, traj_extra="", placement="", pose=None) -> Path:
    text = (
        f'robot = "{ROBOT.as_posix()}"\n'
        f'criterion = "{CRIT.as_posix()}"\n'
        "accuracy = 10.0\n"
        "det_min = 1e9\n"
    )
    if pose:
        text += pose
    else:
        text += f'[trajectory]\nfile = "{Path(traj_file).as_posix()}"\n{traj_extra}'
    if placement:
        text += "[placement]\n" + placement
    f = tmp_path / "p.toml"
    f.write_text(text)
    return f


PLACE = "x = 10.0\ny = -5.0\nz = 1.5\nrotation_deg = 90.0\n"


def test_placement_of_a_table_path(tmp_path):
    plain = load_problem(_problem(tmp_path, CL / "cone.apt")).trajectory.table
    placed = load_problem(_problem(tmp_path, CL / "cone.apt", placement=PLACE)).trajectory.table
    np.testing.assert_allclose(placed.x, -plain.y + 10.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(placed.y, plain.x - 5.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(placed.z, plain.z + 1.5, rtol=0, atol=0)
    np.testing.assert_allclose(placed.psi, plain.psi + math.pi / 2, rtol=0, atol=1e-15)
    assert np.array_equal(placed.theta, plain.theta) and np.array_equal(placed.T, plain.T)
    # the tool axis turned by the same rotation
    a0, a1 = angles_to_axis(plain.psi, plain.theta), angles_to_axis(placed.psi, placed.theta)
    np.testing.assert_allclose(a1, np.stack([-a0[:, 1], a0[:, 0], a0[:, 2]], axis=1), atol=1e-15)


def test_placement_of_a_maple_path(tmp_path):
    plain = load_problem(_problem(tmp_path, PAPER / "circle.mpl")).trajectory.exprs
    placed = load_problem(_problem(tmp_path, PAPER / "circle.mpl", placement=PLACE)).trajectory.exprs
    T = next(iter(plain["x"].free_symbols))
    ten, five, r15 = sympy.Integer(10), sympy.Integer(5), sympy.Rational(3, 2)
    assert sympy.simplify(placed["x"] - (-plain["y"] + ten)) == 0
    assert sympy.simplify(placed["y"] - (plain["x"] - five)) == 0
    assert sympy.simplify(placed["z"] - (plain["z"] + r15)) == 0
    assert placed["psi"] == plain["psi"] + sympy.pi / 2  # exact
    assert placed["theta"] == plain["theta"]
    assert placed["x"].subs(T, 0) == -3 + ten  # exact numbers, no float cos(π/2)


def test_placement_with_an_odd_angle_and_default_keys(tmp_path):
    placed = load_problem(_problem(tmp_path, PAPER / "circle.mpl", placement="rotation_deg = 30\n")).trajectory
    T = sympy.Symbol("T", real=True)
    x = float(placed.exprs["x"].subs(T, 0.1))
    x0, y0 = 3 * math.sin(0.2 * math.pi), 3 * math.cos(0.2 * math.pi)
    assert x == pytest.approx(math.cos(math.pi / 6) * x0 - 0.5 * y0, abs=1e-14)
    assert float(placed.exprs["psi"]) == pytest.approx(math.pi / 6, rel=1e-15)
    p = Placement(x=1.0, rotation_deg=180.0).apply_pose(PartialPose(1.0, 2.0, 56.0, 0.1, 0.2))
    assert (p.x, p.y, p.z, p.theta) == (0.0, -2.0, 56.0, 0.2) and p.psi == pytest.approx(0.1 + math.pi)
    assert Placement().apply_table(read_apt(CL / "cone.apt")) is not None


def test_placement_of_a_pose(tmp_path):
    pose = "[pose]\nx = 1.0\ny = 2.0\nz = 56.0\npsi_deg = 10.0\ntheta_deg = 5.0\n"
    pb = load_problem(_problem(tmp_path, None, pose=pose, placement=PLACE))
    assert (pb.pose.x, pb.pose.y, pb.pose.z) == (8.0, -4.0, 57.5)
    assert pb.pose.psi == pytest.approx(math.radians(100)) and pb.pose.theta == pytest.approx(math.radians(5))


# -- broken files -------------------------------------------------------------------------

EXPECTED = tomllib.loads((BROKEN / "expected.toml").read_text())
CORPUS = sorted(p for p in BROKEN.iterdir() if p.name != "expected.toml")


def test_every_broken_file_has_an_expectation():
    assert sorted(EXPECTED) == [p.name for p in CORPUS]
    assert len(CORPUS) >= 12


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_cl_file(name):
    path = BROKEN / name
    exp = EXPECTED[name]
    with pytest.raises(InputError) as info:
        read_cl_file(path)
    err = info.value
    line, col = exp["line"], exp["column"]
    assert err.filename == str(path)
    assert (err.line, err.column) == (line, col), str(err)
    assert err.message.startswith(exp["message"]), str(err)
    rendered = str(err).splitlines()
    assert rendered[0].startswith(f"{path}:{line}:{col}: "), rendered[0]
    assert rendered[1] == "    " + path.read_text().splitlines()[line - 1].expandtabs(1)
    assert rendered[2] == "    " + " " * (col - 1) + "^"


def test_broken_cl_file_through_a_problem(tmp_path):
    with pytest.raises(InputError) as info:
        load_problem(_problem(tmp_path, BROKEN / "zero_axis.apt"))
    assert info.value.filename == str(BROKEN / "zero_axis.apt") and info.value.line == 3


@pytest.mark.parametrize("text, fragment", [
    ("", "a tool path needs at least 2 points; the file has no point"),
    ("GOTO/0,0,0\nGOTO/0,0,0\n", "1 distinct point (2 read)"),
    ("GOTO 1,2,3\n", "expected '/' after GOTO"),
    ("GOTO/\n", "GOTO has 0 values"),
    ("GOTO/1,,3\n", "expected a number (y), got nothing"),
    ("UNITS/MM,INCHES\n", "unknown units 'MM,INCHES'"),
    ("GOTO/1,2,3$\n", "the file ends after a continuation"),
])
def test_more_apt_errors(text, fragment):
    with pytest.raises(InputError) as info:
        parse_apt(text, "x.apt")
    assert fragment in info.value.message, info.value.message


@pytest.mark.parametrize("text, fragment", [
    ("", "the CSV file is empty"),
    ("x,y,z,i,j,k\n", "the file has no point"),
    ("x,y,z,i,j,k,x\n", "column 'x' appears twice"),
    ("x,y,z,,i,j,k\n", "column 4 of the header has no name"),
    ("x,y,z,i,j,k\n1,2,3,0,0,1,9\n", "this row has 7 values"),
    ("x,y,z,i,j,k\n1,2,nan,0,0,1\n", "expected a number (z), got 'nan'"),
])
def test_more_csv_errors(text, fragment):
    with pytest.raises(InputError) as info:
        parse_pose_csv(text, "x.csv")
    assert fragment in info.value.message, info.value.message


def _cli(*args):
    env = dict(os.environ, COLUMNS="160", NO_COLOR="1", TERM="dumb")
    return subprocess.run([sys.executable, "-m", "critera", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, env=env, timeout=120)


def test_cli_check_broken_and_good_cl_files():
    bad = BROKEN / "truncated_continuation.apt"
    proc = _cli("check", bad, BROKEN / "csv_bad_number.csv", CL / "cone.csv")
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr + proc.stdout
    lines = proc.stderr.splitlines()
    assert lines[0].startswith(f"{bad}:2:13: the file ends after a continuation '$'"), proc.stderr
    assert lines[1] == "    GOTO/1,0,56,$" and lines[2] == "    " + " " * 12 + "^"
    assert f"{BROKEN / 'csv_bad_number.csv'}:3:10: expected a number" in proc.stderr
    assert f"{CL / 'cone.csv'}: OK (tool path, CSV pose table)" in proc.stdout
    proc = _cli("check", CL / "cone.apt", CL / "cone_apt.toml")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "OK (tool path, APT/CLDATA)" in out and "1001 (lines 8-1008)" in out
    assert "PARTNO ×1, FINI ×1" in out and "cumulative path length" in out
    assert "OK (trajectory problem)" in out and "1001 points" in out


def test_the_examples_of_the_docs_parse():
    import re

    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    start = text.index("\n## CL data (APT and CSV)\n")
    section = text[start:text.index("\n## ", start + 1)]
    (apt,) = re.findall(r"```apt\n(.*?)```", section, re.S)
    (csv_text,) = re.findall(r"```csv\n(.*?)```", section, re.S)
    tab = parse_apt(apt, "doc.apt")
    assert tab.n == 3 and tab.ignored == {"PARTNO": 1, "FINI": 1}
    assert list(tab.lines) == [6, 7, 10]
    assert tab.theta[2] == tab.theta[1]
    assert parse_pose_csv(csv_text, "doc.csv").n == 2


def test_check_shows_the_placement(tmp_path):
    from critera.api import check_file

    out = check_file(_problem(tmp_path, PAPER / "circle.mpl", placement=PLACE))
    assert out["placement"] == "x=10 y=-5 z=1.5 rotation=90° about z (applied to the path)"
    assert load_problem(_problem(tmp_path, PAPER / "circle.mpl")).placement is None
    assert "placement" not in check_file(_problem(tmp_path, PAPER / "circle.mpl"))
