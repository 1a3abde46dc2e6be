"""Compiled (Numba) central-scheme kernels (Kurganov–Tadmor or central-upwind), fused loop by loop; twin of :mod:`.kernels_numpy`.

The per-cell physics (reconstruction, face flux, friction, the static test) is inlined from
:mod:`.cell_physics`; only the loops are here.  The functions are module-level and take plain arrays and floats, so ``cache=True`` stores the
machine code on disk and a second process starts without recompiling.  The arithmetic follows
the numpy twin operation by operation; ``tests/test_kernels.py`` checks agreement to 1e-12.

Pass A (reconstruction and face fluxes) on a grid with every cell thicker than the dry threshold
ε runs as loops that vectorise, with branch-free arithmetic (:func:`.cell_physics.wet_face_flux`);
a grid with a thinner cell takes the one scalar loop (:func:`interface_fluxes_scalar`).  Both give
the same fluxes bit for bit (tests/test_kernels.py); on a wet grid the vectorised pass costs
about two thirds of the scalar one (docs/explanation/performance.md).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..numba_cache import key_on_kernel_sources
from .cell_physics import (
    boundary_mass_flux, cell_momentum, cell_variable, face_flux, face_momentum, law_constants, limited_slope,
    wet_cell_variable, wet_face_flux,
)
from .kernels_numpy import CFL, CLOSED, DX, EPS, G_COS, G_SIN, INFLOW, OUTFLOW, RECON, SCHEME, THETA

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)

_JIT = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)
# Since issue 14 the ghosts take the stage time t (time-periodic inflow); the inflow vector has 10 slots.


@nb.njit(inline="always", **_JIT)
def inflow_thickness(h, amplitude, frequency, subharmonic, t):
    """h_in(t) = h (1 + a sin 2πft + b sin πft); see :func:`.kernels_numpy.inflow_thickness`."""
    if amplitude == 0.0 and subharmonic == 0.0:
        return h
    phase = math.pi * frequency * t
    return h * (1.0 + amplitude * math.sin(2.0 * phase) + subharmonic * math.sin(phase))


@nb.njit(**_JIT)
def fill_ghosts(hp, mp, codes, inflow, t):
    n = hp.shape[0] - 4
    left = codes[0]
    right = codes[1]
    if left == CLOSED:
        hp[1] = hp[2]
        hp[0] = hp[3]
        mp[1] = -mp[2]
        mp[0] = -mp[3]
    elif left == OUTFLOW:
        hp[1] = hp[2]
        hp[0] = hp[2]
        mp[1] = mp[2]
        mp[0] = mp[2]
    elif left == INFLOW:
        h_in = inflow_thickness(inflow[0], inflow[4], inflow[5], inflow[6], t)
        hp[1] = h_in
        hp[0] = h_in
        mp[1] = h_in * inflow[1]
        mp[0] = h_in * inflow[1]
    else:
        hp[1] = hp[n + 1]
        hp[0] = hp[n]
        mp[1] = mp[n + 1]
        mp[0] = mp[n]
    if right == CLOSED:
        hp[n + 2] = hp[n + 1]
        hp[n + 3] = hp[n]
        mp[n + 2] = -mp[n + 1]
        mp[n + 3] = -mp[n]
    elif right == OUTFLOW:
        hp[n + 2] = hp[n + 1]
        hp[n + 3] = hp[n + 1]
        mp[n + 2] = mp[n + 1]
        mp[n + 3] = mp[n + 1]
    elif right == INFLOW:
        h_in = inflow_thickness(inflow[2], inflow[7], inflow[8], inflow[9], t)
        hp[n + 2] = h_in
        hp[n + 3] = h_in
        mp[n + 2] = h_in * inflow[3]
        mp[n + 3] = h_in * inflow[3]
    else:
        hp[n + 2] = hp[2]
        hp[n + 3] = hp[3]
        mp[n + 2] = mp[2]
        mp[n + 3] = mp[3]


@nb.njit(**_JIT)
def interface_fluxes(hp, mp, q, speed, thin, flux_h, flux_m, theta, eps, g_cos, scheme, recon):
    """Pass A: fluxes at the N+1 faces of the padded state (ghosts filled) and the largest local
    speed; bit for bit :func:`interface_fluxes_scalar`.  q is hū or ū (see cell_variable); ``q``,
    ``speed`` and ``thin`` (int64, N+4) are scratch.

    A grid with a cell at or below ε (a dry bed, a front) takes the scalar loop: redoing its thin
    faces after the vectorised loop was measured slower than the scalar loop alone.  On a wet grid
    the reconstructed faces lie between their cells' values, so a thin face is all but impossible;
    one (from rounding) is still listed and redone with the desingularised flux.
    """
    n4 = hp.shape[0]
    faces = n4 - 3
    count = 0
    for i in range(n4):
        count += 0 if hp[i] > eps else 1
    if count:
        return interface_fluxes_scalar(hp, mp, flux_h, flux_m, speed, theta, eps, g_cos, scheme, recon)
    for i in range(n4):
        q[i] = wet_cell_variable(hp[i], mp[i], recon)
    for k in range(faces):
        p = k + 1
        h_l = hp[p] + 0.5 * limited_slope(hp[p - 1], hp[p], hp[p + 1], theta)
        h_r = hp[p + 1] - 0.5 * limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
        m_l = face_momentum(h_l, q[p] + 0.5 * limited_slope(q[p - 1], q[p], q[p + 1], theta), recon)
        m_r = face_momentum(h_r, q[p + 1] - 0.5 * limited_slope(q[p], q[p + 1], q[p + 2], theta), recon)
        flux_h[k], flux_m[k], speed[k] = wet_face_flux(h_l, m_l, h_r, m_r, g_cos, scheme)
        count += 0 if (h_l > eps and h_r > eps) else 1
    if count:
        # List the thin faces, then redo only those (a loop that tested every face would be
        # vectorised with masks and evaluate the desingularised flux on every face).
        count = 0
        for k in range(faces):
            p = k + 1
            h_l = hp[p] + 0.5 * limited_slope(hp[p - 1], hp[p], hp[p + 1], theta)
            h_r = hp[p + 1] - 0.5 * limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
            if not (h_l > eps and h_r > eps):
                thin[count] = k
                count += 1
        for t in range(count):
            k = thin[t]
            p = k + 1
            h_l = hp[p] + 0.5 * limited_slope(hp[p - 1], hp[p], hp[p + 1], theta)
            h_r = hp[p + 1] - 0.5 * limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
            m_l = face_momentum(h_l, q[p] + 0.5 * limited_slope(q[p - 1], q[p], q[p + 1], theta), recon)
            m_r = face_momentum(h_r, q[p + 1] - 0.5 * limited_slope(q[p], q[p + 1], q[p + 2], theta), recon)
            flux_h[k], flux_m[k], speed[k] = face_flux(h_l, m_l, h_r, m_r, g_cos, eps, scheme)
    amax = 0.0
    for k in range(faces):
        amax = max(amax, speed[k])
    return amax


@nb.njit(**_JIT)
def interface_fluxes_scalar(hp, mp, flux_h, flux_m, speed, theta, eps, g_cos, scheme, recon):
    """Pass A as one scalar loop that carries each cell's slopes to the next face: what
    :func:`interface_fluxes` runs on a grid with a thin cell, and its reference on a wet one
    (``speed`` is not written)."""
    n = hp.shape[0] - 4
    amax = 0.0
    q0 = cell_variable(hp[0], mp[0], eps, recon)
    q1 = cell_variable(hp[1], mp[1], eps, recon)
    q2 = cell_variable(hp[2], mp[2], eps, recon)
    sh_left = limited_slope(hp[0], hp[1], hp[2], theta)
    sq_left = limited_slope(q0, q1, q2, theta)
    for k in range(n + 1):
        p = k + 1
        q3 = cell_variable(hp[p + 2], mp[p + 2], eps, recon)
        sh_right = limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
        sq_right = limited_slope(q1, q2, q3, theta)
        h_l = hp[p] + 0.5 * sh_left
        h_r = hp[p + 1] - 0.5 * sh_right
        m_l = face_momentum(h_l, q1 + 0.5 * sq_left, recon)
        m_r = face_momentum(h_r, q2 - 0.5 * sq_right, recon)
        flux_h[k], flux_m[k], a = face_flux(h_l, m_l, h_r, m_r, g_cos, eps, scheme)
        amax = max(amax, a)
        sh_left = sh_right
        sq_left = sq_right
        q1 = q2
        q2 = q3
    return amax


@nb.njit(**_JIT)
def euler_stage(hp, mp, q, speed, thin, h_out, m_out, flux_h, flux_m, hold, dt, adaptive, params, codes, inflow, t):
    """One friction-limited forward-Euler stage at time t; see :func:`.kernels_numpy.euler_stage`.  ``q``,
    ``speed`` and ``thin`` are the scratch arrays of :func:`interface_fluxes`."""
    fill_ghosts(hp, mp, codes, inflow, t)
    n = hp.shape[0] - 4
    g_cos = params[G_COS]
    g_sin = params[G_SIN]
    theta = params[THETA]
    eps = params[EPS]
    law = law_constants(params)
    scheme = int(params[SCHEME])
    recon = int(params[RECON])
    amax = interface_fluxes(hp, mp, q, speed, thin, flux_h, flux_m, theta, eps, g_cos, scheme, recon)
    if adaptive and amax > 0.0:
        dt = min(dt, params[CFL] * params[DX] / amax)
    inv_dx = 1.0 / params[DX]
    # Pass B: momentum with friction that never reverses motion; the static test (3.8).
    for j in range(n):
        m_out[j], hold[j] = cell_momentum(hp[j + 2], mp[j + 2], flux_m[j], flux_m[j + 1], dt, inv_dx, g_sin, g_cos, eps, law)
    # Pass C: mass, with no flux between two cells that hold.
    # (selects, not branches, so that both loops vectorise)
    for k in range(1, n):
        flux_h[k] = 0.0 if hold[k - 1] & hold[k] else flux_h[k]
    flux_h[0] = boundary_mass_flux(flux_h[0], codes[0], hold[0], hold[n - 1])
    flux_h[n] = boundary_mass_flux(flux_h[n], codes[1], hold[n - 1], hold[0])
    for j in range(n):
        h_new = hp[j + 2] - dt * (flux_h[j + 1] - flux_h[j]) * inv_dx
        h_out[j] = h_new
        m_out[j] = m_out[j] if h_new > eps else 0.0
    return dt, flux_h[0], flux_h[n]


@nb.njit(**_JIT)
def heun_step(h, m, hp, mp, q, speed, thin, h1, m1, flux_h, flux_m, hold, dt_max, params, codes, inflow, t):
    """One SSP-RK2 (Heun) step in place; see :func:`.kernels_numpy.heun_step`."""
    n = h.shape[0]
    for j in range(n):
        hp[j + 2] = h[j]
        mp[j + 2] = m[j]
    dt, fl1, fr1 = euler_stage(hp, mp, q, speed, thin, h1, m1, flux_h, flux_m, hold, dt_max, True, params, codes,
                               inflow, t)
    for j in range(n):
        hp[j + 2] = h1[j]
        mp[j + 2] = m1[j]
    dt2, fl2, fr2 = euler_stage(hp, mp, q, speed, thin, h1, m1, flux_h, flux_m, hold, dt, False, params, codes,
                                inflow, t + dt)
    for j in range(n):
        h[j] = 0.5 * (h[j] + h1[j])
        m[j] = 0.5 * (m[j] + m1[j])
    return dt, -0.5 * dt * (fl1 + fl2), 0.5 * dt * (fr1 + fr2)


@nb.njit(**_JIT)
def advance(h, m, hp, mp, h1, m1, flux_h, flux_m, hold, t, t_stop, max_steps, params, codes, inflow):
    """Step from t to t_stop; see :func:`.kernels_numpy.advance`."""
    steps = 0
    out_l = 0.0
    out_r = 0.0
    n = h.shape[0]
    q = np.empty(n + 4)  # scratch of pass A (allocated per call: the stepper's work arrays stay as they are)
    speed = np.empty(n + 1)
    thin = np.empty(n + 4, dtype=np.int64)
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, out_l, out_r, 1
        dt, dl, dr = heun_step(h, m, hp, mp, q, speed, thin, h1, m1, flux_h, flux_m, hold, t_stop - t, params, codes,
                               inflow, t)
        steps += 1
        out_l += dl
        out_r += dr
        t = t_stop if dt >= t_stop - t else t + dt
        ok = True
        for j in range(n):  # no early exit, so the loop vectorises; x - x == 0 iff x is finite
            ok &= (h[j] >= 0.0) & (m[j] - m[j] == 0.0)
        if not ok:
            return t, steps, out_l, out_r, 2
    return t, steps, out_l, out_r, 0
