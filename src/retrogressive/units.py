"""Parsing of lengths and angles given with explicit units at the CLI and in configs.

Inside the package everything is SI (metres, seconds, radians for trigonometry).  At the
edges a *thickness* may be written ``"1mm"``, ``"0.001 m"`` or a bare number, which means
millimetres.  A *domain length* (chute length, layer end, perturbation width or position, a
radius) must carry its unit: a bare ``0.15`` is refused, because it is as likely meant in metres
as in millimetres.  Slope angles are in degrees and obey one rule everywhere (CLI, TOML, API):
:func:`slope_angle_from_degrees`.
"""

from __future__ import annotations

import math
import re

from .errors import ArgumentTypeError, ConfigError, DomainError

_LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "um": 1e-6, "µm": 1e-6}
_LENGTH_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|inf)\s*([a-zµ]*)\s*$", re.I)


def parse_length(text: str | float, *, default_unit: str | None = "mm", name: str = "length") -> float:
    """Return a length in metres from ``"1mm"``, ``"0.5 cm"``, ``"0.001m"`` or a bare number.

    A bare number is read in ``default_unit`` (millimetres unless told otherwise); with
    ``default_unit=None`` (domain lengths) a bare number is refused.
    """
    bare = "a bare number means " + default_unit if default_unit else "the unit is required"
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value, unit = float(text), default_unit
    else:
        match = _LENGTH_RE.match(str(text))
        if not match:
            raise DomainError(
                f"{name} {text!r} is not a length; write a number with a unit, e.g. 1mm or 0.001m ({bare})"
            )
        value = float(match.group(1))
        unit = match.group(2).lower() or default_unit
    if unit is None:
        raise DomainError(
            f"{name} {text!r} needs a unit, e.g. {text}mm or {text}m (bare numbers mean mm only for thicknesses)"
        )
    if unit not in _LENGTH_UNITS:
        raise DomainError(
            f"{name} {text!r} has unknown unit {unit!r}; valid units are {', '.join(sorted(_LENGTH_UNITS))}"
        )
    metres = value * _LENGTH_UNITS[unit]
    if not math.isfinite(metres):
        raise DomainError(f"{name} {text!r} must be a finite number")
    return metres


SLOPE_ANGLE_RANGE_DEG = (0.0, 90.0)
"""Slope angles are accepted in the open interval (0, 90) degrees, at the CLI, in TOML and in the API."""


def slope_angle_from_degrees(degrees: object, *, name: str = "slope angle") -> float:
    """The one rule for slope angles: a finite number of degrees in (0, 90).  Returns radians."""
    if isinstance(degrees, bool):
        raise DomainError(f"{name} = {degrees!r} is not an angle in degrees (e.g. 27.5)")
    try:
        value = float(degrees)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DomainError(f"{name} = {degrees!r} is not an angle in degrees (e.g. 27.5)") from None
    lo, hi = SLOPE_ANGLE_RANGE_DEG
    if not (math.isfinite(value) and lo < value < hi):
        raise DomainError(f"{name} = {degrees!r} deg must lie in ({lo:g}, {hi:g}) deg")
    return math.radians(value)


def require_real(value: object, *, name: str, unit: str = "") -> float:
    """``value`` as a float if it is a real number (not a string, bool or None), else a TypeError naming it."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name} = {value!r} must be a real number{' in ' + unit if unit else ''}, "
                        f"not {type(value).__name__}")
    return float(value)


def require_count(value: object, *, name: str, minimum: int = 0) -> int:
    """``value`` as an int if it is an integer (int or numpy integer, not a float or bool) >= ``minimum``."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ArgumentTypeError(f"{name} = {value!r} must be an integer, not {type(value).__name__}")
    if value < minimum:
        raise ConfigError(f"{name} = {value!r} must be an integer >= {minimum}")
    return int(value)


def require_thickness(h: float, *, name: str = "h0", allow_zero: bool = False) -> float:
    """Check a thickness (metres) is finite and positive and return it as float."""
    h = float(h)
    if math.isnan(h) or math.isinf(h) or h < 0 or (h == 0 and not allow_zero):
        bound = "h >= 0" if allow_zero else "h > 0"
        raise DomainError(f"{name} = {h!r} m is not a valid thickness; it must be finite with {bound}")
    return h


def mm(metres: float) -> float:
    """Metres to millimetres (for display)."""
    return metres * 1e3
