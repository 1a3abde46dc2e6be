"""Cost of the viscous term and its effect on the fig. 7 wave speed (issue 14).

    python benchmarks/bench_viscous.py [--dx 0.1,0.05]

For each Δx the fig. 7 case (ζ = 27.5°, h0 = 1 mm, t = 0.6 s) runs inviscid and with the
viscous term (SolverOptions.viscous): stepping wall time (compilation excluded), steps, time per
step, and the fitted retrogressive wave speed beside the exact inviscid travelling wave (§5).
"""

from __future__ import annotations

import argparse
from dataclasses import replace


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--dx", default="0.1,0.05", help="cell widths in mm, comma separated")
    args = parser.parse_args()
    from retrogressive.cases import FailureCase, run_case
    from retrogressive.exact.travelling_wave import solve_wave
    from retrogressive.solver import warm_up

    warm_up()
    base = FailureCase()
    exact = solve_wave(base.friction, base.zeta, base.h0).wave_speed
    print(f"exact inviscid |u_w| = {exact * 100:.4f} cm/s")
    print(f"{'dx_mm':>6} {'viscous':>7} {'steps':>7} {'wall_s':>8} {'us/step':>8} {'|u_w| cm/s':>11} {'vs exact':>9}")
    for dx_mm in (float(v) for v in args.dx.split(",")):
        cells = int(round(base.length / (dx_mm * 1e-3)))
        speeds = {}
        for viscous in (False, True):
            case = base.with_changes(cells=cells, output_interval=0.05, diagnostic_interval=1e-3)
            case = replace(case, options=replace(case.options, viscous=viscous))
            res = run_case(case)
            r = res.result
            speeds[viscous] = res.wave.speed
            print(f"{dx_mm:6.3f} {str(viscous):>7} {r.steps:7d} {r.wall_time:8.2f} {r.wall_time / r.steps * 1e6:8.1f} "
                  f"{res.wave.speed * 100:11.4f} {res.wave.speed / exact - 1:+9.2%}", flush=True)
        print(f"       viscous/inviscid wave speed - 1 = {speeds[True] / speeds[False] - 1:+.3%}")


if __name__ == "__main__":
    main()
