"""The ``retrogressive simulate`` command (registered in :mod:`retrogressive.cli.app`)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import click

from ..errors import ConfigError, SimulationBlowUp
from ..contract.clitypes import QuantityType
from ..contract.jsonout import json_stream
from ._common import ANGLE, DOMAIN_LENGTH, LENGTH, TIME, UnitCommand, display_degrees, is_own_law, json_record, \
    material_option, note_compiling, user_law_errors, bed_fields, check_source_values, release_case_fields


@click.command("simulate", cls=UnitCommand)
@click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--angle", type=ANGLE, default=None, help="Slope angle ζ in degrees, in (0, 90) [default: 27.5].")
@click.option("--h0", type=LENGTH, default=None, help="Static layer thickness, e.g. 1mm, '1 mm' or 0.001m; a bare "
              "number means mm (thicknesses only) [default: 1mm].")
@click.option("--length", "length", type=DOMAIN_LENGTH, default=None,
              help="Chute length WITH a unit, e.g. 100mm or 0.1m (a bare number is refused) [default: 100mm].")
@click.option("--layer-end", type=DOMAIN_LENGTH, default=None,
              help="Where the static layer ends, WITH a unit (e.g. 60mm) [default: 60mm]; it must not lie beyond "
                   "the chute; equal to --length fills the chute.")
@click.option("--cells", type=int, default=None, help="Number of grid cells [default: 2000, Δx = 0.05 mm].")
@click.option("--t-end", type=TIME, default=None, help="Simulated time, e.g. 0.6 or 600ms; a bare number means "
              "seconds [default: 0.6].")
@click.option("--perturbation", type=click.Choice(["none", "ruler", "tap", "bump"]), default=None,
              help="How the layer is disturbed [default: none: the layer end itself, where the grains were swept away].")
@material_option(default=None)
@click.option("--kappa", type=float, default=None, help="Override κ of the intermediate regime (3.7).")
@click.option("--beta-star", type=float, default=None, help="Override β*.")
@click.option("--backend", type=click.Choice(["numba", "numba-parallel", "numpy"]), default=None,
              help="Kernel backend [default: numba, one core].")
@click.option("--preset", type=click.Choice(["default", "paper"]), default=None,
              help="Numerical configuration by name: 'paper' = KT, conservative minmod, CFL 1/4 (Russell et al. "
                   "2019, §4); 'default' = central-upwind, primitive reconstruction, θ = 2, CFL 1/2, the fastest "
                   "that passes every verification test. --scheme, --reconstruction, --cfl, --limiter-theta "
                   "override it.")
@click.option("--scheme", type=click.Choice(["kt", "central-upwind"]), default=None,
              help="Numerical flux [default: central-upwind].")
@click.option("--reconstruction", type=click.Choice(["primitive", "conservative"]), default=None,
              help="Variables limited: h and ū (primitive) or h and hū (conservative, θ = 1 only) [default: primitive].")
@click.option("--cfl", type=float, default=None, help="Courant number in (0, 0.5] [default: 0.5].")
@click.option("--limiter-theta", type=float, default=None,
              help="θ of the generalised minmod limiter in [1, 2]: 1 = minmod, 2 = monotonised central [default: 2].")
@click.option("--source-flux", type=QuantityType("area_flux", positive=True), default=None,
              help="A source of constant flux per unit width at the upslope end, WITH its unit (e.g. 0.12cm2/s, "
                   "1.2e-5m2/s); it enters as the steady uniform flow of that flux (3.6), (3.9) unless "
                   "--source-thickness is given. Replaces the closed upslope wall.")
@click.option("--source-thickness", type=LENGTH, default=None,
              help="Thickness of the incoming flow (a bare number means mm) [default: the steady uniform flow's].")
@click.option("--source-cutoff", type=QuantityType("time", allow_zero=True), default=None,
              help="Time in seconds at which the source is shut (the upslope end is then a closed wall); the JSON "
                   "then gives deposit_thickness [default: never].")
@click.option("--bed", type=click.Choice(["bare", "layer", "hstop", "flow"]), default=None,
              help="What lies on the plane at t = 0: bare (nothing), layer (a static layer --h0 up to --layer-end), "
                   "hstop (a static layer of h_stop(angle)), flow (the source's steady flow filling the chute) "
                   "[default: layer, with --h0's default].")
@click.option("--release", type=click.Choice(["box", "cap"]), default=None,
              help="A finite volume per unit width placed at rest on the bed at t = 0 (Edwards et al. 2021): box, a "
                   "block of --release-length; cap, a parabola of half-length --release-radius. It is the run's "
                   "disturbance (the perturbation is none; the layer fills the chute unless --layer-end is given) "
                   "and the outcome is the avalanche's: decays, grows, steady or secondary "
                   "(docs/explanation/erodible_layers.md).")
@click.option("--release-volume", type=QuantityType("area", positive=True), default=None,
              help="The released volume per unit width WITH its unit, e.g. 20mm2 or 0.2cm2 (units m2, cm2, mm2).")
@click.option("--release-x", type=DOMAIN_LENGTH, default=None,
              help="Position of the release's centre, WITH a unit [default: 15mm].")
@click.option("--release-length", type=DOMAIN_LENGTH, default=None, help="Length of a box, WITH a unit.")
@click.option("--release-radius", type=DOMAIN_LENGTH, default=None, help="Half-length of a cap, WITH a unit.")
@click.option("--release-speed", type=QuantityType("speed", positive=True, allow_zero=True), default=None,
              help="Downslope speed of the release's grains at t = 0, a flowing release (e.g. 3cm/s; a bare number "
                   "means cm/s) [default: 0, at rest].")
@click.option("--viscous/--inviscid", "viscous", default=None,
              help="Add the depth-averaged viscous term of Gray & Edwards (2014), beyond the paper [default: "
                   "inviscid, as the paper]. Verified: its form and nu's dependence on the angle and the law. NOT "
                   "verified: the overall factor of nu (up to 4x). It makes the fig. 7 wave about 11 % faster; the "
                   "output says so (JSON: viscous_note).")
@click.option("--out", "out", type=click.Path(dir_okay=False), default="retrogressive-simulation.nc",
              show_default=True, help="netCDF file to write (atomically). Checked before the run; an existing file "
                                      "is replaced only if retrogressive wrote it (else give --force).")
@click.option("--force", is_flag=True, help="Replace --out (and its .partial.nc) even if another program wrote it.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON summary (SI units) and no progress bar.")
def simulate_command(config, angle, h0, length, layer_end, cells, t_end, perturbation, material, kappa, beta_star,
                     backend, preset, scheme, reconstruction, cfl, limiter_theta, source_flux, source_thickness,
                     source_cutoff, bed, release, release_volume, release_x, release_length, release_radius, release_speed,
                     viscous,
                     out, force, as_json):
    """Simulate a retrogressive failure (default: the paper's fig. 7) and write a netCDF file.

    CONFIG is an optional TOML file (see docs/reference/configuration.md); options given on the command
    line override it.  Paths inside CONFIG (material.file) are read relative to CONFIG's folder; a
    config can name any file you can read, so run only configs you trust (docs/reference/security.md).
    Domain lengths (--length, --layer-end) need a unit (mm, cm, m, um); only
    the thickness --h0 may be a bare number, meaning millimetres.  Angles are in degrees, times
    in seconds.  Ctrl-C stops the run (exit status 130) and saves the last good state to
    OUT.partial.nc; a second run with the same --out while one is running fails at once.
    """
    from ..cases import FailureCase, run_case
    from ..io.material import resolve_material
    from ..solver.stepper import check_backend_supports
    from ..contract.guard import OutputLock, StopOnInterrupt, check_output_file, interrupt_once, interrupt_requested
    from ..io import load_config, write_netcdf

    case = load_config(config) if config is not None else FailureCase()
    changes = {}
    if angle is not None:
        changes["zeta"] = angle
    if h0 is not None:
        changes["h0"] = h0
    if length is not None:
        changes["length"] = length
    if layer_end is not None:
        changes["layer_end"] = layer_end
    release_fields = release_case_fields(case, release, {"volume": release_volume, "x": release_x,
                                                        "length": release_length, "radius": release_radius,
                                                        "speed": release_speed}, dims=1)
    if release_fields:
        if perturbation is not None and perturbation != "none":
            raise ConfigError(f"--release is the run's disturbance; it takes no --perturbation {perturbation} "
                              f"(give --perturbation none or leave it out)")
        changes.update(release_fields)
        if layer_end is None and case.release is None:
            changes["layer_end"] = changes.get("length", case.length)  # the layer fills the chute
    chute, end = changes.get("length", case.length), changes.get("layer_end", case.layer_end)
    if (bed or case.bed) in ("bare", "flow") and layer_end is None:
        end = changes["layer_end"] = chute  # no layer: its end is moot, the chute's
    if end > chute:
        given = "--layer-end" if layer_end is not None else "the layer end"
        raise ConfigError(f"{given} {end * 1e3:g} mm lies beyond the chute end --length {chute * 1e3:g} mm; "
                          f"give --layer-end <= --length ({chute * 1e3:g}mm fills the chute)")
    if cells is not None:
        changes["cells"] = cells
    if t_end is not None:
        changes["t_end"] = t_end
    if perturbation is not None:
        changes["perturbation"] = replace(case.perturbation, kind=perturbation)
    law = case.friction
    if material is not None:
        law = resolve_material(material)
    if kappa is not None or beta_star is not None:
        if not hasattr(law, "replace"):
            raise ConfigError("--kappa and --beta-star need the hysteretic friction law")
        law = law.replace(**{k: v for k, v in (("kappa", kappa), ("beta_star", beta_star)) if v is not None})
    changes["friction"] = law
    changes["options"] = _solver_options(case.options, preset=preset, backend=backend, scheme=scheme,
                                         reconstruction=reconstruction, cfl=cfl, limiter_theta=limiter_theta)
    if is_own_law(law) and changes["options"].backend != "numpy":
        note_compiling(law)
    if viscous is not None:
        changes["options"] = replace(changes["options"], viscous=viscous)
    changes.update(source_and_bed(case, changes, source_flux=source_flux, source_thickness=source_thickness,
                                  source_cutoff=source_cutoff, bed=bed, h0_given=h0 is not None,
                                  release=changes.get("release", case.release)))
    with user_law_errors(material, changes["friction"]):  # a law of one's own that raises: one line, exit 2
        case = replace(case, **changes)
        check_backend_supports(case.options.backend, case.friction)
        case.problem  # validate the whole problem before any work
        if case.release is not None:
            case.initial_state()  # the release lies on the chute
        if case.options.viscous:
            from ..solver.viscous import viscous_coefficient

            viscous_coefficient(case.friction, case.zeta)  # nu is defined only for zeta1 < zeta < zeta2
        out = check_output_file(out, force=force)  # ... and the targets
        partial = check_output_file(partial_path(out), force=force, what="--out (its .partial.nc)")

        with OutputLock(out), interrupt_once():
            try:
                result = run_case(case, progress=None if not as_json else False,
                                  extra_callbacks=(StopOnInterrupt(case.diagnostic_interval),))
            except (SimulationBlowUp, KeyboardInterrupt) as exc:
                _save_partial(case, getattr(exc, "partial_recorders", None), partial, exc)
                raise
            except (Exception, SystemExit) as exc:  # a law of one's own that raised: keep what was computed
                if is_own_law(case.friction):
                    _save_partial(case, getattr(exc, "partial_recorders", None), partial, exc)
                raise
            write_netcdf(result.content, out)
            if interrupt_requested():  # a Ctrl-C whose exception was swallowed (e.g. inside Numba): honour it
                click.echo(f"interrupted after the run was complete; {out} holds the whole run", err=True)
                raise KeyboardInterrupt
        summary = result.summary() | {"output": str(out)}
        summary["angle_deg"] = display_degrees(angle) if angle is not None else summary["angle_deg"]
        if case.options.viscous:
            from ..solver.viscous import VERIFICATION

            summary["viscous_note"] = VERIFICATION
        if as_json:
            click.echo(json_record("simulate", summary, indent=None), file=json_stream())
        else:
            _print_summary(summary)


def source_and_bed(case, changes, *, source_flux, source_thickness, source_cutoff, bed, h0_given,
                   release=None) -> dict:
    """The case fields of --source-* and --bed (issue 24), checked: one line naming the bad value."""
    from ..sources import Source

    out: dict = {}
    source = case.source
    if source_flux is None and (source_thickness is not None or source_cutoff is not None) and source is None:
        raise ConfigError("--source-thickness and --source-cutoff need --source-flux (a source to shape or shut)")
    check_source_values(source_flux, source_cutoff, flux_unit="m2/s", example="0.12cm2/s")
    if source_flux is not None or source_thickness is not None or source_cutoff is not None:
        base = source if source is not None else Source(flux=source_flux)
        source = replace(base, **{k: v for k, v in (("flux", source_flux), ("thickness", source_thickness),
                                                    ("cutoff", source_cutoff)) if v is not None})
        out["source"] = source
    out.update(bed_fields(case, changes, bed=bed, h0_given=h0_given, source=source, release=release))
    if source is not None:
        # the incoming flow exists (a flux above q*, an angle with a steady flow)
        source.state(changes.get("friction", case.friction), changes.get("zeta", case.zeta))
    return out


def _solver_options(options, *, preset, **overrides):
    """The config's solver options, replaced by ``preset`` if given, then the options given on the command line."""
    from ..solver import SolverOptions

    if preset is not None:
        options = SolverOptions.preset(preset, dry_thickness=options.dry_thickness,
                                       release_scale=options.release_scale, backend=options.backend)
    given = {k: v for k, v in overrides.items() if v is not None}
    for name, flag, valid in (("cfl", "--cfl", "(0, 0.5]"), ("limiter_theta", "--limiter-theta", "[1, 2]")):
        if name in given and not (given[name] == given[name]):
            raise ConfigError(f"{flag} {given[name]!r} must be a number in {valid}")
    return replace(options, **given)


def partial_path(out: Path) -> Path:
    """Where a stopped run saves its last good state: ``NAME.partial.nc`` beside ``out``."""
    return out.with_name(out.stem + ".partial.nc")


def _save_partial(case, recorders, partial: Path, exc: BaseException) -> None:
    """Write what was computed up to the last good state to ``partial`` (never over the output).

    Runs with SIGINT and SIGTERM held back, so that repeated Ctrl-C cannot lose the file.
    """
    from ..cases import partial_dataset
    from ..io import deferred_interrupts, write_netcdf

    with deferred_interrupts():
        snapshots, track = recorders if recorders is not None else (None, None)
        if snapshots is None or not snapshots.times:
            click.echo("stopped before the first state was recorded; nothing to save", err=True)
            return
        status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "blew_up"
        ds = partial_dataset(case, snapshots, track, status)
        write_netcdf(ds, partial)
        t_last = snapshots.times[-1]
        click.echo(f"the last good state (t = {t_last:.4g} s) was saved to {partial}", err=True)


def _print_summary(s) -> None:
    def value(key, scale, unit, digits=4):
        v = s.get(key)
        return "n/a" if v is None else f"{v * scale:.{digits}g} {unit}"

    def with_reason(text, reason_key):
        reason = s.get(reason_key)
        return f"none ({reason})" if text == "n/a" and reason else text

    exact = s.get("exact_wave_speed")
    speed = with_reason(value("wave_speed", 100, "cm/s"), "wave_speed_reason")
    if exact is not None and s.get("wave_speed") is not None:
        speed += f"  (exact {exact * 100:.4g} cm/s, {100 * (s['wave_speed'] / exact - 1):+.2f} %)"
    elif exact is not None:
        speed += f"  (exact {exact * 100:.4g} cm/s)"
    h_inf = with_reason(value("h_inf", 1e3, "mm"), "h_inf_reason")
    if s.get("exact_h_inf") is not None:
        h_inf += f"  (exact {s['exact_h_inf'] * 1e3:.4g} mm)"
    u_inf = value("u_inf", 100, "cm/s")
    if s.get("exact_u_inf") is not None and u_inf != "n/a":
        u_inf += f"  (exact {s['exact_u_inf'] * 100:.4g} cm/s)"
    bounds = (f"{value('h0_min', 1e3, 'mm')} <= h0 < {value('h_start', 1e3, 'mm')}"
              if s.get("h0_min") is not None else "n/a")
    rows = [
        ("slope angle", f"{s['angle_deg']:.4g} deg"),
        ("static layer h0", f"{s['h0'] * 1e3:.4g} mm  (waves exist for {bounds})"),
        ("cells, dx", f"{s['cells']}, {s['dx'] * 1e3:.4g} mm"),
        ("steps", f"{s['steps']}"),
        ("outcome", f"{s['outcome']}: {s['outcome_reason']}"),
        ("predicted outcome (sec. 5)", f"{s['predicted_outcome']}: {s['predicted_reason']}"),
        ("retrogression speed |u_w|", speed),
        ("downstream thickness h_inf", h_inf),
        ("downstream velocity u_inf", u_inf),
        ("surface velocity u_s (4.2)", value("surface_speed", 100, "cm/s")),
        ("relative mass balance error", f"{s['mass_error']:.2e}"),
        ("stepping wall time", f"{s['wall_time']:.3g} s ({s['cell_updates_per_second'] / 1e6:.3g} M cell-updates/s)"),
        ("output", s["output"]),
    ]
    if "release" in s:
        rows[2:2] = [
            ("bed", s["bed"]),
            ("release", f"{s['release']} of {s['release_volume_per_width'] * 1e6:.4g} mm2 per unit width at x = "
                        f"{s['release_x'] * 1e3:.4g} mm, peak {s['release_peak_thickness'] * 1e3:.4g} mm"),
            ("avalanche front speed", value("avalanche_front_speed", 100, "cm/s")),
            ("deposit", f"largest rise {s['deposit_rise_max'] * 1e3:.4g} mm, deepest erosion "
                        f"{s['deposit_erosion_max'] * 1e3:.4g} mm"),
        ]
    if "source_flux_per_width" in s:
        deposit = with_reason(value("deposit_thickness", 1e3, "mm"), "deposit_thickness_reason")
        if s.get("h_stop") is not None and s.get("deposit_thickness") is not None:
            deposit += (f"  (h_stop {s['h_stop'] * 1e3:.4g} mm, h* {s['h_star'] * 1e3:.4g} mm; "
                        f"deposit / h_stop = {s['deposit_thickness'] / s['h_stop']:.4g})")
        cutoff = s.get("source_cutoff")
        cut = "never" if cutoff is None or cutoff == float("inf") or cutoff == "inf" else f"{cutoff:.4g} s"
        rows[2:2] = [
            ("bed", s["bed"]),
            ("source", f"{s['source_flux_per_width'] * 1e4:.4g} cm2/s as h = {s['source_thickness'] * 1e3:.4g} mm, "
                       f"u = {s['source_velocity'] * 100:.4g} cm/s; cut off: {cut}"),
            ("deposit thickness", deposit),
            ("deposition front speed", with_reason(value("deposition_front_speed", 100, "cm/s"),
                                                   "deposition_front_speed_reason")),
        ]
    if s["outcome"] != s["predicted_outcome"] and s["predicted_outcome"] is not None and "release" not in s:
        rows.insert(6, ("note", "the simulated outcome differs from the exact prediction"))
    if s.get("viscous_note"):  # the exact solution of sec. 5 is inviscid
        rows.append(("viscous", s["viscous_note"]))
    width = max(len(k) for k, _ in rows)
    for key, text in rows:
        click.echo(f"{key:<{width}}  {text}")
