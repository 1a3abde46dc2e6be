"""A/B of two checkouts on whole viscous 2-D runs: the stepping time of ``simulate2d --viscous`` and whether the
two give the same result bit for bit.

    python benchmarks/ab_viscous2d.py --base /path/to/other/src [--rounds 5] [--cases point,channel,source]
    python benchmarks/ab_viscous2d.py --base /path/to/other/src --t-end 0.1 --backend numpy   # the numpy twin

* **point**: the default run of ``retrogressive simulate2d --viscous`` (:func:`retrogressive.cases2d.run_point_case`
  of the default :class:`~retrogressive.cases2d.PointFailureCase` with ``viscous=True``: 240 × 120 cells, to
  ``--t-end``, default 0.35 s; no output file);
* **channel**: the levee channel of ``bench_step_rule.py`` (a strip |y| < 5 mm of 1.2 h_start flowing at its steady
  speed between static 1 mm levees, to 0.1 s), viscous;
* **source**: the levee source of ``bench_step_rule.py`` (``studies/channel_source_runs.py`` at 28°, 0.02 cm³/s
  through a 4 mm gate, Δx = 0.5 mm, an inflow side), viscous, to 0.8 s.

Each round runs every case once in this checkout and once in the other (each in a process of its own that stays
up, so that both packages can be called ``retrogressive``), alternately, one process running at a time, after one
untimed round (the first run of a case in a process pays for imports and first calls).  Printed
per case: the medians over rounds of the CPU time of the whole run and of the stepping wall time
(``SimulationResult2D.wall_time``, compilation excluded), the median of the per-round CPU ratios (base / this),
the steps, and whether the two results (t, steps, h, u, v, moved, outflow) are equal byte for byte.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

from _bench2d import ab_session, checkout_child, paired_summary

HERE = Path(__file__).resolve().parent

CHILD = r"""
import hashlib, json, sys, time
import numpy as np
sys.path.insert(0, {here!r})

BACKEND, T_END = {backend!r}, {t_end!r}

def options(**extra):
    from retrogressive.solver2d import default_options_2d
    return default_options_2d(backend=BACKEND, viscous=True, **extra)

def point():
    from retrogressive.cases2d import PointFailureCase, run_point_case
    return run_point_case(PointFailureCase(t_end=T_END, options=options())).result

def channel():
    from retrogressive.solver2d import simulate2d
    from bench_step_rule import channel_case
    problem, h, u, v, t_end = channel_case(0.1)
    return simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_end, options=options())

def source():
    from retrogressive.solver2d import simulate2d
    from bench_step_rule import source_case
    problem, h, u, v, t_end, _ = source_case(0.8)
    return simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_end, options=options())

CASES = {{"point": point, "channel": channel, "source": source}}
from retrogressive.solver2d import warm_up_2d
warm_up_2d()
print("ready", flush=True)
for line in sys.stdin:
    name = line.strip()
    cpu = time.process_time()
    r = CASES[name]()
    cpu = time.process_time() - cpu
    digest = hashlib.sha256()
    for a in (np.float64(r.t), np.int64(r.steps), r.h, r.u, r.v, r.moved, np.array(r.mass_out)):
        digest.update(np.ascontiguousarray(a).tobytes())
    print(json.dumps({{"wall": r.wall_time, "cpu": cpu, "steps": r.steps, "digest": digest.hexdigest()}}), flush=True)
"""


def child(src: str, backend: str, t_end: float) -> subprocess.Popen:
    return checkout_child(CHILD.format(backend=backend, here=str(HERE), t_end=t_end), src)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the src folder of the other checkout")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--cases", default="point,channel,source")
    ap.add_argument("--t-end", type=float, default=0.35, help="simulated time of the point case (s) [0.35]")
    ap.add_argument("--backend", choices=["numba", "numpy"], default="numba",
                    help="the compiled operator (the default) or its numpy twin")
    args = ap.parse_args()
    cases = [c for c in args.cases.split(",") if c]
    out, header = ab_session(lambda src: child(src, args.backend, args.t_end), args.base, cases, args.rounds,
                             discard=1)
    print(f"{header}, {args.backend}, point to {args.t_end} s")
    for c in cases:
        p = paired_summary(out[c], "cpu")
        med, ratios = p["median"], p["ratios"]
        print(f"{c}: whole-run CPU {med['base']['cpu']:.3f} s (base) / {med['this']['cpu']:.3f} s (this), paired "
              f"ratio {statistics.median(ratios):.2f}x (per round {min(ratios):.2f}-{max(ratios):.2f}); stepping "
              f"wall {med['base']['wall']:.3f} / {med['this']['wall']:.3f} s; steps {p['this'][0]['steps']} "
              f"(base {p['base'][0]['steps']}); results equal byte for byte: {p['same']}")
        print("  per round CPU (base, this):", p["rounds"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
