"""``retrogressive bounds``: the existence bounds (5.18)-(5.21)."""

from __future__ import annotations

import math

import click

from ..friction import HystereticFriction
from ._common import UnitCommand, ANGLE, LENGTH, display_degrees, emit, fmt_cm_s, fmt_deg, fmt_mm, json_option, law_options, law_summary, law_text, is_own_law


@click.command("bounds", cls=UnitCommand)
@click.option("--angle", type=ANGLE, default=None, help="Slope angle in degrees: print the thickness bounds.")
@click.option("--h0", type=LENGTH, default=None,
              help="Static layer thickness (bare number = mm): print the angle bounds (5.20)-(5.21).")
@law_options
@json_option
def bounds_command(
    angle: float | None, h0: float | None, law: HystereticFriction, material: str, as_json: bool,
) -> None:
    """Existence bounds of retrogressive waves: thicknesses at an --angle, or angles for an --h0."""
    from ..exact import bounds

    if (angle is None) == (h0 is None):
        raise click.UsageError("give exactly one of --angle (thickness bounds) or --h0 (angle bounds)")
    if is_own_law(law):
        _own_law_bounds(law, material, angle, h0, as_json)
        return
    if angle is not None:
        # an angle outside (zeta1, zeta4) raises NoWaveAtAngle: bad input, exit status 2 (the value and the range)
        lo, hi = bounds.h0_min(law, angle), bounds.h0_max(law, angle)
        steady = angle < law.zeta2
        h_stop = float(law.h_stop(angle)) if steady else math.nan
        h_star = float(law.h_star(angle)) if steady else math.nan
        h_start = float(law.h_start(angle))
        data = {
            "angle_deg": display_degrees(angle), "h_stop": h_stop, "h_start": h_start,
            "h_star": h_star, "h0_min": lo, "h0_max": hi, "waves_exist": lo < hi,
            "wave_speed_min": bounds.min_wave_speed(law, angle), "wave_speed_max": bounds.max_wave_speed(law, angle),
            **law_summary(law, material),
        }
        no_steady = f"n/a (no steady flow above zeta2 = {fmt_deg(law.zeta2, 2)})"
        rows = [
            ("material", law_text(law, material)),
            ("slope angle", fmt_deg(angle, 3)),
            ("h_stop (3.10)", fmt_mm(h_stop) if steady else no_steady),
            ("h_start (3.11)", fmt_mm(h_start)),
            ("h_star (3.12)", fmt_mm(h_star) if steady else no_steady),
            ("h0_min (5.19)", fmt_mm(lo)),
            ("h0_max (5.18)", fmt_mm(hi) + ("  (no upper bound below zeta3)" if not math.isfinite(hi) else "")),
            ("|u_w| range (5.24)-(5.25)", f"{fmt_cm_s(data['wave_speed_min'])} to {fmt_cm_s(data['wave_speed_max'])}"
             if lo < hi else "none"),
        ]
        title = ("Retrogressive waves exist for h0_min <= h0 < h0_max" if lo < hi
                 else "No retrogressive wave exists at this angle (h0_min >= h0_max)")
        emit(data, as_json, rows, title, "bounds")
    else:
        zeta_lo, zeta_hi = bounds.angle_min(law, h0), bounds.angle_max(law, h0)
        data = {"h0": h0, "angle_min_deg": math.degrees(zeta_lo), "angle_max_deg": math.degrees(zeta_hi),
                **law_summary(law, material)}
        rows = [
            ("material", law_text(law, material)),
            ("static layer h0", fmt_mm(h0)),
            ("angle_min (5.21)", fmt_deg(zeta_lo)),
            ("angle_max (5.20)", fmt_deg(zeta_hi)),
        ]
        emit(data, as_json, rows, "Retrogressive waves exist for angle_min <= angle < angle_max", "bounds")


def _own_law_bounds(law, material: str, angle: float | None, h0: float | None, as_json: bool) -> None:
    """Thickness bounds of a law of one's own, by root finding on its own mu (5.18)-(5.19)."""
    from ..exact.general_wave import existence_bounds_any

    if angle is None:
        raise click.UsageError(f"angle bounds (--h0) are computed from the closed forms (5.20)-(5.21) of the built-in "
                               f"law; for the law of one's own {material!r} give --angle")
    lo, hi, h_star = existence_bounds_any(law, angle)  # no wave at any thickness here: NoWaveAtAngle, exit 2
    data = {"angle_deg": display_degrees(angle), "h0_min": lo, "h0_max": hi, "h_start": hi,
            "h_star": h_star, "waves_exist": lo < hi, **law_summary(law, material)}
    rows = [
        ("material", law_text(law, material)),
        ("slope angle", fmt_deg(angle, 3)),
        ("h_start (mu_start = tan zeta)", fmt_mm(hi)),
        ("thinnest critical point h*", fmt_mm(h_star)),
        ("h0_min (5.19)", fmt_mm(lo)),
        ("h0_max (5.18)", fmt_mm(hi)),
    ]
    emit(data, as_json, rows, "Retrogressive waves exist for h0_min <= h0 < h0_max (root finding on the law's mu)",
         "bounds")

