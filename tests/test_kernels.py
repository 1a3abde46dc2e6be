"""The compiled kernels agree with their plain-numpy twins to 1e-12."""

import math
import os
from dataclasses import replace

import numpy as np
import pytest

from retrogressive.friction import CoulombFriction, NoFriction, glass_ballotini_2019, pouliquen_forterre_2002
from retrogressive.solver import Boundary, Grid, InflowState, Problem, SolverOptions, initial_layer, simulate


# Every scheme and reconstruction offered, at both ends of the θ range.
CONFIGS = {
    "paper": SolverOptions.paper(),
    "kt-primitive-theta2": SolverOptions(scheme="kt", reconstruction="primitive", limiter_theta=2.0, cfl=0.5),
    "cu-primitive-theta1": SolverOptions(scheme="central-upwind", reconstruction="primitive", limiter_theta=1.0),
    "cu-primitive-theta1.5": SolverOptions(scheme="central-upwind", reconstruction="primitive", limiter_theta=1.5),
    "cu-conservative": SolverOptions(scheme="central-upwind", reconstruction="conservative", limiter_theta=1.0),
    "default": SolverOptions(),
}


def _both(problem, h, u, t_end, options=SolverOptions()):
    a = simulate(problem, h_init=h, u_init=u, t_end=t_end, options=replace(options, backend="numba"))
    b = simulate(problem, h_init=h, u_init=u, t_end=t_end, options=replace(options, backend="numpy"))
    return a, b


CASES = {
    "hysteretic-kappa1": dict(friction=glass_ballotini_2019(), zeta=27.5),
    "hysteretic-kappa1e-3": dict(friction=pouliquen_forterre_2002(), zeta=27.5),
    "hysteretic-kappa0.1": dict(friction=glass_ballotini_2019().replace(kappa=0.1), zeta=27.5),
    "coulomb": dict(friction=CoulombFriction.from_degrees(20.0), zeta=27.5),
    "none": dict(friction=NoFriction(), zeta=10.0),
}


@pytest.mark.parametrize("config", ["paper", "kt-primitive-theta2", "cu-primitive-theta1.5", "default"])
@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("right", [Boundary.OUTFLOW, Boundary.CLOSED])
def test_twin_agreement_failure_case(name, right, config):
    spec = CASES[name]
    grid = Grid(x_min=0.0, x_max=0.04, cells=160)
    problem = Problem(grid=grid, zeta=math.radians(spec["zeta"]), friction=spec["friction"], right=right)
    h, u = initial_layer(grid, h0=1e-3, layer_end=0.025)
    a, b = _both(problem, h, u, 0.05, CONFIGS[config])
    assert a.steps == b.steps > 20
    scale = np.abs(a.h).max()
    assert np.abs(a.h - b.h).max() <= 1e-12 * scale
    assert np.abs(a.u - b.u).max() <= 1e-12 * max(np.abs(a.u).max(), 1e-3)
    assert np.any(a.u != 0)


@pytest.mark.parametrize("config", list(CONFIGS))
def test_twin_agreement_periodic_and_inflow(config):
    grid = Grid(x_min=0.0, x_max=1.0, cells=100)
    x = grid.centres
    h = 1.0 + 0.2 * np.sin(2 * np.pi * x)
    u = 0.3 * np.cos(2 * np.pi * x)
    periodic = Problem(grid=grid, zeta=0.0, friction=NoFriction(), left=Boundary.PERIODIC, right=Boundary.PERIODIC)
    a, b = _both(periodic, h, u, 0.2, CONFIGS[config])
    assert np.abs(a.h - b.h).max() <= 1e-12 and np.abs(a.u - b.u).max() <= 1e-12
    inflow = Problem(grid=grid, zeta=math.radians(30.0), friction=CoulombFriction.from_degrees(25.0),
                     left=Boundary.INFLOW, inflow_left=InflowState(h=0.05, u=1.0))
    a, b = _both(inflow, np.zeros(100), np.zeros(100), 0.3, CONFIGS[config])
    assert a.h.max() > 0
    assert np.abs(a.h - b.h).max() <= 1e-12 * a.h.max() and np.abs(a.u - b.u).max() <= 1e-12 * np.abs(a.u).max()


