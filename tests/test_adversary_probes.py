"""Probes of the package as a demanding user and as an adversary would try it (the developers' guide: bad
input, unusual targets, edge values), one test per bug they found.  Every test takes seconds."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from _cli import invoke, one_error_line  # noqa: E402
from retrogressive.cli.app import main as cli

FAST_2D = ("--cells-x", "16", "--cells-y", "8", "--t-end", "0.005")




# =========================================================================== channel: a small flux
@pytest.mark.parametrize("angle", ["22", "24"])
def test_channel_flux_below_zeta3_has_no_channel_instead_of_a_traceback(angle):
    """At or below zeta3 h_start is infinite and Q(H) has a positive minimum: an ordinary flux of 0.05 cm3/s
    had no root and `channel --flux` died with IndexError."""
    res = invoke("channel", "--angle", angle, "--flux", "0.05cm3/s", "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["thickness"] is None and "smallest flux" in data["thickness_reason"]


def test_channel_flux_too_small_to_resolve_above_zeta3():
    """Above zeta3 Q -> 0 as H -> h_start: a flux below the sampled curve is bracketed by h_start itself."""
    res = invoke("channel", "--angle", "28", "--flux", "1e-14cm3/s", "--json")  # 1e-20 m^3/s
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["thickness"] == pytest.approx(data["h_start"], rel=1e-9) and data["width"] > 0
    res = invoke("channel", "--angle", "28", "--flux", "1e-30cm3/s", "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["thickness"] is None and "too small to resolve" in data["thickness_reason"]


# =========================================================================== reproduce: files of another program
@pytest.mark.parametrize("where", ["report.html", "figures/fig07.png", "movies/movie05.gif", "comparison.json"])
def test_reproduce_refuses_to_replace_a_foreign_file_before_any_work(tmp_path, where):
    """`reproduce --out DIR` into a folder holding the user's own report.html or figures/fig07.png replaced
    them silently (every other command refuses a foreign file)."""
    import time

    target = tmp_path / where
    target.parent.mkdir(exist_ok=True)
    target.write_bytes(b"my own work")
    (tmp_path / "notes.txt").write_text("other files of the folder are no concern")
    (tmp_path / "figures").mkdir(exist_ok=True)
    (tmp_path / "figures" / "my_notes.txt").write_text("nor a note beside the figures: not a figure or a movie")
    start = time.perf_counter()
    for extra in ((), ("--paper-only",), ("--material", "glass_ballotini_2019")):
        one_error_line(invoke("reproduce", "--quick", *extra, "--out", tmp_path), str(target),
                       "not written by retrogressive")
    assert time.perf_counter() - start < 10  # refused before the simulation
    assert target.read_bytes() == b"my own work" and not (tmp_path / "data").exists()


def test_check_folder_contents_accepts_own_files_and_refuses_links(tmp_path):
    from retrogressive.contract.guard import MARKER, check_folder_contents
    from retrogressive.errors import OutputError

    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "fig06.png").write_bytes(b"\x89PNG " + MARKER)
    (tmp_path / "figures" / ".fig06.png.123-ab.tmp").write_bytes(b"a temporary")
    check_folder_contents(tmp_path, files=("report.html",), folders=("figures", "movies"))
    os.symlink(tmp_path / "elsewhere.html", tmp_path / "report.html")
    with pytest.raises(OutputError, match="symbolic link"):
        check_folder_contents(tmp_path, files=("report.html",), folders=("figures",))
    (tmp_path / "report.html").unlink()
    (tmp_path / "movies").write_text("a file where a folder goes")
    with pytest.raises(OutputError, match="must be a folder"):
        check_folder_contents(tmp_path, folders=("movies",))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "movies").unlink()
    os.symlink(elsewhere, tmp_path / "movies")  # would have sent the movies into another folder
    with pytest.raises(OutputError, match="is a symbolic link, and this command writes only into real folders"):
        check_folder_contents(tmp_path, folders=("movies",))
    assert not any(elsewhere.iterdir())


# =========================================================================== "1 mm" in two words, everywhere
def test_signed_positions_take_their_unit_as_a_separate_word(tmp_path):
    """--source-centre and --release-y (positions that may be negative) were plain text: `--release-y -1 mm`
    took "mm" for the CONFIG argument ("config file 'mm' does not exist"), although "1 mm" works for every
    other dimensioned option (issue 20)."""
    out = tmp_path / "a.nc"
    res = invoke("simulate2d", *FAST_2D, "--source-flux", "0.5cm3/s", "--source-centre", "-1", "mm", "--out", out,
                 "--json")
    assert res.exit_code == 0, res.output
    res = invoke("simulate2d", *FAST_2D, "--release", "cap", "--release-volume", "0.2cm3", "--release-radius", "3mm",
                 "--release-y", "-1", "mm", "--out", out, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["release_y"] == pytest.approx(-1e-3)
    one_error_line(invoke("simulate2d", *FAST_2D, "--source-flux", "0.5cm3/s", "--source-centre", "1", "--out", out),
                   "--source-centre", "needs a unit")
    one_error_line(invoke("simulate2d", *FAST_2D, "--release", "cap", "--release-volume", "0.2cm3", "--release-radius",
                          "3mm", "--release-y", "1e300 mm", "--out", out), "--release-y", "physical range")


def test_sweep_h0_takes_its_unit_as_a_separate_word(tmp_path):
    from retrogressive.contract.clitypes import join_unit_words
    from retrogressive.cli.sweep import sweep_command

    assert join_unit_words(sweep_command, ["--h0", "1", "mm", "cfg.toml"]) == ["--h0", "1 mm", "cfg.toml"]
    assert join_unit_words(sweep_command, ["--h0", "0.4mm:1.6mm:3", "mm"]) == ["--h0", "0.4mm:1.6mm:3", "mm"]
    res = invoke("sweep", "--angles", "27.5", "--h0", "1", "mm", "--cells", "50", "--t-end", "0.01", "--workers", "0",
                 "--out", tmp_path / "s.nc", "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["points"] == 1


# =========================================================================== "no answer" is an answer (issue 20)
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
OWN_LAW = f"{EXAMPLES / 'preset_as_own_law.py'}:FUNCTIONS"  # a CallableFriction: no closed forms, no kappa


def _json(*args):
    from retrogressive.contract.jsonout import unexplained_nulls

    res = invoke(*args, "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert unexplained_nulls(data) == [], unexplained_nulls(data)
    return data


@pytest.mark.parametrize("angle", ["20", "40", "89.999999"])
def test_wave_at_an_angle_without_waves_is_bad_input_named_with_its_range(angle):
    """An angle outside the law's range of waves is bad input (the developers' guide): one line naming the angle as
    given (89.999999 deg was printed as "slope angle 90 deg lies outside") and the range, status 2, also with
    --json; a layer outside the thickness bounds at a good angle is an answer (null with the reason)."""
    for extra in ((), ("--json",)):
        one_error_line(invoke("wave", "--angle", angle, "--h0", "1mm", *extra),
                       f"slope angle {angle} deg lies outside (zeta1, zeta4) = (21.16, 36.7555) deg")
        one_error_line(invoke("bounds", "--angle", angle, *extra), f"slope angle {angle} deg lies outside")


def test_wave_json_bad_angle_is_still_exit_2():
    for angle in ("0", "90", "nan", "-5"):
        one_error_line(invoke("wave", "--angle", angle, "--h0", "1mm", "--json"), "(0, 90) deg")


def test_a_law_of_ones_own():
    data = _json("wave", "--angle", "27.5", "--h0", "5mm", "--material", OWN_LAW)
    assert data["waves_exist"] is False and "no retrogressive wave exists" in data["note"]
    assert data["kappa"] is None and "no kappa" in data["kappa_reason"]
    # the bounds found by root finding, not null "the closed-form bounds do not apply"
    assert data["h0_min"] == pytest.approx(0.444009e-3, rel=1e-5) and data["h0_max"] == pytest.approx(1.14511e-3, rel=1e-5)
    # no wave at any thickness at this angle: bad input, as for the preset
    one_error_line(invoke("wave", "--angle", "20", "--h0", "1mm", "--material", OWN_LAW), "slope angle 20 deg")
    one_error_line(invoke("bounds", "--angle", "20", "--material", OWN_LAW), "slope angle 20 deg")


def test_simulate_with_a_law_of_ones_own_predicts_by_root_finding(tmp_path):
    """simulate's exact prediction for a law of one's own comes from its own mu, as wave's does (it was null with
    "no exact travelling wave for the ... law" while `wave` solved the same law)."""
    data = _json("simulate", "--cells", "50", "--t-end", "0.01", "--backend", "numpy", "--material", OWN_LAW,
                 "--out", tmp_path / "a.nc")
    wave = _json("wave", "--angle", "27.5", "--h0", "1mm", "--material", OWN_LAW)
    assert data["predicted_outcome"] == "retrogressive" and "root finding" in data["predicted_reason"]
    assert data["exact_wave_speed"] == pytest.approx(wave["wave_speed"], rel=1e-12)


@pytest.mark.parametrize("args,word", [(("--angle", "27.5", "--h", "0.1mm"), "below h*")])
def test_stability_without_a_steady_flow_is_null_with_a_reason(args, word):
    data = _json("stability", *args)
    assert data["Fr"] is None and data["unstable"] is None and word in data["growth_rate_reason"]
    assert data["h"] == pytest.approx(float(args[-1][:-2]) * 1e-3)
    assert invoke("stability", *args).exit_code == 0


def test_stability_with_a_law_of_ones_own_is_one_line_not_a_traceback():
    """An AttributeError ('CallableFriction' object has no attribute 'zeta1') before."""
    one_error_line(invoke("stability", "--angle", "27.5", "--h", "2mm", "--material", OWN_LAW),
                   "needs the hysteretic law", "CallableFriction")


# =========================================================================== a run too short to judge
@pytest.mark.parametrize("command,args", [("simulate", ("--cells", "50", "--t-end", "1e-300")),
                                          ("simulate2d", ("--cells-x", "24", "--cells-y", "12", "--t-end", "1e-6"))])
def test_a_run_too_short_to_judge_says_so(tmp_path, command, args):
    """After one step of 1e-300 s simulate said "an avalanche runs downslope" and, for the wave speed, "nothing moved
    beyond the initial state", a contradiction; the outcome is now marked a first impression and the speed's reason
    counts the samples."""
    data = _json(command, *args, "--out", tmp_path / "a.nc")
    assert "first impression only: the run is too short" in data["outcome_reason"]
    assert data["wave_speed"] is None and "too few to measure a speed" in data["wave_speed_reason"]
    assert "nothing moved" not in data["wave_speed_reason"]


# =========================================================================== messages name the value as typed
def test_api_messages_show_plain_numbers_not_numpy_reprs():
    """numpy 2 writes np.float64(nan); the messages said "h_init contains np.float64(nan)"."""
    import numpy as np

    from retrogressive.errors import RetrogressiveError
    from retrogressive.friction import glass_ballotini_2019
    from retrogressive.solver import Grid, Problem, simulate
    from retrogressive.solver2d import Grid2D, Problem2D, simulate2d

    law = glass_ballotini_2019()
    problem = Problem(grid=Grid(x_min=0.0, x_max=0.1, cells=10), zeta=0.48, friction=law)
    problem2 = Problem2D(grid=Grid2D(x_min=0.0, x_max=0.1, y_min=0.0, y_max=0.05, cells_x=8, cells_y=4), zeta=0.48,
                         friction=law)
    calls = (lambda: simulate(problem, h_init=np.full(10, np.nan), t_end=0.01),
             lambda: simulate(problem, h_init=np.full(10, -1e-3), t_end=0.01),
             lambda: simulate2d(problem2, h_init=np.full((4, 8), np.nan), t_end=0.01),
             lambda: law.mu(np.array([np.nan]), np.array([0.1])))
    for call in calls:
        with pytest.raises(RetrogressiveError) as info:
            call()
        assert "np.float64" not in str(info.value) and ("nan" in str(info.value) or "-0.001" in str(info.value))


def test_sweep_figures_do_not_replace_a_foreign_file_without_force(tmp_path):
    figures = tmp_path / "figs"
    figures.mkdir()
    (figures / "sweep_phase.png").write_bytes(b"my own figure")
    args = ("sweep", "--angles", "27.5", "--h0", "1mm", "--cells", "50", "--t-end", "0.01", "--workers", "0",
            "--out", tmp_path / "s.nc", "--figures", figures)
    one_error_line(invoke(*args), "sweep_phase.png", "not written by retrogressive", "--force")
    assert (figures / "sweep_phase.png").read_bytes() == b"my own figure" and not (tmp_path / "s.nc").exists()


# =========================================================================== a law of one's own that pushes
def test_a_law_with_a_negative_friction_coefficient_is_refused_when_loaded(tmp_path):
    """mu = -1 (friction that accelerates the flow) ran to the end with no word, while mu = NaN is refused."""
    path = tmp_path / "pushing.py"
    path.write_text("import numpy as np\nfrom retrogressive.friction import CallableFriction\n"
                    "def mu(h, Fr):\n    return np.where(Fr > 1.5, -0.2, 0.5 + 0 * h)\n"
                    "LAW = CallableFriction(mu_function=mu, name='pushing')\n"
                    "def ok(h, Fr):\n    return 0.5 + 0 * h\nFINE = CallableFriction(mu_function=ok, name='fine')\n")
    line = one_error_line(invoke("simulate", "--cells", "50", "--t-end", "0.01", "--backend", "numpy", "--material",
                                 f"{path}:LAW", "--out", tmp_path / "a.nc"), "'pushing'", "mu = -0.2", "Fr = 2", ">= 0")
    assert str(path) in line and not (tmp_path / "a.nc").exists()
    res = invoke("simulate", "--cells", "50", "--t-end", "0.01", "--backend", "numpy", "--material", f"{path}:FINE",
                 "--out", tmp_path / "b.nc", "--json")
    assert res.exit_code == 0, res.output


def test_materials_of_a_python_law_says_what_it_shows():
    """`materials FILE.py:NAME` said "material file ... does not exist" of a file that exists."""
    one_error_line(invoke("materials", f"{EXAMPLES / 'exponential_law.py'}:LAW"), "law of one's own in Python",
                   "presets and FILE.toml")


# =========================================================================== the Python API
def test_api_misuse_of_the_map_and_the_fit_is_one_error():
    import numpy as np

    from retrogressive import fit_material
    from retrogressive.errors import ArgumentTypeError, DomainError, ResourceError
    from retrogressive.exact import wave_speed_map
    from retrogressive.friction import glass_ballotini_2019

    law = glass_ballotini_2019()
    with pytest.raises(ResourceError, match="100000 angles x 100000 thicknesses"):  # was a bare MemoryError
        wave_speed_map(law, np.linspace(0.4, 0.5, 100_000), np.linspace(1e-4, 1e-3, 100_000))
    with pytest.raises(DomainError, match=r"slope angle nan deg"):  # was "np.float64(nan)"
        wave_speed_map(law, [math.nan], [1e-3])
    with pytest.raises(ArgumentTypeError, match="MaterialData"):  # was AttributeError: 'NoneType' ... 'select'
        fit_material(None)


def test_far_field_range_has_the_physical_limit_of_every_length():
    """--far-field 1mm:1e300mm ran ("1-1e+300 mm behind"), while --length 1e300mm is refused."""
    res = invoke("profiles", "nonexistent-scans.csv", "--far-field", "1mm:1e300mm")
    assert res.exit_code == 2 and "physical range" in res.output and "1000 m" in res.output


def test_sweep_config_takes_one_number_as_one_value():
    """`angles_deg = 27.5` was refused with "... or one value" although "27.5" and [27.5] are accepted."""
    from retrogressive.sweep.spec import _axis_from_toml, parse_angle_range, parse_thickness_range

    assert _axis_from_toml(27.5, "sweep.angles_deg", parse_angle_range) == pytest.approx((math.radians(27.5),))
    assert _axis_from_toml(1.0, "sweep.h0", parse_thickness_range) == pytest.approx((1e-3,))
    from retrogressive.errors import ConfigError

    with pytest.raises(ConfigError, match="95"):
        _axis_from_toml(95, "sweep.angles_deg", parse_angle_range)
    with pytest.raises(ConfigError, match="True"):
        _axis_from_toml(True, "sweep.angles_deg", parse_angle_range)


def test_synthesize_window_without_a_steady_fit_is_the_runs_own_times(tmp_path):
    """A run too short for a steady window reported "wave_speed_window": [0.0, "inf"] (and "t = 0.000-inf s")."""
    data = _json("synthesize", "--cells", "100", "--t-end", "0.02", "--scans", tmp_path / "s.csv")
    assert data["wave_speed_window"] == [0.0, pytest.approx(0.02)]


@pytest.mark.parametrize("mean", ["8.4999999999", "8.49999999", "8.4999"])
def test_lambda_of_an_almost_plug_flow_is_a_number_not_a_traceback(mean):
    """u_s/u_mean = 1 + 1e-11 died in brentq ("f(a) and f(b) must have different signs")."""
    from retrogressive.analysis.velocity_profile import surface_to_mean_ratio

    data = _json("lambda", "--surface-speed", "8.5", "--mean-speed", mean)
    assert 0 < data["lambda"] < 1e-4
    assert surface_to_mean_ratio(data["lambda"]) == pytest.approx(data["ratio"], rel=1e-12)


def test_channel_just_above_zeta1_is_an_answer_not_a_math_domain_error():
    """At zeta1 + 1e-12 deg h_stop is 3.5e9 m and the channel integrals died with "math domain error"."""
    data = _json("channel", "--angle", "21.160000000001", "--flux", "0.01cm3/s")
    assert data["thickness"] is None and "physical range" in data["thickness_reason"]


@pytest.mark.parametrize("angle", ["21.2", "25.2"])
def test_channel_of_the_pouliquen_forterre_preset_where_the_integrals_fail_is_said_so(angle):
    """A fuzz of every closed-form command found these two: ValueError (math domain error) at 21.2 deg and
    ZeroDivisionError at 25.2 deg, as tracebacks."""
    data = _json("channel", "--angle", angle, "--flux", "0.01cm3/s", "--material", "pouliquen_forterre_2002")
    assert data["thickness"] is None and "failed numerically" in data["thickness_reason"]


# =========================================================================== a fuzz of the closed-form commands
def _closed_form_runs():
    from retrogressive.friction import glass_ballotini_2019

    law = glass_ballotini_2019()
    angles = ["0.001", "21", "27.5", "45", "89.999"]
    for key in ("zeta1", "zeta2", "zeta3", "zeta4"):  # the law's limits, on them and just either side
        value = math.degrees(getattr(law, key))
        angles += [f"{value + d:.15g}" for d in (-1e-9, 0.0, 1e-12, 1e-6)]
    for i, angle in enumerate(angles):
        h = ("1um", "0.3596mm", "1mm", "1.1451mm", "100mm")[i % 5]
        yield ("bounds", "--angle", angle)
        yield ("wave", "--angle", angle, "--h0", h)
        yield ("stability", "--angle", angle, "--h", h, "--viscous")
        yield ("channel", "--angle", angle, "--thickness", h, "--points", "5")
        yield ("channel", "--angle", angle, "--flux", ("1e-12cm3/s", "0.01cm3/s", "1000cm3/s")[i % 3], "--points", "5")
        yield ("wave", "--angle", angle, "--h0", h, "--material", "pouliquen_forterre_2002")
        yield ("channel", "--angle", angle, "--flux", "0.01cm3/s", "--points", "5", "--material", "pouliquen_forterre_2002")


def test_closed_form_commands_answer_or_refuse_at_the_laws_limits():
    """Every run answers (exit 0, valid JSON, no NaN in the table) or refuses in one line (exit 2): the fuzz that found
    the channel tracebacks above, cut to the law's limits (about 300 runs, a few seconds)."""
    import re

    problems = []
    runner = CliRunner()
    for args in _closed_form_runs():
        for extra in ((), ("--json",)):
            res = runner.invoke(cli, [*args, *extra], catch_exceptions=True)
            if res.exception is not None and not isinstance(res.exception, SystemExit):
                problems.append((args, extra, f"{type(res.exception).__name__}: {res.exception}"))
            elif res.exit_code not in (0, 2):
                problems.append((args, extra, f"exit {res.exit_code}"))
            elif res.exit_code == 0 and extra:
                json.loads(res.output)
            elif res.exit_code == 0 and re.search(r"\bnan\b", res.output, re.I):
                problems.append((args, extra, "NaN printed"))
    assert not problems, problems[:5]


