"""Diagnostics of a 2-D, point-initiated failure: the mobilised footprint, the centreline front, the
opening angle of the downslope triangle, and the outcome.

* The **footprint** is the set of cells that have ever carried momentum at the end of a step
  (the kernels keep it, ``Simulation2D.moved``).
* The **upslope front** is, along the centreline row through the perturbation, the most upslope
  cell that moves now (as in 1-D, :func:`retrogressive.solver.callbacks.failure_front`); its
  speed is fitted by the 1-D :func:`~.diagnostics.measure_wave_speed`.
* The **half-width** of the footprint at each x downslope of the perturbation is the largest
  distance from the centreline of a mobilised cell (plus half a cell); a straight-line fit of it
  against x gives the **opening angle** of the triangle, 2 atan(d half-width / dx).
* The **outcome** uses the 1-D vocabulary (:mod:`.outcome`): ``spontaneous`` when h0 >= h_start(ζ);
  else the centreline front as in 1-D (``retrogressive``, ``unsteady``), and ``downslope`` when
  the front does not climb but the footprint grew beyond :data:`DOWNSLOPE_AREA_FACTOR` times the
  perturbed disc and reached downslope beyond the disc; ``static`` when it did not (a hole whose
  upslope rim fails, climbs a few mm and stops, sending nothing downslope, is ``static``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..solver.callbacks import Recorder
from .deposit import REST_SPEED
from .diagnostics import WaveSpeedFit
from .outcome import classify_run

DOWNSLOPE_AREA_FACTOR = 4.0
"""A footprint larger than this multiple of the perturbed disc's area (plus a ring of cells) is an avalanche."""


@dataclass
class CentrelineTracker(Recorder):
    """Callback: every ``interval`` s the centreline front, the footprint area and extent, the volume."""

    interval: float | None
    row: int
    """Index of the centreline row (through the perturbation)."""
    times: list[float] = field(default_factory=list)
    front: list[float] = field(default_factory=list)
    """x (m) of the most upslope moving cell of the row; NaN when none moves."""
    area: list[float] = field(default_factory=list)
    """Mobilised area (m²)."""
    upslope_extent: list[float] = field(default_factory=list)
    """x (m) of the most upslope mobilised cell anywhere; NaN before any moved."""
    downslope_extent: list[float] = field(default_factory=list)
    half_width: list[float] = field(default_factory=list)
    """Largest distance (m) from the centreline of a mobilised cell, plus half a cell."""
    mass: list[float] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    front_fast: list[float] = field(default_factory=list)
    """x (m) of the most upslope cell of the row whose speed exceeds :data:`~.deposit.REST_SPEED`; NaN when the
    whole row is at rest.  Unlike ``front`` (momentum exactly non-zero), it does not count the momentum that a
    stopped cell keeps while it halves each step for ~1000 steps: the row is at rest here within a few tens of
    steps of the physical stop, whatever the grid (see :func:`centreline_rest`)."""
    _extent: tuple | None = field(default=None, init=False, repr=False, compare=False)
    """(mobilised cell count, upslope x, downslope x, half-width) of the footprint last measured."""

    def _take(self, sim) -> None:
        grid = sim.problem.grid
        x, y = grid.x, grid.y
        eps = sim.options.dry_thickness
        j = self.row
        h, mx, my = sim.h[j], sim.mx[j], sim.my[j]
        wet = h > eps
        moving = ((mx != 0.0) | (my != 0.0)) & wet
        speed = np.hypot(mx, my) / np.where(wet, h, 1.0)
        fast = wet & (speed > REST_SPEED)
        moved = sim.moved
        count = int(np.count_nonzero(moved))
        if self._extent is None or self._extent[0] != count:
            # the footprint only grows (a cell that has moved stays marked), so an unchanged count is an
            # unchanged footprint: its extent is measured again only when a cell joins it
            columns = np.flatnonzero(moved.any(axis=0))
            rows = np.flatnonzero(moved.any(axis=1))
            self._extent = (count, float(x[columns[0]]) if columns.size else math.nan,
                            float(x[columns[-1]]) if columns.size else math.nan,
                            float(np.max(np.abs(y[rows] - y[j])) + 0.5 * grid.dy) if rows.size else 0.0)
        _, upslope, downslope, half_width = self._extent
        first_moving, first_fast = int(moving.argmax()), int(fast.argmax())  # the first True; 0 when none
        # every value first, then the appends together: a Ctrl-C can then leave the lists at most one
        # sample apart, and snapshot() cuts them to a common length
        sample = (float(sim.t), float(x[first_moving]) if moving[first_moving] else math.nan,
                  float(count) * grid.dx * grid.dy, upslope, downslope, half_width,
                  float(sim.mass), int(sim.steps), float(x[first_fast]) if fast[first_fast] else math.nan)
        for series, value in zip(self._series(), sample):
            series.append(value)

    def _series(self) -> tuple[list, ...]:
        return (self.times, self.front, self.area, self.upslope_extent, self.downslope_extent, self.half_width,
                self.mass, self.steps, self.front_fast)

    def snapshot(self) -> dict[str, np.ndarray]:
        """The samples as arrays of one common length (a sample cut short by Ctrl-C is dropped)."""
        n = min(len(series) for series in self._series())
        names = ("times", "front", "area", "upslope_extent", "downslope_extent", "half_width", "mass", "steps",
                 "front_fast")
        return {name: np.array(series[:n]) for name, series in zip(names, self._series())}


