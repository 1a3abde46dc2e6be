"""Compiled (Numba, one core) 2-D kernels; twin of :mod:`.kernels_numpy`.

The per-cell physics is inlined from :mod:`retrogressive.solver.cell_physics` (the cached machine
code is keyed on that file too: :func:`retrogressive.numba_cache.key_on_kernel_sources`):
the x and y sweeps call the same reconstruction and face flux as the 1-D kernels, the cell
update calls the 2-D friction projection and static test.  Only the loops are here.

Each sweep first fills a row of limited slopes (a loop without carried dependencies, so it
vectorises) and then the faces of that row from them.  Cells whose update would repeat their last
one exactly (held, with an unchanged stencil) are skipped; see "The quiet-cell skip" below.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..numba_cache import key_on_kernel_sources
from ..solver.cell_physics import (
    boundary_mass_flux, cell_momentum_2d, cell_variable, law_constants, limited_slope, reconstructed_face_flux,
    reconstructed_thickness, wet_cell_variable,
)
from ..solver.kernels_numpy import (
    CFL, CLOSED, COULOMB, DX, EPS, G_COS, G_SIN, HYSTERETIC, INFLOW, NO_FRICTION, OUTFLOW, PERIODIC, RECON,
    SCHEME, THETA,
)
from .kernels_numpy import ACTIVE_SET, DY, LIMITER, STEP_RULE, SUPERBEE, SUPERBEE_THETA, X_MAX, X_MIN, Y_MAX, Y_MIN

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)

_JIT = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)


@nb.njit(inline="always", **_JIT)
def _ghost(code, inside, nearest, wrapped, value, reflect):
    """Ghost value for a side: the mirror (closed; ``reflect`` negates the normal momentum), the nearest cell
    (outflow), the prescribed ``value`` (inflow) or the wrapped cell (periodic)."""
    if code == CLOSED:
        return -inside if reflect else inside
    if code == OUTFLOW:
        return nearest
    if code == INFLOW:
        return value
    return wrapped


@nb.njit(inline="always", **_JIT)
def side_code(codes, inflow, side, k):
    """The boundary code cell ``k`` along ``side`` sees: an inflow side is a closed wall outside its gate
    [first, end) (columns 3, 4 of ``inflow``; issue 24)."""
    code = codes[side]
    if code == INFLOW and not (inflow[side, 3] <= k < inflow[side, 4]):
        return CLOSED
    return code


@nb.njit(**_JIT)
def fill_ghosts(hp, mxp, myp, codes, inflow):
    ny = hp.shape[0] - 4
    nx = hp.shape[1] - 4
    for side in (X_MIN, X_MAX):
        h_in = inflow[side, 0]
        mx_in = h_in * inflow[side, 1]
        my_in = h_in * inflow[side, 2]
        for r in range(2, ny + 2):
            code = side_code(codes, inflow, side, r - 2)
            for g in range(2):
                if side == X_MIN:
                    gc, ic, nc, wc = 1 - g, 2 + g, 2, nx + 1 - g
                else:
                    gc, ic, nc, wc = nx + 2 + g, nx + 1 - g, nx + 1, 2 + g
                hp[r, gc] = _ghost(code, hp[r, ic], hp[r, nc], hp[r, wc], h_in, False)
                mxp[r, gc] = _ghost(code, mxp[r, ic], mxp[r, nc], mxp[r, wc], mx_in, True)
                myp[r, gc] = _ghost(code, myp[r, ic], myp[r, nc], myp[r, wc], my_in, False)
    for side in (Y_MIN, Y_MAX):
        h_in = inflow[side, 0]
        mx_in = h_in * inflow[side, 1]
        my_in = h_in * inflow[side, 2]
        for g in range(2):
            if side == Y_MIN:
                gr, ir, nr, wr = 1 - g, 2 + g, 2, ny + 1 - g
            else:
                gr, ir, nr, wr = ny + 2 + g, ny + 1 - g, ny + 1, 2 + g
            for c in range(2, nx + 2):
                code = side_code(codes, inflow, side, c - 2)
                hp[gr, c] = _ghost(code, hp[ir, c], hp[nr, c], hp[wr, c], h_in, False)
                mxp[gr, c] = _ghost(code, mxp[ir, c], mxp[nr, c], mxp[wr, c], mx_in, False)
                myp[gr, c] = _ghost(code, myp[ir, c], myp[nr, c], myp[wr, c], my_in, True)


# --- The quiet-cell skip ----------------------------------------------------------------------
# A cell whose last update left it held (at rest, h unchanged) and whose stencil (every cell within
# QUIET_RADIUS in x and y: the faces' reconstructions reach 2 cells, the hold flags of its four
# neighbours one more) has not changed since is "quiet": its update would repeat the last one exactly,
# so it is skipped.  Each row keeps the interval [lo, hi) of its cells that must be updated (an empty
# interval is lo = nx, hi = 0); the intervals come from those of the cells that changed or moved in the
# previous stage.  The first stage of a call of :func:`advance` updates every cell, unless the call resumes
# where the last one stopped (see "Quiet cells kept from one call to the next" below), and so does every
# stage when a side is periodic or the ACTIVE_SET slot of the parameters is 0.  Faces and face speeds of
# quiet cells keep their stored values (the largest speed of each face row is cached for the CFL step).
QUIET_RADIUS = 3


@nb.njit(inline="always", **_JIT)
def _hull(lo_a, hi_a, lo_b, hi_b):
    return min(lo_a, lo_b), max(hi_a, hi_b)


@nb.njit(**_JIT)
def all_active(spans, nx):
    """Every row's whole interval [0, nx)."""
    for j in range(spans.shape[0]):
        spans[j, 0] = 0
        spans[j, 1] = nx


@nb.njit(**_JIT)
def expand_busy(busy_a, busy_b, act, nx):
    """act[j]: the cells within QUIET_RADIUS (a box) of a busy cell of ``busy_a`` or ``busy_b``."""
    ny = act.shape[0]
    for j in range(ny):
        lo = nx
        hi = 0
        for d in range(max(0, j - QUIET_RADIUS), min(ny, j + QUIET_RADIUS + 1)):
            lo, hi = _hull(lo, hi, busy_a[d, 0], busy_a[d, 1])
            lo, hi = _hull(lo, hi, busy_b[d, 0], busy_b[d, 1])
        if hi > lo:
            act[j, 0] = max(0, lo - QUIET_RADIUS)
            act[j, 1] = min(nx, hi + QUIET_RADIUS)
        else:
            act[j, 0] = nx
            act[j, 1] = 0


