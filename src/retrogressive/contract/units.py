"""The one unit parser: every option and config value that has a dimension goes through here.

Inside the package everything is SI (metres, seconds, radians for trigonometry).  At the edges
(CLI options, TOML values, sweep specs, the experiment tools) a value is written with its unit,
``"1mm"`` or ``"1 mm"`` alike, and :func:`parse_quantity` turns it into SI.  A **bare number means
the same thing in every command**, one rule per kind of quantity (``docs/reference/units.md``):

=============  ==========================================  ======================
kind           units accepted                              a bare number means
=============  ==========================================  ======================
thickness      m, cm, mm, um (µm)                          millimetres
length         m, cm, mm, um (µm)                          refused (give a unit)
speed          m/s, cm/s, mm/s                             cm/s
time           s, ms                                       seconds
area_flux      m2/s, cm2/s, mm2/s (also m^2/s, m²/s)       refused (give a unit)
volume_flux    m3/s, cm3/s, mm3/s (also m^3/s, m³/s)       refused (give a unit)
volume         m3, cm3, mm3 (also m^3, m³)                 refused (give a unit)
area           m2, cm2, mm2 (also m^2, m²)                 refused (give a unit)
=============  ==========================================  ======================

A *thickness* is a layer or flow depth (h0, h, a noise level); a *length* is a domain extent or
position (chute length, layer end, width, radius, wavelength), where 0.15 is as likely meant in
metres as in millimetres.  Slope angles are in degrees and obey one rule everywhere (CLI, TOML,
API): :func:`slope_angle_from_degrees`.

The click parameter type :class:`QuantityType` (and the command class that joins ``--h0 1 mm``,
two shell words, into one value) live in :mod:`retrogressive.contract.clitypes` and are imported
from here lazily, so that the solver can use this module without loading click.
"""

from __future__ import annotations

import math
import re
from decimal import Decimal

from ..errors import ArgumentTypeError, ConfigError, DomainError

def parse_length(text: str | float, *, default_unit: str | None = "mm", name: str = "length") -> float:
    """A length in metres from ``"1mm"``, ``"0.5 cm"``, ``"0.001m"`` or a bare number (no sign check).

    ``default_unit="mm"`` reads it as a *thickness* (a bare number means mm); ``default_unit=None``
    as a domain *length* (a bare number is refused).  Both go through :func:`parse_quantity`.
    """
    if default_unit not in ("mm", None):
        raise ValueError(f"default_unit must be 'mm' (a thickness) or None (a domain length), not {default_unit!r}")
    return parse_quantity(text, "thickness" if default_unit else "length", name=name, positive=False)


# ---------------------------------------------------------------------------- parse_quantity
_LENGTHS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "μm": 1e-6}


def _powers(power: int, per: str = "/s") -> dict[str, float]:
    sup = {2: "²", 3: "³"}[power]
    out = {}
    for name in ("m", "cm", "mm"):
        for spelling in (f"{name}{power}{per}", f"{name}^{power}{per}", f"{name}{sup}{per}"):
            out[spelling] = _LENGTHS[name] ** power
    return out


KINDS: dict[str, dict[str, object]] = {
    "thickness": {"units": dict(_LENGTHS), "bare": "mm", "si": "m", "example": "1mm", "positive": True},
    "length": {"units": dict(_LENGTHS), "bare": None, "si": "m", "example": "100mm", "positive": True},
    "speed": {"units": {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3}, "bare": "cm/s", "si": "m/s", "example": "8.5cm/s",
              "positive": False},
    "time": {"units": {"s": 1.0, "ms": 1e-3}, "bare": "s", "si": "s", "example": "0.6s", "positive": True},
    "area_flux": {"units": _powers(2), "bare": None, "si": "m2/s", "example": "2cm2/s", "positive": False},
    "volume_flux": {"units": _powers(3), "bare": None, "si": "m3/s", "example": "5cm3/s", "positive": False},
    "volume": {"units": _powers(3, ""), "bare": None, "si": "m3", "example": "0.2cm3", "positive": True},
    "area": {"units": _powers(2, ""), "bare": None, "si": "m2", "example": "20mm2", "positive": True},
}
"""Each kind of quantity: its units (factor to SI), what a bare number means (None: refused), its SI unit."""

