"""A/B of two checkouts' 2-D kernels in the same run (issue 22): the flowing layer at N x N.

    python benchmarks/ab_kernels2d.py --base /path/to/other/src [--n 500] [--rounds 5]
    python benchmarks/ab_kernels2d.py --base /path/to/other/src --backend numba-parallel --n 1000   # two cores

Each round times ``steps`` steps of this checkout's ``kernels_numba.advance`` (``--backend numba``, one core) and
of the other checkout's (imported in a subprocess, so that both packages can be called ``retrogressive``),
alternately, one process running at a time; the figure is the median over rounds of the ratio of CPU seconds
(base / this), robust on a loaded machine.  With ``--backend numba-parallel`` (all of Numba's threads) the ratio
is of wall seconds (CPU seconds would count every thread), so it needs the cores free.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from _bench2d import checkout_child

HERE = Path(__file__).resolve().parent

CHILD = r"""
import json, sys, time
sys.path.insert(0, {bench!r})
import _bench2d as B
n, steps, rounds = {n}, {steps}, {rounds}
problem, h, mx, my = B.flowing_state(B.PointFailureSetup(n))
timer = B.KernelTimer(problem, h, mx, my, {backend!r})
for line in sys.stdin:
    wall, info = timer.time(steps)
    print(json.dumps({{"wall": wall, "cpu": info["cpu_s"]}}), flush=True)
"""


def child(src: str, n: int, steps: int, rounds: int, backend: str = "numba") -> subprocess.Popen:
    code = CHILD.format(bench=str(HERE), n=n, steps=steps, rounds=rounds, backend=backend)
    return checkout_child(code, src, ready=False)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the src folder of the other checkout")
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--backend", choices=["numba", "numba-parallel"], default="numba",
                    help="the one-core kernel (CPU seconds; the default) or the parallel one (wall seconds)")
    args = ap.parse_args()
    this = str(HERE.parent / "src")
    procs = {name: child(src, args.n, args.steps, args.rounds, args.backend)
             for name, src in (("base", args.base), ("this", this))}
    clock = "cpu" if args.backend == "numba" else "wall"
    out = {k: [] for k in procs}
    for _ in range(args.rounds):
        for name, p in procs.items():
            p.stdin.write("go\n")
            p.stdin.flush()
            out[name].append(json.loads(p.stdout.readline()))
    for p in procs.values():
        p.stdin.close()
        p.wait()
    cells = args.n * args.n * args.steps
    ratios = sorted(b[clock] / t[clock] for b, t in zip(out["base"], out["this"]))
    unit = "CPU-second" if clock == "cpu" else "second (wall)"
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; load {os.getloadavg()[0]:.2f}; backend "
          f"{args.backend}, {args.n} x {args.n}, {args.steps} steps, {args.rounds} rounds")
    for name in procs:
        sec = sorted(r[clock] for r in out[name])[len(out[name]) // 2]
        print(f"{name}: median {cells / sec / 1e6:.1f} M cell-updates per {unit}")
    print(f"speed-up this / base ({clock} seconds, median of rounds): {ratios[len(ratios) // 2]:.3f}; per round "
          f"{', '.join(f'{r:.3f}' for r in ratios)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
