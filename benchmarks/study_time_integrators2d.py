"""Would another SSP Runge–Kutta scheme reach PyClaw's accuracy on the radial dam break in less work (issue 22)?

    python benchmarks/study_time_integrators2d.py [--sizes 100,200] [--limiter superbee] [--json out.json]
    python benchmarks/study_time_integrators2d.py --case point     # the paper's problem: Heun and SSP-RK(4,3)

The 2-D counterpart of ``study_time_integrators.py`` (a study, not a feature: ``simulate2d`` steps with SSP-RK2).
Each scheme is written in Shu–Osher form as forward-Euler stages of the package's own 2-D stage, the numpy twin
:func:`retrogressive.solver2d.kernels_numpy.euler_stage` (the compiled kernels' arithmetic, tested equal to it),
with convex combinations between them, on PyClaw's radial dam break of ``bench_pyclaw_radial_dambreak.py``
(h = 2 inside r = 0.5, 1 outside, g = 1, to t = 1.5; the default options but the limiter):

* ``ssp(s,2)``, s = 2, 3, 4: s stages of Δt/(s − 1), SSP coefficient s − 1, so a step is s − 1 times the
  forward-Euler step that positivity allows (``ssp(2,2)`` is Heun, the package's scheme);
* ``ssp(3,3)`` (Shu & Osher 1988): third order, 3 stages of Δt, SSP coefficient 1;
* ``ssp(4,3)`` (Spiteri & Ruuth 2002): third order, 4 stages of Δt/2, SSP coefficient 2: as many stages per unit
  time as Heun;
* ``heun, half step``: Heun at half the step (what the time error costs at all).

Every Euler stage takes the package's step (the ``harmonic`` rule, Δt (a_x/Δx + a_y/Δy) = 1/2, from the
first stage's speeds).  Printed per N: L1(h) against the radial reference (the benchmark's, Δr = 2.5e-4),
steps, stages (one stage is one pass of the kernel over the grid: the cost) and the *cost at equal L1* over
Heun's: stages × N² scaled to the N at which the scheme's L1 equals Heun's at that N, with L1 ∝ N^-r and r
measured from Heun's two sizes, so the ratio is (stages / Heun's stages) × (L1 / Heun's L1)^(3/r).
Deterministic: no clocks.

``--case point`` runs Heun and SSP-RK(4,3) on the default point failure of ``simulate2d`` (to 0.2 s, at 120 × 60
and 240 × 120 cells) and gives their L1(h) against Heun on the compiled kernel at 4× the cells (960 × 480,
averaged over 4 × 4 and 8 × 8 blocks): the same comparison on the paper's problem, where there is no exact
solution.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

import bench_pyclaw_radial_dambreak as R
from _bench2d import positive_int_list

T_FINAL = 1.5
"""The radial benchmark's default final time (the shocks still inside the domain)."""


SCHEMES = [("ssp(2,2)", 1.0), ("ssp(3,2)", 1.0), ("ssp(4,2)", 1.0), ("ssp(3,3)", 1.0), ("ssp(4,3)", 1.0),
           ("heun, half step", 0.5)]
"""(name, fraction of the package's Euler step each stage takes)."""


def shu_osher(name: str) -> tuple[float, tuple[float, ...]]:
    """(τ, c): stage i (1..s) is Y_i = c_i Y_0 + (1 − c_i) E(Y_(i−1)), E a forward-Euler stage of τ Δt, and the
    step's result is Y_s.  SSP(s,2): τ = 1/(s − 1), c = (0, ..., 0, 1/s); SSP(3,3): τ = 1, c = (0, 3/4, 1/3); SSP(4,3): τ = 1/2, c = (0, 0, 2/3, 0)."""
    if name == "ssp(3,3)":
        return 1.0, (0.0, 0.75, 1.0 / 3.0)
    if name == "ssp(4,3)":
        return 0.5, (0.0, 0.0, 2.0 / 3.0, 0.0)
    s = 2 if name.startswith("heun") else int(name[4:-3])
    return 1.0 / (s - 1), (0.0,) * (s - 1) + (1.0 / s,)


