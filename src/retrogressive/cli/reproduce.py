"""``retrogressive reproduce``: every figure, the movies and the report, from the command line.

Kept free of heavy imports (matplotlib, the solver) so that loading the CLI stays fast; the work is
imported when the command runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..contract.jsonout import json_stream
from ._common import UnitCommand, material_option

REPORT_FILES = ("report.html", "report.json", "comparison.json")
REDRAWN_FOLDERS = ("figures", "movies")
"""What every call rewrites in OUT: a file of another program there is refused before any work (data/ is the
cache, checked by its SHA-256 and recomputed)."""


def listed_by_own_report(out_dir) -> frozenset[str]:
    """The files (relative to ``out_dir``) that its report.json lists, if retrogressive wrote that report: the
    figures and movies of an earlier call, accepted as ours (the movies of earlier versions carried no mark)."""
    from ..contract.guard import is_own_file

    report = Path(out_dir) / "report.json"
    if not is_own_file(report):
        return frozenset()
    try:
        data = json.loads(report.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return frozenset()
    found: set[str] = set()

    def walk(node) -> None:
        if isinstance(node, dict):
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)
        elif isinstance(node, str) and node.split("/", 1)[0] in REDRAWN_FOLDERS:
            found.add(node)

    walk({key: data.get(key) for key in ("figures", "movies", "beyond")})
    return frozenset(found)


def checked_out_folder(out_dir) -> Path:
    """``--out`` through the output guard: a folder that exists or can be made, with no file of another program where
    every call rewrites (:data:`REPORT_FILES`, :data:`REDRAWN_FOLDERS`); checked before any work."""
    from ..contract.guard import check_folder_contents
    from ..io import check_output_dir

    out_dir = check_output_dir(out_dir)
    check_folder_contents(out_dir, files=REPORT_FILES, folders=REDRAWN_FOLDERS, accept=listed_by_own_report(out_dir))
    return out_dir


@click.command("reproduce", cls=UnitCommand)
@click.option("--out", "out_dir", type=click.Path(file_okay=False),
              default="retrogressive-output", show_default=True,
              help="Output folder: data/, figures/, movies/, report.html and report.json. Checked (writable, "
                   "not used by another reproduce) before any work.")
@click.option("--quick", is_flag=True, help="Coarse grids, for previews and tests (measured times: "
              "docs/howto/reproduce.md).")
@click.option("--paper-only", is_flag=True,
              help="Only the paper's figures 6-13 and the report: no movies, no 2-D runs, no erosion-deposition "
                   "study, no 'beyond the paper' section.")
@click.option("--force", is_flag=True, help="Recompute the cached simulation and maps in OUT/data.")
@click.option("--json", "as_json", is_flag=True,
              help="Print report.json (the comparison with the paper and the reconstruction checks) to stdout.")
@click.option("--progress/--no-progress", default=None, help="Progress bar on stderr (default: when a terminal).")
@material_option(default=None)
@click.option("--data", "data_file", type=click.Path(dir_okay=False), default=None,
              help="Measured points (the CSV of `retrogressive fit`) to overlay on figs 6, 11 and 12.")
def reproduce_command(out_dir: Path, quick: bool, paper_only: bool, force: bool, as_json: bool,
                      progress: bool | None, material: str | None, data_file: str | None) -> None:
    """Reproduce figures 6-13 and movies 5-6 of Russell et al. (2019) and write report.html.

    The report compares, in two tables, (a) the numbers the paper prints, each with its section or
    figure and the value exactly as printed, and (b) consistency checks of our reconstruction of
    the paper's missing Table 1, labelled as such; OUT/comparison.json holds both, one entry per row.

    A file in OUT/figures, OUT/movies or at OUT/report.* that another program wrote is refused before
    any work (move it away or choose another --out).  What is kept: the simulation and the fig. 13 maps in OUT/data are cached and reused by the
    next call (each file carries a SHA-256 of its data; a damaged or foreign file is named and
    recomputed).  Every file is written atomically, so Ctrl-C (exit status 130) leaves each one
    either complete or as it was; the figures, movies and report are redrawn on every call.
    """
    from ..figures.reproduction import reproduce
    from ..io import OutputLock
    from ..io.atomic import interrupt_once

    if material is not None or data_file is not None:
        _reproduce_material(out_dir, material, data_file, quick, force, as_json, progress)
        return
    out_dir = checked_out_folder(out_dir)
    with OutputLock(out_dir, inside=True), interrupt_once():
        page = reproduce(out_dir, quick=quick, force=force, progress=progress, paper_only=paper_only)
    report = json.loads((page.parent / "report.json").read_text(encoding="utf-8"))
    if as_json:
        click.echo(json.dumps(report, indent=2, ensure_ascii=False), file=json_stream())
        return
    from ..figures.report import summary_lines

    for line in summary_lines(report["comparison"]):
        click.echo(line)
    paper, own = report["verdicts"]["paper"], report["verdicts"]["reconstruction"]
    click.echo(f"paper's numbers: {paper['pass']} agree, {paper['differs']} differ "
               f"({', '.join(report['paper_rows_differing']) or 'none'}), {paper['no test']} measurements shown "
               f"without a verdict; reconstruction checks: {own['pass']} of {own['pass'] + own['differs']} pass "
               f"({report['mode']} run)")
    click.echo(f"report: {page}")


def _reproduce_material(out_dir, material, data_file, quick, force, as_json, progress) -> None:
    """Figures 6 and 9-13 for --material (a preset or FILE.toml), with --data points on figs 6, 11 and 12."""
    from ..errors import ConfigError
    from ..figures.reproduction import reproduce_material
    from ..fitting_data import load_material_data
    from ..friction import HystereticFriction
    from ..io import OutputLock
    from ..io.atomic import interrupt_once
    from ..io.material import resolve_material

    law = resolve_material(material or "glass_ballotini_2019")
    if not isinstance(law, HystereticFriction) or type(law) is not HystereticFriction:
        raise ConfigError(f"reproduce --material {material!r}: the figures use the closed forms of the law (3.6)-(3.8); "
                          f"give a preset or a FILE.toml (a Python law of one's own works with wave, bounds and simulate)")
    data = load_material_data(data_file) if data_file is not None else None
    out_dir = checked_out_folder(out_dir)
    with OutputLock(out_dir, inside=True), interrupt_once():
        page = reproduce_material(out_dir, law, data=data, data_file=data_file, quick=quick, force=force,
                                  progress=progress)
    report = json.loads((page.parent / "report.json").read_text(encoding="utf-8"))
    if as_json:
        click.echo(json.dumps(report, indent=2, ensure_ascii=False), file=json_stream())
        return
    click.echo(f"figures 6 and 9-13 for material {law.name}: " + ", ".join(report["figures"]))
    click.echo(f"report: {page}")