@nb.njit(inline="always", **_JIT)
def face_row_span(act, k):
    """Columns [lo, hi) of the y faces of face row k (between rows k - 1 and k) next to an updated cell."""
    ny = act.shape[0]
    row = min(k, ny - 1)
    lo, hi = act[row, 0], act[row, 1]
    if 0 < k < ny:
        lo, hi = _hull(lo, hi, act[k - 1, 0], act[k - 1, 1])
    return lo, hi


# --- The passes ---------------------------------------------------------------------------------
@nb.njit(inline="always", **_JIT)
def cell_variables_span(hp, mxp, myp, up, vp, r, c0, c1, eps, recon):
    """The reconstructed variables (ū, v̄) desingularised, or (hū, hv̄), of padded row r, columns [c0, c1).

    Cells thicker than ε and dry ones (h = 0) first, branch-free (the loop vectorises); then, if there are
    any, the thin ones (0 < h <= ε) with the desingularised velocity."""
    h_row = hp[r, c0:c1]  # views from c0: the loops vectorise only from index 0
    mx_row = mxp[r, c0:c1]
    my_row = myp[r, c0:c1]
    u_row = up[r, c0:c1]
    v_row = vp[r, c0:c1]
    n = h_row.shape[0]
    thin = 0
    for c in range(n):
        h = h_row[c]
        dry = h == 0.0  # a dry cell has ū = 0 (and hū = 0) in the desingularised form too
        u_row[c] = 0.0 if dry else wet_cell_variable(h, mx_row[c], recon)
        v_row[c] = 0.0 if dry else wet_cell_variable(h, my_row[c], recon)
        thin += 1 if (h <= eps) & (h != 0.0) else 0
    if thin:
        for c in range(n):
            h = h_row[c]
            if (h <= eps) & (h != 0.0):
                u_row[c] = cell_variable(h, mx_row[c], eps, recon)
                v_row[c] = cell_variable(h, my_row[c], eps, recon)


@nb.njit(**_JIT)
def row_cell_variables(hp, mxp, myp, up, vp, r, c0, c1, eps, recon):
    """:func:`cell_variables_span` as a function of its own: the passes that need it call this one compiled copy
    (inlined into each, its two loops made the first compilation about a sixth longer)."""
    cell_variables_span(hp, mxp, myp, up, vp, r, c0, c1, eps, recon)


@nb.njit(**_JIT)
def cell_variables(hp, mxp, myp, up, vp, eps, recon):
    """Cell variables of the ghost cells (those of the other cells come with the state: :func:`_load`,
    :func:`mass_busy_row`)."""
    rows, cols = hp.shape
    for r in (0, 1, rows - 2, rows - 1):
        row_cell_variables(hp, mxp, myp, up, vp, r, 0, cols, eps, recon)
    for j in range(rows - 4):
        r = j + 2
        row_cell_variables(hp, mxp, myp, up, vp, r, 0, 2, eps, recon)
        row_cell_variables(hp, mxp, myp, up, vp, r, cols - 2, cols, eps, recon)


@nb.njit(inline="always", **_JIT)
def _needs_desingularised(h_l, h_r, eps):
    """Whether a face must take the desingularised flux: a side at or below ε, unless both sides are
    exactly dry (h = 0), whose flux the branch-free arithmetic already gets right (no wave speed, so
    every flux is selected to 0, as the desingularised flux has it)."""
    return not ((h_l > eps) & (h_r > eps)) and not ((h_l == 0.0) & (h_r == 0.0))


@nb.njit(inline="always", **_JIT)
def _row_max(speed):
    amax = 0.0
    for k in range(speed.shape[0]):
        amax = max(amax, speed[k])
    return amax


@nb.njit(inline="always", **_JIT)
def superbee_slope(qm, q0, qp):
    """Superbee (Roe 1985): maxmod(minmod(2 b, f), minmod(b, 2 f)) of the backward and forward differences b, f,
    branch-free; twin of :func:`.kernels_numpy.superbee_slopes`."""
    fwd = qp - q0
    bwd = q0 - qm
    a = 2.0 * bwd
    c = 2.0 * fwd
    return max(max(min(a, fwd), min(bwd, c)), 0.0) + min(min(max(a, fwd), max(bwd, c)), 0.0)


@nb.njit(inline="always", **_JIT)
def stage_theta(params):
    """The θ the sweeps take: params[THETA] for the generalised minmod, :data:`.kernels_numpy.SUPERBEE_THETA` when
    slot LIMITER picks superbee (a run-time value: one compiled stage serves both limiters)."""
    if params.shape[0] > LIMITER and params[LIMITER] == SUPERBEE:
        return SUPERBEE_THETA
    return params[THETA]


