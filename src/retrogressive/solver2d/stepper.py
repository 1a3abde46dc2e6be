"""The 2-D stepping loop.  Like the 1-D one it knows nothing of files or plots: callbacks (the same
protocol as :class:`retrogressive.solver.Callback`) see the running :class:`Simulation2D`."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..errors import ArgumentTypeError, ConfigError, SimulationBlowUp
from ..friction.custom import compiled_kernel_spec
from ..numba_cache import blas_probe_spared
from ..ranges import require_step_budget
from ..resources import require_memory
from ..solver.callbacks import CallbackSchedule
from ..solver.problem import BOUNDARY_CODES, Boundary, SolverOptions
from ..solver.stepper import (
    Callback, _as_field, blew_up, budget_used_up, check_backend_supports, law_to_blame, pack_params, velocity,
)
from ..units import require_real
from . import kernels_numpy
from .problem import SIDES, Problem2D, check_options_2d, default_options_2d

BYTES_PER_CELL_SOLVER_2D = 8 * 24
"""Bytes per cell the 2-D stepper holds: state, padded copies, stage results, six flux arrays, two face-speed
arrays, flags."""


@dataclass
class Simulation2D:
    """A running 2-D simulation: the problem, the state (h, hu, hv) on [y, x] and the running totals."""

    problem: Problem2D
    options: SolverOptions
    h: np.ndarray
    mx: np.ndarray
    my: np.ndarray
    moved: np.ndarray
    """Cells that have carried momentum at the end of some step (the mobilised footprint)."""
    t: float = 0.0
    steps: int = 0
    wall_time: float = 0.0
    """Seconds spent stepping (compilation excluded)."""
    mass_out: np.ndarray = field(default_factory=lambda: np.zeros(4))
    """Volume (m³) that has left through [x_min, x_max, y_min, y_max] (negative: fed in)."""
    initial_mass: float = 0.0
    status: str = "running"
    backend: str = ""
    """The backend the kernels run on (the requested one until they are resolved; numpy after a fallback)."""
    _work: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def u(self) -> np.ndarray:
        return velocity(self.h, self.mx, self.options.dry_thickness)

    @property
    def v(self) -> np.ndarray:
        return velocity(self.h, self.my, self.options.dry_thickness)

    @property
    def mass(self) -> float:
        """Volume of grains ∫∫h dx dy (m³)."""
        return float(np.sum(self.h) * self.problem.grid.dx * self.problem.grid.dy)

    @property
    def mass_balance_error(self) -> float:
        """|V(0) − V(t) − net outflow| / (V(0) + inflow): zero to rounding for the conservative scheme."""
        fed = float(np.sum(np.maximum(-self.mass_out, 0.0)))
        scale = self.initial_mass + fed
        if scale == 0:
            return 0.0
        return abs(self.initial_mass - self.mass - float(np.sum(self.mass_out))) / scale


@dataclass(frozen=True)
class SimulationResult2D:
    """What :func:`simulate2d` returns: the final state and the run's totals."""

    problem: Problem2D
    options: SolverOptions
    t: float
    h: np.ndarray
    u: np.ndarray
    v: np.ndarray
    moved: np.ndarray
    steps: int
    wall_time: float
    mass_balance_error: float
    mass_out: tuple[float, float, float, float]
    status: str
    backend: str = ""
    """The backend the kernels ran on: the requested one, or numpy where a law of one's own could not be compiled."""

    @property
    def cell_updates_per_second(self) -> float:
        return self.problem.grid.cells * self.steps / self.wall_time if self.wall_time > 0 else math.inf