_SHOWN_UNITS = {
    "thickness": "m, cm, mm, um", "length": "m, cm, mm, um", "speed": "m/s, cm/s, mm/s", "time": "s, ms",
    "area_flux": "m2/s, cm2/s, mm2/s", "volume_flux": "m3/s, cm3/s, mm3/s", "volume": "m3, cm3, mm3",
    "area": "m2, cm2, mm2",
}
_QUANTITY_RE = re.compile(
    r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf(?:inity)?)\s*([^\s\d.+-][^\s]*)?\s*$", re.I)


def bare_rule(kind: str) -> str:
    """What a bare number means for ``kind``, in words (for help texts and messages)."""
    bare = KINDS[kind]["bare"]
    return f"a bare number means {bare}" if bare else "a bare number is refused: give the unit"


def unit_words(kind: str) -> frozenset[str]:
    """Every unit spelling accepted for ``kind`` (lower case)."""
    return frozenset(u.lower() for u in KINDS[kind]["units"])  # type: ignore[union-attr]


def parse_quantity(text: str | float | int, kind: str, *, name: str = "value", positive: bool | None = None,
                   allow_zero: bool = False) -> float:
    """The value of ``text`` (``"1mm"``, ``"1 mm"``, ``"8.5 cm/s"``, ``"2cm2/s"``, a bare number) in SI units.

    ``kind`` is one of :data:`KINDS`.  A bare number (or an ``int``/``float``, as TOML gives it) is
    read in the kind's bare unit, or refused where the kind has none.  The result must be finite;
    with ``positive`` (default: the kind's rule: thicknesses, lengths and times are positive) it
    must also be > 0, or >= 0 with ``allow_zero``.  Every failure is a :class:`DomainError` whose
    one line names ``name``, the bad value and what is valid.
    """
    try:
        spec = KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown kind of quantity {kind!r}; known kinds: {', '.join(KINDS)}") from None
    units: dict[str, float] = spec["units"]  # type: ignore[assignment]
    bare: str | None = spec["bare"]  # type: ignore[assignment]
    valid = _SHOWN_UNITS[kind]
    example = spec["example"]
    rule = bare_rule(kind)
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise DomainError(f"{name} = {text!r} is not a {kind.replace('_', ' ')}; write e.g. {example} ({rule})")
    if isinstance(text, (int, float)):
        value, unit, digits = float(text), None, repr(float(text))
    else:
        if re.match(r"^\s*[-+]?\d+,\d", text):  # "1,5mm", "1,5 m": a decimal comma, not a unit
            raise DomainError(f"{name} {text!r} has a decimal comma; write a point: {text.strip().replace(',', '.', 1)!r}")
        match = _QUANTITY_RE.match(text)
        if not match:
            raise DomainError(f"{name} {text!r} is not a {kind.replace('_', ' ')}; write a number with a unit, "
                              f"e.g. {example} (units {valid}; {rule})")
        value, unit, digits = float(match.group(1)), match.group(2), match.group(1)
    bare_applied = unit is None  # a bare number: the kind's bare rule gives the unit
    if unit is None:
        if bare is None:
            # a non-finite number gets the plain example: "nanmm" would suggest a value that is refused next
            shown = f"{_number(text)}{example.lstrip('0123456789.')}" if math.isfinite(value) else example
            raise DomainError(f"{name} {text!r} needs a unit, e.g. {shown} (units {valid}; {rule})")
        unit = bare
    factor = None
    for spelling, f in units.items():
        if spelling.lower() == unit.lower():
            factor = f
            break
    if factor is None:
        raise DomainError(f"{name} {text!r} has unknown unit {unit!r}; valid units are {valid}")
    si = _scaled(value, digits, factor)
    must_be_positive = spec["positive"] if positive is None else positive
    if not math.isfinite(si):
        sign = (" >= 0" if allow_zero else " > 0") if must_be_positive else ""
        raise DomainError(f"{name} {text!r} must be a finite {kind.replace('_', ' ')}{sign} (units {valid}; {rule})")
    if must_be_positive:
        note = f" ({rule})" if bare_applied else ""  # the rule only where it was applied
        if allow_zero and si < 0:
            raise DomainError(f"{name} {text!r} must be >= 0{note}")
        if not allow_zero and not si > 0:
            raise DomainError(f"{name} {text!r} must be > 0{note}")
    return si


def _scaled(value: float, digits: str, factor: float) -> float:
    """``value`` (written ``digits``) times the unit's power of ten ``factor``, rounded once: "0.663 mm" is the
    double nearest 0.000663 m, as the literal ``0.663e-3`` is (``0.663 * 1e-3`` rounds twice and gives
    0.0006630000000000001).  Out of the double's range the plain product (inf, 0) is returned."""
    si = value * factor
    if not (math.isfinite(si) and si != 0.0):
        return si
    return float(Decimal(digits) * Decimal(f"{factor:.15g}"))


