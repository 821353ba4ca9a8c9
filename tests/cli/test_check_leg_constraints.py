"""``critera check`` lists the leg constraints: a robot with ``[legs]`` / ``[[keepout]]``
shows them (the diameters, the clearance, each volume) with the constraint each enables,
and a problem lists its enabled constraints, ``leg_interference`` and ``keepout`` among
them, as the other constraints."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from critera.api import check_file, default_registry
from critera.cli import main

ROOT = Path(__file__).resolve().parents[2]
HOUSING = ROOT / "tests" / "data" / "interference" / "housing_robot.toml"


def test_check_lists_the_legs_and_the_keepouts_of_a_robot():
    out = check_file(HOUSING, default_registry())
    assert out["legs"].startswith("diameter 4.5 (all legs), clearance 0.5: leg_interference")
    assert "'spindle housing' (platform cylinder, radius 2), from -50 to -30 along the tool axis" \
        in out["keep-out volumes"]
    assert out["keep-out volumes"].endswith(": keepout, every leg clear of each")


def test_check_of_a_robot_without_legs_has_no_leg_rows(tmp_path):
    text = HOUSING.read_text()
    bare = tmp_path / "bare.toml"
    bare.write_text(text[:text.index("[legs]")])
    out = check_file(bare, default_registry())
    assert "legs" not in out and "keep-out volumes" not in out


def test_check_of_a_problem_lists_its_constraints_the_leg_ones_included():
    out = check_file(ROOT / "examples" / "mm_hexapod" / "pocket.toml", default_registry())
    names = out["constraints"].split(", ")
    assert names[:2] == ["workspace", "singularity"]
    assert "leg_interference" in names and "keepout" in names
    assert "leg_interference" in out["legs"] and "keepout" in out["keep-out volumes"]


def test_the_command_prints_them():
    r = CliRunner().invoke(main, ["check", str(HOUSING),
                                  str(ROOT / "examples" / "mm_hexapod" / "pocket.toml")])
    assert r.exit_code == 0, r.output
    assert "leg_interference" in r.output and "keepout" in r.output
    assert "constraints" in r.output