def pack_params_2d(problem: Problem2D, options: SolverOptions, *, skip_quiet_cells: bool = True) -> np.ndarray:
    """The 1-D parameter vector for the x grid, with Δy and the compiled kernels' quiet-cell switch appended
    (slots :data:`.kernels_numpy.DY` and :data:`.kernels_numpy.ACTIVE_SET`), the time-step rule
    (:data:`.kernels_numpy.STEP_RULE`), the parallel kernel's thread count (:data:`.kernels_numpy.THREADS`) and the
    slope limiter (:data:`.kernels_numpy.LIMITER`).  Skipping quiet cells (held cells
    whose stencil has not changed: :mod:`.kernels_numba`) gives the results of updating every cell."""
    from ..solver.problem import Problem

    row = Problem(grid=problem.grid.x_grid, zeta=problem.zeta, friction=problem.friction, g=problem.g)
    params = pack_params(row, options)
    # the release scale C √Δx of κ < 1 (docs/explanation/numerics.md) takes the finer of the two spacings
    params[6] = options.release_scale * math.sqrt(min(problem.grid.dx, problem.grid.dy))
    rule = 1.0 if options.step_rule == "harmonic" else 0.0
    threads = 1
    if options.backend == "numba-parallel":
        import numba

        threads = numba.get_num_threads()
    limiter = kernels_numpy.SUPERBEE if options.limiter == "superbee" else 0.0
    return np.append(params, [problem.grid.dy, 1.0 if skip_quiet_cells else 0.0, rule, threads, limiter])


INFLOW_CODE = BOUNDARY_CODES[Boundary.INFLOW]
CLOSED_CODE = BOUNDARY_CODES[Boundary.CLOSED]


def _shut_inflows(problem: Problem2D, codes: np.ndarray, t: float) -> bool:
    """Close (in ``codes``) every inflow side whose cut-off has come (``t`` >= cutoff); True if any was closed."""
    shut = False
    for side, state in problem.inflow.items():
        k = SIDES.index(side)
        if codes[k] == INFLOW_CODE and t >= state.cutoff:
            codes[k] = CLOSED_CODE
            shut = True
    return shut


def _closed_problem(problem: Problem2D, codes: np.ndarray) -> Problem2D:
    """``problem`` with the inflow sides that ``codes`` has closed made closed (for the viscous operator)."""
    from dataclasses import replace

    closed = {side: Boundary.CLOSED for k, side in enumerate(SIDES)
              if codes[k] == CLOSED_CODE and getattr(problem, side) is Boundary.INFLOW}
    if not closed:
        return problem
    return replace(problem, **closed, inflow={s: v for s, v in problem.inflow.items() if s not in closed})


def _kernels(backend: str, law):
    if compiled_kernel_spec(law) is None:
        from ..solver.custom_law import kernels_for_law

        return kernels_for_law(law, kernels_numpy)
    if backend in ("numba", "numba-parallel"):
        return _numba_module(backend)
    return kernels_numpy


def _numba_module(backend: str):
    if backend == "numba-parallel":
        from . import kernels_numba_parallel

        return kernels_numba_parallel
    from . import kernels_numba

    return kernels_numba


def resolve_kernels_2d(backend: str, law, params: np.ndarray):
    """``(kernels, backend run, params)``: as :func:`retrogressive.solver.stepper.resolve_kernels`, for the
    2-D kernels (a law of one's own is compiled into them, or runs on the numpy twin with one warning)."""
    if compiled_kernel_spec(law) is not None or backend == "numpy":
        return _kernels(backend, law), backend, params
    from ..solver.compiled_law import law_values, own_law_kernels
    from ..solver.custom_law import kernels_for_law

    def warm(kernels, compiled):
        shape = (4, 6)
        kernels.advance(np.full(shape, 1e-3), np.zeros(shape), np.zeros(shape), np.zeros(shape, dtype=np.bool_),
                        *_work_arrays(backend, shape), np.zeros(4), 0.0, 0.0, 1,
                        np.append(params, law_values(compiled)), np.array([0, 0, 0, 0], dtype=np.int64),
                        np.zeros((4, 3)))

    kernels, compiled = own_law_kernels(law, _numba_module(backend), warm, lambda: kernels_for_law(law, kernels_numpy))
    if compiled is None:
        return kernels, "numpy", params
    return kernels, backend, np.append(params, law_values(compiled))


def _work_arrays(backend: str, shape: tuple[int, int]) -> tuple:
    ny, nx = shape
    if backend == "numpy":
        return tuple(np.zeros((ny + 4, nx + 4)) for _ in range(3)) + tuple(np.zeros(shape) for _ in range(3)) + (
            np.zeros(shape, dtype=np.bool_),)
    from .kernels_numba import work_arrays

    return work_arrays(shape, parallel=backend == "numba-parallel")