@nb.njit(**_JIT)
def x_sweep_row(j, lo, hi, hp, up, vp, s, fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme, recon):
    """Fluxes and local speeds of the x faces lo..hi (face k lies between cells k - 1 and k) of row j;
    returns the largest local speed of the whole row.  ``s`` (4, nx + 4) holds the row's slopes of h, u
    and v.  Faces with both sides thicker than ε first, branch-free (vectorised); the others are redone
    with the desingularised flux."""
    r = j + 2
    # 1-D views starting at lo (padded cell lo, face lo), so that the loops see unit strides from index 0
    # and vectorise; face k of the views lies between padded cells k + 1 and k + 2 of the views
    sh = s[0, lo:]
    su = s[1, lo:]
    sv = s[2, lo:]
    h_row = hp[r, lo:]
    u_row = up[r, lo:]
    v_row = vp[r, lo:]
    fh = fxh[j, lo:]
    fm = fxm[j, lo:]
    fn = fxn[j, lo:]
    speed = speed_x[j, lo:]
    faces = hi - lo + 1
    if theta == SUPERBEE_THETA:  # the limiter is chosen once per row, so each loop stays branch-free
        for c in range(1, faces + 2):
            sh[c] = superbee_slope(h_row[c - 1], h_row[c], h_row[c + 1])
            su[c] = superbee_slope(u_row[c - 1], u_row[c], u_row[c + 1])
            sv[c] = superbee_slope(v_row[c - 1], v_row[c], v_row[c + 1])
    else:
        for c in range(1, faces + 2):
            sh[c] = limited_slope(h_row[c - 1], h_row[c], h_row[c + 1], theta)
            su[c] = limited_slope(u_row[c - 1], u_row[c], u_row[c + 1], theta)
            sv[c] = limited_slope(v_row[c - 1], v_row[c], v_row[c + 1], theta)
    for k in range(faces):
        a = k + 1
        b = k + 2
        fh[k], fm[k], fn[k], speed[k] = reconstructed_face_flux(
            h_row[a], u_row[a], v_row[a], sh[a], su[a], sv[a], h_row[b], u_row[b], v_row[b], sh[b], su[b], sv[b],
            g_cos, eps, scheme, recon, True)
    thin = 0
    for k in range(faces):
        h_l, h_r = reconstructed_thickness(h_row[k + 1], sh[k + 1], h_row[k + 2], sh[k + 2])
        thin += 1 if _needs_desingularised(h_l, h_r, eps) else 0
    if thin:
        for k in range(faces):
            a = k + 1
            b = k + 2
            h_l, h_r = reconstructed_thickness(h_row[a], sh[a], h_row[b], sh[b])
            if _needs_desingularised(h_l, h_r, eps):
                fh[k], fm[k], fn[k], speed[k] = reconstructed_face_flux(
                    h_row[a], u_row[a], v_row[a], sh[a], su[a], sv[a], h_row[b], u_row[b], v_row[b], sh[b], su[b],
                    sv[b], g_cos, eps, scheme, recon, False)
    return _row_max(speed_x[j])


@nb.njit(inline="always", **_JIT)
def y_slopes_row(r, lo, hi, hp, up, vp, s, theta):
    """Limited y slopes of h, u, v of padded row r, columns [lo, hi), into s[0], s[1], s[2]."""
    n = max(hi - lo, 0)
    sh = s[0, lo:lo + n]  # views from lo: the loops vectorise only from index 0
    su = s[1, lo:lo + n]
    sv = s[2, lo:lo + n]
    h_m, h_0, h_p = hp[r - 1, lo + 2:lo + 2 + n], hp[r, lo + 2:lo + 2 + n], hp[r + 1, lo + 2:lo + 2 + n]
    u_m, u_0, u_p = up[r - 1, lo + 2:lo + 2 + n], up[r, lo + 2:lo + 2 + n], up[r + 1, lo + 2:lo + 2 + n]
    v_m, v_0, v_p = vp[r - 1, lo + 2:lo + 2 + n], vp[r, lo + 2:lo + 2 + n], vp[r + 1, lo + 2:lo + 2 + n]
    if theta == SUPERBEE_THETA:
        for i in range(n):
            sh[i] = superbee_slope(h_m[i], h_0[i], h_p[i])
            su[i] = superbee_slope(u_m[i], u_0[i], u_p[i])
            sv[i] = superbee_slope(v_m[i], v_0[i], v_p[i])
    else:
        for i in range(n):
            sh[i] = limited_slope(h_m[i], h_0[i], h_p[i], theta)
            su[i] = limited_slope(u_m[i], u_0[i], u_p[i], theta)
            sv[i] = limited_slope(v_m[i], v_0[i], v_p[i], theta)


@nb.njit(**_JIT)
def y_faces_row(k, lo, hi, hp, up, vp, lo_slopes, hi_slopes, fyh, fym, fyn, speed_y, g_cos, eps, scheme, recon):
    """Fluxes through the y faces [lo, hi) of face row k (between padded rows k + 1 and k + 2): the normal
    momentum is hv̄, the tangential hū.  ``lo_slopes``/``hi_slopes`` hold the slopes (h, u, v) of the two
    rows.  Wet faces first, vectorised, as in :func:`x_sweep_row`.  Returns the row's largest speed."""
    n = hi - lo
    c0 = lo + 2
    h_a = hp[k + 1, c0:c0 + n]  # 1-D views from lo with unit strides (the loops vectorise)
    u_a = up[k + 1, c0:c0 + n]
    v_a = vp[k + 1, c0:c0 + n]
    h_b = hp[k + 2, c0:c0 + n]
    u_b = up[k + 2, c0:c0 + n]
    v_b = vp[k + 2, c0:c0 + n]
    sh_a, su_a, sv_a = lo_slopes[0, lo:hi], lo_slopes[1, lo:hi], lo_slopes[2, lo:hi]
    sh_b, su_b, sv_b = hi_slopes[0, lo:hi], hi_slopes[1, lo:hi], hi_slopes[2, lo:hi]
    fh = fyh[k, lo:hi]
    fm = fym[k, lo:hi]
    fn = fyn[k, lo:hi]
    speed = speed_y[k, lo:hi]
    for i in range(n):
        fh[i], fm[i], fn[i], speed[i] = reconstructed_face_flux(
            h_a[i], v_a[i], u_a[i], sh_a[i], sv_a[i], su_a[i],
            h_b[i], v_b[i], u_b[i], sh_b[i], sv_b[i], su_b[i], g_cos, eps, scheme, recon, True)
    thin = 0
    for i in range(n):
        h_l, h_r = reconstructed_thickness(h_a[i], sh_a[i], h_b[i], sh_b[i])
        thin += 1 if _needs_desingularised(h_l, h_r, eps) else 0
    if thin:
        for i in range(n):
            h_l, h_r = reconstructed_thickness(h_a[i], sh_a[i], h_b[i], sh_b[i])
            if _needs_desingularised(h_l, h_r, eps):
                fh[i], fm[i], fn[i], speed[i] = reconstructed_face_flux(
                    h_a[i], v_a[i], u_a[i], sh_a[i], sv_a[i], su_a[i],
                    h_b[i], v_b[i], u_b[i], sh_b[i], sv_b[i], su_b[i], g_cos, eps, scheme, recon, False)
    return _row_max(speed_y[k])


