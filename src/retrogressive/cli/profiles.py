"""``retrogressive profiles``: profilometer scans averaged in the moving frame (fig. 5b), with the exact wave."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..friction import HystereticFriction
from ._common import UnitCommand, ANGLE, DOMAIN_LENGTH, LENGTH, display_degrees, emit, fmt_cm_s, fmt_mm, json_option, law_options, law_summary
from ._experiment import SPEED, check_writable, force_option, parse_length_range


@click.command("profiles", cls=UnitCommand)
@click.argument("scans", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--speed", type=SPEED, default=None,
              help="Front speed |u_w| of the moving frame, positive upslope, e.g. 6.9cm/s (bare number = cm/s).")
@click.option("--auto", is_flag=True, help="Find |u_w| by maximising the alignment of the scans (the default).")
@click.option("--bin-width", type=DOMAIN_LENGTH, default=None,
              help="Width of the ξ bins WITH a unit, e.g. 0.1mm [default: the scans' x pitch].")
@click.option("--far-field", default="10mm:20mm", show_default=True, metavar="A:B",
              help="Where h_inf is measured: from A to B behind the failure point, each WITH a unit (domain lengths), "
                   "e.g. 10mm:20mm.")
@click.option("--angle", type=ANGLE, default=None, help="Slope angle in degrees: overlay the exact travelling wave.")
@click.option("--h0", type=LENGTH, default=None,
              help="Static layer of the exact wave (bare number = mm) [default: the measured h0].")
@law_options
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Figure of the averaged profile (.png, .pdf or .svg).")
@force_option
@json_option
def profiles_command(scans: Path, speed: float | None, auto: bool, bin_width: float | None, far_field: str,
                     angle: float | None, h0: float | None, law: HystereticFriction, material: str,
                     out: Path | None, force: bool, as_json: bool) -> None:
    """Average the thickness scans in SCANS (.nc or .csv) in the frame of the wave, failure point at ξ = 0.

    Reports the thickness drop h0 − h_inf, the transition length and the noise; with --angle, the
    exact travelling-wave profile of section 5 for the material, angle and h0 is overlaid and compared.
    """
    import numpy as np

    from ..experiment.profiles import analyse_profile, check_speed
    from ..experiment.scans import read_scans

    if auto and speed is not None:
        raise click.UsageError("give --speed or --auto, not both")
    if h0 is not None and angle is None:
        raise click.UsageError("--h0 sets the exact wave's layer; it needs --angle")
    if speed is not None:
        check_speed(speed)  # before reading: the sign convention is the commonest mistake
    a_m, b_m = parse_length_range(far_field, "--far-field")
    a_mm, b_mm = a_m * 1e3, b_m * 1e3
    if out is not None:
        check_writable(out, "--out", force=force)
    data_in = read_scans(scans)
    prof = analyse_profile(data_in, speed=speed, width=bin_width, far_field=(a_mm * 1e-3, b_mm * 1e-3))
    data = prof.summary()
    exact = None
    rows = [
        ("scans", f"{scans} ({prof.scans} scans, {prof.points} points)"),
        ("front speed |u_w|", f"{fmt_cm_s(prof.speed)} ({prof.speed_source})"),
        ("static layer h0", f"{fmt_mm(prof.h0)} ± {fmt_mm(prof.h0_stderr, 5)}"),
        ("far field h_inf", f"{fmt_mm(prof.h_inf)} ± {fmt_mm(prof.h_inf_stderr, 5)}  ({a_mm:g}-{b_mm:g} mm behind)"),
        ("thickness drop", f"{fmt_mm(prof.thickness_drop)} ± {fmt_mm(prof.thickness_drop_stderr, 5)}"),
        ("transition length", f"{fmt_mm(prof.transition_length, 2)} ± {fmt_mm(prof.transition_length_stderr, 2)}  "
                              "(to within 5 % of the drop)"),
        ("far-field drift", _drift_text(prof)),
        ("noise", f"{fmt_mm(prof.noise)} per point"),
    ]
    no_exact = None
    if angle is not None:
        from ..errors import ExistenceError  # an angle outside (zeta1, zeta4) stays bad input (exit 2), as in wave
        from ..exact import wave_profile

        h0_exact = prof.h0 if h0 is None else h0
        try:
            exact = wave_profile(law, angle, h0_exact, far_field_rtol=1e-4)
        except ExistenceError as exc:  # no exact wave on that layer to compare with: the measured profile stands
            no_exact = " ".join(str(exc).split())
            data.update({"angle_deg": display_degrees(angle), "exact_h0": h0_exact, **law_summary(law, material)})
            for key in ("exact_wave_speed", "exact_h_inf", "exact_thickness_drop", "exact_transition_length",
                        "exact_rms_deviation"):
                data[key], data[f"{key}_reason"] = None, no_exact
            rows.append(("exact wave (section 5)", "none: " + no_exact))
    if angle is not None and no_exact is None:
        sol = exact.solution
        xi = np.linspace(0.0, exact.xi_end, 20001)
        hx = exact.thickness(xi)
        near = np.flatnonzero(hx - sol.h_inf <= 0.05 * (sol.h0 - sol.h_inf))
        sel = (prof.xi >= -5e-3) & (prof.xi <= min(b_mm * 1e-3, exact.xi_end))
        dev = prof.h[sel] - exact.thickness(prof.xi[sel])
        data.update({
            "angle_deg": display_degrees(angle), "exact_h0": h0_exact, "exact_wave_speed": sol.wave_speed,
            "exact_h_inf": sol.h_inf, "exact_thickness_drop": sol.h0 - sol.h_inf,
            "exact_transition_length": float(xi[near[0]]) if near.size else math.nan,
            "exact_rms_deviation": float(np.sqrt(np.mean(dev**2))) if dev.size else math.nan,
            **law_summary(law, material),
        })
        rows += [
            ("exact wave (section 5)", f"|u_w| = {fmt_cm_s(sol.wave_speed)}, h_inf = {fmt_mm(sol.h_inf)}, drop = "
                                       f"{fmt_mm(sol.h0 - sol.h_inf)}, transition {fmt_mm(data['exact_transition_length'], 2)}"),
            ("measured - exact", f"RMS {fmt_mm(data['exact_rms_deviation'], 5)} over xi = -5 mm to "
                                 f"{min(b_mm, exact.xi_end * 1e3):.3g} mm"),
        ]
    if out is not None:
        from ..figures.fig05 import draw_profile

        draw_profile(prof, out, exact=exact)
        data["figure"] = str(out)
        rows.append(("figure", str(out)))
    emit(data, as_json, rows, "Moving-frame profile (Russell et al. 2019, figs 5b and 10)", "profiles")


def _drift_text(prof) -> str:
    """h∞ late minus early, and what it means when it is beyond two standard errors."""
    drift, se = prof.h_inf_drift, prof.h_inf_drift_stderr
    if not (math.isfinite(drift) and math.isfinite(se)):
        return "n/a (too few scans to split)"
    text = f"{fmt_mm(drift, 5)} ± {fmt_mm(se, 5)} (later half of the scans minus earlier half)"
    if abs(drift) > 2 * se:
        text += ("; the flow behind the wave was not steady over the scans, so h_inf is an average over a changing "
                 "flow (biased by about half the drift; scan later or analyse the later scans)")
    return text

