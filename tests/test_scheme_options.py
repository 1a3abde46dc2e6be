"""The numerical options at the TOML and CLI edges: scheme, reconstruction, cfl, limiter_theta, preset."""

import os
import subprocess
import sys

import pytest
import xarray as xr

from retrogressive.errors import ConfigError
from retrogressive.io.config import parse_config
from retrogressive.solver import SolverOptions

ENV = {**os.environ, "MPLBACKEND": "Agg"}


def run(*args):
    return subprocess.run([sys.executable, "-m", "retrogressive", *args], capture_output=True, text=True,
                          env=ENV, timeout=300)


def test_config_numerics_default_preset_and_overrides():
    assert parse_config({}).options == SolverOptions()
    paper = parse_config({"numerics": {"preset": "paper"}}).options
    assert paper == SolverOptions.paper()
    tuned = parse_config({"numerics": {"preset": "paper", "cfl": 0.5}}).options
    assert (tuned.scheme, tuned.cfl, tuned.limiter_theta) == ("kt", 0.5, 1.0)
    own = parse_config({"numerics": {"scheme": "kt", "limiter_theta": 1.5, "cfl": 0.4}}).options
    assert (own.scheme, own.reconstruction, own.limiter_theta, own.cfl) == ("kt", "primitive", 1.5, 0.4)


@pytest.mark.parametrize("numerics,word", [
    ({"limiter_theta": 2.5}, r"limiter_theta = 2.5 must lie in \[1, 2\]"),
    ({"limiter_theta": 0}, r"must lie in \[1, 2\]"),
    ({"scheme": "roe"}, "valid values are 'kt', 'central-upwind'"),
    ({"reconstruction": "characteristic"}, "valid values are 'primitive', 'conservative'"),
    ({"preset": "paper", "limiter_theta": 2.0}, "needs reconstruction = 'primitive'"),
    ({"preset": "fast"}, "valid presets"),
    ({"cfl": 0.75}, r"cfl = 0.75 must lie in \(0, 0.5\]"),
])
def test_config_numerics_refused(numerics, word):
    with pytest.raises(ConfigError, match=word):
        parse_config({"numerics": numerics}, source="x.toml")


@pytest.mark.parametrize("args,word", [
    (("--limiter-theta", "2.5"), "limiter_theta = 2.5 must lie in [1, 2]"),
    (("--limiter-theta", "nan"), "--limiter-theta nan must be a number"),
    (("--cfl", "0.6"), "cfl = 0.6 must lie in (0, 0.5]"),
    (("--preset", "paper", "--limiter-theta", "2"), "needs reconstruction = 'primitive'"),
])
def test_cli_refuses_bad_numerics_with_one_line(tmp_path, args, word):
    res = run("simulate", "--cells", "100", "--t-end", "0.01", "--out", str(tmp_path / "x.nc"), *args)
    assert res.returncode == 2
    assert res.stderr.strip().startswith("error:") and word in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "x.nc").exists()


def test_cli_preset_and_flags_reach_the_output(tmp_path):
    out = tmp_path / "paper.nc"
    res = run("simulate", "--cells", "200", "--t-end", "0.05", "--preset", "paper", "--out", str(out))
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        assert ds.attrs["scheme_name"] == "kt" and ds.attrs["reconstruction"] == "conservative"
        assert ds.attrs["cfl"] == 0.25 and ds.attrs["limiter_theta"] == 1.0
        assert "the paper's configuration" in ds.attrs["scheme"]
    out = tmp_path / "cu.nc"
    res = run("simulate", "--cells", "200", "--t-end", "0.05", "--scheme", "central-upwind", "--limiter-theta", "1.5",
              "--cfl", "0.4", "--out", str(out))
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        assert (ds.attrs["scheme_name"], ds.attrs["limiter_theta"], ds.attrs["cfl"]) == ("central-upwind", 1.5, 0.4)
        assert "central-upwind" in ds.attrs["scheme"]