def test_a_tap_too_small_for_the_grid_says_so_instead_of_no_grains(tmp_path):
    """On 24 x 12 cells the default tap (radius 2 mm on dx = 2.5 mm) "covers no grains ... move it onto the layer",
    though it sits on the layer: it covers no cell by half."""
    one_error_line(invoke("simulate2d", "--cells-x", "24", "--cells-y", "12", "--t-end", "0.001", "--perturbation", "tap",
                          "--out", tmp_path / "a.nc"), "no cell by half", "dx = 2.5 mm", "larger radius or more cells")


def test_the_viscous_angle_message_gives_the_angle_as_typed(tmp_path):
    line = one_error_line(invoke("simulate", "--angle", "60", "--viscous", "--cells", "50", "--t-end", "0.01",
                                 "--out", tmp_path / "a.nc"), "slope angle 60 deg")
    assert "59.99999" not in line


def test_a_fit_that_ends_at_the_edge_of_its_range_says_it_is_not_meaningful(tmp_path):
    """One stop point at 45 deg (no steady flow there) gave zeta1 = 0.000 +/- 729 deg, [-3135, 3135] deg, exit 0, with
    no word that the fit had failed."""
    csv = tmp_path / "d.csv"
    csv.write_text("kind,angle_deg,h_mm,speed_cm_s,observed\n" + "".join(
        f"stop,{a},{h},,\n" for a, h in ((24, 1.2), (26, 0.7), (28, 0.4), (22, 3), (45, 1))))
    data = _json("fit", csv)
    assert any("zeta1" in note and "not meaningful" in note for note in data["notes"]), data["notes"]
    good = _json("fit", EXAMPLES / "my_grains.csv")
    assert not any("not meaningful" in note for note in good["notes"])


