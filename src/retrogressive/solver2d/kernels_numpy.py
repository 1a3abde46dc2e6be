"""Plain-numpy twin of the compiled 2-D kernels (:mod:`.kernels_numba`, :mod:`.kernels_numba_parallel`).

Dimension by dimension: each sweep is the 1-D reconstruction and flux of
:mod:`retrogressive.solver.kernels_numpy` applied along one axis (normal momentum through the
face, tangential momentum carried with it), so the 2-D twin shares the 1-D twin's code.
``tests/test_solver2d.py`` checks the compiled kernels against it to 1e-12.

Layout: arrays are [y, x] (x fastest); padded arrays carry two ghost cells on every side, the
cells are ``hp[2:ny+2, 2:nx+2]`` (corners are never read).  ``params`` is the 1-D vector
(:func:`retrogressive.solver.stepper.pack_params`) with Δy appended at slot :data:`DY`;
``codes`` = boundary codes of [x_min, x_max, y_min, y_max]; ``inflow`` = (4, 5) array of
(h, u, v, first, end) per side: the cells [first, end) along an inflow side see (h, u, v), the others a
closed wall (a gate, issue 24).
"""

from __future__ import annotations

import numpy as np

from ..solver import kernels_numpy as k1
from ..solver.kernels_numpy import CFL, CLOSED, DX, EPS, G_COS, G_SIN, INFLOW, OUTFLOW, P0, PERIODIC, SCHEME

DY = P0 + 7
ACTIVE_SET = DY + 1
"""Slot of the compiled kernels' switch for skipping quiet cells (1: skip, the default; 0: update every cell);
this twin updates every cell."""
STEP_RULE = ACTIVE_SET + 1
"""Slot of the time-step rule (0: Δt = cfl min(Δx/a_x, Δy/a_y); 1: Δt = 2 cfl / (a_x/Δx + a_y/Δy), the harmonic
mean of the two; :attr:`retrogressive.solver.SolverOptions.step_rule`).  A vector without the slot takes rule 0."""
THREADS = STEP_RULE + 1
"""Slot of the thread count that :mod:`.kernels_numba_parallel` deals its rows for (the results are the same for
any value; 1 elsewhere)."""
LIMITER = THREADS + 1
"""Slot of the slope limiter (0: the generalised minmod of θ = params[THETA]; 1: superbee,
:attr:`retrogressive.solver.SolverOptions.limiter`).  A vector without the slot takes 0."""
SUPERBEE = 1.0
SUPERBEE_THETA = 0.0
"""The θ that the compiled stage hands its sweeps when the limiter is superbee (θ of the generalised minmod lies in
[1, 2], so 0 cannot be one): the sweeps branch on it once per row, a run-time choice, not a compiled variant."""
X_MIN, X_MAX, Y_MIN, Y_MAX = range(4)


def uses_superbee(params):
    """True when ``params`` (slot :data:`LIMITER`) picks the superbee limiter."""
    return params.shape[0] > LIMITER and params[LIMITER] == SUPERBEE


def superbee_slopes(q):
    """Superbee (Roe 1985) limited differences (per cell, times Δx) for cells 1..N+2 of a padded array:
    maxmod(minmod(2 b, f), minmod(b, 2 f)) of the backward and forward differences b, f.  Zero unless b and f share
    a sign, and at most 2 min(|b|, |f|) in modulus, so a face value h ± s/2 lies between the two neighbouring cell
    values (step 1 of docs/explanation/time_step.md)."""
    fwd = q[2:] - q[1:-1]
    bwd = q[1:-1] - q[:-2]
    a = 2.0 * bwd
    c = 2.0 * fwd
    return (np.maximum(np.maximum(np.minimum(a, fwd), np.minimum(bwd, c)), 0.0)
            + np.minimum(np.minimum(np.maximum(a, fwd), np.maximum(bwd, c)), 0.0))


def face_states(hp, mp, params):
    """Reconstructed (h, hū) on the left and right of the faces along axis 0: the 1-D twin's
    (:func:`retrogressive.solver.kernels_numpy.face_states`) for the generalised minmod; for superbee the same
    primitive reconstruction (h and the desingularised ū limited, face momentum h ū) with superbee slopes."""
    if not uses_superbee(params):
        return k1.face_states(hp, mp, params)
    sh = superbee_slopes(hp)
    h_l = hp[1:-2] + 0.5 * sh[:-1]
    h_r = hp[2:-1] - 0.5 * sh[1:]
    up, _ = k1._velocity(hp, mp, params[EPS])
    su = superbee_slopes(up)
    u_l = up[1:-2] + 0.5 * su[:-1]
    u_r = up[2:-1] - 0.5 * su[1:]
    return h_l, h_l * u_l, h_r, h_r * u_r


