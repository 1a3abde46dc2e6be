"""``retrogressive wave``: the exact travelling wave of section 5."""

from __future__ import annotations

import click

from ..friction import HystereticFriction
from ._common import UnitCommand, ANGLE, LENGTH, display_degrees, emit, fmt_cm_s, fmt_deg, fmt_mm, json_option, law_options, law_summary, law_text


@click.command(cls=UnitCommand)
@click.option("--angle", type=ANGLE, required=True, help="Slope angle zeta in degrees.")
@click.option("--h0", type=LENGTH, required=True,
              help="Thickness of the static layer, e.g. 1mm or 0.001m; a bare number means mm.")
@click.option("--lambda", "lam", type=float, default=2.45, show_default=True,
              help="Velocity-profile parameter lambda of (4.1) for the surface velocity u_s (4.2).")
@law_options
@json_option
def wave(angle: float, h0: float, lam: float, law: HystereticFriction, material: str, as_json: bool) -> None:
    """The exact retrogressive travelling wave (section 5): critical point, speed and far field."""
    from ..errors import ExistenceError  # an angle outside (zeta1, zeta4) (NoWaveAtAngle) is bad input: exit 2
    from ..exact import solve_wave

    try:
        sol = solve_wave(law, angle, h0)
    except ExistenceError as exc:  # a missing answer, not bad input: reported, exit status 0
        _no_wave(law, material, angle, h0, lam, str(exc), as_json, bounds=(exc.h0_min, exc.h0_max))
        return
    u_s = sol.surface_velocity(lam)
    data = sol.to_dict(json_safe=False)
    data.pop("zeta", None)  # the angle is angle_deg, as typed
    data = {"angle_deg": display_degrees(angle), "waves_exist": True, **data, "surface_speed": u_s, "lambda": lam,
            **law_summary(law, material)}
    far = (
        f"h_inf = {fmt_mm(sol.h_inf)}, u_inf = {fmt_cm_s(sol.u_inf)}, Fr_inf = {sol.Fr_inf:.4f}"
        if sol.has_far_field else "none: " + sol.note
    )
    rows = [
        ("material", law_text(law, material)),
        ("slope angle", fmt_deg(angle, 3)),
        ("static layer h0", f"{fmt_mm(h0)}  (waves exist for {fmt_mm(sol.h0_min)} <= h0 < {fmt_mm(sol.h0_max)})"),
        ("critical point", f"h_c = {fmt_mm(sol.h_c)}, Fr_c = {sol.Fr_c:.5f}, u_c = {fmt_cm_s(sol.u_c)}"),
        ("wave velocity u_w", f"{fmt_cm_s(sol.u_w)}  (upslope; |u_w| = {fmt_cm_s(sol.wave_speed)})"),
        ("far field", far),
        ("surface velocity u_s", f"{fmt_cm_s(u_s)}  (lambda = {lam:g}, eq. 4.2)"),
    ]
    emit(data, as_json, rows, "Retrogressive travelling wave (Russell et al. 2019, section 5)", "wave")


def _no_wave(law, material: str, angle: float, h0: float, lam: float, reason: str, as_json: bool,
             bounds: tuple[float, float]) -> None:
    """A layer where no wave exists: every property of the wave is null (--json) or "none", with the reason (exit 0);
    ``bounds`` is (h0_min, h0_max) at this angle (an angle without waves at any thickness is bad input: exit 2)."""
    reason = " ".join(reason.split())
    data: dict = {"angle_deg": display_degrees(angle), "waves_exist": False, "h0": h0}
    for key in ("h_c", "Fr_c", "u_c", "u_w", "wave_speed", "h_inf", "u_inf", "Fr_inf"):
        data[key], data[f"{key}_reason"] = None, reason
    lo, hi = bounds
    data.update(h0_min=lo, h0_max=hi, has_far_field=False, note=reason, surface_speed=None,
                surface_speed_reason=reason, **{"lambda": lam}, **law_summary(law, material))
    rows = [("material", law_text(law, material)), ("slope angle", fmt_deg(angle, 3)),
            ("static layer h0", f"{fmt_mm(h0)}  (waves exist for {fmt_mm(lo)} <= h0 < {fmt_mm(hi)})"),
            ("wave", "none: " + reason)]
    emit(data, as_json, rows, "No retrogressive travelling wave (Russell et al. 2019, section 5)", "wave")