@nb.njit(inline="always", **_JIT)
def y_sweep_rows(k0, k1, act, hp, up, vp, s, fyh, fym, fyn, speed_y, row_speed, theta, g_cos, eps, scheme, recon):
    """Fluxes through the y faces of face rows k0..k1-1 that touch updated cells, carrying each row's slopes
    to the next face row; ``s`` (3, 4, nx + 4): the x-sweep's scratch and two slope sets.  Caches each face
    row's largest speed in ``row_speed`` and returns the largest of face rows k0..k1-1."""
    ny = act.shape[0]
    lo, hi = face_row_span(act, k0)
    y_slopes_row(k0 + 1, lo, hi, hp, up, vp, s[1], theta)
    ay = 0.0
    for k in range(k0, k1):
        lo_slopes = s[1 + (k - k0) % 2]
        hi_slopes = s[1 + (k - k0 + 1) % 2]
        lo, hi = face_row_span(act, k)
        # the slopes of padded row k + 2 serve face rows k and k + 1
        s_lo, s_hi = lo, hi
        if k < ny:
            next_lo, next_hi = face_row_span(act, k + 1)
            s_lo, s_hi = _hull(lo, hi, next_lo, next_hi)
        y_slopes_row(k + 2, s_lo, s_hi, hp, up, vp, hi_slopes, theta)
        if hi > lo:
            row_speed[k] = y_faces_row(k, lo, hi, hp, up, vp, lo_slopes, hi_slopes, fyh, fym, fyn, speed_y, g_cos,
                                       eps, scheme, recon)
        ay = max(ay, row_speed[k])
    return ay


@nb.njit(inline="always", **_JIT)
def _cell_loop(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin,
               g_cos, eps, law):
    n = max(hi - lo, 0)
    c0 = lo + 2
    h_row = hp[j + 2, c0:c0 + n]  # 1-D views from lo with unit strides (the loop vectorises)
    mx_row = mxp[j + 2, c0:c0 + n]
    my_row = myp[j + 2, c0:c0 + n]
    fxm_row = fxm[j, lo:lo + n + 1]
    fxn_row = fxn[j, lo:lo + n + 1]
    fym_lo = fym[j, lo:lo + n]
    fym_hi = fym[j + 1, lo:lo + n]
    fyn_lo = fyn[j, lo:lo + n]
    fyn_hi = fyn[j + 1, lo:lo + n]
    mx_new = mx_out[j + 2, c0:c0 + n]  # padded, as the state: the arrays the stage writes its results into
    my_new = my_out[j + 2, c0:c0 + n]
    held = hold[j + 1, lo + 1:lo + 1 + n]  # hold is framed (mass_busy_row)
    for i in range(n):
        h = h_row[i]
        drive_x = -(fxm_row[i + 1] - fxm_row[i]) * inv_dx + g_sin * h - (fyn_hi[i] - fyn_lo[i]) * inv_dy
        drive_y = -(fxn_row[i + 1] - fxn_row[i]) * inv_dx - (fym_hi[i] - fym_lo[i]) * inv_dy
        mx_new[i], my_new[i], held[i] = cell_momentum_2d(h, mx_row[i], my_row[i], drive_x, drive_y, dt, g_cos, eps,
                                                         law)


@nb.njit(**_JIT)
def cell_row(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin, g_cos,
             eps, law):
    """New momentum and hold flags of the cells [lo, hi) of row j (cell_momentum_2d).

    The common laws get a loop of their own in which the law code (and κ = 1) are constants, so that
    the per-cell law is branch-free and the loop vectorises; other laws take the general loop."""
    code, mu1, mu2, mu3, L, beta, beta_star, kappa, release = law
    if code == HYSTERETIC and kappa == 1.0:
        _cell_loop(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin,
                   g_cos, eps, (HYSTERETIC, mu1, mu2, mu3, L, beta, beta_star, 1.0, release))
    elif code == COULOMB:
        _cell_loop(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin,
                   g_cos, eps, (COULOMB, mu1, mu2, mu3, L, beta, beta_star, kappa, release))
    elif code == NO_FRICTION:
        _cell_loop(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin,
                   g_cos, eps, (NO_FRICTION, mu1, mu2, mu3, L, beta, beta_star, kappa, release))
    else:
        _cell_loop(j, lo, hi, hp, mxp, myp, mx_out, my_out, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin,
                   g_cos, eps, law)


