"""Static layers stay bit for bit at rest; layers above h_start yield by themselves (§4)."""

import math

import numpy as np
import pytest

from retrogressive.friction import glass_ballotini_2019
from retrogressive.solver import Boundary, Grid, Problem, SolverOptions, simulate

LAW = glass_ballotini_2019()
ZETA = math.radians(27.5)


# The rest must hold under the paper's configuration and under every scheme offered.
OPTIONS = {"paper": SolverOptions.paper(), "default": SolverOptions(),
           "kt-primitive-theta2": SolverOptions(scheme="kt", limiter_theta=2.0),
           "cu-primitive-theta2": SolverOptions(scheme="central-upwind", limiter_theta=2.0)}


def _steps_time(grid, h, n_steps, cfl, g_cos=9.81 * math.cos(ZETA)):
    """A t_end that takes at least ``n_steps`` steps of a state at rest (a = sqrt(g h cos ζ))."""
    dt = cfl * grid.dx / math.sqrt(g_cos * h.max())
    return n_steps * dt


@pytest.mark.parametrize("config", list(OPTIONS))
@pytest.mark.parametrize("left,right", [(Boundary.CLOSED, Boundary.OUTFLOW), (Boundary.PERIODIC, Boundary.PERIODIC)])
def test_uniform_layer_below_h_start_is_bitwise_static_for_1e5_steps(left, right, config):
    options = OPTIONS[config]
    grid = Grid(x_min=0.0, x_max=0.02, cells=64)
    h0 = 0.98 * float(LAW.h_start(ZETA))
    h = np.full(grid.cells, h0)
    problem = Problem(grid=grid, zeta=ZETA, friction=LAW, left=left, right=right)
    result = simulate(problem, h_init=h, t_end=_steps_time(grid, h, 100_000, options.cfl), options=options)
    assert result.steps >= 100_000
    assert np.array_equal(result.h, h)  # bit for bit
    assert np.all(result.u == 0.0)
    assert result.mass_out_right == 0.0


@pytest.mark.parametrize("config", list(OPTIONS))
@pytest.mark.parametrize("slope", [0.03, -0.02])
def test_sloping_deposit_inside_static_range_is_bitwise_static_for_1e5_steps(slope, config):
    options = OPTIONS[config]
    zeta = math.radians(26.0)
    grid = Grid(x_min=0.0, x_max=0.03, cells=90)
    x = grid.centres
    # Flat 1 mm, a ramp of surface slope dh/dx = slope over 5-25 mm, flat again: every cell's
    # driving term tan ζ - dh/dx lies inside the static range [-mu_start(h), mu_start(h)].
    h = 1.0e-3 + slope * np.clip(x - 0.005, 0.0, 0.020) + (0.4e-3 if slope < 0 else 0.0)
    assert np.all(np.abs(math.tan(zeta) - np.gradient(h, x)) < LAW.mu_start(h))
    problem = Problem(grid=grid, zeta=zeta, friction=LAW, left=Boundary.CLOSED, right=Boundary.OUTFLOW)
    result = simulate(problem, h_init=h, t_end=_steps_time(grid, h, 100_000, options.cfl, g_cos=9.81 * math.cos(zeta)),
                      options=options)
    assert result.steps >= 100_000
    assert np.array_equal(result.h, h)  # bit for bit
    assert np.all(result.u == 0.0)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_yield_exactly_at_h_start(backend):
    grid = Grid(x_min=0.0, x_max=0.01, cells=32)
    h_start = float(LAW.h_start(ZETA))
    periodic = dict(grid=grid, zeta=ZETA, friction=LAW, left=Boundary.PERIODIC, right=Boundary.PERIODIC)
    opts = SolverOptions(backend=backend)
    below = simulate(Problem(**periodic), h_init=np.full(32, 0.995 * h_start), t_end=0.05, options=opts)
    above = simulate(Problem(**periodic), h_init=np.full(32, 1.005 * h_start), t_end=0.05, options=opts)
    assert np.all(below.u == 0.0)
    assert np.all(above.u > 0.0)  # the whole layer flows by itself


def test_layer_filling_chute_without_perturbation_never_moves():
    from retrogressive.solver import initial_layer

    grid = Grid(x_min=0.0, x_max=0.05, cells=200)
    h, u = initial_layer(grid, h0=1.0e-3, layer_end=0.05)
    result = simulate(Problem(grid=grid, zeta=ZETA, friction=LAW), h_init=h, u_init=u, t_end=0.5)
    assert np.array_equal(result.h, h) and np.all(result.u == 0.0)
