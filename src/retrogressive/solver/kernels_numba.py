"""Compiled (Numba) central-scheme kernels (Kurganov–Tadmor or central-upwind), fused loop by loop; twin of :mod:`.kernels_numpy`.

The functions are module-level and take plain arrays and floats, so ``cache=True`` stores the
machine code on disk and a second process starts without recompiling.  The arithmetic follows
the numpy twin operation by operation; ``tests/test_kernels.py`` checks agreement to 1e-12.
"""

from __future__ import annotations

import math

import numba as nb

from .kernels_numpy import (
    CFL, CLOSED, COULOMB, DX, EPS, G_COS, G_SIN, INFLOW, KT, LAW, NO_FRICTION, OUTFLOW, P0, PRIMITIVE, RECON,
    RELEASE, SCHEME, THETA,
)

_JIT = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)
SQRT2 = math.sqrt(2.0)


@nb.njit(**_JIT)
def fill_ghosts(hp, mp, codes, inflow):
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
        hp[1] = inflow[0]
        hp[0] = inflow[0]
        mp[1] = inflow[0] * inflow[1]
        mp[0] = inflow[0] * inflow[1]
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
        hp[n + 2] = inflow[2]
        hp[n + 3] = inflow[2]
        mp[n + 2] = inflow[2] * inflow[3]
        mp[n + 3] = inflow[2] * inflow[3]
    else:
        hp[n + 2] = hp[2]
        hp[n + 3] = hp[3]
        mp[n + 2] = mp[2]
        mp[n + 3] = mp[3]


@nb.njit(inline="always", **_JIT)
def _limited_slope(qm, q0, qp, theta):
    """Generalised minmod of θ·backward, central, θ·forward differences."""
    fwd = qp - q0
    bwd = q0 - qm
    a = theta * bwd
    b = 0.5 * (fwd + bwd)
    c = theta * fwd
    # branch-free minmod: the least-modulus argument when all share a sign, else 0
    return max(min(min(a, b), c), 0.0) + min(max(max(a, b), c), 0.0)


@nb.njit(inline="always", **_JIT)
def _velocity(h, m, eps):
    """Desingularised velocity (Kurganov & Petrova 2007) and the matching momentum."""
    if h > eps:
        return m / h, m
    u = SQRT2 * h * m / math.sqrt(h * h * h * h + eps**4)
    return u, h * u


@nb.njit(inline="always", **_JIT)
def _intermediate_weight(Fr, h, beta_star, kappa, release):
    """(Fr/β*)^κ of (3.7), its chord below Fr_ε = release/√h for κ < 1; see the numpy twin."""
    ratio = Fr / beta_star
    if kappa == 1.0:
        return ratio
    if kappa > 1.0 or release <= 0.0:
        return ratio**kappa
    fr_eps = min(release / math.sqrt(h), beta_star)
    if Fr < fr_eps:
        return (fr_eps / beta_star) ** kappa * (Fr / fr_eps)
    return ratio**kappa


@nb.njit(inline="always", **_JIT)
def _friction(h, m, law, mu1, mu2, mu3, L, beta, beta_star, kappa, release, g_cos, eps):
    """μ for one cell: μ(h, Fr) (3.6)–(3.7) when moving, the static maximum μ_start(h) at rest."""
    if law == NO_FRICTION:
        return 0.0
    if law == COULOMB:
        return mu1
    mu_start = mu3 + (mu2 - mu1) * L / (L + h)
    if m == 0.0:
        return mu_start
    if h > eps:
        Fr = abs(m) / (h * math.sqrt(g_cos * h))
    else:
        Fr = 0.0
    if Fr >= beta_star:
        return mu1 + (mu2 - mu1) * (L * Fr) / (L * Fr + h * beta)
    mu_dyn_star = mu1 + (mu2 - mu1) * (L * beta_star) / (L * beta_star + h * beta)
    weight = _intermediate_weight(Fr, h, beta_star, kappa, release)
    return weight * (mu_dyn_star - mu_start) + mu_start


@nb.njit(inline="always", **_JIT)
def law_constants(params):
    """(law code, μ1, μ2, μ3, 𝓛, β, β*, κ, release) from the parameter vector."""
    return (int(params[LAW]), params[P0], params[P0 + 1], params[P0 + 2], params[P0 + 3], params[P0 + 4],
            params[P0 + 5], params[P0 + 6], params[RELEASE])


@nb.njit(inline="always", **_JIT)
def face_flux(h_l, m_l, h_r, m_r, g_cos, eps, scheme):
    """Flux at one face from its two reconstructed states: KT (Kurganov & Tadmor 2000, eq. 4.6) or
    central-upwind (Kurganov, Noelle & Petrova 2001); see :func:`.kernels_numpy.numerical_flux`."""
    u_l, m_l = _velocity(h_l, m_l, eps)
    u_r, m_r = _velocity(h_r, m_r, eps)
    c_l = math.sqrt(g_cos * h_l)
    c_r = math.sqrt(g_cos * h_r)
    f_l = m_l * u_l + 0.5 * g_cos * h_l * h_l
    f_r = m_r * u_r + 0.5 * g_cos * h_r * h_r
    if scheme == KT:
        a = max(abs(u_l) + c_l, abs(u_r) + c_r)
        flux_h = 0.5 * (m_l + m_r) - 0.5 * a * (h_r - h_l)
        flux_m = 0.5 * (f_l + f_r) - 0.5 * a * (m_r - m_l)
        return flux_h, flux_m, a
    a_plus = max(max(u_l + c_l, u_r + c_r), 0.0)
    a_minus = min(min(u_l - c_l, u_r - c_r), 0.0)
    span = a_plus - a_minus
    if not span > 0.0:
        return 0.0, 0.0, 0.0
    inv = 1.0 / span
    prod = a_plus * a_minus
    flux_h = (a_plus * m_l - a_minus * m_r + prod * (h_r - h_l)) * inv
    flux_m = (a_plus * f_l - a_minus * f_r + prod * (m_r - m_l)) * inv
    return flux_h, flux_m, max(a_plus, -a_minus)


