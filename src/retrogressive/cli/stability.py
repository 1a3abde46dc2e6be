"""``retrogressive stability``: linear stability of a steady uniform flow (see :mod:`retrogressive.exact.stability`)."""

from __future__ import annotations

import math

import click

from ..friction import HystereticFriction
from ._common import UnitCommand, ANGLE, DOMAIN_LENGTH, LENGTH, display_degrees, emit, fmt_cm_s, fmt_deg, fmt_mm, json_option, \
    law_options, law_summary


def _fmt(value, unit: str, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or not math.isfinite(value):
        return "none"
    return f"{value * scale:.{digits}g} {unit}"


@click.command("stability", cls=UnitCommand)
@click.option("--angle", type=ANGLE, required=True, help="Slope angle zeta in degrees, in (zeta1, zeta2) of the law.")
@click.option("--h", "h", type=LENGTH, required=True,
              help="Thickness of the steady uniform flow, e.g. 2mm; a bare number means mm.")
@click.option("--viscous", is_flag=True, help="Include the depth-averaged viscous term d/dx(nu h^3/2 du/dx).")
@click.option("--wavelength", type=DOMAIN_LENGTH, default=None,
              help="Wavelength (with unit, e.g. 5cm) for the growth rate [default: the most unstable one].")
@law_options
@json_option
def stability_command(angle: float, h: float, viscous: bool, wavelength: float | None, law: HystereticFriction,
                      material: str, as_json: bool) -> None:
    """Linear stability of the steady uniform flow of thickness h (dispersion relation in docs/explanation/stability.md)."""
    from ..errors import NoSteadyFlow
    from ..exact.stability import stability_summary

    try:
        data = stability_summary(law, angle, h, viscous=viscous, wavelength=wavelength)
    except NoSteadyFlow as exc:  # an answer (no such flow), not bad input: null with the reason, exit status 0
        _no_steady_flow(law, material, angle, h, viscous, wavelength, " ".join(str(exc).split()), as_json)
        return
    data.update(angle_deg=display_degrees(angle), viscous=viscous, **law_summary(law, material))
    rows = [
        ("material", f"{material} (kappa = {law.kappa:g}, beta* = {law.beta_star:g})"),
        ("slope angle", fmt_deg(angle, 3)),
        ("uniform flow", f"h = {fmt_mm(h)}, u = {fmt_cm_s(data['u'])}, Fr = {data['Fr']:.4f} ({data['regime']} regime)"),
        ("critical Froude number", f"{data['Fr_critical']:.6g}"),
        ("unstable", "yes" if data["unstable"] else "no"),
        ("growth rate", _fmt(data["growth_rate"], "1/s")
         + (f" at wavelength {wavelength * 1e2:.4g} cm" if wavelength is not None else "")),
        ("most unstable wavelength", _fmt(data["most_unstable_wavelength"], "cm", 1e2)),
        ("cutoff wavenumber", _fmt(data["cutoff_wavenumber"], "1/m")),
        ("cutoff frequency", _fmt(data["cutoff_frequency"], "Hz")),
    ]
    if data["note"]:
        rows.append(("note", str(data["note"])))
    emit(data, as_json, rows, "Linear stability of a steady uniform flow" + (" (viscous)" if viscous else " (inviscid)"),
         "stability")


NO_FLOW_KEYS = ("Fr", "Fr_critical", "unstable", "growth_rate", "most_unstable_wavelength", "cutoff_wavenumber",
                "cutoff_frequency", "phase_speed", "u", "regime", "nu", "h_star")


def _no_steady_flow(law, material: str, angle: float, h: float, viscous: bool, wavelength: float | None, reason: str,
                    as_json: bool) -> None:
    """No steady uniform flow of thickness h at this angle: every property of the flow is null with the reason (JSON)
    or "none" (table), exit status 0, as ``wave`` answers for a layer without a wave."""
    data: dict = {key: None for key in NO_FLOW_KEYS}
    for key in NO_FLOW_KEYS:
        data[f"{key}_reason"] = reason
    data["h_star"] = float(law.h_star(angle))  # NoSteadyFlow comes only inside (zeta1, zeta2), where h* exists
    del data["h_star_reason"]
    data.update(h=h, wavelength=wavelength, note=reason, angle_deg=display_degrees(angle), viscous=viscous,
                **law_summary(law, material))
    rows = [("material", f"{material} (kappa = {law.kappa:g}, beta* = {law.beta_star:g})"),
            ("slope angle", fmt_deg(angle, 3)), ("uniform flow", f"h = {fmt_mm(h)}: none"), ("note", reason)]
    emit(data, as_json, rows, "No steady uniform flow" + (" (viscous)" if viscous else " (inviscid)"), "stability")
