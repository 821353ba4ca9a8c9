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


class BoundTimeout(Exception):
    """A block run under :func:`bounded` ran past its time."""


def bounded(seconds: float):
    """A context manager that raises :class:`BoundTimeout` in the block after ``seconds``
    of wall time (SIGALRM; main thread only)."""
    import contextlib
    import signal

    @contextlib.contextmanager
    def _bounded():
        def handler(signum, frame):
            raise BoundTimeout(f"still running after {seconds} s")

        old = signal.signal(signal.SIGALRM, handler)
        signal.setitimer(signal.ITIMER_REAL, seconds)
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)

    return _bounded()


def same_critera_env(env=None, **extra) -> dict:
    """The environment (``os.environ``, or ``env``, updated with ``extra``) for a subprocess
    ``python -m critera …`` that imports the very critera this test process imported: its
    folder first on ``PYTHONPATH``, and ``PYTHONSAFEPATH=1`` so that ``-m`` does not put the
    working directory (a checkout whose C extension may not be built, while the installed
    copy the tests import has it) before it.  Results compared bit for bit between this
    process and the subprocess then come from the same bounding path."""
    import os
    from pathlib import Path

    import critera

    out = dict(os.environ if env is None else env, **extra)
    first = str(Path(critera.__file__).resolve().parents[1])
    out["PYTHONPATH"] = os.pathsep.join([first, out.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    out["PYTHONSAFEPATH"] = "1"
    return out


def nategh_pose(tol, trk):
    """examples/nategh2009/pose.toml's problem with its robot's tolerance and tracking
    boxes replaced by ``tol`` and ``trk`` (None: none) and no compare laws."""
    import dataclasses
    import warnings
    from pathlib import Path

    from critera import api

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = api.load_problem(Path(__file__).resolve().parent.parent / "examples" / "nategh2009"
                             / "pose.toml")
    return dataclasses.replace(p, compare=[], robot=dataclasses.replace(
        p.robot, tolerance=tol, tracking=trk))


def agrees_or_skip(agrees, what: str) -> None:
    """Go on where the compiled kernel's one-time check found this numpy computing ``what``
    in the kernel's order (``agrees`` true); skip the test otherwise.  The order BLAS and
    numpy's loops sum in depends on the processor and the build: where it differs the
    kernel hands that part back to the numpy code (each fallback has its own test, forced),
    which is correct but not what a bit-for-bit comparison of the two paths can show.
    ``CRITERA_REQUIRE_AGREEMENT=1`` makes a disagreement a failure instead."""
    import os

    import pytest

    if agrees:
        return
    message = (f"this numpy computes {what} in another order than the compiled kernel; "
               "the kernel leaves it to the numpy code here")
    if os.environ.get("CRITERA_REQUIRE_AGREEMENT") == "1":
        pytest.fail(message)
    pytest.skip(message)
