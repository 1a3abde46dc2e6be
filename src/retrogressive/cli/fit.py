"""``retrogressive fit DATA.csv``: fit a material to measured h_stop/h_start, wave and failure points."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..contract.jsonout import complete_reasons, json_stream, to_json
from ._common import UnitCommand, json_safe, material_option


def _fmt(value: float, unit: str) -> str:
    if not math.isfinite(value):
        return "n/a"
    digits = 4 if unit == "mm" else (3 if unit == "deg" else 4)
    return f"{value:.{digits}f}" if unit in ("deg", "mm") else f"{value:.{digits}g}"


@click.command("fit", cls=UnitCommand)
@click.argument("data_file", metavar="DATA.csv", type=click.Path(dir_okay=False))
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="Write the fitted material file (a [material] table, degrees and mm) here, atomically. Its folder "
                   "must exist; an existing file is replaced only if retrogressive wrote it (else --force).")
@click.option("--force", is_flag=True, help="Replace --out and the --plot figures even if another program wrote them.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False), default=None,
              help="Draw one figure per kind of data into this folder (fit_stop_start, fit_failure, fit_wave; .png "
                   "and .pdf). The folder is made if its parent exists.")
@click.option("--bootstrap", type=click.IntRange(0, 10000), default=0, show_default=True,
              help="Also estimate the uncertainties from this many bootstrap resamples of the rows of each kind.")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True, help="Random seed of the bootstrap.")
@click.option("--name", default=None, help="Name of the fitted material [default: the CSV file's stem].")
@material_option()
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (estimates, residuals, notes): SI values (L in m, "
              "speeds in m/s) except keys ending in _deg (degrees); see `retrogressive schema fit`.")
def fit_command(data_file: str, out: str | None, force: bool, plot_dir: str | None, bootstrap: int, seed: int,
                name: str | None, material: str, as_json: bool) -> None:
    """Fit the friction law (3.6)-(3.8) to measurements in DATA.csv.

    The CSV has the columns kind,angle_deg,h_mm,speed_cm_s,observed.  stop and start points
    fit zeta1, zeta2, zeta3 and L (3.10)-(3.11); stop points alone fit zeta1, zeta2 and L and
    leave zeta3 unconstrained; wave points (|u_w| in cm/s on a layer h_mm) fit beta* and kappa;
    failure points (observed yes/no) bound beta* through h0_min (5.19).  Parameters the data do
    not constrain (beta always) come from --material, the base law.  Each estimate is printed in
    degrees or mm with its one-sigma error and 95 % interval; the residuals follow.
    """
    from ..errors import ConfigError
    from ..fitting_data import load_material_data
    from ..friction import HystereticFriction
    from ..io.material import material_toml, resolve_material, write_material
    from ..material_fit import fit_material

    data = load_material_data(data_file)
    base = resolve_material(material)
    if not isinstance(base, HystereticFriction):
        raise ConfigError(f"--material {material!r}: the base law of a fit must be a preset or a FILE.toml")
    from ..contract.guard import check_output_dir, check_output_file

    if out is not None:
        check_output_file(out, force=force, what="--out")
    if plot_dir is not None:
        check_output_dir(plot_dir, what="--plot", create=False)
        if Path(plot_dir).is_dir():  # figures of another program under our names are not replaced either
            for stem in ("fit_stop_start", "fit_failure", "fit_wave"):
                for suffix in (".png", ".pdf"):
                    check_output_file(Path(plot_dir) / (stem + suffix), force=force, what="--plot")
    result = fit_material(data, base=base, name=name or Path(data_file).stem, bootstrap=bootstrap, seed=seed)
    comments = {e.name: (f"+/- {_fmt(e.sigma, e.unit)} (1 sigma), 95% [{_fmt(e.ci_low, e.unit)}, "
                         f"{_fmt(e.ci_high, e.unit)}]" if math.isfinite(e.sigma) else e.method)
                for e in result.estimates.values()}
    written = []
    if out is not None:
        header = f"Fitted by `retrogressive fit {data_file}` (base law {base.name}).\n" + "\n".join(result.notes)
        written.append(str(write_material(result.law, out, comments=comments, header=header)))
    if plot_dir is not None:
        from ..figures.fit_figures import draw_fit_figures

        written += [str(p) for p in draw_fit_figures(result, Path(plot_dir))]
    if as_json:
        payload = si_fit(result.to_dict(), bootstrap)
        payload["files"] = written
        payload["material_toml"] = material_toml(result.law)
        click.echo(to_json(complete_reasons(json_safe(payload))), file=json_stream())
        return
    click.echo(f"Fit of {data.source}: " + ", ".join(f"{data.count(k)} {k}" for k in ("stop", "start", "wave", "failure")))
    click.echo(f"  {'parameter':<10} {'value':>10} {'1 sigma':>10}   {'95% interval':<24} method")
    for e in result.estimates.values():
        interval = f"[{_fmt(e.ci_low, e.unit)}, {_fmt(e.ci_high, e.unit)}]" if math.isfinite(e.ci_low) else ""
        boot = (f"; bootstrap sigma {_fmt(e.bootstrap_sigma, e.unit)}, 95% [{_fmt(e.bootstrap_low, e.unit)}, "
                f"{_fmt(e.bootstrap_high, e.unit)}]" if math.isfinite(e.bootstrap_sigma) else "")
        click.echo(f"  {e.name:<10} {_fmt(e.value, e.unit):>10} {_fmt(e.sigma, e.unit):>10}   {interval:<24} "
                   f"{e.method}{boot}")
    if result.failure is not None:
        f = result.failure
        click.echo(f"  failure points: beta* in ({f['beta_star_low']:.4g}, {f['beta_star_high']:.4g}], "
                   f"{f['misclassified']} misclassified, {f['informative_points']} informative")
    click.echo("Residuals (data - model):")
    for r in result.residuals:
        if r["kind"] in ("stop", "start"):
            text = f"{r['residual_deg']:+.3f} deg (model angle {r['model_angle_deg']:.3f} deg)"
        elif r["kind"] == "wave":
            text = f"{r['residual_cm_s']:+.3f} cm/s (model |u_w| {r['model_speed_cm_s']:.3f} cm/s)"
        else:
            text = f"observed {'yes' if r['observed'] else 'no'}, predicted {'yes' if r['predicted'] else 'no'}" + (
                "" if r["agrees"] else "  <- disagrees")
        click.echo(f"  row {r['row']:>4} {r['kind']:<7} {r['angle_deg']:7.3f} deg {r['h_mm']:7.4f} mm  {text}")
    for note in result.notes:
        click.echo(f"note: {note}")
    for path in written:
        click.echo(f"wrote {path}")


_SI = {"mm": ("m", 1e-3), "deg": ("deg", 1.0), "": ("1", 1.0)}
_ROW_KEYS = {"h_mm": ("h", 1e-3), "speed_cm_s": ("speed", 1e-2), "model_speed_cm_s": ("model_speed", 1e-2),
             "residual_cm_s": ("residual_speed", 1e-2)}


def si_fit(payload: dict, bootstrap: int) -> dict:
    """The fit's record in the --json conventions: SI (L in m, speeds in m/s) except ``_deg`` keys, reasons for nulls."""
    import math

    estimates = {}
    for e in payload["estimates"].values():
        unit, scale = _SI.get(e["unit"], (e["unit"], 1.0))
        name = "L" if e["name"] == "L_mm" else e["name"]
        row = {"name": name, "unit": unit}
        for key, value in e.items():
            if key in ("name", "unit"):
                continue
            row[key] = value * scale if isinstance(value, float) and key != "method" else value
        for key in ("sigma", "ci_low", "ci_high"):
            if not (isinstance(row.get(key), float) and math.isfinite(row[key])):
                row[f"{key}_reason"] = e["method"]
        for key in ("bootstrap_sigma", "bootstrap_low", "bootstrap_high"):
            if not (isinstance(row.get(key), float) and math.isfinite(row[key])):
                row[f"{key}_reason"] = ("no bootstrap asked (--bootstrap 0)" if bootstrap == 0
                                        else f"not bootstrapped: {e['method']}")
        estimates[name] = row
    residuals = []
    for r in payload["residuals"]:
        row = {}
        for key, value in r.items():
            if key in _ROW_KEYS:
                new, scale = _ROW_KEYS[key]
                row[new] = value * scale if isinstance(value, float) else value
            elif key == "angle_deg" and isinstance(value, float):
                row[key] = float(f"{value:.12g}")  # the degrees of the CSV, not a round trip through radians
            else:
                row[key] = value
        if r.get("kind") == "wave" and not (isinstance(row.get("model_speed"), float) and math.isfinite(row["model_speed"])):
            row["model_speed_reason"] = row["residual_speed_reason"] = \
                "the fitted law has no retrogressive wave at this angle and thickness (5.18)-(5.19)"
        residuals.append(row)
    out = dict(payload, estimates=estimates, residuals=residuals)
    out["points_by_kind"] = out.pop("points")
    if out.get("failure_interval") is None:
        out["failure_interval_reason"] = "the data have no failure points"
    return out
