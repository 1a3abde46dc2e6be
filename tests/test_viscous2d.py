"""The 2-D viscous term (solver2d/viscous.py): accuracy, the 1-D limit, rotation, symmetry and dissipation,
statics, mass, the static test with the traction, no reversal, the solver, the CLI and the TOML switch."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from retrogressive.errors import ConfigError, DomainError
from retrogressive.friction import CoulombFriction, glass_ballotini_2019
from retrogressive.solver import Grid, Problem, initial_layer, simulate
from retrogressive.solver.kernels_numpy import CLOSED, G_COS, G_SIN, INFLOW, OUTFLOW, PERIODIC
from retrogressive.solver.viscous import viscous_coefficient
from retrogressive.solver2d import (
    Grid2D, InflowState2D, Perturbation2D, Problem2D, default_options_2d, initial_layer_2d, simulate2d,
)
from retrogressive.solver2d.stepper import pack_params_2d
from retrogressive.solver2d.viscous import ViscousOperator2D, conjugate_gradient, driving_force

LAW = glass_ballotini_2019()
ZETA = math.radians(27.5)
NO_INFLOW = ((0.0, 0.0, 0.0),) * 4


FORMS = ("symmetric", "thin-film")


def _operator(nx, ny, codes, dx=5e-4, dy=4e-4, nu=1e-3, inflow=NO_INFLOW, compiled=True, form="symmetric"):
    return ViscousOperator2D(nu=nu, dx=dx, dy=dy, eps=1e-9, shape=(ny, nx), codes=codes, inflow=inflow,
                             compiled=compiled, form=form)


def _manufactured(nx, ny, nu, lx=0.05, ly=0.04, form="symmetric"):
    """h, u, v and the exact ∇·(ν h^{3/2} D) (symmetric) or ½∇·(ν h^{3/2} (D + tr D I)) (thin-film) on a doubly
    periodic box (every derivative and cross term nonzero)."""
    dx, dy = lx / nx, ly / ny
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dy)
    kx, ky = 2 * math.pi / lx, 2 * math.pi / ly
    c, s = np.cos, np.sin
    h0, a, U1, U2 = 1e-3, 0.3, 0.1, 0.07
    h = h0 * (1 + a * s(kx * X) * c(ky * Y))
    hx, hy = h0 * a * kx * c(kx * X) * c(ky * Y), -h0 * a * ky * s(kx * X) * s(ky * Y)
    K, Kx, Ky = nu * h ** 1.5, 1.5 * nu * np.sqrt(h) * hx, 1.5 * nu * np.sqrt(h) * hy
    u = U1 * c(kx * X) * s(ky * Y)
    ux, uy = -U1 * kx * s(kx * X) * s(ky * Y), U1 * ky * c(kx * X) * c(ky * Y)
    uxx, uyy, uxy = -kx ** 2 * u, -ky ** 2 * u, -U1 * kx * ky * s(kx * X) * c(ky * Y)
    v = U2 * s(2 * kx * X) * c(ky * Y)
    vx, vy = 2 * kx * U2 * c(2 * kx * X) * c(ky * Y), -ky * U2 * s(2 * kx * X) * s(ky * Y)
    vxx, vyy, vxy = -4 * kx ** 2 * v, -ky ** 2 * v, -2 * kx * ky * U2 * c(2 * kx * X) * s(ky * Y)
    S, Sx, Sy = uy + vx, uxy + vxx, uyy + vxy  # 2 D_xy and its derivatives
    if form == "symmetric":
        fx = Kx * ux + K * uxx + 0.5 * (Ky * S + K * Sy)
        fy = 0.5 * (Kx * S + K * Sx) + Ky * vy + K * vyy
    else:  # ½∂x(K(2u_x + v_y)) + ¼∂y(K S),  ¼∂x(K S) + ½∂y(K(u_x + 2v_y))
        fx = 0.5 * (Kx * (2 * ux + vy) + K * (2 * uxx + vxy)) + 0.25 * (Ky * S + K * Sy)
        fy = 0.25 * (Kx * S + K * Sx) + 0.5 * (Ky * (ux + 2 * vy) + K * (uxy + 2 * vyy))
    return _operator(nx, ny, (PERIODIC,) * 4, dx=dx, dy=dy, nu=nu, form=form), h, u, v, fx, fy


@pytest.mark.parametrize("form", FORMS)
def test_operator_is_second_order_on_a_smooth_manufactured_field_with_cross_terms(form):
    nu = viscous_coefficient(LAW, ZETA)
    errors = []
    for n in (16, 32, 64, 128):
        op, h, u, v, fx, fy = _manufactured(n, int(0.8 * n), nu, form=form)
        gx, gy = op.force(h, u, v)
        errors.append(max(np.abs(gx - fx).max() / np.abs(fx).max(), np.abs(gy - fy).max() / np.abs(fy).max()))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.95), (errors, orders)
    assert errors[-1] < 2e-3


def _mixed_state(nx=14, ny=11, seed=5):
    """A state with moving, held and dry cells, and a moving patch touching every side."""
    rng = np.random.default_rng(seed)
    h = 1e-3 * (1 + 0.4 * rng.random((ny, nx)))
    h[2:4, 9:12] = 0.0  # a dry hole
    u = 0.05 * (rng.random((ny, nx)) - 0.3)
    v = 0.05 * (rng.random((ny, nx)) - 0.5)
    moving = rng.random((ny, nx)) > 0.25
    moving &= h > 1e-9
    return h, u, v, moving


SIDE_SETS = {
    "closed": (CLOSED, CLOSED, CLOSED, CLOSED),
    "chute": (CLOSED, OUTFLOW, CLOSED, CLOSED),
    "periodic-y": (CLOSED, OUTFLOW, PERIODIC, PERIODIC),
    "periodic": (PERIODIC,) * 4,
    "outflow": (OUTFLOW,) * 4,
}


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("sides", list(SIDE_SETS))
def test_operator_is_symmetric_negative_semidefinite_and_the_step_dissipates_energy(sides, form):
    h, u, v, moving = _mixed_state()
    op = _operator(h.shape[1], h.shape[0], SIDE_SETS[sides], form=form)
    sysm = op.system(h, moving)
    A = sysm.matrix().toarray()
    assert A.shape == (2 * moving.sum(),) * 2 and np.abs(A).max() > 0
    assert np.abs(A - A.T).max() <= 1e-15 * np.abs(A).max()
    eig = np.linalg.eigvalsh(A)
    assert eig.max() <= 1e-12 * np.abs(eig).max()
    if sides != "outflow":  # walls or a held cell in every connected part: definite
        assert eig.max() < 0
    # the explicit force is A U (no inflow data) and does negative work
    fx, fy = op.force(h, np.where(moving, u, 0), np.where(moving, v, 0), free=moving)
    U = np.concatenate((u.ravel()[sysm.free], v.ravel()[sysm.free]))
    np.testing.assert_allclose(np.concatenate((fx.ravel()[sysm.free], fy.ravel()[sysm.free])), A @ U,
                               rtol=0, atol=1e-13 * np.abs(A @ U).max())
    assert U @ (A @ U) < 0
    # backward Euler: the kinetic energy ½ Σ h |u|² falls, for any Δt
    def energy(a, b):
        return 0.5 * np.sum(h * (a * a + b * b) * moving)
    for dt in (1e-4, 1e-2, 10.0):
        un, vn, _ = op.solve(h, u, v, moving, dt)
        assert energy(un, vn) < energy(u, v)


@pytest.mark.parametrize("form", FORMS)
def test_rigid_rotation_carries_no_stress(form):
    """D = 0 for u = −ω y, v = ω x, on any thickness: the discrete operator is objective (outflow sides: no walls)."""
    nx, ny = 16, 12
    op = _operator(nx, ny, (OUTFLOW,) * 4, form=form)
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * op.dx, (np.arange(ny) + 0.5) * op.dy)
    h = 1e-3 * (1 + 0.5 * np.sin(300 * X) * np.cos(200 * Y))
    fx, fy = op.force(h, -3.0 * (Y - 0.002), 3.0 * (X - 0.004))
    assert np.abs(fx).max() < 1e-13 and np.abs(fy).max() < 1e-13
    gx, gy = op.force(h, 0.1 * X, 0.0 * Y)  # a stretching flow is resisted
    assert np.abs(gx).max() > 1e-6


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("sides", ["closed", "chute", "periodic-y"])
def test_a_rotation_by_90_degrees_rotates_the_viscous_step(sides, form):
    """(x, y) -> (y, −x): h' = rot90(h), u' = rot90(v), v' = −rot90(u); the sides map x_min -> y_max,
    x_max -> y_min, y_min -> x_min, y_max -> x_max.  Square cells, an arbitrary state with held and dry cells."""
    n = 13
    rng = np.random.default_rng(11)
    h = 1e-3 * (1 + 0.4 * rng.random((n, n)))
    h[3:5, 7:10] = 0.0
    u, v = 0.05 * (rng.random((n, n)) - 0.3), 0.05 * (rng.random((n, n)) - 0.5)
    moving = (rng.random((n, n)) > 0.25) & (h > 0)
    c = SIDE_SETS[sides]
    a = _operator(n, n, c, dx=4e-4, dy=4e-4, form=form)
    b = _operator(n, n, (c[2], c[3], c[1], c[0]), dx=4e-4, dy=4e-4, form=form)
    ua, va, _ = a.solve(h, u, v, moving, 5e-3)
    ub, vb, _ = b.solve(np.rot90(h), np.rot90(v), -np.rot90(u), np.rot90(moving), 5e-3)
    assert np.abs(ua - u).max() > 1e-4  # the step does something
    np.testing.assert_allclose(ub, np.rot90(va), rtol=0, atol=1e-14)
    np.testing.assert_allclose(vb, -np.rot90(ua), rtol=0, atol=1e-14)


def test_conjugate_gradient_matches_a_direct_solve():
    h, u, v, moving = _mixed_state(20, 16, seed=2)
    op = _operator(20, 16, SIDE_SETS["chute"], nu=0.05)  # a stiff system: Δt ν √h / Δx² ≫ 1
    sysm = op.system(h, moving)
    n = sysm.free.size
    mass = np.tile(h.ravel()[sysm.free], 2)
    U_star = np.concatenate((u.ravel()[sysm.free], v.ravel()[sysm.free]))
    M = (np.diag(mass) - 0.1 * sysm.matrix().toarray())
    x, iterations = conjugate_gradient(lambda y: M @ y, mass * U_star, U_star, 1 / np.diag(M), 1e-14, 1000)
    assert iterations > 5
    direct = spla.spsolve(sp.csc_matrix(M), mass * U_star)
    np.testing.assert_allclose(x, direct, rtol=0, atol=1e-12 * np.abs(direct).max())
    un, vn, _ = op.solve(h, u, v, moving, 0.1)
    np.testing.assert_allclose(np.concatenate((un.ravel()[sysm.free], vn.ravel()[sysm.free])), direct,
                               rtol=0, atol=1e-12 * np.abs(direct).max())
    assert n > 100


def test_inflow_ghost_velocity_drags_the_boundary_cells():
    """An inflow side carries its (u, v): a layer at rest next to it is pulled along (the affine part b)."""
    inflow = ((1e-3, 0.2, 0.05), (0, 0, 0), (0, 0, 0), (0, 0, 0))
    op = _operator(10, 6, (INFLOW, OUTFLOW, CLOSED, CLOSED), inflow=inflow)
    h = np.full((6, 10), 1e-3)
    eps = 1e-12
    u, v, _ = op.solve(h, np.full_like(h, eps), np.full_like(h, eps), np.ones_like(h, dtype=bool), 1e-2)
    assert np.all(u[:, 0] > u[:, 1]) and np.all(u[:, 0] > 1e-4) and np.all(v[:, 0] > 0)
    assert u[0, 0] < u[3, 0]  # the closed side wall holds its corner back


def _line_1d_and_2d(backend, form="symmetric", step_rule="min", cfl_1d=0.25):
    """The 1-D viscous run at ``cfl_1d`` and the y-independent 2-D run.  The 'min' step rule is the 1-D step here
    (a_y = c <= a_x, dy = dx), so the two are the same to rounding; the default 'harmonic' step is longer."""
    g1 = Grid(x_min=0.0, x_max=0.05, cells=200)
    h1, u1 = initial_layer(g1, h0=1e-3, layer_end=0.03)
    options = default_options_2d(backend=backend, viscous=True, viscous_form=form, step_rule=step_rule)
    r1 = simulate(Problem(grid=g1, zeta=ZETA, friction=LAW), h_init=h1, u_init=u1, t_end=0.08,
                  options=default_options_2d(backend="numpy", viscous=True, cfl=cfl_1d))
    g2 = Grid2D(x_min=0.0, x_max=0.05, y_min=0.0, y_max=0.002, cells_x=200, cells_y=8)
    p2 = Problem2D(grid=g2, zeta=ZETA, friction=LAW, y_min="periodic", y_max="periodic")
    r2 = simulate2d(p2, h_init=np.tile(h1, (8, 1)), t_end=0.08, options=options)
    return r1, r2


@pytest.mark.parametrize("backend, form", [("numpy", "symmetric"), ("numba", "symmetric"), ("numba", "thin-film")])
def test_a_y_independent_state_on_a_periodic_width_gives_the_1d_viscous_run(backend, form):
    """Every column equals retrogressive.solver.simulate with options.viscous (same scheme and CFL) to 1e-12:
    both 2-D forms have the 1-D limit ∂x(ν h^{3/2} ∂x ū)."""
    r1, r2 = _line_1d_and_2d(backend, form)
    g1 = Grid(x_min=0.0, x_max=0.05, cells=200)
    inviscid = simulate(Problem(grid=g1, zeta=ZETA, friction=LAW), h_init=initial_layer(g1, h0=1e-3, layer_end=0.03)[0],
                        t_end=0.08, options=default_options_2d(backend="numpy"))
    assert r2.steps == r1.steps
    assert np.max(np.abs(r2.h - r1.h[None, :])) <= 1e-12 * np.max(r1.h)
    assert np.max(np.abs(r2.u - r1.u[None, :])) <= 1e-12 * np.max(np.abs(r1.u))
    assert np.max(np.abs(r2.v)) <= 1e-12 * np.max(np.abs(r1.u))
    assert np.max(np.abs(inviscid.h - r1.h)) > 1e-6  # the term does something in this run
    assert r2.mass_balance_error < 1e-12


@pytest.mark.parametrize("form", FORMS)
def test_the_default_harmonic_step_stays_within_the_1d_viscous_runs_own_step_choices(form):
    """Under the default (harmonic) step the y-independent viscous run is not the 1-D run bit for bit (its step
    lies between the 1-D steps at cfl 1/4 and 1/2), but every column is the same and v = 0 (to 1e-12), and it is no farther from
    the 1-D run at cfl 1/4 than the 1-D run at cfl 1/2 is (a bound set before the run)."""
    quarter, r2 = _line_1d_and_2d("numba", form, step_rule="harmonic")
    half, _ = _line_1d_and_2d("numba", form, step_rule="min", cfl_1d=0.5)
    assert r2.options.step_rule == "harmonic" == default_options_2d().step_rule
    assert half.steps < r2.steps < quarter.steps
    # y-independent to the rounding of the conjugate-gradient solve (the same bounds as the 'min' test above)
    assert np.max(np.abs(r2.h - r2.h[:1])) <= 1e-12 * np.max(r2.h)
    assert np.max(np.abs(r2.v)) <= 1e-12 * np.max(np.abs(r2.u))
    assert np.abs(r2.h[0] - quarter.h).sum() <= np.abs(half.h - quarter.h).sum()
    assert np.abs(r2.u[0] - quarter.u).sum() <= np.abs(half.u - quarter.u).sum()
    assert r2.mass_balance_error < 1e-12


@pytest.mark.parametrize("form", FORMS)
def test_a_static_layer_below_h_start_stays_bit_for_bit_with_the_term_on(form):
    grid = Grid2D.rectangle(length=0.02, width=0.01, cells_x=20, cells_y=10)
    problem = Problem2D(grid=grid, zeta=ZETA, friction=LAW)
    h0 = 0.9 * float(LAW.h_start(ZETA))
    X, Y = np.meshgrid(grid.x, grid.y)
    h = h0 * (1.0 + 0.01 * np.sin(200 * X) * np.cos(300 * Y) + 0.002 * np.random.default_rng(1).random(grid.shape))
    for backend, steps in (("numba", 5000), ("numpy", 300)):
        options = default_options_2d(backend=backend, viscous=True, viscous_form=form)
        dt = options.cfl * grid.dx / math.sqrt(9.81 * math.cos(ZETA) * h.max())
        result = simulate2d(problem, h_init=h, t_end=0.999 * steps * dt, options=options)
        assert result.steps >= 0.99 * steps
        assert np.array_equal(result.h, h) and not result.u.any() and not result.v.any() and not result.moved.any()


def _point(viscous, backend="numba", nx=48, ny=24, t_end=0.08, form="symmetric"):
    grid = Grid2D.rectangle(length=0.024, width=0.012, cells_x=nx, cells_y=ny)
    problem = Problem2D(grid=grid, zeta=ZETA, friction=LAW)
    h, u, v = initial_layer_2d(grid, h0=1e-3, layer_x=(0.0, 0.02),
                               perturbation=Perturbation2D(kind="point", x=0.012, y=0.001, radius=1.5e-3))
    return simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_end,
                      options=default_options_2d(backend=backend, viscous=viscous, viscous_form=form))


@pytest.mark.parametrize("form", FORMS)
def test_point_failure_mass_balances_and_the_backends_agree_with_the_term_on(form):
    off, on, twin = _point(False), _point(True, form=form), _point(True, backend="numpy", form=form)
    assert on.status == "completed" and np.all(np.isfinite(on.h))
    assert on.mass_balance_error < 1e-12
    assert not np.array_equal(on.h, off.h)
    assert twin.steps == on.steps
    np.testing.assert_allclose(twin.h, on.h, rtol=0, atol=1e-15)
    np.testing.assert_allclose(twin.u, on.u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(twin.v, on.v, rtol=0, atol=1e-12)
    # upslope of the failure the layer has not been reached: untouched
    assert np.array_equal(on.h[:, :2], off.h[:, :2]) and not on.moved[:, :2].any()


@pytest.mark.parametrize("backend", ["numba", "numba-parallel"])
def test_viscous_calls_that_reload_the_edited_cells_give_the_calls_started_afresh(backend, monkeypatch):
    """The viscous step edits (hu, hv) after every step, so each call of the kernel reloads the cells it edited and
    keeps its quiet cells (kernels_numba, "Quiet cells kept from one call to the next"); forcing every call to
    start afresh, as before, gives the same run bit for bit."""
    from retrogressive.solver2d import kernels_numba, kernels_numba_parallel

    module = kernels_numba if backend == "numba" else kernels_numba_parallel
    real = module.advance
    resumed = []

    def counting(*args):
        work = args[4:4 + len(kernels_numba.work_arrays((2, 2)))]
        resumed.append(kernels_numba.will_resume(args[0], args[1], args[2], work, *args[-3:]))
        return real(*args)

    monkeypatch.setattr(module, "advance", counting)
    kept = _point(True, backend=backend, nx=96, ny=48, t_end=0.05)
    assert sum(resumed) >= kept.steps - 1 > 20  # every call of the run but its first resumed, reloading what it edited
    calls = []

    def afresh(*args):
        kernels_numba.forget_quiet_cells(args[4:])  # the work arrays follow (h, mx, my, moved)
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(module, "advance", afresh)
    fresh = _point(True, backend=backend, nx=96, ny=48, t_end=0.05)
    assert len(calls) == fresh.steps > 20 and fresh.steps == kept.steps
    for name in ("h", "u", "v", "moved"):
        assert getattr(kept, name).tobytes() == getattr(fresh, name).tobytes(), name
    assert kept.mass_out == fresh.mass_out


def test_the_static_test_includes_the_viscous_traction():
    """A held cell next to a fast moving band: released (friction acting on the excess) exactly when
    |drive + traction| > g h cos ζ μ_start(h), and the release rule is the one written in (3.8)."""
    nx, ny = 12, 9
    grid = Grid2D.rectangle(length=nx * 5e-4, width=ny * 5e-4, cells_x=nx, cells_y=ny)
    problem = Problem2D(grid=grid, zeta=ZETA, friction=LAW)
    options = default_options_2d(viscous=True)
    params = pack_params_2d(problem, options)
    codes, inflow = problem.boundary_codes, problem.inflow_table
    h = np.full(grid.shape, 0.25 * float(LAW.h_start(ZETA)))
    mx, my = np.zeros_like(h), np.zeros_like(h)
    mx[:, 6:] = h[:, 6:] * 0.01  # a slow band moving downslope; column 5 holds beside it
    dt = 2e-4
    held_column = np.ravel_multi_index((np.arange(ny), np.full(ny, 5)), h.shape)
    drive_x, drive_y = driving_force(h, mx, my, held_column, params, codes, inflow)
    g_cos_mu = params[G_COS] * h[0, 0] * LAW.mu_start(h[0, 0])
    assert np.all(np.hypot(drive_x, drive_y) < g_cos_mu)  # on its own the driving force holds the cell
    for nu, released in ((1e-6, False), (0.05, True)):
        op = ViscousOperator2D.from_problem(problem, options)
        op = ViscousOperator2D(nu=nu, dx=op.dx, dy=op.dy, eps=op.eps, shape=op.shape, codes=op.codes, inflow=op.inflow)
        a, b = mx.copy(), my.copy()
        moving = (mx != 0)
        un, vn, _ = op.solve(h, mx / h, my / h, moving, dt)
        tx, ty = op.force(h, un, vn, free=moving)
        total_x = drive_x + tx.ravel()[held_column]
        total_y = drive_y + ty.ravel()[held_column]
        size = np.hypot(total_x, total_y)
        op.step(h, a, b, dt, params, codes, inflow)
        got_x, got_y = a.ravel()[held_column], b.ravel()[held_column]
        if not released:
            assert np.all(size < g_cos_mu) and not got_x.any() and not got_y.any()
        else:
            assert np.all(size > g_cos_mu)
            expect = dt * (1 - g_cos_mu / size)
            np.testing.assert_allclose(got_x, expect * total_x, rtol=1e-12)
            np.testing.assert_allclose(got_y, expect * total_y, rtol=1e-12, atol=1e-18)
        assert np.all(a[:, :5] == 0.0)  # cells with no moving neighbour are never touched


def test_no_reversal_a_cell_dragged_backwards_stops():
    op = _operator(5, 1, (CLOSED, CLOSED, PERIODIC, PERIODIC), nu=0.5)
    h = np.full((1, 5), 1e-3)
    mx = h * np.array([[-0.2, -0.2, 1e-4, -0.2, -0.2]])
    my = np.zeros_like(h)
    params = np.zeros(20)
    op.step(h, mx, my, 1e-2, params, np.array([0, 0, 3, 3]), np.zeros((4, 3)))
    assert mx[0, 2] == 0.0 and my[0, 2] == 0.0
    assert np.all(mx[0, [0, 1, 3, 4]] < 0)


def test_bad_viscous_setups_are_refused():
    grid = Grid2D.rectangle(length=0.01, width=0.005, cells_x=8, cells_y=4)
    h = np.full(grid.shape, 1e-3)
    options = default_options_2d(viscous=True)
    with pytest.raises(DomainError, match=r"zeta1, zeta2\) = \(21\.16, 33\.56\)"):
        simulate2d(Problem2D(grid=grid, zeta=math.radians(35), friction=LAW), h_init=h, t_end=0.01, options=options)
    with pytest.raises(ConfigError, match="hysteretic"):
        simulate2d(Problem2D(grid=grid, zeta=ZETA, friction=CoulombFriction(delta=0.4)), h_init=h, t_end=0.01,
                   options=options)


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "retrogressive", "simulate2d", *args], capture_output=True,
                          text=True, cwd=cwd)


def _invoke(*args):
    """In process (no interpreter start-up): exit code, stdout, stderr."""
    from click.testing import CliRunner

    from retrogressive.cli.app import main

    res = CliRunner().invoke(main, ["simulate2d", *args], prog_name="retrogressive")
    return res.exit_code, res.stdout, res.stderr


SMALL = ("--length", "20mm", "--width", "10mm", "--cells-x", "40", "--cells-y", "20", "--t-end", "0.05",
         "--position", "12mm", "--radius", "1.5mm")


def test_simulate2d_cli_viscous_flag_toml_and_bad_angle(tmp_path):
    on = _cli(*SMALL, "--viscous", "--json", "--out", "a.nc", cwd=tmp_path)
    assert on.returncode == 0, on.stderr
    s_on = json.loads(on.stdout)
    assert s_on["viscous"] is True and s_on["mass_error"] < 1e-12
    (tmp_path / "c.toml").write_text("[numerics]\nviscous = true\n")
    code, out, err = _invoke(str(tmp_path / "c.toml"), *SMALL, "--json", "--out", str(tmp_path / "b.nc"))
    assert code == 0, err
    s_toml = json.loads(out)
    assert s_toml["viscous"] is True and s_toml["steps"] == s_on["steps"]
    assert s_toml["mobilised_area"] == s_on["mobilised_area"]
    import xarray as xr

    with xr.open_dataset(tmp_path / "a.nc") as ds:
        assert "Baker" in ds.attrs["viscous_term"] and ds.attrs["viscous_nu_m1.5_s"] > 0
    keep = tmp_path / "keep.nc"
    for angle in ("35", "20"):
        keep.write_bytes(b"")
        code, out, err = _invoke(*SMALL, "--angle", angle, "--viscous", "--out", str(keep), "--force")
        assert code == 2, err
        assert err.startswith("error:") and len(err.strip().splitlines()) == 1
        assert "(zeta1, zeta2) = (21.16, 33.56) deg" in err and angle in err
        assert keep.read_bytes() == b""
    (tmp_path / "bad.toml").write_text("[slope]\nangle_deg = 34.0\n[numerics]\nviscous = true\n")
    code, _, err = _invoke(str(tmp_path / "bad.toml"), "--out", str(tmp_path / "c.nc"))
    assert code == 2 and "zeta1, zeta2" in err, err


@pytest.mark.parametrize("sides, form", [(s, "symmetric") for s in list(SIDE_SETS) + ["inflow"]]
                         + [("chute", "thin-film"), ("inflow", "thin-film")])
def test_compiled_assembly_matches_the_numpy_twin(sides, form):
    h, u, v, moving = _mixed_state(17, 12, seed=7)
    codes = SIDE_SETS.get(sides, (INFLOW, OUTFLOW, CLOSED, INFLOW))
    inflow = ((1.1e-3, 0.1, 0.02), (0, 0, 0), (0, 0, 0), (0.9e-3, 0.05, -0.03))
    compiled = _operator(17, 12, codes, inflow=inflow, form=form)
    twin = _operator(17, 12, codes, inflow=inflow, compiled=False, form=form)
    a, b = compiled.system(h, moving), twin.system(h, moving)
    assert np.array_equal(a.free, b.free) and np.array_equal(a.held, b.held) and a.held.size > 0
    np.testing.assert_allclose(a.weight, b.weight, rtol=1e-15, atol=0)
    assert np.array_equal(a.data, b.data)
    assert abs(a.b_free - b.b_free).max() <= 1e-12 * abs(b.b_free).max()
    assert abs(a.b_held - b.b_held).max() <= 1e-12 * abs(b.b_held).max()
    ua, va, _ = compiled.solve(h, u, v, moving, 3e-3)
    ub, vb, _ = twin.solve(h, u, v, moving, 3e-3)
    np.testing.assert_allclose(ua, ub, rtol=0, atol=1e-15)
    np.testing.assert_allclose(va, vb, rtol=0, atol=1e-15)


@pytest.mark.parametrize("shape, sides, form", [((17, 12), s, "symmetric") for s in list(SIDE_SETS) + ["inflow"]]
                         + [((17, 12), "chute", "thin-film"), ((17, 12), "inflow", "thin-film"),
                            ((1, 5), "periodic", "symmetric"), ((1, 5), "periodic", "thin-film"),
                            ((6, 1), "periodic", "thin-film")])
def test_the_directly_built_csr_is_scipys_construction_and_the_old_weights_bit_for_bit(shape, sides, form):
    """The compiled assembly writes B's CSR arrays itself (no COO → CSR sort, no np.unique): they equal scipy's
    conversion of the numpy twin's entries (data, indices, indptr, dtypes), and its weights equal the old
    compiled loop's arithmetic (ν mean^{3/2} × factor, the mean summed slot by slot), bit for bit."""
    from retrogressive.solver2d.viscous import _family_rows_numpy

    nx, ny = shape
    h, u, v, moving = _mixed_state(max(nx, 14), max(ny, 11), seed=3)
    h, moving = h[:ny, :nx], moving[:ny, :nx]
    moving[0, 0] = h[0, 0] > 0
    codes = SIDE_SETS.get(sides, (INFLOW, OUTFLOW, CLOSED, INFLOW))
    inflow = ((1.1e-3, 0.1, 0.02), (0, 0, 0), (0, 0, 0), (0.9e-3, 0.05, -0.03))
    compiled = _operator(nx, ny, codes, inflow=inflow, form=form)
    twin = _operator(nx, ny, codes, inflow=inflow, compiled=False, form=form)
    a, b = compiled.system(h, moving), twin.system(h, moving)
    assert a.weight.size > 0
    assert np.array_equal(a.free, b.free) and np.array_equal(a.held, b.held)
    for mine, scipys in ((a.b_free, b.b_free), (a.b_held, b.b_held)):
        assert mine.shape == scipys.shape and scipys.has_canonical_format
        for name in ("data", "indices", "indptr"):
            x, y = getattr(mine, name), getattr(scipys, name)
            assert x.dtype == y.dtype and np.array_equal(x, y), name
    assert np.array_equal(a.data, b.data)
    h_flat, free_flat = h.ravel(), moving.ravel()
    held_flat = ~free_flat & (h_flat > twin.eps)
    free_idx = np.flatnonzero(free_flat)
    column = np.full(h.size, -1)
    column[free_idx] = np.arange(free_idx.size)
    weights = []
    for fam in twin._rows:  # the old compiled loop's weights, in plain Python floats
        rows = _family_rows_numpy(fam, free_idx, h_flat, free_flat, held_flat, column, free_idx.size, twin.eps,
                                  twin.nu)[0]
        for r in rows:
            total = 0.0
            for s in range(fam.src.shape[1]):
                total += float(h_flat[fam.src[r, s]] if fam.real[r, s] else fam.data_h[r, s])
            mean = total / fam.src.shape[1]
            weights.append(twin.nu * mean * math.sqrt(mean) * float(fam.factor[r]))
    assert np.array_equal(a.weight, np.array(weights))