def _validate_initial(problem: Problem2D, fields: dict[str, np.ndarray]) -> None:
    shape = problem.grid.shape
    for name, arr in fields.items():
        if arr.shape != shape:
            raise ConfigError(f"{name} has shape {arr.shape}; the grid has (cells_y, cells_x) = {shape}")
        if not np.all(np.isfinite(arr)):
            bad = float(arr[~np.isfinite(arr)][0])
            raise ConfigError(f"{name} contains {bad!r}; every value must be finite")
    h = fields["h_init"]
    if np.any(h < 0):
        raise ConfigError(f"h_init contains a negative thickness {float(h[h < 0][0])!r} m; thickness must be >= 0")


def simulate2d(
    problem: Problem2D,
    *,
    h_init: np.ndarray,
    u_init: np.ndarray | None = None,
    v_init: np.ndarray | None = None,
    t_end: float,
    options: SolverOptions | None = None,
    callbacks: Sequence[Callback] = (),
) -> SimulationResult2D:
    """Integrate the 2-D equations of :class:`Problem2D` from the initial state to ``t_end`` (s).

    ``options`` default to :func:`.problem.default_options_2d` (the 1-D default scheme at CFL 1/4, harmonic step).
    Blow-ups and Ctrl-C are handled as in 1-D (:func:`retrogressive.solver.simulate`): the callbacks
    are finished with the last good state, then the error propagates.
    """
    if not isinstance(problem, Problem2D):
        raise ArgumentTypeError(f"simulate2d problem = {problem!r} must be a Problem2D, not {type(problem).__name__}")
    options = default_options_2d() if options is None else options
    check_options_2d(options)
    require_real(t_end, name="simulate2d t_end", unit="s")
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ConfigError(f"t_end = {t_end!r} s must be a finite number >= 0")
    schedule = CallbackSchedule(callbacks, t_end)
    grid = problem.grid
    require_memory(BYTES_PER_CELL_SOLVER_2D * grid.cells, what=f"a {grid.cells_x} x {grid.cells_y} grid")
    h = _as_field(h_init, "h_init")
    u = np.zeros_like(h) if u_init is None else _as_field(u_init, "u_init")
    v = np.zeros_like(h) if v_init is None else _as_field(v_init, "v_init")
    _validate_initial(problem, {"h_init": h, "u_init": u, "v_init": v})
    require_step_budget(t_end, dx=min(grid.dx, grid.dy), h_max=float(h.max(initial=0.0)), g_cos=problem.g_cos,
                        cfl=options.cfl, max_steps=options.max_steps, name="simulate2d t_end")
    eps = options.dry_thickness
    sim = Simulation2D(problem=problem, options=options, h=h, mx=np.where(h > eps, h * u, 0.0),
                       my=np.where(h > eps, h * v, 0.0), moved=np.zeros(grid.shape, dtype=np.bool_))
    sim.moved |= (sim.mx != 0.0) | (sim.my != 0.0)
    sim.initial_mass = sim.mass
    params = pack_params_2d(problem, options)
    codes = problem.boundary_codes
    inflow = problem.inflow_table
    _shut_inflows(problem, codes, 0.0)  # a cut-off at t = 0: a wall from the start
    viscous = None
    if options.viscous:  # before any callback starts: nu is undefined outside (zeta1, zeta2)
        from .viscous import ViscousOperator2D

        viscous = ViscousOperator2D.from_problem(_closed_problem(problem, codes), options)

    schedule.start(sim)
    status = "completed"
    # The last good state, kept at every stop in one of two sets of arrays made once: the copy goes into the spare
    # set, then one assignment makes it the last good one (a Ctrl-C during the copy leaves the other set whole).
    # Fresh copies at every stop cost 13x as much (290 against 23 us at 240 x 120: a new 230 kB array is new pages).
    def live():
        return sim.h, sim.mx, sim.my, sim.moved, sim.mass_out

    last_good = (tuple(a.copy() for a in live()), sim.t, sim.steps)
    spare = tuple(a.copy() for a in live())

    def keep_good() -> None:
        nonlocal last_good, spare
        for kept, now in zip(spare, live()):
            np.copyto(kept, now)
        last_good, spare = (spare, sim.t, sim.steps), last_good[0]

    def restore() -> None:
        for now, kept in zip(live(), last_good[0]):
            now[...] = kept
        sim.t, sim.steps = last_good[1:]

    try:
        # compiled here, after the callbacks started (Ctrl-C while compiling is an interrupt at t = 0)
        kernels, ran_on, params = resolve_kernels_2d(options.backend, problem.friction, params)
        sim.backend = ran_on
        work = _work_arrays(ran_on, grid.shape)
        if ran_on != "numpy" and compiled_kernel_spec(problem.friction) is not None:
            warm_up_2d(parallel=ran_on == "numba-parallel")
        while sim.t < t_end:
            t_stop = schedule.next_stop()
            cuts = [state.cutoff for side, state in problem.inflow.items()
                    if codes[SIDES.index(side)] == INFLOW_CODE and state.cutoff < t_stop]
            if cuts:
                t_stop = min(cuts)  # land on the cut-off exactly (issue 24)
            budget = options.max_steps - sim.steps
            if budget <= 0:
                raise budget_used_up(options.max_steps, sim.t, sim.steps)
            started = time.perf_counter()
            if viscous is None:
                t_new, steps, code = kernels.advance(sim.h, sim.mx, sim.my, sim.moved, *work, sim.mass_out, sim.t,
                                                     t_stop, budget, params, codes, inflow)
            else:
                from .viscous import viscous_advance_2d

                t_new, steps, code = viscous_advance_2d(kernels, sim.h, sim.mx, sim.my, sim.moved, work, sim.mass_out,
                                                        sim.t, t_stop, budget, params, codes, inflow, viscous)
            sim.wall_time += time.perf_counter() - started
            sim.steps += int(steps)
            if code == 2:
                bad_t = t_new
                restore()
                raise blew_up(sim.t, bad_t, sim.steps,
                              law_to_blame(problem.friction, ran_on, sim.h, np.hypot(sim.mx, sim.my), params))
            sim.t = float(t_new)
            if code == 1:
                continue
            if _shut_inflows(problem, codes, sim.t) and viscous is not None:
                viscous = ViscousOperator2D.from_problem(_closed_problem(problem, codes), options)
            schedule.call_due(sim)
            keep_good()
    except SimulationBlowUp:
        status = "blew_up"
        raise
    except KeyboardInterrupt:
        status = "interrupted"
        restore()
        raise
    finally:
        sim.status = status
        schedule.finish(sim, status)
    return SimulationResult2D(
        problem=problem, options=options, t=sim.t, h=sim.h.copy(), u=sim.u, v=sim.v, moved=sim.moved.copy(),
        steps=sim.steps, wall_time=sim.wall_time, mass_balance_error=sim.mass_balance_error,
        mass_out=tuple(float(x) for x in sim.mass_out), status=status, backend=sim.backend or options.backend)


