"""``retrogressive materials``: the friction-law presets and their parameters, or one material file."""

from __future__ import annotations

import math

import click

from ._common import UnitCommand, emit, json_option, si_material


@click.command("materials", cls=UnitCommand)
@click.argument("material", required=False, metavar="[NAME|FILE.toml]")
@click.option("--toml", "as_toml", is_flag=True, help="Print the [material] table (a material file to edit).")
@json_option
def materials_command(material: str | None, as_toml: bool, as_json: bool) -> None:
    """List the presets with their parameters (degrees, mm), or show one preset or material file.

    Any of these can be given to --material of every command that takes a law; `--toml` prints a
    material file to start from.
    """
    from ..errors import ConfigError
    from ..friction import MATERIALS, material as preset
    from ..io.material import load_material, material_parameters, material_toml

    if material is not None and material not in MATERIALS and ".py:" in material:
        raise ConfigError(f"materials shows presets and FILE.toml materials, which have the parameters of (3.6)-(3.8); "
                          f"{material!r} is a law of one's own in Python (give it to --material of a command)")

    laws = [preset(name) for name in MATERIALS] if material is None else [
        preset(material) if material in MATERIALS else load_material(material)]
    if as_toml:
        click.echo("\n".join(material_toml(law) for law in laws), nl=False)
        return
    table = []
    for law in laws:
        row = material_parameters(law)
        row.update(zeta4_deg=math.degrees(law.zeta4))
        table.append(row)
    if as_json:
        emit({"materials": [si_material(row) for row in table]}, True, [], "", "materials")
        return
    click.echo(f"{'name':<26}{'zeta1':>8}{'zeta2':>8}{'zeta3':>8}{'zeta4':>8}{'L (mm)':>9}{'beta':>8}{'beta*':>8}{'kappa':>8}")
    for row in table:
        click.echo(f"{row['name']:<26}{row['zeta1_deg']:>8.3f}{row['zeta2_deg']:>8.3f}{row['zeta3_deg']:>8.3f}"
                   f"{row['zeta4_deg']:>8.3f}{row['L_mm']:>9.4f}{row['beta']:>8.4g}{row['beta_star']:>8.4g}"
                   f"{row['kappa']:>8.4g}")
    click.echo("angles in degrees; give a name or a FILE.toml (see --toml) to --material")