@pytest.mark.parametrize("sides", list(SIDE_SETS))
def test_the_incidence_table_is_the_one_of_unique_pairs(sides):
    """_incidence sorts one int64 key per (cell, row) pair (np.unique of the pairs with axis=0 took 50 ms a
    family at 240 x 120): the same table."""
    from retrogressive.solver2d.viscous import MIRROR, _incidence, _padded_map

    nx, ny = 9, 7
    op = _operator(nx, ny, SIDE_SETS[sides], form="thin-film")
    kind, src, _, _ = _padded_map(ny, nx, SIDE_SETS[sides], np.asarray(NO_INFLOW, dtype=float))
    for fam in op._rows:
        rows = np.repeat(np.arange(fam.cells.shape[0]), fam.cells.shape[1])
        flat = fam.cells.ravel()
        real = kind[flat] <= MIRROR
        pairs = np.unique(np.stack((src[flat][real], rows[real]), axis=1), axis=0)
        count = np.bincount(pairs[:, 0], minlength=nx * ny)
        table = np.full((nx * ny, max(int(count.max()), 1)), -1, dtype=np.int64)
        start = np.concatenate(([0], np.cumsum(count)[:-1]))
        table[pairs[:, 0], np.arange(pairs.shape[0]) - start[pairs[:, 0]]] = pairs[:, 1]
        mine = _incidence(fam.cells, kind, src, nx * ny)
        assert mine.dtype == table.dtype and np.array_equal(mine, table) and np.array_equal(fam.incidence, table)