def half_width_profile(moved: np.ndarray, x: np.ndarray, y: np.ndarray, y_centre: float) -> np.ndarray:
    """Half-width (m) of the footprint at each column: the largest |y − y_centre| of a mobilised cell plus
    half a cell; NaN where no cell of the column moved."""
    dy = float(y[1] - y[0]) if y.size > 1 else 0.0
    distance = np.abs(y - y_centre)[:, None] * np.ones((1, x.size))
    widest = np.where(moved, distance, -1.0).max(axis=0)
    return np.where(widest >= 0.0, widest + 0.5 * dy, np.nan)


@dataclass(frozen=True)
class OpeningAngle:
    """Straight-line fit half-width = a + (x − x_apex) tan(α/2) over the columns [x_from, x_to]."""

    angle_deg: float
    """Full opening angle α (degrees); NaN when no triangle could be fitted (see ``reason``)."""
    x_from: float
    x_to: float
    columns: int
    residual_rms: float
    """RMS distance (m) of the half-widths from the line."""
    reason: str = ""

    @property
    def found(self) -> bool:
        return math.isfinite(self.angle_deg)


def opening_angle(moved: np.ndarray, x: np.ndarray, y: np.ndarray, *, x_apex: float, y_centre: float,
                  radius: float, min_columns: int = 8) -> OpeningAngle:
    """The opening angle of the downslope footprint, from its half-width against downslope distance.

    Columns from 2 radii downslope of the apex (clear of the hole) to 2 radii short of the footprint's
    downslope tip are fitted, except those where the footprint has reached a side wall.
    """
    nan = math.nan
    half = half_width_profile(moved, x, y, y_centre)
    dy = float(y[1] - y[0]) if y.size > 1 else 0.0
    wall = min(y_centre - y[0], y[-1] - y_centre)  # distance from the centreline to the outer cell centres
    reached = np.isfinite(half)
    if not reached.any():
        return OpeningAngle(nan, nan, nan, 0, nan, "nothing moved")
    tip = float(x[np.flatnonzero(reached)[-1]])
    use = reached & (x >= x_apex + 2 * radius) & (x <= tip - 2 * radius) & (half < wall - 0.5 * dy)
    if use.sum() < min_columns:
        why = ("the footprint reaches the side walls" if np.any(reached & (half >= wall - 0.5 * dy))
               else "the footprint does not extend far enough downslope of the perturbation")
        return OpeningAngle(nan, nan, nan, int(use.sum()), nan, f"{why} ({int(use.sum())} columns to fit, "
                            f"need {min_columns})")
    xs, hs = x[use], half[use]
    slope, intercept = np.polyfit(xs - x_apex, hs, 1)
    resid = hs - (intercept + slope * (xs - x_apex))
    if slope <= 0:
        return OpeningAngle(nan, float(xs[0]), float(xs[-1]), int(use.sum()), float(np.sqrt(np.mean(resid**2))),
                            f"the footprint does not widen downslope (d half-width/dx = {slope:.3g})")
    return OpeningAngle(float(2 * math.degrees(math.atan(slope))), float(xs[0]), float(xs[-1]), int(use.sum()),
                        float(np.sqrt(np.mean(resid**2))))


