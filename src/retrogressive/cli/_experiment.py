"""Option types of the experiment commands (spacetime, profiles, lambda, synthesize): speeds and ranges.

A speed takes a unit (8.5cm/s, 0.085m/s, 85mm/s); a bare number means cm/s, the unit the tables print.
"""

from __future__ import annotations

import math
import re
from typing import Any

import click

_SPEED_UNITS = {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3}
_SPEED_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf)\s*([a-z/]*)\s*$", re.I)


class SpeedType(click.ParamType):
    """A speed with a unit (m/s, cm/s, mm/s); a bare number means cm/s.  Returns m/s, sign kept."""

    name = "SPEED"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            return value
        label = f"--{param.name.replace('_', '-')}" if param is not None and param.name else "speed"
        match = _SPEED_RE.match(str(value))
        if not match:
            self.fail(f"{label} {value!r} is not a speed; write e.g. 8.5cm/s or 0.085m/s (a bare number means cm/s)",
                      param, ctx)
        unit = match.group(2).lower() or "cm/s"
        if unit not in _SPEED_UNITS:
            self.fail(f"{label} {value!r} has unknown unit {unit!r}; valid units are {', '.join(_SPEED_UNITS)}",
                      param, ctx)
        speed = float(match.group(1)) * _SPEED_UNITS[unit]
        if not math.isfinite(speed):
            self.fail(f"{label} {value!r} must be a finite speed", param, ctx)
        return speed


SPEED = SpeedType()


def positive(label: str, value: float, unit: str) -> float:
    """``value`` if finite and > 0, else a usage error naming it."""
    if not (math.isfinite(value) and value > 0):
        raise click.BadParameter(f"{value!r} must be a finite number > 0 ({unit})", param_hint=label)
    return value


def parse_range(text: str, label: str, *, integer: bool = False) -> tuple[float, float]:
    """``"A:B"`` with A < B (numbers, or integers)."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        a, b = (int(p) if integer else float(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"{text!r} must be two {'integers' if integer else 'numbers'} A:B", param_hint=label) from None
    if not (math.isfinite(a) and math.isfinite(b) and b > a):
        raise click.BadParameter(f"{text!r} must satisfy A < B", param_hint=label)
    return a, b


def check_writable(path, label: str) -> None:
    """Refuse, before any work, an output whose folder cannot be made or written."""
    import os
    from pathlib import Path

    from ..errors import ConfigError

    parent = Path(path).resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{label} {str(path)!r}: cannot create its folder ({exc.strerror})") from None
    import tempfile

    try:  # the only sure test: make (and remove) a file there
        fd, probe = tempfile.mkstemp(prefix=".retrogressive-probe.", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ConfigError(f"{label} {str(path)!r}: cannot write in {str(parent)!r} ({exc.strerror})") from None
    if Path(path).is_dir() and label != "--movie":
        raise ConfigError(f"{label} {str(path)!r} is a folder; give a file name")
