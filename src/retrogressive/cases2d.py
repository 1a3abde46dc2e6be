"""The point-initiated failure in 2-D (Daerr & Douady 1999): a static layer on a plane, perturbed at
one point, simulated, measured.  The 2-D counterpart of :mod:`retrogressive.cases`.

:func:`run_point_case` builds the initial state, runs :func:`~retrogressive.solver2d.simulate2d`
with the centreline tracker (and, given ``out``, the snapshot stream to netCDF), then measures the
upslope front, the footprint and its opening angle, and the outcome.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import __version__
from .analysis.diagnostics import WaveSpeedFit, measure_wave_speed
from .analysis.footprint import CentrelineTracker, OpeningAngle, arrest_at_rest, classify_2d, opening_angle
from .analysis.outcome import short_run_note
from .errors import ArgumentTypeError, ConfigError
from .exact.prediction import ExactPrediction, predict_outcome
from .friction import glass_ballotini_2019
from .friction.base import FrictionLaw
from .friction.custom import describe_law
from .ranges import DRY_FRACTION_OF_H0, MAX_LENGTH, MAX_THICKNESS, require_range
from .resources import require_memory
from .solver import Boundary, ProgressBar, SolverOptions
from .solver2d import (
    SIDES, Grid2D, Perturbation2D, Perturbation2DKind, Problem2D, SimulationResult2D, default_options_2d,
    initial_layer_2d, simulate2d,
)
from .solver2d.stepper import BYTES_PER_CELL_SOLVER_2D
from .solver.problem import numerics_summary
from .units import require_count, require_real
from .sources import Release, Source, check_bed
from .analysis.avalanche import AvalancheTracker, ReleaseOutcome, classify_release
from .analysis.deposit import (
    Deposit, DepositionFrontTracker, deposit_front_speed, deposit_summary, deposit_window, source_outcome, REST_SPEED,
)


@dataclass(frozen=True, kw_only=True)
class PointFailureCase:
    """A 2-D failure simulation (SI units).  The defaults: a point-initiated retrogressive failure of the
    glass ballotini layer of fig. 7 (ζ = 27.5°, h0 = 1 mm) on a 60 mm × 30 mm plane at Δx = Δy = 0.25 mm."""

    zeta: float = math.radians(27.5)
    h0: float = 1.0e-3
    """Static layer thickness (m); ignored when ``initial_thickness`` is given."""
    friction: FrictionLaw = field(default_factory=glass_ballotini_2019)
    length: float = 0.06
    """Plane length downslope (m), x in [0, length]; x = 0 is the upslope side."""
    width: float = 0.03
    """Plane width across the slope (m), y in [−width/2, width/2]."""
    cells_x: int = 240
    cells_y: int = 120
    t_end: float = 0.35
    perturbation: Perturbation2D = field(default_factory=lambda: Perturbation2D(kind="point", x=0.04, radius=2e-3))
    layer_x: tuple[float, float] | None = None
    """Downslope extent of the layer (m); default the whole plane."""
    layer_y: tuple[float, float] | None = None
    initial_thickness: np.ndarray | None = None
    """A thickness field of one's own on [y, x] (m), e.g. from :func:`retrogressive.io.fields.read_thickness_field`."""
    boundaries: dict[str, Boundary] = field(default_factory=lambda: {
        "x_min": Boundary.CLOSED, "x_max": Boundary.OUTFLOW, "y_min": Boundary.CLOSED, "y_max": Boundary.CLOSED})
    output_interval: float = 0.01
    """Seconds between snapshots of h, u, v written to the output file."""
    diagnostic_interval: float = 1e-3
    """Seconds between samples of the centreline front and the footprint."""
    options: SolverOptions = field(default_factory=default_options_2d)
    source: Source | None = None
    """A source of constant volume flux on the upslope side over a gate (issue 24); it makes x_min an inflow
    side over the gate (a wall beside it) and replaces ``boundaries['x_min']``."""
    bed: str = "layer"
    """'layer' (h0, today's case), 'hstop' (h0 = h_stop(ζ), checked), 'bare' (nothing; h0 = 0) or 'flow' (the
    source's steady flow over the gate's rows, the whole length; h0 = 0)."""
    release: Release | None = None
    """A finite volume placed at rest on the bed at t = 0 (issue 24, Edwards et al. 2021): a cap or a box.  It is
    the run's disturbance (``perturbation`` must be 'none') and the run's outcome is the avalanche's
    (:func:`retrogressive.analysis.avalanche.classify_release`); bed 'layer', 'hstop' or 'bare'."""

    def __post_init__(self) -> None:
        for name in ("zeta", "h0", "length", "width", "t_end", "output_interval", "diagnostic_interval"):
            require_real(getattr(self, name), name=f"PointFailureCase {name}")
        for name in ("cells_x", "cells_y"):
            object.__setattr__(self, name, require_count(getattr(self, name), name=f"PointFailureCase {name}",
                                                         minimum=4))
        for name, kind in (("friction", FrictionLaw), ("perturbation", Perturbation2D), ("options", SolverOptions)):
            if not isinstance(getattr(self, name), kind):
                raise ArgumentTypeError(f"PointFailureCase {name} = {getattr(self, name)!r} must be a {kind.__name__}")
        if not (math.isfinite(self.zeta) and 0.0 < self.zeta < math.pi / 2):
            raise ConfigError(f"slope angle zeta = {math.degrees(self.zeta)!r} deg must lie in (0, 90) deg")
        if self.source is not None and not isinstance(self.source, Source):
            raise ArgumentTypeError(f"PointFailureCase source = {self.source!r} must be a Source or None")
        if self.release is not None:
            if not isinstance(self.release, Release):
                raise ArgumentTypeError(f"PointFailureCase release = {self.release!r} must be a Release or None")
            if self.release.dims != 2:
                raise ConfigError("a 2-D case needs a 2-D release (dims=2, a volume in m3)")
            if self.source is not None:
                raise ConfigError("a run has either a release (--release) or a source (--source-flux), not both")
            if self.perturbation.kind is not Perturbation2DKind.NONE:
                raise ConfigError(f"a release is the run's disturbance: the perturbation must be 'none', not "
                                  f"{self.perturbation.kind.value!r} (--perturbation none)")
        check_bed(self.bed, h0=self.h0, source=self.source, friction=self.friction, zeta=self.zeta,
                  release=self.release)
        for name in ("length", "width"):
            require_range(getattr(self, name), name=name, low=0.0, high=MAX_LENGTH, unit="m")
        for name in ("t_end", "output_interval", "diagnostic_interval"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{name} = {value!r} s must be a finite number > 0")
        if self.h0 > 0 and self.options.dry_thickness > DRY_FRACTION_OF_H0 * self.h0:
            raise ConfigError(f"h0 = {self.h0:g} m is too thin for the dry threshold dry_thickness = "
                              f"{self.options.dry_thickness!r} m: it must be at most {DRY_FRACTION_OF_H0:g} h0 "
                              f"(= {DRY_FRACTION_OF_H0 * self.h0:g} m), so h0 >= "
                              f"{self.options.dry_thickness / DRY_FRACTION_OF_H0:g} m; a layer thinner than dry_thickness counts "
                              f"as dry and never moves (give a thicker h0 or a smaller [numerics] dry_thickness_m)")
        sides = {s: Boundary.parse(self.boundaries.get(s, Boundary.CLOSED), where=f"{s} boundary") for s in SIDES}
        unknown = set(self.boundaries) - set(SIDES)
        if unknown:
            raise ConfigError(f"unknown side(s) {', '.join(sorted(unknown))}; valid sides are {', '.join(SIDES)}")
        object.__setattr__(self, "boundaries", sides)
        if self.initial_thickness is not None:
            try:
                h = np.asarray(self.initial_thickness, dtype=float)
            except (TypeError, ValueError):
                raise ArgumentTypeError("PointFailureCase initial_thickness must be an array of thicknesses (m), not "
                                        f"{type(self.initial_thickness).__name__}") from None
            if h.size and not (np.all(np.isfinite(h)) and h.min() >= 0 and h.max() <= MAX_THICKNESS):
                bad = float(h[~(np.isfinite(h) & (h >= 0) & (h <= MAX_THICKNESS))][0])
                raise ConfigError(f"initial thickness field contains {bad!r} m; every thickness must lie in "
                                  f"[0, {MAX_THICKNESS:g}] m")
            if h.shape != (self.cells_y, self.cells_x):
                raise ConfigError(f"initial thickness field has shape {h.shape}; the grid has (cells_y, cells_x) = "
                                  f"({self.cells_y}, {self.cells_x})")
        require_memory(BYTES_PER_CELL_SOLVER_2D * self.cells_x * self.cells_y,
                       what=f"a {self.cells_x} x {self.cells_y} grid")

    def __hash__(self) -> int:
        return hash((self.zeta, self.h0, self.length, self.width, self.cells_x, self.cells_y, self.t_end))

    @property
    def grid(self) -> Grid2D:
        return Grid2D.rectangle(length=self.length, width=self.width, cells_x=self.cells_x, cells_y=self.cells_y)

    @property
    def source_inflow(self):
        """The x_min :class:`~retrogressive.solver2d.InflowState2D` of the source (None without one)."""
        return None if self.source is None else self.source.inflow_2d(self.friction, self.zeta, self.grid)

    @property
    def problem(self) -> Problem2D:
        b = self.boundaries
        if self.source is not None:
            return Problem2D(grid=self.grid, zeta=self.zeta, friction=self.friction,
                             g=getattr(self.friction, "g", 9.81), x_min=Boundary.INFLOW, x_max=b["x_max"],
                             y_min=b["y_min"], y_max=b["y_max"], inflow={"x_min": self.source_inflow})
        return Problem2D(grid=self.grid, zeta=self.zeta, friction=self.friction, g=getattr(self.friction, "g", 9.81),
                         x_min=b["x_min"], x_max=b["x_max"], y_min=b["y_min"], y_max=b["y_max"])

    @property
    def perturbation_x(self) -> float:
        p = self.perturbation
        if p.x is not None:
            return p.x
        lo, hi = self.layer_x if self.layer_x is not None else (0.0, self.length)
        return 0.5 * (lo + hi)

    def layer_thickness(self) -> np.ndarray:
        """The static layer on [y, x] (m) before any release is placed on it (zero on a bare bed)."""
        if self.bed in ("bare", "flow"):
            return np.zeros(self.grid.shape)
        if self.initial_thickness is not None:
            return np.array(self.initial_thickness, dtype=float)
        return initial_layer_2d(self.grid, h0=self.h0, layer_x=self.layer_x, layer_y=self.layer_y,
                                perturbation=Perturbation2D(kind="none"))[0]

    def initial_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.release is not None:  # the layer with the release on it, at rest or at its speed (issue 24)
            add = self.release.thickness_2d(self.grid)
            return self.layer_thickness() + add, self.release.velocity(add), np.zeros_like(add)
        if self.bed in ("bare", "flow"):
            h = np.zeros(self.grid.shape)
            u = np.zeros(self.grid.shape)
            if self.bed == "flow":  # the source's steady flow over its gate's rows, the whole length
                inflow = self.source_inflow
                first, end = self.problem.gate_cells("x_min")
                h[first:end] = inflow.h
                u[first:end] = inflow.u
            return h, u, np.zeros_like(h)
        if self.initial_thickness is not None:  # a field of one's own, with the perturbation applied to it
            from .solver2d.initial import perturb_2d

            return perturb_2d(self.grid, self.initial_thickness, self.perturbation, x_default=self.perturbation_x)
        return initial_layer_2d(self.grid, h0=self.h0, layer_x=self.layer_x, layer_y=self.layer_y,
                                perturbation=self.perturbation)

    def with_changes(self, **changes) -> "PointFailureCase":
        return replace(self, **changes)

    def attributes(self) -> dict[str, float | int | str]:
        """Every parameter, flattened for netCDF attributes."""
        p = self.perturbation
        o = self.options
        attrs = {
            "angle_deg": math.degrees(self.zeta), "h0_m": self.h0, "length_m": self.length, "width_m": self.width,
            "cells_x": self.cells_x, "cells_y": self.cells_y, "dx_m": self.grid.dx, "dy_m": self.grid.dy,
            "t_end_s": self.t_end, "perturbation": p.kind.value, "perturbation_x_m": self.perturbation_x,
            "perturbation_y_m": p.y, "perturbation_radius_m": p.radius, "perturbation_speed_m_s": p.speed,
            "layer_x_m": "whole plane" if self.layer_x is None else f"{self.layer_x[0]:g} {self.layer_x[1]:g}",
            "layer_y_m": "whole plane" if self.layer_y is None else f"{self.layer_y[0]:g} {self.layer_y[1]:g}",
            "initial_thickness": "uniform layer" if self.initial_thickness is None else "user-supplied field",
            "scheme": o.description + "; dimension by dimension in 2-D", **numerics_summary(o, o.backend),
            "step_rule": o.step_rule, "dry_thickness_m": o.dry_thickness, "release_scale": o.release_scale,
            "g_m_s2": self.problem.g, "output_interval_s": self.output_interval,
            "diagnostic_interval_s": self.diagnostic_interval,
        }
        for side, kind in self.boundaries.items():
            attrs[f"boundary_{side}"] = kind.value
        if self.source is not None:  # issue 24; absent without a source, so older files are unchanged
            inflow = self.source_inflow
            attrs.update(bed=self.bed, boundary_x_min="inflow over the source gate, closed beside it",
                         source_flux_m3_s=self.source.flux, source_gate_from_m=inflow.start,
                         source_gate_to_m=inflow.end, source_gate_cells_width_m=self.source.effective_width(self.grid),
                         source_thickness_m=inflow.h, source_velocity_m_s=inflow.u,
                         source_cutoff_s=self.source.cutoff,
                         source_thickness_from="given" if self.source.thickness is not None else
                         "steady uniform flow of the flux per unit width, (3.6) and (3.9)")
        elif self.bed != "layer":
            attrs["bed"] = self.bed
        if self.release is not None:  # issue 24; absent without one
            attrs.update(self.release.attributes())
            attrs["bed"] = self.bed
        if o.limiter != "minmod":  # issue 22; absent with the default, so those files are unchanged
            attrs["limiter"] = o.limiter
            attrs.pop("limiter_theta")  # superbee has no theta
            attrs.pop("limiter_theta_reason")
        if o.viscous:  # issue 14; absent when off, so the inviscid files are unchanged
            from .solver.viscous import viscous_coefficient

            attrs["viscous_term"] = (("div(nu h^1.5 D), D = sym grad u (Baker, Barker & Gray 2016a), implicit after "
                                      "each step") if o.viscous_form == "symmetric" else
                                     ("div(nu h^1.5 (D + tr(D) I)/2), D = sym grad u (thin-film form, "
                                      "docs/explanation/channel.md), implicit after each step"))
            attrs["viscous_form"] = o.viscous_form
            attrs["viscous_nu_m1.5_s"] = viscous_coefficient(self.friction, self.zeta)
        attrs.update(describe_law(self.friction))
        return attrs


def load_point_case(path: str | os.PathLike) -> PointFailureCase:
    """A case from a TOML config (:mod:`retrogressive.io.config2d`), the defaults for what it leaves out."""
    from .io.config2d import load_config_2d

    return load_config_2d(path, PointFailureCase())


@dataclass(frozen=True)
class PointCaseResult:
    case: PointFailureCase
    result: SimulationResult2D
    track: CentrelineTracker
    wave: WaveSpeedFit
    angle: OpeningAngle
    outcome: str
    outcome_reason: str
    predicted: ExactPrediction | None
    output: Path | None = None
    deposit: Deposit | None = None
    """The deposit after a source's cut-off (issue 24); None without a source."""
    avalanche: ReleaseOutcome | None = None
    """The avalanche of a release (issue 24); None without one."""
    avalanche_track: AvalancheTracker | None = None

    def summary(self) -> dict:
        """The JSON summary of ``retrogressive simulate2d --json`` (SI units; None where a value does not exist)."""
        pred = self.predicted
        r = self.result
        return {
            "outcome": self.outcome, "outcome_reason": self.outcome_reason,
            "wave_speed": _finite(self.wave.speed), "wave_speed_reason": self.wave.reason or None,
            "opening_angle_deg": _finite(self.angle.angle_deg), "opening_angle_deg_reason": self.angle.reason or None,
            "mobilised_area": self.track.area[-1] if self.track.area else 0.0,
            "mass_error": r.mass_balance_error, "cells": self.case.cells_x * self.case.cells_y,
            "cells_x": self.case.cells_x, "cells_y": self.case.cells_y, "dx": self.case.grid.dx,
            "dy": self.case.grid.dy, "steps": r.steps, "wall_time": r.wall_time,
            "cell_updates_per_second": r.cell_updates_per_second, "t_end": r.t,
            "angle_deg": math.degrees(self.case.zeta), "h0": self.case.h0,
            "predicted_outcome_1d": pred.outcome if pred else None, "predicted_reason_1d": pred.reason if pred else None,
            "exact_wave_speed_1d": _finite(pred.wave_speed) if pred else None,
            "h0_min": _finite(pred.h0_min) if pred else None,
            "h_start": _unbounded(pred.h_start) if pred else None, "status": r.status,
            "viscous": self.case.options.viscous,
            "viscous_form": self.case.options.viscous_form if self.case.options.viscous else None,
            "viscous_form_reason": None if self.case.options.viscous else "inviscid run (no viscous term)",
            "output": str(self.output) if self.output is not None else None,
        } | numerics_summary(self.case.options, r.backend, two_d=True) | self._source_summary() | self._release_summary()

    def _release_summary(self) -> dict:
        """Keys of a run with a release (issue 24): the release, the avalanche's measures, the deposit (SI)."""
        case, av = self.case, self.avalanche
        if case.release is None or av is None:
            return {}
        rel = case.release
        grid = case.grid
        fin = _finite
        layer = case.layer_thickness()
        change = self.result.h - layer
        cap = rel.kind == "cap"
        out = {
            "bed": case.bed, "release": rel.kind, "release_volume": rel.volume,
            "release_volume_on_grid": float((case.initial_state()[0] - layer).sum()) * grid.dx * grid.dy,
            "release_x": rel.x, "release_y": rel.y, "release_peak_thickness": rel.peak_thickness(),
            "release_speed": rel.speed, "release_radius": rel.radius if cap else None, "release_length": None if cap else rel.length,
            "release_width": None if cap else rel.width,
            "avalanche_window": [fin(av.window[0]), fin(av.window[1])],
            "moving_volume_start": fin(av.volume_start), "moving_volume_end": fin(av.volume_end),
            "moving_volume_peak": fin(av.volume_peak), "moving_volume_ratio": fin(av.volume_ratio),
            "avalanche_front_speed": fin(av.front_speed), "avalanche_width_start": fin(av.width_start),
            "avalanche_width_end": fin(av.width_end), "avalanche_bodies_max": av.max_bodies,
            "avalanche_stopped_at": fin(av.stopped_at),
            "deposit_rise_max": max(0.0, float(change.max())), "deposit_erosion_max": max(0.0, float(-change.min())),
        }
        if cap:
            out["release_length_reason"] = out["release_width_reason"] = "a cap has a radius, not a length or width"
        else:
            out["release_radius_reason"] = "a box has a length and a width, not a radius"
        if out["avalanche_stopped_at"] is None:
            out["avalanche_stopped_at_reason"] = "the avalanche was still moving at the end of its window"
        for key in ("moving_volume_start", "moving_volume_ratio", "avalanche_front_speed", "avalanche_width_start"):
            if out[key] is None:
                out[f"{key}_reason"] = "too few samples in the late window" if av.outcome == "undetermined" else \
                    "the avalanche had stopped or not moved in the late window"
        for key in ("moving_volume_end", "moving_volume_peak", "avalanche_width_end"):
            if out[key] is None:
                out[f"{key}_reason"] = "no samples were taken"
        if case.h0 == 0.0:
            why = f"no static layer (bed {case.bed!r}): nothing for the exact theory of sec. 5 to predict"
            out.update({k: why for k in ("predicted_reason_1d", "predicted_outcome_1d_reason",
                                         "exact_wave_speed_1d_reason", "h0_min_reason", "h_start_reason")})
        return out

    def _source_summary(self) -> dict:
        """Keys of a run with a source (issue 24): the source, its gate, the bed, the deposit (SI)."""
        case, dep = self.case, self.deposit
        if case.source is None or dep is None:
            return {"bed": case.bed} if case.bed != "layer" else {}
        inflow = case.source_inflow
        return {
            "bed": case.bed, "source_flux": case.source.flux,
            "source_width": case.source.width if case.source.width is not None else case.width,
            "source_centre": case.source.centre, "source_gate": [inflow.start, inflow.end],
            "source_gate_cells_width": case.source.effective_width(case.grid),
            "source_flux_per_width": case.source.flux / case.source.effective_width(case.grid),
            "source_thickness": inflow.h, "source_velocity": inflow.u,
            "source_cutoff": case.source.cutoff,
            "source_volume": -self.result.mass_out[0],
        } | deposit_summary(dep, case.friction, case.zeta, bed=case.bed, no_layer=case.h0 == 0.0, no_layer_reasons=(
            "predicted_reason_1d", "predicted_outcome_1d_reason", "exact_wave_speed_1d_reason", "h0_min_reason",
            "h_start_reason"))


def _unbounded(value: float) -> float | None:
    """``value`` with +inf kept (an unbounded h_start below zeta3, written "inf" in JSON); NaN becomes None."""
    value = float(value)
    return None if math.isnan(value) else value


def _finite(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _centre_row(case: PointFailureCase) -> int:
    """The row through the perturbation (the lower of two equally near); with a source, through its gate's centre."""
    y = case.source.centre if case.source is not None else case.release.y if case.release is not None else \
        case.perturbation.y
    return int(np.argmin(np.abs(case.grid.y - y)))


def measure_deposit_2d(case: PointFailureCase, result: SimulationResult2D, track) -> Deposit:
    """The deposit of a 2-D source run: the mean final thickness over x in the window away from both ends
    (:func:`retrogressive.analysis.deposit.deposit_window`) and the middle half of the gate's cells across the
    slope; the front speed from ``track`` (a :class:`~retrogressive.analysis.deposit.DepositionFrontTracker` on the
    gate's centre row)."""
    grid = case.grid
    x_from, x_to = deposit_window(grid.x_min, grid.x_max)
    speed, front_reason = deposit_front_speed(track.times, track.front, cutoff=case.source.cutoff,
                                              x_from=x_from, x_to=x_to)
    if not case.source.shut:
        return Deposit(math.nan, "the source was never cut off", x_from, x_to, math.nan, math.nan,
                       "the source was never cut off")
    first, end = case.problem.gate_cells("x_min")
    quarter = (end - first) // 4
    rows = slice(first + quarter, max(end - quarter, first + quarter + 1))
    cols = (grid.x >= x_from) & (grid.x <= x_to)
    h, speed_field = result.h[rows][:, cols], np.hypot(result.u, result.v)[rows][:, cols]
    if h.size == 0:
        return Deposit(math.nan, "the window holds no cell", x_from, x_to, math.nan, speed, front_reason)
    if np.any(speed_field > REST_SPEED):
        return Deposit(math.nan, f"the flow had not come to rest in the window by the end of the run (max speed "
                       f"{speed_field.max():.3g} m/s); run longer", x_from, x_to, math.nan, speed, front_reason)
    if np.any(h <= case.options.dry_thickness):
        return Deposit(math.nan, "part of the window is bare: no deposit there", x_from, x_to, math.nan, speed,
                       front_reason)
    mean = float(h.mean())
    return Deposit(mean, "", x_from, x_to, float((h.max() - h.min()) / mean), speed, front_reason)


def min_climb_2d(case: PointFailureCase) -> float:
    """The climb (m) that counts as retrogression, and the margin kept from the upslope wall: 2 mm or 10 cells."""
    return max(2e-3, 10 * case.grid.dx)


def run_point_case(case: PointFailureCase = PointFailureCase(), *, out: str | os.PathLike | None = None,
                   partial: str | os.PathLike | None = None, progress: bool | None = False,
                   extra_callbacks=(), background_writes: bool = False) -> PointCaseResult:
    """Simulate ``case``; measure its upslope front, footprint, opening angle and outcome.

    With ``out`` the snapshots stream to a temporary file that is renamed onto ``out`` when the run
    and its diagnostics are complete.  If the run blows up or is interrupted, the last good state is
    kept and, with ``partial``, the file so far is completed there; then the exception propagates.
    ``background_writes``: the snapshots are written by a thread of their own while the run steps
    (:class:`~.io.stream.FieldStream`); only where no other thread uses netCDF during the run.
    """
    if not isinstance(case, PointFailureCase):
        raise ArgumentTypeError(f"run_point_case case = {case!r} must be a PointFailureCase, not {type(case).__name__}")
    for name, value in (("out", out), ("partial", partial)):
        if value is not None and not isinstance(value, (str, os.PathLike)):
            raise ArgumentTypeError(f"run_point_case {name} = {value!r} must be a path (str or os.PathLike) or None, "
                                    f"not {type(value).__name__}")
    if progress not in (None, True, False):
        raise ArgumentTypeError(f"run_point_case progress = {progress!r} must be True, False or None (automatic)")
    if not isinstance(background_writes, bool):
        raise ArgumentTypeError(f"run_point_case background_writes = {background_writes!r} must be True or False")
    h, u, v = case.initial_state()
    grid = case.grid
    row = _centre_row(case)
    track = CentrelineTracker(interval=case.diagnostic_interval, row=row)
    callbacks = [track, *extra_callbacks]
    deposition = None
    avalanche = None
    if case.release is not None:
        avalanche = AvalancheTracker(interval=case.diagnostic_interval)
        callbacks.append(avalanche)
    if case.source is not None:
        deposition = DepositionFrontTracker(interval=case.diagnostic_interval, row=row)
        callbacks.append(deposition)
    stream = None
    if out is not None:
        from .io.stream import FieldStream

        stream = FieldStream(out, x=grid.x, y=grid.y, interval=case.output_interval,
                             x_attrs={"long_name": "downslope distance from the upslope side (cell centre)", "units": "m"},
                             y_attrs={"long_name": "cross-slope distance from the centreline (cell centre)", "units": "m"},
                             background=background_writes)
        callbacks.insert(0, stream)
    if progress is not False:
        callbacks.append(ProgressBar(case.t_end, enabled=progress, desc="simulate2d"))
    try:
        result = simulate2d(case.problem, h_init=h, u_init=u, v_init=v, t_end=case.t_end, options=case.options,
                            callbacks=callbacks)
        analysed = _analyse(case, result, track, deposition, avalanche)
    except BaseException as exc:  # a blow-up, or Ctrl-C during the run or its analysis
        if stream is not None:
            if partial is not None and stream.times and not isinstance(exc, OSError):
                status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "blew_up"
                stream.complete(partial, attrs=_file_attrs(case, status) | {"outcome": "incomplete"},
                                variables=_track_variables(track))
                exc.partial_output = Path(partial)  # type: ignore[attr-defined]
            else:
                stream.discard()
        raise
    if stream is not None:
        from .io.cf import flag_attributes

        summary = analysed.summary()
        # limiter_theta is the case's attribute (attributes(): absent with superbee, which has none), not the summary's
        attrs = _file_attrs(case, result.status) | {
            k: v for k, v in summary.items() if k not in ("output", "cells_x", "cells_y", "dx", "dy", "angle_deg", "h0",
                                                          "limiter_theta", "limiter_theta_reason")}
        variables = _track_variables(track) | _avalanche_variables(case, result, avalanche) | {
            "mobilised": (("y", "x"), result.moved,  # stored as int8 (FieldStream): flag_values of that type
                          flag_attributes(np.int8, ("never_moved", "moved"),
                                          "cells that have moved (the mobilised footprint)"))}
        target = stream.complete(out, attrs=attrs, variables=variables)
        analysed = replace(analysed, output=target)
    return analysed


def _analyse(case: PointFailureCase, result: SimulationResult2D, track: CentrelineTracker,
             deposition=None, avalanche=None) -> PointCaseResult:
    grid = case.grid
    if case.release is not None:  # issue 24: the avalanche of a finite release
        snap = avalanche.snapshot()
        av = classify_release(snap["times"], snap["moving_volume"], snap["front"], snap["width"], snap["bodies"],
                              x_end=grid.x_max, length=grid.x_max - grid.x_min)
        no_wave = "a release run: its outcome is the avalanche's (outcome), not a failure front's"
        # the centreline's upslope front, as for a point failure: a release can start a retrogressive failure
        wave = measure_wave_speed(track.times, track.front, x_wall=grid.x_min, wall_margin=min_climb_2d(case),
                                  min_climb=min_climb_2d(case))
        angle = OpeningAngle(math.nan, math.nan, math.nan, 0, math.nan, no_wave)
        predicted = predict_outcome(case.friction, case.zeta, case.h0, free_edge=True) if case.h0 > 0 else None
        return PointCaseResult(case=case, result=result, track=track, wave=wave, angle=angle, outcome=av.outcome,
                               outcome_reason=av.reason, predicted=predicted, avalanche=av, avalanche_track=avalanche)
    climb = min_climb_2d(case)
    wave = measure_wave_speed(track.times, track.front, x_wall=grid.x_min, wall_margin=climb, min_climb=climb)
    wave = arrest_at_rest(wave, track, min_climb=climb)  # a front that stopped, by a physical rest speed
    p = case.perturbation
    disc_area = math.pi * p.radius**2 if p.kind in (Perturbation2DKind.POINT, Perturbation2DKind.TAP) else 0.0
    if p.kind is Perturbation2DKind.LINE:
        disc_area = case.width * 2 * grid.dx
    angle = OpeningAngle(math.nan, math.nan, math.nan, 0, math.nan, "a source run: no point failure") if (
        case.h0 == 0.0) else opening_angle(result.moved, grid.x, grid.y, x_apex=case.perturbation_x, y_centre=grid.y[track.row],
                          radius=max(p.radius, grid.dx)) if p.kind is not Perturbation2DKind.LINE else OpeningAngle(
        math.nan, math.nan, math.nan, 0, math.nan, "a line perturbation has no triangle")
    moving = bool(np.any((result.u != 0) | (result.v != 0)))
    h_start = None
    if hasattr(case.friction, "h_start"):
        try:
            h_start = float(case.friction.h_start(case.zeta))
        except Exception:  # outside the law's start-angle range: no static layer limit to compare with
            h_start = None
    if case.h0 == 0.0:  # no layer to fail (a source on a bare bed or its own flow): see below
        deposit = measure_deposit_2d(case, result, deposition)
        outcome, reason = source_outcome(deposit)
        return PointCaseResult(case=case, result=result, track=track, wave=wave, angle=angle, outcome=outcome,
                               outcome_reason=reason, predicted=None, deposit=deposit)
    outcome, reason = classify_2d(wave, track, moving_at_end=moving, x_wall=grid.x_min, h0=case.h0,
                                  g_cos=case.problem.g_cos, min_climb=climb, disc_area=disc_area,
                                  cell_area=grid.dx * grid.dy, h_start=h_start,
                                  downslope_edge=case.perturbation_x + p.radius if disc_area and
                                  p.kind is not Perturbation2DKind.LINE else None)
    reason += short_run_note(track.times)
    deposit = measure_deposit_2d(case, result, deposition) if case.source is not None else None
    predicted = predict_outcome(case.friction, case.zeta, case.h0, free_edge=p.kind is not Perturbation2DKind.NONE)
    return PointCaseResult(case=case, result=result, track=track, wave=wave, angle=angle, outcome=outcome,
                           outcome_reason=reason, predicted=predicted, deposit=deposit)


def _file_attrs(case: PointFailureCase, status: str) -> dict:
    return {"title": "point-initiated failure of a static granular layer on an inclined plane (2-D)",
            "Conventions": "CF-1.11", "source": f"retrogressive {__version__}", "model": "Russell et al. (2019) JFM "
            "869, 2-D form; Daerr & Douady (1999) point-initiated failures", "status": status, **case.attributes()}


def _avalanche_variables(case: PointFailureCase, result: SimulationResult2D, avalanche) -> dict:
    """The release run's time series (on ``t_release``) and its layer and deposit fields (issue 24)."""
    if avalanche is None:
        return {}
    snap = avalanche.snapshot()
    dims = ("t_release",)
    layer = case.layer_thickness()
    return {
        "t_release": (dims, snap["times"], {"long_name": "time of the avalanche samples", "units": "s"}),
        "moving_volume": (dims, snap["moving_volume"], {
            "long_name": "grain volume of the cells moving faster than 1e-9 m/s (the avalanche)", "units": "m3"}),
        "avalanche_front_x": (dims, snap["front"], {
            "long_name": "x of the most downslope moving cell (avalanche front)", "units": "m"}),
        "avalanche_rear_x": (dims, snap["rear"], {
            "long_name": "x of the most upslope moving cell (avalanche rear)", "units": "m"}),
        "avalanche_width": (dims, snap["width"], {
            "long_name": "cross-slope extent of the moving cells", "units": "m"}),
        "avalanche_bodies": (dims, snap["bodies"].astype(np.int32), {
            "long_name": "number of separate moving regions each holding at least 10 % of the moving volume",
            "units": "1"}),
        "layer_thickness": (("y", "x"), layer, {
            "long_name": "static layer before the release was placed on it", "units": "m"}),
        "deposit_change": (("y", "x"), result.h - layer, {
            "long_name": "final thickness minus the initial layer (deposit > 0, erosion < 0)", "units": "m"}),
    }


def _track_variables(track: CentrelineTracker) -> dict:
    dims = ("t_diag",)
    snap = track.snapshot()  # one common length, whenever a Ctrl-C came
    return {
        "t_diag": (dims, snap["times"], {"long_name": "time of the diagnostic samples", "units": "s"}),
        "front_position": (dims, snap["front"], {
            "long_name": "x of the most upslope moving cell on the centreline (upslope front)", "units": "m"}),
        "mobilised_area": (dims, snap["area"], {"long_name": "area of the mobilised footprint", "units": "m2"}),
        "footprint_upslope_x": (dims, snap["upslope_extent"], {
            "long_name": "x of the most upslope mobilised cell", "units": "m"}),
        "footprint_downslope_x": (dims, snap["downslope_extent"], {
            "long_name": "x of the most downslope mobilised cell", "units": "m"}),
        "footprint_half_width": (dims, snap["half_width"], {
            "long_name": "largest distance of a mobilised cell from the centreline", "units": "m"}),
        "volume": (dims, snap["mass"], {"long_name": "grain volume, integral of h dx dy", "units": "m3"}),
        "steps": (dims, snap["steps"].astype(np.int64), {"long_name": "time steps taken", "units": "1"}),
    }
