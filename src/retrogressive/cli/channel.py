"""``retrogressive channel``: the steady self-channelised flow between static levees (docs/explanation/channel.md)."""

from __future__ import annotations

import click

from ..contract.clitypes import QuantityType
from ..errors import DomainError, RetrogressiveError
from ..solver.problem import VISCOUS_FORMS
from ._common import ANGLE, LENGTH, UnitCommand, display_degrees, emit, fmt_cm_s, fmt_deg, fmt_mm, json_option, law_options, \
    law_summary, law_text

VOLUME_FLUX = QuantityType("volume_flux", positive=True)
KEYS = ("thickness", "width", "centre_speed", "flux", "froude_centre")


@click.command("channel", cls=UnitCommand)
@click.option("--angle", type=ANGLE, required=True, help="Slope angle in degrees (a channel needs zeta1 < angle < zeta2).")
@click.option("--flux", type=VOLUME_FLUX, default=None,
              help="Volume flux down the channel WITH a unit (cm3/s, m3/s, mm3/s; '1 cm3/s' too): solve for width and "
                   "thickness.")
@click.option("--thickness", type=LENGTH, default=None,
              help="Channel thickness (bare number = mm): solve for width, speed and flux.")
@click.option("--viscous-form", "viscous_form", type=click.Choice(VISCOUS_FORMS), default="symmetric",
              show_default=True, help="Form of the 2-D viscous stress (its cross-slope shear is 1/2 K u_yy "
                                      "symmetric, 1/4 K u_yy thin-film).")
@click.option("--points", type=click.IntRange(3, 100001), default=101, show_default=True,
              help="Points of the velocity profile y, u.")
@law_options
@json_option
def channel_command(angle, flux, thickness, viscous_form, points, law, material, as_json):
    """Steady channel between two static levees: width, thickness and the velocity profile across it.

    Solves the steady cross-slope problem of the 2-D equations with the viscous term: uniform
    downslope, v = 0, u = 0 and du/dy = 0 at both levees (docs/explanation/channel.md).  Give
    --flux (the width and thickness follow) or --thickness.  Where no steady channel exists the
    numbers are null and a reason is given.  With --json every value is SI (m, m/s, m^3/s), the
    angle in degrees as typed.
    """
    from ..exact.channel import ChannelProblem

    if (flux is None) == (thickness is None):
        raise click.UsageError("give exactly one of --flux or --thickness")
    reason = ""
    try:
        problem = ChannelProblem(law, angle, viscous_form)
    except DomainError as exc:  # nu undefined: no steady uniform flow at this angle
        problem, reason = None, f"no steady channel: {exc}"
    if problem is not None:
        try:
            sol = problem.solve_thickness(thickness, points) if thickness is not None else problem.solve_flux(flux, points)
            reason = sol.reason
        except RetrogressiveError:
            raise
        except (ArithmeticError, ValueError) as exc:  # the quadratures at the edge of a law's range (e.g. the
            # Pouliquen-Forterre preset's flux curve at 21.2 or 25.2 deg): no answer, said so, not a traceback
            problem_kind = "thickness" if thickness is not None else "flux"
            reason = (f"no steady channel computed: the channel integrals failed numerically for this {problem_kind} at "
                      f"{display_degrees(angle):.12g} deg with {getattr(law, 'name', type(law).__name__)} "
                      f"({type(exc).__name__}: {exc})")
    data = {"angle_deg": display_degrees(angle), "viscous_form": viscous_form,
            "flux_given": flux, "thickness_given": thickness}
    if reason:
        for key in KEYS:
            data[key], data[f"{key}_reason"] = None, reason
        data.update(y=None, y_reason=reason, u_profile=None, u_profile_reason=reason, note="")
    else:
        data.update({key: getattr(sol, key) for key in KEYS})
        data.update(y=[float(v) for v in sol.y], u_profile=[float(v) for v in sol.u],
                    other_thicknesses=list(sol.other_thicknesses), note=sol.note)
    if problem is not None:
        lo, hi = problem.thickness_range()
        data.update(viscous_nu=problem.nu, h_stop=problem.h_stop, h_star=problem.h_star, h_start=problem.h_start,
                    thickness_min=lo)
    data.update(law_summary(law, material))
    data = {k: v for k, v in data.items() if not (k.endswith("_given") and v is None)}
    rows = [("material", law_text(law, material)), ("slope angle", fmt_deg(angle, 3)),
            ("viscous form", viscous_form)]
    if reason:
        rows.append(("no channel", reason))
        emit(data, as_json, rows, "No steady channel", command="channel")
        return
    rows += [("thickness H", fmt_mm(sol.thickness)), ("width W", fmt_mm(sol.width, 3)),
             ("centre speed", fmt_cm_s(sol.centre_speed)), ("flux", f"{sol.flux * 1e6:.6g} cm3/s"),
             ("centre Froude number", f"{sol.froude_centre:.4f}"),
             ("thickness range", f"{fmt_mm(lo)} (W -> inf) to h_start = {fmt_mm(hi)}")]
    if sol.other_thicknesses:
        rows.append(("same flux also at", ", ".join(fmt_mm(h) for h in sol.other_thicknesses)))
    if sol.note:
        rows.append(("note", sol.note))
    emit(data, as_json, rows, "Steady channel between static levees", command="channel")
