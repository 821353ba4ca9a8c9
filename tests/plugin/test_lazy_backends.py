"""Interval backends registered by their builder (``IntervalBackend(name, build=f)``): not
built at registration, built once and completed on first use, a failing builder reported
naming its plugin (exit code 2) only when its backend is asked for; the old way (a built
``module``) still works."""

from pathlib import Path
from types import SimpleNamespace

import pytest
from click.testing import CliRunner

from critera.cli import main
from critera.intervals.backend import NUMPY_BACKEND, REQUIRED_OPS
from critera.plugin import manager
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import IntervalBackend

POSE = Path(__file__).resolve().parents[2] / "examples" / "paper" / "pose.toml"
BUILDS = []


def _copy_of_numpy():
    """A new namespace with numpy's required operations only (the optional ones left to
    the core to complete)."""
    BUILDS.append(1)
    return SimpleNamespace(name="copy", **{op: getattr(NUMPY_BACKEND, op) for op in REQUIRED_OPS})


def _missing_library():
    import critera_no_such_library  # noqa: F401  (raises ImportError)


class LazyPlugin:
    @staticmethod
    @hookimpl
    def register_backends(register):
        register(IntervalBackend("copy", description="numpy's, built late", build=_copy_of_numpy))
        register(IntervalBackend("fails", description="needs a missing library",
                                 build=_missing_library))
        register(IntervalBackend("partial", build=lambda: SimpleNamespace(name="partial")))
        register(IntervalBackend("eager", SimpleNamespace(name="eager", **{
            op: getattr(NUMPY_BACKEND, op) for op in REQUIRED_OPS}), "the old way"))


def _fake(monkeypatch, plugin, name="lazy"):
    monkeypatch.setattr(manager, "_external_plugins", lambda: [(name, "9.9", lambda: plugin)])
    monkeypatch.delenv("CRITERA_PLUGINS", raising=False)
    manager._registry = None


@pytest.fixture(autouse=True)
def _reset():
    yield
    manager._registry = None


def test_a_lazy_backend_is_built_once_on_first_use(monkeypatch):
    _fake(monkeypatch, LazyPlugin)
    BUILDS.clear()
    reg = manager.load_plugins(force=True)
    assert BUILDS == [] and reg.backends["copy"].lazy and not reg.backends["eager"].lazy
    B = reg.backend("copy")
    assert BUILDS == [1] and reg.backend("copy") is B and BUILDS == [1]
    assert B.wrap is B.interval and B.prepare_trig_forms is None  # completed
    assert reg.backend("eager").wrap is NUMPY_BACKEND.interval  # completed at registration
    assert reg.backend("numpy") is NUMPY_BACKEND
    assert manager.build_registry().backend("copy") is not B  # once per registry


def test_a_failing_builder_names_its_plugin_when_asked_for(monkeypatch):
    _fake(monkeypatch, LazyPlugin)
    reg = manager.load_plugins(force=True)  # loading does not build it
    with pytest.raises(manager.PluginError) as err:
        reg.backend("fails")
    assert err.value.exit_code == 2
    assert str(err.value) == ("plugin 'lazy': interval backend 'fails' could not be built: "
                              "ModuleNotFoundError: No module named 'critera_no_such_library'")
    with pytest.raises(manager.PluginError, match="plugin 'lazy': interval backend 'partial': "
                                                  "interval backend 'partial' lacks interval"):
        reg.backend("partial")


def test_the_command_line_exits_2_only_for_the_failing_backend(monkeypatch, tmp_path):
    _fake(monkeypatch, LazyPlugin)
    runner = CliRunner()
    r = runner.invoke(main, ["solve", str(POSE), "--quiet", "--backend", "fails"])
    assert r.exit_code == 2, r.output
    assert "plugin 'lazy': interval backend 'fails' could not be built" in r.stderr
    assert "Traceback" not in r.stderr
    for backend in ("numpy", "copy"):
        manager._registry = None
        r = runner.invoke(main, ["solve", str(POSE), "--quiet", "--backend", backend,
                                 "--json", str(tmp_path / f"{backend}.json")])
        assert r.exit_code == 0, r.stderr


@pytest.mark.parametrize("record, words", [
    (IntervalBackend("both", NUMPY_BACKEND, build=lambda: NUMPY_BACKEND), "both a module and a build"),
    (IntervalBackend("neither"), "neither a module nor a callable build"),
    (IntervalBackend("uncallable", build="not a function"), "neither a module nor a callable build"),
])
def test_malformed_backend_records_are_named_at_registration(monkeypatch, record, words):
    class Plugin:
        @staticmethod
        @hookimpl
        def register_backends(register):
            register(record)

    _fake(monkeypatch, Plugin, "malformed")
    with pytest.raises(manager.PluginError) as err:
        manager.load_plugins(force=True)
    assert "plugin 'malformed'" in str(err.value) and words in str(err.value)
