"""Speed-up of a sweep with 2 Dask workers against 1 (target: at least 1.8x).

    python benchmarks/bench_sweep_speedup.py [--angles 25:29:6] [--h0 0.6mm:1.4mm:6] [--cells 2000] [--json PATH]

For each worker count a fresh LocalCluster of that many single-threaded worker processes is
started and warmed (every worker imports the package and loads the compiled kernels), then the
same sweep is timed from the first submit to the last stored record, through the real engine and
store (``run_sweep`` with the cluster's address).  The cluster start is timed separately.  The
points are the fig. 7 case (0.6 s simulated) on the grid given, 2000 cells by default.

On a shared machine the result depends on what else runs: the script prints the load average
before and after, and the runs' own stepping time summed over the points for each worker count;
if a run is slower with 2 workers than with 1, the cores were not free and the script says so.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path


def _warm() -> float:
    """Run one tiny case in this worker (imports, kernel cache); returns the seconds it took."""
    start = time.perf_counter()
    from retrogressive.cases import FailureCase, run_case

    run_case(FailureCase(cells=100, t_end=0.01))
    return time.perf_counter() - start


def timed_sweep(spec, workers: int) -> dict:
    from distributed import Client, LocalCluster

    from retrogressive.sweep import run_sweep

    start = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.wait_for_workers(workers)
        started = time.perf_counter() - start
        client.run(_warm)
        with tempfile.TemporaryDirectory() as tmp:
            run = run_sweep(spec, Path(tmp) / "bench.points", scheduler=cluster.scheduler_address, progress=False)
            wall = run.wall_time
            from retrogressive.sweep import assemble_store

            cpu = float(assemble_store(run.store)["wall_time"].sum())
    return {"workers": workers, "cluster_start_s": started, "sweep_wall_s": wall, "points": spec.size,
            "sum_of_run_wall_times_s": cpu}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--angles", default="25:29:6")
    parser.add_argument("--h0", default="0.6mm:1.4mm:6")
    parser.add_argument("--cells", type=int, default=2000)
    parser.add_argument("--json", metavar="PATH", help="also write the results to this JSON file")
    args = parser.parse_args()

    from retrogressive.cases import FailureCase
    from retrogressive.sweep import SweepSpec, parse_angle_range, parse_thickness_range

    spec = SweepSpec(angles=parse_angle_range(args.angles), h0s=parse_thickness_range(args.h0),
                     case=replace(FailureCase(), cells=args.cells))
    load_before = os.getloadavg()
    one = timed_sweep(spec, 1)
    two = timed_sweep(spec, 2)
    load_after = os.getloadavg()
    speedup = one["sweep_wall_s"] / two["sweep_wall_s"]
    print(f"sweep of {spec.size} points ({args.angles} deg x {args.h0}, {args.cells} cells, 0.6 s simulated each)")
    print(f"{'workers':>8} {'cluster start (s)':>18} {'sweep wall (s)':>15} {'per point (s)':>14} {'sum of runs (s)':>16}")
    for r in (one, two):
        print(f"{r['workers']:>8} {r['cluster_start_s']:>18.2f} {r['sweep_wall_s']:>15.2f} "
              f"{r['sweep_wall_s'] / r['points']:>14.3f} {r['sum_of_run_wall_times_s']:>16.2f}")
    print(f"speed-up 2 workers vs 1: {speedup:.2f}x (target >= 1.8x)")
    slowdown = two["sum_of_run_wall_times_s"] / one["sum_of_run_wall_times_s"]
    for r in (one, two):
        busy = r["sum_of_run_wall_times_s"] / r["workers"] / r["sweep_wall_s"]
        print(f"{r['workers']} worker(s): the runs' own stepping fills {busy:.0%} of the sweep's wall time per worker")
    print(f"one run's stepping took {slowdown:.2f}x as long with 2 workers as with 1 "
          f"(1.00 on two free cores)")
    if slowdown > 1.1:
        print("WARNING: the runs slowed down when two ran at once, so the two cores were not free (other load); "
              "the speed-up above measures the machine, not the engine. Rerun on a quiet machine.")
    print(f"load average (1, 5, 15 min) before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}; "
          f"after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}; cores: {os.cpu_count()}")
    if args.json:
        Path(args.json).write_text(json.dumps({"one_worker": one, "two_workers": two, "speedup": speedup,
                                               "load_before": load_before, "load_after": load_after}, indent=2))


if __name__ == "__main__":
    main()
