"""``retrogressive reproduce``: every figure, the movies and the report, from the command line.

Kept free of heavy imports (matplotlib, the solver) so that loading the CLI stays fast; the work is
imported when the command runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import click


@click.command("reproduce")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              default=Path("retrogressive-output"), show_default=True,
              help="Output folder: data/, figures/, movies/, report.html and report.json.")
@click.option("--quick", is_flag=True, help="Coarse grids (about a minute): for previews and tests.")
@click.option("--force", is_flag=True, help="Recompute the cached simulation and maps in OUT/data.")
@click.option("--json", "as_json", is_flag=True, help="Print report.json (the table of quoted numbers) to stdout.")
@click.option("--progress/--no-progress", default=None, help="Progress bar on stderr (default: when a terminal).")
def reproduce_command(out_dir: Path, quick: bool, force: bool, as_json: bool, progress: bool | None) -> None:
    """Reproduce figures 6-13 and movies 5-6 of Russell et al. (2019) and write report.html."""
    from ..errors import ConfigError
    from ..figures.reproduce import reproduce

    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {str(out_dir)!r} exists and is not a folder")
    page = reproduce(out_dir, quick=quick, force=force, progress=progress)
    report = json.loads((page.parent / "report.json").read_text(encoding="utf-8"))
    if as_json:
        click.echo(json.dumps(report, indent=2, ensure_ascii=False))
        return
    from ..figures.report import summary_lines

    for line in summary_lines(report["table"]):
        click.echo(line)
    passed = sum(r["passed"] for r in report["table"])
    click.echo(f"{passed} of {len(report['table'])} quoted numbers within tolerance ({report['mode']} run)")
    click.echo(f"report: {page}")
