"""The stepping loop.  It knows nothing of files or plots: callbacks see the state at their times.

A callback is any object with

* ``interval`` — simulated seconds between calls (``None``: only at start and finish);
* ``start(sim)``, ``__call__(sim)`` and ``finish(sim, status)`` — ``sim`` is the running
  :class:`Simulation`; ``status`` is ``"completed"``, ``"interrupted"`` or ``"blew_up"``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Protocol, Sequence

import numpy as np

from ..errors import ArgumentTypeError, ConfigError, SimulationBlowUp
from ..numba_cache import blas_probe_spared
from ..ranges import require_step_budget
from ..resources import BYTES_PER_CELL_SOLVER, require_memory
from ..units import require_real
from .callbacks import CallbackSchedule
from ..friction.custom import compiled_kernel_spec
from . import kernels_numpy
from .problem import BOUNDARY_CODES, RECONSTRUCTION_CODES, SCHEME_CODES, Boundary, Problem, SolverOptions


class Callback(Protocol):
    """What the stepping loop calls: ``start`` once, ``__call__`` every ``interval`` s of simulated time
    (the kernels stop exactly there; None: start and finish only), ``finish`` once with the status.  A
    callback with ``passive = True`` is called at every stop that another one causes and causes none."""

    interval: float | None

    def start(self, sim: "Simulation") -> None: ...

    def __call__(self, sim: "Simulation") -> None: ...

    def finish(self, sim: "Simulation", status: str) -> None: ...


def pack_params(problem: Problem, options: SolverOptions) -> np.ndarray:
    """The float parameter vector of the kernels (slots in :mod:`.kernels_numpy`)."""
    spec = compiled_kernel_spec(problem.friction)
    # A law the kernels do not implement is evaluated through its own methods (.custom_law); its
    # slots are unused and zero.
    code, law_params = spec if spec is not None else (0, (0.0,) * 7)
    release = options.release_scale * math.sqrt(problem.grid.dx)
    head = [problem.g_cos, problem.g_sin, problem.grid.dx, options.cfl, options.limiter_theta,
            options.dry_thickness, release, float(code), float(SCHEME_CODES[options.scheme]),
            float(RECONSTRUCTION_CODES[options.reconstruction])]
    return np.array(head + list(law_params), dtype=np.float64)


def _inflow_vector(problem: Problem) -> np.ndarray:
    """[h, u] of the left and right inflow, then [amplitude, frequency, subharmonic] of each (slots in :mod:`.kernels_numpy`)."""
    left = problem.inflow_left
    right = problem.inflow_right
    return np.array([left.h if left else 0.0, left.u if left else 0.0,
                     right.h if right else 0.0, right.u if right else 0.0,
                     left.amplitude if left else 0.0, left.frequency if left else 0.0, left.subharmonic if left else 0.0,
                     right.amplitude if right else 0.0, right.frequency if right else 0.0,
                     right.subharmonic if right else 0.0])


def _pending_cutoff(problem: Problem, codes: np.ndarray, t: float) -> tuple[float, int] | None:
    """(time, side) of the next inflow cut-off after ``t`` (side 0 = left, 1 = right), or None."""
    pending = [(state.cutoff, side) for side, state in enumerate((problem.inflow_left, problem.inflow_right))
               if state is not None and codes[side] == BOUNDARY_CODES[Boundary.INFLOW] and state.cutoff < math.inf]
    return min(pending) if pending else None


def _shut_inflows(problem: Problem, codes: np.ndarray, t: float) -> bool:
    """Make every inflow side whose cut-off has come (``t`` >= cutoff) a closed wall, in ``codes``; True if any."""
    shut = False
    for side, state in enumerate((problem.inflow_left, problem.inflow_right)):
        if state is not None and codes[side] == BOUNDARY_CODES[Boundary.INFLOW] and t >= state.cutoff:
            codes[side] = BOUNDARY_CODES[Boundary.CLOSED]
            shut = True
    return shut


def _closed_problem(problem: Problem, codes: np.ndarray) -> Problem:
    """``problem`` with the sides the codes now close made closed (for the viscous operator after a cut-off)."""
    from dataclasses import replace

    closed = BOUNDARY_CODES[Boundary.CLOSED]
    return replace(problem, left=Boundary.CLOSED if codes[0] == closed else problem.left,
                   right=Boundary.CLOSED if codes[1] == closed else problem.right)


def velocity(h: np.ndarray, m: np.ndarray, eps: float) -> np.ndarray:
    """Depth-averaged velocity ū = hū/h, zero in cells thinner than the dry threshold."""
    return np.where(h > eps, m / np.where(h > eps, h, 1.0), 0.0)


@dataclass
class Simulation:
    """A running simulation: the problem, the state (h, hū) and the running totals."""

    problem: Problem
    options: SolverOptions
    h: np.ndarray
    m: np.ndarray
    t: float = 0.0
    steps: int = 0
    wall_time: float = 0.0
    """Seconds spent stepping (compilation excluded)."""
    mass_out_left: float = 0.0
    """Mass per unit width (m²) that has left through the upslope end (negative = inflow)."""
    mass_out_right: float = 0.0
    initial_mass: float = 0.0
    status: str = "running"
    backend: str = ""
    """The backend the kernels run on (the requested one until they are resolved; numpy after a fallback)."""
    _work: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def u(self) -> np.ndarray:
        return velocity(self.h, self.m, self.options.dry_thickness)

    @property
    def mass(self) -> float:
        """Mass per unit width per unit density, ∫h dx (m²)."""
        return float(np.sum(self.h) * self.problem.grid.dx)

    @property
    def mass_balance_error(self) -> float:
        """|M(0) − M(t) − net outflow| / (M(0) + inflow), zero to rounding for a conservative scheme.

        The scale is the initial mass plus the mass fed in through inflow boundaries, so that a run
        that starts empty and is filled by an inflow reports its true balance error, not 0.
        """
        fed = max(-self.mass_out_left, 0.0) + max(-self.mass_out_right, 0.0)
        scale = self.initial_mass + fed
        if scale == 0:
            return 0.0
        # grouped as a reader of the output file computes it: mass[0] - mass[-1] - outflow[-1]
        return abs(self.initial_mass - self.mass - (self.mass_out_left + self.mass_out_right)) / scale


@dataclass(frozen=True)
class SimulationResult:
    """What :func:`simulate` returns: the final state and the run's totals."""

    problem: Problem
    options: SolverOptions
    t: float
    h: np.ndarray
    u: np.ndarray
    steps: int
    wall_time: float
    mass_balance_error: float
    mass_out_left: float
    mass_out_right: float
    status: str
    backend: str = ""
    """The backend the kernels ran on: the requested one, or numpy where a law of one's own could not be compiled."""

    @property
    def cell_updates_per_second(self) -> float:
        return self.problem.grid.cells * self.steps / self.wall_time if self.wall_time > 0 else math.inf


