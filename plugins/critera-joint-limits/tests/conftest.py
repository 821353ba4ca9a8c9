"""Fixtures of the critera-joint-limits tests.

The tests need the package installed (``pip install plugins/critera-joint-limits``, or
``pip install -e`` for development): critera finds plugins through the entry-point group
``critera``.  Each test runs with ``CRITERA_PLUGINS=joint_limits`` (only this plugin, besides
the built-ins), set per test so that other suites run in the same process are not affected.
"""

from __future__ import annotations

import dataclasses
from importlib import metadata
from pathlib import Path

import pytest

PLUGIN_DIR = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"
REPO = PLUGIN_DIR.parent.parent
EXAMPLES = REPO / "examples"
ENTRY_POINT = "joint_limits"


def _installed() -> bool:
    return any(ep.name == ENTRY_POINT and ep.value == "critera_joint_limits"
               for ep in metadata.entry_points(group="critera"))


@pytest.fixture(autouse=True)
def only_this_plugin(monkeypatch):
    if not _installed():
        pytest.fail("critera-joint-limits is not installed: "
                    "pip install plugins/critera-joint-limits (or pip install -e for development)")
    monkeypatch.setenv("CRITERA_PLUGINS", ENTRY_POINT)
    from critera.plugin.manager import load_plugins

    reg = load_plugins(force=True)
    assert "joint_limits" in reg.constraints
    # no reload afterwards: load_plugins() reloads by itself when CRITERA_PLUGINS changes


@pytest.fixture
def data():
    return DATA


@pytest.fixture
def examples():
    return EXAMPLES


@pytest.fixture
def joints_robot_path():
    return DATA / "example_joints.toml"


@pytest.fixture
def with_robot():
    """``f(problem, robot_path)``: the problem with another robot (same pose or path, wrench,
    criterion)."""
    from critera.model.robot import load_robot

    def replace(problem, robot_path):
        return dataclasses.replace(problem, robot=load_robot(robot_path))

    return replace