@dataclass(frozen=True)
class CentrelineRest:
    """When the centreline row through the perturbation came to rest (every speed <= :data:`~.deposit.REST_SPEED`)
    for good, and where and when its fast front (``CentrelineTracker.front_fast``) had stopped climbing."""

    t_rest: float
    """Time (s) of the first sample after which no cell of the row moves faster than REST_SPEED."""
    x_stop: float
    """Most upslope x (m) the fast front reached."""
    t_stop: float
    """Time (s) at which it first got there: the stopping time of the climb."""


def centreline_rest(track: CentrelineTracker) -> CentrelineRest | None:
    """The centreline's coming to rest (see :class:`CentrelineRest`); None when its row still moves at the last
    sample, or never moved, or the track has no ``front_fast`` series (a track built by hand)."""
    if not track.front_fast or len(track.front_fast) != len(track.times):
        return None
    t = np.asarray(track.times, dtype=float)
    x = np.asarray(track.front_fast, dtype=float)
    valid = np.flatnonzero(np.isfinite(x))
    if valid.size == 0 or valid[-1] == x.size - 1:
        return None
    k = int(np.nanargmin(x))  # the first sample at the most upslope position
    return CentrelineRest(t_rest=float(t[valid[-1] + 1]), x_stop=float(x[k]), t_stop=float(t[k]))


def arrest_at_rest(wave: WaveSpeedFit, track: CentrelineTracker, *, min_climb: float) -> WaveSpeedFit:
    """``wave`` marked ``arrested`` when its front climbed at least ``min_climb`` (m), short of the upslope wall, and
    the centreline row then came to rest before the end of the run (:func:`centreline_rest`); else ``wave``.

    The 1-D fit's own arrest test (no new upslope-most position during the last quarter of the track) reads a
    track that lasts while any momentum on the row is non-zero, and a stopped cell's momentum halves each step for
    ~1000 steps before it underflows: the time the track runs on after the stop is ~1000 Δt, so whether the test
    sees a quarter of the track after the stop depended on the grid (at 25.5° it did at Δx >= 0.125 mm and not at
    0.0625 mm, which was then ``unsteady``).  The row at rest by a physical speed is the same fact on every grid.
    A front that stopped is arrested whether or not a steady window was found before it stopped (as in the 1-D
    fit, whose arrest test comes before the steady one)."""
    if wave.front_reached_boundary or wave.arrested or not (math.isfinite(wave.climb) and wave.climb >= min_climb):
        return wave
    rest = centreline_rest(track)
    if rest is None:
        return wave
    return WaveSpeedFit.unavailable(
        f"the failure front climbed {wave.climb * 1e3:.3g} mm and stopped at x = {rest.x_stop * 1e3:.4g} mm "
        f"(t = {rest.t_stop:.3g} s); the centreline was at rest (every speed <= {REST_SPEED:g} m/s) from "
        f"t = {rest.t_rest:.3g} s", arrested=True, climb=wave.climb, front_reached_boundary=False,
        t_boundary=wave.t_boundary)


