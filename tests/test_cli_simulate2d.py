"""`retrogressive simulate2d` by subprocess: the JSON summary, the netCDF file, every bad-input path."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from retrogressive.io.netcdf import checksum_matches

ENV = {**os.environ, "MPLBACKEND": "Agg"}
SMALL = ("--length", "40mm", "--width", "12mm", "--cells-x", "80", "--cells-y", "24", "--position", "30mm",
         "--radius", "1.5mm")


def run(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "retrogressive", "simulate2d", *args], capture_output=True, text=True,
                          cwd=cwd, env=ENV, timeout=timeout)


def test_json_summary_and_self_describing_netcdf(tmp_path):
    out = tmp_path / "run2d.nc"
    res = run(*SMALL, "--t-end", "0.3", "--out", str(out), "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    for key in ("outcome", "wave_speed", "opening_angle_deg", "mobilised_area", "mass_error", "cells", "steps",
                "wall_time"):
        assert key in s
    assert s["outcome"] == "retrogressive" and 0.07 < s["wave_speed"] < 0.10
    assert s["cells"] == 80 * 24 and s["mass_error"] < 1e-12 and s["mobilised_area"] > 0
    with xr.open_dataset(out) as ds:
        assert ds.h.dims == ("t", "y", "x") and ds.u.dims == ds.v.dims == ds.h.dims
        for name in ("h", "u", "v", "x", "y", "t", "front_position", "mobilised_area", "mobilised"):
            assert "units" in ds[name].attrs, name
        for attr in ("angle_deg", "h0_m", "kappa", "beta_star", "cfl", "scheme", "boundary_x_min", "outcome",
                     "retrogressive_version", "perturbation_radius_m"):
            assert attr in ds.attrs, attr
        assert checksum_matches(ds.load())
    assert not list(tmp_path.glob(".*.tmp"))


def test_limiter_option_reaches_the_netcdf_file(tmp_path):
    out = tmp_path / "superbee.nc"
    res = run(*SMALL, "--t-end", "0.05", "--limiter", "superbee", "--out", str(out), "--json")
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        assert ds.attrs["limiter"] == "superbee" and "superbee" in ds.attrs["scheme"]
        assert "limiter_theta" not in ds.attrs  # superbee has no theta: no value that looks like one used
    s = json.loads(res.stdout)
    assert s["limiter"] == "superbee" and s["limiter_theta"] is None and "no theta" in s["limiter_theta_reason"]
    jsonschema = pytest.importorskip("jsonschema")
    from importlib import resources

    schema = json.loads((resources.files("retrogressive.contract") / "schemas" / "simulate2d.json").read_text())
    jsonschema.Draft202012Validator(schema).validate(s)


def test_table_output_names_the_outcome_and_the_planar_speed(tmp_path):
    res = run(*SMALL, "--t-end", "0.3", "--out", str(tmp_path / "a.nc"))
    assert res.returncode == 0, res.stderr
    assert "outcome" in res.stdout and "exact planar" in res.stdout


@pytest.mark.parametrize("args, message", [
    (("--angle", "95"), "(0, 90)"),
    (("--angle", "nan"), "angle"),
    (("--h0", "-1mm"), "h0"),
    (("--h0", "nan"), "h0"),
    (("--length", "60"), "unit"),
    (("--cells-x", "2"), "cells_x"),
    (("--cfl", "0.5"), "0.25"),
    (("--radius", "0.01mm"), "radius"),
    (("--position", "900mm"), "outside"),
    (("--t-end", "-1"), "--t-end"),
    (("--material", "no_such_grains"), "no_such_grains"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, message):
    out = tmp_path / "keep.nc"
    out.write_bytes(b"")  # an existing output must be left as it was
    res = run(*SMALL, *args, "--out", str(out), "--force")
    assert res.returncode == 2, (args, res.stdout, res.stderr)
    assert res.stderr.startswith("error:") and len(res.stderr.strip().splitlines()) == 1
    assert message in res.stderr, res.stderr
    assert out.read_bytes() == b""


@pytest.mark.parametrize("text, message", [
    ("[plane]\ncells_x = 'many'\n", "cells_x"),
    ("[plane\n", "TOML"),
    ("[surface]\nangle_deg = 3\n", "unknown section"),
    ("[layer]\nfile = 'missing.nc'\n", "does not exist"),
])
def test_malformed_config_exits_2(tmp_path, text, message):
    config = tmp_path / "c.toml"
    config.write_text(text)
    res = run(str(config), "--out", str(tmp_path / "o.nc"))
    assert res.returncode == 2 and message in res.stderr, res.stderr


def test_thickness_field_of_ones_own_from_netcdf(tmp_path):
    x = (np.arange(40) + 0.5) * 5e-4
    y = (np.arange(16) + 0.5) * 5e-4 - 4e-3
    h = np.full((16, 40), 1.0)  # mm
    h[6:10, 24:28] = 0.0  # a square hole
    xr.Dataset({"h": (("y", "x"), h, {"units": "mm"})},
               coords={"x": ("x", x, {"units": "m"}), "y": ("y", y, {"units": "m"})}).to_netcdf(tmp_path / "h0.nc")
    (tmp_path / "c.toml").write_text("[layer]\nfile = 'h0.nc'\n[run]\nt_end_s = 0.05\n")
    res = run(str(tmp_path / "c.toml"), "--out", str(tmp_path / "o.nc"), "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["cells_x"] == 40 and s["cells_y"] == 16 and s["mobilised_area"] > 0
    bad = h.copy()
    bad[0, 0] = -1
    xr.Dataset({"h": (("y", "x"), bad, {"units": "mm"})}, coords={"x": x, "y": y}).to_netcdf(tmp_path / "bad.nc")
    (tmp_path / "b.toml").write_text("[layer]\nfile = 'bad.nc'\n")
    res = run(str(tmp_path / "b.toml"), "--out", str(tmp_path / "o2.nc"))
    assert res.returncode == 2 and "negative" in res.stderr


def test_ctrl_c_keeps_the_snapshots_so_far_and_exits_130(tmp_path):
    out = tmp_path / "long.nc"
    proc = subprocess.Popen([sys.executable, "-m", "retrogressive", "simulate2d", "--cells-x", "240", "--cells-y",
                             "120", "--t-end", "5", "--out", str(out), "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)
    deadline = time.time() + 120
    partial = tmp_path / "long.partial.nc"
    while time.time() < deadline and not list(tmp_path.glob(".long.nc.*.tmp")):
        time.sleep(0.2)
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert not out.exists() and partial.exists(), err
    with xr.open_dataset(partial) as ds:
        assert ds.attrs["status"] == "interrupted" and ds.sizes["t"] >= 1
    assert not list(tmp_path.glob(".*.tmp"))


def test_viscous_says_what_is_verified(tmp_path):
    """--viscous in 2-D: the form and its 1-D limit are verified, the 2-D tensor and the factor are not."""
    help_text = " ".join(run("--help").stdout.split())
    assert "NOT verified: the 2-D tensor" in help_text and "overall factor of nu" in help_text
    args = ("--viscous", "--length", "60mm", "--width", "20mm", "--cells-x", "30", "--cells-y", "10",
            "--t-end", "0.01", "--out", str(tmp_path / "v.nc"))
    res = run(*args, "--json")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    _validate(summary, "simulate2d")
    assert summary["viscous"] is True
    note = summary["viscous_note"]
    assert "reduces exactly to the 1-D term" in note and "NOT verified" in note and "overall factor of nu" in note
    res = run(*args, "--force")
    assert res.returncode == 0, res.stderr
    assert "NOT verified" in res.stdout


def _validate(summary, command):
    """The --json contract (src/retrogressive/contract/schemas): viscous_note is one of its keys."""
    jsonschema = pytest.importorskip("jsonschema")
    from importlib import resources

    schema = json.loads((resources.files("retrogressive.contract") / "schemas" / f"{command}.json").read_text())
    errors = [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(summary)]
    assert not errors, errors
