"""A deliberately broken critera plugin: its quantity hook raises (for the tests)."""

from critera.plugin.hookspecs import hookimpl


@hookimpl
def register_quantities(register):
    raise RuntimeError("this plugin is broken on purpose")
