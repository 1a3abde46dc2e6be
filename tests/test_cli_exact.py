"""The `wave` and `bounds` commands, run as real processes (``python -m retrogressive``).

Every command line is started once, all at the same time, by a module fixture; the tests then
check the recorded exit codes and output.
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

OK = {
    "wave_table": ["wave", "--angle", "27.5", "--h0", "1mm"],
    "wave_json": ["wave", "--angle", "27.5", "--h0", "1", "--json"],
    "wave_json_m": ["wave", "--angle", "27.5", "--h0", "0.00095m", "--json"],
    "wave_steep_json": ["wave", "--angle", "35", "--h0", "0.03mm", "--json"],
    "wave_pf_json": ["wave", "--angle", "27.5", "--h0", "1mm", "--material", "pouliquen_forterre_2002", "--json"],
    "wave_override_json": ["wave", "--angle", "27.5", "--h0", "1mm", "--kappa", "0.5", "--beta-star", "0.2", "--json"],
    "bounds_angle_table": ["bounds", "--angle", "26.5"],
    "bounds_angle_json": ["bounds", "--angle", "26.5", "--json"],
    "bounds_shallow_json": ["bounds", "--angle", "24", "--json"],
    "bounds_h0_table": ["bounds", "--h0", "0.95mm"],
    "bounds_h0_json": ["bounds", "--h0", "0.95mm", "--json"],
    "help": ["--help"],
    "wave_help": ["wave", "--help"],
    "version": ["--version"],
    "wave_below_bounds": ["wave", "--angle", "27.5", "--h0", "0.3mm"],
    "wave_above_bounds": ["wave", "--angle", "27.5", "--h0", "2mm"],
}

# name -> (arguments, text the one-line message must contain)
BAD = {
    # an angle outside the law's range of waves is bad input (the developers' guide), named with the range
    "angle_above_zeta4": (["wave", "--angle", "40", "--h0", "1mm"], ["40 deg", "21.16", "36.7555"]),
    "angle_below_zeta1": (["bounds", "--angle", "20"], ["20 deg", "21.16", "36.7555"]),
    "angle_not_a_number": (["wave", "--angle", "steep", "--h0", "1mm"], ["'steep'", "degrees"]),
    "angle_over_90": (["wave", "--angle", "95", "--h0", "1mm"], ["'95'", "(0, 90)"]),
    "h0_negative": (["wave", "--angle", "27.5", "--h0", "-1mm"], ["'-1mm'", "> 0"]),
    "h0_zero": (["bounds", "--h0", "0"], ["'0'", "> 0"]),
    "h0_nan": (["wave", "--angle", "27.5", "--h0", "nan"], ["'nan'", "> 0"]),
    "h0_bad_unit": (["wave", "--angle", "27.5", "--h0", "1furlong"], ["'furlong'", "mm"]),
    "h0_garbage": (["wave", "--angle", "27.5", "--h0", "thick"], ["'thick'", "mm"]),
    "unknown_material": (["wave", "--angle", "27.5", "--h0", "1mm", "--material", "sand"],
                         ["'sand'", "glass_ballotini_2019"]),
    "bad_kappa": (["wave", "--angle", "27.5", "--h0", "1mm", "--kappa", "-1"], ["kappa = -1.0", "> 0"]),
    "bad_beta_star": (["bounds", "--angle", "26.5", "--beta-star", "0.1"], ["beta_star = 0.1", "beta = 0.143"]),
    "bounds_both": (["bounds", "--angle", "26.5", "--h0", "1mm"], ["exactly one of --angle", "--h0"]),
    "bounds_neither": (["bounds"], ["exactly one of --angle", "--h0"]),
    "wave_missing_h0": (["wave", "--angle", "27.5"], ["--h0"]),
    "unknown_command": (["simulatee"], ["simulatee"]),
}


def _run(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "retrogressive", *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def results() -> dict[str, subprocess.CompletedProcess]:
    commands = {**OK, **{name: args for name, (args, _) in BAD.items()}}
    with ThreadPoolExecutor(max_workers=8) as pool:
        futures = {name: pool.submit(_run, args) for name, args in commands.items()}
        return {name: future.result() for name, future in futures.items()}


def _json(results, name) -> dict:
    proc = results[name]
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


# ---------------------------------------------------------------------------- good input
def test_wave_table(results):
    proc = results["wave_table"]
    assert proc.returncode == 0 and proc.stderr == ""
    out = proc.stdout
    assert "9.077 cm/s" in out and "0.9820 mm" in out and "8.451 cm/s" in out and "27.500 deg" in out


def test_wave_json_is_si(results):
    data = _json(results, "wave_json")
    keys = {"h0", "angle_deg", "h_c", "Fr_c", "u_c", "u_w", "h_inf", "u_inf", "Fr_inf", "surface_speed", "wave_speed",
            "h0_min", "h0_max", "material", "kappa", "beta_star"}
    assert keys <= set(data)
    assert data["h0"] == pytest.approx(1e-3, rel=1e-15) and data["angle_deg"] == 27.5
    assert round(data["wave_speed"] * 100, 2) == 9.08 and data["u_w"] == -data["wave_speed"]
    assert round(data["surface_speed"] * 100, 2) == 8.45
    assert data["h_c"] / (1 - data["Fr_c"]) == pytest.approx(data["h0"], rel=1e-12)
    assert (data["material"], data["kappa"], data["beta_star"]) == ("glass_ballotini_2019", 1.0, 0.19)
    assert data["h0_min"] < data["h0"] < data["h0_max"]


def test_wave_json_accepts_metres(results):
    data = _json(results, "wave_json_m")
    assert data["h0"] == pytest.approx(0.95e-3, rel=1e-15)
    assert round(data["surface_speed"] * 100, 1) == 7.9


def test_wave_without_far_field_writes_null(results):
    proc = results["wave_steep_json"]
    assert "NaN" not in proc.stdout
    data = _json(results, "wave_steep_json")
    assert data["h_inf"] is None and data["u_inf"] is None and data["Fr_inf"] is None and data["surface_speed"] is None
    assert data["has_far_field"] is False and "thins indefinitely" in data["note"]
    assert data["wave_speed"] > 0


@pytest.mark.parametrize("name, h0", [("wave_below_bounds", "0.3 mm"), ("wave_above_bounds", "2 mm")])
def test_wave_outside_the_bounds_is_an_answer_not_an_error(results, name, h0):
    """Issue 20: "no wave exists here" is a missing answer (exit 0, reason printed), not bad input."""
    proc = results[name]
    assert proc.returncode == 0 and proc.stderr == ""
    for fragment in (h0, "27.5 deg", "0.444009 mm", "1.14511 mm", "none: no retrogressive wave exists"):
        assert fragment in proc.stdout


def test_wave_material_and_overrides(results):
    pf = _json(results, "wave_pf_json")
    assert (pf["material"], pf["kappa"], pf["beta_star"]) == ("pouliquen_forterre_2002", 0.001, 0.143)
    custom = _json(results, "wave_override_json")
    assert (custom["kappa"], custom["beta_star"]) == (0.5, 0.2)


def test_bounds_for_an_angle(results):
    data = _json(results, "bounds_angle_json")
    assert {"h_stop", "h_start", "h_star", "h0_min", "h0_max"} <= set(data)
    assert data["h_star"] == pytest.approx(0.19 / 0.143 * data["h_stop"], rel=1e-12)
    assert data["h0_min"] == pytest.approx(data["h_star"] / (1 - 0.19), rel=1e-12)
    assert data["h0_max"] == data["h_start"] and data["waves_exist"] is True
    table = results["bounds_angle_table"].stdout
    assert "h0_min (5.19)" in table and "mm" in table


def test_bounds_below_zeta3_has_no_upper_bound(results):
    data = _json(results, "bounds_shallow_json")
    assert data["h_start"] == "inf" and data["h0_max"] == "inf"  # unbounded, told apart from undefined (null)
    assert float(data["h0_max"]) == float("inf")
    assert round(data["h_stop"] * 1e3, 3) == 0.949


def test_bounds_for_a_layer(results):
    data = _json(results, "bounds_h0_json")
    assert data["angle_min_deg"] < data["angle_max_deg"]
    assert 25.0 < data["angle_min_deg"] < 25.5 and 27.5 < data["angle_max_deg"] < 28.5
    assert "angle_max (5.20)" in results["bounds_h0_table"].stdout


def test_help_and_version(results):
    for name in ("help", "wave_help"):
        proc = results[name]
        assert proc.returncode == 0
        text = " ".join(proc.stdout.split())
        assert "bare number means" in text and ("millimetres" in text or "mm" in text)
    assert "wave" in results["help"].stdout and "bounds" in results["help"].stdout
    version = results["version"]
    assert version.returncode == 0 and version.stdout.startswith("retrogressive, version ")


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_exits_2_with_one_line(results, name):
    proc = results[name]
    _, expected = BAD[name]
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in proc.stderr
    for fragment in expected:
        assert fragment in lines[0]


def test_console_script_module_entry_point():
    """``python -m retrogressive.cli`` works as well as ``python -m retrogressive``."""
    proc = subprocess.run([sys.executable, "-m", "retrogressive.cli", "bounds", "--h0", "1", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["h0"] == pytest.approx(1e-3)