def stage_time_step(dt, amax_x, amax_y, params):
    """The stage's Δt: ``dt`` capped by the step rule of ``params`` (slot :data:`STEP_RULE`) for the largest local
    speeds ``amax_x``, ``amax_y`` of the x and y faces (see docs/explanation/time_step.md)."""
    if params.shape[0] > STEP_RULE and params[STEP_RULE] != 0.0:
        rate = amax_x / params[DX] + amax_y / params[DY]
        if rate > 0.0:
            dt = min(dt, 2.0 * params[CFL] / rate)
        return dt
    if amax_x > 0.0:
        dt = min(dt, params[CFL] * params[DX] / amax_x)
    if amax_y > 0.0:
        dt = min(dt, params[CFL] * params[DY] / amax_y)
    return dt
friction_coefficient = k1.friction_coefficient
"""μ per cell from (h, |hu|): the 1-D twin's law (a law of one's own rebinds this name; solver/custom_law.py)."""


def _gate(inflow, side, n):
    """Bool (n,): the cells along ``side`` inside its inflow gate [first, end) (columns 3, 4 of ``inflow``)."""
    k = np.arange(n)
    return (k >= inflow[side, 3]) & (k < inflow[side, 4])


def fill_ghosts(hp, mxp, myp, codes, inflow):
    """Fill the two ghost layers of each side (for the interior rows / columns only)."""
    ny, nx = hp.shape[0] - 4, hp.shape[1] - 4
    rows = slice(2, ny + 2)
    cols = slice(2, nx + 2)
    # x sides: the normal momentum is mx.
    for side, ghost, inner, wrap in ((X_MIN, (1, 0), (2, 3), (nx + 1, nx)), (X_MAX, (nx + 2, nx + 3), (nx + 1, nx), (2, 3))):
        code = codes[side]
        for g, i, w in zip(ghost, inner, wrap):
            if code == CLOSED:
                hp[rows, g], mxp[rows, g], myp[rows, g] = hp[rows, i], -mxp[rows, i], myp[rows, i]
            elif code == OUTFLOW:
                hp[rows, g], mxp[rows, g], myp[rows, g] = hp[rows, inner[0]], mxp[rows, inner[0]], myp[rows, inner[0]]
            elif code == INFLOW:
                h, u, v = inflow[side, :3]
                gate = _gate(inflow, side, ny)
                hp[rows, g] = np.where(gate, h, hp[rows, i])
                mxp[rows, g] = np.where(gate, h * u, -mxp[rows, i])  # outside the gate: a closed wall
                myp[rows, g] = np.where(gate, h * v, myp[rows, i])
            else:
                hp[rows, g], mxp[rows, g], myp[rows, g] = hp[rows, w], mxp[rows, w], myp[rows, w]
    for side, ghost, inner, wrap in ((Y_MIN, (1, 0), (2, 3), (ny + 1, ny)), (Y_MAX, (ny + 2, ny + 3), (ny + 1, ny), (2, 3))):
        code = codes[side]
        for g, i, w in zip(ghost, inner, wrap):
            if code == CLOSED:
                hp[g, cols], mxp[g, cols], myp[g, cols] = hp[i, cols], mxp[i, cols], -myp[i, cols]
            elif code == OUTFLOW:
                hp[g, cols], mxp[g, cols], myp[g, cols] = hp[inner[0], cols], mxp[inner[0], cols], myp[inner[0], cols]
            elif code == INFLOW:
                h, u, v = inflow[side, :3]
                gate = _gate(inflow, side, nx)
                hp[g, cols] = np.where(gate, h, hp[i, cols])
                mxp[g, cols] = np.where(gate, h * u, mxp[i, cols])
                myp[g, cols] = np.where(gate, h * v, -myp[i, cols])
            else:
                hp[g, cols], mxp[g, cols], myp[g, cols] = hp[w, cols], mxp[w, cols], myp[w, cols]


