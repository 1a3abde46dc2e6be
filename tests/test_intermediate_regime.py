"""Fidelity across the law family: the release scale of the intermediate regime (3.7) for κ < 1.

A cell just released from rest feels the chord of (3.7) below Fr_ε = C √(Δx/h) instead of the
nearly-dynamic friction that (Fr/β*)^κ gives at any Fr > 0 when κ ≪ 1.  These tests pin the
weight's properties and check, by direct simulation, that the retrogressive wave then travels at
the exact speed (5.14) for κ = 0.1 and 10⁻³, independently of the CFL number.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retrogressive.cases import FailureCase, run_case
from retrogressive.exact import solve_wave
from retrogressive.friction import glass_ballotini_2019
from retrogressive.solver import SolverOptions
from retrogressive.solver.kernels_numpy import intermediate_weight

BETA_STAR = 0.19


@settings(max_examples=200, deadline=None)
@given(Fr=st.floats(0.0, BETA_STAR), h=st.floats(1e-5, 1e-2), kappa=st.floats(1e-3, 0.999),
       release=st.floats(1e-5, 1e-2))
def test_weight_is_the_chord_below_the_release_scale_and_the_law_above(Fr, h, kappa, release):
    fr_eps = min(release / math.sqrt(h), BETA_STAR)
    w = float(intermediate_weight(np.array(Fr), np.array(h), BETA_STAR, kappa, release))
    exact = (Fr / BETA_STAR) ** kappa
    if Fr >= fr_eps:
        assert w == exact
    else:
        assert w == pytest.approx((fr_eps / BETA_STAR) ** kappa * Fr / fr_eps, rel=1e-12)
        assert 0.0 <= w <= exact  # the chord of a concave weight lies below it: more friction, never less
    assert 0.0 <= w <= 1.0


def test_weight_is_continuous_at_the_release_scale_and_zero_at_rest():
    h, release, kappa = 1e-3, 0.35 * math.sqrt(5e-5), 1e-3
    fr_eps = release / math.sqrt(h)
    below = intermediate_weight(np.array(fr_eps * (1 - 1e-12)), np.array(h), BETA_STAR, kappa, release)
    above = intermediate_weight(np.array(fr_eps * (1 + 1e-12)), np.array(h), BETA_STAR, kappa, release)
    assert float(below) == pytest.approx(float(above), rel=1e-9)
    assert float(intermediate_weight(np.array(0.0), np.array(h), BETA_STAR, kappa, release)) == 0.0


@pytest.mark.parametrize("kappa", [1.0, 2.0])
def test_kappa_at_least_one_is_used_as_written(kappa):
    Fr = np.linspace(0, BETA_STAR, 50)
    w = intermediate_weight(Fr, np.full(50, 1e-3), BETA_STAR, kappa, 0.01)
    assert np.array_equal(w, (Fr / BETA_STAR) if kappa == 1.0 else (Fr / BETA_STAR) ** kappa)


def test_release_scale_zero_switches_it_off():
    Fr = np.linspace(0, BETA_STAR, 50)
    w = intermediate_weight(Fr, np.full(50, 1e-3), BETA_STAR, 0.01, 0.0)
    assert np.array_equal(w, (Fr / BETA_STAR) ** 0.01)


def test_release_scale_is_validated():
    from retrogressive.errors import ConfigError

    for bad in (-0.1, math.nan, math.inf, 11.0):
        with pytest.raises(ConfigError, match="release_scale"):
            SolverOptions(release_scale=bad)


def test_kappa_one_runs_are_bitwise_unchanged_by_the_release_scale():
    """The release scale never touches κ = 1: the paper's runs are exactly what they were."""
    case = FailureCase(cells=400, t_end=0.1)
    a = run_case(case)
    b = run_case(case.with_changes(options=SolverOptions(release_scale=0.0)))
    assert np.array_equal(a.result.h, b.result.h) and np.array_equal(a.result.u, b.result.u)


def _speed(kappa, cells, cfl=0.25):
    law = glass_ballotini_2019().replace(kappa=kappa)
    case = FailureCase(friction=law, cells=cells, t_end=0.4, options=SolverOptions(cfl=cfl))
    return run_case(case).wave.speed, solve_wave(law, case.zeta, case.h0).wave_speed


def test_small_kappa_front_is_not_a_grid_front():
    """Before the release scale, κ = 10⁻³ ran at 25-30 cm/s, set by the grid, on every resolution."""
    sim, exact = _speed(1e-3, 500)
    assert sim == pytest.approx(exact, rel=0.06)
    assert sim < math.sqrt(9.81 * 1e-3 * math.cos(math.radians(27.5)))  * 1.06  # never past the characteristic


@pytest.mark.slow
@pytest.mark.parametrize("kappa", [0.1, 1e-3])
def test_small_kappa_wave_speed_matches_exact_within_3_percent_at_dx_0_05_mm(kappa):
    sim, exact = _speed(kappa, 2000)  # Δx = 0.05 mm on the 0.1 m chute of fig. 7
    assert sim == pytest.approx(exact, rel=0.03)


@pytest.mark.slow
def test_small_kappa_wave_speed_does_not_depend_on_cfl():
    fast, _ = _speed(1e-3, 1000, cfl=0.25)
    slow, _ = _speed(1e-3, 1000, cfl=0.125)
    assert fast == pytest.approx(slow, rel=0.005)
