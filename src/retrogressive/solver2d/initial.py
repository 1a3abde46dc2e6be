"""2-D initial states: a static layer on the plane, and the perturbations that start a failure.

* ``point`` — grains removed from a disc of radius r, as a probe pushed into the layer and
  lifted out would do (Daerr & Douady 1999 started their avalanches by touching the layer at
  one point).  The rim of the hole is a steep free surface: on a layer near its stability
  limit the upslope rim fails into the hole, and that failure may spread.
* ``tap`` — the grains of a disc of radius r given a small downslope velocity (m/s), an impulse
  with no change of thickness: a gentler probe, whose energy can die out by friction.
* ``line`` — the 1-D case across the full width: grains removed downslope of x = position
  (the ruler of §4; with the layer's downslope end this is the fig. 7 set-up).
* ``none`` — nothing: a layer below h_start never moves by itself.
* a thickness field of one's own, read from netCDF (:func:`retrogressive.io.fields.read_thickness_field`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..errors import ConfigError
from ..ranges import MAX_LENGTH, require_range, require_speed
from ..units import require_real
from .problem import Grid2D


class Perturbation2DKind(Enum):
    NONE = "none"
    POINT = "point"
    TAP = "tap"
    LINE = "line"

    @classmethod
    def parse(cls, value: "str | Perturbation2DKind") -> "Perturbation2DKind":
        if isinstance(value, Perturbation2DKind):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            raise ConfigError(f"perturbation {value!r} is not known; valid kinds are "
                              f"{', '.join(k.value for k in cls)}") from None


@dataclass(frozen=True, kw_only=True)
class Perturbation2D:
    """A perturbation of the initial layer (lengths in m, ``speed`` in m/s)."""

    kind: Perturbation2DKind = Perturbation2DKind.POINT
    x: float | None = None
    """Downslope position (m) of the disc centre or of the line; default the middle of the layer."""
    y: float = 0.0
    """Cross-slope position (m) of the disc centre (default the centreline)."""
    radius: float = 2e-3
    """Disc radius (m) for ``point`` and ``tap``."""
    speed: float = 0.05
    """Downslope velocity (m/s) given to the disc by ``tap``."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", Perturbation2DKind.parse(self.kind))
        require_real(self.radius, name="perturbation radius", unit="m")
        require_range(self.radius, name="perturbation radius", low=0.0, high=MAX_LENGTH, unit="m")
        require_real(self.y, name="perturbation y", unit="m")
        if self.x is not None:
            require_real(self.x, name="perturbation x", unit="m")
            if not math.isfinite(self.x):
                raise ConfigError(f"perturbation x = {self.x!r} m must be finite")
        if not math.isfinite(self.y):
            raise ConfigError(f"perturbation y = {self.y!r} m must be finite")
        require_real(self.speed, name="tap speed", unit="m/s")
        require_speed(self.speed, name="tap speed")


def _covered_fraction(edges: np.ndarray, low: float, high: float) -> np.ndarray:
    """Fraction of each cell [edges[k], edges[k+1]] inside [low, high] (exact cell averages of a step)."""
    width = edges[1:] - edges[:-1]
    return np.clip((np.minimum(edges[1:], high) - np.maximum(edges[:-1], low)) / width, 0.0, 1.0)


def disc_fraction(grid: Grid2D, x0: float, y0: float, radius: float, samples: int = 8) -> np.ndarray:
    """Fraction of each cell inside the disc, by sampling each cell on a samples × samples sub-grid."""
    offsets = (np.arange(samples) + 0.5) / samples
    xs = grid.x_min + (np.arange(grid.cells_x)[:, None] + offsets[None, :]) * grid.dx  # (nx, s)
    ys = grid.y_min + (np.arange(grid.cells_y)[:, None] + offsets[None, :]) * grid.dy  # (ny, s)
    inside_x = (xs - x0) ** 2  # (nx, s)
    inside_y = (ys - y0) ** 2  # (ny, s)
    r2 = radius * radius
    # count over the sub-samples: (ny, s, 1, 1) + (1, 1, nx, s) <= r2, done row by row to bound memory
    fraction = np.zeros(grid.shape)
    for j in range(grid.cells_y):
        if np.min(inside_y[j]) > r2:
            continue
        fraction[j] = np.mean((inside_y[j][:, None, None] + inside_x[None, :, :]) <= r2, axis=(0, 2))
    return fraction