def transverse_flux(h_l, m_l, n_l, h_r, m_r, n_r, g_cos, eps, scheme):
    """Flux h ū_n v_t of the tangential momentum n through faces, with the local speeds of the normal flux;
    the transverse part of :func:`retrogressive.solver.cell_physics.face_flux_2d`."""
    u_l, _ = k1._velocity(h_l, m_l, eps)
    u_r, _ = k1._velocity(h_r, m_r, eps)
    _, n_l = k1._velocity(h_l, n_l, eps)
    _, n_r = k1._velocity(h_r, n_r, eps)
    c_l = np.sqrt(g_cos * h_l)
    c_r = np.sqrt(g_cos * h_r)
    g_l = n_l * u_l
    g_r = n_r * u_r
    if scheme == k1.KT:
        a = np.maximum(np.abs(u_l) + c_l, np.abs(u_r) + c_r)
        return 0.5 * (g_l + g_r) - 0.5 * a * (n_r - n_l)
    a_plus = np.maximum(np.maximum(u_l + c_l, u_r + c_r), 0.0)
    a_minus = np.minimum(np.minimum(u_l - c_l, u_r - c_r), 0.0)
    span = a_plus - a_minus
    moving = span > 0.0
    inv = 1.0 / np.where(moving, span, 1.0)
    return np.where(moving, (a_plus * g_l - a_minus * g_r + a_plus * a_minus * (n_r - n_l)) * inv, 0.0)


def sweep_fluxes(hp, normal, tangential, params):
    """Fluxes through the faces along axis 0 of padded arrays (1-D reconstruction and flux per line).

    Returns (mass, normal momentum, tangential momentum, local speed), each (n + 1, ...)."""
    h_l, m_l, h_r, m_r = face_states(hp, normal, params)
    _, n_l, _, n_r = face_states(hp, tangential, params)
    scheme = int(params[SCHEME])
    flux_h, flux_m, speed = k1.numerical_flux(h_l, m_l, h_r, m_r, params[G_COS], params[EPS], scheme)
    flux_n = transverse_flux(h_l, m_l, n_l, h_r, m_r, n_r, params[G_COS], params[EPS], scheme)
    return flux_h, flux_m, flux_n, speed


def vector_magnitude(a, b):
    """√(a² + b²), exactly |a| where b = 0 and |b| where a = 0 (twin of the compiled one)."""
    return np.where(b == 0.0, np.abs(a), np.where(a == 0.0, np.abs(b), np.sqrt(a * a + b * b)))


def _boundary_mass_flux(flux, code, hold_inside, hold_wrapped, gate=None):
    if code == CLOSED:
        return np.zeros_like(flux)
    if code == INFLOW and gate is not None:
        return np.where(gate, flux, 0.0)  # a closed wall outside the gate
    if code == OUTFLOW:
        return np.where(hold_inside, 0.0, flux)
    if code == PERIODIC:
        return np.where(hold_inside & hold_wrapped, 0.0, flux)
    return flux


