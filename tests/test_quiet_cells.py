"""The compiled 2-D kernels skip quiet cells (held cells whose stencil has not changed since their last
update): the results must be those of updating every cell, bit for bit, and the skip must engage."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from retrogressive.errors import ConfigError
from retrogressive.friction import CoulombFriction, glass_ballotini_2019, pouliquen_forterre_2002
from retrogressive.solver2d import (
    Grid2D, InflowState2D, Perturbation2D, Problem2D, default_options_2d, initial_layer_2d, kernels_numba,
    kernels_numba_parallel,
)
from retrogressive.solver2d.stepper import pack_params_2d

LAW = glass_ballotini_2019()
KERNELS = {"numba": (kernels_numba, False), "numba-parallel": (kernels_numba_parallel, True)}


def _layer(zeta_deg=27.5, h0_factor=None, h0=1e-3, kind="point", nx=60, ny=30, friction=LAW, layer_x=(0.0, 0.027),
           **sides):
    grid = Grid2D.rectangle(length=0.03, width=0.015, cells_x=nx, cells_y=ny)
    zeta = math.radians(zeta_deg)
    problem = Problem2D(grid=grid, zeta=zeta, friction=friction, **sides)
    if h0_factor is not None:
        h0 = h0_factor * float(friction.h_start(zeta))
    h, u, v = initial_layer_2d(grid, h0=h0, layer_x=layer_x,
                               perturbation=Perturbation2D(kind=kind, x=0.02, y=0.004, radius=1.5e-3))
    return problem, h, u, v


def _run(backend, problem, h, u, v, steps, skip, options=None):
    """Exactly ``steps`` steps in one call of the kernel (or until t = 10 s); the final state and the work arrays."""
    module, parallel = KERNELS[backend]
    params = pack_params_2d(problem, options or default_options_2d(), skip_quiet_cells=skip)
    hh = h.copy()
    mx, my = h * u, h * v
    moved = (mx != 0) | (my != 0)
    out = np.zeros(4)
    work = kernels_numba.work_arrays(problem.grid.shape, parallel=parallel)
    t, done, status = module.advance(hh, mx, my, moved, *work, out, 0.0, 10.0, steps, params,
                                     problem.boundary_codes, problem.inflow_table)
    assert status in (0, 1)
    return (t, done, hh, mx, my, moved, out), work


def _assert_identical(a, b):
    """Byte for byte (so -0.0 and 0.0 differ)."""
    for name, x, y in zip(("t", "steps", "h", "mx", "my", "moved", "out"), a, b):
        assert np.asarray(x).dtype == np.asarray(y).dtype and np.asarray(x).tobytes() == np.asarray(y).tobytes(), \
            f"{name} differs"


CASES = {
    "point retrogressive": dict(),
    "tap at 25 deg": dict(zeta_deg=25.0, kind="tap"),
    "point, open sides": dict(x_min="outflow", x_max="outflow", y_min="outflow", y_max="outflow"),
    "inflow sides": dict(x_min="inflow", x_max="outflow", y_min="closed", y_max="inflow",
                         inflow={"x_min": InflowState2D(h=1e-3, u=0.05, v=0.01),
                                 "y_max": InflowState2D(h=5e-4, u=0.0, v=-0.02)}),
    "spontaneous layer": dict(h0_factor=1.05, kind="none"),
    "kappa < 1": dict(friction=pouliquen_forterre_2002(), h0=1.2e-3),
    "coulomb": dict(friction=CoulombFriction.from_degrees(23.0), zeta_deg=23.5, kind="tap"),
}


@pytest.mark.parametrize("backend", list(KERNELS))
@pytest.mark.parametrize("case", list(CASES))
def test_skipping_quiet_cells_changes_no_bit(case, backend):
    problem, h, u, v = _layer(**CASES[case])
    full, _ = _run(backend, problem, h, u, v, 400, skip=False)
    quiet, _ = _run(backend, problem, h, u, v, 400, skip=True)
    _assert_identical(full, quiet)
    assert full[1] > 50  # it did run (the spontaneous layer may flow out before 400 steps)


@pytest.mark.parametrize("options", [default_options_2d(scheme="kt", reconstruction="conservative",
                                                        limiter_theta=1.0),
                                     default_options_2d(scheme="kt", limiter_theta=1.5, cfl=0.2),
                                     default_options_2d(limiter="superbee")],
                         ids=["kt-conservative", "kt-primitive", "superbee"])
def test_skipping_quiet_cells_changes_no_bit_with_other_schemes(options):
    problem, h, u, v = _layer()
    full, _ = _run("numba", problem, h, u, v, 300, skip=False, options=options)
    quiet, _ = _run("numba", problem, h, u, v, 300, skip=True, options=options)
    _assert_identical(full, quiet)


def test_the_skip_engages_on_a_point_failure_and_not_on_a_periodic_plane():
    """After a few steps of a point failure on a layer over the whole plane, only cells near the hole are
    updated; a periodic side turns the skip off."""
    problem, h, u, v = _layer(nx=120, ny=60, layer_x=None)
    _, work = _run("numba", problem, h, u, v, 20, skip=True)
    act = work[-2][0]
    updated = np.clip(act[:, 1] - act[:, 0], 0, None).sum()
    assert 0 < updated < 0.1 * h.size
    rows = np.flatnonzero(act[:, 1] > act[:, 0])
    hole_row = int(np.argmin(np.abs(problem.grid.y - 0.004)))
    assert rows.min() <= hole_row <= rows.max()
    periodic, hp, up, vp = _layer(nx=120, ny=60, layer_x=None, y_min="periodic", y_max="periodic")
    _, work = _run("numba", periodic, hp, up, vp, 20, skip=True)
    act = work[-2][0]
    assert np.all(act[:, 0] == 0) and np.all(act[:, 1] == 120)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(zeta=st.floats(25.0, 29.0), h0=st.floats(6e-4, 2e-3), x0=st.floats(0.002, 0.026), y0=st.floats(-0.0075, 0.0075),
       radius=st.floats(4e-4, 3e-3), kind=st.sampled_from(["point", "tap"]), seed=st.integers(0, 2**16))
def test_skipping_quiet_cells_changes_no_bit_on_random_layers(zeta, h0, x0, y0, radius, kind, seed):
    """Random angle, thickness (static or spontaneous) with a little noise, disturbance and place."""
    grid = Grid2D.rectangle(length=0.03, width=0.015, cells_x=40, cells_y=20)
    problem = Problem2D(grid=grid, zeta=math.radians(zeta), friction=LAW, x_max="outflow")
    try:
        h, u, v = initial_layer_2d(grid, h0=h0,
                                   perturbation=Perturbation2D(kind=kind, x=x0, y=y0, radius=radius))
    except ConfigError as exc:  # a tap smaller than a cell between centres: refused since issue 23
        assume("covers no grains" not in str(exc) and "covers no cell" not in str(exc))
        raise
    h = h * (1 + 0.01 * np.random.default_rng(seed).random(h.shape))
    full, _ = _run("numba", problem, h, u, v, 150, skip=False)
    quiet, _ = _run("numba", problem, h, u, v, 150, skip=True)
    _assert_identical(full, quiet)


# --- The quiet cells kept from one call of advance to the next -------------------------------------
def _run_split(backend, problem, h, u, v, steps, *, forget, options=None, edit=None, reloads=None):
    """``steps`` steps in many short calls of the kernel (1, 2, 3 or 5 steps each, stopping also at every 2.5 ms,
    as callback stops do); ``forget``: each call starts afresh (the behaviour before the memo).  ``edit(call, state,
    codes, inflow, work)`` may change the state, codes or inflow table between calls; ``reloads`` (a list) collects
    the calls that resumed and reloaded edited cells.  The final state and the number of calls that resumed."""
    module, parallel = KERNELS[backend]
    params = pack_params_2d(problem, options or default_options_2d())
    codes, inflow = problem.boundary_codes, problem.inflow_table
    hh = h.copy()
    mx, my = h * u, h * v
    moved = (mx != 0) | (my != 0)
    out = np.zeros(4)
    work = kernels_numba.work_arrays(problem.grid.shape, parallel=parallel)
    t, done, calls, resumed = 0.0, 0, 0, 0
    while done < steps and t < 10.0:
        if edit is not None:
            edit(calls, (hh, mx, my), codes, inflow, work)
        if forget:
            kernels_numba.forget_quiet_cells(work)
        resumed += kernels_numba.will_resume(hh, mx, my, work, params, codes, inflow)
        if reloads is not None and kernels_numba.will_reload(hh, mx, my, work, params, codes, inflow):
            reloads.append(calls)
        k = math.floor(t / 2.5e-3) + 1
        k += 1 if k * 2.5e-3 <= t else 0  # t may lie a rounding above a stop
        t_stop = k * 2.5e-3
        t, n, status = module.advance(hh, mx, my, moved, *work, out, t, t_stop, min((1, 2, 3, 5)[calls % 4],
                                      steps - done), params, codes, inflow)
        assert status in (0, 1)
        done += n
        calls += 1
    return (t, done, hh, mx, my, moved, out), calls, resumed


@pytest.mark.parametrize("backend", list(KERNELS))
@pytest.mark.parametrize("case", list(CASES))
def test_resuming_across_calls_changes_no_bit(case, backend):
    """A run in many short calls that keep their quiet cells gives, bit for bit, the run whose every call starts
    afresh; and every call but the first resumed."""
    problem, h, u, v = _layer(**CASES[case])
    fresh, calls, resumed = _run_split(backend, problem, h, u, v, 400, forget=True)
    assert resumed == 0
    kept, calls_kept, resumed = _run_split(backend, problem, h, u, v, 400, forget=False)
    _assert_identical(fresh, kept)
    assert calls_kept == calls > 100 and resumed == calls - 1


@pytest.mark.parametrize("options", [default_options_2d(scheme="kt", reconstruction="conservative",
                                                        limiter_theta=1.0),
                                     default_options_2d(limiter="superbee")], ids=["kt-conservative", "superbee"])
def test_resuming_across_calls_changes_no_bit_with_other_schemes(options):
    problem, h, u, v = _layer()
    fresh, _, _ = _run_split("numba", problem, h, u, v, 300, forget=True, options=options)
    kept, calls, resumed = _run_split("numba", problem, h, u, v, 300, forget=False, options=options)
    _assert_identical(fresh, kept)
    assert resumed == calls - 1


def _edit_a_quiet_cell(call, state, codes, inflow, work, initial):
    """At call 30, a cell of the layer as it started, outside the cells the next stage updates (a call that resumed
    would miss it); at call 60, the last cell's cross-slope momentum 0.0 made -0.0."""
    hh, mx, my = state
    if call == 30:
        act = work[-2][0]
        ny, nx = hh.shape
        j, i = next((j, i) for j in range(ny) for i in range(nx)
                    if hh[j, i] == initial[j, i] > 0 and not act[j, 0] - 3 <= i < act[j, 1] + 3)
        hh[j, i] += 1e-5
    elif call == 60:
        at_rest = np.flatnonzero((my == 0.0) & ~np.signbit(my))
        my.flat[at_rest[-1]] = -0.0
    else:
        return False
    return True


