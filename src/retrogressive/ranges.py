"""The documented physical range of every input, checked where the value enters (constructors, config, CLI).

Values outside these ranges are refused with a one-line error naming the value and the range
(docs/reference/configuration.md lists the same table).  The ranges are generous: they exclude only what
is not a granular layer on a laboratory- to field-scale chute, or what the scheme cannot resolve.

=====================  ==========================  =======================================================
quantity               range (SI)                  why
=====================  ==========================  =======================================================
layer thickness h0     (0, 1] m                    a shallow layer; the model is depth-averaged
chute length           (0, 1000] m
speed (tap, inflow)    |u| <= 10 m/s               100 times sqrt(g h) of a 1 cm layer
bump amplitude         |a| <= 1 m
dry threshold eps      (0, 1e-5] m, and <= h0/100  eps >= h0 makes the whole layer "dry": nothing moves
gravity g              (0, 100] m/s^2              Moon 1.62, Earth 9.81
=====================  ==========================  =======================================================
"""

from __future__ import annotations

import math

from .errors import ConfigError

MAX_THICKNESS = 1.0
"""Largest layer thickness (m)."""
MAX_LENGTH = 1000.0
"""Longest chute (m)."""
MAX_SPEED = 10.0
"""Largest |velocity| of a tap or an inflow (m/s)."""
LAW_SAMPLE_THICKNESS = (1e-5, 0.1)
"""Thicknesses (m) on which a law of one's own is sampled: the material loader's sign check of mu and mu_start, and
the prediction's test that every flow is braked."""
LAW_SAMPLE_FROUDE = (0.0, 5.0)
"""Froude numbers on which a law of one's own is sampled (with :data:`LAW_SAMPLE_THICKNESS`)."""
MAX_BUMP = 1.0
"""Largest |bump amplitude| (m)."""
MAX_DRY_THICKNESS = 1e-5
"""Largest thin-layer threshold eps (m)."""
DRY_FRACTION_OF_H0 = 0.01
"""eps may be at most this fraction of the layer thickness h0."""
MAX_GRAVITY = 100.0
"""Largest gravitational acceleration (m/s^2)."""


def require_range(value: float, *, name: str, low: float, high: float, unit: str,
                  low_open: bool = True, high_open: bool = False) -> float:
    """``value`` if it is finite and inside the interval, else a ConfigError naming value and range."""
    value = float(value)
    above = value > low if low_open else value >= low
    below = value < high if high_open else value <= high
    if not (math.isfinite(value) and above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ConfigError(f"{name} = {value!r} {unit} lies outside the physical range {interval} {unit}")
    return value


def require_speed(value: float, *, name: str) -> float:
    """A velocity (m/s) with |value| <= MAX_SPEED."""
    return require_range(value, name=name, low=-MAX_SPEED, high=MAX_SPEED, unit="m/s", low_open=False)


MIN_CELL_SIZE = 1e-6
"""Smallest grid spacing (m): 1 µm, far below a grain; finer cells only make the time step collapse."""


def require_cell_size(dx: float, *, name: str) -> float:
    """A grid spacing of at least MIN_CELL_SIZE (m)."""
    if not (math.isfinite(dx) and dx >= MIN_CELL_SIZE):
        raise ConfigError(f"{name} = {dx!r} m is below the smallest cell size {MIN_CELL_SIZE:g} m "
                          f"(1 um, far below a grain); use fewer cells or a longer domain")
    return dx


def require_step_budget(t_end: float, *, dx: float, h_max: float, g_cos: float, cfl: float, max_steps: int,
                        name: str = "t_end") -> None:
    """Refuse, before any work, a run that cannot reach ``t_end`` within the step budget ``max_steps``.

    The time step is at most ``cfl dx / c`` with ``c >= sqrt(g cos(zeta) h_max)`` the gravity-wave
    speed of the initial state, so at least ``t_end c / (cfl dx)`` steps are needed.  This is a
    lower bound: a run it lets through may still need more.
    """
    if not (h_max > 0 and dx > 0 and cfl > 0):
        return
    speed = math.sqrt(max(g_cos, 0.0) * h_max)
    needed = t_end * speed / (cfl * dx)
    if needed > max_steps:
        most = max_steps * cfl * dx / speed if speed > 0 else math.inf
        raise ConfigError(f"{name} = {t_end!r} s needs at least {needed:.3g} time steps, more than the step budget "
                          f"max_steps = {max_steps}; give t_end <= {most:.3g} s on this grid")
