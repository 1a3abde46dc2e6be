"""SWASHES (Delestre et al. 2013) as a test suite: the Stoker and Ritter dam breaks at ζ = 0
without friction, and the Coulomb dam break of Mangeney et al. (2000), under every scheme and
limiter θ offered: L1(h) convergence orders, and max |u| within 10 % of the exact maximum.

The exact maxima: u* of the Stoker middle state; the dry-front speed 2c₀ for Ritter and
2c₀ + m t for Mangeney.  max |u| is taken over cells with h > 1e-6 h_left (thinner cells carry
no meaningful velocity).  The schemes smear a dry front over a few cells, where the velocity
is below the front speed, so the lower bound (0.9 × exact) is asserted at the finest grid and
the upper bound (1.1 × exact: no spurious overshoot at the front) at every grid.
"""

import math

import numpy as np
import pytest

from retrogressive.errors import ConfigError
from retrogressive.exact.classical import coulomb_dam_break, stoker_star_state
from retrogressive.exact.swashes import executable, swashes_solution
from retrogressive.friction import CoulombFriction, NoFriction
from retrogressive.solver import Boundary, Grid, Problem, SolverOptions, simulate

try:
    executable()
    HAVE_SWASHES = True
except ConfigError:
    HAVE_SWASHES = False
needs_swashes = pytest.mark.skipif(not HAVE_SWASHES, reason="the swashes executable (test extra) is not installed")

CELLS = [200, 400, 800, 1600]
CONFIGS = {"paper": SolverOptions.paper()}
for _scheme in ("kt", "central-upwind"):
    for _theta in (1.0, 1.5, 2.0):
        CONFIGS[f"{_scheme}-theta{_theta:g}"] = SolverOptions(scheme=_scheme, reconstruction="primitive",
                                                              limiter_theta=_theta, cfl=0.5)
CONFIGS["default"] = SolverOptions()


def l1_rate(errors, cells):
    return -np.polyfit(np.log(cells), np.log(errors), 1)[0]


def _swashes_runs(name, options):
    errors, ratios = [], []
    for cells in CELLS:
        ref = swashes_solution(name, cells)
        c = ref.case
        grid = Grid(x_min=0.0, x_max=c.length, cells=cells)
        assert np.allclose(grid.centres, ref.x, atol=1e-6)
        problem = Problem(grid=grid, zeta=0.0, friction=NoFriction(), g=9.81, left=Boundary.OUTFLOW, right=Boundary.OUTFLOW)
        h0 = np.where(grid.centres < c.dam, c.h_left, c.h_right)
        res = simulate(problem, h_init=h0, t_end=c.t, options=options)
        assert res.t == c.t
        if name == "stoker":
            u_max = stoker_star_state(h_left=c.h_left, h_right=c.h_right, g_cos=9.81).u_m
        else:
            u_max = 2.0 * math.sqrt(9.81 * c.h_left)
        errors.append(np.sum(np.abs(res.h - ref.h)) * grid.dx)
        ratios.append(np.abs(res.u[res.h > 1e-6 * c.h_left]).max() / u_max)
    return np.array(errors), np.array(ratios)


@needs_swashes
def test_swashes_wrapper_reads_the_cases():
    stoker = swashes_solution("stoker", 100)
    assert (stoker.case.length, stoker.case.dam, stoker.case.t) == (10.0, 5.0, 6.0)
    assert (stoker.case.h_left, stoker.case.h_right) == (0.005, 0.001)
    assert stoker.x.shape == stoker.h.shape == stoker.u.shape == (100,)
    star = stoker_star_state(h_left=0.005, h_right=0.001, g_cos=9.81)
    assert stoker.u.max() == pytest.approx(star.u_m, rel=1e-5)  # SWASHES agrees with our own Stoker solver
    ritter = swashes_solution("ritter", 100)
    assert ritter.case.h_right == 0.0 and ritter.h[-1] == 0.0
    with pytest.raises(ConfigError, match="valid cases"):
        swashes_solution("thacker", 100)


@needs_swashes
@pytest.mark.parametrize("config", list(CONFIGS))
def test_stoker_converges_and_keeps_max_u(config):
    errors, ratios = _swashes_runs("stoker", CONFIGS[config])
    rate = l1_rate(errors, CELLS)
    assert np.all(np.diff(errors) < 0), errors
    assert rate > 0.85, f"Stoker L1 rate {rate:.2f}, errors {errors}"
    assert errors[-1] < 2.2e-5
    assert np.all(np.abs(ratios - 1) < 0.10), ratios


@needs_swashes
@pytest.mark.parametrize("config", list(CONFIGS))
def test_ritter_converges_and_keeps_max_u(config):
    errors, ratios = _swashes_runs("ritter", CONFIGS[config])
    rate = l1_rate(errors, CELLS)
    assert np.all(np.diff(errors) < 0), errors
    assert rate > 0.9, f"Ritter L1 rate {rate:.2f}, errors {errors}"
    assert errors[-1] < 2.5e-5
    assert np.all(ratios < 1.10), ratios  # no spurious front velocity at any resolution
    assert ratios[-1] > 0.90, ratios


@pytest.mark.parametrize("config", list(CONFIGS))
def test_mangeney_coulomb_dam_break_converges_and_keeps_max_u(config):
    zeta, delta, t = math.radians(35.0), math.radians(25.0), 0.2
    errors, ratios = [], []
    u_max = 2.0 * math.sqrt(9.81 * math.cos(zeta)) + 9.81 * math.cos(zeta) * (math.tan(zeta) - math.tan(delta)) * t
    for cells in CELLS:
        grid = Grid(x_min=-1.0, x_max=2.0, cells=cells)
        problem = Problem(grid=grid, zeta=zeta, friction=CoulombFriction(delta=delta), g=9.81,
                          left=Boundary.OUTFLOW, right=Boundary.OUTFLOW)
        res = simulate(problem, h_init=np.where(grid.centres < 0.0, 1.0, 0.0), t_end=t, options=CONFIGS[config])
        h_ex, _ = coulomb_dam_break(grid.centres, t, h_left=1.0, zeta=zeta, delta=delta, g=9.81)
        errors.append(np.sum(np.abs(res.h - h_ex)) * grid.dx)
        ratios.append(np.abs(res.u[res.h > 1e-6]).max() / u_max)
    errors, ratios = np.array(errors), np.array(ratios)
    assert l1_rate(errors, CELLS) > 0.8, errors
    assert np.all(ratios < 1.10), ratios
    assert ratios[-1] > 0.90, ratios


def test_conservative_reconstruction_refuses_theta_above_1():
    with pytest.raises(ConfigError, match="reconstruction = 'primitive'"):
        SolverOptions(reconstruction="conservative", limiter_theta=1.5)
    for bad in (0.99, 2.01, float("nan"), float("inf")):
        with pytest.raises(ConfigError, match=r"must lie in \[1, 2\]"):
            SolverOptions(limiter_theta=bad)
    with pytest.raises(ConfigError, match="valid values are 'kt', 'central-upwind'"):
        SolverOptions(scheme="roe")


def test_paper_preset_is_the_papers_configuration():
    paper = SolverOptions.paper()
    assert (paper.scheme, paper.reconstruction, paper.limiter_theta, paper.cfl) == ("kt", "conservative", 1.0, 0.25)
    assert SolverOptions.preset("paper") == paper
    assert "paper's configuration" in paper.description and "paper" not in SolverOptions().description
    with pytest.raises(ConfigError, match="valid presets"):
        SolverOptions.preset("fast")