def initial_layer_2d(grid: Grid2D, *, h0: float, layer_x: tuple[float, float] | None = None,
                     layer_y: tuple[float, float] | None = None,
                     perturbation: Perturbation2D = Perturbation2D()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A uniform static layer h0 (m) over [layer_x] × [layer_y] (default the whole plane), then the perturbation.

    Returns cell averages ``(h, u, v)`` on [y, x] (m, m/s, m/s).
    """
    if not (isinstance(h0, (int, float)) and math.isfinite(h0) and h0 > 0):
        raise ConfigError(f"h0 = {h0!r} m must be a finite thickness > 0")
    lx = layer_x if layer_x is not None else (grid.x_min, grid.x_max)
    ly = layer_y if layer_y is not None else (grid.y_min, grid.y_max)
    for name, (lo, hi), (a, b) in (("layer_x", lx, (grid.x_min, grid.x_max)), ("layer_y", ly, (grid.y_min, grid.y_max))):
        if not (math.isfinite(lo) and math.isfinite(hi) and a <= lo < hi <= b):
            raise ConfigError(f"{name} = [{lo!r}, {hi!r}] m must be an interval inside the plane [{a!r}, {b!r}] m")
    x_edges = grid.x_min + np.arange(grid.cells_x + 1) * grid.dx
    y_edges = grid.y_min + np.arange(grid.cells_y + 1) * grid.dy
    fx = _covered_fraction(x_edges, *lx)
    fy = _covered_fraction(y_edges, *ly)
    h = h0 * fy[:, None] * fx[None, :]
    return perturb_2d(grid, h, perturbation, x_default=0.5 * (lx[0] + lx[1]))


def perturb_2d(grid: Grid2D, h: np.ndarray, perturbation: Perturbation2D, *,
               x_default: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apply ``perturbation`` to the static layer ``h`` (m, on [y, x]); return ``(h, u, v)``.

    ``x_default`` is the disc centre or line position when the perturbation has none.  A
    perturbation that removes every grain, or that does nothing (a disc or a line over bare
    ground, a tap of no grains), is a ConfigError: the run would otherwise report "static".
    """
    h = np.array(h, dtype=float)
    u = np.zeros_like(h)
    v = np.zeros_like(h)
    p = perturbation
    kind = p.kind
    x_p = p.x if p.x is not None else x_default
    x_edges = grid.x_min + np.arange(grid.cells_x + 1) * grid.dx
    before = float(h.sum())
    if kind is not Perturbation2DKind.NONE:
        if not (grid.x_min <= x_p <= grid.x_max and grid.y_min <= p.y <= grid.y_max):
            raise ConfigError(f"perturbation at (x, y) = ({x_p!r}, {p.y!r}) m lies outside the plane "
                              f"[{grid.x_min}, {grid.x_max}] x [{grid.y_min}, {grid.y_max}] m")
    if kind is Perturbation2DKind.POINT or kind is Perturbation2DKind.TAP:
        if p.radius < 0.5 * min(grid.dx, grid.dy):
            raise ConfigError(f"perturbation radius = {p.radius!r} m is under half a cell "
                              f"(dx = {grid.dx:.3g} m, dy = {grid.dy:.3g} m); the disc would not be resolved")
        disc = disc_fraction(grid, x_p, p.y, p.radius)
        if kind is Perturbation2DKind.POINT:
            h = h * (1.0 - disc)
        else:
            u = np.where((disc >= 0.5) & (h > 0), p.speed, 0.0)
    elif kind is Perturbation2DKind.LINE:
        h = h * _covered_fraction(x_edges, grid.x_min, x_p)[None, :]
    where = f"the {kind.value} perturbation at x = {x_p * 1e3:g} mm, y = {p.y * 1e3:g} mm"
    if kind is Perturbation2DKind.POINT or kind is Perturbation2DKind.TAP:
        where += f" (radius {p.radius * 1e3:g} mm)"
    if kind is not Perturbation2DKind.NONE and before > 0 and not float(h.sum()) > 0:
        raise ConfigError(f"{where} removes every grain of the layer; nothing is left to fail (use a smaller "
                          f"radius or another position)")
    if kind in (Perturbation2DKind.POINT, Perturbation2DKind.LINE) and not before - float(h.sum()) > 0:
        raise ConfigError(f"{where} removes no grains (there is no layer there), so it would do nothing; "
                          f"move it onto the layer")
    if kind is Perturbation2DKind.TAP and not np.any(u):
        if np.any((disc > 0) & (h > 0)):  # grains under the disc, but no cell half covered: the grid, not the place
            raise ConfigError(f"{where} covers no cell by half or more on this grid (dx = {grid.dx * 1e3:.3g} mm, "
                              f"dy = {grid.dy * 1e3:.3g} mm), so it would tap nothing; use a larger radius or more "
                              f"cells")
        raise ConfigError(f"{where} covers no grains, so it would do nothing; move it onto the layer")
    return h, u, v