@nb.njit(**_JIT)
def mass_busy_row(j, lo, hi, hp, mxp, myp, h_out, mx_out, my_out, mx_t, my_t, hold, fxh, fyh, dt, inv_dx, inv_dy,
                  eps, busy, average, moved, up, vp, recon):
    """New thickness of the cells [lo, hi) of row j (the momentum of :func:`cell_row` zeroed where h is left at or
    below ε), and busy[j] = the interval of those that changed or do not hold.

    The results go into the padded ``h_out``, ``mx_out``, ``my_out``.  Without ``average`` (the first stage of a
    step) as they are, the new momentum read from ``mx_out``, ``my_out`` themselves (``cell_row`` wrote it there;
    ``mx_t``, ``my_t`` are not read).  With ``average`` (the second stage), the new momentum is read from ``mx_t``,
    ``my_t`` and the results are averaged with what the outputs hold, the state at the start of the step:
    U <- (U + U2)/2 of SSP-RK2; ``moved`` (the state's cells) marks the cells that move, and the number of cells
    left negative or not finite is returned (0 without ``average``).  Then the cell variables of the results go
    into (up, vp), for the next stage, from the row just written (in cache; ``mx_t``, ``my_t`` may be (up, vp),
    read before).  The two loops are written out: the loop
    vectorises only when each array is read and written through one view, and with the cell's arithmetic inline.

    No mass crosses an interior face between two cells that hold: those fluxes are read as 0 here (the arrays keep
    them); ``hold`` is framed by cells that never hold, so that the boundary faces, which carry their side's rule
    already (:func:`boundary_faces`), are read as they are."""
    nx = hold.shape[1] - 2
    n = max(hi - lo, 0)
    r, c0 = j + 2, lo + 2
    h_row = hp[r, c0:c0 + n]  # views from lo (the loops vectorise)
    mx_in = mxp[r, c0:c0 + n]
    my_in = myp[r, c0:c0 + n]
    fx = fxh[j, lo:lo + n + 1]
    fy_lo = fyh[j, lo:lo + n]
    fy_hi = fyh[j + 1, lo:lo + n]
    held = hold[j + 1, lo + 1:lo + 1 + n]
    held_left = hold[j + 1, lo:lo + n]
    held_right = hold[j + 1, lo + 2:lo + 2 + n]
    held_below = hold[j, lo + 1:lo + 1 + n]
    held_above = hold[j + 2, lo + 1:lo + 1 + n]
    h_to = h_out[r, c0:c0 + n]
    mx_to = mx_out[r, c0:c0 + n]
    my_to = my_out[r, c0:c0 + n]
    first = n
    last = -1
    bad = 0
    if average:
        mx_row = mx_t[r, c0:c0 + n]
        my_row = my_t[r, c0:c0 + n]
        moved_row = moved[j, lo:lo + n]
        for i in range(n):
            held_i = held[i]
            f_l = 0.0 if held_left[i] & held_i else fx[i]
            f_r = 0.0 if held_right[i] & held_i else fx[i + 1]
            g_l = 0.0 if held_below[i] & held_i else fy_lo[i]
            g_u = 0.0 if held_above[i] & held_i else fy_hi[i]
            h_new = h_row[i] - dt * (f_r - f_l) * inv_dx - dt * (g_u - g_l) * inv_dy
            wet = h_new > eps
            mx_new = mx_row[i] if wet else 0.0
            my_new = my_row[i] if wet else 0.0
            b = (h_new != h_row[i]) | (mx_new != mx_in[i]) | (my_new != my_in[i]) | (not held_i)
            first = min(first, i if b else n)
            last = max(last, i if b else -1)
            h_avg = 0.5 * (h_to[i] + h_new)
            mx_avg = 0.5 * (mx_to[i] + mx_new)
            my_avg = 0.5 * (my_to[i] + my_new)
            h_to[i] = h_avg
            mx_to[i] = mx_avg
            my_to[i] = my_avg
            moved_row[i] |= (mx_avg != 0.0) | (my_avg != 0.0)
            bad += 0 if (h_avg >= 0.0) & (mx_avg - mx_avg == 0.0) & (my_avg - my_avg == 0.0) else 1
    else:
        for i in range(n):
            held_i = held[i]
            f_l = 0.0 if held_left[i] & held_i else fx[i]
            f_r = 0.0 if held_right[i] & held_i else fx[i + 1]
            g_l = 0.0 if held_below[i] & held_i else fy_lo[i]
            g_u = 0.0 if held_above[i] & held_i else fy_hi[i]
            h_new = h_row[i] - dt * (f_r - f_l) * inv_dx - dt * (g_u - g_l) * inv_dy
            h_to[i] = h_new
            wet = h_new > eps
            mx_new = mx_to[i] if wet else 0.0
            my_new = my_to[i] if wet else 0.0
            mx_to[i] = mx_new
            my_to[i] = my_new
            b = (h_new != h_row[i]) | (mx_new != mx_in[i]) | (my_new != my_in[i]) | (not held_i)
            first = min(first, i if b else n)
            last = max(last, i if b else -1)
    if last >= 0:
        busy[j, 0] = lo + first
        busy[j, 1] = lo + last + 1
    else:
        busy[j, 0] = nx
        busy[j, 1] = 0
    row_cell_variables(h_out, mx_out, my_out, up, vp, r, c0, c0 + n, eps, recon)
    return bad


@nb.njit(**_JIT)
def boundary_faces(act, hold, fxh, fyh, codes, inflow):
    """The side rules (:func:`boundary_mass_flux`) on the boundary faces of the updated rows (x sides) and of the
    faces next to updated cells (y sides); ``hold`` framed as in :func:`mass_busy_row`."""
    ny, nx = hold.shape[0] - 2, hold.shape[1] - 2
    for j in range(ny):
        if act[j, 1] > act[j, 0]:
            r = j + 1
            fxh[j, 0] = boundary_mass_flux(fxh[j, 0], side_code(codes, inflow, X_MIN, j), hold[r, 1], hold[r, nx])
            fxh[j, nx] = boundary_mass_flux(fxh[j, nx], side_code(codes, inflow, X_MAX, j), hold[r, nx], hold[r, 1])
    lo, hi = face_row_span(act, 0)
    for i in range(lo, hi):
        fyh[0, i] = boundary_mass_flux(fyh[0, i], side_code(codes, inflow, Y_MIN, i), hold[1, i + 1], hold[ny, i + 1])
    lo, hi = face_row_span(act, ny)
    for i in range(lo, hi):
        fyh[ny, i] = boundary_mass_flux(fyh[ny, i], side_code(codes, inflow, Y_MAX, i), hold[ny, i + 1], hold[1, i + 1])


@nb.njit(**_JIT)
def boundary_outflow(fxh, fyh, dx, dy, out):
    """Mass flux summed along each side into ``out`` ([x_min, x_max, y_min, y_max], positive leaving)."""
    ny = fyh.shape[0] - 1
    nx = fxh.shape[1] - 1
    s0 = 0.0
    s1 = 0.0
    for j in range(ny):
        s0 += fxh[j, 0]
        s1 += fxh[j, nx]
    s2 = 0.0
    s3 = 0.0
    for i in range(nx):
        s2 += fyh[0, i]
        s3 += fyh[ny, i]
    out[0] = -s0 * dy
    out[1] = s1 * dy
    out[2] = -s2 * dx
    out[3] = s3 * dx


@nb.njit(inline="always", **_JIT)
def stage_time_step(dt, amax_x, amax_y, params):
    """Twin of :func:`.kernels_numpy.stage_time_step`: ``dt`` capped by the step rule (slot STEP_RULE)."""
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