@pytest.mark.parametrize("config", ["paper", "kt-primitive-theta2", "cu-primitive-theta1.5"])
@pytest.mark.parametrize("kappa", [1.0, 0.01])
@pytest.mark.parametrize("left,right", [(Boundary.CLOSED, Boundary.OUTFLOW), (Boundary.PERIODIC, Boundary.PERIODIC)])
def test_parallel_kernel_matches_numpy_twin(left, right, kappa, config):
    grid = Grid(x_min=0.0, x_max=0.04, cells=300)
    law = glass_ballotini_2019().replace(kappa=kappa)
    problem = Problem(grid=grid, zeta=math.radians(27.5), friction=law, left=left, right=right)
    if left is Boundary.PERIODIC:
        x = grid.centres
        h, u = 1e-3 * (1.0 + 0.3 * np.sin(2 * np.pi * x / 0.04)), np.zeros(300)
    else:
        h, u = initial_layer(grid, h0=1e-3, layer_end=0.025)
    options = CONFIGS[config]
    a = simulate(problem, h_init=h, u_init=u, t_end=0.05, options=replace(options, backend="numba-parallel"))
    b = simulate(problem, h_init=h, u_init=u, t_end=0.05, options=replace(options, backend="numpy"))
    assert a.steps == b.steps > 20
    assert np.abs(a.h - b.h).max() <= 1e-12 * np.abs(a.h).max()
    assert np.abs(a.u - b.u).max() <= 1e-12 * max(np.abs(a.u).max(), 1e-3)


def test_every_cached_kernel_of_the_package_is_keyed_on_all_kernel_sources():
    """Numba keys a cached function on its own file only; the package's kernels take a locator whose key also
    covers every kernel sub-package (retrogressive.numba_cache.key_on_kernel_sources), and nothing else does."""
    from retrogressive import numba_cache
    from retrogressive.exact import radial, speed_map
    from retrogressive.solver import cell_physics
    from retrogressive.solver import kernels_numba as k1
    from retrogressive.solver import kernels_numba_parallel as p1
    from retrogressive.solver2d import kernels_numba as k2
    from retrogressive.solver2d import kernels_numba_parallel as p2

    kernels = [k1.advance, p1.advance, k2.advance, p2.advance, k2.x_sweep_row, cell_physics.face_flux,
               speed_map._wave_speed_grid, speed_map._critical_froude_nb]
    kernels += [getattr(radial, name) for name in dir(radial) if hasattr(getattr(radial, name), "_cache")]
    for kernel in kernels:
        locator = kernel._cache._impl._locator
        assert getattr(locator, "keyed_on_kernel_sources", False), f"{kernel.py_func.__qualname__}: {locator!r}"
        assert locator.get_source_stamp()[1] == numba_cache.kernel_sources_digest()
    assert numba_cache._in_kernel_sources(numba_cache._PACKAGE / "friction" / "compiled.py")
    assert not numba_cache._in_kernel_sources(numba_cache._PACKAGE / "cli" / "app.py")
    assert not numba_cache._in_kernel_sources(numba_cache._PACKAGE / "numba_cache.py")


_STALE_PROBE = """
import sys
from pathlib import Path
from retrogressive import numba_cache
numba_cache._PACKAGE = Path(sys.argv[1])  # a stand-in package: solver/a.py inlines solver/b.py
numba_cache.kernel_sources_digest.cache_clear()
numba_cache._package_resolved.cache_clear()
if sys.argv[2] == "keyed":
    numba_cache.key_on_kernel_sources()
sys.path.insert(0, sys.argv[1])
from solver.a import caller
print(caller())
"""


