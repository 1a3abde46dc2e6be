"""Shared pieces of the 2-D benchmarks (issue 12): machine and load notes, argument parsing, the
point-initiated failure on an N × N grid, and timing a fixed number of steps through the kernels'
``advance`` (compilation excluded).

Throughput is counted as in the 1-D benchmarks: one cell-update is one cell advanced by one full
SSP-RK2 (Heun) step, so M cell-updates/s = cells × steps / stepping wall time / 10⁶.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _runner  # noqa: E402


def load_average() -> tuple[float, float, float] | None:
    return os.getloadavg() if hasattr(os, "getloadavg") else None


def uptime_line() -> str:
    """`uptime`'s line, or the load average from os.getloadavg() where there is no `uptime`."""
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        load = load_average()
        return "load average: " + (", ".join(f"{x:.2f}" for x in load) if load else "unknown")


def header(title: str, argv: list[str]) -> dict:
    """Print what, where and how loaded; return the same as a dict for the JSON output."""
    machine = _runner.machine_description()
    import numba

    meta = {
        "benchmark": title, "command": " ".join([Path(sys.executable).name, *argv]),
        "date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()), "uptime_at_start": uptime_line(),
        "numba_threads": numba.get_num_threads(), **machine,
    }
    print(f"# {title}")
    print(f"# command : {meta['command']}")
    print(f"# date    : {meta['date_utc']} UTC")
    print(f"# machine : {machine['cpu_model']}, {machine['usable_cpus']} usable of {machine['logical_cpus']} "
          f"logical CPUs; {machine['platform']}; Python {machine['python']}; numba threads {meta['numba_threads']}")
    print(f"# load    : {meta['uptime_at_start']}")
    meta["OMP_WAIT_POLICY"] = os.environ.get("OMP_WAIT_POLICY", "(unset)")
    meta["NUMBA_THREADING_LAYER"] = os.environ.get("NUMBA_THREADING_LAYER", "(unset: default)")
    print(f"# threads : NUMBA_THREADING_LAYER {meta['NUMBA_THREADING_LAYER']}, OMP_WAIT_POLICY {meta['OMP_WAIT_POLICY']}")
    cpus = machine["usable_cpus"] or 1
    load = load_average()
    if load and load[0] > 0.5 * cpus:
        print(f"# NOTE    : the 1-minute load ({load[0]:.2f}) is above half the {cpus} usable CPUs: other processes "
              "compete for the cores, so absolute times are pessimistic; ratios are more robust")
    return meta


def footer(meta: dict) -> None:
    meta["uptime_at_end"] = uptime_line()
    print(f"# load at the end: {meta['uptime_at_end']}")


def checkout_child(code: str, src: str, *, ready: bool = True) -> subprocess.Popen:
    """A Python process running ``code`` against the package in the folder ``src`` (first on PYTHONPATH), with
    pipes for its stdin and stdout (text): the A/B scripts start one per checkout and time them in turn.  With
    ``ready``, returns once the child has printed the line "ready"."""
    env = dict(os.environ, PYTHONPATH=src)
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                         env=env)
    if ready:
        line = p.stdout.readline().strip()
        if line != "ready":
            p.kill()
            raise RuntimeError(f"the child for {src} did not start: it printed {line!r}")
    return p


def paired_rounds(procs: dict, cases: list[str], rounds: int, *, discard: int = 0) -> dict:
    """Interleaved rounds over the children ``procs`` (name -> :func:`checkout_child`): each round sends every case's
    name to each child in turn and reads its one-line JSON answer; the first ``discard`` rounds are warm-ups and
    dropped.  Closes the children; returns {case: {name: [answer of each kept round]}}."""
    out = {c: {k: [] for k in procs} for c in cases}
    for round_ in range(rounds + discard):
        for c in cases:
            for name, p in procs.items():
                p.stdin.write(c + "\n")
                p.stdin.flush()
                answer = json.loads(p.stdout.readline())
                if round_ >= discard:
                    out[c][name].append(answer)
    for p in procs.values():
        p.stdin.close()
        p.wait()
    return out


