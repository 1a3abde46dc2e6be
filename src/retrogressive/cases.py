"""The retrogressive-failure case of §4: a static layer on an incline, perturbed, simulated, measured.

This module joins the pieces: it builds the initial state, runs :func:`~retrogressive.solver.simulate`
with recording callbacks, measures the wave, and assembles a self-describing xarray Dataset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from . import __version__
from .analysis.diagnostics import DownstreamState, WaveSpeedFit, downstream_state, measure_wave_speed
from .analysis.outcome import classify_run, short_run_note
from .exact.prediction import ExactPrediction, predict_outcome
from .analysis.velocity_profile import DEFAULT_LAMBDA
from .errors import ArgumentTypeError, ConfigError
from .ranges import DRY_FRACTION_OF_H0, MAX_LENGTH, require_range
from .resources import BYTES_PER_CELL_SOLVER, require_memory
from .units import require_count, require_real
from .friction import glass_ballotini_2019
from .plain_dataset import PlainDataset
from .friction.base import FrictionLaw
from .friction.custom import describe_law
from .solver import (
    Boundary, FrontTracker, Grid, InflowState, Perturbation, Problem, ProgressBar, SnapshotRecorder,
    SolverOptions, initial_layer, simulate,
)
from .solver.callbacks import failure_front
from .solver.problem import numerics_summary
from .solver.stepper import SimulationResult
from .sources import Release, Source, check_bed
from .analysis.deposit import Deposit, deposit_summary, deposition_front, measure_deposit, source_outcome

if TYPE_CHECKING:
    from .analysis.avalanche import ReleaseOutcome
    import xarray as xr


@dataclass(frozen=True, kw_only=True)
class FailureCase:
    """A retrogressive-failure simulation (SI units).  The defaults are the paper's fig. 7."""

    zeta: float = math.radians(27.5)
    """Slope angle (rad)."""
    h0: float = 1.0e-3
    """Thickness of the static layer (m)."""
    friction: FrictionLaw = field(default_factory=glass_ballotini_2019)
    length: float = 0.10
    """Chute length (m), from the closed upslope end x = 0."""
    layer_end: float = 0.06
    """Where the static layer ends (m); the chute is empty beyond.  ``= length`` fills the chute."""
    cells: int = 2000
    t_end: float = 0.6
    """Simulated time (s)."""
    perturbation: Perturbation = field(default_factory=Perturbation)
    left: Boundary = Boundary.CLOSED
    right: Boundary = Boundary.OUTFLOW
    inflow_left: InflowState | None = None
    output_interval: float = 0.01
    """Seconds between stored snapshots of h and ū."""
    diagnostic_interval: float = 5e-4
    """Seconds between samples of the front position, mass and outflow."""
    options: SolverOptions = field(default_factory=SolverOptions)
    velocity_lambda: float = DEFAULT_LAMBDA
    """λ of the velocity profile (4.1), for the surface velocity."""
    source: Source | None = None
    """A source of constant flux at the upslope end (issue 24); it replaces ``left``/``inflow_left``."""
    bed: str = "layer"
    """What lies on the plane at t = 0: 'layer' (h0 up to layer_end, today's case), 'hstop' (the same with
    h0 = h_stop(ζ), checked), 'bare' (nothing; h0 = 0) or 'flow' (the source's steady flow filling the
    chute; h0 = 0)."""
    release: Release | None = None
    """A finite volume per unit width placed at rest on the bed at t = 0 (issue 24; ``Release(dims=1)``): a box or
    a parabolic cap.  It is the run's disturbance (``perturbation`` must be 'none'); the outcome is the
    avalanche's (:func:`retrogressive.analysis.avalanche.classify_release`); bed 'layer', 'hstop' or 'bare'."""

    def __post_init__(self) -> None:
        for name in ("zeta", "h0", "length", "layer_end", "t_end", "output_interval", "diagnostic_interval",
                     "velocity_lambda"):
            require_real(getattr(self, name), name=f"FailureCase {name}")
        object.__setattr__(self, "cells", require_count(self.cells, name="FailureCase cells", minimum=4))
        for name, kind in (("friction", FrictionLaw), ("perturbation", Perturbation), ("options", SolverOptions),
                           ("left", Boundary), ("right", Boundary)):
            if not isinstance(getattr(self, name), kind):
                raise ArgumentTypeError(f"FailureCase {name} = {getattr(self, name)!r} must be a {kind.__name__}")
        if self.inflow_left is not None and not isinstance(self.inflow_left, InflowState):
            raise ArgumentTypeError(f"FailureCase inflow_left = {self.inflow_left!r} must be an InflowState or None")
        if not (math.isfinite(self.zeta) and 0.0 < self.zeta < math.pi / 2):
            raise ConfigError(f"slope angle zeta = {math.degrees(self.zeta)!r} deg must lie in (0, 90) deg")
        if self.source is not None and not isinstance(self.source, Source):
            raise ArgumentTypeError(f"FailureCase source = {self.source!r} must be a Source or None")
        if self.source is not None and self.left is not Boundary.CLOSED:
            raise ConfigError(f"a source feeds the upslope end itself; left boundary = {self.left.value!r} must be "
                              f"left closed (its default)")
        if self.release is not None:
            if not isinstance(self.release, Release):
                raise ArgumentTypeError(f"FailureCase release = {self.release!r} must be a Release or None")
            if self.release.dims != 1:
                raise ConfigError("a 1-D case needs a 1-D release (dims=1, a volume per unit width in m2)")
            if self.source is not None:
                raise ConfigError("a run has either a release (--release) or a source (--source-flux), not both")
            if self.perturbation.kind.value != "none":
                raise ConfigError(f"a release is the run's disturbance: the perturbation must be 'none', not "
                                  f"{self.perturbation.kind.value!r} (--perturbation none)")
        check_bed(self.bed, h0=self.h0, source=self.source, friction=self.friction, zeta=self.zeta,
                  release=self.release)
        for name in ("length", "t_end", "output_interval", "diagnostic_interval"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{name} = {value!r} must be a finite number > 0")
        require_range(self.length, name="length", low=0.0, high=MAX_LENGTH, unit="m")
        if not (0 < self.layer_end <= self.length):
            raise ConfigError(f"layer_end = {self.layer_end!r} m must lie in (0, length = {self.length!r} m]")
        if self.h0 > 0 and self.options.dry_thickness > DRY_FRACTION_OF_H0 * self.h0:
            raise ConfigError(f"h0 = {self.h0:g} m is too thin for the dry threshold dry_thickness = "
                              f"{self.options.dry_thickness!r} m: it must be at most {DRY_FRACTION_OF_H0:g} h0 "
                              f"(= {DRY_FRACTION_OF_H0 * self.h0:g} m), so h0 >= "
                              f"{self.options.dry_thickness / DRY_FRACTION_OF_H0:g} m; a layer thinner than dry_thickness counts "
                              f"as dry and never moves (give a thicker h0 or a smaller [numerics] dry_thickness_m)")
        # Memory: the stepper, the stored snapshots of h and u (twice while the Dataset is built), the time series.
        snapshots = self.t_end / self.output_interval + 2
        samples = self.t_end / self.diagnostic_interval + 2
        needed = self.cells * (BYTES_PER_CELL_SOLVER + 4 * 8 * snapshots) + 5 * 32 * samples
        require_memory(needed, what=f"this case ({self.cells} cells, {snapshots:.4g} snapshots, "
                                    f"{samples:.4g} diagnostic samples)")

    @property
    def grid(self) -> Grid:
        return Grid(x_min=0.0, x_max=self.length, cells=self.cells)

    @property
    def source_inflow(self) -> InflowState | None:
        """The inflow state of the source (None without one)."""
        return None if self.source is None else self.source.inflow_1d(self.friction, self.zeta)

    @property
    def problem(self) -> Problem:
        if self.source is not None:
            return Problem(grid=self.grid, zeta=self.zeta, friction=self.friction,
                           g=getattr(self.friction, "g", 9.81), left=Boundary.INFLOW, right=self.right,
                           inflow_left=self.source_inflow)
        return Problem(grid=self.grid, zeta=self.zeta, friction=self.friction, g=getattr(self.friction, "g", 9.81),
                       left=self.left, right=self.right, inflow_left=self.inflow_left)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(h, ū) at t = 0: the bed (a layer with its perturbation, or nothing), and a release on it."""
        if self.release is not None:  # the layer at rest, the release on it (at rest or at its speed)
            add = self.release.thickness_1d(self.grid.x_min + np.arange(self.cells + 1) * self.grid.dx)
            return self.layer_thickness() + add, self.release.velocity(add)
        if self.bed == "bare":
            return np.zeros(self.cells), np.zeros(self.cells)
        if self.bed == "flow":  # the source's steady flow filling the chute
            inflow = self.source_inflow
            return np.full(self.cells, inflow.h), np.full(self.cells, inflow.u)
        return initial_layer(self.grid, h0=self.h0, layer_end=self.layer_end, perturbation=self.perturbation)

    def layer_thickness(self) -> np.ndarray:
        """The static layer (m) before any release is placed on it (zero on a bare bed)."""
        if self.bed in ("bare", "flow"):
            return np.zeros(self.cells)
        return initial_layer(self.grid, h0=self.h0, layer_end=self.layer_end, perturbation=Perturbation())[0]

    def with_changes(self, **changes) -> "FailureCase":
        return replace(self, **changes)

    def attributes(self) -> dict[str, float | int | str]:
        """Every parameter, flattened for netCDF attributes."""
        attrs: dict[str, float | int | str] = {
            "angle_deg": math.degrees(self.zeta), "h0_m": self.h0, "length_m": self.length,
            "layer_end_m": self.layer_end, "cells": self.cells, "dx_m": self.grid.dx, "t_end_s": self.t_end,
            "boundary_left": self.left.value, "boundary_right": self.right.value,
            "perturbation": self.perturbation.kind.value,
            "perturbation_position_m": np.nan if self.perturbation.position is None else self.perturbation.position,
            "perturbation_width_m": self.perturbation.width,
            "perturbation_amplitude": np.nan if self.perturbation.amplitude is None else self.perturbation.amplitude,
            "velocity_profile_lambda": self.velocity_lambda,
            "scheme": self.options.description, **numerics_summary(self.options, self.options.backend),
            "dry_thickness_m": self.options.dry_thickness,
            "g_m_s2": self.problem.g,
        }
        if self.options.viscous:  # issue 14; absent when off, so the paper's files are unchanged
            attrs["viscous_term"] = "d/dx(nu h^1.5 du/dx), Gray & Edwards (2014), implicit after each step"
        if self.inflow_left is not None:
            attrs.update(inflow_h_m=self.inflow_left.h, inflow_u_m_s=self.inflow_left.u)
            if self.inflow_left.perturbed:  # absent for a constant inflow, so its files are unchanged
                attrs.update(inflow_amplitude=self.inflow_left.amplitude,
                             inflow_frequency_hz=self.inflow_left.frequency,
                             inflow_subharmonic=self.inflow_left.subharmonic)
        if self.source is not None:  # issue 24; absent without a source, so older files are unchanged
            inflow = self.source_inflow
            attrs.update(bed=self.bed, source_flux_m2_s=self.source.flux, source_thickness_m=inflow.h,
                         source_velocity_m_s=inflow.u, source_cutoff_s=self.source.cutoff,
                         source_thickness_from="given" if self.source.thickness is not None else
                         "steady uniform flow of the flux, (3.6) and (3.9)")
        elif self.bed != "layer":
            attrs["bed"] = self.bed
        if self.release is not None:  # issue 24; absent without one
            attrs.update(self.release.attributes())
            attrs["bed"] = self.bed
        for key, value in describe_law(self.friction).items():
            attrs[key] = value
        return attrs


@dataclass(frozen=True)
class CaseResult:
    case: FailureCase
    result: SimulationResult
    content: PlainDataset
    """The run's netCDF-ready data, without xarray (what ``retrogressive simulate`` writes)."""
    wave: WaveSpeedFit
    downstream: DownstreamState
    outcome: str = "static"
    """What the run did: one of :data:`~retrogressive.analysis.outcome.OUTCOMES`."""
    outcome_reason: str = ""
    predicted: ExactPrediction | None = None
    """What the exact theory (§5) predicts for this (ζ, h0)."""
    deposit: Deposit | None = None
    """The deposit after a source's cut-off (issue 24); None without a source."""
    avalanche: "ReleaseOutcome | None" = None
    """The avalanche of a release (issue 24); None without one."""

    @cached_property
    def dataset(self) -> "xr.Dataset":
        """h, ū on (t, x) with units, and every parameter in the attributes, as an ``xarray.Dataset``."""
        return self.content.to_xarray()

    def summary(self) -> dict[str, float | int | str | bool | None]:
        """The JSON summary of ``retrogressive simulate --json`` (SI units; ``None`` where a value does not exist)."""
        pred = self.predicted
        return {
            "angle_deg": math.degrees(self.case.zeta), "h0": self.case.h0, "cells": self.case.cells,
            "dx": self.case.grid.dx, "t_end": self.result.t, "steps": self.result.steps,
            "outcome": self.outcome, "outcome_reason": self.outcome_reason,
            "predicted_outcome": pred.outcome if pred else None, "predicted_reason": pred.reason if pred else None,
            "wave_speed": _finite(self.wave.speed), "wave_speed_reason": self.wave.reason or None,
            "exact_wave_speed": _finite(pred.wave_speed) if pred else None,
            "h0_min": _finite(pred.h0_min) if pred else None, "h_start": _unbounded(pred.h_start) if pred else None,
            "wave_speed_window": [self.wave.t_start, self.wave.t_end] if self.wave.found else None,
            "wave_speed_fit_residual": _finite(self.wave.residual_rms),
            "wave_speed_steadiness": _finite(self.wave.steadiness) if self.wave.found else None,
            "front_reached_boundary": self.wave.front_reached_boundary,
            "h_inf": _finite(self.downstream.h_inf), "u_inf": _finite(self.downstream.u_inf),
            "surface_speed": _finite(self.downstream.u_surface), "h_inf_reason": self.downstream.reason or None,
            "uniform_region": [self.downstream.x_from, self.downstream.x_to] if self.downstream.found else None,
            "exact_h_inf": _finite(pred.h_inf) if pred else None, "exact_u_inf": _finite(pred.u_inf) if pred else None,
            "mass_error": self.result.mass_balance_error, "wall_time": self.result.wall_time,
            "cell_updates_per_second": self.result.cell_updates_per_second, "status": self.result.status,
        } | numerics_summary(self.case.options, self.result.backend) | self._source_summary() | self._release_summary()

    def _release_summary(self) -> dict:
        """Keys of a 1-D run with a release (issue 24): the release, the avalanche's measures, the deposit (SI)."""
        case, av = self.case, self.avalanche
        if case.release is None or av is None:
            return {}
        rel, dx = case.release, case.grid.dx
        layer = case.layer_thickness()
        change = self.result.h - layer
        cap = rel.kind == "cap"
        out = {
            "bed": case.bed, "release": rel.kind, "release_volume_per_width": rel.volume,
            "release_volume_per_width_on_grid": float((case.initial_state()[0] - layer).sum()) * dx,
            "release_x": rel.x, "release_peak_thickness": rel.peak_thickness(), "release_speed": rel.speed,
            "release_radius": rel.radius if cap else None, "release_length": None if cap else rel.length,
            "avalanche_window": [_finite(av.window[0]), _finite(av.window[1])],
            "moving_volume_per_width_start": _finite(av.volume_start),
            "moving_volume_per_width_end": _finite(av.volume_end),
            "moving_volume_per_width_peak": _finite(av.volume_peak), "moving_volume_ratio": _finite(av.volume_ratio),
            "avalanche_front_speed": _finite(av.front_speed), "avalanche_bodies_max": av.max_bodies,
            "avalanche_stopped_at": _finite(av.stopped_at),
            "deposit_rise_max": max(0.0, float(change.max())), "deposit_erosion_max": max(0.0, float(-change.min())),
        }
        out["release_length_reason" if cap else "release_radius_reason"] = (
            "a cap has a radius, not a length" if cap else "a box has a length, not a radius")
        if out["avalanche_stopped_at"] is None:
            out["avalanche_stopped_at_reason"] = "the avalanche was still moving at the end of its window"
        for key in ("moving_volume_per_width_start", "moving_volume_ratio", "avalanche_front_speed"):
            if out[key] is None:
                out[f"{key}_reason"] = "too few samples in the late window" if av.outcome == "undetermined" else \
                    "the avalanche had stopped or not moved in the late window"
        for key in ("moving_volume_per_width_end", "moving_volume_per_width_peak"):
            if out[key] is None:
                out[f"{key}_reason"] = "no samples were taken"
        return out

    def _source_summary(self) -> dict[str, float | str | list | None]:
        """Keys of a run with a source (issue 24): the source, the bed, the deposit and its front (SI)."""
        case, dep = self.case, self.deposit
        if case.source is None or dep is None:
            return {"bed": case.bed} if case.bed != "layer" else {}
        inflow = case.source_inflow
        return {
            "bed": case.bed, "source_flux_per_width": case.source.flux, "source_thickness": inflow.h,
            "source_velocity": inflow.u, "source_cutoff": case.source.cutoff,
            "source_volume_per_width": -self.result.mass_out_left,
        } | deposit_summary(dep, case.friction, case.zeta, bed=case.bed, no_layer=case.h0 == 0.0, no_layer_reasons=(
            "predicted_reason", "predicted_outcome_reason", "exact_wave_speed_reason", "h0_min_reason",
            "h_start_reason", "exact_h_inf_reason", "exact_u_inf_reason"))



def _unbounded(value: float) -> float | None:
    """``value`` with +inf kept (an unbounded h_start below zeta3, written "inf" in JSON); NaN becomes None."""
    value = float(value)
    return None if math.isnan(value) else value


def _finite(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def build_dataset(case: FailureCase, snapshots: SnapshotRecorder, track: FrontTracker, result: SimulationResult,
                  wave: WaveSpeedFit, downstream: DownstreamState) -> PlainDataset:
    """Assemble the netCDF-ready dataset: h, ū on (t, x); time series on t_diag; every parameter in attrs."""
    grid = case.grid
    ds = PlainDataset(
        data_vars={
            "h": (("t", "x"), np.array(snapshots.h), {"long_name": "flow thickness", "units": "m"}),
            "u": (("t", "x"), np.array(snapshots.u), {"long_name": "depth-averaged downslope velocity", "units": "m s-1"}),
            "front_position": ("t_diag", np.array(track.front),
                               {"long_name": "position of the most upslope moving cell (failure front)", "units": "m"}),
            "mass": ("t_diag", np.array(track.mass), {"long_name": "mass per unit width and density, integral of h dx", "units": "m2"}),
            "outflow": ("t_diag", np.array(track.outflow),
                        {"long_name": "cumulative mass per unit width and density that has left the chute", "units": "m2"}),
            "steps": ("t_diag", np.array(track.steps, dtype=np.int64), {"long_name": "time steps taken", "units": "1"}),
        },
        coords={
            "t": ("t", np.array(snapshots.times), {"long_name": "time", "units": "s"}),
            "x": ("x", grid.centres, {"long_name": "downslope distance from the upslope end (cell centre)", "units": "m"}),
            "t_diag": ("t_diag", np.array(track.times), {"long_name": "time of the diagnostic samples", "units": "s"}),
        },
        attrs={
            "title": "retrogressive failure of a static granular layer (Russell et al. 2019, JFM 869)",
            "Conventions": "CF-1.11",
            "source": f"retrogressive {__version__}",
            "retrogressive_version": __version__,
            "status": result.status,
            **case.attributes(),
            "backend": result.backend or case.options.backend,  # what ran (numpy where a law could not be compiled)
            "wave_speed_m_s": wave.speed, "wave_speed_fit_x0_m": wave.x0, "wave_speed_fit_residual_m": wave.residual_rms,
            "wave_speed_fit_t_start_s": wave.t_start, "wave_speed_fit_t_end_s": wave.t_end,
            "wave_speed_reason": wave.reason, "front_reached_boundary": int(wave.front_reached_boundary),
            "h_inf_reason": downstream.reason, "uniform_region_from_m": downstream.x_from,
            "uniform_region_to_m": downstream.x_to,
            "h_inf_m": downstream.h_inf, "u_inf_m_s": downstream.u_inf, "u_surface_m_s": downstream.u_surface,
            "mass_balance_error": result.mass_balance_error, "steps_total": result.steps,
            "wall_time_s": result.wall_time,
        },
    )
    return ds


def partial_dataset(case: FailureCase, snapshots: SnapshotRecorder, track: FrontTracker, status: str) -> PlainDataset:
    """The dataset of a run that stopped early (``status`` "blew_up" or "interrupted"), up to its last good state.

    The recorders are first cut to a common length: a Ctrl-C that landed between two appends of a
    sample leaves one series a sample longer than the others, and the save must not fail on it.
    """
    nan = math.nan
    snapshots = _trimmed(snapshots, ("times", "h", "u"))
    track = _trimmed(track, ("times", "front", "mass", "outflow", "steps"))
    stopped = SimulationResult(
        problem=case.problem, options=case.options, t=snapshots.times[-1] if snapshots.times else 0.0,
        h=None, u=None, steps=track.steps[-1] if track.steps else 0, wall_time=nan, mass_balance_error=nan,
        mass_out_left=nan, mass_out_right=nan, status=status,
    )
    return build_dataset(case, snapshots, track, stopped, WaveSpeedFit.unavailable(), DownstreamState.unavailable())


def _trimmed(recorder, names: tuple[str, ...]):
    """A shallow copy of ``recorder`` whose list attributes ``names`` are cut to their common length."""
    import copy

    n = min(len(getattr(recorder, name)) for name in names)
    out = copy.copy(recorder)
    for name in names:
        setattr(out, name, list(getattr(recorder, name)[:n]))
    return out


def _measure(case: FailureCase, snapshots: SnapshotRecorder, track: FrontTracker) -> tuple[WaveSpeedFit, DownstreamState]:
    """The steady retrogression speed, and h∞, ū∞ from the last snapshot of its window."""
    wave = measure_wave_speed(track.times, track.front, x_wall=case.grid.x_min, wall_margin=_min_climb(case),
                              min_climb=_min_climb(case))
    if not wave.found:
        return wave, DownstreamState.unavailable(f"no steady retrogressive wave ({wave.reason})")
    times = np.array(snapshots.times)
    idx = max(int(np.searchsorted(times, wave.t_end * (1 + 1e-12), side="right") - 1), 0)
    x = case.grid.centres
    h, u = snapshots.h[idx], snapshots.u[idx]
    x_front = failure_front(h, h * u, x, case.options.dry_thickness)
    downstream = downstream_state(x, h, u, x_front=x_front, lam=case.velocity_lambda,
                                  dry_thickness=case.options.dry_thickness, min_length=max(2e-3, 20 * case.grid.dx))
    return wave, downstream


def _min_climb(case: FailureCase) -> float:
    """The climb (m) that counts as retrogression, and the margin kept from the upslope wall: 2 mm or 10 cells."""
    return max(2e-3, 10 * case.grid.dx)


def _outcome(case: FailureCase, result: SimulationResult, track: FrontTracker, wave: WaveSpeedFit):
    moving = bool(np.any((result.u != 0) & (result.h > case.options.dry_thickness)))
    outcome, reason = classify_run(wave, front_times=track.times, front_positions=track.front, moving_at_end=moving,
                                   x_wall=case.grid.x_min, h0=case.h0 if case.h0 > 0 else case.source_inflow.h,
                                   g_cos=case.problem.g_cos,
                                   min_climb=_min_climb(case))
    reason += short_run_note(track.times)
    free_edge = case.layer_end < case.length or case.perturbation.kind.value != "none"
    if case.h0 == 0.0:  # a bare bed: no layer to fail, nothing for sec. 5 to predict
        return outcome, reason, None
    return outcome, reason, predict_outcome(case.friction, case.zeta, case.h0, free_edge=free_edge)


def run_case(case: FailureCase = FailureCase(), *, progress: bool | None = False, extra_callbacks=()) -> CaseResult:
    """Simulate ``case`` and measure the retrogression speed and the downstream flow.

    If the run blows up or is interrupted, the exception propagates after the recorders have
    kept the last good state; they are attached as ``exc.partial_recorders`` and
    :func:`partial_dataset` turns them into a Dataset.
    """
    if not isinstance(case, FailureCase):
        raise ArgumentTypeError(f"run_case case = {case!r} must be a FailureCase, not {type(case).__name__}")
    if progress not in (None, True, False):
        raise ArgumentTypeError(f"run_case progress = {progress!r} must be True, False or None (automatic)")
    h, u = case.initial_state()
    snapshots = SnapshotRecorder(interval=case.output_interval)
    track = FrontTracker(interval=case.diagnostic_interval)
    callbacks = [snapshots, track, *extra_callbacks]
    avalanche = None
    if case.release is not None:
        from .analysis.avalanche import AvalancheTracker

        avalanche = AvalancheTracker(interval=case.diagnostic_interval)
        callbacks.append(avalanche)
    if progress is not False:
        callbacks.append(ProgressBar(case.t_end, enabled=progress))
    try:
        result = simulate(case.problem, h_init=h, u_init=u, t_end=case.t_end, options=case.options, callbacks=callbacks)
        wave, downstream = _measure(case, snapshots, track)
        outcome, reason, predicted = _outcome(case, result, track, wave)
        ds = build_dataset(case, snapshots, track, result, wave, downstream)
    except BaseException as exc:  # a blow-up, or Ctrl-C during the run or its analysis: keep what was recorded
        exc.partial_recorders = (snapshots, track)  # type: ignore[attr-defined]
        raise
    ds.attrs.update(outcome=outcome, outcome_reason=reason,
                    predicted_outcome=str(predicted.outcome) if predicted else "none",
                    exact_wave_speed_m_s=predicted.wave_speed if predicted else math.nan)
    av = None
    if avalanche is not None:  # issue 24: the avalanche of a finite release names the outcome
        av = _release_outcome(case, result, avalanche, ds)
        outcome, reason = av.outcome, av.reason
        ds.attrs.update(outcome=outcome, outcome_reason=reason)
    deposit = None
    if case.source is not None:
        x = case.grid.centres
        fronts = [deposition_front(hs, us, x, case.options.dry_thickness) for hs, us in zip(snapshots.h, snapshots.u)]
        deposit = measure_deposit(x, result.h, result.u, eps=case.options.dry_thickness,
                                  times=snapshots.times, front=fronts, cutoff=case.source.cutoff,
                                  x_min=case.grid.x_min, x_max=case.grid.x_max)
        if case.h0 == 0.0:  # no layer to fail: the run is a flow that deposits (or still flows)
            outcome, reason = source_outcome(deposit)
            ds.attrs.update(outcome=outcome, outcome_reason=reason)
        ds.attrs.update(deposit_thickness_m=deposit.thickness, deposit_thickness_reason=deposit.reason,
                        deposit_window_from_m=deposit.x_from, deposit_window_to_m=deposit.x_to,
                        deposit_spread=deposit.spread, deposition_front_speed_m_s=deposit.front_speed,
                        deposition_front_speed_reason=deposit.front_reason,
                        source_volume_m2=-result.mass_out_left)
    return CaseResult(case=case, result=result, content=ds, wave=wave, downstream=downstream, outcome=outcome,
                      outcome_reason=reason, predicted=predicted, deposit=deposit, avalanche=av)


def _release_outcome(case: FailureCase, result: SimulationResult, avalanche, ds: PlainDataset):
    """Classify a 1-D release run and add its time series (on ``t_release``) and fields to ``ds``."""
    from .analysis.avalanche import classify_release

    snap = avalanche.snapshot()
    av = classify_release(snap["times"], snap["moving_volume"], snap["front"], snap["width"], snap["bodies"],
                          x_end=case.grid.x_max, length=case.grid.x_max - case.grid.x_min, dims=1)
    dims = ("t_release",)
    layer = case.layer_thickness()
    from .plain_dataset import _variable

    ds.coords["t_release"] = _variable("t_release", (dims, snap["times"], {
        "long_name": "time of the avalanche samples", "units": "s"}))
    ds.data_vars.update({name: _variable(name, spec) for name, spec in {
        "moving_volume": (dims, snap["moving_volume"], {
            "long_name": "grain volume per unit width of the cells moving faster than 1e-9 m/s (the avalanche)",
            "units": "m2"}),
        "avalanche_front_x": (dims, snap["front"], {
            "long_name": "x of the most downslope moving cell (avalanche front)", "units": "m"}),
        "avalanche_rear_x": (dims, snap["rear"], {
            "long_name": "x of the most upslope moving cell (avalanche rear)", "units": "m"}),
        "avalanche_bodies": (dims, snap["bodies"].astype(np.int32), {
            "long_name": "number of separate moving regions each holding at least 10 % of the moving volume",
            "units": "1"}),
        "layer_thickness": (("x",), layer, {"long_name": "static layer before the release was placed on it",
                                            "units": "m"}),
        "deposit_change": (("x",), result.h - layer, {
            "long_name": "final thickness minus the initial layer (deposit > 0, erosion < 0)", "units": "m"}),
    }.items()})
    ds.sizes["t_release"] = int(snap["times"].size)
    return av
