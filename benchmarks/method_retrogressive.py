"""Run our Kurganov–Tadmor solver on PyClaw's dam break at N cells once, timed; print a JSON record.

The problem is the one of ``method_pyclaw.py`` (x in [-5, 5], g = 1, h = 3 for x <= 0 and 1
for x > 0, at rest, zero-gradient boundaries, t_final = 2), posed for
:func:`retrogressive.solver.simulate` as a horizontal bed (ζ = 0) with no friction and
``Boundary.OUTFLOW`` (zero-gradient extrapolation of h and hū) at both ends.  The numerics are
the package defaults: KT central flux, minmod-limited MUSCL, SSP-RK2, CFL 0.25.

``--backend numba`` runs the compiled kernels, ``--backend numpy`` their plain-numpy twin and
``--backend numba-parallel`` the multi-threaded (``prange``) kernels, which use every core Numba
is allowed (``NUMBA_NUM_THREADS``).

Timing: ``SimulationResult.wall_time`` — the seconds spent inside the stepping kernels,
excluding Numba compilation — of a fresh ``simulate`` call, after a warm-up ``simulate`` of
the same problem (same N, to 2 % of t_final) in this process.  ``steps`` counts full
SSP-RK2 steps (two flux evaluations each).
"""

from __future__ import annotations

import sys

import numpy as np

import _runner as R


def solver_source_digest() -> str:
    """SHA-256 over the solver package's sources, to tell runs of different solver versions apart."""
    import hashlib
    from pathlib import Path

    import retrogressive.solver as solver

    digest = hashlib.sha256()
    for path in sorted(Path(solver.__file__).parent.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def run(cells: int, t_final: float, backend: str, *, warmup: bool = True) -> dict:
    from pathlib import Path

    import numba

    import retrogressive
    from retrogressive.friction import NoFriction
    from retrogressive.solver import Boundary, Grid, Problem, SolverOptions, simulate

    grid = Grid(x_min=R.X_MIN, x_max=R.X_MAX, cells=cells)
    problem = Problem(grid=grid, zeta=0.0, g=R.GRAVITY, friction=NoFriction(),
                      left=Boundary.OUTFLOW, right=Boundary.OUTFLOW)
    options = SolverOptions.paper(backend=backend)  # the labels in _runner.METHODS describe this
    h0 = R.initial_depth(grid.centres)
    u0 = np.zeros(cells)

    warmup_time = None
    if warmup:
        with R.Stopwatch() as sw:
            simulate(problem, h_init=h0, u_init=u0, t_end=R.WARMUP_FRACTION * t_final, options=options)
        warmup_time = sw.seconds

    result = simulate(problem, h_init=h0, u_init=u0, t_end=t_final, options=options)
    return R.make_record(
        method=backend, cells=cells, t_final=t_final, t_reached=float(result.t), wall_time=float(result.wall_time),
        steps=int(result.steps), h=result.h, hu=result.h * result.u, warmup_time=warmup_time,
        details={
            "retrogressive_version": retrogressive.__version__,
            "retrogressive_path": str(Path(retrogressive.__file__).parent),
            "numpy_version": np.__version__,
            "numba_version": numba.__version__,
            "backend": backend, "numba_threads": numba.config.NUMBA_NUM_THREADS if backend == "numba-parallel" else 1, "scheme": "Kurganov-Tadmor, MUSCL minmod, SSP-RK2",
            "cfl": options.cfl, "limiter_theta": options.limiter_theta,
            "dry_thickness": options.dry_thickness,
            "mass_balance_error": float(result.mass_balance_error),
            "solver_source_sha256": solver_source_digest(),
        },
    )


def main() -> None:
    args = R.method_arguments(
        __doc__.splitlines()[0],
        [(("--backend",), dict(choices=("numba", "numba-parallel", "numpy"), required=True, help="solver backend"))],
    )
    R.emit(run(args.cells, args.t_final, args.backend, warmup=not args.no_warmup))


if __name__ == "__main__":
    sys.exit(main())
