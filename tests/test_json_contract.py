"""One contract for every ``--json`` (issue 20): each command's output validates against its schema.

Every command that has ``--json`` is run in-process on small, fast inputs (tiny grids, short
``t_end``), and its output is checked against ``retrogressive/contract/schemas/<command>.json``
with :mod:`jsonschema`, and against the conventions of ``docs/reference/json.md``:

- every null has a ``<key>_reason`` string beside it;
- no NaN or Infinity literal (an infinite value is the string ``"inf"``);
- one key means one thing across every schema (same description and type in every file).
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

jsonschema = pytest.importorskip("jsonschema")

from retrogressive.cli import main  # noqa: E402
from retrogressive.contract.jsonout import unexplained_nulls  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCHEMAS = resources.files("retrogressive.contract") / "schemas"


def run(*args: str) -> dict:
    result = CliRunner().invoke(main, list(args), catch_exceptions=False)
    assert result.exit_code == 0, result.output
    text = result.stdout if hasattr(result, "stdout") else result.output
    assert "NaN" not in text and "Infinity" not in text
    return json.loads(text)


def schema(command: str) -> dict:
    return json.loads((SCHEMAS / f"{command}.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A tiny known-answer movie and scans (synthesize's own --json is one of the cases)."""
    folder = tmp_path_factory.mktemp("synthetic")
    data = run("synthesize", "--cells", "300", "--t-end", "0.25", "--movie", str(folder / "movie"),
               "--frame-size", "300x40", "--fps", "100", "--scans", str(folder / "scans.csv"),
               "--scan-interval", "0.01", "--json")
    return folder, data


def cases(tmp: Path, synthetic) -> dict[str, list[tuple[str, dict]]]:
    """Every command, in each of its modes: (label, output)."""
    folder, synth = synthetic
    out: dict[str, list[tuple[str, dict]]] = {}

    def add(command: str, label: str, *args: str) -> None:
        out.setdefault(command, []).append((label, run(command, *args, "--json")))

    add("wave", "wave", "--angle", "27.5", "--h0", "1mm")
    add("wave", "no far field", "--angle", "32", "--h0", "0.15mm")
    add("wave", "no wave", "--angle", "27.5", "--h0", "5mm")
    add("bounds", "angle", "--angle", "27.5")
    add("bounds", "below zeta3", "--angle", "24")
    add("bounds", "above zeta2", "--angle", "34")
    add("bounds", "h0", "--h0", "1mm")
    add("bounds", "own law", "--angle", "27.5", "--material", f"{EXAMPLES / 'exponential_law.py'}:LAW")
    add("simulate", "1-D", "--cells", "200", "--t-end", "0.05", "--out", str(tmp / "s.nc"))
    add("simulate2d", "2-D", "--angle", "24", "--cells-x", "40", "--cells-y", "20", "--t-end", "0.02",
        "--out", str(tmp / "s2.nc"))
    add("simulate", "source cut off", "--angle", "26", "--source-flux", "0.1cm2/s", "--bed", "flow",
        "--source-cutoff", "0", "--length", "20mm", "--cells", "40", "--t-end", "0.5", "--out", str(tmp / "d.nc"))
    add("simulate", "source never shut", "--angle", "26", "--source-flux", "0.1cm2/s", "--bed", "bare",
        "--length", "20mm", "--cells", "40", "--t-end", "0.05", "--out", str(tmp / "d1.nc"))
    add("simulate2d", "source gate", "--angle", "26", "--source-flux", "0.05cm3/s", "--source-width", "6mm",
        "--bed", "flow", "--source-cutoff", "0", "--length", "20mm", "--width", "12mm", "--cells-x", "40",
        "--cells-y", "24", "--t-end", "0.4", "--out", str(tmp / "d2.nc"))
    add("simulate", "release box", "--angle", "28", "--h0", "0.35mm", "--release", "box", "--release-volume",
        "20mm2", "--release-length", "10mm", "--length", "40mm", "--cells", "80", "--t-end", "0.2",
        "--out", str(tmp / "r1.nc"))
    add("simulate2d", "release cap", "--angle", "28", "--h0", "0.46mm", "--release", "cap", "--release-volume",
        "20mm3", "--release-x", "10mm", "--release-radius", "3mm", "--length", "40mm", "--width", "16mm",
        "--cells-x", "40", "--cells-y", "16", "--t-end", "0.2", "--out", str(tmp / "r2.nc"))
    add("simulate2d", "release box, bare bed", "--angle", "28", "--bed", "bare", "--release", "box",
        "--release-volume", "20mm3", "--release-x", "10mm", "--release-length", "4mm", "--release-width", "4mm",
        "--length", "40mm", "--width", "16mm", "--cells-x", "40", "--cells-y", "16", "--t-end", "0.1",
        "--out", str(tmp / "r3.nc"))
    add("channel", "flux", "--angle", "28", "--flux", "0.01 cm3/s", "--points", "5")
    add("channel", "thickness, thin-film", "--angle", "28", "--thickness", "0.6mm", "--viscous-form", "thin-film",
        "--points", "5")
    add("channel", "wide (plateau)", "--angle", "28", "--flux", "1cm3/s", "--points", "5")
    add("channel", "no channel", "--angle", "35", "--flux", "1cm3/s")
    add("channel", "below the smallest flux", "--angle", "24", "--flux", "0.05cm3/s")
    add("simulate2d", "viscous thin-film", "--angle", "28", "--cells-x", "20", "--cells-y", "10", "--t-end", "0.01",
        "--viscous", "--viscous-form", "thin-film", "--out", str(tmp / "v2.nc"))
    add("sweep", "sweep", "--angles", "27:28:2", "--h0", "0.8mm:1mm:2", "--cells", "100", "--t-end", "0.05",
        "--workers", "0", "--out", str(tmp / "sw.nc"))
    add("fit", "fit", str(EXAMPLES / "my_grains.csv"))
    add("materials", "all")
    add("materials", "one", "glass_ballotini_2019")
    add("stability", "inviscid", "--angle", "30", "--h", "2mm")
    add("stability", "viscous", "--angle", "30", "--h", "2mm", "--viscous")
    add("stability", "no steady flow", "--angle", "27.5", "--h", "0.1mm")
    add("stability", "stable", "--angle", "28", "--h", "1mm", "--viscous")
    add("lambda", "lambda", "--surface-speed", "8.5", "--mean-speed", "3.2")
    add("spacetime", "movie", str(folder / "movie"), "--fps", "100", "--scale", "3")
    add("profiles", "auto", str(folder / "scans.csv"))
    add("profiles", "exact", str(folder / "scans.csv"), "--angle", "27.5")
    add("profiles", "no exact wave on this layer", str(folder / "scans.csv"), "--angle", "27.5", "--h0", "5mm")
    out["synthesize"] = [("movie and scans", synth)]
    return out


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, synthetic):
    return cases(tmp_path_factory.mktemp("json"), synthetic)


