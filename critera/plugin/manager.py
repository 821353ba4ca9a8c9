"""Plugin loading and the registries the core reads.

A :class:`Registry` is built once by the caller — the command line, or
:mod:`critera.api` for a script that passes none — and passed down to the
loaders, the evaluation and the constraints; no other module reaches for a
global one.  :func:`load_plugins` is THE place that builds the default registry;
it is explicit and idempotent: it registers the built-in plugins
(:data:`DEFAULT_PLUGINS`, module paths imported by name, as pytest's
``default_plugins``) and the installed packages of the entry-point group
``critera``, filtered by the ``CRITERA_PLUGINS`` allow-list:

* unset: every installed plugin is loaded;
* empty string (or ``none``): no external plugin is loaded (built-ins only);
* ``name1,name2``: only those entry-point names are loaded.

:func:`build_registry` builds a registry without caching (tests, tools that want
their own).  A plugin that raises, or registers something malformed, produces a
:class:`PluginError` naming the plugin (exit code 2 in the CLI), never a
traceback deep in the solver and never a silent fallback to the built-ins.
"""

from __future__ import annotations

import importlib
import os
import pickle
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Callable

import pluggy

from critera.errors import CriteraError
from critera.intervals.backend import complete_backend
from critera.plugin import hookspecs
from critera.plugin.specs import (
    Constraint,
    DSLFunction,
    IntervalBackend,
    Loader,
    Post,
    Quantity,
)

ENTRY_POINT_GROUP = "critera"
ENV_ALLOW_LIST = "CRITERA_PLUGINS"

#: The built-in plugins, in load order: ordinary plugin modules named by their import
#: path (imported by :func:`build_registry`; the plugin layer does not import them).
DEFAULT_PLUGINS = (
    "critera.builtin.backends",
    "critera.builtin.functions",
    "critera.builtin.quantities",
    "critera.builtin.constraints",
    "critera.builtin.interference",
    "critera.builtin.loaders",
    "critera.builtin.posts",
)

# hook name -> (record type, registry attribute)
HOOKS: dict[str, tuple[type, str]] = {
    "register_quantities": (Quantity, "quantities"),
    "register_constraints": (Constraint, "constraints"),
    "register_functions": (DSLFunction, "functions"),
    "register_backends": (IntervalBackend, "backends"),
    "register_loaders": (Loader, "loaders"),
    "register_posts": (Post, "posts"),
}


class PluginError(CriteraError):
    """A plugin failed to load or registered malformed data (exit code 2)."""

    exit_code = 2

    def __init__(self, plugin: str, message: str):
        self.plugin = plugin
        super().__init__(f"plugin '{plugin}': {message}")


@dataclass
class PluginInfo:
    name: str
    version: str
    hooks: list[str]
    builtin: bool


@dataclass
class Registry:
    """What all loaded plugins registered, keyed by name (insertion ordered)."""

    quantities: dict[str, Quantity] = field(default_factory=dict)
    constraints: dict[str, Constraint] = field(default_factory=dict)
    functions: dict[str, DSLFunction] = field(default_factory=dict)
    backends: dict[str, IntervalBackend] = field(default_factory=dict)
    loaders: dict[str, Loader] = field(default_factory=dict)
    posts: dict[str, Post] = field(default_factory=dict)
    plugins: list[PluginInfo] = field(default_factory=list)
    owner: dict[tuple[str, str], str] = field(default_factory=dict)
    #: ``name -> (record, backend)``: the backends registered by their ``build``, built
    #: (:meth:`backend`)
    built_backends: dict[str, tuple] = field(default_factory=dict, compare=False, repr=False)
    #: built by :func:`load_plugins` (the default registry of its process)
    is_default: bool = field(default=False, compare=False, repr=False)

    def __reduce__(self):
        """A default registry pickles as a reference: unpickled (in a Dask worker, with a
        problem that holds it) it is that process' own default registry, whose plugins
        the caller compares (:func:`critera.solver.chunks.plugin_list`).  Any other
        registry holds modules and functions and cannot be sent to another process."""
        if not self.is_default:
            raise pickle.PicklingError(
                "a registry not built by critera.plugin.manager.load_plugins() cannot be "
                "sent to another process (it holds the plugins' modules)")
        return (load_plugins, ())

    # -- views the DSL and the compiler need -------------------------------
    def symbols(self) -> dict[str, Any]:
        """name or alias -> sympy Symbol (real) of every registered quantity."""
        import sympy

        out: dict[str, Any] = {}
        for q in self.quantities.values():
            sym = sympy.Symbol(q.name, real=True)
            out[q.name] = sym
            for a in q.aliases:
                out[a] = sym
        return out

    def function_table(self) -> dict[str, DSLFunction]:
        """name or alias -> DSLFunction."""
        out: dict[str, DSLFunction] = {}
        for f in self.functions.values():
            out[f.name] = f
            for a in f.aliases:
                out[a] = f
        return out

    def backend(self, name: str = "numpy"):
        """The interval backend ``name``, complete (every optional operation present).  A
        backend registered by its ``build`` is built here on first use, once per registry;
        a builder that fails is a :class:`PluginError` naming its plugin."""
        try:
            record = self.backends[name]
        except KeyError:
            known = ", ".join(sorted(self.backends)) or "none"
            raise CriteraError(f"unknown interval backend '{name}' (known: {known})") from None
        if record.module is not None:
            return record.module
        built = self.built_backends.get(name)
        if built is None or built[0] is not record:
            plugin = self.owner.get(("backends", name), "?")
            built = self.built_backends[name] = (record, _build_backend(plugin, record))
        return built[1]

    def post(self, name: str) -> Post:
        """The post-processor ``name`` (``--post``)."""
        try:
            return self.posts[name]
        except KeyError:
            known = ", ".join(sorted(self.posts)) or "none"
            raise CriteraError(f"unknown post-processor '{name}' (known: {known})") from None

    def loaders_for(self, kind: str) -> list[Loader]:
        return [ld for ld in self.loaders.values() if ld.kind == kind]

    def contributors(self) -> list[tuple[str, str]]:
        """``(name, version)`` of every loaded plugin, built-ins included, that registered
        at least one record (quantity, constraint, function, backend or loader), sorted
        by name: what a checkpoint's input hash covers (post-processors change no answer:
        they are not counted)."""
        owners = {p for (attr, _), p in self.owner.items() if attr != "posts"}
        return sorted((p.name, p.version) for p in self.plugins if p.name in owners)

    def table_readers(self, file: str) -> dict[str, list[str]]:
        """``table -> [record names]``: the tables of the ``file`` (``"robot"`` or
        ``"problem"``) that the registered quantities and constraints declare they read
        (``robot_tables`` / ``problem_tables``)."""
        attr = f"{file}_tables"
        out: dict[str, list[str]] = {}
        for rec in list(self.quantities.values()) + list(self.constraints.values()):
            for table in getattr(rec, attr, ()):
                out.setdefault(table, []).append(rec.name)
        return out


