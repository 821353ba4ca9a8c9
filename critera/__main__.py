"""``python -m critera``: the command line."""

from critera.cli import run

run()
