"""The command-line layer: ``retrogressive <command>``, one module per command.

Only this package talks to the terminal.  The physics, solver, exact, io and figures packages
never import from it (``tests/test_architecture.py`` checks this).
"""

from .app import main

__all__ = ["main"]
