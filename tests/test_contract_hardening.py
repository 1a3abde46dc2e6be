"""Issue 23 (hardening, round two) and issue 20 item 4: the one reader, the one output guard, and one test
per case of the issue's audit (data lost, tracebacks, hangs, silently accepted, security)."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import click

import _cli  # noqa: E402
from _cli import invoke  # noqa: E402
from retrogressive.contract import guard, reader
from retrogressive.errors import ArgumentTypeError, ConfigError, DomainError, OutputError

SRC = Path(__file__).resolve().parents[1] / "src"
ENV = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(SRC)}
FAST_1D = ("--cells", "100", "--t-end", "0.01")
FAST_2D = ("--cells-x", "16", "--cells-y", "8", "--t-end", "0.005")


def one_error_line(result, *words, also_allowed: tuple[str, ...] = ()):
    """One error line, beside which a note and the "last good state" line may stand."""
    return _cli.one_error_line(result, *words, also_allowed=("note:", "the last good state", *also_allowed))


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.toml"
    os.mkfifo(path)
    return path


# =========================================================================== the reader
def test_reader_refuses_fifo_device_folder_at_once(tmp_path, fifo):
    start = time.perf_counter()
    for path, word in ((fifo, "FIFO"), ("/dev/zero", "character device"), (tmp_path, "folder")):
        with pytest.raises(ConfigError, match=word):
            reader.read_text(path, what="config file")
    assert time.perf_counter() - start < 2  # never blocks on the FIFO


def test_reader_follows_a_symlink_only_to_a_regular_file(tmp_path, fifo):
    (tmp_path / "real.toml").write_text("a = 1\n")
    os.symlink(tmp_path / "real.toml", tmp_path / "ok.toml")
    os.symlink(fifo, tmp_path / "bad.toml")
    assert reader.read_toml(tmp_path / "ok.toml") == {"a": 1}
    with pytest.raises(ConfigError, match="FIFO"):
        reader.read_toml(tmp_path / "bad.toml")


def test_reader_size_encoding_nesting(tmp_path):
    big, binary, deep = tmp_path / "big.toml", tmp_path / "bin.toml", tmp_path / "deep.toml"
    big.write_text("# " + "x" * (2 << 20))
    binary.write_bytes(b"a = 1\n\xff\xfe")
    deep.write_text("a = " + "[" * 100_000 + "]" * 100_000)
    with pytest.raises(ConfigError, match="larger than"):
        reader.read_toml(big)
    with pytest.raises(ConfigError, match="not UTF-8"):
        reader.read_toml(binary)
    with pytest.raises(ConfigError, match="nests brackets"):
        reader.read_toml(deep)


def test_reader_csv_field_and_row_caps():
    with pytest.raises(ConfigError, match="characters"):
        reader.read_csv("a,b\n" + "1," + "x" * 200_000 + "\n", source="d.csv")
    with pytest.raises(ConfigError, match="more than 3 data rows"):
        reader.read_csv("a\n1\n2\n3\n4\n5\n", source="d.csv", max_rows=3)
    rows = reader.read_csv("# c\na, b\n\n1, 2\n", source="d.csv")
    assert [(r.line, r.cells) for r in rows] == [(2, ["a", "b"]), (4, ["1", "2"])]


def test_contract_modules_are_light():
    code = ("import sys, retrogressive.contract.reader, retrogressive.contract.guard; "
            "print([m for m in ('numpy', 'xarray', 'matplotlib', 'dask', 'netCDF4') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, check=True).stdout
    assert out.strip() == "[]"


# =========================================================================== every reader uses it (hangs)
def test_fifo_as_every_kind_of_input_is_refused_at_once(tmp_path, fifo):
    from retrogressive.fitting_data import load_material_data
    from retrogressive.io.material import load_material
    from retrogressive.sweep.spec import load_sweep_config

    start = time.perf_counter()
    one_error_line(invoke("simulate2d", fifo, "--out", tmp_path / "a.nc"), "FIFO")   # 2-D config
    one_error_line(invoke("simulate", fifo, "--out", tmp_path / "a.nc"), "FIFO")     # 1-D config
    one_error_line(invoke("sweep", fifo, "--out", tmp_path / "s.nc"), "FIFO")        # sweep config
    one_error_line(invoke("fit", fifo), "FIFO")                                     # fit CSV
    for load in (load_material, load_material_data, load_sweep_config):
        with pytest.raises(ConfigError, match="FIFO"):
            load(fifo)
    layer = tmp_path / "layer.toml"
    layer.write_text(f"[layer]\nfile = '{fifo}'\n")                                 # a layer file
    one_error_line(invoke("simulate2d", layer, "--out", tmp_path / "a.nc"), "FIFO")
    assert time.perf_counter() - start < 30


def test_sweep_config_has_the_same_checks_as_the_others(tmp_path):
    from retrogressive.sweep.spec import load_sweep_config

    bad = tmp_path / "bad.toml"
    for content, word in ((b"[sweep]\n\xff\n", "not UTF-8"), (b"a = " + b"[" * 3000 + b"]" * 3000, "nests"),
                          (b"[sweep]\nangles_deg = [" + b"25.0, " * 20_000 + b"]\n", "more than")):
        bad.write_bytes(content)
        with pytest.raises(ConfigError, match=word):
            load_sweep_config(bad)
    with pytest.raises(ConfigError, match="character device"):
        load_sweep_config("/dev/zero")


def test_fit_csv_with_a_huge_field_and_too_many_rows(tmp_path):
    from retrogressive.fitting_data import MAX_DATA_ROWS

    csv = tmp_path / "d.csv"
    csv.write_text("kind,angle_deg,h_mm,speed_cm_s,observed\nstop,24," + "1" * 200_000 + ",,\n")
    one_error_line(invoke("fit", csv), "row 2", "characters")
    csv.write_text("kind,angle_deg,h_mm,speed_cm_s,observed\n" + "stop,24,1.2,,\n" * (MAX_DATA_ROWS + 1))
    start = time.perf_counter()
    one_error_line(invoke("fit", csv), f"more than {MAX_DATA_ROWS}")
    assert time.perf_counter() - start < 30


def test_thickness_field_of_text_tiny_cells_or_5_m(tmp_path):
    import xarray as xr

    def field(name, h, dx=1e-3):
        x = (np.arange(16) + 0.5) * dx
        y = (np.arange(8) + 0.5) * dx - 4 * dx
        xr.Dataset({"h": (("y", "x"), h, {"units": "m"})}, coords={"x": ("x", x, {"units": "m"}),
                                                               "y": ("y", y, {"units": "m"})}).to_netcdf(tmp_path / name)
        cfg = tmp_path / (name + ".toml")
        cfg.write_text(f"[layer]\nfile = '{name}'\n")
        return cfg

    one_error_line(invoke("simulate2d", field("text.nc", np.full((8, 16), "a", dtype=object)), "--out",
                          tmp_path / "o.nc"), "must hold numbers")
    one_error_line(invoke("simulate2d", field("tiny.nc", np.full((8, 16), 1e-3), dx=5e-13), "--out",
                          tmp_path / "o.nc"), "smallest cell size")
    one_error_line(invoke("simulate2d", field("thick.nc", np.full((8, 16), 5.0)), "--out", tmp_path / "o.nc"), "1 m")


def test_multi_page_tiff_refused(tmp_path):
    tifffile = pytest.importorskip("tifffile")

    from retrogressive.experiment.frames import open_frames

    for page in range(3):  # read as one image (its first page) before issue 23
        tifffile.imwrite(tmp_path / "f0.tif", np.zeros((8, 9), np.uint8), append=page > 0)
    with pytest.raises(DomainError, match="3 pages"):
        open_frames(tmp_path)


def test_config_paths_resolve_relative_to_the_config(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "grains.toml").write_text("[material]\nname = 'mine'\nzeta1_deg = 21.16\nzeta2_deg = 33.56\n"
                                      "zeta3_deg = 25.2\nL_mm = 0.253\nbeta = 0.143\nbeta_star = 0.19\n")
    (runs / "c.toml").write_text("[material]\nfile = 'grains.toml'\n[domain]\ncells = 100\n[run]\nt_end_s = 0.01\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    res = invoke("simulate", runs / "c.toml", "--out", elsewhere / "o.nc", "--json", cwd=elsewhere)
    assert res.exit_code == 0, res.output
    assert reader.resolve_beside("grains.toml", runs / "c.toml", key="k") == runs / "grains.toml"
    assert reader.resolve_beside("/abs/x.toml", runs / "c.toml", key="k") == Path("/abs/x.toml")


# =========================================================================== the guard
def test_out_never_creates_missing_folders(tmp_path):
    missing = tmp_path / "no" / "such" / "dir"
    line = one_error_line(invoke("simulate", *FAST_1D, "--out", missing / "x.nc"), "does not exist")
    assert str(tmp_path / "no") in line and not (tmp_path / "no").exists()
    for args in (("simulate2d", *FAST_2D), ("fit", SRC.parent / "examples" / "glass_ballotini_data.csv")):
        if args[0] == "fit" and not Path(args[1]).exists():
            continue
        one_error_line(invoke(*args, "--out", missing / "x.nc"), "does not exist")
        assert not (tmp_path / "no").exists()
    with pytest.raises(OutputError, match="does not exist"):
        guard.check_output_file("/nonexistent-retrogressive-test/dir/x.nc")
    assert not Path("/nonexistent-retrogressive-test").exists()


def test_output_dir_made_one_level_only(tmp_path):
    assert guard.check_output_dir(tmp_path / "new").is_dir()
    with pytest.raises(OutputError, match="does not exist"):
        guard.check_output_dir(tmp_path / "a" / "b")
    assert not (tmp_path / "a").exists()


def test_lock_never_follows_a_symlink(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    os.symlink(victim, tmp_path / ".sym.nc.lock")
    one_error_line(invoke("simulate2d", *FAST_2D, "--out", tmp_path / "sym.nc"), "symbolic link")
    one_error_line(invoke("simulate", *FAST_1D, "--out", tmp_path / "sym.nc"), "symbolic link")
    assert victim.read_text() == "precious"
    os.link(victim, tmp_path / ".hard.nc.lock")
    with pytest.raises(OutputError, match="hard link"):
        with guard.OutputLock(tmp_path / "hard.nc"):
            pass
    assert victim.read_text() == "precious"


def test_lock_still_excludes_a_second_writer(tmp_path):
    with guard.OutputLock(tmp_path / "a.nc"):
        code = ("from retrogressive.contract.guard import OutputLock; import sys\n"
                f"try:\n    OutputLock({str(tmp_path / 'a.nc')!r}).__enter__()\n"
                "except Exception as e:\n    print(type(e).__name__, e)")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV).stdout
        assert "OutputError" in out and "being written by" in out
    assert not (tmp_path / ".a.nc.lock").exists()


@pytest.mark.parametrize("command", ["fit", "spacetime", "profiles", "synthesize-scans", "synthesize-movie",
                                     "synthesize-sim"])
def test_foreign_files_are_not_overwritten_without_force(tmp_path, command):
    target = tmp_path / {"fit": "m.toml", "spacetime": "f.png", "profiles": "p.png", "synthesize-scans": "s.csv",
                         "synthesize-movie": "m.mkv", "synthesize-sim": "sim.nc"}[command]
    target.write_bytes(b"my thesis")
    (tmp_path / "data.csv").write_text("kind,angle_deg,h_mm,speed_cm_s,observed\n" + "".join(
        f"stop,{a},{h},,\n" for a, h in ((22, 3), (24, 1.2), (26, 0.7), (28, 0.4))) + "start,27,2,,\nstart,29,1,,\n")
    (tmp_path / "scans.csv").write_text("time [s],x [mm],h [mm]\n0,1,1\n0,2,1\n0.01,1,1\n0.01,2,0.9\n")
    (tmp_path / "frames").mkdir()
    args = {"fit": ("fit", tmp_path / "data.csv", "--out", target),
            "spacetime": ("spacetime", tmp_path / "frames", "--fps", "100", "--scale", "1", "--out", target),
            "profiles": ("profiles", tmp_path / "scans.csv", "--out", target),
            "synthesize-scans": ("synthesize", "--scans", target),
            "synthesize-movie": ("synthesize", "--movie", target),
            "synthesize-sim": ("synthesize", "--scans", tmp_path / "new.csv", "--save-simulation", target)}[command]
    one_error_line(invoke(*args), "not written by retrogressive", "--force")
    assert target.read_bytes() == b"my thesis"


def test_fit_force_replaces_and_own_files_are_recognised(tmp_path):
    (tmp_path / "data.csv").write_text("kind,angle_deg,h_mm,speed_cm_s,observed\n" + "".join(
        f"stop,{a},{h},,\n" for a, h in ((22, 3), (24, 1.2), (26, 0.7), (28, 0.4))) + "start,27,2,,\nstart,29,1,,\n")
    out = tmp_path / "m.toml"
    out.write_text("mine")
    assert invoke("fit", tmp_path / "data.csv", "--out", out, "--force").exit_code == 0
    assert guard.is_own_file(out)  # written by fit: replaced next time without --force
    assert invoke("fit", tmp_path / "data.csv", "--out", out).exit_code == 0


# =========================================================================== partial saves and Ctrl-C
def test_partial_save_survives_series_cut_mid_sample():
    """The simulate2d "shape mismatch (21173,) vs (21172,)": a Ctrl-C between two appends of one sample."""
    from retrogressive.analysis.footprint import CentrelineTracker
    from retrogressive.cases2d import _track_variables

    track = CentrelineTracker(interval=1e-3, row=0)
    for name in ("times", "front", "area", "upslope_extent", "downslope_extent", "half_width", "mass", "steps",
                 "front_fast"):
        getattr(track, name).extend([0.0, 1.0])
    track.times.append(2.0)  # the sample the Ctrl-C cut short
    lengths = {dims_values[1].shape for dims_values in _track_variables(track).values()}
    assert lengths == {(2,)}


def test_partial_dataset_1d_cuts_the_recorders_to_one_length():
    from retrogressive.cases import FailureCase, partial_dataset, run_case

    case = FailureCase(cells=100, t_end=0.02)
    snapshots = None
    try:
        class Stop:
            interval = 0.01

            def start(self, sim):
                pass

            def __call__(self, sim):
                raise KeyboardInterrupt

            def finish(self, sim, status):
                pass

        run_case(case, extra_callbacks=(Stop(),))
    except KeyboardInterrupt as exc:
        snapshots, track = exc.partial_recorders
    snapshots.times.append(99.0)  # a time without its h and u
    ds = partial_dataset(case, snapshots, track, "interrupted")
    assert ds["t"].values.shape[0] == ds["h"].values.shape[0] == len(snapshots.times) - 1


def test_stop_on_interrupt_raises_a_swallowed_ctrl_c(monkeypatch):
    """Ctrl-C inside Numba's cache callback is printed as "Exception ignored" and lost; the flag is not."""
    stop = guard.StopOnInterrupt(1e-3)
    stop(None)  # nothing caught: nothing happens
    monkeypatch.setattr(guard, "_interrupted", [signal.SIGINT])
    assert guard.interrupt_requested()
    with pytest.raises(KeyboardInterrupt):
        stop(None)


