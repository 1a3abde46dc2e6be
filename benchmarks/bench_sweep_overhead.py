"""Per-task overhead of the sweep engine on Dask (target: under 5 % of a 1-second task).

    python benchmarks/bench_sweep_overhead.py [--tasks 200] [--long-tasks 12] [--json PATH]

Runs through :func:`retrogressive.sweep.execute` — the engine of ``retrogressive sweep``, with a
record written atomically per result as the store does — on a warm single-worker LocalCluster:

1. ``--tasks`` tasks that do nothing: wall time / tasks is the whole per-task cost of the
   scheduler, the transfer of arguments and result, and the record write;
2. ``--long-tasks`` tasks that each sleep 1 s: (wall − tasks × 1 s) / tasks, as a fraction of 1 s.

Sleeping tasks measure the engine, not the CPU: other load on the machine slows a computing task
but not a sleeping one (it can still delay the scheduler, so the load average is printed).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import tempfile
import time
from pathlib import Path


def noop(n: int) -> dict:
    return {"i": n, "j": 0, "value": float(n)}


def sleep_one_second(n: int) -> dict:
    time.sleep(1.0)
    return {"i": n, "j": 0, "value": float(n)}


def timed(fn, tasks: int, address: str, folder: Path) -> float:
    from retrogressive.io.atomic import atomic_path
    from retrogressive.sweep import execute

    def store(record: dict) -> None:
        with atomic_path(folder / f"a{record['i']:03d}.json") as tmp:
            tmp.write_text(json.dumps(record))

    start = time.perf_counter()
    execute(fn, [(n,) for n in range(tasks)], scheduler=address, on_result=store, progress=False)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--long-tasks", type=int, default=12)
    parser.add_argument("--json", metavar="PATH", help="also write the results to this JSON file")
    args = parser.parse_args()

    from distributed import Client, LocalCluster

    load_before = os.getloadavg()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client, \
            tempfile.TemporaryDirectory() as tmp:
        client.wait_for_workers(1)
        timed(noop, 10, cluster.scheduler_address, Path(tmp))  # warm-up
        short = timed(noop, args.tasks, cluster.scheduler_address, Path(tmp))
        long = timed(sleep_one_second, args.long_tasks, cluster.scheduler_address, Path(tmp))
    load_after = os.getloadavg()
    per_task = short / args.tasks
    long_overhead = (long - args.long_tasks * 1.0) / args.long_tasks
    print(f"no-op tasks: {args.tasks} in {short:.2f} s -> {per_task * 1e3:.1f} ms per task "
          f"= {per_task:.2%} of a 1-second task")
    print(f"1-second tasks: {args.long_tasks} in {long:.2f} s -> overhead {long_overhead * 1e3:.1f} ms per task "
          f"= {long_overhead:.2%} of the task (target < 5 %)")
    print("(each call of execute() opens a client to the warm cluster and submits the batch; that connection is "
          "part of these figures)")
    print(f"load average (1, 5, 15 min) before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}; "
          f"after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}; cores: {os.cpu_count()}")
    if args.json:
        Path(args.json).write_text(json.dumps({
            "noop_tasks": args.tasks, "noop_wall_s": short, "per_task_overhead_s": per_task,
            "long_tasks": args.long_tasks, "long_wall_s": long, "long_task_overhead_fraction": long_overhead,
            "load_before": load_before, "load_after": load_after}, indent=2))


if __name__ == "__main__":
    main()
