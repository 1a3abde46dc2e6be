"""The ``retrogressive simulate2d`` command (registered in :mod:`retrogressive.cli.app`): a 2-D,
point-initiated failure (issue 12)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import click

from ..errors import ConfigError, SimulationBlowUp
from ..solver.problem import LIMITERS, VISCOUS_FORMS
from ..contract.clitypes import QuantityType
from ..contract.jsonout import json_stream
from ._common import ANGLE, DOMAIN_LENGTH, LENGTH, SIGNED_LENGTH, TIME, UnitCommand, display_degrees, is_own_law, json_record, \
    material_option, note_compiling, user_law_errors, bed_fields, check_source_values, release_case_fields


@click.command("simulate2d", cls=UnitCommand)
@click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--angle", type=ANGLE, default=None, help="Slope angle ζ in degrees, in (0, 90) [default: 27.5].")
@click.option("--h0", type=LENGTH, default=None, help="Static layer thickness, e.g. 1mm or '1 mm'; a bare number means "
              "mm [default: 1mm].")
@click.option("--length", type=DOMAIN_LENGTH, default=None,
              help="Plane length downslope WITH a unit, e.g. 60mm [default: 60mm].")
@click.option("--width", type=DOMAIN_LENGTH, default=None,
              help="Plane width across the slope WITH a unit, e.g. 30mm [default: 30mm]; the centreline is y = 0.")
@click.option("--cells-x", type=int, default=None, help="Cells downslope [default: 240, Δx = 0.25 mm].")
@click.option("--cells-y", type=int, default=None, help="Cells across the slope [default: 120, Δy = 0.25 mm].")
@click.option("--t-end", type=TIME, default=None, help="Simulated time, e.g. 0.35 or 350ms; a bare number means "
              "seconds [default: 0.35].")
@click.option("--perturbation", type=click.Choice(["point", "tap", "line", "none"]), default=None,
              help="point: grains removed from a disc of --radius (a probe); tap: the disc given a downslope "
                   "velocity; line: grains removed downslope of --position across the full width (the 1-D case); "
                   "none [default: point].")
@click.option("--position", type=DOMAIN_LENGTH, default=None,
              help="Downslope position of the disc centre or of the line, WITH a unit [default: 40mm].")
@click.option("--radius", type=DOMAIN_LENGTH, default=None, help="Disc radius WITH a unit [default: 2mm].")
@material_option(default=None)
@click.option("--backend", type=click.Choice(["numba", "numba-parallel", "numpy"]), default=None,
              help="Kernel backend [default: numba, one core; numba-parallel uses every core].")
@click.option("--cfl", type=float, default=None, help="Courant number in (0, 0.25] [default: 0.25].")
@click.option("--step-rule", type=click.Choice(["min", "harmonic"]), default=None,
              help="Time step: harmonic, dt (a_x/dx + a_y/dy) = 2 cfl, up to twice as long as min on a flow along one "
                   "axis, as safe (docs/explanation/time_step.md); min, dt = cfl min(dx/a_x, dy/a_y) [default: "
                   "harmonic].")
@click.option("--limiter", type=click.Choice(LIMITERS), default=None,
              help="Slope limiter: minmod, the generalised minmod of theta = 2 (MC); superbee, sharper shocks (14-17 % "
                   "lower L1(h) on the radial dam break at equal cells), as safe for h >= 0 "
                   "(docs/explanation/time_step.md) [default: minmod].")
@click.option("--source-flux", type=QuantityType("volume_flux", positive=True), default=None,
              help="A source of constant volume flux on the upslope side, WITH its unit (e.g. 0.5cm3/s), over the "
                   "gate --source-width x --source-centre; it enters as the steady uniform flow of its flux per unit "
                   "width (3.6), (3.9) unless --source-thickness is given.")
@click.option("--source-width", type=DOMAIN_LENGTH, default=None,
              help="Width of the source's gate across the slope, WITH a unit [default: the whole width].")
@click.option("--source-centre", type=SIGNED_LENGTH, default=None,
              help="y of the gate's centre, WITH a unit (may be negative or 0mm) [default: 0mm, the centreline].")
@click.option("--source-thickness", type=LENGTH, default=None,
              help="Thickness of the incoming flow (a bare number means mm) [default: the steady uniform flow's].")
@click.option("--source-cutoff", type=QuantityType("time", allow_zero=True), default=None,
              help="Time in seconds at which the source is shut (the side is then a closed wall) [default: never].")
@click.option("--release", type=click.Choice(["cap", "box"]), default=None,
              help="A finite volume placed at rest on the bed at t = 0 (Edwards et al. 2021): cap, a paraboloid of "
                   "--release-radius; box, a block of --release-length x --release-width. It is the run's "
                   "disturbance (the perturbation becomes none) and the outcome is the avalanche's: decays, grows, "
                   "steady or secondary (docs/explanation/erodible_layers.md).")
@click.option("--release-volume", type=QuantityType("volume", positive=True), default=None,
              help="The released volume WITH its unit, e.g. 0.2cm3 or 200mm3 (units m3, cm3, mm3).")
@click.option("--release-x", type=DOMAIN_LENGTH, default=None,
              help="Downslope position of the release's centre, WITH a unit [default: 15mm].")
@click.option("--release-y", type=SIGNED_LENGTH, default=None,
              help="Cross-slope position of the release's centre, WITH a unit (may be negative) [default: 0mm].")
@click.option("--release-radius", type=DOMAIN_LENGTH, default=None, help="Radius of a cap, WITH a unit.")
@click.option("--release-length", type=DOMAIN_LENGTH, default=None,
              help="Downslope length of a box, WITH a unit.")
@click.option("--release-width", type=DOMAIN_LENGTH, default=None, help="Cross-slope width of a box, WITH a unit.")
@click.option("--release-speed", type=QuantityType("speed", positive=True, allow_zero=True), default=None,
              help="Downslope speed of the release's grains at t = 0, a flowing release (e.g. 3cm/s; a bare number "
                   "means cm/s) [default: 0, at rest].")
@click.option("--bed", type=click.Choice(["bare", "layer", "hstop", "flow"]), default=None,
              help="What lies on the plane at t = 0: bare, layer (--h0), hstop (h_stop(angle)) or flow (the "
                   "source's steady flow over the gate's rows) [default: layer].")
@click.option("--viscous/--inviscid", "viscous", default=None,
              help="Add the 2-D depth-averaged viscous term (Baker, Barker & Gray 2016a; only for zeta1 < angle < "
                   "zeta2 of the hysteretic law), beyond the paper [default: inviscid, as the paper]. Verified: "
                   "its form is objective and reduces to the 1-D term. NOT verified: the 2-D tensor (D or its "
                   "deviator) and the overall factor of nu. It makes the front about 10 % faster; the output says "
                   "so (JSON: viscous_note).")
@click.option("--viscous-form", "viscous_form", type=click.Choice(VISCOUS_FORMS), default=None,
              help="Form of the 2-D viscous stress (docs/explanation/channel.md): symmetric, nu h^1.5 D; thin-film, "
                   "nu h^1.5 (D + tr(D) I)/2 (half the cross-slope shear). Needs the viscous term "
                   "[default: symmetric].")
@click.option("--out", type=click.Path(dir_okay=False), default="retrogressive-simulation2d.nc", show_default=True,
              help="netCDF file (h, u, v on (t, y, x), streamed to a temporary file and renamed when complete). "
                   "Checked before the run; an existing file is replaced only if retrogressive wrote it (else --force).")
@click.option("--force", is_flag=True, help="Replace --out (and its .partial.nc) even if another program wrote it.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON summary (SI units) and no progress bar.")
def simulate2d_command(config, angle, h0, length, width, cells_x, cells_y, t_end, perturbation, position, radius,
                       material, backend, cfl, step_rule, limiter, source_flux, source_width, source_centre, source_thickness,
                       source_cutoff, release, release_volume, release_x, release_y, release_radius, release_length,
                       release_width, release_speed, bed, viscous, viscous_form, out, force, as_json):
    """Simulate a failure of a static layer on a plane in 2-D (default: point-initiated, retrogressive).

    x points downslope from the closed upslope side, y across the slope.  CONFIG is an optional
    TOML file (docs/explanation/two_dimensional.md); options given here override it.  Paths inside CONFIG
    (material.file, layer.file) are read relative to CONFIG's folder; a config can name any file you
    can read, so run only configs you trust (docs/reference/security.md).  Domain lengths need a
    unit; only --h0 may be a bare number (mm).  With --json one object is printed: outcome
    (static, downslope, retrogressive, unsteady or spontaneous; with --release decays, grows, steady,
    secondary or undetermined), wave_speed (m/s, positive
    upslope), opening_angle_deg, mobilised_area (m²), mass_error, cells, steps, wall_time and more.
    Ctrl-C stops the run (exit status 130) and keeps what was written in OUT.partial.nc.
    """
    from ..cases2d import PointFailureCase, load_point_case, run_point_case
    from ..contract.guard import OutputLock, StopOnInterrupt, check_output_file, interrupt_once, interrupt_requested
    from ..io.material import resolve_material
    from ..solver2d import check_options_2d
    from .simulate import partial_path

    case = load_point_case(config) if config is not None else PointFailureCase()
    changes = {}
    if angle is not None:
        changes["zeta"] = angle
    if h0 is not None:
        if case.initial_thickness is not None:
            raise ConfigError("--h0 cannot change a thickness field read from a file (layer.file of the config)")
        changes["h0"] = h0
    for name, value in (("length", length), ("width", width), ("cells_x", cells_x), ("cells_y", cells_y)):
        if value is not None:
            if case.initial_thickness is not None:
                raise ConfigError(f"--{name.replace('_', '-')} cannot change the grid of a thickness field read "
                                  f"from a file (layer.file of the config)")
            changes[name] = value
    if t_end is not None:
        changes["t_end"] = t_end
    pert = case.perturbation
    if perturbation is not None:
        pert = replace(pert, kind=perturbation)
    if position is not None:
        pert = replace(pert, x=position)
    if radius is not None:
        pert = replace(pert, radius=radius)
    changes["perturbation"] = pert
    release_fields = release_case_fields(case, release, {
        "volume": release_volume, "x": release_x, "y": release_y, "radius": release_radius,
        "length": release_length, "width": release_width, "speed": release_speed}, dims=2)
    if release_fields:
        if perturbation is not None and perturbation != "none":
            raise ConfigError(f"--release is the run's disturbance; it takes no --perturbation {perturbation} "
                              f"(give --perturbation none or leave it out)")
        changes["perturbation"] = replace(pert, kind="none")
        changes.update(release_fields)
    law = resolve_material(material) if material is not None else case.friction
    changes["friction"] = law
    options = case.options
    if backend is not None:
        options = replace(options, backend=backend)
    if is_own_law(law) and options.backend != "numpy":
        note_compiling(law)
    if cfl is not None:
        if not cfl == cfl:
            raise ConfigError(f"--cfl {cfl!r} must be a number in (0, 0.25] (2-D)")
        options = replace(options, cfl=cfl)
    if step_rule is not None:
        options = replace(options, step_rule=step_rule)
    if limiter is not None:
        options = replace(options, limiter=limiter)
    if viscous is not None:
        options = replace(options, viscous=viscous)
    if viscous_form is not None:
        if not options.viscous:
            raise ConfigError(f"--viscous-form {viscous_form} needs the viscous term: add --viscous (or "
                              f"[numerics] viscous = true)")
        options = replace(options, viscous_form=viscous_form)
    check_options_2d(options)
    changes["options"] = options
    changes.update(_source_and_bed_2d(case, changes, source_flux=source_flux, source_width=source_width,
                                      source_centre=source_centre, source_thickness=source_thickness,
                                      source_cutoff=source_cutoff, bed=bed, h0_given=h0 is not None,
                                      release=changes.get("release", case.release)))
    with user_law_errors(material, changes["friction"]):  # a law of one's own that raises: one line, exit 2
        case = replace(case, **changes)
        case.problem  # validate the whole problem, and the initial state, before any work
        if case.options.viscous:
            from ..solver.viscous import viscous_coefficient

            viscous_coefficient(case.friction, case.zeta)  # nu is defined only for zeta1 < zeta < zeta2
        case.initial_state()
        out = check_output_file(out, force=force)
        partial = check_output_file(partial_path(out), force=force, what="--out (its .partial.nc)")

        with OutputLock(out), interrupt_once():
            try:
                # the command's process has no other thread using netCDF: the snapshots can be written by one
                result = run_point_case(case, out=out, partial=partial, progress=None if not as_json else False,
                                        extra_callbacks=(StopOnInterrupt(case.diagnostic_interval),),
                                        background_writes=True)
            except (SimulationBlowUp, KeyboardInterrupt) as exc:
                saved = getattr(exc, "partial_output", None)
                if saved is not None:
                    click.echo(f"the snapshots up to the last good state were saved to {saved}", err=True)
                elif isinstance(exc, KeyboardInterrupt):
                    click.echo("stopped before the first state was recorded; nothing to save", err=True)
                raise
            if interrupt_requested():  # a Ctrl-C whose exception was swallowed (e.g. inside Numba): honour it
                click.echo(f"interrupted after the run was complete; {out} holds the whole run", err=True)
                raise KeyboardInterrupt
        summary = result.summary()
        summary["angle_deg"] = display_degrees(angle) if angle is not None else display_degrees(case.zeta)
        if case.options.viscous:
            from ..solver2d.viscous import VERIFICATION

            summary["viscous_note"] = VERIFICATION
        if as_json:
            click.echo(json_record("simulate2d", summary, indent=None), file=json_stream())
        else:
            _print_summary(summary)


def _source_and_bed_2d(case, changes, *, source_flux, source_width, source_centre, source_thickness, source_cutoff,
                       bed, h0_given, release=None) -> dict:
    """The case fields of the 2-D --source-* and --bed options (issue 24), checked (one line, the bad value)."""
    from ..sources import Source

    out: dict = {}
    source = case.source
    shaping = {"width": source_width, "centre": None, "thickness": source_thickness, "cutoff": source_cutoff}
    if source_centre is not None:
        shaping["centre"] = source_centre
    if source_flux is None and source is None and any(v is not None for v in shaping.values()):
        raise ConfigError("--source-width, --source-centre, --source-thickness and --source-cutoff need --source-flux")
    check_source_values(source_flux, source_cutoff, flux_unit="m3/s", example="0.5cm3/s")
    if source_flux is not None or any(v is not None for v in shaping.values()):
        base = source if source is not None else Source(flux=source_flux)
        fields = {k: v for k, v in shaping.items() if v is not None}
        if source_flux is not None:
            fields["flux"] = source_flux
        source = replace(base, **fields)
        out["source"] = source
    out.update(bed_fields(case, changes, bed=bed, h0_given=h0_given, source=source, release=release))
    if source is not None:
        width = changes.get("width", case.width)
        source.gate(-0.5 * width, 0.5 * width)  # the gate lies on the plane
    return out


def _print_summary(s) -> None:
    def opt(value, scale, unit, digits=4, reason=None):
        if value is None:
            return f"none ({reason})" if reason else "n/a"
        return f"{value * scale:.{digits}g} {unit}"

    speed = opt(s["wave_speed"], 100, "cm/s", reason=s.get("wave_speed_reason"))
    if s["wave_speed"] is not None and s["exact_wave_speed_1d"]:
        speed += f"  ({s['wave_speed'] / s['exact_wave_speed_1d']:.3f} x the exact planar |u_w| " \
                 f"{s['exact_wave_speed_1d'] * 100:.4g} cm/s)"
    rows = [
        ("slope angle", f"{s['angle_deg']:.4g} deg"),
        ("static layer h0", f"{s['h0'] * 1e3:.4g} mm"),
        ("grid", f"{s['cells_x']} x {s['cells_y']} cells, dx = {s['dx'] * 1e3:.4g} mm, dy = {s['dy'] * 1e3:.4g} mm"),
        ("steps", str(s["steps"])),
        ("outcome", f"{s['outcome']}: {s['outcome_reason']}"),
        ("1-D prediction (sec. 5)", f"{s['predicted_outcome_1d']}: {s['predicted_reason_1d']}"),
        ("centreline upslope speed", speed),
        ("opening angle", opt(s["opening_angle_deg"], 1, "deg", reason=s.get("opening_angle_deg_reason"))),
        ("mobilised area", f"{s['mobilised_area'] * 1e6:.4g} mm^2"),
        ("relative mass balance error", f"{s['mass_error']:.2e}"),
        ("stepping wall time", f"{s['wall_time']:.3g} s ({s['cell_updates_per_second'] / 1e6:.3g} M cell-updates/s)"),
        ("output", s["output"]),
    ]
    if "source_flux" in s:
        deposit = opt(s.get("deposit_thickness"), 1e3, "mm", reason=s.get("deposit_thickness_reason"))
        if s.get("h_stop") is not None and s.get("deposit_thickness") is not None:
            deposit += f"  (h_stop {s['h_stop'] * 1e3:.4g} mm, h* {s['h_star'] * 1e3:.4g} mm)"
        cutoff = s.get("source_cutoff")
        cut = "never" if cutoff is None or cutoff == float("inf") or cutoff == "inf" else f"{cutoff:.4g} s"
        rows[2:2] = [
            ("bed", s["bed"]),
            ("source", f"{s['source_flux'] * 1e6:.4g} cm3/s over y in [{s['source_gate'][0] * 1e3:.4g}, "
                       f"{s['source_gate'][1] * 1e3:.4g}] mm as h = {s['source_thickness'] * 1e3:.4g} mm, "
                       f"u = {s['source_velocity'] * 100:.4g} cm/s; cut off: {cut}"),
            ("deposit thickness", deposit),
            ("deposition front speed", opt(s.get("deposition_front_speed"), 100, "cm/s",
                                           reason=s.get("deposition_front_speed_reason"))),
        ]
    if "release" in s:
        rows[2:2] = [
            ("bed", s["bed"]),
            ("release", f"{s['release']} of {s['release_volume'] * 1e9:.4g} mm3 at x = {s['release_x'] * 1e3:.4g} mm, "
                        f"y = {s['release_y'] * 1e3:.4g} mm, peak {s['release_peak_thickness'] * 1e3:.4g} mm"),
            ("moving volume", f"peak {s['moving_volume_peak'] * 1e9:.4g} mm3; late window "
                              f"{opt(s['moving_volume_start'], 1e9, 'mm3')} -> {opt(s['moving_volume_end'], 1e9, 'mm3')}"),
            ("avalanche front speed", opt(s["avalanche_front_speed"], 100, "cm/s",
                                          reason=s.get("avalanche_front_speed_reason"))),
            ("deposit", f"largest rise {s['deposit_rise_max'] * 1e3:.4g} mm, deepest erosion "
                        f"{s['deposit_erosion_max'] * 1e3:.4g} mm"),
        ]
    if s.get("viscous_note"):
        rows.append(("viscous", s["viscous_note"]))
    width = max(len(k) for k, _ in rows)
    for key, text in rows:
        click.echo(f"{key:<{width}}  {text}")
