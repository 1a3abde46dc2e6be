"""Diagnostics that cannot be fooled: the steady front fit, h∞/ū∞ in the uniform region, outcomes.

Synthetic front tracks pin each rule of :func:`measure_wave_speed` (steady, stalled, boundary,
arrested, accelerating); simulated runs of the fig. 7 case check that the speed does not depend
on ``t_end`` and that h∞ does not depend on the perturbation.
"""

import math

import numpy as np
import pytest

from retrogressive.analysis.diagnostics import downstream_state, measure_wave_speed
from retrogressive.analysis.outcome import OUTCOMES
from retrogressive.exact.prediction import predict_outcome
from retrogressive.cases import FailureCase, run_case
from retrogressive.exact import h0_max, h0_min, solve_wave
from retrogressive.friction import glass_ballotini_2019
from retrogressive.solver import Perturbation, SolverOptions

T = np.arange(0.0, 0.8, 5e-4)
LAW = glass_ballotini_2019()


def _front(t, speed=0.09, x_start=0.06, t_form=0.01):
    x = np.where(t >= t_form, x_start - speed * (t - t_form), np.nan)
    return np.where(np.isnan(x) | (x > 0.0), x, 0.0005)  # held at the wall once it arrives


def test_steady_track_gives_its_speed_and_window():
    fit = measure_wave_speed(T, _front(T))
    assert fit.found and fit.speed == pytest.approx(0.09, rel=1e-9)
    assert fit.front_reached_boundary and fit.t_end < fit.t_boundary < 0.68 < T[-1]
    assert fit.reason == ""


def test_speed_ignores_the_boundary_held_part_of_the_track():
    long_t = np.arange(0.0, 3.0, 5e-4)
    a = measure_wave_speed(T, _front(T))
    b = measure_wave_speed(long_t, _front(long_t))
    assert b.speed == pytest.approx(a.speed, rel=1e-12) and b.t_end < 0.7


def test_stalled_then_climbing_front_is_fitted_after_the_stall_only():
    """The old fit ran over a stall (0.06-0.21 s) and reported 3.2 cm/s; the steady part is after it."""
    t = np.arange(0.0, 0.3, 5e-4)
    x = np.where(t < 0.06, 0.028 - 0.02 * t, np.where(t < 0.21, 0.0268, 0.0268 - 0.09 * (t - 0.21)))
    fit = measure_wave_speed(t, x)
    assert fit.found and fit.speed == pytest.approx(0.09, rel=1e-6) and fit.t_start >= 0.21
    short = measure_wave_speed(t[t < 0.24], x[t < 0.24])  # only 2.7 mm of climb after the stall
    assert not short.found and math.isnan(short.speed)


def test_arrested_front_is_not_a_wave():
    x = np.maximum(0.06 - 0.05 * T, 0.045)  # climbs 15 mm, then stops for good
    fit = measure_wave_speed(T, x)
    assert fit.arrested and not fit.found and "stopped" in fit.reason


def test_front_that_never_climbs():
    fit = measure_wave_speed(T, np.full(T.size, 0.06))
    assert not fit.found and "did not climb" in fit.reason
    fit = measure_wave_speed(T, np.full(T.size, np.nan))
    assert not fit.found and "nothing moved" in fit.reason


def test_accelerating_front_has_no_steady_speed():
    x = 0.06 - 0.5 * 0.4 * T**2
    fit = measure_wave_speed(T, np.where(x > 0, x, np.nan))
    assert not fit.found and "never at a steady speed" in fit.reason


def test_downstream_state_takes_the_plateau_not_the_transition_or_the_flow_front():
    x = np.linspace(0, 0.1, 2001)
    x_front = 0.03
    h = np.where(x < x_front, 1e-3, 0.74e-3 + 0.26e-3 * np.exp(-(x - x_front) / 2e-3))
    h = np.where(x > 0.07, h * np.exp(-(x - 0.07) / 3e-3), h)  # the released flow thins out at its front
    u = np.where(x < x_front, 0.0, 0.0315 * (1 - np.exp(-(x - x_front) / 2e-3)) + 1e-6)
    state = downstream_state(x, h, u, x_front=x_front)
    assert state.found and state.h_inf == pytest.approx(0.74e-3, rel=0.01)
    assert x_front + 5e-3 < state.x_from < state.x_to <= 0.0705


def test_downstream_state_refuses_a_flow_without_plateau():
    x = np.linspace(0, 0.1, 2001)
    h = np.where(x < 0.03, 1e-3, 1e-3 * np.exp(-(x - 0.03) / 5e-3))
    u = np.where(x < 0.03, 0.0, 0.05 * (x - 0.03) / 0.07 + 1e-6)
    state = downstream_state(x, h, u, x_front=0.03)
    assert not state.found and "no uniform region" in state.reason


# --- simulated runs (fig. 7 case at dx = 0.1 mm)

