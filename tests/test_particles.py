"""Particle paths through simulated fields (retrogressive.analysis.particles) and the profile (4.1)-(4.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import trapezoid

from retrogressive.analysis.particles import BilinearField, track_particles
from retrogressive.analysis.velocity_profile import (
    DEFAULT_LAMBDA, lambda_from_ratio, surface_to_mean_ratio, velocity_at_depth,
)
from retrogressive.cases import FailureCase, run_case
from retrogressive.errors import DomainError


def uniform_flow(u_mean: float = 0.03, h: float = 7e-4, length: float = 0.1, cells: int = 100,
                 t_end: float = 0.5, snapshots: int = 26) -> xr.Dataset:
    """A steady uniform flow stored like a simulation (periodic chute, constant h and ū)."""
    x = (np.arange(cells) + 0.5) * length / cells
    t = np.linspace(0.0, t_end, snapshots)
    return xr.Dataset(
        {"h": (("t", "x"), np.full((t.size, x.size), h)), "u": (("t", "x"), np.full((t.size, x.size), u_mean))},
        coords={"t": t, "x": x}, attrs={"velocity_profile_lambda": DEFAULT_LAMBDA},
    )


@pytest.fixture(scope="module")
def coarse_failure() -> xr.Dataset:
    """The paper's fig. 7 case at 400 cells (a fraction of a second to simulate)."""
    return run_case(FailureCase(cells=400, output_interval=0.005)).dataset


# ------------------------------------------------------------------------- velocity profile (4.1)-(4.2)
def test_lambda_from_paper_ratio():
    # Sec. 4: u_s/u = 2.7 "and hence lambda = 2.45"; 2.7 is rounded (8.5/3.2 = 2.66), so 1 %.
    assert lambda_from_ratio(2.7) == pytest.approx(2.45, rel=1e-2)
    assert lambda_from_ratio(surface_to_mean_ratio(2.45)) == pytest.approx(2.45, rel=1e-12)


def test_lambda_of_a_plug_flow_is_zero_and_below_it_is_refused():
    assert lambda_from_ratio(1.0) == 0.0 and surface_to_mean_ratio(0.0) == 1.0  # the two ends of (4.2) meet
    for bad in (0.999, float("nan"), -1.0):
        with pytest.raises(DomainError, match=r"outside \[1, 500\]"):
            lambda_from_ratio(bad)


def test_surface_ratio_matches_profile():
    lam = DEFAULT_LAMBDA
    assert surface_to_mean_ratio(lam) == pytest.approx(lam * math.exp(lam) / (math.exp(lam) - 1.0), rel=1e-14)
    assert float(velocity_at_depth(1.0, 1.0, lam)) == pytest.approx(surface_to_mean_ratio(lam), rel=1e-14)
    # the depth average of (4.1) is u_mean
    z = np.linspace(0.0, 1.0, 20001)
    assert trapezoid(velocity_at_depth(1.0, z, lam), z) == pytest.approx(1.0, rel=1e-8)
    assert surface_to_mean_ratio(lam) == pytest.approx(2.7, abs=0.05)


# ------------------------------------------------------------------------- interpolation
def test_bilinear_field_is_exact_for_bilinear_data():
    t = np.array([0.0, 0.1, 0.3])
    x = np.linspace(0.0, 1.0, 11)
    T, X = np.meshgrid(t, x, indexing="ij")
    field = BilinearField(t, x, 2.0 + 3.0 * T + 5.0 * X + 7.0 * T * X)
    for tt, xx in [(0.05, 0.33), (0.2, 0.91), (0.3, 0.0), (0.0, 1.0)]:
        assert field(tt, xx) == pytest.approx(2.0 + 3.0 * tt + 5.0 * xx + 7.0 * tt * xx, rel=1e-13)
    assert field(0.0, -1.0) == field(0.0, 0.0)  # constant extrapolation
    with pytest.raises(DomainError):
        BilinearField(t[::-1], x, np.zeros((3, 11)))


# ------------------------------------------------------------------------- steady uniform flow
@pytest.mark.parametrize("s", [1.0, 0.5, 0.0])
def test_particle_in_uniform_flow_moves_at_profile_speed(s):
    ds = uniform_flow()
    u_mean = 0.03
    paths = track_particles(ds, [0.01, 0.02], relative_height=s)
    speed = u_mean * float(velocity_at_depth(1.0, s, DEFAULT_LAMBDA))
    expected = np.array([0.01, 0.02])[:, None] + speed * ds["t"].values[None, :]
    np.testing.assert_allclose(paths.x, expected, rtol=0, atol=1e-9)
    assert np.all(paths.start_time == 0.0)
    np.testing.assert_allclose(paths.velocities(ds), speed, rtol=1e-12)
    np.testing.assert_allclose(paths.heights(ds), s * 7e-4, rtol=1e-12)


def test_particle_leaves_the_chute():
    ds = uniform_flow(u_mean=0.1)
    paths = track_particles(ds, [0.09], relative_height=1.0)
    speed = 0.1 * surface_to_mean_ratio(DEFAULT_LAMBDA)
    assert paths.exit_time[0] == pytest.approx((0.1 - 0.09) / speed, rel=1e-6)
    assert np.isnan(paths.x[0, -1])


def test_static_field_keeps_particles_exactly_in_place():
    ds = uniform_flow(u_mean=0.0)
    x0 = np.array([0.0123, 0.05, 0.077])
    paths = track_particles(ds, x0)
    assert np.all(paths.x == x0[:, None])
    assert np.all(np.isnan(paths.start_time))


def test_bad_input():
    ds = uniform_flow()
    with pytest.raises(DomainError):
        track_particles(ds, [0.5])
    with pytest.raises(DomainError):
        track_particles(ds, [0.01], relative_height=1.5)
    with pytest.raises(DomainError):
        track_particles(ds, [0.01], t_eval=[0.0, 10.0])


# ------------------------------------------------------------------------- a real retrogressive failure
def test_particle_upslope_of_front_waits_for_it(coarse_failure):
    ds = coarse_failure
    x_p = 0.03  # half-way up the 0.06 m layer; the front reaches it after ~0.3 s
    paths = track_particles(ds, [x_p])
    t = ds["t"].values
    u = ds["u"].values
    i = int(np.searchsorted(ds["x"].values, x_p))
    # the cells around the particle first move at snapshot n_move
    n_move = int(np.argmax((u[:, i - 1] != 0) | (u[:, i] != 0)))
    assert 0.1 < t[n_move] < 0.5
    before = t < t[n_move - 1]
    assert np.all(paths.x[0, before] == x_p), "a particle in static material must not move at all"
    assert paths.start_time[0] == pytest.approx(t[n_move - 1])
    # after the front has passed it is carried downslope at about the surface speed of the flow
    assert paths.x[0, -1] > x_p + 0.005
    assert np.all(np.diff(paths.x[0]) >= 0)


def test_surface_particles_downstream_reach_surface_velocity(coarse_failure):
    ds = coarse_failure
    paths = track_particles(ds, [0.045], relative_height=1.0)
    v = paths.velocities(ds)[0]
    moving = v > 0
    # well behind the front the particle travels at u_s = 2.68 u_inf (the dataset's measured u_s)
    assert np.nanmax(v[moving]) == pytest.approx(ds.attrs["u_surface_m_s"], rel=0.1)
    deep = track_particles(ds, [0.045], relative_height=0.2)
    assert deep.x[0, -1] < paths.x[0, -1]