def test_ctrl_c_during_start_up_exits_130_without_traceback():
    code = ("import os, signal, sys\nsys.argv[0] = 'retrogressive'\nimport retrogressive\n"
            "os.kill(os.getpid(), signal.SIGINT)\nimport time; time.sleep(5)\nprint('not stopped')")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, timeout=60)
    assert res.returncode == 130 and "Traceback" not in res.stderr and "interrupted" in res.stderr, res


def test_ctrl_c_in_simulate2d_gives_130_and_a_readable_partial(tmp_path):
    from retrogressive.io import checksum_matches, open_simulation

    out = tmp_path / "o.nc"
    proc = subprocess.Popen([sys.executable, "-m", "retrogressive", "simulate2d", "--cells-x", "40", "--cells-y", "20",
                             "--t-end", "30", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV)
    deadline = time.time() + 240
    while time.time() < deadline and not list(tmp_path.glob(".o.nc.*.tmp")):
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err, err
    ds = open_simulation(tmp_path / "o.partial.nc")
    assert checksum_matches(ds) and ds.sizes["t"] >= 1
    assert ds["front_position"].shape == ds["t_diag"].shape
    assert not list(tmp_path.glob("*.tmp")) and not out.exists()


# =========================================================================== physical limits
def test_simulate2d_t_end_bounded_by_the_step_budget(tmp_path):
    start = time.perf_counter()
    one_error_line(invoke("simulate2d", "--cells-x", "16", "--cells-y", "8", "--t-end", "1e300", "--out",
                          tmp_path / "a.nc"), "step budget")
    assert time.perf_counter() - start < 30


def test_cell_size_bounded_below_in_1d_and_2d():
    from retrogressive.solver import Grid
    from retrogressive.solver2d import Grid2D

    with pytest.raises(ConfigError, match="smallest cell size"):
        Grid(x_min=0.0, x_max=1e-9, cells=100)
    with pytest.raises(ConfigError, match="smallest cell size"):
        Grid2D(x_min=0.0, x_max=1.0, y_min=0.0, y_max=1e-9, cells_x=10, cells_y=10)


def test_kappa_capped_everywhere(tmp_path):
    from retrogressive.friction import glass_ballotini_2019

    with pytest.raises(DomainError, match="kappa"):
        glass_ballotini_2019().replace(kappa=1e308)
    cfg = tmp_path / "k.toml"
    cfg.write_text("[material]\nkappa = 200.0\n")
    one_error_line(invoke("simulate2d", cfg, *FAST_2D, "--out", tmp_path / "a.nc"), "kappa")
    cfg.write_text("[material]\nkappa = 1e308\n")
    one_error_line(invoke("simulate2d", cfg, *FAST_2D, "--out", tmp_path / "a.nc"))
    one_error_line(invoke("wave", "--angle", "27.5", "--h0", "1mm", "--kappa", "1000"), "kappa")


def test_sweep_lists_capped_like_ranges():
    from retrogressive.sweep.spec import _axis_from_toml, parse_angle_range

    with pytest.raises(ConfigError, match="more than 10000"):
        _axis_from_toml([25.0] * 20_000, "sweep.angles_deg", parse_angle_range)


def test_stability_h_capped_at_1_m():
    one_error_line(invoke("stability", "--angle", "27.5", "--h", "1e6mm"), "<= 1 m")
    from retrogressive.exact.stability import analyse
    from retrogressive.friction import glass_ballotini_2019

    with pytest.raises(ConfigError, match=r"\(0, 1\] m"):  # the API too
        analyse(glass_ballotini_2019(), math.radians(27.5), 1e3)


def test_5_m_thickness_field_through_the_api():
    from retrogressive.cases2d import PointFailureCase

    with pytest.raises(ConfigError, match=r"\[0, 1\] m"):
        PointFailureCase(cells_x=16, cells_y=8, initial_thickness=np.full((8, 16), 5.0))


def test_synthesize_frame_size_checked_before_allocating():
    one_error_line(invoke("synthesize", "--movie", "m.mkv", "--frame-size", "100000x100000"), "--frame-size")


def test_lambda_with_a_huge_surface_speed():
    one_error_line(invoke("lambda", "--surface-speed", "1e6", "--mean-speed", "3.2"), "10 m/s")
    from retrogressive.analysis.velocity_profile import lambda_from_ratio

    with pytest.raises(DomainError, match="outside"):
        lambda_from_ratio(1e6)


def test_api_misuse_is_one_error():
    from retrogressive.cases import FailureCase, run_case
    from retrogressive.cases2d import PointFailureCase, run_point_case
    from retrogressive.solver import simulate

    case = FailureCase(cells=100, t_end=0.01)
    with pytest.raises(ArgumentTypeError, match="out"):
        run_point_case(PointFailureCase(cells_x=16, cells_y=8, t_end=0.005), out=12345)
    with pytest.raises(ArgumentTypeError, match="h_init"):
        simulate(case.problem, h_init=["a"] * 100, t_end=0.01)
    with pytest.raises(ArgumentTypeError, match="progress"):
        run_case(case, progress="yes")


# =========================================================================== perturbations
def test_perturbation_that_removes_everything_is_an_error(tmp_path):
    one_error_line(invoke("simulate2d", *FAST_2D, "--radius", "100mm", "--out", tmp_path / "a.nc"),
                   "removes every grain")


def test_perturbation_off_the_layer_is_an_error():
    from retrogressive.cases2d import PointFailureCase
    from retrogressive.solver2d import Perturbation2D

    case = PointFailureCase(cells_x=40, cells_y=20, layer_x=(0.0, 0.02),
                            perturbation=Perturbation2D(kind="point", x=0.05, radius=2e-3))
    with pytest.raises(ConfigError, match="removes no grains"):
        case.initial_state()


def test_perturbation_is_applied_to_a_thickness_field():
    from retrogressive.cases2d import PointFailureCase
    from retrogressive.solver2d import Perturbation2D

    field = np.full((20, 40), 1e-3)
    case = PointFailureCase(cells_x=40, cells_y=20, initial_thickness=field,
                            perturbation=Perturbation2D(kind="point", x=0.03, radius=3e-3))
    h, _, _ = case.initial_state()
    assert h.sum() < field.sum() and h.min() == 0.0  # the disc is removed, not ignored
    with pytest.raises(ConfigError, match="outside the plane"):
        PointFailureCase(cells_x=40, cells_y=20, initial_thickness=field,
                         perturbation=Perturbation2D(kind="point", x=0.5, radius=3e-3)).initial_state()


# =========================================================================== store records
def _small_store(tmp_path):
    from retrogressive.cases import FailureCase
    from retrogressive.sweep import PointStore, SweepSpec, run_sweep

    spec = SweepSpec(angles=(0.48,), h0s=(1e-3,), case=FailureCase(cells=100, t_end=0.02))
    run_sweep(spec, tmp_path / "s.points", workers=0, progress=False)
    return spec, PointStore.open(tmp_path / "s.points", spec)


def test_store_records_carry_a_checksum_and_an_edited_one_is_recomputed(tmp_path, capsys):
    from retrogressive.sweep import run_sweep
    from retrogressive.sweep.store import CHECKSUM_KEY

    spec, store = _small_store(tmp_path)
    path = store.point_path(0, 0)
    record = json.loads(path.read_text())
    assert CHECKSUM_KEY in record and store.read(0, 0) is not None
    record["wave_speed"] = 99.0  # edited by hand
    path.write_text(json.dumps(record))
    assert store.read(0, 0) is None and "checksum" in store.rejected[path.name]
    capsys.readouterr()
    again = run_sweep(spec, tmp_path / "s.points", workers=0, progress=False)
    assert again.computed == 1 and "recomputed" in capsys.readouterr().err
    assert store.read(0, 0)["wave_speed"] != 99.0


@pytest.mark.parametrize("field,value", [("wave_speed", "fast"), ("outcome", 7), ("h_inf", [1, 2])])
def test_store_record_of_a_wrong_type_is_recomputed(tmp_path, field, value):
    from retrogressive.sweep.store import CHECKSUM_KEY, record_checksum

    _, store = _small_store(tmp_path)
    path = store.point_path(0, 0)
    record = json.loads(path.read_text())
    record[field] = value
    record[CHECKSUM_KEY] = record_checksum(record)  # even with a matching checksum
    path.write_text(json.dumps(record))
    assert store.read(0, 0) is None and field in store.rejected[path.name]


# =========================================================================== Dask
@pytest.mark.parametrize("address", ["ucx://127.0.0.1:8786", "inproc://x", "127.0.0.1:8786", "tcp://"])
def test_scheduler_other_than_tcp_or_tls_refused(tmp_path, address):
    one_error_line(invoke("sweep", "--angles", "27.5", "--h0", "1mm", "--scheduler", address, "--out",
                          tmp_path / "s.nc"), "tcp://HOST:PORT")


def test_non_dask_peer_refused_cleanly():
    from retrogressive.sweep.engine import execute

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    port = server.getsockname()[1]

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            try:
                conn.sendall(b"\xff" * 64 + b"HTTP/1.1 200 OK\r\n\r\nhello")
            except OSError:
                pass

    threading.Thread(target=serve, daemon=True).start()
    start = time.perf_counter()
    try:
        with pytest.raises(ConfigError, match="Dask scheduler"):
            execute(lambda x: x, [(1,)], scheduler=f"tcp://127.0.0.1:{port}", progress=False, connect_timeout=3)
    finally:
        server.close()
    assert time.perf_counter() - start < 60


def test_workers_capped_by_the_machine(tmp_path):
    one_error_line(invoke("sweep", "--angles", "27.5", "--h0", "1mm", "--workers", "100000", "--out",
                          tmp_path / "s.nc"), "per core")


_WORKERS_LOST = """
import gc, time
gc.collect()
from distributed import LocalCluster
from retrogressive.sweep.engine import WorkersLost, execute
with LocalCluster(n_workers=0, processes=False, protocol="tcp://", dashboard_address=None) as cluster:
    start = time.perf_counter()
    try:
        execute(abs, [(-1,)], scheduler=cluster.scheduler_address, progress=False, worker_wait=2.0)
    except WorkersLost as exc:
        print("LOST", round(time.perf_counter() - start, 1), str(exc).splitlines()[0])
"""


def test_all_workers_lost_is_reported_and_bounded(tmp_path):
    # In a fresh interpreter: a Dask Client left by another test in this process can be finalised by the
    # garbage collector while a new LocalCluster starts its loop, which deadlocks distributed (seen once).
    proc = subprocess.run([sys.executable, "-c", _WORKERS_LOST], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = proc.stdout.strip().splitlines()[-1]
    assert line.startswith("LOST") and "all Dask workers lost" in line, proc.stdout
    assert float(line.split()[1]) < 60


# =========================================================================== fits
def test_fit_with_too_few_distinct_points(tmp_path):
    csv = tmp_path / "d.csv"
    csv.write_text("kind,angle_deg,h_mm,speed_cm_s,observed\n" + "stop,24,1.2,,\n" * 6)
    one_error_line(invoke("fit", csv), "too few distinct points")
    from retrogressive.fitting import fit_wave_speeds
    from retrogressive.friction import glass_ballotini_2019

    with pytest.raises(DomainError, match="too few distinct"):
        fit_wave_speeds(glass_ballotini_2019(), [0.48, 0.48], [1e-3, 1e-3], [0.06, 0.061])


def test_no_interval_of_zero_width():
    from retrogressive.fitting import FitReport
    from retrogressive.material_fit import _estimates_from

    report = FitReport(parameters={"zeta1": 0.37}, standard_errors={"zeta1": 0.0}, residual_norm=0.0, n_data=5,
                       covariance=np.zeros((1, 1)))
    est = _estimates_from(report)["zeta1"]
    assert math.isnan(est.sigma) and math.isnan(est.ci_low) and "undetermined" in est.method


# =========================================================================== a user's law
@pytest.fixture
def law_file(tmp_path):
    path = tmp_path / "my_law.py"
    path.write_text("import numpy as np\nfrom retrogressive.friction import CallableFriction\n"
                    "def mu(h, Fr):\n    raise ZeroDivisionError('my bug')\n"
                    "RAISES = CallableFriction(mu_function=mu, name='raises')\n"
                    "def quit_(h, Fr):\n    raise SystemExit(0)\n"
                    "QUITS = CallableFriction(mu_function=quit_, name='quits')\n")
    return path


@pytest.mark.parametrize("command,fast", [("simulate", FAST_1D), ("simulate2d", FAST_2D)])
@pytest.mark.parametrize("name,word", [("RAISES", "raised ZeroDivisionError: my bug"), ("QUITS", "called SystemExit")])
def test_a_users_law_that_raises_is_one_line(tmp_path, law_file, command, fast, name, word):
    out = tmp_path / "o.nc"
    out.write_bytes(b"")
    os.unlink(out)
    # Numba cannot compile these laws, which is said in one warning before the run falls back to numpy
    line = one_error_line(invoke(command, *fast, "--material", f"{law_file}:{name}", "--out", out), word,
                          also_allowed=(f"warning: friction law {name.lower()!r} (CallableFriction) cannot be compiled",))
    assert repr(name) in line and str(law_file) in line
    assert not out.exists()


def test_a_law_file_that_exits_while_loading(tmp_path):
    path = tmp_path / "exits.py"
    path.write_text("raise SystemExit(0)\n")
    one_error_line(invoke("wave", "--angle", "27.5", "--h0", "1mm", "--material", f"{path}:LAW"), "SystemExit")


# =========================================================================== security notes
def test_security_notes_in_help_and_docs():
    from retrogressive.cli.app import main

    ctx = click.Context(main)
    for name, command in ((n, main.get_command(ctx, n)) for n in main.list_commands(ctx)):  # every command that takes FILE.py:NAME says what it does
        if any(p.name == "material" and isinstance(p, click.Option) for p in command.params):
            text = " ".join(invoke(name, "--help").output.split())
            assert "executes FILE.py" in text, name
    for command in ("simulate", "simulate2d", "sweep"):
        text = " ".join(invoke(command, "--help").output.split())
        assert "relative to CONFIG's folder" in text and "any file you can read" in text
    page = (SRC.parent / "docs" / "reference" / "security.md").read_text()
    for words in ("executes `FILE.py`", "can read any file you can read", "relative to the config's own folder"):
        assert words in page
