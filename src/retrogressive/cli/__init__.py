"""The command-line layer: ``retrogressive <command>``, one module per command.

Only this package talks to the terminal.  The physics, solver, exact, io and figures packages
never import from it (``tests/test_architecture.py`` checks this).

``main`` is the click group (for programs and tests); :func:`run` is the console script, which
also turns a Ctrl-C that arrives while the modules are still loading into exit status 130.
"""

from __future__ import annotations

import os
import sys

__all__ = ["main", "run"]

_SINGLE_RUNS = ("simulate", "simulate2d")
"""Commands whose process spares Numba's BLAS probe (:func:`retrogressive.numba_cache.blas_probe_spared`)."""


def run(args=None, prog_name: str = "retrogressive") -> None:
    """Entry point of the ``retrogressive`` command and of ``python -m retrogressive``."""
    import signal

    try:
        from .app import main
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    try:
        from ..contract.guard import quiet_unraisable, raise_interrupt
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    if signal.getsignal(signal.SIGINT) is getattr(sys.modules.get("retrogressive"), "_interrupted_while_starting", None):
        # from here Ctrl-C raises KeyboardInterrupt, which the group turns into "interrupted" and exit 130;
        # the handler also remembers it, so that one swallowed inside C code (Numba) still stops the run
        signal.signal(signal.SIGINT, raise_interrupt)
    sys.unraisablehook = quiet_unraisable(sys.unraisablehook)
    from .. import numba_cache

    argv = sys.argv[1:] if args is None else list(args)
    # a single run in one thread runs only the package's kernels, and no other thread imports scipy meanwhile
    numba_cache.spare_blas_probe = bool(argv) and argv[0] in _SINGLE_RUNS
    try:
        main(args, prog_name=prog_name)
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if not isinstance(exc.code, (int, type(None))):
            print(exc.code, file=sys.stderr)
    # The command's work is done and its files are complete (or saved, or removed).  End now, without
    # Python's finalization: it puts the default SIGINT action back and can take seconds, so a Ctrl-C in
    # that window would kill the process by the signal (status -2, no message) after a complete run.
    _finish(code)


def _finish(code: int) -> None:
    import logging

    signal_module = sys.modules.get("signal")
    if signal_module is not None:
        signal_module.signal(signal_module.SIGINT, signal_module.SIG_IGN)  # the work is done: nothing to stop
    try:
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


def __getattr__(name: str):
    if name == "main":
        from .app import main

        return main
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