def test_dash_is_not_taken_for_a_file_name(tmp_path):
    """`--out -` wrote a netCDF file named '-' (the shell's name for standard output); `fit -` said "does not exist"."""
    one_error_line(invoke("simulate", "--cells", "50", "--t-end", "0.01", "--out", "-", cwd=tmp_path),
                   "standard output is not supported")
    one_error_line(invoke("reproduce", "--quick", "--out", "-", cwd=tmp_path), "standard output is not supported")
    one_error_line(invoke("fit", "-", cwd=tmp_path), "standard input is not supported")
    assert list(tmp_path.iterdir()) == []


def test_the_thinnest_critical_point_has_one_key_for_every_law():
    """bounds gave h* as h_star for the presets and as h_critical_min for a law of one's own (the same quantity:
    0.3596 mm at 27.5 deg for the preset written as functions)."""
    preset = _json("bounds", "--angle", "27.5")
    own = _json("bounds", "--angle", "27.5", "--material", OWN_LAW)
    assert "h_critical_min" not in own
    assert own["h_star"] == pytest.approx(preset["h_star"], rel=1e-9)


def test_the_viscous_coefficient_has_one_key():
    """stability said "nu" (described as m^2/s) and channel "viscous_nu" (m^1.5/s) for the same coefficient."""
    a = _json("stability", "--angle", "28", "--h", "1mm", "--viscous")
    b = _json("channel", "--angle", "28", "--thickness", "0.6mm", "--points", "5")
    assert "nu" not in a and a["viscous_nu"] == pytest.approx(b["viscous_nu"], rel=1e-12)
    schema = json.loads((Path(__file__).resolve().parents[1] / "src" / "retrogressive" / "contract" / "schemas"
                         / "stability.json").read_text())
    assert "m^1.5/s" in schema["properties"]["viscous_nu"]["description"]