def command(name: str):
    """A subcommand of the (lazy) group, loaded."""
    import click

    return main.get_command(click.Context(main), name)


def commands_with_json() -> list[str]:
    import click

    names = main.list_commands(click.Context(main))
    assert len(names) >= 14
    return sorted(name for name in names if any(getattr(p, "name", None) == "as_json" for p in command(name).params))


def test_every_command_with_json_has_a_schema():
    names = {p.name[:-5] for p in SCHEMAS.iterdir() if p.name.endswith(".json")}
    assert set(commands_with_json()) <= names, sorted(set(commands_with_json()) - names)


def test_every_command_with_json_is_checked_here(outputs):
    # reproduce takes a minute even with --quick: tests/test_figures.py validates its --json on its quick run
    assert set(commands_with_json()) - {"reproduce"} <= set(outputs)


@pytest.mark.parametrize("command", sorted(set(commands_with_json()) - {"reproduce"}))
def test_json_validates_against_its_schema(outputs, command):
    validator = jsonschema.Draft202012Validator(schema(command))
    for label, data in outputs[command]:
        errors = sorted(validator.iter_errors(data), key=lambda e: list(e.path))
        assert not errors, f"{command} ({label}): " + "; ".join(
            f"{'/'.join(map(str, e.path)) or '(top)'}: {e.message}" for e in errors[:5])


@pytest.mark.parametrize("command", sorted(set(commands_with_json()) - {"reproduce"}))
def test_every_null_has_a_reason(outputs, command):
    for label, data in outputs[command]:
        assert unexplained_nulls(data) == [], f"{command} ({label})"


def test_schemas_are_valid_draft_2020_12():
    for path in SCHEMAS.iterdir():
        if path.name.endswith(".json"):
            doc = json.loads(path.read_text(encoding="utf-8"))
            assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema", path.name
            jsonschema.Draft202012Validator.check_schema(doc)


def _properties(doc: dict, where: str):
    """Every (key, property schema, where) in a schema, nested objects and arrays of objects included."""
    for key, prop in doc.get("properties", {}).items():
        yield key, prop, f"{where}.{key}"
        for sub in [prop, prop.get("items", {})] + prop.get("anyOf", []):
            if isinstance(sub, dict) and "properties" in sub:
                yield from _properties(sub, f"{where}.{key}")
    for sub in doc.get("$defs", {}).values():
        yield from _properties(sub, where)


def test_one_key_means_one_thing_across_every_schema():
    """The same key has the same description (and so unit) and the same type in every schema."""
    seen: dict[str, tuple[str, str, str]] = {}
    clashes = []
    for path in sorted(SCHEMAS.iterdir(), key=lambda p: p.name):
        if not path.name.endswith(".json"):
            continue
        for key, prop, where in _properties(json.loads(path.read_text(encoding="utf-8")), path.name[:-5]):
            if "description" not in prop:
                clashes.append(f"{where}: no description")
                continue
            kind = json.dumps({k: v for k, v in prop.items() if k in ("type", "anyOf", "enum")}, sort_keys=True)
            if key in seen and seen[key][:2] != (prop["description"], kind):
                clashes.append(f"{key!r}: {seen[key][2]} says {seen[key][0]!r}, {where} says {prop['description']!r}")
            seen.setdefault(key, (prop["description"], kind, where))
    assert clashes == []


