"""Where the time of one 2-D step goes (issue 22): each pass of the kernel timed alone, summed per step and set
against the full ``advance``.

    python benchmarks/profile_stages2d.py                 # 500 x 500 flowing layer, every pass, 7 repeats
    python benchmarks/profile_stages2d.py --threads 2 --n 1000   # the parallel kernel: 1 and 2 threads per pass
    python benchmarks/profile_stages2d.py --n 200 --only x_sweep --reps 3    # one pass, for callgrind:

    valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.%p python benchmarks/profile_stages2d.py \\
        --n 200 --only x_sweep --reps 3 --repeats 1

Instruction counts from callgrind are repeatable under load (wall times are not, on a shared machine): the
difference between ``--reps R`` and ``--reps 0`` runs of a pass, over R x N², is the pass's instructions per
cell (``callgrind_annotate`` prints the totals).  perf's hardware counters are not available in this
container (``perf stat -e instructions true`` says "not supported").

The state is the layer flowing everywhere of ``bench_solver2d.py`` (no cell quiet), so every pass does its full
work.  The passes are those of one SSP-RK2 step of :func:`retrogressive.solver2d.kernels_numba.advance`, in
order (``ghost_variables``: the cell variables of the ghost cells, those of the other cells come with the state
from the mass pass of the stage before, or from ``load`` at the start of a call), each called from Python on the
same arrays (one call per pass per repetition, through a small compiled
loop over the rows; the call overhead is negligible next to N² cells): the stage passes (twice per step) and
the step's own (the copies of the state into the padded arrays, the average of the two stages, the quiet-cell
intervals, the outflow sums, the time step).  The table gives each pass per cell and per call, how many times a
step calls it, and the sum per cell-update, against the full ``advance`` timed on the same state (``steps``
steps in one call, as ``bench_solver2d.py`` does).  The two differ by what the passes share in the caches when
they run back to back, and by the one-off work of a call (copying the state in and out).

One core (the default): CPU time of the one-core kernel.  ``--threads T``: the passes of the parallel kernel
(:mod:`retrogressive.solver2d.kernels_numba_parallel`, its ``prange`` loops over rows and blocks of rows,
rows dealt as the kernel deals them), each timed in wall time with ``numba.set_num_threads(1)`` and with T
threads, interleaved, and the gain of T threads over one per pass: the passes that gain least are those that
hold the kernel's speed-up back (``bench_parallel_ceiling.py`` gives the machine's own ceiling).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import _bench2d as B

STAGE_PASSES = ("ghosts", "ghost_variables", "x_sweep", "y_sweep", "cell_row", "boundary_faces", "outflow")
PASSES = STAGE_PASSES + ("mass_busy", "mass_busy_average", "time_step", "expand_busy", "load", "store")


def calls_per_step(name: str, steps: int) -> float:
    """How many times one step of ``advance`` runs each pass: the stage passes twice, the mass pass once as it is
    (the first stage) and once averaging (the second), the time step once (the first stage), the copies of the
    state into and out of the padded arrays once per call of ``steps`` steps."""
    if name in STAGE_PASSES or name == "expand_busy":
        return 2
    if name in ("load", "store"):
        return 1 / steps
    return 1


def setup(n: int, parallel: bool):
    from retrogressive.solver2d import default_options_2d
    from retrogressive.solver2d import kernels_numba as K
    from retrogressive.solver2d.stepper import pack_params_2d

    problem, h, mx, my = B.flowing_state(B.PointFailureSetup(n))
    params = pack_params_2d(problem, default_options_2d(backend="numba-parallel" if parallel else "numba"))
    work = K.work_arrays(problem.grid.shape, parallel=parallel)
    hp, mxp, myp = work[0], work[1], work[2]
    hp[2:-2, 2:-2], mxp[2:-2, 2:-2], myp[2:-2, 2:-2] = h, mx, my
    return problem, (h, mx, my), params, work


def _serial_drivers(K):
    """Compiled loops over the rows, so that each pass is one call from Python (a call of a compiled function
    with twenty array arguments costs tens of µs of type checking: per row that would be the whole figure)."""
    import numba as nb

    @nb.njit
    def x_sweep(ny, nx, hp, up, vp, s, fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme, recon):
        for j in range(ny):
            K.x_sweep_row(j, 0, nx, hp, up, vp, s, fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme, recon)

    @nb.njit
    def cells(ny, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin, g_cos, eps, law):
        for j in range(ny):
            K.cell_row(j, 0, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin, g_cos,
                       eps, law)

    @nb.njit
    def mass(ny, nx, hp, mxp, myp, h1, mx1, my1, mx_t, my_t, hold, fxh, fyh, dt, inv_dx, inv_dy, eps, busy, average,
             moved, up, vp, recon):
        bad = 0
        for j in range(ny):
            bad += K.mass_busy_row(j, 0, nx, hp, mxp, myp, h1, mx1, my1, mx_t, my_t, hold, fxh, fyh, dt, inv_dx,
                                   inv_dy, eps, busy, average, moved, up, vp, recon)
        return bad

    @nb.njit
    def time_step(row_speed, ny, params):
        ax = 0.0
        for j in range(ny):
            ax = max(ax, row_speed[0, j])
        ay = 0.0
        for k in range(ny + 1):
            ay = max(ay, row_speed[1, k])
        return K.stage_time_step(1.0, ax, ay, params)

    return {"x_sweep": x_sweep, "cells": cells, "mass": mass, "time_step": time_step}


def _parallel_drivers(K, P):
    """The parallel kernel's loops, one pass each: the rows (or blocks of rows) dealt to the threads as
    :func:`retrogressive.solver2d.kernels_numba_parallel.euler_stage` deals them.  The kernel runs the x and the
    y sweep in one parallel region; here each has its own."""
    import numba as nb

    jit = dict(parallel=True, error_model="numpy", boundscheck=False)

    @nb.njit(**jit)
    def x_sweep(ny, nx, hp, up, vp, slopes, fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme, recon, threads):
        rows = P._blocks(ny, slopes.shape[0])
        blocks = rows.shape[0] - 1
        for p in nb.prange(blocks):
            b = P._interleaved(p, blocks, threads)
            for j in range(rows[b], rows[b + 1]):
                K.x_sweep_row(j, 0, nx, hp, up, vp, slopes[b, 0], fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme,
                              recon)

    @nb.njit(**jit)
    def y_sweep(ny, act, hp, up, vp, slopes, fyh, fym, fyn, speed_y, row_speed, theta, g_cos, eps, scheme, recon,
                threads):
        faces = P._blocks(ny + 1, slopes.shape[0])
        blocks = faces.shape[0] - 1
        for p in nb.prange(blocks):
            b = P._interleaved(p, blocks, threads)
            K.y_sweep_rows(faces[b], faces[b + 1], act, hp, up, vp, slopes[b], fyh, fym, fyn, speed_y, row_speed,
                           theta, g_cos, eps, scheme, recon)

    @nb.njit(**jit)
    def cells(ny, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin, g_cos, eps, law,
              threads):
        for p in nb.prange(ny):
            j = P._interleaved(p, ny, threads)
            K.cell_row(j, 0, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy, g_sin, g_cos,
                       eps, law)

    @nb.njit(**jit)
    def mass(ny, nx, hp, mxp, myp, h1, mx1, my1, mx_t, my_t, hold, fxh, fyh, dt, inv_dx, inv_dy, eps, busy, average,
             moved, up, vp, recon, threads):
        bad = 0
        for p in nb.prange(ny):
            j = P._interleaved(p, ny, threads)
            bad += K.mass_busy_row(j, 0, nx, hp, mxp, myp, h1, mx1, my1, mx_t, my_t, hold, fxh, fyh, dt, inv_dx,
                                   inv_dy, eps, busy, average, moved, up, vp, recon)
        return bad

    @nb.njit(**jit)
    def time_step(row_speed, ny, params):  # as the parallel stage takes it: two reductions over the rows
        return K.stage_time_step(1.0, row_speed[0, :ny].max(), row_speed[1].max(), params)

    return {"x_sweep": x_sweep, "y_sweep": y_sweep, "cells": cells, "mass": mass, "time_step": time_step}


def make_passes(problem, state, params, work, parallel: bool):
    from retrogressive.solver2d import kernels_numba as K
    from retrogressive.solver2d import kernels_numba_parallel as P
    from retrogressive.solver2d.kernels_numpy import THREADS

    (hp, mxp, myp, up, vp, h1, mx1, my1, hold, fxh, fxm, fxn, fyh, fym, fyn, slopes, speed_x, speed_y, row_speed, _memo,
     spans, stage_out) = work
    h, mx, my = (a.copy() for a in state)
    moved = np.zeros(h.shape, dtype=np.bool_)
    ny, nx = problem.grid.shape
    codes, inflow = problem.boundary_codes, problem.inflow_table
    act, busy = spans[0], spans[1]
    K.all_active(act, nx)
    K.all_active(busy, nx)
    g_cos, g_sin, theta, eps = params[0], params[1], params[4], params[5]
    scheme, recon = int(params[8]), int(params[9])
    law = (int(params[7]), *params[10:17], params[6])
    dt = 1e-5
    dx, dy = problem.grid.dx, problem.grid.dy
    inv_dx, inv_dy = 1.0 / dx, 1.0 / dy
    out = np.zeros(4)
    common = {
        "ghosts": lambda: K.fill_ghosts(hp, mxp, myp, codes, inflow),
        "boundary_faces": lambda: K.boundary_faces(act, hold, fxh, fyh, codes, inflow),
        "outflow": lambda: K.boundary_outflow(fxh, fyh, dx, dy, out),
        "expand_busy": lambda: K.expand_busy(busy, busy, act, nx),
    }
    if not parallel:
        d = _serial_drivers(K)
        return {
            **common,
            "ghost_variables": lambda: K.cell_variables(hp, mxp, myp, up, vp, eps, recon),
            "x_sweep": lambda: d["x_sweep"](ny, nx, hp, up, vp, slopes[0], fxh, fxm, fxn, speed_x, theta, g_cos, eps,
                                            scheme, recon),
            "y_sweep": lambda: K.y_sweep_rows(0, ny + 1, act, hp, up, vp, slopes, fyh, fym, fyn, speed_y,
                                              row_speed[1], theta, g_cos, eps, scheme, recon),
            "cell_row": lambda: d["cells"](ny, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx,
                                           inv_dy, g_sin, g_cos, eps, law),
            "mass_busy": lambda: d["mass"](ny, nx, hp, mxp, myp, h1, mx1, my1, mx1, my1, hold, fxh, fyh, dt, inv_dx,
                                           inv_dy, eps, busy, False, moved, up, vp, recon),
            # the second stage's: from (h1, mx1, my1), averaged into (hp, mxp, myp), through (up, vp)
            "mass_busy_average": lambda: d["mass"](ny, nx, h1, mx1, my1, hp, mxp, myp, up, vp, hold, fxh, fyh, dt,
                                                   inv_dx, inv_dy, eps, busy, True, moved, up, vp, recon),
            "time_step": lambda: d["time_step"](row_speed, ny, params),
            "load": lambda: K._load(hp, mxp, myp, h, mx, my, up, vp, params),
            "store": lambda: K._store(h, mx, my, hp, mxp, myp),
        }
    d = _parallel_drivers(K, P)

    def threads():
        return np.int64(params[THREADS])

    return {
        **common,
        "ghost_variables": lambda: K.cell_variables(hp, mxp, myp, up, vp, eps, recon),
        "x_sweep": lambda: d["x_sweep"](ny, nx, hp, up, vp, slopes, fxh, fxm, fxn, speed_x, theta, g_cos, eps, scheme,
                                        recon, threads()),
        "y_sweep": lambda: d["y_sweep"](ny, act, hp, up, vp, slopes, fyh, fym, fyn, speed_y, row_speed[1], theta,
                                        g_cos, eps, scheme, recon, threads()),
        "cell_row": lambda: d["cells"](ny, nx, hp, mxp, myp, mx1, my1, hold, fxm, fxn, fym, fyn, dt, inv_dx, inv_dy,
                                       g_sin, g_cos, eps, law, threads()),
        "mass_busy": lambda: d["mass"](ny, nx, hp, mxp, myp, h1, mx1, my1, mx1, my1, hold, fxh, fyh, dt, inv_dx,
                                       inv_dy, eps, busy, False, moved, up, vp, recon, threads()),
        "mass_busy_average": lambda: d["mass"](ny, nx, h1, mx1, my1, hp, mxp, myp, up, vp, hold, fxh, fyh, dt, inv_dx,
                                               inv_dy, eps, busy, True, moved, up, vp, recon, threads()),
        "time_step": lambda: d["time_step"](row_speed, ny, params),
        "load": lambda: P._load(hp, mxp, myp, h, mx, my, up, vp, params),
        "store": lambda: P._store(h, mx, my, hp, mxp, myp),
    }


def _timed(fn, reps: int, clock) -> float:
    t0 = clock()
    for _ in range(reps):
        fn()
    return (clock() - t0) / reps


def one_core(args, cells: int) -> None:
    problem, state, params, work = setup(args.n, parallel=False)
    passes = make_passes(problem, state, params, work, parallel=False)
    names = [args.only] if args.only else list(PASSES)
    for name in PASSES:  # compile every pass (and fill the fluxes and flags the later passes read)
        passes[name]()
    if args.only:
        for _ in range(args.reps):
            passes[args.only]()
        return
    timer = B.KernelTimer(problem, *state, "numba")
    best = {}
    for _ in range(args.repeats):  # interleaved, so that a burst of load hits every pass alike
        for name in names:
            best[name] = min(best.get(name, np.inf), _timed(passes[name], args.reps, time.process_time) / cells * 1e9)
        _, info = timer.time(args.steps)
        best["advance"] = min(best.get("advance", np.inf), info["cpu_s"] / (cells * args.steps) * 1e9)
    print(f"| pass ({args.n} x {args.n} flowing, one core) | CPU ns per cell and call (min of {args.repeats}) | "
          "calls per step | ns per cell-update | share |")
    print("|---|---:|---:|---:|---:|")
    per_step = {name: best[name] * calls_per_step(name, args.steps) for name in names}
    total = sum(per_step.values())
    stage = sum(best[name] for name in STAGE_PASSES) + best["mass_busy"]
    for name in names:
        print(f"| {name} | {best[name]:.2f} | {calls_per_step(name, args.steps):g} | {per_step[name]:.2f} | "
              f"{100 * per_step[name] / total:.0f} % |")
    print(f"| one stage (its passes, the first stage's mass pass) | {stage:.1f} | | | |")
    print(f"| **sum of the passes, one step** | | | **{total:.1f}** | 100 % |")
    print(f"| **full `advance`** ({args.steps} steps in one call) | | | **{best['advance']:.1f}** | "
          f"{100 * best['advance'] / total:.0f} % of the sum |")


def threaded(args, cells: int) -> None:
    import numba

    from retrogressive.solver2d.kernels_numpy import THREADS

    most = args.threads
    numba.set_num_threads(most)  # the work arrays' slope blocks are sized for the most threads, as the kernel's
    problem, state, params, work = setup(args.n, parallel=True)
    passes = make_passes(problem, state, params, work, parallel=True)
    names = [args.only] if args.only else list(PASSES)
    timer = B.KernelTimer(problem, *state, "numba-parallel")
    counts = (1, most)
    for t in counts:  # compile every pass (and fill the fluxes and flags the later passes read)
        numba.set_num_threads(t)
        params[THREADS] = t
        for name in PASSES:
            passes[name]()
    if args.only:
        for _ in range(args.reps):
            passes[args.only]()
        return
    best = {t: {} for t in counts}
    for _ in range(args.repeats):
        for name in [*names, "advance"]:
            for t in counts:  # interleaved: one thread, T threads, for each pass in turn
                numba.set_num_threads(t)
                params[THREADS] = t
                if name == "advance":
                    timer.params[THREADS] = t
                    wall, _ = timer.time(args.steps)
                    ns = wall / (cells * args.steps) * 1e9
                else:
                    ns = _timed(passes[name], args.reps, time.perf_counter) / cells * 1e9
                best[t][name] = min(best[t].get(name, np.inf), ns)
    numba.set_num_threads(most)
    print(f"| pass ({args.n} x {args.n} flowing, `numba-parallel`) | calls per step | 1 thread: wall ns per cell "
          f"and call (min of {args.repeats}) | {most} threads | gain {most} / 1 | {most} threads: ns per cell-update |")
    print("|---|---:|---:|---:|---:|---:|")
    sums = {t: 0.0 for t in counts}
    for name in names:
        for t in counts:
            sums[t] += best[t][name] * calls_per_step(name, args.steps)
        print(f"| {name} | {calls_per_step(name, args.steps):g} | {best[1][name]:.2f} | {best[most][name]:.2f} | "
              f"{best[1][name] / best[most][name]:.2f}x | {best[most][name] * calls_per_step(name, args.steps):.2f} |")
    print(f"| **sum of the passes, per cell-update** | | {sums[1]:.1f} | {sums[most]:.1f} | "
          f"{sums[1] / sums[most]:.2f}x | |")
    print(f"| **full `advance`** ({args.steps} steps in one call), per cell-update | | {best[1]['advance']:.1f} | "
          f"{best[most]['advance']:.1f} | {best[1]['advance'] / best[most]['advance']:.2f}x | |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=B.positive_int, default=500)
    ap.add_argument("--only", choices=PASSES, default=None, help="run this pass only (for callgrind)")
    ap.add_argument("--reps", type=B.positive_int, default=5, help="calls of each pass per timing")
    ap.add_argument("--repeats", type=B.positive_int, default=7, help="timings per pass (the minimum is printed)")
    ap.add_argument("--steps", type=B.positive_int, default=10, help="steps of each timing of the full advance")
    ap.add_argument("--threads", type=B.positive_int, default=None,
                    help="time the parallel kernel's passes on 1 and on this many threads (wall time) instead of the "
                         "one-core kernel's (CPU time)")
    args = ap.parse_args(argv)
    if args.n < 8:
        ap.error("--n must be >= 8 (the 2 mm hole of the point failure needs a few cells on the 60 mm plane)")
    if args.threads:
        import numba

        if args.threads > numba.config.NUMBA_NUM_THREADS:
            ap.error(f"--threads {args.threads}: Numba has {numba.config.NUMBA_NUM_THREADS} threads here "
                     f"(NUMBA_NUM_THREADS); give 1 to {numba.config.NUMBA_NUM_THREADS}")
    cells = args.n * args.n
    print(f"# {B.uptime_line()}")
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; command: python benchmarks/profile_stages2d.py "
          f"{' '.join(sys.argv[1:] if argv is None else argv)}")
    if args.threads:
        threaded(args, cells)
    else:
        one_core(args, cells)
    print(f"# load at the end: {B.uptime_line()}")
    return 0


if __name__ == "__main__":
    sys.exit(B.run_main(main))