@pytest.fixture(scope="module")
def exact7():
    return solve_wave(LAW, math.radians(27.5), 1e-3)


@pytest.mark.parametrize("t_end", [1.0, 3.0])
def test_simulated_speed_does_not_depend_on_t_end(t_end):
    ref = run_case(FailureCase(cells=1000, t_end=0.6)).wave
    fit = run_case(FailureCase(cells=1000, t_end=t_end)).wave
    assert fit.front_reached_boundary and fit.found
    assert fit.speed == pytest.approx(ref.speed, rel=0.01)


@pytest.mark.parametrize("kind", ["none", "ruler", "tap", "bump"])
def test_h_inf_does_not_depend_on_the_perturbation(kind, exact7):
    # t_end 0.6 s: long enough for the bump's stalled start to give way to the steady wave.
    # The paper's numerics, for which the 2 % was set: with the bump the uniform region found at
    # 0.6 s is short (x = 15-27 mm) and h_inf lies +1.9 % (paper, dx 0.1 mm), +2.2 % (paper,
    # 0.05 mm), +2.2 % / +2.5 % (default, 0.1 / 0.05 mm) from the exact value: the error grows
    # with resolution for every scheme, so it is the bump's transient, not the scheme (issue 10).
    result = run_case(FailureCase(cells=1000, t_end=0.6, perturbation=Perturbation(kind=kind),
                                  options=SolverOptions.paper()))
    assert result.wave.found, result.wave.reason
    assert result.downstream.h_inf == pytest.approx(exact7.h_inf, rel=0.02)
    assert result.downstream.u_inf == pytest.approx(exact7.u_inf, rel=0.03)


def test_summary_puts_the_exact_prediction_beside_the_simulation(exact7):
    s = run_case(FailureCase(cells=500, t_end=0.4)).summary()
    assert s["outcome"] == s["predicted_outcome"] == "retrogressive"
    assert s["exact_wave_speed"] == pytest.approx(exact7.wave_speed)
    assert s["exact_h_inf"] == pytest.approx(exact7.h_inf) and s["exact_u_inf"] == pytest.approx(exact7.u_inf)
    assert s["h0_min"] == pytest.approx(h0_min(LAW, math.radians(27.5)))
    assert s["h_start"] == pytest.approx(h0_max(LAW, math.radians(27.5)))
    assert s["wave_speed"] == pytest.approx(exact7.wave_speed, rel=0.03)


# --- outcomes near each boundary of the existence domain (26.5 deg)

ZETA = math.radians(26.5)
LO, HI = float(h0_min(LAW, ZETA)), float(h0_max(LAW, ZETA))


@pytest.mark.parametrize("h0,expected", [(0.85 * LO, "downslope"), (1.15 * LO, "retrogressive"),
                                         (0.97 * HI, "retrogressive"), (1.03 * HI, "spontaneous")])
def test_prediction_near_each_boundary(h0, expected):
    assert predict_outcome(LAW, ZETA, h0).outcome == expected


@pytest.mark.parametrize("h0,expected", [(0.85 * LO, "downslope"), (1.15 * LO, "retrogressive"),
                                         (1.03 * HI, "spontaneous")])
def test_simulated_outcome_near_each_boundary(h0, expected):
    result = run_case(FailureCase(zeta=ZETA, h0=h0, cells=500, t_end=0.8))
    s = result.summary()
    assert s["outcome"] in OUTCOMES
    assert s["outcome"] == expected, s["outcome_reason"]
    if expected != "retrogressive":
        assert s["wave_speed"] is None and s["wave_speed_reason"]
        assert s["h_inf"] is None and s["h_inf_reason"]


def test_static_when_nothing_moves():
    s = run_case(FailureCase(length=0.06, layer_end=0.06, cells=300, t_end=0.1)).summary()
    assert s["outcome"] == "static" and s["predicted_outcome"] == "static"
    assert s["wave_speed"] is None


def test_prediction_outside_the_angle_range():
    assert predict_outcome(LAW, math.radians(37.0), 1e-3).outcome == "spontaneous"
    assert predict_outcome(LAW, math.radians(20.0), 1e-3).outcome == "static"
    from retrogressive.friction import CoulombFriction

    # Coulomb friction (a law without the preset's closed forms, predicted by root finding on its own mu): above its
    # angle no layer holds, below it every flow stops; neither has a retrogressive wave
    coulomb = CoulombFriction.from_degrees(25.0)
    pred = predict_outcome(coulomb, math.radians(27.5), 1e-3)
    assert pred.outcome == "spontaneous" and "no layer is static" in pred.reason and math.isnan(pred.wave_speed)
    pred = predict_outcome(coulomb, math.radians(24.0), 1e-3)
    assert pred.outcome == "static" and "every flow stops" in pred.reason and math.isnan(pred.wave_speed)