def ab_session(start, base_src: str, cases: list[str], rounds: int, *, discard: int = 0) -> tuple[dict, str]:
    """Start the children of the other checkout (``base_src``) and of this one with ``start(src)``, one at a time
    (each compiles or loads its kernels), run :func:`paired_rounds`, and return its answers with a header line:
    the machine, the time, the load before and after, the rounds."""
    import platform

    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    load = os.getloadavg()[0]
    this_src = str(Path(__file__).resolve().parent.parent / "src")
    procs = {}
    for name, src in (("base", base_src), ("this", this_src)):
        procs[name] = start(src)
    out = paired_rounds(procs, cases, rounds, discard=discard)
    header = (f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, {started}, "
              f"load {load:.2f} before / {os.getloadavg()[0]:.2f} after, {rounds} rounds")
    return out, header


def same_results(base: list[dict], this: list[dict]) -> bool:
    """Whether every round of both checkouts gave one and the same ``digest`` (the results byte for byte)."""
    digests = {r["digest"] for r in base}
    return len(digests) == 1 and digests == {r["digest"] for r in this}


def paired_summary(answers: dict, clock: str) -> dict:
    """What the A/B scripts print of one case of :func:`ab_session`: the medians of wall and CPU seconds of each
    checkout, the per-round ratios base / this of ``clock`` ("wall" or "cpu") and those rounds' times, and whether
    the results are equal byte for byte (:func:`same_results`)."""
    base, this = answers["base"], answers["this"]
    median = {k: {q: statistics.median(r[q] for r in answers[k]) for q in ("wall", "cpu")} for k in answers}
    return {"base": base, "this": this, "median": median, "ratios": [b[clock] / t[clock] for b, t in zip(base, this)],
            "rounds": " ".join(f"{b[clock]:.3f}/{t[clock]:.3f}" for b, t in zip(base, this)),
            "same": same_results(base, this)}


def positive_int_list(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of integers") from None
    if not values or any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: every value must be an integer >= 1")
    return values


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"{value!r} must be a finite number >= 0")
    return value


def nonnegative_float_list(text: str) -> list[float]:
    return [nonnegative_float(part) for part in text.split(",") if part.strip()]


def check_writable(parser: argparse.ArgumentParser, path: Path | None, option: str) -> Path | None:
    """Refuse (exit 2) an output path whose folder does not exist or cannot be written, before any work."""
    if path is None:
        return None
    path = path.resolve()
    if path.is_dir():
        parser.error(f"{option} {path} is a folder; give a file name")
    if not path.parent.is_dir():
        parser.error(f"{option} {path}: the folder {path.parent} does not exist")
    try:  # the only sure test (os.access says yes to root everywhere): make and remove a file there
        tempfile.TemporaryFile(dir=path.parent).close()
    except OSError as exc:
        parser.error(f"{option} {path}: cannot write in the folder {path.parent} ({exc.strerror})")
    return path


def run_main(main) -> int:
    """``main()``, with Ctrl-C ending the benchmark with a one-line note and exit status 130, and the package's
    own errors (bad input, not enough memory) with ``error: ...`` and exit status 2, no traceback."""
    from retrogressive.errors import RetrogressiveError

    try:
        return main()
    except RetrogressiveError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted (Ctrl-C): nothing more is measured; no JSON is written", file=sys.stderr)
        return 130


def write_json(path: Path | None, data: dict) -> None:
    if path is None:
        return
    from retrogressive.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=float) + "\n")
    print(f"# wrote {path}")


def median(values):
    return statistics.median(values)


# --------------------------------------------------------------------------- the 2-D point failure
@dataclass(frozen=True)
class PointFailureSetup:
    """The default point-initiated failure (glass_ballotini_2019, ζ = 27.5°, h0 = 1 mm, hole r = 2 mm) on a
    square plane of side ``side`` (m) with ``n`` × ``n`` square cells; the hole sits on the centreline at
    2/3 of the length, as in the default :class:`retrogressive.cases2d.PointFailureCase`."""

    n: int
    side: float = 0.06

    def case(self):
        from retrogressive.cases2d import PointFailureCase
        from retrogressive.solver2d import Perturbation2D

        return PointFailureCase(length=self.side, width=self.side, cells_x=self.n, cells_y=self.n,
                                perturbation=Perturbation2D(kind="point", x=2 * self.side / 3, radius=2e-3))