@nb.njit(**_JIT)
def euler_stage(hp, mxp, myp, up, vp, h_out, mx_out, my_out, mx_t, my_t, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
                speed_x, speed_y, row_speed, act, busy, dt, adaptive, average, moved, params, codes, inflow, out):
    """One friction-limited forward-Euler stage over the cells ``act`` (rows' intervals) of the padded state
    (hp, mxp, myp); see :func:`.kernels_numpy.euler_stage`.  The results go into the padded ``h_out``, ``mx_out``,
    ``my_out`` (averaged with what they hold, with ``average``: :func:`mass_busy_row`), the new momentum passing
    through ``mx_t``, ``my_t`` (padded).  Writes the interval of each row's busy cells (changed or not held) into
    ``busy``; returns the step and, with ``average``, the number of bad cells."""
    fill_ghosts(hp, mxp, myp, codes, inflow)
    ny = hp.shape[0] - 4
    g_cos = params[G_COS]
    g_sin = params[G_SIN]
    theta = stage_theta(params)
    eps = params[EPS]
    law = law_constants(params)
    scheme = int(params[SCHEME])
    recon = int(params[RECON])
    cell_variables(hp, mxp, myp, up, vp, eps, recon)
    ax = 0.0
    for j in range(ny):
        if act[j, 1] > act[j, 0]:
            row_speed[0, j] = x_sweep_row(j, act[j, 0], act[j, 1], hp, up, vp, slopes[0], fxh, fxm, fxn, speed_x,
                                          theta, g_cos, eps, scheme, recon)
        ax = max(ax, row_speed[0, j])
    ay = y_sweep_rows(0, ny + 1, act, hp, up, vp, slopes, fyh, fym, fyn, speed_y, row_speed[1], theta, g_cos, eps,
                      scheme, recon)
    if adaptive:
        dt = stage_time_step(dt, ax, ay, params)
    inv_dx = 1.0 / params[DX]
    inv_dy = 1.0 / params[DY]
    for j in range(ny):
        cell_row(j, act[j, 0], act[j, 1], hp, mxp, myp, mx_t, my_t, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy,
                 g_sin, g_cos, eps, law)
    boundary_faces(act, hold, fxh, fyh, codes, inflow)
    bad = 0
    for j in range(ny):
        bad += mass_busy_row(j, act[j, 0], act[j, 1], hp, mxp, myp, h_out, mx_out, my_out, mx_t, my_t, hold, fxh, fyh,
                             dt, inv_dx, inv_dy, eps, busy, average, moved, up, vp, recon)
    boundary_outflow(fxh, fyh, params[DX], params[DY], out)
    return dt, bad


@nb.njit(**_JIT)
def _load(hp, mxp, myp, h, mx, my, up, vp, params):
    """The state into the padded arrays, and its cell variables into (up, vp) (every cell: the first stage of a
    call that does not resume updates every cell)."""
    eps = params[EPS]
    recon = int(params[RECON])
    for j in range(h.shape[0]):
        _copy_row(hp[j + 2, 2:-2], mxp[j + 2, 2:-2], myp[j + 2, 2:-2], h[j], mx[j], my[j])
        row_cell_variables(hp, mxp, myp, up, vp, j + 2, 2, h.shape[1] + 2, eps, recon)


@nb.njit(**_JIT)
def _store(h, mx, my, hp, mxp, myp):
    """The padded arrays' cells back into the state."""
    for j in range(h.shape[0]):
        _copy_row(h[j], mx[j], my[j], hp[j + 2, 2:-2], mxp[j + 2, 2:-2], myp[j + 2, 2:-2])


@nb.njit(inline="always", **_JIT)
def _copy_row(h_to, mx_to, my_to, h_from, mx_from, my_from):
    for i in range(h_to.shape[0]):
        h_to[i] = h_from[i]
        mx_to[i] = mx_from[i]
        my_to[i] = my_from[i]


@nb.njit(**_JIT)
def skips_quiet_cells(params, codes):
    """Whether the stages after a call's first skip quiet cells: the ACTIVE_SET slot is set and no side is
    periodic (a periodic side would make the stencils wrap round)."""
    periodic = False
    for side in range(4):
        periodic |= codes[side] == PERIODIC
    return params.shape[0] > ACTIVE_SET and params[ACTIVE_SET] != 0.0 and not periodic


# --- Quiet cells kept from one call to the next --------------------------------------------------
# simulate2d calls :func:`advance` once per callback stop (the default point failure: 350 calls for 815
# steps), so a first stage that updated every cell in each call would defeat most of the skip.  Instead a
# call resumes where the last one stopped when the work arrays still hold what that call left and nothing
# the steps read has changed since: the memo (an int64 work array of MEMO_SLOTS) records, at every return
# but a blow-up, that the work arrays are valid, with the bits of the parameters, the boundary codes and the
# inflow table of that call.  The state is compared, bit for bit, with what the last call left in the padded
# arrays (its :func:`_store` wrote them into the state, so a difference means someone edited the state: a
# callback, the viscous step after every step, a caller starting again from another state): the cells that
# differ are reloaded (:func:`reload_row`: the row's interval of them into the padded arrays, with their cell
# variables) and their interval is added to the last stage's busy cells, so that the next stage updates them and
# every cell within QUIET_RADIUS of them (a superset of the cells whose stencil they enter, and of the cells an
# edit can have made busy); a cell outside that box reads, in every stage, what it read at its last update, as
# within one call, and the arrays of the first stage hold its value for the same reason as there.  Then the call
# skips :func:`_load` and :func:`all_active`: the padded state, its cell variables, the first-stage arrays, the
# hold flags, the stored fluxes and face speeds, the cached row speeds and the intervals are exactly those
# the next step of the last call would have found, had it gone on (each return only copies the padded state
# out; the memo's inputs are those the steps read besides the state, and ``moved``, ``out`` and t are
# written or read only as they would be within one call), so every stage that follows is the one the call
# would have made, and the invariants below hold as they do within a call.  A new t_stop only caps the next
# step's dt, as it does the last step of any call.  So a run in many calls makes the stages one uninterrupted
# call taking the same steps would make; against calls that each start afresh it differs only where the skip
# itself may (docs: a held cell whose driving force lies within a few ulp of its static threshold, which a fresh
# first stage would test again at the new dt), and tests/test_quiet_cells.py finds them equal byte for byte.
# Otherwise (the first call with these work arrays, a blow-up, an inflow side shut, other parameters; or no
# skip: a periodic side or ACTIVE_SET 0) the call starts afresh as before.  The comparisons read the state and
# its padded copy once (less than the copy and the cell variables of :func:`_load` they spare), and compare
# bits, so that -0.0 against 0.0 or a NaN count as a change; tests/test_quiet_cells.py edits a quiet cell far
# from the moving ones and a 0.0 into -0.0, tests/test_viscous2d.py runs the viscous step, and both find the run
# equal, byte for byte, to the one whose calls all start afresh.  Parameter vectors longer than
# the memo holds (MEMO_SLOTS - MEMO_HEAD: an own law with hundreds of values) are never resumed.
MEMO_SLOTS = 256
MEMO_HEAD = 26
"""Memo slots before the parameters: valid flag, parameter count, the 4 codes, the 20 inflow values."""


