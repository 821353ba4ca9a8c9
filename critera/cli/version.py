"""The text of ``critera --version``: the version and the bounding path.  Imports neither
click nor numpy (``python -m critera --version`` prints it without the click group)."""

from __future__ import annotations


def bounding_line() -> str:
    """``bounding: compiled kernel`` or ``bounding: numpy`` (:mod:`critera.kernel`, which
    imports no numpy), for ``critera --version``."""
    from critera import kernel

    try:
        return f"bounding: {kernel.path()}"
    except RuntimeError as exc:  # a CRITERA_KERNEL the kernel does not know
        return f"bounding: {exc}"


def version_message() -> str:
    """The text of ``critera --version`` (the same whether the click group or :func:`critera.cli.run`
    prints it)."""
    from critera import __version__

    return f"critera, version {__version__}\n{bounding_line()}"