def check_backend_supports(backend: str, law) -> None:
    """Kept for callers of 0.x: every backend runs every law now (a law of one's own is compiled, or
    runs on the numpy twin with a :class:`~.compiled_law.CompiledLawWarning`); nothing to refuse."""
    return None


def _numba_module(backend: str):
    if backend == "numba-parallel":
        from . import kernels_numba_parallel

        return kernels_numba_parallel
    from . import kernels_numba

    return kernels_numba


def _work_arrays(backend: str, n: int) -> tuple:
    pad = (np.zeros(n + 4), np.zeros(n + 4), np.zeros(n), np.zeros(n))
    if backend == "numba":
        return pad + (np.zeros(n + 1), np.zeros(n + 1), np.zeros(n, dtype=np.bool_))
    if backend == "numba-parallel":
        return pad + (np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1), np.zeros(n, dtype=np.bool_))
    return pad


def resolve_kernels(backend: str, law, params: np.ndarray):
    """``(kernels, backend run, params)`` for ``law`` on ``backend``.

    A preset law: the module of the backend.  A law of one's own: on numpy, the twin evaluating its own
    methods (:mod:`.custom_law`); on a numba backend, the kernels rebuilt around its compiled pieces
    (:mod:`.compiled_law`, compiled here), with the law's values appended to ``params``; or, if Numba
    cannot compile it, the numpy twin with one warning saying why."""
    if compiled_kernel_spec(law) is not None:
        return _kernels(backend), backend, params
    from .custom_law import kernels_for_law

    if backend == "numpy":
        return kernels_for_law(law), "numpy", params
    from .compiled_law import law_values, own_law_kernels

    def warm(kernels, compiled):
        n = 8
        tiny = np.full(n, 1e-3)
        kernels.advance(tiny.copy(), np.zeros(n), *_work_arrays(backend, n), 0.0, 0.0, 1,
                        np.append(params, law_values(compiled)), np.array([0, 0], dtype=np.int64), np.zeros(10))

    kernels, compiled = own_law_kernels(law, _numba_module(backend), warm, lambda: kernels_for_law(law))
    if compiled is None:
        return kernels, "numpy", params
    return kernels, backend, np.append(params, law_values(compiled))


def _kernels(backend: str, law=None):
    if law is not None and compiled_kernel_spec(law) is None:
        from .custom_law import kernels_for_law

        return kernels_for_law(law)
    if backend in ("numba", "numba-parallel"):
        return _numba_module(backend)
    return kernels_numpy


_COMPILED: set[bool] = set()


