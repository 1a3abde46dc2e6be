"""What a parameter sweep is: a grid of slope angles × layer thicknesses and one case template.

:class:`SweepSpec` is frozen and hashable into a short digest (:meth:`SweepSpec.digest`) of
*everything* that decides the result of a point: the two axes, every field of the
:class:`~retrogressive.cases.FailureCase` template (friction law, grid, times, perturbation,
boundaries, numerical options) and the record schema.  The resumable store keys its points by
that digest, so a changed configuration can never be mixed into an old store.

Ranges at the edge are written ``START:STOP:N`` (N points, both ends included, like
``numpy.linspace``) or a single value; angles in degrees, thicknesses with an explicit unit
(``0.4mm:1.6mm:13``).  Inside, angles are radians and thicknesses metres.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import os
from dataclasses import dataclass, fields, is_dataclass, replace
from typing import Any

import numpy as np

from ..cases import FailureCase
from ..errors import ConfigError, RetrogressiveError
from ..friction.hysteretic import HystereticFriction
from ..contract.units import parse_quantity

__all__ = [
    "SweepSpec", "RECORD_SCHEMA", "parse_angle_range", "parse_thickness_range", "load_sweep_config",
    "canonical", "display_degrees",
]

MAX_AXIS_POINTS = 10_000
"""Most points on one axis of a sweep (a typo such as 24:30:1300000 would otherwise run for ever)."""

MAX_SWEEP_POINTS = 1_000_000
"""Most points of one sweep: two axes of 3000 points each passed the axis limit, then spent minutes checking a
store of 9 million records before the first run, with no word (split a larger study into several sweeps)."""

RECORD_SCHEMA = 2
"""Version of the per-point record; part of the digest, so a store of an older layout is refused."""


def display_degrees(radians: float) -> float:
    """Degrees rounded to 12 significant digits (24° in gives 24.0 out, not 24.000000000000004)."""
    return float(f"{math.degrees(radians):.12g}")


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A sweep over ``angles`` × ``h0s`` of the case ``case`` (SI units)."""

    angles: tuple[float, ...]
    """Slope angles ζ (rad), strictly increasing, each in (0, π/2)."""
    h0s: tuple[float, ...]
    """Static layer thicknesses h0 (m), strictly increasing, each finite and > 0."""
    case: FailureCase
    """The template: every point is ``case`` with its ``zeta`` and ``h0`` replaced."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "angles", tuple(float(a) for a in self.angles))
        object.__setattr__(self, "h0s", tuple(float(h) for h in self.h0s))
        _check_axis(self.angles, "angle", lambda a: 0.0 < a < math.pi / 2, "(0, 90) deg", math.degrees, "deg")
        _check_axis(self.h0s, "h0", lambda h: h > 0.0, "(0, inf) m", lambda h: h * 1e3, "mm")
        if self.size > MAX_SWEEP_POINTS:
            raise ConfigError(f"a sweep of {len(self.angles)} angles x {len(self.h0s)} thicknesses = {self.size} points "
                              f"is more than {MAX_SWEEP_POINTS}; split it into several sweeps")
        if not isinstance(self.case.friction, HystereticFriction):
            raise ConfigError(
                f"a sweep needs the hysteretic friction law (its exact phase diagram is the reference); "
                f"got {type(self.case.friction).__name__}"
            )

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.angles), len(self.h0s))

    @property
    def size(self) -> int:
        return len(self.angles) * len(self.h0s)

    def indices(self) -> list[tuple[int, int]]:
        """Every point as (angle index, h0 index), angle-major."""
        return [(i, j) for i in range(len(self.angles)) for j in range(len(self.h0s))]

    def case_at(self, i: int, j: int) -> FailureCase:
        """The case of point (i, j): the template at ζ = angles[i], h0 = h0s[j]."""
        return replace(self.case, zeta=self.angles[i], h0=self.h0s[j])

    def canonical(self) -> dict[str, Any]:
        """A JSON-ready description of everything that decides the results (floats as exact reprs)."""
        template = canonical(self.case)  # the template's own zeta and h0 are replaced at every point
        template["fields"].pop("zeta")
        template["fields"].pop("h0")
        return {
            "record_schema": RECORD_SCHEMA,
            "angles_rad": [repr(a) for a in self.angles],
            "h0_m": [repr(h) for h in self.h0s],
            "case": template,
        }

    def digest(self) -> str:
        """SHA-256 (first 16 hex digits) of :meth:`canonical`: equal digests mean equal results."""
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def attributes(self) -> dict[str, float | int | str]:
        """Every parameter of the sweep, flattened for netCDF attributes (SI; angles also in degrees)."""
        attrs = {k: v for k, v in self.case.attributes().items() if k not in ("angle_deg", "h0_m")}
        attrs.update(
            sweep_digest=self.digest(), sweep_points=self.size,
            sweep_angle_min_deg=display_degrees(self.angles[0]), sweep_angle_max_deg=display_degrees(self.angles[-1]),
            sweep_angles=len(self.angles), sweep_h0_min_m=self.h0s[0], sweep_h0_max_m=self.h0s[-1],
            sweep_h0s=len(self.h0s), output_interval_s=self.case.output_interval,
            diagnostic_interval_s=self.case.diagnostic_interval,
        )
        return attrs


def _check_axis(values: tuple[float, ...], name: str, ok, valid: str, show, unit: str) -> None:
    if not values:
        raise ConfigError(f"the {name} axis of the sweep has no points; give at least one")
    if len(values) > MAX_AXIS_POINTS:
        raise ConfigError(f"the {name} axis of the sweep has {len(values)} points, more than {MAX_AXIS_POINTS}")
    for v in values:
        if not (math.isfinite(v) and ok(v)):
            raise ConfigError(f"{name} {show(v):.6g} {unit} lies outside the valid range {valid}")
    if any(b <= a for a, b in zip(values, values[1:])):
        raise ConfigError(f"the {name} values of the sweep must be strictly increasing")


# ---------------------------------------------------------------------------- canonical form
def canonical(obj: Any) -> Any:
    """A JSON-ready, exact, order-stable form of a (nested) frozen dataclass.

    Dataclasses become ``{"type": name, "fields": {...}}`` (so a different friction law class or a new
    field changes the form), enums their value, floats ``repr`` (exact round trip).
    """
    if is_dataclass(obj) and not isinstance(obj, type):
        return {"type": type(obj).__qualname__,
                "fields": {f.name: canonical(getattr(obj, f.name)) for f in fields(obj)}}
    if isinstance(obj, enum.Enum):
        return canonical(obj.value)
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return repr(float(obj))
    if isinstance(obj, (tuple, list)):
        return [canonical(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): canonical(v) for k, v in sorted(obj.items())}
    raise TypeError(f"cannot describe {type(obj).__name__} {obj!r} in a sweep digest")


# ---------------------------------------------------------------------------- ranges at the edge
_RANGE_HELP = "write START:STOP:N (N points from START to STOP, both included) or one value"


def _split_range(text: str, option: str) -> tuple[str, str, int] | tuple[str]:
    parts = [p.strip() for p in str(text).split(":")]
    if len(parts) == 1 and parts[0]:
        return (parts[0],)
    if len(parts) != 3 or not all(parts):
        raise ConfigError(f"{option} {text!r} is not a range; {_RANGE_HELP}")
    try:
        n = int(parts[2])
    except ValueError:
        raise ConfigError(f"{option} {text!r}: the number of points {parts[2]!r} is not an integer; {_RANGE_HELP}") from None
    return parts[0], parts[1], n


def _linspace(start: float, stop: float, n: int, text: str, option: str, show: str) -> tuple[float, ...]:
    if n < 1:
        raise ConfigError(f"{option} {text!r} has {n} points; a sweep axis needs at least 1")
    if n > MAX_AXIS_POINTS:
        raise ConfigError(f"{option} {text!r} has {n} points; an axis takes at most {MAX_AXIS_POINTS}")
    if n == 1:
        if start != stop:
            raise ConfigError(f"{option} {text!r}: one point needs START = STOP (or give a single value)")
        return (start,)
    if not stop > start:
        raise ConfigError(f"{option} {text!r}: STOP {show} must be greater than START (ranges run upwards)")
    return tuple(float(v) for v in np.linspace(start, stop, n))


def parse_angle_range(text: str, *, option: str = "--angles") -> tuple[float, ...]:
    """``"24:30:13"`` (degrees) or ``"27.5"`` → angles in radians, each in (0, 90) deg."""
    parts = _split_range(text, option)
    try:
        values = [float(p) for p in parts[:2]]
    except ValueError:
        raise ConfigError(f"{option} {text!r}: angles are numbers in degrees, e.g. 24:30:13") from None
    for v in values:
        if not (math.isfinite(v) and 0.0 < v < 90.0):
            raise ConfigError(f"{option} {text!r}: angle {v!r} deg must lie in (0, 90) deg")
    if len(parts) == 1:
        degrees: tuple[float, ...] = (values[0],)
    else:
        degrees = _linspace(values[0], values[1], parts[2], text, option, f"{values[1]!r} deg")
    return tuple(math.radians(d) for d in degrees)


def _thickness(text: str, whole: str, option: str) -> float:
    """One thickness of a range, by the one rule for thicknesses (a bare number means mm)."""
    try:
        return parse_quantity(text, "thickness", name=f"{option} thickness")
    except RetrogressiveError as exc:
        raise ConfigError(f"{option} {whole!r}: {exc}") from None


def parse_thickness_range(text: str, *, option: str = "--h0") -> tuple[float, ...]:
    """``"0.4mm:1.6mm:13"``, ``"0.4 mm:1.6 mm:13"`` or ``"1mm"`` → thicknesses in metres (a bare number means mm,
    the one rule for thicknesses of :mod:`retrogressive.contract.units`)."""
    parts = _split_range(text, option)
    values = [_thickness(p, text, option) for p in parts[:2]]
    if len(parts) == 1:
        return (values[0],)
    return _linspace(values[0], values[1], parts[2], text, option, f"{parts[1]!r}")


# ---------------------------------------------------------------------------- SWEEP.toml
SWEEP_KEYS = ("angles_deg", "h0")


def load_sweep_config(path: str | os.PathLike) -> tuple[FailureCase, dict[str, Any]]:
    """Read SWEEP.toml: the ``simulate`` sections (docs/reference/configuration.md) plus a ``[sweep]`` table.

    ``[sweep]`` holds ``angles_deg = "24:30:13"`` (or a list of degrees) and ``h0 = "0.4mm:1.6mm:13"``
    (or a list of thicknesses with units).  Returns the case template and the parsed axes
    ``{"angles": ..., "h0s": ...}`` (only those given).
    """
    from ..io.config import parse_config, read_config_data

    source = os.fspath(path)
    data = read_config_data(path, what="sweep config")
    table = data.pop("sweep", {})
    if not isinstance(table, dict):
        raise ConfigError(f"{source}: [sweep] must be a table")
    unknown = sorted(set(table) - set(SWEEP_KEYS))
    if unknown:
        raise ConfigError(f"{source}: unknown key sweep.{unknown[0]}; valid keys are {', '.join(SWEEP_KEYS)}")
    axes: dict[str, tuple[float, ...]] = {}
    if "angles_deg" in table:
        axes["angles"] = _axis_from_toml(table["angles_deg"], f"{source}: sweep.angles_deg", parse_angle_range)
    if "h0" in table:
        axes["h0s"] = _axis_from_toml(table["h0"], f"{source}: sweep.h0", parse_thickness_range)
    return parse_config(data, source=source), axes


def _axis_from_toml(value: Any, option: str, parse) -> tuple[float, ...]:
    if isinstance(value, str):
        return parse(value, option=option)
    if isinstance(value, (int, float)) and not isinstance(value, bool):  # one value, as "27.5" and [27.5] are
        return parse(str(value), option=option)
    if isinstance(value, list) and len(value) > MAX_AXIS_POINTS:
        raise ConfigError(f"{option}: a list of {len(value)} values, more than {MAX_AXIS_POINTS} (as for ranges)")
    if isinstance(value, list) and value:
        out: list[float] = []
        for item in value:
            if isinstance(item, bool) or not isinstance(item, (str, int, float)):
                raise ConfigError(f"{option}: entry {item!r} is not a value")
            out.extend(parse(str(item), option=option))
        return tuple(out)
    raise ConfigError(f"{option} = {value!r}: {_RANGE_HELP}, or a non-empty list of values")