def step_to(problem, state: np.ndarray, t_final: float, name: str, fraction: float, limiter: str | None) -> tuple:
    """Step ``state`` ((h, hu, hv) stacked) of ``problem`` from 0 to ``t_final`` with the scheme ``name``, each Euler
    stage ``fraction`` of the package's step; returns (h, steps)."""
    from retrogressive.solver2d import default_options_2d
    from retrogressive.solver2d import kernels_numpy as K
    from retrogressive.solver2d.stepper import pack_params_2d

    options = default_options_2d(backend="numpy", **({"limiter": limiter} if limiter else {}))
    params = pack_params_2d(problem, options)
    codes, inflow = problem.boundary_codes, problem.inflow_table
    tau, c = shu_osher(name)
    ny, nx = state.shape[1:]
    shape = (ny + 4, nx + 4)
    hp, mxp, myp = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    hold = np.zeros((ny, nx), dtype=np.bool_)
    u0 = state.copy()  # (h, mx, my) at the step's start
    y = u0.copy()
    e = np.empty_like(u0)
    inner = (slice(2, ny + 2), slice(2, nx + 2))
    t, steps = 0.0, 0
    while t < t_final:
        euler = (t_final - t) * tau  # the first stage caps it by the step rule (then scaled by ``fraction``)
        for i, weight in enumerate(c):
            hp[inner], mxp[inner], myp[inner] = y
            if i == 0:
                euler, _ = K.euler_stage(hp, mxp, myp, e[0], e[1], e[2], hold, euler / fraction, True, params,
                                         codes, inflow)
                euler *= fraction
                if fraction != 1.0:  # redo the first stage at the shorter step
                    hp[inner], mxp[inner], myp[inner] = y
                    K.euler_stage(hp, mxp, myp, e[0], e[1], e[2], hold, euler, False, params, codes, inflow)
            else:
                K.euler_stage(hp, mxp, myp, e[0], e[1], e[2], hold, euler, False, params, codes, inflow)
            y = weight * u0 + (1.0 - weight) * e if weight else e.copy()
        u0 = y
        dt = euler / tau
        steps += 1
        t = t_final if dt >= t_final - t else t + dt
    return u0[0], steps


def run(n: int, name: str, fraction: float, limiter: str | None, reference, t_final: float = T_FINAL) -> dict:
    """One run of the radial dam break at N × N with the scheme ``name``, each Euler stage ``fraction`` of the
    package's step."""
    problem, h0 = R.ours_problem(n)
    h, steps = step_to(problem, np.stack([h0, np.zeros_like(h0), np.zeros_like(h0)]), t_final, name, fraction,
                       limiter)
    ok = bool(np.all(np.isfinite(h)) and h.min() >= 0.0)
    return {"name": name, "N": n, "l1_h": R.l1_error(h, reference) if ok else None, "steps": steps,
            "stages": steps * len(shu_osher(name)[1]), "min_h": float(h.min())}