@nb.njit(inline="always", **_JIT)
def _bits(x):
    return np.float64(x).view(np.int64)


@nb.njit(**_JIT)
def same_inputs(memo, params, codes, inflow):
    """Whether ``memo`` is valid and holds these parameters, codes and inflow table, bit for bit."""
    n = params.shape[0]
    if memo[0] != 1 or memo[1] != n or MEMO_HEAD + n > memo.shape[0] or inflow.size != 20:
        return False
    for s in range(4):
        if memo[2 + s] != codes[s]:
            return False
    for s in range(4):
        for c in range(5):
            if memo[6 + 5 * s + c] != _bits(inflow[s, c]):
                return False
    for k in range(n):
        if memo[MEMO_HEAD + k] != _bits(params[k]):
            return False
    return True


@nb.njit(**_JIT)
def remember(memo, params, codes, inflow):
    """Mark the work arrays valid for these parameters, codes and inflow table (if the memo holds them)."""
    n = params.shape[0]
    memo[0] = 0
    if MEMO_HEAD + n > memo.shape[0] or inflow.size != 20:
        return
    memo[1] = n
    for s in range(4):
        memo[2 + s] = codes[s]
    for s in range(4):
        for c in range(5):
            memo[6 + 5 * s + c] = _bits(inflow[s, c])
    for k in range(n):
        memo[MEMO_HEAD + k] = _bits(params[k])
    memo[0] = 1


@nb.njit(inline="always", **_JIT)
def row_differs(h, mx, my, hp, mxp, myp, j):
    """1 if row j of the state differs from its padded copy in any bit, else 0 (vectorised: integer ORs)."""
    r = j + 2
    n = h.shape[1]
    a0, b0 = h[j].view(np.int64), hp[r, 2:2 + n].view(np.int64)
    a1, b1 = mx[j].view(np.int64), mxp[r, 2:2 + n].view(np.int64)
    a2, b2 = my[j].view(np.int64), myp[r, 2:2 + n].view(np.int64)
    d = np.int64(0)
    for i in range(n):
        d |= (a0[i] ^ b0[i]) | (a1[i] ^ b1[i]) | (a2[i] ^ b2[i])
    return 1 if d != 0 else 0


@nb.njit(**_JIT)
def _state_changed(h, mx, my, hp, mxp, myp):
    """Whether the state differs from the padded arrays' cells (rows in order, stopping at the first change)."""
    for j in range(h.shape[0]):
        if row_differs(h, mx, my, hp, mxp, myp, j):
            return True
    return False


@nb.njit(**_JIT)
def reload_row(h, mx, my, hp, mxp, myp, up, vp, busy, j, eps, recon):
    """Row j of the state differs from its padded copy: copy the interval [first, last] of the cells that differ in
    any bit into the padded arrays, with their cell variables, and add it to busy[j] (see "Quiet cells kept from
    one call to the next")."""
    r = j + 2
    n = h.shape[1]
    a0, b0 = h[j].view(np.int64), hp[r, 2:2 + n].view(np.int64)
    a1, b1 = mx[j].view(np.int64), mxp[r, 2:2 + n].view(np.int64)
    a2, b2 = my[j].view(np.int64), myp[r, 2:2 + n].view(np.int64)
    first = n
    last = -1
    for i in range(n):
        if (a0[i] != b0[i]) | (a1[i] != b1[i]) | (a2[i] != b2[i]):
            first = min(first, i)
            last = i
    for i in range(first, last + 1):
        hp[r, 2 + i] = h[j, i]
        mxp[r, 2 + i] = mx[j, i]
        myp[r, 2 + i] = my[j, i]
    row_cell_variables(hp, mxp, myp, up, vp, r, 2 + first, 3 + last, eps, recon)
    busy[j, 0], busy[j, 1] = _hull(busy[j, 0], busy[j, 1], first, last + 1)


@nb.njit(**_JIT)
def _reload_changed(h, mx, my, hp, mxp, myp, up, vp, busy, params):
    """:func:`reload_row` for every row of the state that differs from the padded arrays; returns how many did."""
    eps = params[EPS]
    recon = int(params[RECON])
    rows = 0
    for j in range(h.shape[0]):
        if row_differs(h, mx, my, hp, mxp, myp, j):
            reload_row(h, mx, my, hp, mxp, myp, up, vp, busy, j, eps, recon)
            rows += 1
    return rows


def will_resume(h, mx, my, work: tuple, params, codes, inflow) -> bool:
    """Whether a call of :func:`advance` with these arguments would resume where the last call with ``work``
    stopped, reloading the cells of the state edited since (for tests and benchmarks)."""
    return bool(skips_quiet_cells(params, codes) and same_inputs(work[MEMO_INDEX], params, codes, inflow))


def will_reload(h, mx, my, work: tuple, params, codes, inflow) -> bool:
    """Whether such a call would also reload cells of the state that were edited since the last call (for tests)."""
    hp, mxp, myp = work[0], work[1], work[2]
    return will_resume(h, mx, my, work, params, codes, inflow) and bool(_state_changed(h, mx, my, hp, mxp, myp))


def forget_quiet_cells(work: tuple) -> None:
    """Make the next call of :func:`advance` with these work arrays start afresh (every cell updated in its first
    stage, as before the memo): for tests and benchmarks that need the behaviour of a fresh call."""
    work[MEMO_INDEX][0] = 0