def test_two_sweeps_sharing_one_store_take_turns(tmp_path):
    """Two sweeps with different --out and one --store each computed every point (the lock was on --out only)."""
    from retrogressive.contract.guard import OutputLock

    store = tmp_path / "shared.points"
    with OutputLock(store, what="--store"):
        one_error_line(invoke("sweep", "--angles", "27.5", "--h0", "1mm", "--cells", "50", "--t-end", "0.01",
                              "--workers", "0", "--store", store, "--out", tmp_path / "b.nc"),
                       "--store", "being written by another retrogressive run")
    assert not (tmp_path / "b.nc").exists()
    res = invoke("sweep", "--angles", "27.5", "--h0", "1mm", "--cells", "50", "--t-end", "0.01", "--workers", "0",
                 "--store", store, "--out", tmp_path / "b.nc", "--json")
    assert res.exit_code == 0, res.output
    assert not list(tmp_path.glob(".*.lock"))


def test_a_folder_with_another_programs_sweep_json_is_not_a_store_of_another_configuration(tmp_path):
    """It was "holds points of a different configuration (digest None vs ...; differs in: ... and 37 more)"."""
    store = tmp_path / "mine"
    store.mkdir()
    (store / "sweep.json").write_text("{}")
    one_error_line(invoke("sweep", "--angles", "27.5", "--h0", "1mm", "--cells", "50", "--t-end", "0.01", "--workers",
                          "0", "--store", store, "--out", tmp_path / "s.nc"), "not a retrogressive sweep store")
    assert (store / "sweep.json").read_text() == "{}"


