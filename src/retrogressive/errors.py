"""Exceptions raised for user errors.

Every user-facing error derives from :class:`RetrogressiveError`; the CLI turns them into a
one-line message and exit status 2, with no traceback.  Each message names the bad value and
the valid range.
"""

from __future__ import annotations


class RetrogressiveError(Exception):
    """Base class of every error that the user can fix by changing the input."""


class DomainError(RetrogressiveError, ValueError):
    """A value lies outside the domain of a function (e.g. an angle outside [zeta1, zeta2])."""


class ExistenceError(DomainError):
    """A layer thickness lies outside the existence bounds of a retrogressive wave (5.18)-(5.19)."""

    def __init__(self, message: str, *, h0_min: float, h0_max: float):
        super().__init__(message)
        self.h0_min = h0_min
        self.h0_max = h0_max


class NoWaveAtAngle(DomainError):
    """A slope angle at which no retrogressive wave exists at any thickness: outside (zeta1, zeta4) for the
    law (3.6)-(3.8), or, for a law of one's own, no static layer or no critical point there.  An angle outside
    the law's range: ``wave`` and ``bounds`` refuse it as bad input (exit status 2, the angle and the range named);
    the predictions of ``simulate`` and ``simulate2d`` report no exact wave, with the reason."""


class NoSteadyFlow(DomainError):
    """No steady uniform flow of the thickness asked for exists at this slope angle (outside (zeta1, zeta2), or a
    thickness that rests or decelerates): an answer, reported as null with a reason by ``stability``."""


class ConfigError(RetrogressiveError, ValueError):
    """A malformed or invalid simulation configuration."""


class ArgumentTypeError(RetrogressiveError, TypeError):
    """An argument of the wrong type (e.g. ``cells=4.0``, ``friction=None``, an angle given as a string)."""


class OutputError(RetrogressiveError, OSError):
    """An output target that cannot be written: a read-only folder, a foreign file, a full disk, a busy lock."""


class ResourceError(RetrogressiveError, MemoryError):
    """A run that needs more memory than the machine has available."""


class SimulationBlowUp(RetrogressiveError, FloatingPointError):
    """The time integration produced a non-finite or negative state."""

    def __init__(self, message: str, *, time: float | None = None, step: int | None = None):
        super().__init__(message)
        self.time = time
        self.step = step
