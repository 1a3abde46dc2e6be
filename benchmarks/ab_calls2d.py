"""A/B of two checkouts on whole 2-D runs with callbacks (issue 22): the stepping time of ``simulate2d`` when it
calls the kernel once per callback stop, and whether the two give the same result bit for bit.

    python benchmarks/ab_calls2d.py --base /path/to/other/src [--rounds 5] [--cases point,channel]
    python benchmarks/ab_calls2d.py --base /path/to/other/src --backend numba-parallel   # two cores

* **point**: the default run of ``retrogressive simulate2d`` (:func:`retrogressive.cases2d.run_point_case` of the
  default :class:`~retrogressive.cases2d.PointFailureCase`: 240 × 120 cells to 0.35 s, its trackers every 1 ms, so
  one call of the kernel per 1 ms; no output file);
* **channel**: the levee channel of ``bench_step_rule.py`` (the same plane, a strip |y| < 5 mm of 1.2 h_start
  flowing at its steady speed between static 1 mm levees, to 0.1 s) with a centreline tracker every 1 ms.

Each round runs every case once in this checkout and once in the other (each in a process of its own that stays up,
so that both packages can be called ``retrogressive``), alternately, one process running at a time.  Printed per
case: the median over rounds of the stepping wall time (``SimulationResult2D.wall_time``, compilation excluded) and
of the CPU time of the whole run, their ratios (base / this), the steps and the kernel calls, and whether the two
results (t, steps, h, u, v, moved, outflow) are equal byte for byte.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from _bench2d import ab_session, checkout_child, paired_summary

HERE = Path(__file__).resolve().parent

CHILD = r"""
import hashlib, json, math, sys, time
import numpy as np

BACKEND = {backend!r}

def options(**extra):
    from retrogressive.solver2d import default_options_2d
    return default_options_2d(backend=BACKEND, **extra)

def point():
    from retrogressive.cases2d import PointFailureCase, run_point_case
    return run_point_case(PointFailureCase(options=options())).result

def channel():
    from retrogressive.analysis.footprint import CentrelineTracker
    from retrogressive.solver2d import simulate2d
    sys.path.insert(0, {here!r})
    from bench_step_rule import channel_case  # the levee channel of that benchmark
    problem, h, u, v, t_end = channel_case(0.1)
    track = CentrelineTracker(interval=1e-3, row=problem.grid.cells_y // 2)
    return simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_end, options=options(), callbacks=[track])

CASES = {{"point": point, "channel": channel}}
from retrogressive.solver2d import stepper
calls = [0]
real = stepper.resolve_kernels_2d
def counting(backend, law, params):
    kernels, ran_on, params = real(backend, law, params)
    class K:
        @staticmethod
        def advance(*args):
            calls[0] += 1
            return kernels.advance(*args)
    return K, ran_on, params
stepper.resolve_kernels_2d = counting
for name in CASES:
    CASES[name]()  # compile or load the kernels, touch the files
print("ready", flush=True)
for line in sys.stdin:
    name = line.strip()
    calls[0] = 0
    cpu = time.process_time()
    r = CASES[name]()
    cpu = time.process_time() - cpu
    digest = hashlib.sha256()
    for a in (np.float64(r.t), np.int64(r.steps), r.h, r.u, r.v, r.moved, np.array(r.mass_out)):
        digest.update(np.ascontiguousarray(a).tobytes())
    print(json.dumps({{"wall": r.wall_time, "cpu": cpu, "steps": r.steps, "calls": calls[0],
                      "digest": digest.hexdigest()}}), flush=True)
"""


def child(src: str, backend: str) -> subprocess.Popen:
    return checkout_child(CHILD.format(backend=backend, here=str(HERE)), src)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the src folder of the other checkout")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--cases", default="point,channel")
    ap.add_argument("--backend", choices=["numba", "numba-parallel"], default="numba",
                    help="the one-core kernel (the default) or the parallel one (all of Numba's threads)")
    args = ap.parse_args()
    cases = [c for c in args.cases.split(",") if c]
    out, header = ab_session(lambda src: child(src, args.backend), args.base, cases, args.rounds)
    print(f"{header}, {args.backend}")
    for c in cases:
        p = paired_summary(out[c], "wall")
        med, ratios = p["median"], p["ratios"]
        print(f"{c}: stepping {med['base']['wall']:.3f} s (base) / {med['this']['wall']:.3f} s (this) = "
              f"{med['base']['wall'] / med['this']['wall']:.3f}x (per round {min(ratios):.3f}-{max(ratios):.3f}); "
              f"whole-run CPU {med['base']['cpu']:.3f} / {med['this']['cpu']:.3f} s; steps {p['this'][0]['steps']} "
              f"(base {p['base'][0]['steps']}), kernel calls {p['this'][0]['calls']}; results equal byte for byte: "
              f"{p['same']}")
        print("  per round wall (base, this):", p["rounds"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