_registry: Registry | None = None
_loaded_key: tuple | None = None


def _allow_list() -> set[str] | None:
    raw = os.environ.get(ENV_ALLOW_LIST)
    if raw is None:
        return None
    raw = raw.strip()
    if raw.lower() in ("", "none", "-"):
        return set()
    return {p.strip() for p in raw.split(",") if p.strip()}


def _external_plugins() -> list[tuple[str, str, Callable[[], Any]]]:
    """(name, version, loader) for each allowed entry point of group ``critera``."""
    allowed = _allow_list()
    out = []
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if allowed is not None and ep.name not in allowed:
            continue
        version = ep.dist.version if ep.dist is not None else "?"
        out.append((ep.name, version, ep.load))
    return out


def _make_register(registry: Registry, plugin: str, hook_name: str, registry_builtins=()):
    """The ``register`` callable handed to ``plugin``'s ``hook_name``: it checks each
    record and stores it in ``registry`` (``registry_builtins``: the built-in plugins'
    names, the only ones that may mark a record ``builtin``)."""
    record_type, attr = HOOKS[hook_name]
    table: dict = getattr(registry, attr)

    def register(record):
        if not isinstance(record, record_type):
            raise PluginError(
                plugin,
                f"{hook_name} registered a {type(record).__name__}, expected {record_type.__name__}",
            )
        rec_name = getattr(record, "name", None)
        if not isinstance(rec_name, str) or not rec_name:
            raise PluginError(plugin, f"{hook_name} registered a {record_type.__name__} without a name")
        _check_tables(plugin, hook_name, record)
        if getattr(record, "builtin", False) and plugin not in registry_builtins:
            raise PluginError(plugin, f"{hook_name}: {record_type.__name__} '{rec_name}' is "
                                      "marked builtin=True; only critera's built-in plugins are")
        if isinstance(record, DSLFunction) and record.derivative is not None:
            _attach_derivative(plugin, hook_name, record)
        if isinstance(record, IntervalBackend):
            _check_backend_record(plugin, hook_name, record)
        table[rec_name] = record
        registry.owner[(attr, rec_name)] = plugin

    return register


def _check_backend_record(plugin: str, hook_name: str, record: IntervalBackend) -> None:
    """A backend given as ``module`` is completed here, once (the contract checked at
    registration); one given by its ``build`` is only checked to have a callable
    builder: it is built and completed on first use (:meth:`Registry.backend`)."""
    if record.module is not None:
        if record.build is not None:
            raise PluginError(plugin, f"{hook_name}: IntervalBackend '{record.name}' has both "
                                      "a module and a build; give one of them")
        try:
            complete_backend(record.module)
        except TypeError as exc:
            raise PluginError(plugin, f"{hook_name}: {exc}") from None
    elif not callable(record.build):
        raise PluginError(plugin, f"{hook_name}: IntervalBackend '{record.name}' has neither a "
                                  "module nor a callable build")