def point_failure(cells_x: int, t_final: float):
    """The default point failure of ``simulate2d`` (60 mm × 30 mm, 1 mm at 27.5°) at cells_x × cells_x / 2 cells:
    (problem, h, u, v)."""
    from retrogressive.cases2d import PointFailureCase

    case = PointFailureCase(t_end=t_final, cells_x=cells_x, cells_y=cells_x // 2)
    h, u, v = case.initial_state()
    return case.problem, h, u, v


def run_point(sizes: list[int], t_final: float, reference_factor: int) -> list[dict]:
    """Heun and SSP-RK(4,3) on the default point failure at each cells_x of ``sizes``, their L1(h) against Heun on
    the compiled kernel at ``reference_factor`` times the finest cells_x (cell averages over the blocks)."""
    from retrogressive.solver2d import default_options_2d, simulate2d

    fine = reference_factor * max(sizes)
    problem, h, u, v = point_failure(fine, t_final)
    reference = simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_final, options=default_options_2d()).h
    records = []
    for n in sizes:
        if fine % n:
            raise SystemExit(f"--sizes: each must divide the reference's {fine} cells")
        f = fine // n
        ref = reference.reshape(reference.shape[0] // f, f, reference.shape[1] // f, f).mean(axis=(1, 3))
        problem, h0, u0, v0 = point_failure(n, t_final)
        state = np.stack([h0, h0 * u0, h0 * v0])
        area = problem.grid.dx * problem.grid.dy
        for name in ("ssp(2,2)", "ssp(4,3)"):
            h, steps = step_to(problem, state, t_final, name, 1.0, None)
            records.append({"name": name, "N": n, "l1_h": float(np.abs(h - ref).sum() * area), "steps": steps,
                            "stages": steps * len(shu_osher(name)[1])})
    return records


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", choices=["radial", "point"], default="radial",
                    help="radial: PyClaw's radial dam break against its exact reference (default); point: the default "
                         "point failure of simulate2d, Heun and SSP-RK(4,3) against Heun at --reference-factor x the "
                         "finest grid")
    ap.add_argument("--reference-factor", type=int, default=4, help="point: the reference's refinement (default 4)")
    ap.add_argument("--sizes", type=positive_int_list, default=None,
                    help="radial: N of the N x N grids, at least two (default 100,200); point: cells downslope "
                         "(default 120,240)")
    ap.add_argument("--limiter", choices=["minmod", "superbee"], default="superbee",
                    help="the slope limiter (default superbee, the benchmark's better method)")
    ap.add_argument("--t-final", type=float, default=None,
                    help=f"final time (radial: default {T_FINAL}, the benchmark's; point: default 0.2)")
    ap.add_argument("--reference-dr", type=float, default=None,
                    help="Δr of the radial reference (default the benchmark's, 2.5e-4; coarser for a quick look)")
    ap.add_argument("--json", type=Path, default=None, help="also write every record to this JSON file")
    args = ap.parse_args(argv)
    if args.case == "point":
        sizes = args.sizes or [120, 240]
        t_final = 0.2 if args.t_final is None else args.t_final
        if not 0.0 < t_final <= 0.35 or args.reference_factor < 2 or min(sizes) < 20:
            ap.error("point: --t-final in (0, 0.35], --reference-factor >= 2, --sizes each >= 20")
        records = run_point(sizes, t_final, args.reference_factor)
        print(f"default point failure to t = {t_final} s; reference: Heun (numba) at {args.reference_factor * max(sizes)} "
              f"cells downslope")
        print("| scheme | cells_x | L1(h) [m³] | steps | stages | L1 / Heun's |")
        print("|---|---:|---:|---:|---:|---:|")
        for r in records:
            heun = next(q for q in records if q["N"] == r["N"] and q["name"] == "ssp(2,2)")
            print(f"| {r['name']} | {r['N']} | {r['l1_h']:.4e} | {r['steps']} | {r['stages']} | "
                  f"{r['l1_h'] / heun['l1_h']:.4f} |")
        if args.json:
            args.json.write_text(json.dumps({"case": "point", "t_final": t_final, "records": records}, indent=1) + "\n")
        return 0
    sizes = args.sizes or [100, 200]
    args.t_final = T_FINAL if args.t_final is None else args.t_final
    if len(sizes) < 2 or min(sizes) < 20:
        ap.error(f"--sizes {','.join(map(str, sizes))}: give at least two sizes, each >= 20")
    if not 0.0 < args.t_final <= T_FINAL:
        ap.error(f"--t-final {args.t_final!r} must lie in (0, {T_FINAL}] (later the shock leaves the domain)")
    dr = R.reference_dr() if args.reference_dr is None else args.reference_dr
    if not 0.0 < dr <= 0.01:
        ap.error(f"--reference-dr {args.reference_dr!r} must lie in (0, 0.01]")
    reference, _ = R.reference_solution(args.t_final, dr)
    records = [run(n, name, fraction, args.limiter, reference, args.t_final) for n in sizes
               for name, fraction in SCHEMES]
    heun = {r["N"]: r for r in records if r["name"] == "ssp(2,2)"}
    r_heun = math.log(heun[sizes[0]]["l1_h"] / heun[sizes[-1]]["l1_h"]) / math.log(sizes[-1] / sizes[0])
    print(f"radial dam break to t = {args.t_final} (reference Δr = {dr:g}), limiter {args.limiter}; Heun's L1 goes as N^-{r_heun:.3f}")
    print("| scheme | N | L1(h) | steps | stages | L1 / Heun's | cost at equal L1 / Heun's |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in records:
        h = heun[r["N"]]
        if not r["l1_h"]:
            print(f"| {r['name']} | {r['N']} | bad state (min h {r['min_h']:.3g}) | {r['steps']} | {r['stages']} | | |")
            continue
        r["cost_ratio"] = (r["stages"] / h["stages"]) * (r["l1_h"] / h["l1_h"]) ** (3.0 / r_heun)
        print(f"| {r['name']} | {r['N']} | {r['l1_h']:.5e} | {r['steps']} | {r['stages']} | "
              f"{r['l1_h'] / h['l1_h']:.4f} | {r['cost_ratio']:.3f} |")
    if args.json:
        args.json.write_text(json.dumps({"limiter": args.limiter, "t_final": args.t_final, "reference_dr": dr, "l1_exponent": r_heun, "records": records},
                                        indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