def warm_up(parallel: bool = False) -> None:
    """Compile (or load from the on-disk cache) the Numba kernels on a tiny problem."""
    if parallel in _COMPILED:
        return
    if parallel:
        from . import kernels_numba_parallel as kn
    else:
        from . import kernels_numba as kn

    n = 8
    h = np.full(n, 1e-3)
    m = np.zeros(n)
    work = [np.zeros(n + 4), np.zeros(n + 4), np.zeros(n), np.zeros(n), np.zeros(n + 1), np.zeros(n + 1)]
    work += [np.zeros(n + 1)] if parallel else []
    work += [np.zeros(n, dtype=np.bool_)]
    params = np.array([9.0, 1.0, 1e-3, 0.25, 1.0, 1e-9, 0.01, 2.0, 0.0, 0.0, 0.4, 0.6, 0.45, 2e-4, 0.14, 0.19, 1.0])
    with blas_probe_spared():
        kn.advance(h, m, *work, 0.0, 1e-3, 10, params, np.array([0, 1], dtype=np.int64), np.zeros(10))
    _COMPILED.add(parallel)


def budget_used_up(max_steps: int, t: float, steps: int) -> SimulationBlowUp:
    """The error of a run whose step budget ran out (the time step collapsed)."""
    return SimulationBlowUp(f"step budget max_steps = {max_steps} used up at t = {t:.6g} s (the time step "
                            f"collapsed); raise max_steps or check the initial state", time=t, step=steps)


def blew_up(t_good: float, t_bad: float, steps: int, cause: str | None = None) -> SimulationBlowUp:
    """The error of a run whose state turned non-finite or negative after the last good state at ``t_good``;
    ``cause`` (from :func:`law_to_blame`) replaces the generic first clause where the law is to blame."""
    what = (f"the solution blew up (non-finite or negative thickness) between t = {t_good:.6g} s and "
            f"t = {t_bad:.6g} s" if cause is None else f"{cause} (the run stopped between t = {t_good:.6g} s and "
            f"t = {t_bad:.6g} s)")
    return SimulationBlowUp(f"{what}; the last good state (t = {t_good:.6g} s) was kept", time=t_bad, step=steps)


def law_to_blame(law, ran_on: str, h: np.ndarray, m: np.ndarray, params: np.ndarray) -> str | None:
    """For a law of one's own on a compiled backend, the law's fault (:func:`.custom_law.law_fault`) on the
    last good state, or None (a preset law, the numpy twin, which reports it as it happens, or a sound law)."""
    if ran_on == "numpy" or compiled_kernel_spec(law) is not None:
        return None
    from .custom_law import law_fault

    return law_fault(law, h, m, params)