def euler_stage(hp, mxp, myp, h_out, mx_out, my_out, hold, dt, adaptive, params, codes, inflow):
    """One friction-limited forward-Euler stage; returns (dt, mass flux per unit length through each side,
    summed along it: [x_min, x_max, y_min, y_max], positive leaving)."""
    fill_ghosts(hp, mxp, myp, codes, inflow)
    ny, nx = hp.shape[0] - 4, hp.shape[1] - 4
    rows = slice(2, ny + 2)
    cols = slice(2, nx + 2)
    # x faces: lines along x are the transposed interior rows; (nx + 1, ny) -> (ny, nx + 1)
    fx = [a.T for a in sweep_fluxes(hp[rows].T, mxp[rows].T, myp[rows].T, params)]
    fy = sweep_fluxes(hp[:, cols], myp[:, cols], mxp[:, cols], params)
    fxh, fxm, fxn, ax = fx
    fyh, fym, fyn, ay = fy
    if adaptive:
        dt = stage_time_step(dt, ax.max(), ay.max(), params)
    inv_dx = 1.0 / params[DX]
    inv_dy = 1.0 / params[DY]
    h = hp[rows, cols]
    mx = mxp[rows, cols]
    my = myp[rows, cols]
    # Momentum (cell_momentum_2d): driving vector, friction projection that never reverses, static test.
    drive_x = -(fxm[:, 1:] - fxm[:, :-1]) * inv_dx + params[G_SIN] * h - (fyn[1:] - fyn[:-1]) * inv_dy
    drive_y = -(fxn[:, 1:] - fxn[:, :-1]) * inv_dx - (fym[1:] - fym[:-1]) * inv_dy
    m_abs = vector_magnitude(mx, my)
    resist = params[G_COS] * h * friction_coefficient(h, m_abs, params)
    trial_x = mx + dt * drive_x
    trial_y = my + dt * drive_y
    trial = vector_magnitude(trial_x, trial_y)
    stops = trial <= dt * resist
    safe = np.where(stops, 1.0, trial)
    cut = dt * resist
    mx_new = np.where(stops, 0.0, trial_x - cut * (trial_x / safe))
    my_new = np.where(stops, 0.0, trial_y - cut * (trial_y / safe))
    hold[:] = stops & (m_abs == 0.0)
    # Mass: no flux between two cells that hold; boundary faces by the side's rule.
    fxh = fxh.copy()
    fyh = fyh.copy()
    fxh[:, 1:nx][hold[:, :-1] & hold[:, 1:]] = 0.0
    fyh[1:ny][hold[:-1] & hold[1:]] = 0.0
    fxh[:, 0] = _boundary_mass_flux(fxh[:, 0], codes[X_MIN], hold[:, 0], hold[:, nx - 1], _gate(inflow, X_MIN, ny))
    fxh[:, nx] = _boundary_mass_flux(fxh[:, nx], codes[X_MAX], hold[:, nx - 1], hold[:, 0], _gate(inflow, X_MAX, ny))
    fyh[0] = _boundary_mass_flux(fyh[0], codes[Y_MIN], hold[0], hold[ny - 1], _gate(inflow, Y_MIN, nx))
    fyh[ny] = _boundary_mass_flux(fyh[ny], codes[Y_MAX], hold[ny - 1], hold[0], _gate(inflow, Y_MAX, nx))
    h_new = h - dt * (fxh[:, 1:] - fxh[:, :-1]) * inv_dx - dt * (fyh[1:] - fyh[:-1]) * inv_dy
    wet = h_new > params[EPS]
    mx_out[:] = np.where(wet, mx_new, 0.0)
    my_out[:] = np.where(wet, my_new, 0.0)
    h_out[:] = h_new
    out = np.array([-fxh[:, 0].sum() * params[DY], fxh[:, nx].sum() * params[DY],
                    -fyh[0].sum() * params[DX], fyh[ny].sum() * params[DX]])
    return dt, out


def heun_step(h, mx, my, hp, mxp, myp, h1, mx1, my1, hold, dt_max, params, codes, inflow):
    """One SSP-RK2 (Heun) step in place; returns (dt, mass (m³ per unit density) out through each side)."""
    ny, nx = h.shape
    inner = (slice(2, ny + 2), slice(2, nx + 2))
    hp[inner], mxp[inner], myp[inner] = h, mx, my
    dt, out1 = euler_stage(hp, mxp, myp, h1, mx1, my1, hold, dt_max, True, params, codes, inflow)
    hp[inner], mxp[inner], myp[inner] = h1, mx1, my1
    _, out2 = euler_stage(hp, mxp, myp, h1, mx1, my1, hold, dt, False, params, codes, inflow)
    h[:] = 0.5 * (h + h1)
    mx[:] = 0.5 * (mx + mx1)
    my[:] = 0.5 * (my + my1)
    return dt, 0.5 * dt * (out1 + out2)


def advance(h, mx, my, moved, hp, mxp, myp, h1, mx1, my1, hold, out, t, t_stop, max_steps, params, codes, inflow):
    """Step from t towards t_stop (landing on it exactly).  ``moved`` (bool, cells) is or-ed with the cells
    that carry momentum after each step; ``out`` (4) accumulates the mass out through each side.

    Returns ``(t, steps, status)``: 0 = reached t_stop, 1 = step budget used, 2 = non-finite or negative
    state (the arrays then hold it).  Every call starts afresh: this twin updates every cell, so it has no quiet-cell
    intervals to keep from one call to the next (the compiled kernels' memo, :mod:`.kernels_numba`)."""
    steps = 0
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, 1
        dt, crossed = heun_step(h, mx, my, hp, mxp, myp, h1, mx1, my1, hold, t_stop - t, params, codes, inflow)
        out += crossed
        steps += 1
        t = t_stop if dt >= t_stop - t else t + dt
        moved |= (mx != 0.0) | (my != 0.0)
        if not (np.all(np.isfinite(h)) and np.all(np.isfinite(mx)) and np.all(np.isfinite(my)) and h.min() >= 0.0):
            return t, steps, 2
    return t, steps, 0