def test_the_compiled_jacobi_diagonal_is_the_bincount_one_bit_for_bit():
    from retrogressive.solver2d.viscous import normal_diagonal_numba

    h, u, v, moving = _mixed_state(17, 12, seed=7)
    sysm = _operator(17, 12, SIDE_SETS["closed"], form="thin-film").system(h, moving)
    mass = np.concatenate((h.ravel()[sysm.free],) * 2)
    dtw = 3e-3 * sysm.weight
    coo = sysm.b_free.tocoo()
    expected = mass + np.bincount(coo.col, weights=dtw[coo.row] * coo.data ** 2, minlength=mass.size)
    B = sysm.b_free
    assert np.array_equal(normal_diagonal_numba(B.indptr, B.indices, B.data, dtw, mass), expected)


@pytest.mark.parametrize("scheme, limiter", [("kt", "minmod"), ("central-upwind", "minmod"), ("central-upwind", "superbee")])
def test_the_driving_force_of_both_directions_in_one_call_is_that_of_one_call_each(scheme, limiter):
    """driving_force sweeps the x and y lines side by side in one call: the fluxes equal one call per direction
    (the old arithmetic) bit for bit, on a rough state with wet, dry and inflow-side cells."""
    from retrogressive.solver2d import kernels_numpy as k2

    nx, ny = 13, 9
    grid = Grid2D.rectangle(length=nx * 5e-4, width=ny * 5e-4, cells_x=nx, cells_y=ny)
    problem = Problem2D(grid=grid, zeta=ZETA, friction=LAW)
    params = pack_params_2d(problem, default_options_2d(viscous=True, scheme=scheme, limiter=limiter))
    codes, inflow = problem.boundary_codes, problem.inflow_table
    h, u, v, _ = _mixed_state(nx, ny, seed=11)
    mx, my = h * u, h * v
    cells = np.flatnonzero(h.ravel() > 0)
    drive_x, drive_y = driving_force(h, mx, my, cells, params, codes, inflow)
    hp, mxp, myp = (np.zeros((ny + 4, nx + 4)) for _ in range(3))
    hp[2:-2, 2:-2], mxp[2:-2, 2:-2], myp[2:-2, 2:-2] = h, mx, my
    k2.fill_ghosts(hp, mxp, myp, codes, inflow)
    j, i = np.divmod(cells, nx)
    line = np.arange(5)[:, None]
    rx, cx = (j + 2)[None, :], i[None, :] + line
    ry, cy = j[None, :] + line, (i + 2)[None, :]
    _, fxm, fxn, _ = k2.sweep_fluxes(hp[rx, cx], mxp[rx, cx], myp[rx, cx], params)
    _, fym, fyn, _ = k2.sweep_fluxes(hp[ry, cy], myp[ry, cy], mxp[ry, cy], params)
    hj = h.ravel()[cells]
    inv_dx, inv_dy = 1.0 / grid.dx, 1.0 / grid.dy  # the function multiplies by the inverses
    expect_x = -(fxm[1] - fxm[0]) * inv_dx + params[G_SIN] * hj - (fyn[1] - fyn[0]) * inv_dy
    expect_y = -(fxn[1] - fxn[0]) * inv_dx - (fym[1] - fym[0]) * inv_dy
    assert np.array_equal(drive_x, expect_x) and np.array_equal(drive_y, expect_y)
    assert np.any(drive_y != 0.0)


