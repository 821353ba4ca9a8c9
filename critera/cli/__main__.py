"""``python -m critera.cli``: the command line."""

from critera.cli import run

run()