def _edit_the_inflow(call, state, codes, inflow, work, initial):
    """At call 30 a new inflow state on x_min; at call 60, y_max shut."""
    if call == 30:
        inflow[0, 0] *= 1.5
    elif call == 60:
        codes[3] = kernels_numba.CLOSED
    else:
        return False
    return True


@pytest.mark.parametrize("backend", list(KERNELS))
@pytest.mark.parametrize("case, edit",
                         [("point retrogressive", _edit_a_quiet_cell), ("inflow sides", _edit_the_inflow)],
                         ids=["state", "inflow"])
def test_a_call_after_an_edit_gives_the_run_whose_calls_start_afresh(case, edit, backend):
    """An edit of the state (even in a cell that no stage would update, even -0.0 for 0.0) makes the next call
    reload the edited cells and update them and their stencils; a new inflow state and a shut inflow side make it
    start afresh.  Either way the run is, bit for bit, the one whose calls all start afresh."""
    problem, h, u, v = _layer(**CASES[case])
    events = []

    def editing(call, state, codes, inflow, work):
        if edit(call, state, codes, inflow, work, h):
            events.append(call)

    fresh, calls, _ = _run_split(backend, problem, h, u, v, 300, forget=True, edit=editing)
    assert events == [30, 60] and calls > 60
    reloads = []
    kept, calls_kept, resumed = _run_split(backend, problem, h, u, v, 300, forget=False, edit=editing, reloads=reloads)
    _assert_identical(fresh, kept)
    if edit is _edit_a_quiet_cell:
        assert calls_kept == calls and resumed == calls - 1 and reloads == [30, 60]
    else:
        assert calls_kept == calls and resumed == calls - 1 - 2 and reloads == []