def test_a_law_of_ones_own_gets_its_own_static_friction_in_the_static_test():
    """Its kernel slots are empty (μ = 0 there): the static test must use the law's own μ_start, else every
    held cell next to a moving one would be released and the whole layer would fail."""
    from dataclasses import dataclass

    from retrogressive.friction import HystereticFriction
    from retrogressive.friction.custom import compiled_kernel_spec

    @dataclass(frozen=True, kw_only=True)
    class OwnCopy(HystereticFriction):
        def mu_start(self, h):
            return super().mu_start(h)

    own = OwnCopy(**{k: v for k, v in LAW.__dict__.items() if k not in ("name", "source")}, name="copy")
    assert compiled_kernel_spec(own) is None
    grid = Grid2D.rectangle(length=0.024, width=0.012, cells_x=48, cells_y=24)
    h, u, v = initial_layer_2d(grid, h0=1e-3, layer_x=(0.0, 0.02),
                               perturbation=Perturbation2D(kind="point", x=0.012, y=0.001, radius=1.5e-3))
    options = default_options_2d(backend="numpy", viscous=True)
    a = simulate2d(Problem2D(grid=grid, zeta=ZETA, friction=LAW), h_init=h, t_end=0.04, options=options)
    b = simulate2d(Problem2D(grid=grid, zeta=ZETA, friction=own), h_init=h, t_end=0.04, options=options)
    assert a.steps == b.steps and np.array_equal(a.moved, b.moved)
    np.testing.assert_allclose(b.h, a.h, rtol=0, atol=1e-15)
    assert not a.moved[:, :8].any()


