"""Fixtures of the DSL tests: a symbol table built like the real registry's."""

from __future__ import annotations

import pytest

from critera.dsl.functions import BUILTIN_FUNCTIONS, function_table
from helpers import make_symbols

@pytest.fixture(scope="session")
def symbols():
    return make_symbols()


@pytest.fixture(scope="session")
def S(symbols):
    """Attribute access to the symbols: S.tau1, S.psi ..."""

    class _NS:
        def __getattr__(self, name):
            return symbols[name]

    return _NS()


@pytest.fixture(scope="session")
def functions():
    return function_table(BUILTIN_FUNCTIONS)


@pytest.fixture(scope="session")
def trajectory_symbols(symbols):
    return {"T": symbols["T"]}


@pytest.fixture(scope="session")
def wrench_symbols(symbols):
    names = ["T", "x", "y", "z", "psi", "theta", "phi", "p", "t", "f"]
    return {n: symbols[n] for n in names}


TRAJECTORY = dict(
    required=("x", "y", "z", "p", "t"),
    aliases={"psi": "p", "theta": "t"},
    kind="trajectory",
)
WRENCH = dict(allowed=("Fx", "Fy", "Fz", "Mx", "My", "Mz"), kind="wrench")


@pytest.fixture(scope="session")
def trajectory_options():
    return dict(TRAJECTORY)


@pytest.fixture(scope="session")
def wrench_options():
    return dict(WRENCH)