class KernelTimer:
    """Times ``steps`` steps of a backend's ``advance`` from a fixed state, every repeat from the same state."""

    def __init__(self, problem, h, mx, my, backend: str, *, skip_quiet_cells: bool = True, limiter: str = "minmod"):
        from retrogressive.solver2d import default_options_2d, warm_up_2d
        from retrogressive.solver2d.kernels_numba import work_arrays
        from retrogressive.solver2d.stepper import pack_params_2d

        if backend == "numba":
            from retrogressive.solver2d import kernels_numba as module
        elif backend == "numba-parallel":
            from retrogressive.solver2d import kernels_numba_parallel as module
        else:
            raise ValueError(f"backend {backend!r}: the kernel timer knows numba and numba-parallel")
        warm_up_2d(parallel=backend == "numba-parallel")
        self.module = module
        self.backend = backend
        self.problem = problem
        self.state = (h.copy(), mx.copy(), my.copy())
        self.params = pack_params_2d(problem, default_options_2d(backend=backend, limiter=limiter),
                                     skip_quiet_cells=skip_quiet_cells)
        self.work = work_arrays(problem.grid.shape, parallel=backend == "numba-parallel")
        self.codes = problem.boundary_codes
        self.inflow = problem.inflow_table
        self.time(1)  # first touch of the work arrays

    def time(self, steps: int) -> tuple[float, dict]:
        """Wall time (s) of exactly ``steps`` steps, and what the state looked like."""
        h, mx, my = (a.copy() for a in self.state)
        moved = (mx != 0) | (my != 0)
        out = np.zeros(4)
        cpu_started = time.process_time()
        started = time.perf_counter()
        t, done, code = self.module.advance(h, mx, my, moved, *self.work, out, 0.0, 1e9, steps, self.params,
                                            self.codes, self.inflow)
        wall = time.perf_counter() - started
        cpu = time.process_time() - cpu_started
        if code == 2 or done != steps:
            raise RuntimeError(f"{self.backend}: advance stopped after {done} of {steps} steps (code {code})")
        moving = float(np.mean((mx != 0) | (my != 0)))
        return wall, {"simulated_time_s": float(t), "moving_fraction": moving, "moved_fraction": float(np.mean(moved)),
                      "cpu_s": cpu}


def flowing_state(setup: PointFailureSetup, h_factor: float = 1.2):
    """The same plane covered by a layer thicker than h_start (``h_factor`` × h_start) flowing downslope at its
    steady uniform speed, μ_dyn(h, Fr) = tan ζ of (3.6): every cell moves, so no cell is quiet (the worst case
    of the quiet-cell skip).  Returns (problem, h, mx, my)."""
    import math

    problem = setup.case().problem
    law = problem.friction
    h0 = h_factor * float(law.h_start(problem.zeta))
    t, mu1, mu2 = math.tan(problem.zeta), math.tan(law.zeta1), math.tan(law.zeta2)
    froude = h0 * law.beta * (t - mu1) / (law.L * (mu2 - t))
    u0 = froude * math.sqrt(problem.g * math.cos(problem.zeta) * h0)
    h = np.full(problem.grid.shape, h0)
    return problem, h, h * u0, np.zeros_like(h)


def spread_state(setup: PointFailureSetup, t_spread: float, backend: str = "numba"):
    """The initial state of the point failure, advanced (untimed) to ``t_spread`` (s) so that the failure has
    spread; returns (problem, h, mx, my)."""
    from retrogressive.solver2d import default_options_2d, simulate2d

    case = setup.case()
    h, u, v = case.initial_state()
    problem = case.problem
    if t_spread > 0:
        r = simulate2d(problem, h_init=h, u_init=u, v_init=v, t_end=t_spread,
                       options=default_options_2d(backend=backend))
        h, u, v = r.h, r.u, r.v
    return problem, h, h * u, h * v