@pytest.mark.parametrize("command", ["simulate", "simulate2d"])
def test_a_layer_too_thin_for_the_dry_threshold_names_h0_and_its_minimum(tmp_path, command):
    """--h0 "1e-300 m" said "dry_thickness = 1e-09 m must be at most 0.01 h0 = 1e-302 m", naming neither the option
    the user gave nor the thinnest layer allowed."""
    one_error_line(invoke(command, "--h0", "1e-300", "m", "--out", tmp_path / "a.nc"), "h0 = 1e-300 m", "h0 >= 1e-07 m",
                   "dry_thickness")


def test_a_sweep_of_millions_of_points_is_refused_at_once(tmp_path):
    """3000 x 3000 passed the axis limit and spent minutes checking a store of 9 million records, with no word."""
    import time

    start = time.perf_counter()
    one_error_line(invoke("sweep", "--angles", "24:30:3000", "--h0", "0.4mm:1.6mm:3000", "--workers", "0",
                          "--out", tmp_path / "s.nc"), "9000000 points", "1000000", "split")
    assert time.perf_counter() - start < 10 and list(tmp_path.iterdir()) == []


def test_a_law_that_prints_cannot_break_the_json(tmp_path):
    """A print() in a law of one's own (at import or in mu) went to stdout before the JSON document."""
    import subprocess
    import sys

    law = tmp_path / "chatty.py"
    # the preset written as plain functions (a wave exists at 27.5 deg, 1 mm), printing as it loads
    source = (EXAMPLES / "preset_as_own_law.py").read_text().replace("from __future__ import annotations\n", "")
    law.write_text("print('loading my law')\n" + source + "\nLAW = FUNCTIONS\n")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    for args in (["wave", "--angle", "27.5", "--h0", "1mm"],
                 ["simulate", "--cells", "50", "--t-end", "0.01", "--backend", "numpy", "--out", str(tmp_path / "a.nc")]):
        proc = subprocess.run([sys.executable, "-m", "retrogressive", *args, "--material", f"{law}:LAW", "--json"],
                              capture_output=True, text=True, timeout=300, env=env)
        assert proc.returncode == 0, proc.stderr
        json.loads(proc.stdout)  # the JSON alone
        assert "loading my law" in proc.stderr and "loading my law" not in proc.stdout