@pytest.mark.parametrize("backend", list(KERNELS))
def test_resuming_the_default_point_failure_changes_no_bit(backend, monkeypatch):
    """The default point failure (`retrogressive simulate2d`, its 1 ms diagnostics: a call of advance per stop) at
    half the cells, to 0.2 s: the same result, the same diagnostics, bit for bit, as with every call started afresh."""
    from types import SimpleNamespace

    from retrogressive.cases2d import PointFailureCase, run_point_case
    from retrogressive.solver2d import stepper

    case = PointFailureCase(cells_x=120, cells_y=60, t_end=0.2, options=default_options_2d(backend=backend))
    real = stepper.resolve_kernels_2d
    tally = {"calls": 0, "resumed": 0}

    def wrapped(forget):
        def resolve(backend, law, params):
            kernels, ran_on, params = real(backend, law, params)

            def advance(h, mx, my, moved, *rest):
                work, (codes, inflow) = rest[:22], rest[-2:]
                if forget:
                    kernels_numba.forget_quiet_cells(work)
                tally["calls"] += 1
                tally["resumed"] += kernels_numba.will_resume(h, mx, my, work, params, codes, inflow)
                return kernels.advance(h, mx, my, moved, *rest)

            return SimpleNamespace(advance=advance), ran_on, params
        return resolve

    monkeypatch.setattr(stepper, "resolve_kernels_2d", wrapped(True))
    fresh = run_point_case(case)
    assert tally["resumed"] == 0
    calls = tally["calls"]
    tally.update(calls=0, resumed=0)
    monkeypatch.setattr(stepper, "resolve_kernels_2d", wrapped(False))
    kept = run_point_case(case)
    assert tally["calls"] == calls >= 200 and tally["resumed"] == calls - 1
    a, b = fresh.result, kept.result
    assert (a.steps, a.t, a.mass_out, a.status) == (b.steps, b.t, b.mass_out, b.status)
    for name in ("h", "u", "v", "moved"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    drop = ("wall_time", "cell_updates_per_second")
    summaries = [{k: v for k, v in r.summary().items() if k not in drop} for r in (fresh, kept)]
    assert summaries[0] == summaries[1] and summaries[0]["mobilised_area"] > 0
    for name in ("times", "front", "area", "half_width", "mass", "steps"):
        assert np.array_equal(getattr(fresh.track, name), getattr(kept.track, name), equal_nan=True), name
