"""Linear stability of steady uniform flows (exact/stability.py) and the ``stability`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from retrogressive.cli.app import main
from retrogressive.errors import DomainError
from retrogressive.exact.stability import analyse, friction_derivatives, stability_summary, uniform_flow, \
    viscous_coefficient
from retrogressive.friction import material

LAW = material("glass_ballotini_2019")


@pytest.mark.parametrize("deg", [22.0, 25.0, 27.5, 31.0])
@pytest.mark.parametrize("ratio", [1.5, 3.0, 8.0])
def test_dynamic_critical_froude_is_two_thirds(deg, ratio):
    zeta = math.radians(deg)
    an = analyse(LAW, zeta, ratio * float(LAW.h_star(zeta)))
    assert an.flow.regime == "dynamic"
    assert an.critical_froude == pytest.approx(2.0 / 3.0, rel=1e-12)
    assert an.unstable == (an.flow.Fr > 2.0 / 3.0)


@pytest.mark.parametrize("regime, h, Fr", [("dynamic", 1.2e-3, 0.6), ("intermediate", 0.4e-3, 0.1)])
def test_friction_derivatives_match_finite_differences_of_the_law(regime, h, Fr):
    a, b = friction_derivatives(LAW, h, Fr, regime)
    dh, dF = 1e-9, 1e-7
    fa = (float(LAW.mu(h + dh, Fr)) - float(LAW.mu(h - dh, Fr))) / (2 * dh)
    fb = (float(LAW.mu(h, Fr + dF)) - float(LAW.mu(h, Fr - dF))) / (2 * dF)
    assert a == pytest.approx(fa, rel=1e-6)
    assert b == pytest.approx(fb, rel=1e-6)


def test_roots_solve_the_linearised_system():
    """Each root makes the 2x2 linearised system (continuity, momentum) singular."""
    zeta = math.radians(27.5)
    an = analyse(LAW, zeta, 2e-3, viscous=True)
    h0, u0, G = an.flow.h, an.flow.u, an.G
    A = an.a - an.b * an.flow.Fr / (2 * h0)
    for k in (10.0, 100.0, 400.0):
        for s in an.roots(k):
            sigma = s - 1j * k * u0
            # [sigma + i k u0, i k h0 ; i k G + G A, sigma + i k u0 + G b/c0 + nu sqrt(h0) k^2]
            M = np.array([[sigma + 1j * k * u0, 1j * k * h0],
                          [1j * k * G + G * A, sigma + 1j * k * u0 + G * an.b / an.c0 + an.nu * math.sqrt(h0) * k**2]])
            assert abs(np.linalg.det(M)) <= 1e-9 * (abs(M[0, 0] * M[1, 1]) + abs(M[0, 1] * M[1, 0]))


def test_inviscid_growth_rises_to_short_wave_limit_and_viscous_cutoff_is_marginal():
    zeta = math.radians(27.5)
    inv = analyse(LAW, zeta, 2e-3)
    k = np.geomspace(1, 1e5, 60)
    g = inv.growth_rate(k)
    assert np.all(np.diff(g) > 0) and g[-1] == pytest.approx(inv.short_wave_limit(), rel=1e-3)
    vis = analyse(LAW, zeta, 2e-3, viscous=True)
    kc = vis.cutoff_wavenumber
    assert abs(float(vis.growth_rate(kc))) < 1e-9
    assert float(vis.growth_rate(0.99 * kc)) > 0 > float(vis.growth_rate(1.01 * kc))
    assert vis.phase_speed(kc) == pytest.approx(vis.flow.u + vis.c0, rel=1e-9)
    km = vis.most_unstable_wavenumber()
    assert 0 < km < kc
    assert float(vis.growth_rate(km)) >= vis.growth_rate(np.geomspace(1, kc, 400)).max() - 1e-9


def test_stable_below_two_thirds_every_mode_decays():
    zeta = math.radians(27.5)
    an = analyse(LAW, zeta, 1e-3, viscous=True)
    assert an.flow.Fr < 2 / 3 and not an.unstable
    assert np.all(an.growth_rate(np.geomspace(1, 1e5, 50)) < 0)


def test_viscous_coefficient_and_domain():
    zeta = math.radians(27.5)
    t = math.tan(zeta)
    expected = 2 * LAW.L / (9 * LAW.beta) * math.sqrt(9.81) * math.sin(zeta) / math.sqrt(math.cos(zeta)) \
        * (LAW.mu2 - t) / (t - LAW.mu1)
    assert viscous_coefficient(LAW, zeta) == pytest.approx(expected, rel=1e-14)
    for bad in (LAW.zeta1, LAW.zeta2, math.radians(40)):
        with pytest.raises(DomainError, match="zeta1, zeta2"):
            viscous_coefficient(LAW, bad)


def test_below_h_star_there_is_no_uniform_flow():
    with pytest.raises(DomainError, match="h\\*"):
        uniform_flow(LAW, math.radians(27.5), 0.3e-3)


def test_cli_json_keys_and_values():
    res = CliRunner().invoke(main, ["stability", "--angle", "27.5", "--h", "2mm", "--viscous", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    for key in ("Fr", "Fr_critical", "unstable", "growth_rate", "most_unstable_wavelength",
                "cutoff_wavenumber", "cutoff_frequency"):
        assert key in data
    ref = stability_summary(LAW, math.radians(27.5), 2e-3, viscous=True)
    assert data["growth_rate"] == pytest.approx(ref["growth_rate"], rel=1e-12)
    assert data["Fr_critical"] == pytest.approx(2 / 3)
    res = CliRunner().invoke(main, ["stability", "--angle", "27.5", "--h", "2mm", "--json"])
    data = json.loads(res.output)
    assert data["cutoff_wavenumber"] is None and data["cutoff_frequency"] is None


@pytest.mark.parametrize("args, text", [
    (["--angle", "27.5", "--h", "0.3mm"], "h* ="),
])
def test_cli_no_steady_flow_is_an_answer(args, text):
    """No steady uniform flow of this thickness: every property null with the reason (issue 20), not an error."""
    res = CliRunner().invoke(main, ["stability", *args, "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["Fr"] is None and text in data["Fr_reason"] and text in data["note"]


@pytest.mark.parametrize("args, text", [
    (["--angle", "20", "--h", "2mm"], "21.16"),  # an angle outside the law's range (zeta1, zeta2): bad input
    (["--angle", "34", "--h", "2mm", "--viscous"], "33.56"),
    (["--angle", "27.5", "--h", "0"], "> 0"),
    (["--angle", "27.5", "--h", "-1mm"], "> 0"),
    (["--angle", "27.5", "--h", "2mm", "--wavelength", "5"], "unit"),
])
def test_cli_bad_input_exits_2(args, text):
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, "-m", "retrogressive", "stability", *args], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error:") and text in proc.stderr and "Traceback" not in proc.stderr
