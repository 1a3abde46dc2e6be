"""The time-dependent solver against the exact travelling waves of §5 (the slow verification suite).

At the default (CI) resolution Δx = 0.025 mm; ``RETROGRESSIVE_FULL=1`` runs Δx = 1/120 mm.
"""

import math

import numpy as np
import pytest

from retrogressive.cases import FailureCase, run_case
from retrogressive.exact.bounds import h0_max, h0_min
from retrogressive.exact.profile import wave_profile
from retrogressive.exact.travelling_wave import solve_wave
from retrogressive.friction import glass_ballotini_2019
from retrogressive.solver import SolverOptions
from retrogressive.solver.callbacks import failure_front

from conftest import FULL

LAW = glass_ballotini_2019()
LENGTH, LAYER_END = 0.08, 0.06
FINE_CELLS = 9600 if FULL else 3200
COARSE_CELLS = 2400 if FULL else 1600


def _h0(zeta_deg, fraction):
    """A layer a given fraction of the way from h0_min to h0_max."""
    z = math.radians(zeta_deg)
    lo, hi = float(h0_min(LAW, z)), float(h0_max(LAW, z))
    return lo + fraction * (hi - lo)


POINTS = {
    "fig7 (27.5 deg, 1 mm)": (27.5, 1.0e-3),
    "near h0_min (26.5 deg)": (26.5, None, 0.03),
    "mid-domain (28.5 deg)": (28.5, None, 0.5),
    "thick (27.0 deg)": (27.0, None, 0.6),
}


def _point(name):
    spec = POINTS[name]
    zeta_deg = spec[0]
    h0 = spec[1] if spec[1] is not None else _h0(zeta_deg, spec[2])
    return math.radians(zeta_deg), h0


# Every scheme offered, each at its most aggressive setting that the options allow.
SCHEMES = {
    "paper": SolverOptions.paper(),
    "default": SolverOptions(),
    "kt-primitive-theta2-cfl0.5": SolverOptions(scheme="kt", reconstruction="primitive", limiter_theta=2.0, cfl=0.5),
}


def _simulate(zeta, h0, cells, speed, options):
    case = FailureCase(zeta=zeta, h0=h0, friction=LAW, length=LENGTH, layer_end=LAYER_END, cells=cells,
                       t_end=0.055 / speed, output_interval=0.005, options=options)
    return run_case(case)


@pytest.fixture(scope="module", params=list(SCHEMES))
def runs(request):
    options = SCHEMES[request.param]
    out = {}
    for name in POINTS:
        zeta, h0 = _point(name)
        exact = solve_wave(LAW, zeta, h0)
        out[name] = (exact, _simulate(zeta, h0, COARSE_CELLS, exact.wave_speed, options),
                     _simulate(zeta, h0, FINE_CELLS, exact.wave_speed, options))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", list(POINTS))
def test_wave_speed_within_1_percent_and_converging(runs, name):
    exact, coarse, fine = runs[name]
    err_fine = abs(fine.wave.speed / exact.wave_speed - 1)
    err_coarse = abs(coarse.wave.speed / exact.wave_speed - 1)
    assert err_fine < 0.01, f"{name}: simulated {fine.wave.speed:.5f} m/s vs exact {exact.wave_speed:.5f} m/s"
    assert err_fine < err_coarse or err_fine < 0.002
    assert fine.wave.steadiness < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("name", list(POINTS))
def test_downstream_state_within_1_percent(runs, name):
    exact, _, fine = runs[name]
    assert fine.downstream.h_inf == pytest.approx(exact.h_inf, rel=0.01)
    assert fine.downstream.u_inf == pytest.approx(exact.u_inf, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(POINTS))
def test_profile_aligned_at_failure_point_within_2_percent_of_h0(runs, name):
    exact, _, fine = runs[name]
    ds = fine.dataset
    x = ds.x.values
    # the snapshot taken half-way through the steady window
    t_mid = 0.5 * (fine.wave.t_start + fine.wave.t_end)
    snap = ds.sel(t=t_mid, method="nearest")
    h, u = snap.h.values, snap.u.values
    x_front = failure_front(h, h * u, x, 1e-9)
    profile = wave_profile(exact)
    xi = x - x_front
    # From the static layer through the transition, up to where the exact profile is within 1 % of
    # (h0 - h_inf) of the far field; and clear of the collapse at the layer end.
    settled = profile.xi[(profile.xi > 0) & (profile.h - exact.h_inf < 0.01 * (exact.h0 - exact.h_inf))]
    xi_hi = min(settled[0] if settled.size else profile.xi_end, LAYER_END - 0.01 - x_front)
    window = (xi > -3e-3) & (xi < xi_hi)
    assert window.sum() > 100
    h_exact = np.interp(xi[window], profile.xi, profile.h, left=exact.h0)
    assert np.max(np.abs(h[window] - h_exact)) < 0.02 * exact.h0


@pytest.mark.slow
@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_fig7_case_wave_speed_is_9_1_cm_per_s(scheme):
    case = FailureCase(cells=FINE_CELLS * 100 // 80, options=SCHEMES[scheme])  # the paper's domain: 0.1 m, layer to 0.06 m
    result = run_case(case)
    assert result.wave.speed == pytest.approx(0.091, abs=0.0015)
    assert result.result.mass_balance_error < 1e-12


@pytest.mark.slow
def test_onset_is_a_jump_to_finite_speed():
    """Below h0_min no wave climbs; just inside the bounds one does, at a finite speed (fig. 12)."""
    zeta = math.radians(26.5)
    lo = float(h0_min(LAW, zeta))
    speeds = {}
    for label, h0 in (("below", 0.9 * lo), ("inside", 1.05 * lo)):
        case = FailureCase(zeta=zeta, h0=h0, friction=LAW, length=LENGTH, layer_end=LAYER_END, cells=COARSE_CELLS,
                           t_end=0.8, output_interval=0.01)
        result = run_case(case)
        track = result.dataset.front_position.values
        speeds[label] = (result.wave.speed, np.nanmin(track))
    below_speed, below_front = speeds["below"]
    inside_speed, inside_front = speeds["inside"]
    assert below_front > LAYER_END - 0.01  # failure stays at the layer end: no wave climbs
    assert not below_speed > 0.01
    assert inside_front < 0.5 * LAYER_END  # the wave climbed more than half the layer
    minimum = float(np.sqrt(9.81 * LAW.h_star(zeta) * math.cos(zeta)) * (1 - LAW.beta_star))  # (5.25)
    assert inside_speed > 0.9 * minimum
