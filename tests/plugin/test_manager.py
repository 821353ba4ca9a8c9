"""The plugin manager: built-ins through the hooks, allow-list, errors naming the plugin."""

import re
from pathlib import Path

import pytest

from critera.plugin import hookspecs, manager
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Quantity

DOC = Path(__file__).resolve().parents[2] / "docs" / "plugins.md"


def test_every_hook_is_documented():
    text = DOC.read_text()
    hooks = [n for n in dir(hookspecs) if n.startswith("register_")]
    assert set(hooks) == set(manager.HOOKS)
    for name in hooks:
        assert re.search(rf"^### `{name}\(register\)`", text, re.M), f"{name} is not documented"


def test_every_public_part_of_the_interval_context_is_documented():
    """A plugin reads the boxes' enclosures from an IntervalContext: each public attribute
    is in the table of docs/plugins.md, and the shipped plugins use no private one."""
    from critera.kinematics import IntervalContext

    text = DOC.read_text()
    table = text[text.index("What an `IntervalContext` offers"):]
    table = table[:table.index("\n\n", table.index("| attribute |"))]
    public = [n for n in vars(IntervalContext) if not n.startswith("_")]
    assert "system" in public and "prepared_centre_forms" in public
    for name in public:
        assert re.search(rf"`{name}(\(\))?`", table), f"IntervalContext.{name} is not documented"
    plugins = Path(__file__).resolve().parents[2] / "plugins"
    for module in plugins.glob("*/critera_*.py"):
        used = set(re.findall(r"ictx\.(_[a-z]\w*)", module.read_text()))
        assert not used, f"{module.name} reads private parts of the context: {sorted(used)}"


def test_builtins_are_registered_through_the_hooks():
    reg = manager.load_plugins(force=True)
    assert {"tau1", "rho6", "det", "psi", "T", "Fz"} <= set(reg.quantities)
    assert {"workspace", "singularity"} <= set(reg.constraints)
    assert {"Max", "abs", "sqrt"} <= set(reg.function_table())
    assert "numpy" in reg.backends
    assert all(p.builtin for p in reg.plugins)
    assert reg.owner[("quantities", "tau1")] == "critera.builtin.quantities"
    assert manager.load_plugins() is reg  # idempotent


def _fake_entry_points(monkeypatch, plugins):
    monkeypatch.setattr(manager, "_external_plugins",
                        lambda: [(name, "9.9", (lambda m=mod: m)) for name, mod in plugins
                                 if manager._allow_list() is None or name in manager._allow_list()])


class GoodPlugin:
    @staticmethod
    @hookimpl
    def register_quantities(register):
        register(Quantity("answer", point=lambda ctx: 42.0, interval=lambda ictx: None))


class RaisingPlugin:
    @staticmethod
    @hookimpl
    def register_quantities(register):
        raise RuntimeError("boom")


class MalformedPlugin:
    @staticmethod
    @hookimpl
    def register_constraints(register):
        register({"name": "not a Constraint"})


def test_external_plugin_and_allow_list(monkeypatch):
    _fake_entry_points(monkeypatch, [("good", GoodPlugin)])
    monkeypatch.delenv("CRITERA_PLUGINS", raising=False)
    reg = manager.load_plugins(force=True)
    assert "answer" in reg.quantities
    info = [p for p in reg.plugins if p.name == "good"][0]
    assert info.version == "9.9" and info.hooks == ["register_quantities"]
    monkeypatch.setenv("CRITERA_PLUGINS", "")
    reg = manager.load_plugins()
    assert "answer" not in reg.quantities
    monkeypatch.setenv("CRITERA_PLUGINS", "other")
    assert "answer" not in manager.load_plugins().quantities
    monkeypatch.setenv("CRITERA_PLUGINS", "good")
    assert "answer" in manager.load_plugins().quantities


@pytest.mark.parametrize("plugin,words", [
    (RaisingPlugin, "register_quantities raised RuntimeError: boom"),
    (MalformedPlugin, "registered a dict, expected Constraint"),
])
def test_broken_plugin_is_named(monkeypatch, plugin, words):
    _fake_entry_points(monkeypatch, [("broken", plugin)])
    monkeypatch.delenv("CRITERA_PLUGINS", raising=False)
    with pytest.raises(manager.PluginError) as err:
        manager.load_plugins(force=True)
    assert "plugin 'broken'" in str(err.value) and words in str(err.value)


@pytest.fixture(autouse=True)
def _reset():
    yield
    manager._registry = None