def test_si_rule_no_key_names_a_display_unit():
    """Values are SI unless the key ends in _deg: no _mm, _cm_s or _um keys in any schema."""
    bad = []
    for path in SCHEMAS.iterdir():
        if path.name.endswith(".json"):
            for key, _, where in _properties(json.loads(path.read_text(encoding="utf-8")), path.name[:-5]):
                if key.endswith(("_mm", "_cm", "_cm_s", "_mm_s", "_um")):
                    bad.append(where)
    assert bad == []


# ------------------------------------------------------------------ the cases of issue 20 "Why" item 2
def test_materials_and_fit_give_si(outputs):
    for _, data in outputs["materials"]:
        for row in data["materials"]:
            assert "L_mm" not in row and 1e-5 < row["L"] < 1e-2  # metres
    fit = outputs["fit"][0][1]
    assert "L" in fit["estimates"] and fit["estimates"]["L"]["unit"] == "m" and fit["estimates"]["L"]["value"] < 1e-2
    assert all("h_mm" not in r and r["h"] < 0.01 for r in fit["residuals"])
    waves = [r for r in fit["residuals"] if r["kind"] == "wave"]
    assert waves and all("residual_cm_s" not in r and abs(r["speed"]) < 1.0 for r in waves)  # m/s


def test_one_name_for_the_surface_and_wave_speeds(outputs):
    banned = {"u_s", "u_surface", "upslope_speed", "front_speed", "front_speed_stderr"}
    for command, runs in outputs.items():
        for label, data in runs:
            assert banned.isdisjoint(data), f"{command} ({label}): {sorted(banned & set(data))}"
    assert "surface_speed" in outputs["wave"][0][1] and "surface_speed" in outputs["simulate"][0][1]
    assert "wave_speed" in outputs["simulate2d"][0][1] and "wave_speed_stderr" in outputs["spacetime"][0][1]


def test_wave_with_no_wave_prints_json_with_reasons(outputs):
    data = dict(outputs["wave"])["no wave"]
    assert data["waves_exist"] is False and data["wave_speed"] is None
    assert "h0 must lie in" in data["wave_speed_reason"] and data["h0"] == pytest.approx(5e-3)


def test_wave_table_with_no_wave_is_an_answer_not_an_error():
    result = CliRunner().invoke(main, ["wave", "--angle", "27.5", "--h0", "5mm"])
    assert result.exit_code == 0, result.output
    assert "none: no retrogressive wave exists" in result.output and "waves exist for 0.4440 mm" in result.output


def test_wave_json_bad_input_is_still_exit_2():
    for args in (["--angle", "nan", "--h0", "1mm"], ["--angle", "95", "--h0", "1mm"], ["--angle", "27.5", "--h0", "nan"]):
        result = CliRunner().invoke(main, ["wave", *args, "--json"])
        assert result.exit_code == 2 and "error:" in result.output and "{" not in result.output


def test_infinity_is_the_string_inf_not_null(outputs):
    data = dict(outputs["bounds"])["below zeta3"]
    assert data["h_start"] == "inf" and data["h0_max"] == "inf" and float(data["h_start"]) == math.inf
    assert dict(outputs["bounds"])["above zeta2"]["h_stop"] is None  # undefined: null, with its reason
    assert dict(outputs["bounds"])["above zeta2"]["h_stop_reason"]
    assert outputs["simulate2d"][0][1]["h_start"] == "inf"  # 24 deg < zeta3


def test_typed_angle_comes_back_as_typed(outputs):
    assert outputs["simulate2d"][0][1]["angle_deg"] == 24.0
    assert json.dumps(24.0) in json.dumps(outputs["simulate2d"][0][1]["angle_deg"])


@pytest.mark.parametrize("angle", ["24", "27.3", "25.2", "29.7", "33.3333"])
def test_typed_angles_survive_the_radians(tmp_path, angle):
    data = run("bounds", "--angle", angle, "--json")
    assert data["angle_deg"] == float(angle)


def test_schema_command_prints_lists_and_refuses():
    listing = CliRunner().invoke(main, ["schema"])
    assert listing.exit_code == 0 and all(name in listing.output for name in commands_with_json())
    printed = CliRunner().invoke(main, ["schema", "simulate2d"])
    assert printed.exit_code == 0 and json.loads(printed.output) == schema("simulate2d")
    bad = CliRunner().invoke(main, ["schema", "nonsense"])
    assert bad.exit_code == 2 and bad.output.count("\n") == 1 and "'nonsense'" in bad.output and "wave" in bad.output


def test_schemas_are_shipped_as_package_data():
    import tomllib

    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text(encoding="utf-8"))
    assert "contract/schemas/*.json" in pyproject["tool"]["setuptools"]["package-data"]["retrogressive"]
    assert any(dep.startswith("jsonschema") for dep in pyproject["project"]["optional-dependencies"]["test"])