@pytest.mark.parametrize("args,shown", [(("wave", "--angle", "27,5", "--h0", "1mm"), "'27.5'"),
                                         (("wave", "--angle", "27.5", "--h0", "1,5mm"), "'1.5mm'"),
                                         (("simulate", "--length", "1,5 m"), "'1.5 m'")])
def test_a_decimal_comma_is_named_as_such(args, shown):
    """"1,5mm" was "unknown unit ',5mm'" and "1,5 m" "is not a length"."""
    one_error_line(invoke(*args), "decimal comma", shown)


def test_the_bare_number_rule_is_quoted_only_where_it_applied():
    from retrogressive.contract.units import parse_quantity
    from retrogressive.errors import DomainError

    with pytest.raises(DomainError) as info:
        parse_quantity("0mm2", "area", name="--release-volume")
    assert "bare number" not in str(info.value)  # was "(a bare number is refused: give the unit)" of "0mm2"
    with pytest.raises(DomainError, match=r"\(a bare number means mm\)"):
        parse_quantity("0", "thickness", name="--h0")


def test_profiles_keeps_the_measurement_where_no_exact_wave_exists(tmp_path):
    """profiles --angle 27.5 --h0 5mm (to compare with the exact wave of a layer that has none) exited 2 and lost the
    measured profile; an angle outside (zeta1, zeta4) stays bad input, as in wave."""
    scans = tmp_path / "scans.csv"
    res = invoke("synthesize", "--cells", "200", "--t-end", "0.1", "--scans", scans)
    assert res.exit_code == 0, res.output
    data = _json("profiles", scans, "--far-field", "1mm:5mm", "--angle", "27.5", "--h0", "5mm")
    assert data["h0"] > 0 and data["exact_wave_speed"] is None and "h0 must lie in" in data["exact_wave_speed_reason"]
    one_error_line(invoke("profiles", scans, "--far-field", "1mm:5mm", "--angle", "20"), "20 deg", "(zeta1, zeta4)")


