"""Shared test data: the SPEC §6 robot, written out independently of the shipped files."""

import numpy as np

BASE = np.array([[-9, 9, 0], [9, 9, 0], [12, -3, 0], [3, -13, 0], [-3, -13, 0], [-12, -3, 0]], float)
PLATFORM = np.array([[-3, 7, 0], [3, 7, 0], [7, -1, 0], [4, -6, 0], [-4, -6, 0], [-7, -1, 0]], float)


def make_symbols():
    """name (aliases p t f included) -> sympy Symbol, built like the real registry's table."""
    import sympy

    names = [f"tau{i}" for i in range(1, 7)] + [f"rho{i}" for i in range(1, 7)]
    names += ["det", "x", "y", "z", "psi", "theta", "phi", "T", "Fx", "Fy", "Fz", "Mx", "My", "Mz"]
    table = {n: sympy.Symbol(n, real=True) for n in names}
    table.update(p=table["psi"], t=table["theta"], f=table["phi"])
    return table