def _build_backend(plugin: str, record: IntervalBackend):
    """``record.build()``, completed (:func:`complete_backend`): a builder that raises
    (its library missing, say) or returns an object that lacks an operation is a
    :class:`PluginError` naming ``plugin`` (exit code 2)."""
    try:
        backend = record.build()
    except Exception as exc:
        raise PluginError(plugin, f"interval backend '{record.name}' could not be built: "
                                  f"{type(exc).__name__}: {exc}") from exc
    try:
        return complete_backend(backend)
    except TypeError as exc:
        raise PluginError(plugin, f"interval backend '{record.name}': {exc}") from None


def _attach_derivative(plugin: str, hook_name: str, record: DSLFunction) -> None:
    """Give ``record.head`` sympy's derivative protocol (``fdiff``) from the record's
    ``derivative``, so that ``sympy.diff`` of an expression using the function (the mean-
    value forms in T) yields compilable partial derivatives instead of an unevaluated
    ``Derivative``.  A derivative without a head, or a head that is not a sympy function
    class, is a plugin error."""
    head = record.head
    if head is None or not isinstance(head, type) or not hasattr(head, "fdiff"):
        raise PluginError(plugin, f"{hook_name}: DSLFunction '{record.name}' has a derivative "
                                  "but no head (a sympy.Function class) to attach it to; a "
                                  "function built from known heads needs no derivative")
    partials = record.derivative

    def fdiff(self, argindex=1):
        import sympy  # here: loading plugins does not need sympy

        parts = tuple(partials(*self.args))
        if len(parts) != len(self.args):
            raise PluginError(plugin, f"DSLFunction '{record.name}': derivative returned "
                                      f"{len(parts)} partial derivatives for {len(self.args)} "
                                      "arguments")
        return sympy.sympify(parts[argindex - 1])

    head.fdiff = fdiff


def _check_tables(plugin: str, hook_name: str, record) -> None:
    """A record's ``robot_tables`` / ``problem_tables``: tuples of non-empty strings."""
    for attr in ("robot_tables", "problem_tables"):
        value = getattr(record, attr, ())
        if not (isinstance(value, tuple) and all(isinstance(t, str) and t for t in value)):
            raise PluginError(plugin, f"{hook_name}: {type(record).__name__} '{record.name}' has "
                                      f"{attr} = {value!r}, expected a tuple of table names")


def _plugin_manager(default_plugins) -> tuple[pluggy.PluginManager, dict[str, tuple[str, bool]]]:
    """A plugin manager with ``default_plugins`` (module paths) and the allowed external
    plugins registered."""
    from critera import __version__

    pm = pluggy.PluginManager("critera")
    pm.add_hookspecs(hookspecs)
    info: dict[str, tuple[str, bool]] = {}
    for modname in default_plugins:
        pm.register(importlib.import_module(modname), name=modname)
        info[modname] = (__version__, True)
    for name, version, load in _external_plugins():
        try:
            mod = load()
        except Exception as exc:
            raise PluginError(name, f"could not be imported: {type(exc).__name__}: {exc}") from exc
        try:
            pm.register(mod, name=name)
            pm.check_pending()
        except Exception as exc:
            raise PluginError(name, f"is not a valid plugin: {exc}") from exc
        info[name] = (version, False)
    return pm, info


def build_registry(default_plugins=DEFAULT_PLUGINS) -> Registry:
    """A new registry of ``default_plugins`` (module paths; the built-ins by default) and
    the external plugins ``CRITERA_PLUGINS`` allows, not cached (:func:`load_plugins`
    caches the default one).  Each hook implementation is called on its own, so an
    error names the plugin that caused it (:class:`PluginError`)."""
    pm, info = _plugin_manager(default_plugins)
    registry = Registry()
    builtins = {name for name, (_, builtin) in info.items() if builtin}
    implemented: dict[str, list[str]] = {name: [] for name in info}
    for hook_name in HOOKS:
        # registration order: built-ins first, so a plugin may override a built-in
        for impl in getattr(pm.hook, hook_name).get_hookimpls():
            plugin = impl.plugin_name
            implemented[plugin].append(hook_name)
            try:
                impl.function(register=_make_register(registry, plugin, hook_name, builtins))
            except PluginError:
                raise
            except Exception as exc:  # a plugin's own bug: name it, no deep traceback
                raise PluginError(plugin, f"{hook_name} raised {type(exc).__name__}: {exc}") from exc
    for name, (version, builtin) in info.items():
        registry.plugins.append(PluginInfo(name, version, implemented[name], builtin))
    return registry


def load_plugins(force: bool = False) -> Registry:
    """The default registry: the built-ins and the allowed external plugins, loaded once.

    The one place that builds it, for the callers that are given none (the command
    line, :mod:`critera.api`).  Idempotent: a second call returns the same registry
    unless ``force`` is true or ``CRITERA_PLUGINS`` changed.
    """
    global _registry, _loaded_key
    key = (os.environ.get(ENV_ALLOW_LIST),)
    if _registry is not None and not force and key == _loaded_key:
        return _registry
    registry = build_registry()
    registry.is_default = True
    _registry, _loaded_key = registry, key
    return registry


def get_registry() -> Registry:
    """Same as :func:`load_plugins` (for scripts and tests; critera's own modules are
    given their registry)."""
    return load_plugins()
