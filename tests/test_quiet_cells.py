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
    for name, x, y in zip(("t", "steps", "h", "mx", "my", "moved", "out"), a, b):
        assert np.array_equal(x, y), f"{name} differs"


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
