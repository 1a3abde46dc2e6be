"""The ``retrogressive sweep`` command (registered in :mod:`retrogressive.cli.app`)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import click

from ..errors import ConfigError
from ..contract.clitypes import QuantityText
from ._common import TIME, UnitCommand, emit, fmt_cm_s, fmt_mm, material_option

DEFAULT_ANGLES = "24:30:13"
DEFAULT_H0 = "0.4mm:1.6mm:13"


@click.command("sweep", cls=UnitCommand)
@click.argument("config", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--angles", default=None, metavar="START:STOP:N",
              help=f"Slope angles in degrees, N points from START to STOP (both included), or one angle "
                   f"[default: {DEFAULT_ANGLES}].")
@click.option("--h0", "h0", type=QuantityText("thickness", "START:STOP:N"), default=None,
              help=f"Static layer thicknesses, N points from START to STOP, e.g. 0.4mm:1.6mm:13 (a bare number means "
                   f"mm, as for every thickness) [default: {DEFAULT_H0}].")
@click.option("--cells", type=int, default=None, help="Grid cells of every run [default: the config's, or 2000: "
              "dx = 0.05 mm on the 100 mm chute].")
@click.option("--t-end", type=TIME, default=None, help="Simulated time of every run, e.g. 0.6 or 600ms; a bare number "
              "means seconds [default: 0.6].")
@material_option(default=None)
@click.option("--workers", type=int, default=None,
              help="Worker processes of the local Dask cluster [default: one per core]; 0 runs the points one "
                   "after another in this process, without Dask.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Use an existing Dask cluster, e.g. tcp://HOST:8786 (see docs/howto/sweeps.md for SLURM/PBS).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=Path("sweep.nc"), show_default=True,
              help="netCDF file of the whole sweep (written atomically once every point is done).")
@click.option("--store", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder of the per-point records that make the sweep resumable [default: OUT with the suffix "
                   ".points, e.g. sweep.points].")
@click.option("--figures", "figures_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Also draw the two sweep figures (figs 11 and 13a by simulation) into this folder.")
@click.option("--force", is_flag=True, help="Replace --out (and the --figures files) even if another program wrote them.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON summary (SI units) and no progress bar.")
def sweep_command(config, angles, h0, cells, t_end, material, workers, scheduler, out, store, figures_dir, force,
                  as_json):
    """Simulate every (angle, h0) point of a grid and compare the phase diagram with the exact one.

    Each point is one run of the simulate case (CONFIG: an optional TOML file of simulate's sections
    plus a [sweep] table with angles_deg and h0; see docs/howto/sweeps.md).  Paths inside CONFIG
    (material.file) are read relative to CONFIG's folder; a config can name any file you can read, so
    run only configs you trust (docs/reference/security.md).  Every finished point is kept
    in the store folder at once, so an interrupted sweep (Ctrl-C, kill -9) resumes where it stopped
    when the same command is run again; a store of other settings is refused.
    """
    from ..cases import FailureCase
    from ..contract.guard import OutputLock, check_output_dir, check_output_file
    from ..io import write_netcdf
    from ..sweep import SweepSpec, assemble_store, default_store_path, run_sweep
    from ..sweep.compare import agreement
    from ..sweep.spec import load_sweep_config, parse_angle_range, parse_thickness_range

    if workers is not None and scheduler is not None:
        raise ConfigError("give either --workers (a local cluster) or --scheduler (an existing one), not both")
    from ..sweep.engine import check_scheduler, check_workers

    if workers is not None:
        try:
            check_workers(workers)
        except ConfigError as exc:
            raise ConfigError(f"--{exc}") from None
    if scheduler is not None:
        check_scheduler(scheduler)
    case, axes = load_sweep_config(config) if config is not None else (FailureCase(), {})
    axes.setdefault("angles", parse_angle_range(DEFAULT_ANGLES))
    axes.setdefault("h0s", parse_thickness_range(DEFAULT_H0))
    if angles is not None:
        axes["angles"] = parse_angle_range(angles, option="--angles")
    if h0 is not None:
        axes["h0s"] = parse_thickness_range(h0, option="--h0")
    changes = {}
    if cells is not None:
        changes["cells"] = cells
    if t_end is not None:
        changes["t_end"] = t_end
    if material is not None:
        from ..friction import HystereticFriction
        from ..io.material import resolve_material

        law = resolve_material(material)
        if type(law) is not HystereticFriction:
            raise ConfigError(f"--material {material!r}: a sweep compares with the exact phase diagram of the law "
                              f"(3.6)-(3.8); give a preset or a FILE.toml, not a law of one's own")
        changes["friction"] = law
    case = replace(case, **changes)
    case.problem  # validate the case before any work
    spec = SweepSpec(angles=axes["angles"], h0s=axes["h0s"], case=case)
    out = check_output_file(out, force=force)  # every target checked before any work
    store_path = store if store is not None else default_store_path(out)
    check_output_dir(store_path, what="--store", create=False)  # its folder must exist; the store is made later
    if figures_dir is not None:
        from ..figures.beyond import SWEEP_FIGURES

        check_output_dir(figures_dir, what="--figures")
        for stem in SWEEP_FIGURES:  # figures of another program under our names are not replaced (without --force)
            for suffix in (".png", ".pdf"):
                check_output_file(Path(figures_dir) / (stem + suffix), force=force, what="--figures")

    # one sweep at a time per output and per store (two outputs sharing one --store computed every point twice)
    with OutputLock(out), OutputLock(store_path, what="--store"):
        try:
            run = run_sweep(spec, store_path, workers=workers, scheduler=scheduler,
                            progress=None if not as_json else False)
        except KeyboardInterrupt:
            from ..sweep import PointStore

            done = spec.size - len(PointStore(store_path, spec).missing())
            click.echo(f"interrupted: {done} of {spec.size} points are stored in {store_path}; run the same "
                       f"command again to resume", err=True)
            raise
        ds = assemble_store(run.store)
        write_netcdf(ds, out)
    summary = {
        "output": str(out), "store": str(store_path), "points": spec.size, "computed": run.computed,
        "reused": run.reused, "engine": run.engine, "wall_time": run.wall_time, "digest": spec.digest(),
        "cells": case.cells, "dx": case.grid.dx, "material": getattr(case.friction, "name", "?"),
        "agreement": agreement(ds),
    }
    if figures_dir is not None:
        from ..figures.beyond import make_all

        summary["figures"] = [str(p) for p in make_all(out, figures_dir)]
    emit(summary, as_json, _rows(summary), "retrogressive sweep", "sweep")


def _rows(s):
    a = s["agreement"]
    worst = a["worst_speed_error"]
    worst_text = "n/a (no point is a wave in both)" if worst is None else (
        f"{worst['relative_error']:+.2%} at {worst['angle_deg']:.4g} deg, {fmt_mm(worst['h0'], 3)} "
        f"({fmt_cm_s(worst['wave_speed'])} vs exact {fmt_cm_s(worst['exact_wave_speed'])})")
    away = a["match_fraction_away_from_boundaries"]
    source = {"provisional": "provisional classifier of the sweep",
              "summary": "runs' own classification (analysis.outcome)"}.get(a["outcome_source"], a["outcome_source"])
    rows = [
        ("points", f"{s['points']} ({s['computed']} run now, {s['reused']} from the store)"),
        ("cells, dx", f"{s['cells']}, {fmt_mm(s['dx'], 3)}"),
        ("material", s["material"]),
        ("engine", s["engine"]),
        ("wall time", f"{s['wall_time']:.3g} s"),
        ("outcome = exact prediction", f"{a['matching']} of {a['points']} ({a['match_fraction']:.1%}); outcomes by the "
                                       f"{source}"),
        ("  away from the boundaries", "n/a (every point is next to one)" if away != away else
         f"{away:.1%} of {a['points_away_from_boundaries']}"),
        ("  wave or not", f"{a['wave_or_not_match_fraction']:.1%}"),
        ("  paper's 3 classes", f"{a['paper_lines']['match_fraction']:.1%}; away from (5.18)-(5.19): "
                                f"{a['paper_lines']['match_fraction_away_from_boundaries']:.1%} of "
                                f"{a['paper_lines']['points_away_from_boundaries']}"),
        ("worst speed error (domain)", worst_text),
        ("  away from the boundaries", "n/a" if a["worst_speed_error_away_from_boundaries"] is None else
         f"{a['worst_speed_error_away_from_boundaries']:.2%} (|relative error|)"),
    ]
    for m in a["mismatches"][:12]:
        where = "boundary" if m["on_boundary"] else "INTERIOR"
        rows.append((f"  differs ({where})", f"{m['angle_deg']:.4g} deg, {fmt_mm(m['h0'], 3)}: {m['outcome']} "
                                             f"(exact: {m['predicted_outcome']}) - {m['reason']}"))
    if len(a["mismatches"]) > 12:
        rows.append(("  ...", f"{len(a['mismatches']) - 12} more (see --json)"))
    rows.append(("output", s["output"]))
    rows.extend(("figure", p) for p in s.get("figures", []))
    return rows
