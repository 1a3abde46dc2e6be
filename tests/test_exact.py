"""The exact retrogressive travelling wave of section 5: critical point, far field, bounds, profile, speed map."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from retrogressive.errors import DomainError, ExistenceError
from retrogressive.exact import (
    WaveSolution, angle_max, angle_min, h0_max, h0_min, max_wave_speed, min_wave_speed, solve_wave,
    wave_profile, wave_speed_map,
)
from retrogressive.exact import bounds
from retrogressive.friction import glass_ballotini_2019, pouliquen_forterre_2002

LAW = glass_ballotini_2019()
LAWS = {
    "glass_ballotini_2019": LAW,
    "kappa_1e-3": LAW.replace(kappa=1e-3),
    "pouliquen_forterre_2002": pouliquen_forterre_2002(),
    "kappa_2_beta_star_0.25": LAW.replace(kappa=2.0, beta_star=0.25),
}
RAD = math.radians
ANGLE_LO, ANGLE_HI = RAD(21.3), RAD(36.7)  # inside (zeta1, zeta4) = (21.16, 36.76) deg


def layer_in_domain(law, zeta: float, s: float) -> float:
    """A layer thickness at fraction s in [0, 1) of [h0_min, h0_max); the unbounded case is cut at 4 h0_min + 1 mm."""
    lo, hi = h0_min(law, zeta), h0_max(law, zeta)
    if not math.isfinite(hi):
        hi = 4 * lo + 1e-3
    return lo + s * (hi - lo)


law_names = st.sampled_from(sorted(LAWS))
angles = st.floats(min_value=ANGLE_LO, max_value=ANGLE_HI)
fractions = st.floats(min_value=0.0, max_value=0.999)


def gravity_speed(law, zeta, h):
    return np.sqrt(law.g * h * np.cos(zeta))


# ---------------------------------------------------------------------------- the critical point (5.7)-(5.15)
@settings(deadline=None, max_examples=150)
@given(name=law_names, zeta=angles, s=fractions)
def test_critical_point_relations(name, zeta, s):
    law = LAWS[name]
    h0 = layer_in_domain(law, zeta, s)
    assume(h0 > 0)
    sol = solve_wave(law, zeta, h0)
    c_c = gravity_speed(law, zeta, sol.h_c)
    assert sol.u_w < 0 and sol.wave_speed == -sol.u_w
    assert sol.u_w == pytest.approx(sol.u_c - c_c, rel=1e-12)              # (5.14): u_w = c- at h_c
    assert sol.u_c == pytest.approx(sol.Fr_c * c_c, rel=1e-12, abs=1e-300)  # (5.11)
    assert h0 == pytest.approx(sol.h_c / (1.0 - sol.Fr_c), rel=1e-12)       # (5.15)
    assert sol.h_c == pytest.approx((sol.u_w ** 2 * h0 ** 2 / (law.g * math.cos(zeta))) ** (1 / 3), rel=1e-12)  # (5.7)
    assert 0.0 <= sol.Fr_c <= law.beta_star * (1 + 1e-12)                   # intermediate regime
    if sol.Fr_c > 1e-300:
        # S(h_c, Fr_c) = 0 (5.10), checked with the law's own friction coefficient
        assert float(law.net_acceleration(sol.h_c, sol.Fr_c, zeta)) == pytest.approx(0.0, abs=1e-12)
    else:
        # kappa << 1: Fr_c = beta* ratio^(1/kappa) underflows (to a subnormal or 0), so h_c = h0 exactly
        assert law.kappa < 1e-2 and sol.h_c == h0


@settings(deadline=None, max_examples=150)
@given(name=law_names, zeta=st.floats(min_value=ANGLE_LO, max_value=RAD(33.5)), s=fractions)
def test_far_field_is_steady_and_conserves_mass(name, zeta, s):
    law = LAWS[name]
    sol = solve_wave(law, zeta, layer_in_domain(law, zeta, s))
    assert sol.has_far_field
    flux = -sol.u_w * sol.h0                                                 # (5.3)
    assert sol.h_c * (sol.u_c - sol.u_w) == pytest.approx(flux, rel=1e-12)
    assert sol.h_inf * (sol.u_inf - sol.u_w) == pytest.approx(flux, rel=1e-12)   # (5.17)
    assert sol.flux == pytest.approx(flux, rel=1e-15)
    assert sol.Fr_inf == pytest.approx(sol.u_inf / gravity_speed(law, zeta, sol.h_inf), rel=1e-12)
    assert sol.Fr_inf >= law.beta_star * (1 - 1e-9)                        # dynamic regime
    assert float(law.net_acceleration(sol.h_inf, sol.Fr_inf, zeta)) == pytest.approx(0.0, abs=1e-12)  # (5.16)
    assert float(law.h_star(zeta)) * (1 - 1e-9) <= sol.h_inf <= sol.h_c * (1 + 1e-12)


@settings(deadline=None, max_examples=60)
@given(zeta=st.floats(min_value=RAD(25.3), max_value=RAD(36.7)))
def test_thickest_layer_gives_fastest_wave(zeta):
    """h0 -> h0_max: h_c -> h_start, u_c -> 0 and |u_w| -> sqrt(g h_start cos) (5.24)."""
    sol = solve_wave(LAW, zeta, h0_max(LAW, zeta) * (1 - 1e-10))
    assert sol.wave_speed == pytest.approx(max_wave_speed(LAW, zeta), rel=1e-7)
    assert sol.Fr_c < 1e-8


@settings(deadline=None, max_examples=60)
@given(zeta=st.floats(min_value=RAD(21.3), max_value=RAD(33.5)))
def test_thinnest_layer_gives_slowest_wave(zeta):
    """h0 -> h0_min: h_c -> h*, Fr_c -> beta* and |u_w| -> (1 - beta*) sqrt(g h* cos) (5.25), for kappa = 1."""
    sol = solve_wave(LAW, zeta, h0_min(LAW, zeta) * (1 + 1e-10))
    h_star = float(LAW.h_star(zeta))
    assert sol.wave_speed == pytest.approx(min_wave_speed(LAW, zeta), rel=1e-7)
    assert sol.wave_speed == pytest.approx((1 - LAW.beta_star) * gravity_speed(LAW, zeta, h_star), rel=1e-7)
    assert sol.h_c == pytest.approx(h_star, rel=1e-7)
    assert sol.h_inf == pytest.approx(h_star, rel=1e-6)


def test_exactly_h0_min_is_allowed():
    zeta = RAD(26.5)
    sol = solve_wave(LAW, zeta, h0_min(LAW, zeta))
    assert sol.Fr_c == pytest.approx(LAW.beta_star, rel=1e-9)


@settings(deadline=None, max_examples=60)
@given(zeta=angles, s=st.floats(min_value=0.02, max_value=0.999))
def test_pouliquen_forterre_interpolation_gives_sqrt_g_h0(zeta, s):
    """kappa = 1e-3: Fr_c is tiny, h_c ~ h0 and |u_w| ~ sqrt(g h0 cos zeta) (5.23)."""
    law = LAWS["kappa_1e-3"]
    h0 = layer_in_domain(law, zeta, s)
    assume(h0 > 0)
    sol = solve_wave(law, zeta, h0)
    assert sol.wave_speed == pytest.approx(gravity_speed(law, zeta, h0), rel=1e-4)


@pytest.mark.parametrize("h0", [0.63e-3, 0.95e-3])
def test_wave_speed_trend_with_angle(h0):
    """Figure 12/13: at fixed h0 |u_w| increases with zeta for kappa = 1, decreases slightly for kappa = 1e-3."""
    zeta = np.linspace(angle_min(LAW, h0), angle_max(LAW, h0), 41)[1:-1]
    linear = np.array([solve_wave(LAW, z, h0).wave_speed for z in zeta])
    steep = np.array([solve_wave(LAWS["kappa_1e-3"], z, h0).wave_speed for z in zeta])
    assert np.all(np.diff(linear) > 0)
    assert np.all(np.diff(steep) < 0)
    assert (steep[0] - steep[-1]) / steep[0] < 0.02


def test_wave_speed_increases_with_layer_for_kappa_1():
    zeta = RAD(26.5)
    h0 = np.linspace(h0_min(LAW, zeta), h0_max(LAW, zeta), 50)[:-1]
    speeds = [solve_wave(LAW, zeta, h).wave_speed for h in h0]
    assert np.all(np.diff(speeds) > 0)


def test_steep_slope_has_no_far_field():
    """zeta2 < zeta < zeta4: the wave exists but the flow thins indefinitely (section 5.2)."""
    zeta = RAD(35.0)
    assert h0_min(LAW, zeta) == 0.0
    sol = solve_wave(LAW, zeta, 0.03e-3)
    assert not sol.has_far_field
    assert math.isnan(sol.h_inf) and math.isnan(sol.u_inf) and math.isnan(sol.Fr_inf)
    assert "thins indefinitely" in sol.note
    assert sol.u_w == pytest.approx(sol.u_c - gravity_speed(LAW, zeta, sol.h_c), rel=1e-12)
    assert math.isnan(sol.surface_velocity(2.45))
    data = sol.to_dict()
    assert data["h_inf"] is None and data["Fr_inf"] is None
    json.dumps(data, allow_nan=False)


def test_to_dict_keys_and_json():
    sol = solve_wave(LAW, RAD(27.5), 1e-3)
    data = sol.to_dict()
    assert {"h0", "angle_deg", "h_c", "Fr_c", "u_c", "u_w", "h_inf", "u_inf", "Fr_inf", "wave_speed"} <= set(data)
    assert data["angle_deg"] == pytest.approx(27.5)
    assert data["wave_speed"] == sol.wave_speed
    json.dumps(data, allow_nan=False)
    below_zeta3 = solve_wave(LAW, RAD(24.0), 2e-3)
    assert below_zeta3.h0_max == math.inf and below_zeta3.to_dict()["h0_max"] is None


# ---------------------------------------------------------------------------- errors
@pytest.mark.parametrize("h0", [-1e-3, 0.0, float("nan"), float("inf")])
def test_bad_layer_raises_domain_error_naming_value(h0):
    with pytest.raises(DomainError, match=f"h0 = {h0!r}"):
        solve_wave(LAW, RAD(27.5), h0)


@pytest.mark.parametrize("angle_deg", [21.0, 21.16, 36.76, 40.0, float("nan")])
def test_angle_outside_range_raises_domain_error_naming_range(angle_deg):
    with pytest.raises(DomainError, match=r"\(zeta1, zeta4\) = \(21\.16, 36\.7555\) deg") as info:
        solve_wave(LAW, RAD(angle_deg), 1e-3)
    assert not isinstance(info.value, ExistenceError)


@pytest.mark.parametrize("h0", [0.3e-3, 1.2e-3, 1.1451072359111368e-3])
def test_layer_outside_bounds_raises_existence_error(h0):
    zeta = RAD(27.5)
    with pytest.raises(ExistenceError) as info:
        solve_wave(LAW, zeta, h0)
    err = info.value
    assert err.h0_min == h0_min(LAW, zeta) and err.h0_max == h0_max(LAW, zeta)
    message = str(err)
    assert "27.5 deg" in message and f"{err.h0_min * 1e3:.6g} mm" in message and f"{err.h0_max * 1e3:.6g} mm" in message
    assert isinstance(err, DomainError)


def test_non_decreasing_intermediate_regime_is_rejected():
    odd = LAW.replace(zeta3=RAD(21.2), beta_star=0.9)
    with pytest.raises(DomainError, match="velocity-decreasing"):
        solve_wave(odd, RAD(30.0), 0.1e-3)


# ---------------------------------------------------------------------------- bounds (5.18)-(5.25)
def test_bounds_are_vectorised():
    zeta = np.radians([22.0, 24.0, 26.5, 30.0, 35.0])
    lo, hi = h0_min(LAW, zeta), h0_max(LAW, zeta)
    assert lo.shape == hi.shape == (5,)
    assert np.isinf(hi[:2]).all() and np.isfinite(hi[2:]).all() and lo[-1] == 0.0
    assert np.all(lo < hi)
    assert isinstance(h0_min(LAW, RAD(26.5)), float)
    h0 = np.array([0.5e-3, 1e-3])
    assert angle_min(LAW, h0).shape == angle_max(LAW, h0).shape == (2,)
    assert min_wave_speed(LAW, zeta)[-1] == 0.0 and np.isinf(max_wave_speed(LAW, zeta)[0])
    with pytest.raises(DomainError, match="zeta1, zeta4"):
        h0_min(LAW, np.radians([26.0, 20.0]))
    with pytest.raises(DomainError, match="h0 = -1.0"):
        angle_min(LAW, -1.0)


@settings(deadline=None, max_examples=100)
@given(h0=st.floats(min_value=2e-5, max_value=5e-3))
def test_angle_bounds_invert_thickness_bounds(h0):
    """(5.20)-(5.21) are the inverses of (5.18)-(5.19)."""
    lo, hi = angle_min(LAW, h0), angle_max(LAW, h0)
    assert LAW.zeta1 < lo < LAW.zeta2 and LAW.zeta3 < hi < LAW.zeta4
    assert h0_min(LAW, lo) == pytest.approx(h0, rel=1e-9)
    assert h0_max(LAW, hi) == pytest.approx(h0, rel=1e-9)


# ---------------------------------------------------------------------------- the profile (5.4)-(5.9)
def _segments(profile, xi_lo, xi_hi):
    """Indices of the flowing grid strictly between two kinks of the profile."""
    return np.flatnonzero((profile.xi > xi_lo) & (profile.xi < xi_hi))


def _check_profile(law, sol, profile):
    xi, h, u = profile.xi, profile.h, profile.u
    assert np.all(np.diff(xi) > 0)
    assert np.all(np.diff(h) <= 0)
    static = xi < 0
    assert static.any() and np.all(h[static] == sol.h0) and np.all(u[static] == 0)
    assert profile.h[xi == 0][0] == sol.h0
    assert np.interp(profile.xi_critical, xi, h) == pytest.approx(sol.h_c, rel=1e-9)

    flowing = xi >= 0
    assert h[flowing] * (u[flowing] - sol.u_w) == pytest.approx(-sol.u_w * sol.h0, rel=1e-12)     # (5.3)
    cos_zeta = math.cos(sol.zeta)
    assert np.allclose(profile.Fr, np.abs(u) / np.sqrt(law.g * h * cos_zeta), rtol=1e-14)
    S = law.net_acceleration(h[flowing], profile.Fr[flowing], sol.zeta)

    # (5.8) with the law's own friction, away from the removable singularity at h_c
    away = np.abs(h[flowing] - sol.h_c) > 1e-4 * sol.h_c
    rhs = S[away] / (1.0 - (sol.h_c / h[flowing][away]) ** 3)
    assert np.allclose(profile.dh_dxi[flowing][away], rhs, rtol=1e-9, atol=1e-12 * np.max(np.abs(rhs)))

    # Differentiate the dense output by central differences on each smooth piece, between the
    # kinks at the failure point (friction jumps to static) and at Fr = beta* (mu has a corner).
    ends = [profile.xi_end]
    kinks = [0.0] + ([profile.xi_beta_star] if np.isfinite(profile.xi_beta_star) else []) + ends
    scale = np.max(np.abs(profile.dh_dxi))
    for lo, hi in zip(kinks[:-1], kinks[1:]):
        step = 1e-5 * (hi - lo)
        x = np.linspace(lo, hi, 203)[1:-1]
        x = x[np.abs(x - profile.xi_critical) > 10 * step]
        y = profile.thickness(x)
        dh = (profile.thickness(x + step) - profile.thickness(x - step)) / (2 * step)
        du = (profile.velocity(x + step) - profile.velocity(x - step)) / (2 * step)
        S_x = law.net_acceleration(y, np.abs(profile.velocity(x)) / np.sqrt(law.g * y * cos_zeta), sol.zeta)
        assert np.allclose(dh, S_x / (1.0 - (sol.h_c / y) ** 3), rtol=1e-6, atol=4e-6 * scale)         # (5.8)
        # momentum (5.2): (u - u_w) du/dxi + g cos dh/dxi = g S cos
        residual = (profile.velocity(x) - sol.u_w) * du + law.g * cos_zeta * (dh - S_x)
        assert np.max(np.abs(residual)) < 4e-6 * law.g * cos_zeta * scale
    assert np.array_equal(profile.thickness(profile.xi), profile.h)


@settings(deadline=None, max_examples=12)
@given(zeta=st.floats(min_value=RAD(22.0), max_value=RAD(33.3)), s=st.floats(min_value=0.01, max_value=0.99))
def test_profile_solves_the_travelling_wave_equations(zeta, s):
    sol = solve_wave(LAW, zeta, layer_in_domain(LAW, zeta, s))
    profile = wave_profile(sol, n_points=6000)
    _check_profile(LAW, sol, profile)
    assert profile.h[-1] == pytest.approx(sol.h_inf, rel=1.001e-6)
    assert profile.h[-1] >= sol.h_inf
    assert np.interp(profile.xi_beta_star, profile.xi, profile.Fr) == pytest.approx(LAW.beta_star, rel=1e-6)
    assert 0 < profile.xi_critical < profile.xi_beta_star < profile.xi_end


def test_profile_from_law_and_options():
    zeta, h0 = RAD(27.5), 1e-3
    profile = wave_profile(LAW, zeta, h0, static_length=5e-3, far_field_rtol=1e-3, n_points=500)
    assert profile.xi[0] == pytest.approx(-5e-3)
    assert profile.h[-1] == pytest.approx(profile.h_inf, rel=1.001e-3)
    assert profile.solution == solve_wave(LAW, zeta, h0)
    capped = wave_profile(LAW, zeta, h0, xi_max=1e-3)
    assert capped.xi[-1] == pytest.approx(1e-3, rel=1e-9)
    with pytest.raises(TypeError):
        wave_profile(LAW, zeta)
    with pytest.raises(DomainError, match="static_length"):
        wave_profile(LAW, zeta, h0, static_length=-1.0)


def test_profile_without_far_field_thins_to_xi_max():
    sol = solve_wave(LAW, RAD(35.0), 0.03e-3)
    profile = wave_profile(sol, xi_max=0.05, n_points=4000)
    assert profile.xi[-1] == pytest.approx(0.05, rel=1e-9)
    assert np.all(np.diff(profile.h) <= 0)
    assert profile.h[-1] < 0.5 * sol.h_c
    assert profile.Fr[-1] > LAW.beta_star and math.isnan(profile.h_inf)
    _check_profile(LAW, sol, profile)


@pytest.mark.parametrize("name", ["kappa_1e-3", "pouliquen_forterre_2002", "kappa_2_beta_star_0.25"])
def test_profile_for_other_laws(name):
    law = LAWS[name]
    sol = solve_wave(law, RAD(27.5), 0.8e-3)
    profile = wave_profile(sol)
    assert np.all(np.diff(profile.xi) > 0) and np.all(np.diff(profile.h) <= 0)
    assert profile.h[-1] == pytest.approx(sol.h_inf, rel=1.001e-6)
    assert profile.h[profile.xi == 0][0] == sol.h0


# ---------------------------------------------------------------------------- the speed map (figure 13)
ZETA_GRID = np.radians(np.linspace(20.0, 38.0, 61))
H0_GRID = np.geomspace(0.02e-3, 12e-3, 53)


@pytest.mark.parametrize("name", sorted(LAWS))
def test_speed_map_backends_agree_and_match_solve_wave(name):
    law = LAWS[name]
    fast = wave_speed_map(law, ZETA_GRID, H0_GRID, backend="numba")
    twin = wave_speed_map(law, ZETA_GRID, H0_GRID, backend="numpy")
    assert fast.shape == (H0_GRID.size, ZETA_GRID.size)
    assert np.array_equal(fast > 0, twin > 0)
    assert np.allclose(twin, fast, rtol=1e-12, atol=0)
    for i, h0 in enumerate(H0_GRID):
        for j, zeta in enumerate(ZETA_GRID):
            try:
                expected = solve_wave(law, zeta, h0).wave_speed
            except DomainError:  # outside (zeta1, zeta4) or outside [h0_min, h0_max): 0 by convention
                expected = 0.0
            assert fast[i, j] == pytest.approx(expected, rel=1e-12, abs=0)


def test_speed_map_is_zero_outside_bounds():
    speeds = wave_speed_map(LAW, ZETA_GRID, H0_GRID)
    valid = (ZETA_GRID > LAW.zeta1) & (ZETA_GRID < LAW.zeta4)
    assert np.all(speeds[:, ~valid] == 0)
    lo = bounds.h0_min(LAW, ZETA_GRID[valid])
    hi = bounds.h0_max(LAW, ZETA_GRID[valid])
    inside = (H0_GRID[:, None] >= lo) & (H0_GRID[:, None] < hi)
    assert np.all(speeds[:, valid][~inside] == 0) and np.all(speeds[:, valid][inside] > 0)


def test_speed_map_validates_input():
    with pytest.raises(DomainError, match="backend"):
        wave_speed_map(LAW, ZETA_GRID, H0_GRID, backend="fortran")
    with pytest.raises(DomainError, match="h0_grid"):
        wave_speed_map(LAW, ZETA_GRID, [1e-3, -1e-3])
    with pytest.raises(DomainError, match="zeta_grid"):
        wave_speed_map(LAW, [RAD(95.0)], H0_GRID)


def test_solution_type():
    assert isinstance(solve_wave(LAW, RAD(27.5), 1e-3), WaveSolution)


@pytest.mark.parametrize("angle_deg,h0_mm", [(27.5, 1.0), (27.5, 0.3), (27.5, 2.0), (25.0, 0.9), (32.0, 0.15),
                                             (20.0, 1.0), (21.0, 3.0), (37.0, 1.0), (40.0, 0.3)])
def test_prediction_for_a_law_of_ones_own_matches_the_preset_closed_forms(angle_deg, h0_mm):
    """The preset written as plain functions (examples/preset_as_own_law.py) is predicted by root finding on its own
    mu; the preset by the closed forms (5.18)-(5.19) and (5.14)-(5.17): the same outcome, bounds and wave."""
    import runpy
    from pathlib import Path

    from retrogressive.exact.prediction import predict_outcome
    from retrogressive.friction import glass_ballotini_2019

    own = runpy.run_path(str(Path(__file__).resolve().parents[1] / "examples" / "preset_as_own_law.py"))["FUNCTIONS"]
    zeta, h0 = math.radians(angle_deg), h0_mm * 1e-3
    a, b = predict_outcome(own, zeta, h0), predict_outcome(glass_ballotini_2019(), zeta, h0)
    assert a.outcome == b.outcome, (a.reason, b.reason)
    for name in ("wave_speed", "h0_min", "h_start", "h_inf", "u_inf"):
        x, y = getattr(a, name), getattr(b, name)
        assert (math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, rel=1e-9), name


def test_prediction_for_a_law_that_fails_where_it_was_not_made_is_none_not_an_error():
    """The bounds are searched on h from 1 nm to 100 m: a law that raises beyond its calibration gives no prediction
    (the run it follows stands), with the reason."""
    import runpy
    from pathlib import Path

    import numpy as np

    from retrogressive.exact.prediction import predict_outcome
    from retrogressive.friction import CallableFriction

    own = runpy.run_path(str(Path(__file__).resolve().parents[1] / "examples" / "preset_as_own_law.py"))["FUNCTIONS"]

    def picky(f):
        def g(h, *rest):
            if np.any(np.asarray(h) > 1.0):
                raise ValueError("calibrated for h <= 1 m only")
            return f(h, *rest)
        return g

    law = CallableFriction(mu_function=picky(own.mu), mu_start_function=picky(own.mu_start), name="picky")
    pred = predict_outcome(law, math.radians(24.0), 1e-3)  # below zeta3 h_start is infinite: the search reaches 100 m
    assert pred.outcome is None and "ValueError" in pred.reason and "calibrated" in pred.reason
