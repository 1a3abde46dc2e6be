"""Start-up cost of the command line: ``--help``, ``wave``, ``bounds``, and the overhead of ``simulate`` and
``simulate2d`` beyond their stepping time (issue 20's "Fast start").

Each command runs as a fresh process, warm (once before timing, so that the Numba cache, Python's
bytecode cache and the operating system's file cache are filled), ``--repeats`` times; the script prints the median and
the minimum of the wall time and of the CPU time (user + system) of each, with the machine, its
load and the date.  For the simulations it also prints the stepping time they report (``wall_time``
in ``--json``) and the overhead, total minus stepping.

CPU time is the better figure on a loaded machine: it counts only what the process itself ran.
The runs stopped after 1 ms of simulated time step for a few milliseconds, so their CPU time is
the overhead itself.
The targets: ``--help`` and ``wave`` at most 0.3 s; the simulations' overhead at most 1 s.
The last two rows run none of the package: a bare ``python -c pass`` and ``python -c "import numba"``, the
floors the commands build on and a gauge of the machine's speed at the time (compare rows across runs only
with them).

    python benchmarks/bench_startup.py [--repeats 7] [--json FILE]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = {
    "--help": ["--help"],
    "wave": ["wave", "--angle", "27.5", "--h0", "1mm"],
    "bounds": ["bounds", "--angle", "26.5"],
    "simulate": ["simulate", "--out", "{tmp}/s.nc", "--force", "--json"],
    "simulate2d": ["simulate2d", "--out", "{tmp}/s2.nc", "--force", "--json"],
    # The same runs stopped after 1 ms: their CPU time is the overhead alone, whatever the load.
    "simulate 1ms": ["simulate", "--t-end", "0.001", "--out", "{tmp}/s3.nc", "--force", "--json"],
    "simulate2d 1ms": ["simulate2d", "--t-end", "0.001", "--out", "{tmp}/s4.nc", "--force", "--json"],
}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


REFERENCES = {
    # Processes that run none of our code: the floors we build on, and a gauge of the machine's speed, which on a
    # shared virtual machine drifts (by up to 40 % within an hour, seen here) and moves every row with it.
    "python": [sys.executable, "-c", "pass"],
    "import numba": [sys.executable, "-c", "import numba"],
}


def run_once(args: list[str], command: list[str] | None = None, *, warm_up: bool = False) -> tuple[float, float, dict | None]:
    """Wall time, CPU time (user + system) and the parsed --json output of one process: ``retrogressive ARGS``,
    or ``command`` as given.  ``warm_up``: let this run write Python's bytecode cache even where
    ``PYTHONDONTWRITEBYTECODE`` is set, as ``pip install`` does; otherwise every timed run would compile the
    sources edited since (0.1 s for 17 modules, measured on a working checkout)."""
    exe = Path(sys.executable).with_name("retrogressive")  # this interpreter's console script, not PATH's
    if command is None:
        command = [str(exe), *args] if exe.exists() else [sys.executable, "-m", "retrogressive", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    env = {k: v for k, v in os.environ.items() if not (warm_up and k == "PYTHONDONTWRITEBYTECODE")}
    proc = subprocess.run(command, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    data = json.loads(proc.stdout) if "--json" in args else None
    return wall, cpu, data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    opts = parser.parse_args()
    load = os.getloadavg()
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores; load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
          f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; Python {platform.python_version()}")
    print(f"{'command':12s} {'wall median':>12s} {'wall min':>9s} {'cpu median':>11s} {'cpu min':>8s} "
          f"{'stepping':>9s} {'overhead (wall)':>16s}")
    figures = {}
    with tempfile.TemporaryDirectory() as tmp:
        runs = [(name, [a.format(tmp=tmp) for a in template], None) for name, template in COMMANDS.items()]
        runs += [(name, command[1:], command) for name, command in REFERENCES.items()]
        for name, args, command in runs:
            run_once(args, command, warm_up=True)  # warm: Numba cache, bytecode cache, file cache
            walls, cpus, steps = [], [], []
            for _ in range(opts.repeats):
                wall, cpu, data = run_once(args, command)
                walls.append(wall)
                cpus.append(cpu)
                if data is not None:
                    steps.append(float(data["wall_time"]))
            row = {"wall_median_s": statistics.median(walls), "wall_min_s": min(walls),
                   "cpu_median_s": statistics.median(cpus), "cpu_min_s": min(cpus)}
            line = (f"{name:12s} {row['wall_median_s']:11.3f}s {row['wall_min_s']:8.3f}s "
                    f"{row['cpu_median_s']:10.3f}s {row['cpu_min_s']:7.3f}s")
            if steps:
                overheads = [w - s for w, s in zip(walls, steps)]
                row.update(stepping_median_s=statistics.median(steps), overhead_wall_median_s=statistics.median(overheads))
                line += f" {row['stepping_median_s']:8.3f}s {row['overhead_wall_median_s']:15.3f}s"
            print(line, flush=True)
            figures[name] = row
    if opts.json is not None:
        opts.json.write_text(json.dumps({"machine": cpu_model(), "load": load, "figures": figures}, indent=2))


if __name__ == "__main__":
    main()