def classify_2d(wave: WaveSpeedFit, track: CentrelineTracker, *, moving_at_end: bool, x_wall: float, h0: float,
                g_cos: float, min_climb: float, disc_area: float, cell_area: float,
                h_start: float | None, downslope_edge: float | None = None) -> tuple[str, str]:
    """The outcome of a point-initiated run and a one-line reason (see the module docstring).

    ``downslope_edge`` (m): the x of the perturbed disc's downslope edge; given it, a run counts as
    ``downslope`` only if its footprint reached more than ``min_climb`` beyond it (a failure that climbed
    a little, stopped and sent nothing downslope is ``static``: the disturbance died out)."""
    if h_start is not None and math.isfinite(h_start) and h0 >= h_start:
        return "spontaneous", f"h0 = {h0 * 1e3:.4g} mm >= h_start = {h_start * 1e3:.4g} mm: the layer cannot stay at rest"
    outcome, reason = classify_run(wave, front_times=track.times, front_positions=track.front,
                                   moving_at_end=moving_at_end, x_wall=x_wall, h0=h0, g_cos=g_cos, min_climb=min_climb)
    if outcome in ("retrogressive", "unsteady", "spontaneous"):
        return outcome, reason
    area = track.area[-1] if track.area else 0.0
    threshold = DOWNSLOPE_AREA_FACTOR * disc_area + 20 * cell_area
    reach = track.downslope_extent[-1] if track.downslope_extent else math.nan
    if downslope_edge is not None and area > threshold and not (reach > downslope_edge + min_climb):
        run_out = max(reach - downslope_edge, 0.0) if math.isfinite(reach) else 0.0
        return "static", (f"the disturbance died out: {area * 1e6:.4g} mm^2 mobilised, but nothing ran downslope of "
                          f"the perturbation (run-out {run_out * 1e3:.3g} mm, at most {min_climb * 1e3:.3g} mm) and the "
                          f"centreline front did not climb steadily")
    if area > threshold:
        climbed = wave.arrested and math.isfinite(wave.climb) and wave.climb > 0
        front = (f"the centreline front climbed {wave.climb * 1e3:.3g} mm and stopped" if climbed
                 else "the centreline front did not climb")
        return "downslope", (f"an avalanche ran downslope over {area * 1e6:.4g} mm^2 (over {threshold * 1e6:.3g} mm^2) "
                             f"but {front}")
    return "static", (f"the disturbance died out: {area * 1e6:.3g} mm^2 mobilised (at most {threshold * 1e6:.3g} mm^2 "
                      f"counts as the perturbation itself)")


def upslope_outline(moved: np.ndarray, x: np.ndarray) -> np.ndarray:
    """x (m) of the most upslope mobilised cell centre of each row of ``moved`` [y, x]; NaN where none moved.

    The footprint only grows, so for a climbing front this outline is the front's present shape."""
    any_moved = moved.any(axis=1)
    first = np.argmax(moved, axis=1)
    return np.where(any_moved, x[first], np.nan)


@dataclass(frozen=True)
class FrontShape:
    """Shape of the upslope front: x_up(y) − x_tip ≈ (y − y_tip)² / (2R) fitted over |y − y_tip| ≤ ``fit_half_width``."""

    x_tip: float
    """x (m) of the most upslope point of the outline."""
    y_tip: float
    """y (m) of the tip: the mean y of the rows reaching x_tip."""
    radius: float
    """Radius of curvature R (m) of the fitted parabola at the tip; +inf for a flat front, NaN when not fitted."""
    half_width: float
    """Half-width (m) of the front: half the extent in y of the rows whose outline lies within ``depth`` of x_tip."""
    depth: float
    fit_half_width: float
    rows: int
    residual_rms: float
    reason: str = ""


def front_shape(moved: np.ndarray, x: np.ndarray, y: np.ndarray, *, depth: float, min_rows: int = 5) -> FrontShape:
    """The tip, half-width and tip curvature of the footprint's upslope outline (see :class:`FrontShape`).

    The front is the rows whose outline lies within ``depth`` (m) of the tip; the parabola is fitted over
    the inner half of that width.  A circle arc of radius b has R = b; a flat front R ≫ its half-width.
    """
    nan = math.nan
    outline = upslope_outline(moved, x)
    reached = np.isfinite(outline)
    if not reached.any():
        return FrontShape(nan, nan, nan, nan, depth, nan, 0, nan, "nothing moved")
    x_tip = float(np.nanmin(outline))
    y_tip = float(np.mean(y[reached & (outline <= x_tip)]))
    front = reached & (outline <= x_tip + depth)
    half = 0.5 * float(y[front].max() - y[front].min() + (y[1] - y[0] if y.size > 1 else 0.0))
    fit_half = 0.5 * half
    use = front & (np.abs(y - y_tip) <= fit_half)
    if use.sum() < min_rows:
        return FrontShape(x_tip, y_tip, nan, half, depth, fit_half, int(use.sum()), nan,
                          f"only {int(use.sum())} rows across the front's inner half (need {min_rows})")
    s = (y[use] - y_tip) ** 2
    d = outline[use] - x_tip
    a = float(np.sum(s * d) / np.sum(s * s)) if np.any(s > 0) else 0.0  # least squares d = a s through the tip
    resid = d - a * s
    radius = 1.0 / (2.0 * a) if a > 0 else math.inf
    return FrontShape(x_tip, y_tip, radius, half, depth, fit_half, int(use.sum()), float(np.sqrt(np.mean(resid**2))))