def test_lambda_has_one_range_in_every_command(tmp_path):
    """wave took lambda in [0, 500] (0: the plug flow), synthesize refused 0 ("must lie in (0, 500]")."""
    res = invoke("synthesize", "--cells", "100", "--t-end", "0.02", "--scans", tmp_path / "s.csv", "--lambda", "0")
    assert res.exit_code == 0, res.output
    a = one_error_line(invoke("wave", "--angle", "27.5", "--h0", "1mm", "--lambda", "-1"))
    b = one_error_line(invoke("synthesize", "--scans", tmp_path / "t.csv", "--lambda", "-1"))
    assert a.split("lambda = ")[-1] == b.split("lambda = ")[-1]


def test_reproduce_accepts_the_unmarked_movies_its_own_report_lists(tmp_path):
    """Movies of earlier versions carry no mark: the report.json that retrogressive wrote beside them vouches for
    the files it lists, so a second reproduce into an old output folder is not refused."""
    from retrogressive.cli.reproduce import REDRAWN_FOLDERS, REPORT_FILES, listed_by_own_report
    from retrogressive.contract.guard import check_folder_contents
    from retrogressive.errors import OutputError

    (tmp_path / "movies").mkdir()
    (tmp_path / "movies" / "movie05.gif").write_bytes(b"GIF89a an old movie")
    (tmp_path / "report.json").write_text(json.dumps({"title": "written by retrogressive",
                                                      "movies": {"movie05": ["movies/movie05.gif"]}}))
    accept = listed_by_own_report(tmp_path)
    assert accept == {"movies/movie05.gif"}
    check_folder_contents(tmp_path, files=REPORT_FILES, folders=REDRAWN_FOLDERS, accept=accept)
    (tmp_path / "movies" / "mine.gif").write_bytes(b"GIF89a the user's")
    with pytest.raises(OutputError, match="mine.gif"):
        check_folder_contents(tmp_path, files=REPORT_FILES, folders=REDRAWN_FOLDERS, accept=accept)


def test_reproduce_movies_carry_the_mark(tmp_path):
    import numpy as np

    from retrogressive.contract.guard import is_own_file
    from retrogressive.figures.movies import write_movie

    frames = [(np.random.default_rng(k).random((16, 24, 3)) * 255).astype(np.uint8) for k in range(3)]
    paths = write_movie(frames, tmp_path / "m", fps=5)
    assert paths and all(is_own_file(p) for p in paths)


def test_reproduce_leaves_a_note_beside_its_figures_alone(tmp_path):
    """Only figures and movies in figures/ and movies/ are checked: `my_notes.txt` there is no file reproduce
    writes ("would be replaced" was false for it), a foreign PNG is refused with the reason."""
    from retrogressive.contract.guard import check_folder_contents
    from retrogressive.errors import OutputError

    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "my_notes.txt").write_text("mine")
    check_folder_contents(tmp_path, folders=("figures", "movies"))
    (tmp_path / "figures" / "mine.png").write_bytes(b"png")
    with pytest.raises(OutputError, match="redraws its figures and movies into"):
        check_folder_contents(tmp_path, folders=("figures", "movies"))