def test_thin_film_halves_the_cross_slope_shear_and_couples_the_divergence():
    """Uniform h on a doubly periodic box: a shear flow u(y) feels ½∂y(K u_y) (symmetric) and ¼∂y(K u_y)
    (thin-film), exactly half; a stretching flow u(x) feels ∂x(K u_x) in both (the 1-D limit); a cross-slope
    stretching v(y) pushes downslope only through tr D in the thin-film form (½∂x(K v_y) with v_y(x, y))."""
    nx, ny = 32, 24
    sym, thin = (_operator(nx, ny, (PERIODIC,) * 4, form=f) for f in FORMS)
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * sym.dx, (np.arange(ny) + 0.5) * sym.dy)
    lx, ly = nx * sym.dx, ny * sym.dy
    h = np.full((ny, nx), 1e-3)
    zero = np.zeros_like(h)
    shear = 0.1 * np.sin(2 * math.pi * Y / ly)
    (fs, _), (ft, _) = sym.force(h, shear, zero), thin.force(h, shear, zero)
    assert np.abs(fs).max() > 1e-6
    np.testing.assert_allclose(ft, 0.5 * fs, rtol=0, atol=1e-12 * np.abs(fs).max())
    stretch = 0.1 * np.sin(2 * math.pi * X / lx)
    (gs, _), (gt, _) = sym.force(h, stretch, zero), thin.force(h, stretch, zero)
    np.testing.assert_allclose(gt, gs, rtol=0, atol=1e-12 * np.abs(gs).max())
    v = 0.1 * np.sin(2 * math.pi * X / lx) * np.sin(2 * math.pi * Y / ly)  # v_y depends on x
    (cs, _), (ct, _) = sym.force(h, zero, v), thin.force(h, zero, v)
    K = 1e-3 * 1e-3 ** 1.5
    exact_t = 0.25 * K * (2 * math.pi / lx) * (2 * math.pi / ly) * 0.1 * np.cos(2 * math.pi * X / lx) \
        * np.cos(2 * math.pi * Y / ly) * 3  # ¼∂y(K v_x) + ½∂x(K v_y) = (¼ + ½) K v_xy
    exact_s = exact_t / 3 * 2  # ½∂y(K v_x) = ½ K v_xy
    assert np.abs(ct - exact_t).max() < 0.02 * np.abs(exact_t).max()
    assert np.abs(cs - exact_s).max() < 0.02 * np.abs(exact_s).max()