def from_millimetres(value: float | int) -> float:
    """A config file's ``…_mm`` number in metres, rounded once as :func:`parse_quantity` rounds "0.663 mm"."""
    value = float(value)
    return _scaled(value, repr(value), 1e-3)


def _number(text: object) -> str:
    match = _QUANTITY_RE.match(str(text))
    return match.group(1) if match else str(text)


# ---------------------------------------------------------------------------- TOML keys
_TOML_THICKNESS_KEYS = frozenset({"h0_mm", "inflow_h_mm", "amplitude_mm", "L_mm", "dry_thickness_m"})
"""Keys of a layer or flow depth: a unit-less alias (``h0 = 1.0``) follows the thickness rule (mm)."""


def _toml_kind(key: str) -> tuple[str, float] | None:
    """(kind, SI per unit of the key's suffix) of a unit-suffixed TOML key, or None."""
    if key.startswith("cells_per"):
        return None
    if key.endswith("_m_s"):
        return "speed", 1.0
    if key.endswith("_mm"):
        return ("thickness" if key in _TOML_THICKNESS_KEYS else "length"), 1e-3
    if key.endswith("_m"):
        return ("thickness" if key in _TOML_THICKNESS_KEYS else "length"), 1.0
    if key.endswith("_s"):
        return "time", 1.0
    return None


def toml_quantities(data: dict, schema: dict[str, dict], *, source: str = "config") -> dict:
    """``data`` (a TOML config) with every dimensioned value given with its unit turned into the number its key expects.

    A config's keys carry their unit (``h0_mm = 1.0``, ``length_mm = 100``, ``t_end_s = 0.6``,
    ``inflow_u_m_s = 0.03``).  Through the one unit parser a value may also be written with its
    unit, in the same key or in the key without the suffix: ``h0 = "1 mm"``, ``length = "0.1 m"``,
    ``t_end = "600 ms"``, ``h0_mm = "0.95 mm"``.  A unit-less alias follows the one rule of its kind
    (``h0 = 1.0`` means mm, ``length = 100`` is refused).  Giving both ``h0`` and ``h0_mm`` is an
    error.  Other keys pass unchanged (the config's own checks then apply).
    """
    from ..errors import ConfigError

    out: dict = {}
    for section, table in data.items():
        keys = schema.get(section)
        if not isinstance(table, dict) or keys is None:
            out[section] = table
            continue
        new: dict = {}
        for key, value in table.items():
            target = key
            if key not in keys:
                matches = [k for k in keys if _toml_kind(k) and k.startswith(key + "_") and
                           k[len(key):] in ("_mm", "_m", "_m_s", "_s")]
                if len(matches) == 1:
                    target = matches[0]
            spec = _toml_kind(target) if target in keys else None
            if spec is None or (target == key and not isinstance(value, str)):
                new[key] = value
                continue
            if target in new or (target != key and target in table):
                raise ConfigError(f"{source}: give {section}.{key} or {section}.{target}, not both")
            kind, per_unit = spec
            try:
                si = parse_quantity(value, kind, name=f"{source}: {section}.{key}", positive=False)
            except DomainError as exc:
                raise ConfigError(str(exc)) from None
            new[target] = float(f"{si / per_unit:.15g}")  # 0.9 mm stays 0.9, not 0.9000000000000001
        out[section] = new
    return out


def __getattr__(name: str):
    """``QuantityType``, ``AngleType`` and ``UnitCommand`` need click: imported on first use."""
    if name in ("QuantityType", "AngleType", "UnitCommand", "join_unit_words"):
        from . import clitypes

        return getattr(clitypes, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")



SLOPE_ANGLE_RANGE_DEG = (0.0, 90.0)
"""Slope angles are accepted in the open interval (0, 90) degrees, at the CLI, in TOML and in the API."""


def slope_angle_from_degrees(degrees: object, *, name: str = "slope angle") -> float:
    """The one rule for slope angles: a finite number of degrees in (0, 90).  Returns radians."""
    if isinstance(degrees, bool):
        raise DomainError(f"{name} = {degrees!r} is not an angle in degrees (e.g. 27.5)")
    try:
        value = float(degrees)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        if isinstance(degrees, str) and re.match(r"^\s*[-+]?\d+,\d+\s*$", degrees):
            raise DomainError(f"{name} = {degrees!r} has a decimal comma; write a point: "
                              f"{degrees.strip().replace(',', '.')!r}") from None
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
