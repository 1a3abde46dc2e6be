"""What the command-line tests share: ``invoke`` (the click group in this process) and ``one_error_line``."""

from __future__ import annotations

import os

from click.testing import CliRunner

from retrogressive.cli.app import main as cli


def invoke(*args, cwd=None):
    """``retrogressive ARGS`` in this process (click's CliRunner), run from the folder ``cwd`` if given."""
    old = os.getcwd()
    if cwd is not None:
        os.chdir(cwd)
    try:
        return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)
    finally:
        os.chdir(old)


def one_error_line(result, *words, also_allowed: tuple[str, ...] = ()):
    """Exit status 2 and one ``error:`` line holding every one of ``words``, no traceback; lines starting with one
    of ``also_allowed`` may stand beside it.  Returns the line."""
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.output.splitlines()
             if line.strip() and not (also_allowed and line.startswith(also_allowed))]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]