def test_viscous_form_is_validated_and_reaches_the_operator():
    with pytest.raises(ConfigError, match="viscous_form = 'deviator'.*'symmetric', 'thin-film'"):
        default_options_2d(viscous=True, viscous_form="deviator")
    grid = Grid2D.rectangle(length=0.01, width=0.005, cells_x=10, cells_y=5)
    problem = Problem2D(grid=grid, zeta=ZETA, friction=LAW)
    op = ViscousOperator2D.from_problem(problem, default_options_2d(viscous=True, viscous_form="thin-film"))
    assert op.form == "thin-film" and len(op._rows) == 4
    assert len(ViscousOperator2D.from_problem(problem, default_options_2d(viscous=True))._rows) == 3


def test_simulate2d_cli_viscous_form_flag_toml_and_bad_values(tmp_path):
    code, out, err = _invoke(*SMALL, "--viscous", "--viscous-form", "thin-film", "--json", "--out",
                             str(tmp_path / "a.nc"))
    assert code == 0, err
    flag = json.loads(out)
    assert flag["viscous_form"] == "thin-film" and flag["mass_error"] < 1e-12
    import xarray as xr

    with xr.open_dataset(tmp_path / "a.nc") as ds:
        assert ds.attrs["viscous_form"] == "thin-film" and "tr(D)" in ds.attrs["viscous_term"]
    (tmp_path / "c.toml").write_text('[numerics]\nviscous = true\nviscous_form = "thin-film"\n')
    code, out, err = _invoke(str(tmp_path / "c.toml"), *SMALL, "--json", "--out", str(tmp_path / "b.nc"))
    assert code == 0, err
    toml = json.loads(out)
    assert toml["viscous_form"] == "thin-film" and toml["steps"] == flag["steps"]
    assert toml["mobilised_area"] == flag["mobilised_area"]
    code, out, err = _invoke(*SMALL, "--viscous", "--json", "--out", str(tmp_path / "d.nc"))
    assert json.loads(out)["viscous_form"] == "symmetric"
    keep = tmp_path / "keep.nc"
    keep.write_bytes(b"")
    for args, words in ((("--viscous", "--viscous-form", "deviator"), "deviator"),
                        (("--viscous-form", "thin-film"), "--viscous")):
        code, _, err = _invoke(*SMALL, *args, "--out", str(keep), "--force")
        assert code == 2, err
        assert err.startswith("error:") and len(err.strip().splitlines()) == 1 and words in err, err
        assert keep.read_bytes() == b""
    (tmp_path / "bad.toml").write_text('[numerics]\nviscous = true\nviscous_form = "deviator"\n')
    code, _, err = _invoke(str(tmp_path / "bad.toml"), "--out", str(tmp_path / "e.nc"))
    assert code == 2 and "viscous_form = 'deviator'" in err and len(err.strip().splitlines()) == 1, err
