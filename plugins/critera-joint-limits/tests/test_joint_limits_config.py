"""The [joints] table: formats, defaults and errors (file, line, column)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import critera_joint_limits as J
from critera.api import load_problem
from critera.errors import InputError
from critera.evaluation import ProblemFunctions
from critera.kinematics import PointContext
from critera.model.robot import load_robot

ROBOT = """\
leg_min = 55.0
leg_max = 59.0
base     = [[-9, 9, 0], [9, 9, 0], [12, -3, 0], [3, -13, 0], [-3, -13, 0], [-12, -3, 0]]
platform = [[-3, 7, 0], [3, 7, 0], [7, -1, 0],  [4, -6, 0],  [-4, -6, 0],  [-7, -1, 0]]
"""


def robot_with(tmp_path, joints: str, name="r.toml"):
    path = tmp_path / name
    path.write_text(ROBOT + "\n[joints]\n" + joints)
    return load_robot(path)


def test_registered_through_the_entry_point():
    from critera.plugin.manager import get_registry

    reg = get_registry()
    c = reg.constraints["joint_limits"]
    assert c.point is J.point and c.classify is J.classify and c.explain is J.explain
    info = {p.name: p for p in reg.plugins}["joint_limits"]
    assert info.version == J.__version__ == "0.1.0"
    assert info.hooks == ["register_constraints"] and not info.builtin


def test_single_vectors_and_numbers(tmp_path):
    r = robot_with(tmp_path, "base_axis = [0, 0, 2]\nbase_max_deg = 40\nplatform_max_deg = 35.5\n")
    cfg = J.joint_config(r)
    assert cfg.kinds == ("base", "platform")
    assert np.array_equal(cfg.axis["base"], np.tile([0.0, 0.0, 2.0], (6, 1)))
    assert np.array_equal(cfg.axis["platform"], np.tile([0.0, 0.0, 1.0], (6, 1)))  # default
    assert np.array_equal(cfg.unit_axis("base"), np.tile([0.0, 0.0, 1.0], (6, 1)))
    assert np.array_equal(cfg.max_deg["base"], np.full(6, 40.0))
    assert np.array_equal(cfg.max_deg["platform"], np.full(6, 35.5))
    assert J.joint_config(r) is cfg  # parsed once per robot


def test_per_leg_lists(tmp_path):
    axes = "[[1, 0, 9], [0, 1, 9], [0, 0, 1], [0, 0, 1], [0, 0, 1], [-1, 0, 9]]"
    r = robot_with(tmp_path, f"platform_axis = {axes}\nplatform_max_deg = [10, 20, 30, 40, 50, 180]\n")
    cfg = J.joint_config(r)
    assert cfg.kinds == ("platform",)
    assert cfg.max_deg["base"] is None
    assert cfg.axis["platform"][5].tolist() == [-1.0, 0.0, 9.0]
    assert cfg.max_deg["platform"].tolist() == [10, 20, 30, 40, 50, 180]


def test_only_one_kind_checked(tmp_path):
    """Without platform_max_deg the platform joints are not checked at all."""
    r = robot_with(tmp_path, "base_max_deg = 90\n")
    ctx = PointContext(r, dict(x=0, y=0, z=56, psi=0, theta=0, phi=np.linspace(-3, 3, 7)), np.zeros(6))
    assert list(J.point_cosines(ctx)) == ["base"]
    assert J.point(ctx).all()


def test_180_degrees_is_no_limit(tmp_path):
    r = robot_with(tmp_path, "base_axis = [0, 0, -1]\nbase_max_deg = 180\n")
    assert J.joint_config(r).kinds == ()
    ctx = PointContext(r, dict(x=0, y=0, z=56, psi=0, theta=0, phi=np.zeros(3)), np.zeros(6))
    assert J.point(ctx).all()


@pytest.mark.parametrize("joints, message, line", [
    ("base_maxdeg = 40\n", "unknown key 'base_maxdeg' (did you mean 'base_max_deg'?)", 7),
    ("base_axis = [0, 0, 1]\n", "needs 'base_max_deg' and/or 'platform_max_deg'", 6),
    ("base_axis = [0, 0, 0]\nbase_max_deg = 40\n", "'base_axis' must not be the zero vector", 7),
    ("base_axis = [0, 1]\nbase_max_deg = 40\n", "must be a vector [x, y, z]", 7),
    ("base_axis = [[0, 0, 1], [0, 0, 1]]\nbase_max_deg = 40\n", "a list of 6 vectors", 7),
    ("base_axis = [[0,0,1],[0,0,1],[0,0,1],[0,0,1],[0,0,1],[0,0]]\nbase_max_deg = 40\n",
     "'base_axis' of leg 6 must be a vector", 7),
    ("base_max_deg = 200\n", "'base_max_deg' must be between 0 and 180 degrees, got 200", 7),
    ("base_max_deg = [10, 10, 10, 10, -1, 10]\n", "'base_max_deg' of leg 5 must be between", 7),
    ("base_max_deg = 'forty'\n", "must be a number of degrees or a list of 6", 7),
    ("platform_max_deg = 30\nbase_axis = [0, 0, 1]\n", "'base_axis' is given without 'base_max_deg'", 8),
])
def test_errors_name_file_and_line(tmp_path, joints, message, line):
    r = robot_with(tmp_path, joints)
    with pytest.raises(InputError) as err:
        J.joint_config(r)
    e = err.value
    assert message in e.message and e.message.startswith("[joints] ")
    assert e.filename == str(tmp_path / "r.toml")
    assert e.line == line


def test_bad_table_reported_before_solving(tmp_path, examples):
    """The CLI stops with exit code 2 and the file:line of the bad entry."""
    (tmp_path / "r.toml").write_text(ROBOT + "\n[joints]\nbase_max_deg = 400\n")
    text = (examples / "paper" / "pose.toml").read_text()
    crit = (examples.parent / "criteria_files" / "max_abs_tau.crit").as_posix()
    text = text.replace('robot = "../robots/example.toml"', 'robot = "r.toml"')
    text = text.replace('criterion = "../../criteria_files/max_abs_tau.crit"', f'criterion = "{crit}"')
    (tmp_path / "p.toml").write_text(text)
    problem = load_problem(tmp_path / "p.toml")
    with pytest.raises(InputError):
        ProblemFunctions(problem)
    import os

    env = dict(os.environ, CRITERA_PLUGINS="joint_limits")
    run = subprocess.run([sys.executable, "-m", "critera", "solve", str(tmp_path / "p.toml"), "--quiet"],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 2
    assert f"{tmp_path / 'r.toml'}:7:" in run.stderr and "between 0 and 180" in run.stderr


def test_explain(tmp_path):
    r = robot_with(tmp_path, "base_max_deg = 7\nplatform_max_deg = [30, 30, 30, 30, 30, 1]\n")
    ctx = PointContext(r, dict(x=0, y=0, z=56, psi=0, theta=0, phi=np.array([0.0, math.radians(90)])),
                       np.zeros(6))
    text = J.explain(ctx, 0)
    assert text.startswith("joint limits: ")
    # at φ = 0 legs 4 and 5 are 7.197° off the vertical (legs 1, 2: 6.444°), and leg 6
    # is 5.493° off its platform axis (the platform normal)
    assert "leg 4 base joint at 7.197° > base_max_deg 7°" in text
    assert "leg 5 base joint at 7.197° > base_max_deg 7°" in text
    assert "leg 6 platform joint at 5.493° > platform_max_deg 1°" in text
    assert "leg 1 base" not in text and "leg 1 platform" not in text
    r2 = robot_with(tmp_path, "base_max_deg = 45\n", "r2.toml")
    ctx2 = PointContext(r2, dict(x=0, y=0, z=56, psi=0, theta=0, phi=0.0), np.zeros(6))
    assert J.explain(ctx2, 0) == "joint limits: all joints within limits"