_COMPILED: set[bool] = set()


def warm_up_2d(parallel: bool = False) -> None:
    """Compile (or load from Numba's disk cache) the 2-D kernels on a tiny problem."""
    if parallel in _COMPILED:
        return
    if parallel:
        from . import kernels_numba_parallel as kn
    else:
        from . import kernels_numba as kn
    from .kernels_numba import work_arrays

    shape = (4, 6)
    h = np.full(shape, 1e-3)
    params = np.array([9.0, 1.0, 1e-3, 0.25, 1.0, 1e-9, 0.01, 2.0, 1.0, 1.0, 0.4, 0.6, 0.45, 2e-4, 0.14, 0.19, 1.0,
                       1e-3, 1.0, 1.0])
    inflow = np.array([[0.0, 0.0, 0.0, 0.0, 6.0], [0.0, 0.0, 0.0, 0.0, 6.0], [0.0, 0.0, 0.0, 0.0, 4.0],
                       [0.0, 0.0, 0.0, 0.0, 4.0]])
    with blas_probe_spared():
        kn.advance(h, np.zeros(shape), np.zeros(shape), np.zeros(shape, dtype=np.bool_),
                   *work_arrays(shape, parallel=parallel), np.zeros(4), 0.0, 1e-3, 5, params,
                   np.array([0, 1, 3, 3], dtype=np.int64), inflow)
    _COMPILED.add(parallel)


__all__ = ["Simulation2D", "SimulationResult2D", "simulate2d", "warm_up_2d", "pack_params_2d", "SIDES"]
