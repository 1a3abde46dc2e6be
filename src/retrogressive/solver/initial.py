"""Initial states: a static layer on part of the chute, and the perturbations that trigger failure."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..errors import ConfigError
from ..ranges import MAX_BUMP, MAX_LENGTH, require_range, require_speed
from ..units import require_real
from .problem import Grid


class PerturbationKind(Enum):
    NONE = "none"
    """Nothing: a layer below h_start never moves by itself."""
    RULER = "ruler"
    """Grains removed downslope of ``position`` (the ruler of §4)."""
    TAP = "tap"
    """A small downslope velocity kick ``amplitude`` (m/s) over ``width`` centred at ``position``."""
    BUMP = "bump"
    """A smooth thickness bump of height ``amplitude`` (m) over ``width`` centred at ``position``."""

    @classmethod
    def parse(cls, value: "str | PerturbationKind") -> "PerturbationKind":
        if isinstance(value, PerturbationKind):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            raise ConfigError(
                f"perturbation {value!r} is not known; valid kinds are {', '.join(k.value for k in cls)}"
            ) from None


@dataclass(frozen=True, kw_only=True)
class Perturbation:
    """A perturbation of the initial layer.  Lengths in m, ``amplitude`` in m/s (tap) or m (bump)."""

    kind: PerturbationKind = PerturbationKind.NONE
    position: float | None = None
    """Centre (tap, bump) or cut (ruler) position (m); default: the middle of the layer."""
    width: float = 2e-3
    amplitude: float | None = None
    """Default 0.05 m/s for a tap, 0.1 h0 for a bump."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", PerturbationKind.parse(self.kind))
        require_real(self.width, name="perturbation width", unit="m")
        if not (self.width > 0 and math.isfinite(self.width)):
            raise ConfigError(f"perturbation width = {self.width!r} m must be > 0")
        require_range(self.width, name="perturbation width", low=0.0, high=MAX_LENGTH, unit="m")
        if self.position is not None:
            require_real(self.position, name="perturbation position", unit="m")
            if not math.isfinite(self.position):
                raise ConfigError(f"perturbation position = {self.position!r} m must be finite")
        if self.amplitude is not None:
            require_real(self.amplitude, name="perturbation amplitude")
            if not math.isfinite(self.amplitude):
                raise ConfigError(f"perturbation amplitude = {self.amplitude!r} must be finite")
            if self.kind is PerturbationKind.TAP:
                require_speed(self.amplitude, name="tap amplitude")
            elif self.kind is PerturbationKind.BUMP:
                require_range(self.amplitude, name="bump amplitude", low=-MAX_BUMP, high=MAX_BUMP, unit="m",
                              low_open=False)


def initial_layer(
    grid: Grid, *, h0: float, layer_end: float, perturbation: Perturbation = Perturbation()
) -> tuple[np.ndarray, np.ndarray]:
    """A uniform static layer h0 (m) for x < layer_end, an empty chute beyond, then the perturbation.

    Returns cell averages ``(h, u)`` (m, m/s).
    """
    if not (math.isfinite(h0) and h0 > 0):
        raise ConfigError(f"h0 = {h0!r} m must be a finite thickness > 0")
    if not (grid.x_min < layer_end <= grid.x_max):
        raise ConfigError(
            f"layer_end = {layer_end!r} m must lie in ({grid.x_min}, {grid.x_max}] m (the chute)"
        )
    edges = grid.edges
    # Exact cell averages of the step (the layer end need not fall on an edge).
    covered = np.clip((layer_end - edges[:-1]) / grid.dx, 0.0, 1.0)
    h = h0 * covered
    u = np.zeros_like(h)
    p = perturbation
    x = grid.centres
    position = p.position if p.position is not None else grid.x_min + 0.5 * (layer_end - grid.x_min)
    if p.kind is not PerturbationKind.NONE and not (grid.x_min <= position <= grid.x_max):
        raise ConfigError(f"perturbation position = {position!r} m lies outside the chute [{grid.x_min}, {grid.x_max}] m")
    if p.kind is PerturbationKind.RULER:
        h = np.where(x > position, 0.0, h)
    elif p.kind is PerturbationKind.TAP:
        amplitude = 0.05 if p.amplitude is None else p.amplitude
        u = np.where((np.abs(x - position) <= 0.5 * p.width) & (h > 0), amplitude, 0.0)
    elif p.kind is PerturbationKind.BUMP:
        amplitude = 0.1 * h0 if p.amplitude is None else p.amplitude
        s = np.clip((x - position) / p.width, -0.5, 0.5)
        h = np.maximum(h + amplitude * np.cos(math.pi * s) ** 2, 0.0)
    return h, u
