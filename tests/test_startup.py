"""Start-up stays light: heavy modules are imported only by the commands that use them (issue 20).

Each check runs a fresh interpreter and lists what it imported.  The times themselves are a
benchmark (``benchmarks/bench_startup.py``), not a test.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("xarray", "dask", "distributed", "matplotlib", "pandas", "skimage", "imageio", "scipy.optimize",
         "scipy.integrate")

_PROBE = """
import json, sys
{body}
loaded = sorted({{m for m in sys.modules for h in {heavy!r} if m == h or m.startswith(h + '.')}})
print(json.dumps({{"loaded": loaded, "numba": "numba" in sys.modules}}))
"""


def _loaded(body: str, tmp_path) -> dict:
    code = _PROBE.format(body=body, heavy=HEAVY)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _run_cli(args: list[str]) -> str:
    # cli.run ends the process with os._exit once the command is done; the group itself raises SystemExit
    return ("from retrogressive.cli.app import main\n"
            f"try:\n    main({args!r}, prog_name='retrogressive')\nexcept SystemExit as exc:\n    assert exc.code in (0, None), exc.code\n")


def test_import_retrogressive_imports_no_heavy_module(tmp_path):
    got = _loaded("import retrogressive, retrogressive.cli.app", tmp_path)
    assert got["loaded"] == [] and not got["numba"]


def test_wave_and_bounds_load_neither_numba_nor_scipy_optimize_nor_xarray(tmp_path):
    for args in (["wave", "--angle", "27.5", "--h0", "1mm", "--json"], ["bounds", "--angle", "26.5", "--json"],
                 ["--help"], ["wave", "--help"]):
        got = _loaded("import contextlib, io\nwith contextlib.redirect_stdout(io.StringIO()):\n    "
                      + _run_cli(args).replace("\n", "\n    "), tmp_path)
        assert got["loaded"] == [] and not got["numba"], (args, got)


@pytest.mark.parametrize("args", [
    ["simulate", "--cells", "200", "--t-end", "0.002", "--out", "s.nc", "--json"],
    ["simulate2d", "--cells-x", "40", "--cells-y", "20", "--t-end", "0.002", "--out", "s2.nc", "--json"],
])
def test_simulations_write_netcdf_without_xarray_or_dask(tmp_path, args):
    got = _loaded("import contextlib, io\nwith contextlib.redirect_stdout(io.StringIO()):\n    "
                  + _run_cli(args).replace("\n", "\n    "), tmp_path)
    assert got["loaded"] == [], got
    assert (tmp_path / args[args.index("--out") + 1]).stat().st_size > 0


def test_lazy_group_lists_and_resolves_every_command():
    import click

    from retrogressive.cli.app import _COMMANDS, main

    ctx = click.Context(main)
    names = main.list_commands(ctx)
    assert names[: len(_COMMANDS)] == list(_COMMANDS)
    for name in names:
        command = main.get_command(ctx, name)
        assert isinstance(command, click.Command) and command.name == name
    assert main.get_command(ctx, "no-such-command") is None


@pytest.mark.parametrize("args", [
    ["simulate", "--cells", "200", "--t-end", "0.002", "--out", "s.nc", "--json"],
    ["simulate2d", "--cells-x", "40", "--cells-y", "20", "--t-end", "0.002", "--out", "s2.nc", "--json"],
])
def test_console_script_single_runs_spare_numbas_blas_probe(tmp_path, args):
    """The console script's simulate and simulate2d load their kernels without importing scipy.linalg (Numba's
    BLAS probe, 0.15-0.2 s of the start; retrogressive.numba_cache.blas_probe_spared), and still finish."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "retrogressive", *args], capture_output=True,
                          text=True, cwd=tmp_path, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    imported = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines() if line.startswith("import time:")}
    assert "numba.np.arraymath" in imported and "scipy.linalg" not in imported
    assert json.loads(proc.stdout)["steps"] > 0


def test_spared_blas_probe_leaves_scipy_linalg_importable(tmp_path):
    got = _loaded("from retrogressive import numba_cache\nnumba_cache.spare_blas_probe = True\n"
                  "from retrogressive.solver.stepper import warm_up\nwarm_up()\n"
                  "assert 'scipy.linalg' not in sys.modules\n"
                  "import scipy.linalg, scipy.optimize\n"
                  "assert scipy.optimize.brentq(lambda x: x * x - 2.0, 0.0, 2.0) > 1.41", tmp_path)
    assert "scipy.optimize" in got["loaded"]


def test_library_processes_keep_numbas_blas_probe(tmp_path):
    """Outside the console script (a program, a notebook) the probe runs: code of the user's own may call BLAS."""
    got = _loaded("from retrogressive.solver2d.stepper import warm_up_2d\nwarm_up_2d()\n"
                  "assert 'scipy.linalg' in sys.modules and sys.modules['scipy.linalg'] is not None", tmp_path)
    assert got["numba"]
