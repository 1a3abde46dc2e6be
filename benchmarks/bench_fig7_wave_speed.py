"""The fig. 7 wave speed against its exact value for each numerical configuration: error against cost.

    python benchmarks/bench_fig7_wave_speed.py [--cells 2000,4000] [--repeats 3] [--json out.json]

The case is the paper's fig. 7 (:class:`retrogressive.cases.FailureCase` defaults: ζ = 27.5°,
h0 = 1 mm, glass ballotini, 0.1 m chute, layer to 0.06 m, 0.6 s); 2000 cells is Δx = 0.05 mm.
The exact speed is that of the travelling wave of §5 (:func:`retrogressive.exact.travelling_wave.solve_wave`).
Wall time is the solver's stepping time (``SimulationResult.wall_time``, compilation excluded),
the median over ``--repeats``; configurations are interleaved within each repeat, one process,
one core (backend 'numba').
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from retrogressive.cases import FailureCase, run_case
from retrogressive.exact.travelling_wave import solve_wave
from retrogressive.solver import SolverOptions, warm_up

CONFIGS = {
    "paper (kt, conservative, θ=1, cfl=0.25)": SolverOptions.paper(),
    "kt, conservative, θ=1, cfl=0.5": SolverOptions.paper(cfl=0.5),
    "kt, primitive, θ=1, cfl=0.5": SolverOptions(scheme="kt", limiter_theta=1.0, cfl=0.5),
    "kt, primitive, θ=2, cfl=0.5": SolverOptions(scheme="kt", limiter_theta=2.0, cfl=0.5),
    "cu, primitive, θ=1, cfl=0.5": SolverOptions(limiter_theta=1.0),
    "cu, primitive, θ=1.5, cfl=0.5": SolverOptions(limiter_theta=1.5),
    "default (cu, primitive, θ=2, cfl=0.5)": SolverOptions(),
    "cu, primitive, θ=2, cfl=0.25": SolverOptions(cfl=0.25),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", default="2000,4000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    base = FailureCase()
    exact = solve_wave(base.friction, base.zeta, base.h0).wave_speed
    warm_up()
    records = []
    for cells in [int(c) for c in args.cells.split(",")]:
        runs = {name: [] for name in CONFIGS}
        for _ in range(args.repeats):
            for name, options in CONFIGS.items():
                out = run_case(FailureCase(cells=cells, options=options), progress=False)
                runs[name].append((out.wave.speed, out.result.wall_time))
        for name in CONFIGS:
            speed = runs[name][0][0]
            rec = {"cells": cells, "config": name, "speed": speed, "error": speed / exact - 1,
                   "wall_time": statistics.median(w for _, w in runs[name])}
            records.append(rec)
            print(json.dumps(rec), file=sys.stderr, flush=True)
    print(f"exact wave speed {exact * 100:.4f} cm/s\n")
    print("| configuration | cells (Δx) | wave speed [cm/s] | error | median wall [s] |")
    print("|---|---|---|---|---|")
    for r in records:
        print(f"| {r['config']} | {r['cells']} ({0.1 / r['cells'] * 1e3:.3g} mm) | {r['speed'] * 100:.4f} "
              f"| {r['error'] * 100:+.2f} % | {r['wall_time']:.3f} |")
    if args.json:
        args.json.write_text(json.dumps(records, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
