"""The --help of every command reads as written: no "%%" (click prints help as it is,
it does not %-format it), and every command's help is reachable."""

from __future__ import annotations

import click
from click.testing import CliRunner

from critera.cli import main


def _commands(group, prefix=()):
    # through list_commands/get_command: the group imports a command's module when asked
    ctx = click.Context(group)
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        assert cmd is not None, name
        yield prefix + (name,)
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, prefix + (name,))


def test_no_doubled_percent_in_any_help():
    runner = CliRunner()
    seen = 0
    for path in _commands(main):
        r = runner.invoke(main, [*path, "--help"], terminal_width=200)
        assert r.exit_code == 0, (path, r.output)
        assert "%%" not in r.output, (path, [ln for ln in r.output.splitlines() if "%%" in ln])
        seen += 1
    assert seen >= 10
    r = runner.invoke(main, ["verify", "--help"], terminal_width=200)
    assert "0.1 % of it" in r.output