@nb.njit(inline="always", **_JIT)
def cell_variable(h, m, eps, recon):
    """The variable reconstructed besides h: hū (conservative) or the desingularised ū (primitive)."""
    if recon == PRIMITIVE:
        u, _ = _velocity(h, m, eps)
        return u
    return m


@nb.njit(inline="always", **_JIT)
def face_momentum(h, q, recon):
    """Face momentum from the reconstructed h and q: q itself, or h ū recomputed (primitive)."""
    if recon == PRIMITIVE:
        return h * q
    return q


@nb.njit(inline="always", **_JIT)
def cell_momentum(h, m, flux_m_left, flux_m_right, dt, inv_dx, g_sin, g_cos, eps, law):
    """New momentum and hold flag of one cell: driving force, friction that never reverses motion,
    and for a cell at rest the static test |driving| <= g h cos ζ μ_start(h) (3.8)."""
    code, mu1, mu2, mu3, L, beta, beta_star, kappa, release = law
    driving = -(flux_m_right - flux_m_left) * inv_dx + g_sin * h
    resist = g_cos * h * _friction(h, m, code, mu1, mu2, mu3, L, beta, beta_star, kappa, release, g_cos, eps)
    trial = m + dt * driving
    if abs(trial) <= dt * resist:
        return 0.0, m == 0.0
    return trial - dt * resist * (1.0 if trial > 0.0 else -1.0), False


@nb.njit(**_JIT)
def euler_stage(hp, mp, h_out, m_out, flux_h, flux_m, hold, dt, adaptive, params, codes, inflow):
    """One friction-limited forward-Euler stage; see :func:`.kernels_numpy.euler_stage`."""
    fill_ghosts(hp, mp, codes, inflow)
    n = hp.shape[0] - 4
    g_cos = params[G_COS]
    g_sin = params[G_SIN]
    theta = params[THETA]
    eps = params[EPS]
    law = law_constants(params)
    scheme = int(params[SCHEME])
    recon = int(params[RECON])
    # Pass A: reconstruction and interface fluxes; q is hū or ū (see cell_variable).
    amax = 0.0
    q0 = cell_variable(hp[0], mp[0], eps, recon)
    q1 = cell_variable(hp[1], mp[1], eps, recon)
    q2 = cell_variable(hp[2], mp[2], eps, recon)
    sh_left = _limited_slope(hp[0], hp[1], hp[2], theta)
    sq_left = _limited_slope(q0, q1, q2, theta)
    for k in range(n + 1):
        p = k + 1
        q3 = cell_variable(hp[p + 2], mp[p + 2], eps, recon)
        sh_right = _limited_slope(hp[p], hp[p + 1], hp[p + 2], theta)
        sq_right = _limited_slope(q1, q2, q3, theta)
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
    if adaptive and amax > 0.0:
        dt = min(dt, params[CFL] * params[DX] / amax)
    inv_dx = 1.0 / params[DX]
    # Pass B: momentum with friction that never reverses motion; the static test (3.8).
    for j in range(n):
        m_out[j], hold[j] = cell_momentum(hp[j + 2], mp[j + 2], flux_m[j], flux_m[j + 1], dt, inv_dx, g_sin, g_cos, eps, law)
    # Pass C: mass, with no flux between two cells that hold.
    for k in range(1, n):
        if hold[k - 1] and hold[k]:
            flux_h[k] = 0.0
    flux_h[0] = _boundary_flux(flux_h[0], codes[0], hold[0], hold[n - 1])
    flux_h[n] = _boundary_flux(flux_h[n], codes[1], hold[n - 1], hold[0])
    for j in range(n):
        h_new = hp[j + 2] - dt * (flux_h[j + 1] - flux_h[j]) * inv_dx
        h_out[j] = h_new
        if not h_new > eps:
            m_out[j] = 0.0
    return dt, flux_h[0], flux_h[n]


@nb.njit(inline="always", **_JIT)
def _boundary_flux(flux, code, hold_inside, hold_wrapped):
    if code == CLOSED:
        return 0.0
    if code == OUTFLOW and hold_inside:
        return 0.0
    if code == 3 and hold_inside and hold_wrapped:
        return 0.0
    return flux


@nb.njit(**_JIT)
def heun_step(h, m, hp, mp, h1, m1, flux_h, flux_m, hold, dt_max, params, codes, inflow):
    """One SSP-RK2 (Heun) step in place; see :func:`.kernels_numpy.heun_step`."""
    n = h.shape[0]
    for j in range(n):
        hp[j + 2] = h[j]
        mp[j + 2] = m[j]
    dt, fl1, fr1 = euler_stage(hp, mp, h1, m1, flux_h, flux_m, hold, dt_max, True, params, codes, inflow)
    for j in range(n):
        hp[j + 2] = h1[j]
        mp[j + 2] = m1[j]
    dt2, fl2, fr2 = euler_stage(hp, mp, h1, m1, flux_h, flux_m, hold, dt, False, params, codes, inflow)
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
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, out_l, out_r, 1
        dt, dl, dr = heun_step(h, m, hp, mp, h1, m1, flux_h, flux_m, hold, t_stop - t, params, codes, inflow)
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