# --- The two stages of a step, without copies ---------------------------------------------------
# The state lives in the padded arrays (hp, mxp, myp) for the whole call of :func:`advance`: copied in at the
# start (:func:`_load`) and out at every return (:func:`_store`), not once per stage.  The first stage reads it
# and writes U1 into the padded (h1, mx1, my1), its new momentum passing through (mx1, my1) themselves; the
# second stage reads U1 and writes (U + U2)/2 straight into (hp, mxp, myp) (:func:`mass_busy_row` with
# ``average``), its new momentum passing through (up, vp): the cell variables, no longer read in that stage
# once the sweeps are done.
#
# With the quiet-cell skip, what the cells outside a stage's updated ones hold must be their value:
# * (up, vp) hold the cell variables of the state a stage reads: :func:`_load` computes them for every cell,
#   and each stage's mass pass, for the cells it updated, from its results (after the second stage has read its
#   momentum from them); a stage computes those of the ghost cells only.  A cell a stage did not update keeps its
#   value (below), and so its cell variables.
# * (h1, mx1, my1) of a cell the first stage did not update hold its last first-stage result.  The cell has been
#   quiet ever since: had it changed in a stage, it would be updated in the next (the updated cells of a stage
#   contain the busy cells of the one before), so that result is its value, and (U + U)/2 = U exactly.
# * (hp, mxp, myp) of a cell the second stage did not update keep the state: the average is over the updated
#   cells only, as it always was.


@nb.njit(inline="always", **_JIT)
def heun_steps(load, stage, store, reload, state, work, out, t, t_stop, max_steps, params, codes, inflow):
    """The SSP-RK2 steps of :func:`advance`, with the passes ``load``, ``stage``, ``store`` and the reload of
    edited cells ``reload`` given: this module's (one core) or :mod:`.kernels_numba_parallel`'s; ``state`` =
    (h, mx, my, moved), ``work`` the work arrays of :func:`advance` in order (see "Quiet cells kept from one call
    to the next" and "The two stages of a step, without copies" above)."""
    h, mx, my, moved = state
    (hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes, speed_x, speed_y, row_speed, memo,
     spans, stage_out) = work
    nx = h.shape[1]
    act, busy1, busy2 = spans[0], spans[1], spans[2]
    skip = skips_quiet_cells(params, codes)
    resume = skip and same_inputs(memo, params, codes, inflow)
    if resume and reload(h, mx, my, hp, mxp, myp, up, vp, busy2, params) > 0:
        expand_busy(busy1, busy2, act, nx)  # the edited cells and their stencils join the next stage's cells
    memo[0] = 0  # invalid until this call returns (a blow-up leaves it so)
    if not resume:
        all_active(act, nx)
        load(hp, mxp, myp, h, mx, my, up, vp, params)
    steps = 0
    # the stages' adaptive and average switches as runtime values, not the literals True and False: Numba would
    # compile the stage once for each literal (about a fifth more first compilation)
    first_stage = max_steps >= 0
    second_stage = max_steps < 0
    while t < t_stop:
        if steps >= max_steps:
            store(h, mx, my, hp, mxp, myp)
            if skip:
                remember(memo, params, codes, inflow)
            return t, steps, 1
        dt, _ = stage(hp, mxp, myp, up, vp, h1, mx1, my1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
                      speed_x, speed_y, row_speed, act, busy1, t_stop - t, first_stage, second_stage, moved, params,
                      codes, inflow, stage_out[:4])
        if skip:
            expand_busy(busy1, busy1, act, nx)
        _, bad = stage(h1, mx1, my1, up, vp, hp, mxp, myp, up, vp, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
                       speed_x, speed_y, row_speed, act, busy2, dt, second_stage, first_stage, moved, params, codes,
                       inflow, stage_out[4:])
        if skip:
            expand_busy(busy1, busy2, act, nx)
        for s in range(4):
            out[s] += 0.5 * dt * (stage_out[s] + stage_out[4 + s])
        steps += 1
        t = t_stop if dt >= t_stop - t else t + dt
        if bad > 0:
            store(h, mx, my, hp, mxp, myp)
            return t, steps, 2
    store(h, mx, my, hp, mxp, myp)
    if skip:
        remember(memo, params, codes, inflow)
    return t, steps, 0


@nb.njit(**_JIT)
def advance(h, mx, my, moved, hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
            speed_x, speed_y, row_speed, memo, spans, stage_out, out, t, t_stop, max_steps, params, codes, inflow):
    """Step from t to t_stop; see :func:`.kernels_numpy.advance` (``stage_out`` is a work array of 8,
    ``spans`` (3, ny, 2) the intervals of the updated cells and of each stage's busy cells, ``memo`` what lets
    the next call resume: "Quiet cells kept from one call to the next" above)."""
    work = (hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes, speed_x, speed_y,
            row_speed, memo, spans, stage_out)  # one argument: an inlined call takes at most 30
    return heun_steps(_load, euler_stage, _store, _reload_changed, (h, mx, my, moved), work, out, t, t_stop,
                      max_steps, params, codes, inflow)


def work_arrays(shape: tuple[int, int], *, parallel: bool = False) -> tuple:
    """The work arrays of :func:`advance` after (h, mx, my, moved): padded state and variables, padded first-stage
    results, hold flags, fluxes, slope rows (one set per block of rows for the parallel kernel), face
    speeds, each face row's largest speed, the memo of the last call (see "Quiet cells kept from one call to the
    next"), the updated and busy intervals of each row, stage outflow.  Fresh arrays make the first call start
    afresh."""
    ny, nx = shape
    padded = [np.zeros((ny + 4, nx + 4)) for _ in range(5)]
    stage = [np.zeros((ny + 4, nx + 4)) for _ in range(3)]  # padded: the second stage's input
    hold = np.zeros((ny + 2, nx + 2), dtype=np.bool_)  # framed by cells that never hold (mass_busy_row)
    fx = [np.zeros((ny, nx + 1)) for _ in range(3)]
    fy = [np.zeros((ny + 1, nx)) for _ in range(3)]
    slopes = np.zeros((parallel_blocks(ny), 3, 4, nx + 4) if parallel else (3, 4, nx + 4))
    speeds = (np.zeros((ny, nx + 1)), np.zeros((ny + 1, nx)), np.zeros((2, ny + 1)))
    spans = np.zeros((3, ny, 2), dtype=np.int64)
    memo = np.zeros(MEMO_SLOTS, dtype=np.int64)
    return (*padded, *stage, hold, *fx, *fy, slopes, *speeds, memo, spans, np.zeros(8))


MEMO_INDEX = 19
"""The memo's place in :func:`work_arrays`."""


def parallel_blocks(rows: int) -> int:
    """Blocks of rows of the parallel kernel: several per thread, so that the cells to update (which may
    sit in a few rows only) spread over the threads."""
    return max(1, min(rows, 8 * nb.get_num_threads()))