@pytest.mark.parametrize("keyed", [True, False])
def test_an_edit_of_an_inlined_file_alone_recompiles_the_kernels_that_inline_it(tmp_path, keyed):
    """The trap itself, end to end: edit only the file a cached kernel inlines from, and a new process must see the
    edit.  With Numba's own keys (``keyed`` False) it loads the stale machine code: the control run shows that the
    probe can tell the two apart."""
    import subprocess
    import sys

    solver = tmp_path / "pkg" / "solver"
    solver.mkdir(parents=True)
    (solver / "__init__.py").write_text("")
    (solver / "a.py").write_text("import numba\nfrom .b import value\n\n\n@numba.njit(cache=True)\n"
                                 "def caller():\n    return value()\n")
    (solver / "b.py").write_text("import numba\n\n\n@numba.njit(inline='always')\ndef value():\n    return 1\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONDONTWRITEBYTECODE": "1"}

    def probe() -> str:
        run = subprocess.run([sys.executable, "-c", _STALE_PROBE, str(tmp_path / "pkg"), "keyed" if keyed else "plain"],
                             capture_output=True, text=True, env=env, timeout=300)
        assert run.returncode == 0, run.stderr[-2000:]
        return run.stdout.strip()

    assert probe() == "1"
    assert probe() == "1"  # from the cache
    (solver / "b.py").write_text("import numba\n\n\n@numba.njit(inline='always')\ndef value():\n    return 2\n")
    assert probe() == ("2" if keyed else "1")


@pytest.mark.parametrize("scheme", [0, 1])
@pytest.mark.parametrize("recon", [0, 1])
@pytest.mark.parametrize("theta", [1.0, 1.5, 2.0])
def test_vectorised_pass_a_is_bit_for_bit_the_scalar_loop(scheme, recon, theta):
    """kernels_numba.interface_fluxes (vectorised loops on a wet grid, the scalar loop on a grid with a
    thin cell) gives exactly the fluxes and speed of the one scalar loop: wet grids (thick, and just
    above eps), and grids with thin (<= eps), exactly-eps and dry cells."""
    from retrogressive.solver import kernels_numba as kn

    rng = np.random.default_rng(10 + 7 * scheme + 3 * recon)
    eps = 1e-9
    n = 400
    for layout in ("wet", "just-above-eps", "mixed", "dry-front"):
        if layout == "wet":
            h = rng.uniform(1e-4, 5e-3, n + 4)
        elif layout == "just-above-eps":
            h = np.nextafter(eps, 1.0) + rng.choice([0.0, 1e-24, 1e-18, 1e-9], size=n + 4) * rng.random(n + 4)
        elif layout == "mixed":
            h = rng.choice([0.0, 1e-12, 5e-10, eps, 2e-9, 1e-6, 1e-3, 4e-3], size=n + 4)
        else:
            h = np.where(np.arange(n + 4) < n // 2, 5e-3, 0.0) + rng.uniform(0, 1e-10, n + 4) * (rng.random(n + 4) < 0.3)
        m = h * rng.normal(0.0, 0.3, n + 4) + (rng.random(n + 4) < 0.05) * rng.normal(0.0, 1e-12, n + 4)
        fast = (np.zeros(n + 1), np.zeros(n + 1))
        slow = (np.zeros(n + 1), np.zeros(n + 1))
        amax_fast = kn.interface_fluxes(h, m, np.empty(n + 4), np.empty(n + 1), np.empty(n + 4, dtype=np.int64), *fast, theta, eps, 9.81, scheme, recon)
        amax_slow = kn.interface_fluxes_scalar(h, m, *slow, np.empty(n + 1), theta, eps, 9.81, scheme, recon)
        assert amax_fast == amax_slow > 0, layout
        assert np.array_equal(fast[0], slow[0]) and np.array_equal(fast[1], slow[1]), layout
        assert np.all(np.isfinite(fast[0])) and np.all(np.isfinite(fast[1])), layout
