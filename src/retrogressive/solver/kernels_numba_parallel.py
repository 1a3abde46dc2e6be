"""Multi-core variant of :mod:`.kernels_numba` (Numba ``prange``), same arithmetic.

The serial kernel carries each cell's limited slope from one face to the next; here every face
recomputes the slopes of its two cells so the faces are independent, and the three passes run
over the cores.  Threads cost a fork/join per pass (six per step), so this pays only on large
grids; see docs/explanation/performance.md for the measured speed-up.  Select it with
``SolverOptions(backend="numba-parallel")``.

Its cached machine code is keyed on the functions it inlines from :mod:`.cell_physics` and
:mod:`.kernels_numba` too (:func:`retrogressive.numba_cache.key_on_kernel_sources`).
"""

from __future__ import annotations

import numba as nb

from ..numba_cache import key_on_kernel_sources, prefer_passive_openmp
from .cell_physics import (
    boundary_mass_flux, cell_momentum, cell_variable, face_flux, face_momentum, law_constants, limited_slope,
)
from .kernels_numba import fill_ghosts
from .kernels_numpy import CFL, DX, EPS, G_COS, G_SIN, RECON, SCHEME, THETA

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)
prefer_passive_openmp()  # before Numba starts its threads

_SERIAL = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)
_JIT = dict(_SERIAL, parallel=True)


@nb.njit(**_JIT)
def euler_stage(hp, mp, h_out, m_out, flux_h, flux_m, speed, hold, dt, adaptive, params, codes, inflow, t):
    """One friction-limited forward-Euler stage; see :func:`.kernels_numpy.euler_stage`."""
    fill_ghosts(hp, mp, codes, inflow, t)
    n = hp.shape[0] - 4
    g_cos = params[G_COS]
    g_sin = params[G_SIN]
    theta = params[THETA]
    eps = params[EPS]
    law = law_constants(params)
    scheme = int(params[SCHEME])
    recon = int(params[RECON])
    for k in nb.prange(n + 1):
        p = k + 1
        q0 = cell_variable(hp[p - 1], mp[p - 1], eps, recon)
        q1 = cell_variable(hp[p], mp[p], eps, recon)
        q2 = cell_variable(hp[p + 1], mp[p + 1], eps, recon)
        q3 = cell_variable(hp[p + 2], mp[p + 2], eps, recon)
        sh_left = limited_slope(hp[p - 1], hp[p], hp[p + 1], theta)
        sq_left = limited_slope(q0, q1, q2, theta)
        sh_right = limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
        sq_right = limited_slope(q1, q2, q3, theta)
        h_l = hp[p] + 0.5 * sh_left
        h_r = hp[p + 1] - 0.5 * sh_right
        m_l = face_momentum(h_l, q1 + 0.5 * sq_left, recon)
        m_r = face_momentum(h_r, q2 - 0.5 * sq_right, recon)
        flux_h[k], flux_m[k], speed[k] = face_flux(h_l, m_l, h_r, m_r, g_cos, eps, scheme)
    if adaptive:
        amax = speed.max()
        if amax > 0.0:
            dt = min(dt, params[CFL] * params[DX] / amax)
    inv_dx = 1.0 / params[DX]
    for j in nb.prange(n):
        m_out[j], hold[j] = cell_momentum(hp[j + 2], mp[j + 2], flux_m[j], flux_m[j + 1], dt, inv_dx, g_sin, g_cos, eps, law)
    for k in nb.prange(1, n):
        if hold[k - 1] and hold[k]:
            flux_h[k] = 0.0
    flux_h[0] = boundary_mass_flux(flux_h[0], codes[0], hold[0], hold[n - 1])
    flux_h[n] = boundary_mass_flux(flux_h[n], codes[1], hold[n - 1], hold[0])
    for j in nb.prange(n):
        h_new = hp[j + 2] - dt * (flux_h[j + 1] - flux_h[j]) * inv_dx
        h_out[j] = h_new
        if not h_new > eps:
            m_out[j] = 0.0
    return dt, flux_h[0], flux_h[n]


@nb.njit(**_JIT)
def _load(dst_h, dst_m, src_h, src_m):
    for j in nb.prange(src_h.shape[0]):
        dst_h[j + 2] = src_h[j]
        dst_m[j + 2] = src_m[j]


@nb.njit(**_JIT)
def _average(h, m, h1, m1):
    """U <- (U + U2)/2; returns the number of cells with a negative or non-finite state."""
    bad = 0
    for j in nb.prange(h.shape[0]):
        h[j] = 0.5 * (h[j] + h1[j])
        m[j] = 0.5 * (m[j] + m1[j])
        if not ((h[j] >= 0.0) & (m[j] - m[j] == 0.0)):
            bad += 1
    return bad


@nb.njit(**_SERIAL)
def advance(h, m, hp, mp, h1, m1, flux_h, flux_m, speed, hold, t, t_stop, max_steps, params, codes, inflow):
    """Step from t to t_stop; see :func:`.kernels_numpy.advance`."""
    steps = 0
    out_l = 0.0
    out_r = 0.0
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, out_l, out_r, 1
        _load(hp, mp, h, m)
        dt, fl1, fr1 = euler_stage(hp, mp, h1, m1, flux_h, flux_m, speed, hold, t_stop - t, True, params, codes, inflow, t)
        _load(hp, mp, h1, m1)
        _, fl2, fr2 = euler_stage(hp, mp, h1, m1, flux_h, flux_m, speed, hold, dt, False, params, codes, inflow, t + dt)
        bad = _average(h, m, h1, m1)
        steps += 1
        out_l += -0.5 * dt * (fl1 + fl2)
        out_r += 0.5 * dt * (fr1 + fr2)
        t = t_stop if dt >= t_stop - t else t + dt
        if bad > 0:
            return t, steps, out_l, out_r, 2
    return t, steps, out_l, out_r, 0
