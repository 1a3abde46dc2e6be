"""Scheme × θ × CFL on the verification cases: L1(h), max |u| and wall time against N.

    python benchmarks/bench_schemes.py [--cases stoker,ritter,mangeney] [--sizes 200,400,800,1600,3200]
                                       [--repeats 3] [--json out.json]

Cases (all frictionless or Coulomb, no hysteresis, exact references):

* ``stoker``   — SWASHES ``1 3 1 1 N``: L = 10 m, dam at 5 m, h 5 mm | 1 mm, t = 6 s;
* ``ritter``   — SWASHES ``1 3 1 2 N``: the same onto a dry bed;
* ``mangeney`` — Coulomb dam break on a 35° incline, δ = 25°, h 1 m, x in [-1, 2] m, t = 0.2 s
  (Mangeney et al. 2000; :func:`retrogressive.exact.classical.coulomb_dam_break`).

L1(h) = Δx Σ|h_i − h_exact(x_i)| against the exact solution at the cell centres (SWASHES prints
point values); max |u| over cells with h > 1e-6 h_left is compared with the exact maximum (the
front speed 2c₀ for Ritter, 2c₀ + m t for Mangeney, u* for Stoker).  Wall time is the stepping
time of :func:`retrogressive.solver.simulate` (compilation excluded), the median of
``--repeats`` runs; the configurations run interleaved within each N and repeat, in one process
(one core, backend 'numba').  A run that blows up is reported as such.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np

from retrogressive.errors import SimulationBlowUp
from retrogressive.exact.classical import coulomb_dam_break, stoker_star_state
from retrogressive.exact.swashes import swashes_solution
from retrogressive.friction import CoulombFriction, NoFriction
from retrogressive.solver import Boundary, Grid, Problem, SolverOptions, simulate, warm_up

CONFIGS: dict[str, SolverOptions] = {"paper": SolverOptions.paper()}
for _scheme, _short in (("kt", "kt"), ("central-upwind", "cu")):
    for _theta in (1.0, 1.5, 2.0):
        for _cfl in (0.25, 0.5):
            CONFIGS[f"{_short} θ={_theta:g} cfl={_cfl:g}"] = SolverOptions(
                scheme=_scheme, reconstruction="primitive", limiter_theta=_theta, cfl=_cfl)
CONFIGS["cu conservative θ=1 cfl=0.5"] = SolverOptions(scheme="central-upwind", reconstruction="conservative",
                                                      limiter_theta=1.0, cfl=0.5)


def case_setup(name: str, cells: int):
    """(problem, h0, exact h, exact u, exact max |u|, t_end, h_scale) of a verification case."""
    if name in ("stoker", "ritter"):
        ref = swashes_solution(name, cells)
        c = ref.case
        grid = Grid(x_min=0.0, x_max=c.length, cells=cells)
        problem = Problem(grid=grid, zeta=0.0, friction=NoFriction(), g=9.81,
                          left=Boundary.OUTFLOW, right=Boundary.OUTFLOW)
        h0 = np.where(grid.centres < c.dam, c.h_left, c.h_right)
        if name == "stoker":
            u_max = stoker_star_state(h_left=c.h_left, h_right=c.h_right, g_cos=9.81).u_m
        else:
            u_max = 2.0 * math.sqrt(9.81 * c.h_left)
        return problem, h0, ref.h, ref.u, u_max, c.t, c.h_left
    if name == "mangeney":
        zeta, delta, t = math.radians(35.0), math.radians(25.0), 0.2
        grid = Grid(x_min=-1.0, x_max=2.0, cells=cells)
        problem = Problem(grid=grid, zeta=zeta, friction=CoulombFriction(delta=delta), g=9.81,
                          left=Boundary.OUTFLOW, right=Boundary.OUTFLOW)
        h0 = np.where(grid.centres < 0.0, 1.0, 0.0)
        h_ex, u_ex = coulomb_dam_break(grid.centres, t, h_left=1.0, zeta=zeta, delta=delta, g=9.81)
        m = 9.81 * math.cos(zeta) * (math.tan(zeta) - math.tan(delta))
        u_max = 2.0 * math.sqrt(9.81 * math.cos(zeta) * 1.0) + m * t
        return problem, h0, h_ex, u_ex, u_max, t, 1.0
    raise SystemExit(f"unknown case {name!r}")


def run_one(name: str, cells: int, options: SolverOptions) -> dict:
    problem, h0, h_ex, _, u_max, t_end, h_scale = case_setup(name, cells)
    try:
        res = simulate(problem, h_init=h0, t_end=t_end, options=options)
    except SimulationBlowUp as exc:
        return {"blew_up": True, "message": str(exc)}
    wet = res.h > 1e-6 * h_scale
    return {"blew_up": False, "l1_h": float(np.sum(np.abs(res.h - h_ex)) * problem.grid.dx),
            "max_u": float(np.abs(res.u[wet]).max()), "u_max_exact": u_max,
            "wall_time": res.wall_time, "steps": res.steps}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="stoker,ritter,mangeney")
    ap.add_argument("--sizes", default="200,400,800,1600,3200")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--configs", default=None, help="comma-separated subset of the configuration names")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    names = list(CONFIGS) if args.configs is None else [c.strip() for c in args.configs.split(",")]
    warm_up()
    records = []
    for case in args.cases.split(","):
        for n in sizes:
            runs = {c: [] for c in names}
            for _ in range(args.repeats):
                for c in names:  # interleaved
                    runs[c].append(run_one(case, n, CONFIGS[c]))
            for c in names:
                rs = runs[c]
                if any(r["blew_up"] for r in rs):
                    rec = {"case": case, "N": n, "config": c, "blew_up": True}
                else:
                    rec = {"case": case, "N": n, "config": c, "blew_up": False, "l1_h": rs[0]["l1_h"],
                           "max_u": rs[0]["max_u"], "u_max_exact": rs[0]["u_max_exact"], "steps": rs[0]["steps"],
                           "wall_time": statistics.median(r["wall_time"] for r in rs)}
                records.append(rec)
                print(json.dumps(rec), file=sys.stderr, flush=True)
    for case in args.cases.split(","):
        print(f"\n### {case}\n")
        print("| configuration | N | L1(h) [m²] | order | max |u| / exact | wall [s] |")
        print("|---|---|---|---|---|---|")
        for c in names:
            prev = None
            for r in (r for r in records if r["case"] == case and r["config"] == c):
                if r["blew_up"]:
                    print(f"| {c} | {r['N']} | blew up | | | |")
                    prev = None
                    continue
                order = "" if prev is None else f"{math.log2(prev / r['l1_h']):.2f}"
                print(f"| {c} | {r['N']} | {r['l1_h']:.3e} | {order} | {r['max_u'] / r['u_max_exact']:.3f} "
                      f"| {r['wall_time']:.4f} |")
                prev = r["l1_h"]
    if args.json:
        args.json.write_text(json.dumps(records, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
