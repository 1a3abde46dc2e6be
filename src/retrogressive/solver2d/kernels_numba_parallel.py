"""Multi-core variant of :mod:`.kernels_numba` (Numba ``prange`` over rows and blocks of rows), same
arithmetic, same quiet-cell skip.

The sweeps split the rows into several blocks per thread, each with its own slope rows, so that they
run exactly the serial per-row code; the cell passes run row by row.  Rows and blocks are dealt to the
threads interleaved (:data:`INTERLEAVE`), so that a failure confined to a few rows still spreads over
the threads.  Select it with ``backend="numba-parallel"``.  Its cached machine code, which holds
:mod:`.kernels_numba`'s row functions and the per-cell physics, is keyed on their files too
(:func:`retrogressive.numba_cache.key_on_kernel_sources`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..numba_cache import key_on_kernel_sources, prefer_passive_openmp
from ..solver.cell_physics import law_constants
from ..solver.kernels_numpy import DX, EPS, G_COS, G_SIN, RECON, SCHEME
from .kernels_numba import (
    _copy_row, boundary_faces, boundary_outflow, cell_row, cell_variables, fill_ghosts, heun_steps,
    mass_busy_row, reload_row, row_cell_variables, row_differs, stage_theta, stage_time_step, x_sweep_row,
    y_sweep_rows,
)
from .kernels_numpy import DY, THREADS

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)
prefer_passive_openmp()  # before Numba starts its threads

_SERIAL = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)
_JIT = dict(_SERIAL, parallel=True)


@nb.njit(**_SERIAL)
def _blocks(n, parts):
    """Start indices of ``parts`` near-equal blocks of range(n) (parts + 1 entries)."""
    parts = max(1, min(parts, n))
    starts = np.empty(parts + 1, dtype=np.int64)
    for b in range(parts + 1):
        starts[b] = (b * n) // parts
    return starts


INTERLEAVE = 16
"""Rows (or blocks) are dealt in groups of 16: with T threads (T dividing 16), thread t gets the items whose position
in their group lies in [t, t + 1) × 16 / T, so that a failure confined to a few rows still spreads over the threads."""


@nb.njit(inline="always", **_SERIAL)
def _interleaved(p, n, threads):
    """The item that iteration p of a ``prange(n)`` handles.  Numba cuts the iterations into one contiguous
    chunk per thread; iteration p = t·Q·W + q·W + w (Q = n // 16 groups, W = 16 / T) handles item 16 q + t W + w,
    so that each thread visits its items in increasing order, W consecutive rows at a time, which the hardware
    prefetcher follows (visited 16 rows apart, the kernel on one thread took 1.10× the CPU time of the one-core
    kernel).  The remainder, and any T that does not divide 16, in order."""
    p = np.int64(p)  # a prange index may be unsigned: keep the arithmetic in int64
    threads = np.int64(threads)
    groups = np.int64(n) // INTERLEAVE
    if groups == 0 or threads < 1 or threads > INTERLEAVE or INTERLEAVE % threads != 0 or p >= groups * INTERLEAVE:
        return p
    width = INTERLEAVE // threads
    per_thread = groups * width
    t = p // per_thread
    k = p - t * per_thread
    return (k // width) * INTERLEAVE + t * width + k % width


@nb.njit(inline="always", **_SERIAL)
def _threads(params):
    """The thread count the rows are dealt for (slot :data:`.kernels_numpy.THREADS`; 1 where the vector lacks it)."""
    return np.int64(params[THREADS]) if params.shape[0] > THREADS else np.int64(1)




@nb.njit(**_JIT)
def euler_stage(hp, mxp, myp, up, vp, h_out, mx_out, my_out, mx_t, my_t, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
                speed_x, speed_y, row_speed, act, busy, dt, adaptive, average, moved, params, codes, inflow, out):
    """One friction-limited forward-Euler stage over the cells ``act``; see :func:`.kernels_numba.euler_stage`.

    ``slopes`` is (blocks, 3, 4, nx + 4): the slope rows and scratch of each block."""
    fill_ghosts(hp, mxp, myp, codes, inflow)
    ny = hp.shape[0] - 4
    g_cos = params[G_COS]
    g_sin = params[G_SIN]
    theta = stage_theta(params)
    eps = params[EPS]
    law = law_constants(params)
    scheme = int(params[SCHEME])
    recon = int(params[RECON])
    threads = _threads(params)
    cell_variables(hp, mxp, myp, up, vp, eps, recon)  # the ghost cells' (serial: four cells a row)
    parts = slopes.shape[0]
    rows = _blocks(ny, parts)
    faces = _blocks(ny + 1, parts)
    nb_rows = rows.shape[0] - 1
    nb_faces = faces.shape[0] - 1
    blocks = max(nb_rows, nb_faces)
    for p in nb.prange(blocks):  # the x faces of a block of rows and the y faces of a block of face rows, one region
        b = _interleaved(p, blocks, threads)
        if b < nb_rows:
            for j in range(rows[b], rows[b + 1]):
                if act[j, 1] > act[j, 0]:
                    row_speed[0, j] = x_sweep_row(j, act[j, 0], act[j, 1], hp, up, vp, slopes[b, 0], fxh, fxm, fxn,
                                                  speed_x, theta, g_cos, eps, scheme, recon)
        if b < nb_faces:
            y_sweep_rows(faces[b], faces[b + 1], act, hp, up, vp, slopes[b], fyh, fym, fyn, speed_y, row_speed[1],
                         theta, g_cos, eps, scheme, recon)
    if adaptive:
        dt = stage_time_step(dt, row_speed[0, :ny].max(), row_speed[1].max(), params)
    inv_dx = 1.0 / params[DX]
    inv_dy = 1.0 / params[DY]
    for p in nb.prange(ny):
        j = _interleaved(p, ny, threads)
        cell_row(j, act[j, 0], act[j, 1], hp, mxp, myp, mx_t, my_t, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy,
                 g_sin, g_cos, eps, law)
    boundary_faces(act, hold, fxh, fyh, codes, inflow)
    bad = 0
    for p in nb.prange(ny):
        j = _interleaved(p, ny, threads)
        bad += mass_busy_row(j, act[j, 0], act[j, 1], hp, mxp, myp, h_out, mx_out, my_out, mx_t, my_t, hold, fxh, fyh,
                             dt, inv_dx, inv_dy, eps, busy, average, moved, up, vp, recon)
    boundary_outflow(fxh, fyh, params[DX], params[DY], out)
    return dt, bad


@nb.njit(**_JIT)
def _load(hp, mxp, myp, h, mx, my, up, vp, params):
    """The state and its cell variables into the padded arrays (:func:`.kernels_numba._load`), rows in parallel."""
    eps = params[EPS]
    recon = int(params[RECON])
    for j in nb.prange(h.shape[0]):
        _copy_row(hp[j + 2, 2:-2], mxp[j + 2, 2:-2], myp[j + 2, 2:-2], h[j], mx[j], my[j])
        row_cell_variables(hp, mxp, myp, up, vp, j + 2, 2, h.shape[1] + 2, eps, recon)


@nb.njit(**_JIT)
def _store(h, mx, my, hp, mxp, myp):
    """The padded arrays' cells back into the state, rows in parallel."""
    for j in nb.prange(h.shape[0]):
        _copy_row(h[j], mx[j], my[j], hp[j + 2, 2:-2], mxp[j + 2, 2:-2], myp[j + 2, 2:-2])


@nb.njit(**_JIT)
def _reload_changed(h, mx, my, hp, mxp, myp, up, vp, busy, params):
    """The cells of the state edited since the last call into the padded arrays, with their cell variables and
    busy intervals (:func:`.kernels_numba._reload_changed`), rows in parallel; returns how many rows changed."""
    eps = params[EPS]
    recon = int(params[RECON])
    rows = 0
    for j in nb.prange(h.shape[0]):
        if row_differs(h, mx, my, hp, mxp, myp, j):
            reload_row(h, mx, my, hp, mxp, myp, up, vp, busy, j, eps, recon)
            rows += 1
    return rows


@nb.njit(**_SERIAL)
def advance(h, mx, my, moved, hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes,
            speed_x, speed_y, row_speed, memo, spans, stage_out, out, t, t_stop, max_steps, params, codes, inflow):
    """Step from t to t_stop; see :func:`.kernels_numba.advance` (a call resumes where the last one stopped as
    there).  ``slopes`` is (blocks, 3, 4, nx + 4): the slope rows of each block of rows
    (:func:`.kernels_numba.work_arrays`)."""
    work = (hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes, speed_x, speed_y,
            row_speed, memo, spans, stage_out)  # one argument: an inlined call takes at most 30
    return heun_steps(_load, euler_stage, _store, _reload_changed, (h, mx, my, moved), work, out, t, t_stop,
                      max_steps, params, codes, inflow)
