"""The plugin's tests load critera with this plugin, and only this one, through its
entry point (the package must be installed: ``pip install plugins/critera-dexterity``)."""

import os
from importlib import metadata
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
REPO = HERE.parents[2]          # the critera repository (examples/, criteria_files/)
EXAMPLES = REPO / "examples"


@pytest.fixture(scope="module", autouse=True)
def dexterity_plugin():
    """CRITERA_PLUGINS=dexterity for each test module of this plugin (restored afterwards, so the
    suites of other packages run in the same session keep their own allow-list)."""
    names = [ep.name for ep in metadata.entry_points(group="critera")]
    if "dexterity" not in names:
        pytest.fail("critera-dexterity is not installed: pip install plugins/critera-dexterity",
                    pytrace=False)
    old = os.environ.get("CRITERA_PLUGINS")
    os.environ["CRITERA_PLUGINS"] = "dexterity"
    from critera.plugin.manager import load_plugins

    registry = load_plugins(force=True)
    assert "cond" in registry.quantities and "cond_max" in registry.constraints
    yield registry
    if old is None:
        os.environ.pop("CRITERA_PLUGINS", None)
    else:
        os.environ["CRITERA_PLUGINS"] = old
    load_plugins(force=True)


@pytest.fixture
def data():
    return DATA


@pytest.fixture
def examples():
    return EXAMPLES
