"""Issue 9: no tracebacks, no lost data, no hangs.  One test per case of the audit.

Cases that need root (a read-only mount, a full disk, a read-only package folder) carry the
``root`` marker; CI runs as root, and they skip cleanly where the mount cannot be made.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from _cli import invoke, one_error_line  # noqa: E402
from retrogressive.errors import ArgumentTypeError, ConfigError, DomainError, OutputError, ResourceError
from retrogressive.friction import CoulombFriction, NoFriction, glass_ballotini_2019
from retrogressive.io import (
    MAX_CONFIG_BYTES, OutputLock, atomic_path, checksum_matches, check_output_file, open_simulation,
    remove_stale_temporaries, write_netcdf,
)

SRC = Path(__file__).resolve().parents[1] / "src"
ENV = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(SRC)}




def spawn(*args, cwd=None, env=None):
    return subprocess.Popen([sys.executable, "-m", "retrogressive", *args], cwd=cwd, env=env or ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


# --------------------------------------------------------------------------- huge cell counts
@pytest.mark.parametrize("cells", ["99999999999999999999", "2000000000"])
def test_huge_cell_count_refused_up_front_naming_memory(tmp_path, cells):
    start = time.perf_counter()
    line = one_error_line(invoke("simulate", "--cells", cells, "--out", str(tmp_path / "a.nc")), "memory", "available")
    assert time.perf_counter() - start < 5 and "GiB" in line or "TiB" in line


def test_huge_cell_count_in_toml(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[domain]\ncells = 9223372036854775807\n")
    one_error_line(invoke("simulate", str(cfg), "--out", str(tmp_path / "a.nc")), "memory")
    cfg.write_text("[domain]\ncells = 2000000000\n")
    one_error_line(invoke("simulate", str(cfg), "--out", str(tmp_path / "a.nc")), "memory")


def test_case_memory_check_in_the_api():
    from retrogressive.cases import FailureCase

    with pytest.raises(ResourceError, match="memory"):
        FailureCase(cells=2_000_000_000)


# --------------------------------------------------------------------------- output targets
def test_empty_out_refused_before_computing(tmp_path):
    one_error_line(invoke("simulate", "--out", "", cwd=tmp_path), "--out", "empty")
    assert list(tmp_path.iterdir()) == []


def test_reproduce_empty_out_refused(tmp_path):
    one_error_line(invoke("reproduce", "--quick", "--out", "", cwd=tmp_path), "--out", "empty")
    assert list(tmp_path.iterdir()) == []


def test_out_that_is_a_folder(tmp_path):
    one_error_line(invoke("simulate", "--out", str(tmp_path)), "folder")


def test_foreign_file_refused_unless_force(tmp_path):
    out = tmp_path / "notes.nc"
    out.write_text("my thesis")
    one_error_line(invoke("simulate", "--cells", "100", "--t-end", "0.01", "--out", str(out)), "not written by", "--force")
    assert out.read_text() == "my thesis"
    res = invoke("simulate", "--cells", "100", "--t-end", "0.01", "--out", str(out), "--force", "--json")
    assert res.exit_code == 0, res.output
    ds = open_simulation(out)
    assert "retrogressive_version" in ds.attrs
    # ours now: replaced without --force
    res = invoke("simulate", "--cells", "100", "--t-end", "0.02", "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    assert float(open_simulation(out)["t"].values[-1]) == pytest.approx(0.02)


def test_check_output_file_api(tmp_path):
    with pytest.raises(OutputError, match="empty"):
        check_output_file("")
    own = tmp_path / "own.nc"
    write_netcdf(xr.Dataset({"a": ("x", np.arange(3.0))}), own)
    assert check_output_file(own) == own


# --------------------------------------------------------------------------- locking
def test_second_run_with_same_out_fails_fast(tmp_path):
    out = tmp_path / "run.nc"
    with OutputLock(out):
        start = time.perf_counter()
        line = one_error_line(invoke("simulate", "--cells", "100", "--t-end", "0.01", "--out", str(out)),
                              "being written by another retrogressive run", str(os.getpid()))
        assert time.perf_counter() - start < 5
    assert not out.exists() and line
    res = invoke("simulate", "--cells", "100", "--t-end", "0.01", "--out", str(out), "--json")
    assert res.exit_code == 0 and out.exists()
    assert not (tmp_path / ".run.nc.lock").exists()


def test_lock_is_released_when_the_holder_is_killed(tmp_path):
    out = tmp_path / "run.nc"
    code = (f"from retrogressive.io import OutputLock; import time\n"
            f"with OutputLock({str(out)!r}):\n    print('locked', flush=True); time.sleep(60)\n")
    holder = subprocess.Popen([sys.executable, "-c", code], env=ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(OutputError, match=f"pid {holder.pid}"):
            with OutputLock(out):
                pass
    finally:
        holder.kill()
        holder.wait()
    with OutputLock(out):  # the kernel released the dead holder's lock
        pass


# --------------------------------------------------------------------------- stale temporaries
def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    target = tmp_path / "run.nc"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    stale = tmp_path / f".run.nc.{dead_pid}-deadbeef.tmp"
    stale.write_bytes(b"half a file")
    mine = tmp_path / f".run.nc.{os.getpid()}-cafe0001.tmp"  # a live writer's: kept
    mine.write_bytes(b"in progress")
    old_style = tmp_path / ".run.nc.k2j4h5g3.tmp"  # the pre-pid form, an hour old
    old_style.write_bytes(b"old")
    os.utime(old_style, (time.time() - 7200, time.time() - 7200))
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new"
    assert not stale.exists() and not old_style.exists() and mine.exists()
    assert remove_stale_temporaries(target) == []


def test_sigkill_mid_write_leaves_a_temporary_that_the_next_write_removes(tmp_path):
    target = tmp_path / "big.nc"
    code = (f"import numpy as np, xarray as xr\nfrom retrogressive.io import write_netcdf\n"
            f"ds = xr.Dataset({{'h': (('t', 'x'), np.random.rand(400, 20000))}})\nprint('go', flush=True)\n"
            f"while True: write_netcdf(ds, {str(target)!r})\n")
    writer = subprocess.Popen([sys.executable, "-c", code], env=ENV, stdout=subprocess.PIPE, text=True)
    assert writer.stdout.readline().strip() == "go"
    deadline = time.time() + 30
    while time.time() < deadline and not list(tmp_path.glob(".big.nc.*.tmp")):
        time.sleep(0.01)
    writer.kill()
    writer.wait()
    left = list(tmp_path.glob(".big.nc.*.tmp"))
    write_netcdf(xr.Dataset({"a": ("x", np.arange(2.0))}), target)
    assert not list(tmp_path.glob(".big.nc.*.tmp")), left


# --------------------------------------------------------------------------- configs that are not text
@pytest.mark.parametrize("content,word", [
    (bytes(range(256)) * 8, "not UTF-8"),
    (b"[slope]\nangle_deg = 27.5 # \xff\xfe\n", "not UTF-8"),
    (b"a = " + b"[" * 100_000, "nests"),
    (b"[slope]\x00angle_deg = 27\n", "NUL"),
    (b"x" * (MAX_CONFIG_BYTES + 10), "larger than"),
])
def test_configs_that_are_not_toml_text(tmp_path, content, word):
    cfg = tmp_path / "bad.toml"
    cfg.write_bytes(content)
    one_error_line(invoke("simulate", str(cfg), "--out", str(tmp_path / "a.nc")), word)


def test_unbounded_config_is_capped(tmp_path):
    start = time.perf_counter()  # a device is refused before a byte is read (issue 23: regular files only)
    one_error_line(invoke("simulate", "/dev/zero", "--out", "/nonexistent/x.nc"), "/dev/zero", "character device")
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (MAX_CONFIG_BYTES + 10) + "\n")
    one_error_line(invoke("simulate", str(big), "--out", str(tmp_path / "a.nc")), "larger than")
    assert time.perf_counter() - start < 5


def test_config_that_is_a_folder(tmp_path):
    one_error_line(invoke("simulate", str(tmp_path), "--out", str(tmp_path / "a.nc")))


# --------------------------------------------------------------------------- one rule for angles
@pytest.mark.parametrize("degrees", ["0", "-5", "90", "95.5"])
def test_angle_rule_is_the_same_in_toml_and_cli(tmp_path, degrees):
    cfg = tmp_path / "a.toml"
    cfg.write_text(f"[slope]\nangle_deg = {degrees}\n")
    a = one_error_line(invoke("simulate", str(cfg), "--out", str(tmp_path / "a.nc")), "(0, 90) deg")
    b = one_error_line(invoke("simulate", "--angle", degrees, "--out", str(tmp_path / "a.nc")), "(0, 90) deg")
    c = one_error_line(invoke("wave", "--angle", degrees, "--h0", "1mm"), "(0, 90) deg")
    assert a.split(" must ")[-1] == b.split(" must ")[-1] == c.split(" must ")[-1]


# --------------------------------------------------------------------------- domain lengths need a unit
@pytest.mark.parametrize("option", ["--length", "--layer-end"])
def test_domain_lengths_need_a_unit(tmp_path, option):
    one_error_line(invoke("simulate", option, "0.15", "--out", str(tmp_path / "a.nc")), option, "needs a unit")


def test_layer_end_beyond_the_chute_is_refused(tmp_path):
    one_error_line(invoke("simulate", "--length", "50mm", "--out", str(tmp_path / "a.nc")), "beyond the chute")


def test_thickness_keeps_the_bare_mm_rule_and_help_says_so(tmp_path):
    res = invoke("simulate", "--h0", "0.9", "--cells", "100", "--t-end", "0.01", "--out", str(tmp_path / "a.nc"), "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["h0"] == pytest.approx(0.9e-3)
    text = " ".join(invoke("simulate", "--help").output.split())
    assert "a bare number is refused" in text and "bare number means mm (thicknesses only)" in text


# --------------------------------------------------------------------------- physical ranges
@pytest.mark.parametrize("toml,word", [
    ('[perturbation]\nkind = "tap"\namplitude = 1e150\n', "tap amplitude"),
    ("[numerics]\ndry_thickness_m = 1e-3\n", "dry_thickness"),
    ("[layer]\nh0_mm = 5000.0\n", "h0"),
    ('[domain]\nleft = "inflow"\ninflow_u_m_s = 1e6\n', "inflow u"),
    ("[domain]\nlength_mm = 1e9\nend_mm = 60\n", "length"),
])
def test_out_of_range_physical_values_are_refused(tmp_path, toml, word):
    cfg = tmp_path / "r.toml"
    cfg.write_text(toml)
    one_error_line(invoke("simulate", str(cfg), "--out", str(tmp_path / "a.nc")), word, "range")


def test_dry_threshold_must_lie_far_below_the_layer():
    from retrogressive.cases import FailureCase
    from retrogressive.solver import SolverOptions

    with pytest.raises(ConfigError, match="dry_thickness"):
        FailureCase(h0=1e-4, options=SolverOptions(dry_thickness=5e-6))


# --------------------------------------------------------------------------- mass_error
def test_mass_error_is_the_same_number_in_json_and_file(tmp_path):
    cfg = tmp_path / "inflow.toml"
    cfg.write_text('[domain]\nleft = "inflow"\nright = "closed"\ninflow_h_mm = 1.0\ninflow_u_m_s = 1.0\ncells = 200\n'
                   "[run]\nt_end_s = 0.05\n")
    out = tmp_path / "a.nc"
    res = invoke("simulate", str(cfg), "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    reported = json.loads(res.output)["mass_error"]
    ds = open_simulation(out)
    m, outflow = ds["mass"].values, ds["outflow"].values
    from_series = abs(m[0] - m[-1] - outflow[-1]) / (m[0] + max(0.0, -outflow[-1]))
    assert reported == ds.attrs["mass_balance_error"] == from_series


def test_mass_error_of_a_run_that_starts_empty_is_measured_not_zero():
    from retrogressive.solver import Boundary, FrontTracker, Grid, InflowState, Problem, simulate

    grid = Grid(x_min=0.0, x_max=0.1, cells=200)
    problem = Problem(grid=grid, zeta=0.3, friction=NoFriction(), left=Boundary.INFLOW, right=Boundary.CLOSED,
                      inflow_left=InflowState(h=1e-3, u=0.5))
    track = FrontTracker(interval=0.01)
    res = simulate(problem, h_init=np.zeros(200), t_end=0.05, callbacks=[track])
    fed = -track.outflow[-1]
    assert fed > 0
    expected = abs(track.mass[0] - track.mass[-1] - track.outflow[-1]) / fed
    assert res.mass_balance_error == expected and res.mass_balance_error < 1e-12


# --------------------------------------------------------------------------- signals and partial results
def _start_long_run(tmp_path, extra=()):
    out = tmp_path / "run.nc"
    proc = spawn("simulate", "--cells", "4000", "--t-end", "5", "--out", str(out), *extra)
    return proc, out


def _wait_for_state(proc, out, timeout=120.0):
    """Wait until the run holds its lock (it then starts the recorders at once), plus a moment."""
    lock = out.with_name(f".{out.name}.lock")
    deadline = time.time() + timeout
    while not lock.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(1.0)
    assert proc.poll() is None


def test_sigint_exits_130_and_saves_the_partial_result(tmp_path):
    proc, out = _start_long_run(tmp_path)
    _wait_for_state(proc, out)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    partial = tmp_path / "run.partial.nc"
    ds = open_simulation(partial)
    assert ds.attrs["status"] == "interrupted" and ds["h"].shape[0] >= 1
    assert not out.exists()


def test_three_quick_sigints_do_not_lose_the_partial_file(tmp_path):
    proc, out = _start_long_run(tmp_path)
    _wait_for_state(proc, out)
    for _ in range(3):
        proc.send_signal(signal.SIGINT)
        time.sleep(0.02)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    ds = open_simulation(tmp_path / "run.partial.nc")
    assert ds.attrs["status"] == "interrupted"
    assert not list(tmp_path.glob(".*.tmp"))


def test_sigint_during_start_up_exits_130_cleanly(tmp_path):
    out = tmp_path / "run.nc"
    for delay in (0.3, 0.6, 1.0, 1.5, 2.5):  # importing / compiling
        proc = spawn("simulate", "--cells", "100", "--out", str(out))
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        if "<frozen site>" in err:  # Python's own start-up, before any code of the package: try later
            continue
        assert proc.returncode == 130, err
        assert "Traceback" not in err
        return
    pytest.skip("every signal landed while Python itself was starting (a slow site-packages)")


def test_ctrl_c_exit_status_is_130_not_2():
    from retrogressive.cli._common import RetrogressiveGroup
    import click

    @click.group(cls=RetrogressiveGroup)
    def group():
        pass

    @group.command()
    def boom():
        raise KeyboardInterrupt

    with pytest.raises(SystemExit) as info:
        group.main(["boom"])
    assert info.value.code == 130


def test_interrupt_in_the_stepper_keeps_the_initial_state_when_it_stops_while_compiling(monkeypatch):
    """The kernels are loaded after the recorders started, so Ctrl-C while compiling saves t = 0."""
    from retrogressive.cases import FailureCase, run_case
    from retrogressive.solver import stepper

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(stepper, "warm_up", interrupted)
    with pytest.raises(KeyboardInterrupt) as info:
        run_case(FailureCase(cells=100, t_end=0.01))
    snapshots, track = info.value.partial_recorders
    assert snapshots.times == [0.0] and track.times == [0.0]


# --------------------------------------------------------------------------- reproduce cache checksum
def test_checksum_detects_damaged_data(tmp_path):
    path = tmp_path / "map.nc"
    write_netcdf(xr.Dataset({"wave_speed": (("h0", "angle"), np.random.rand(5, 4))}), path)
    ds = open_simulation(path)
    assert checksum_matches(ds)
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        nc["wave_speed"][:] = 0.0  # damage outside the package
    assert not checksum_matches(open_simulation(path))


def test_damaged_fig13_cache_is_named_and_recomputed(tmp_path, capsys):
    from retrogressive.figures.fig13 import speed_map

    ds = speed_map(tmp_path, 1.0, 12, force=False)
    path = next(tmp_path.glob("fig13_speed_map_*.nc"))
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        nc["wave_speed"][:] = 0.0
    again = speed_map(tmp_path, 1.0, 12, force=False)
    err = capsys.readouterr().err
    assert str(path) in err and "recomputing" in err
    np.testing.assert_array_equal(again["wave_speed"].values, ds["wave_speed"].values)
    assert checksum_matches(open_simulation(path))


# --------------------------------------------------------------------------- API hangs and validation
@pytest.mark.parametrize("rtol", [math.nan, -1.0, 0.0, 1.0, "1e-8"])
def test_wave_profile_rejects_bad_rtol_instead_of_hanging(rtol):
    from retrogressive.exact import wave_profile

    with pytest.raises(DomainError, match="rtol"):
        wave_profile(glass_ballotini_2019(), math.radians(27.5), 1e-3, rtol=rtol)


@pytest.mark.parametrize("interval", [0, 0.0, -1.0, math.nan, math.inf])
def test_front_tracker_interval_must_be_positive(interval):
    from retrogressive.solver import FrontTracker, SnapshotRecorder

    with pytest.raises(ConfigError, match="interval"):
        FrontTracker(interval=interval)
    with pytest.raises(ConfigError, match="interval"):
        SnapshotRecorder(interval=interval)


def _grid():
    from retrogressive.solver import Grid

    return Grid(x_min=0.0, x_max=0.1, cells=100)


@pytest.mark.parametrize("build,word", [
    (lambda: __import__("retrogressive.solver", fromlist=["Grid"]).Grid(x_min=0.0, x_max=1.0, cells=4.0), "cells"),
    (lambda: __import__("retrogressive.cases", fromlist=["FailureCase"]).FailureCase(cells=500.0), "cells"),
    (lambda: __import__("retrogressive.solver", fromlist=["Problem"]).Problem(grid=_grid(), zeta=0.4, friction=None),
     "friction"),
    (lambda: __import__("retrogressive.solver", fromlist=["Problem"]).Problem(grid=None, zeta=0.4, friction=NoFriction()),
     "grid"),
    (lambda: __import__("retrogressive.cases", fromlist=["run_case"]).run_case("fig7"), "case"),
    (lambda: __import__("retrogressive.exact", fromlist=["solve_wave"]).solve_wave(glass_ballotini_2019(), "0.48", 1e-3),
     "zeta"),
])
def test_constructors_name_the_bad_argument(build, word):
    with pytest.raises(ArgumentTypeError, match=word):
        build()


def test_simulate_options_none():
    from retrogressive.solver import Problem, simulate

    problem = Problem(grid=_grid(), zeta=0.4, friction=NoFriction())
    with pytest.raises(ArgumentTypeError, match="options"):
        simulate(problem, h_init=np.full(100, 1e-3), t_end=0.01, options=None)


def test_negative_slope_is_refused():
    from retrogressive.cases import FailureCase
    from retrogressive.solver import Problem

    with pytest.raises(ConfigError, match="slope angle"):
        FailureCase(zeta=-0.1)
    with pytest.raises(ConfigError, match="slope angle"):
        Problem(grid=_grid(), zeta=-0.1, friction=NoFriction())


def test_problem_takes_the_laws_gravity_or_refuses_a_mismatch():
    from retrogressive.solver import Problem

    moon = glass_ballotini_2019().replace(g=1.62)
    assert Problem(grid=_grid(), zeta=0.48, friction=moon).g == 1.62
    assert Problem(grid=_grid(), zeta=0.48, friction=moon, g=1.62).g == 1.62
    with pytest.raises(ConfigError, match="g = 9.81"):
        Problem(grid=_grid(), zeta=0.48, friction=moon, g=9.81)
    assert Problem(grid=_grid(), zeta=0.0, friction=NoFriction(), g=1.0).g == 1.0


def test_solve_wave_with_a_coulomb_law_says_which_laws_have_a_wave():
    from retrogressive.exact import bounds, solve_wave

    for law in (CoulombFriction.from_degrees(25.0), NoFriction()):
        with pytest.raises(ArgumentTypeError, match="only the hysteretic law"):
            solve_wave(law, 0.48, 1e-3)
        with pytest.raises(ArgumentTypeError, match="HystereticFriction"):
            bounds.h0_min(law, 0.48)


# --------------------------------------------------------------------------- root: mounts
def _is_root() -> bool:
    return hasattr(os, "geteuid") and os.geteuid() == 0


@contextmanager
def mounted_tmpfs(where: Path, options: str):
    where.mkdir(parents=True, exist_ok=True)
    if not _is_root() or shutil.which("mount") is None:
        pytest.skip("needs root and mount")
    made = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.strip()}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


@pytest.mark.root
def test_read_only_folder_fails_before_computing(tmp_path):
    with mounted_tmpfs(tmp_path / "ro", "ro,size=1m") as ro:
        start = time.perf_counter()
        one_error_line(invoke("simulate", "--out", str(ro / "a.nc")), "read-only")
        assert time.perf_counter() - start < 5  # the default run takes far longer
        one_error_line(invoke("reproduce", "--out", str(ro / "rep")), "--out")


@pytest.mark.root
def test_full_disk_says_no_space_with_file_and_size(tmp_path):
    with mounted_tmpfs(tmp_path / "small", "size=64k") as small:
        out = small / "a.nc"
        line = one_error_line(invoke("simulate", "--cells", "2000", "--t-end", "0.2", "--out", str(out)),
                              "no space left on device", str(out))
        assert "needs up to" in line and "free" in line
        assert list(small.iterdir()) == [] or not list(small.glob(".*.tmp"))


@pytest.mark.root
def test_full_disk_during_a_2d_run_says_no_space_and_keeps_the_old_output(tmp_path):
    """simulate2d writes its snapshots from a thread of its own: a disk that fills meanwhile is still one error line."""
    with mounted_tmpfs(tmp_path / "small", "size=600k") as small:
        out = small / "a.nc"
        out.write_text("old")
        one_error_line(invoke("simulate2d", "--out", str(out), "--force"), "no space left on device", str(out))
        assert out.read_text() == "old" and not list(small.glob(".*.tmp"))


@pytest.mark.root
def test_read_only_home_and_package_still_run(tmp_path):
    """Numba cannot cache in the package folder or ~/.cache: the run falls back and never fails."""
    if not _is_root() or shutil.which("unshare") is None:
        pytest.skip("needs root and unshare")
    tree = tmp_path / "install"
    shutil.copytree(SRC, tree, ignore=shutil.ignore_patterns("__pycache__"))
    home = tmp_path / "home"
    home.mkdir()
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    cache_home = tmp_path / "tmp"
    cache_home.mkdir()

    def run_in_namespace(read_only, out):
        mounts = " && ".join(f"mount --bind {d} {d} && mount -o remount,bind,ro {d}" for d in read_only)
        cmd = (f"{mounts} && cd {home} && env -u XDG_CACHE_HOME -u NUMBA_CACHE_DIR HOME={home} PYTHONPATH={tree} "
               f"TMPDIR={cache_home} "
               f"{sys.executable} -m retrogressive simulate --cells 100 --t-end 0.02 --out {out} --json")
        return subprocess.run(["unshare", "--mount", "sh", "-c", cmd], capture_output=True, text=True, timeout=300)

    probe = subprocess.run(["unshare", "--mount", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip("cannot make a mount namespace here")
    res = run_in_namespace([tree, home], out_dir / "a.nc")
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr and (out_dir / "a.nc").exists()
    assert (cache_home / f"retrogressive-numba-cache-{os.getuid()}").is_dir()


def test_no_writable_cache_folder_runs_uncached_with_one_warning(tmp_path):
    code = (
        "import warnings, numpy as np\n"
        "import retrogressive.numba_cache as nc\n"
        "nc._writable = lambda folder: False\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    assert nc.configure(force=True) == 'uncached'\n"
        "from retrogressive.solver import Grid, Problem, simulate\n"
        "from retrogressive.friction import NoFriction\n"
        "p = Problem(grid=Grid(x_min=0.0, x_max=1.0, cells=16), zeta=0.1, friction=NoFriction())\n"
        "r = simulate(p, h_init=np.full(16, 1e-3), t_end=1e-3)\n"
        "from retrogressive.solver import kernels_numba\n"
        "assert kernels_numba.fill_ghosts._cache.__class__.__name__ == 'NullCache'\n"
        "print(len(caught), caught[0].category.__name__, r.status)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["1", "NumbaCacheWarning", "completed"]


def test_an_environment_error_in_any_command_is_one_line():
    import errno

    import click

    from retrogressive.cli._common import RetrogressiveGroup

    @click.group(cls=RetrogressiveGroup)
    def group():
        pass

    @group.command()
    def full():
        raise OSError(errno.ENOSPC, "No space left on device", "/data/fig07.png")

    result = CliRunner().invoke(group, ["full"])
    assert result.exit_code == 2
    assert result.output.strip() == ("error: no space left on device writing /data/fig07.png; "
                                     "free some space or write elsewhere")


def test_second_reproduce_into_the_same_folder_fails_fast(tmp_path):
    with OutputLock(tmp_path, inside=True):
        one_error_line(invoke("reproduce", "--quick", "--out", str(tmp_path)), "being written by another")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize("module", ["retrogressive.solver.kernels_numba_parallel",
                                    "retrogressive.solver2d.kernels_numba_parallel"])
@pytest.mark.parametrize("given, expected", [(None, "PASSIVE"), ("ACTIVE", "ACTIVE")])
def test_parallel_kernels_wait_passively_unless_told_otherwise(module, given, expected):
    """Spinning OpenMP threads cost 2-10x on a busy machine: the parallel kernels set OMP_WAIT_POLICY=PASSIVE when
    they are imported, and keep a value the user set."""
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if given is not None:
        env["OMP_WAIT_POLICY"] = given
    code = f"import os, {module}; print(os.environ['OMP_WAIT_POLICY'])"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == expected
