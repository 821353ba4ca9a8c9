"""Built-in DSL functions (Max, Min, abs, sqrt, sqr, exp, log, sin, cos, tan, atan, pow)."""

from critera.plugin.hookspecs import hookimpl


@hookimpl
def register_functions(register):
    from critera.dsl.functions import BUILTIN_FUNCTIONS

    for f in BUILTIN_FUNCTIONS:
        register(f)