def _as_field(values, name: str) -> np.ndarray:
    """``values`` as a float64 array (a copy), or an ArgumentTypeError naming ``name``."""
    try:
        return np.array(values, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ArgumentTypeError(f"{name} must be an array of numbers (m or m/s), not {type(values).__name__} "
                                f"({str(exc)[:60]})") from None


def _validate_initial(problem: Problem, h: np.ndarray, u: np.ndarray) -> None:
    n = problem.grid.cells
    for name, arr in (("h_init", h), ("u_init", u)):
        if arr.shape != (n,):
            raise ConfigError(f"{name} has shape {arr.shape}; the grid has {n} cells")
        if not np.all(np.isfinite(arr)):
            bad = float(arr[~np.isfinite(arr)][0])
            raise ConfigError(f"{name} contains {bad!r}; every value must be finite")
    if np.any(h < 0):
        raise ConfigError(f"h_init contains a negative thickness {float(h[h < 0][0])!r} m; thickness must be >= 0")


def simulate(
    problem: Problem,
    *,
    h_init: np.ndarray,
    u_init: np.ndarray | None = None,
    t_end: float,
    options: SolverOptions = SolverOptions(),
    callbacks: Sequence[Callback] = (),
) -> SimulationResult:
    """Integrate (3.1)–(3.2) from the initial state to ``t_end`` (s) with the well-balanced KT scheme.

    Raises :class:`~retrogressive.errors.SimulationBlowUp` when the state turns non-finite or
    negative; the callbacks are finished first with the last good state (so an output writer
    saves it).  A ``KeyboardInterrupt`` likewise finishes the callbacks, then propagates.
    """
    if not isinstance(problem, Problem):
        raise ArgumentTypeError(f"simulate problem = {problem!r} must be a Problem, not {type(problem).__name__}")
    if not isinstance(options, SolverOptions):
        raise ArgumentTypeError(f"simulate options = {options!r} must be a SolverOptions, not {type(options).__name__}")
    if options.limiter != "minmod":
        raise ConfigError(f"limiter = {options.limiter!r} is 2-D only; the 1-D solver has the generalised minmod "
                          f"(limiter = 'minmod', limiter_theta in [1, 2])")
    require_real(t_end, name="simulate t_end", unit="s")
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ConfigError(f"t_end = {t_end!r} s must be a finite number >= 0")
    schedule = CallbackSchedule(callbacks, t_end)
    require_memory(BYTES_PER_CELL_SOLVER * problem.grid.cells, what=f"a {problem.grid.cells}-cell grid")
    h = _as_field(h_init, "h_init")
    u = np.zeros_like(h) if u_init is None else _as_field(u_init, "u_init")
    _validate_initial(problem, h, u)
    require_step_budget(t_end, dx=problem.grid.dx, h_max=float(h.max(initial=0.0)), g_cos=problem.g_cos,
                        cfl=options.cfl, max_steps=options.max_steps, name="simulate t_end")
    m = np.where(h > options.dry_thickness, h * u, 0.0)
    sim = Simulation(problem=problem, options=options, h=h, m=m)
    sim.initial_mass = sim.mass

    n = problem.grid.cells
    params = pack_params(problem, options)
    codes = np.array([BOUNDARY_CODES[problem.left], BOUNDARY_CODES[problem.right]], dtype=np.int64)
    inflow = _inflow_vector(problem)
    _shut_inflows(problem, codes, 0.0)  # a cut-off at t = 0: a wall from the start
    if options.viscous:
        from .viscous import ViscousOperator, viscous_advance

        operator = ViscousOperator.from_problem(_closed_problem(problem, codes), options)

        def viscous_step(*args):
            return viscous_advance(kernels, *args, operator)
    else:
        viscous_step = None
    schedule.start(sim)
    status = "completed"
    last_good = (h.copy(), m.copy(), sim.t, sim.steps, sim.mass_out_left, sim.mass_out_right)
    try:
        # Compile (or load) the kernels here, after the callbacks started: Ctrl-C while compiling
        # is an interrupt at t = 0 that the recorders finish with the initial state.
        kernels, ran_on, params = resolve_kernels(options.backend, problem.friction, params)
        sim.backend = ran_on
        work = _work_arrays(ran_on, n)
        if ran_on == "numba":
            warm_up()
        elif ran_on == "numba-parallel":
            warm_up(parallel=True)
        while sim.t < t_end:
            t_stop = schedule.next_stop()
            cut = _pending_cutoff(problem, codes, sim.t)
            if cut is not None and cut[0] < t_stop:
                t_stop = cut[0]  # land on the cut-off exactly (issue 24)
            budget = options.max_steps - sim.steps
            if budget <= 0:
                raise budget_used_up(options.max_steps, sim.t, sim.steps)
            started = time.perf_counter()
            if viscous_step is None:
                t_new, steps, out_l, out_r, code = kernels.advance(
                    sim.h, sim.m, *work, sim.t, t_stop, budget, params, codes, inflow)
            else:
                t_new, steps, out_l, out_r, code = viscous_step(
                    sim.h, sim.m, work, sim.t, t_stop, budget, params, codes, inflow)
            sim.wall_time += time.perf_counter() - started
            sim.steps += int(steps)
            sim.mass_out_left += out_l
            sim.mass_out_right += out_r
            if code == 2:
                bad_t = t_new
                sim.h[:], sim.m[:] = last_good[0], last_good[1]
                sim.t, sim.steps, sim.mass_out_left, sim.mass_out_right = last_good[2:]
                raise blew_up(sim.t, bad_t, sim.steps, law_to_blame(problem.friction, ran_on, sim.h, sim.m, params))
            sim.t = float(t_new)
            if code == 1:
                continue
            if _shut_inflows(problem, codes, sim.t) and viscous_step is not None:
                operator = ViscousOperator.from_problem(_closed_problem(problem, codes), options)
            schedule.call_due(sim)
            last_good = (sim.h.copy(), sim.m.copy(), sim.t, sim.steps, sim.mass_out_left, sim.mass_out_right)
    except SimulationBlowUp:
        status = "blew_up"
        raise
    except KeyboardInterrupt:
        status = "interrupted"
        sim.h[:], sim.m[:] = last_good[0], last_good[1]
        sim.t, sim.steps, sim.mass_out_left, sim.mass_out_right = last_good[2:]
        raise
    finally:
        sim.status = status
        schedule.finish(sim, status)
    return SimulationResult(
        problem=problem, options=options, t=sim.t, h=sim.h.copy(), u=sim.u, steps=sim.steps,
        wall_time=sim.wall_time, mass_balance_error=sim.mass_balance_error,
        mass_out_left=sim.mass_out_left, mass_out_right=sim.mass_out_right, status=status,
        backend=sim.backend or options.backend,
    )
