"""The reproduction: every figure, the movies, report.html/report.json, caching (retrogressive.figures).

One quick reproduction (coarse grids, about a minute) is shared by the whole module: the docs build's own
(the gallery runs the same command) where the site was built from this very code, else a new one.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from retrogressive.errors import ConfigError
from retrogressive.figures import FIGURES
from retrogressive.figures import reproduce
from retrogressive.figures._common import resolution
from retrogressive.figures.reproduction import BEYOND_2D, source_fingerprint
from retrogressive.figures.movies import MOVIES, has_mp4


GALLERY_RUN = Path(__file__).resolve().parents[1] / "docs" / "_build" / "reproduce-quick"
"""Where the docs build's gallery runs ``retrogressive reproduce --quick`` (docs/gallery/index.md)."""


def _gallery_run_of_this_code() -> Path | None:
    """The gallery's quick run if the site was built from this very code (same source fingerprint), else None."""
    try:
        meta = json.loads((GALLERY_RUN / "report.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    same = (meta.get("mode") == resolution(True).label and meta.get("paper_only") is False
            and meta.get("source_sha256") == source_fingerprint())
    return GALLERY_RUN if same else None


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory) -> Path:
    """``reproduce(out, quick=True)``; or, where the docs build has just made the same run with the same code
    (CI builds the site first), a copy of that run, which saves recomputing it (about a minute)."""
    out = tmp_path_factory.mktemp("reproduce")
    built = _gallery_run_of_this_code()
    if built is not None:
        shutil.copytree(built, out, dirs_exist_ok=True)
        return out
    page = reproduce(out, quick=True, progress=False)
    assert page == out / "report.html"
    return out


def test_the_fingerprint_changes_with_the_code(tmp_path, monkeypatch):
    import retrogressive.figures.reproduction as reproduction

    fake = tmp_path / "retrogressive" / "figures"
    fake.mkdir(parents=True)
    (fake.parent / "a.py").write_text("x = 1\n")
    monkeypatch.setattr(reproduction, "__file__", str(fake / "reproduction.py"))
    first = reproduction.source_fingerprint()
    (fake.parent / "a.py").write_text("x = 2\n")
    assert reproduction.source_fingerprint() != first
    assert source_fingerprint() == source_fingerprint() != first  # the real package: stable, and another


def _image_ok(path: Path, *, min_width: int = 400, min_height: int = 250) -> Image.Image:
    with Image.open(path) as im:
        im.verify()
    im = Image.open(path)
    assert im.width >= min_width and im.height >= min_height, f"{path.name} is only {im.size}"
    return im


@pytest.mark.parametrize("name", FIGURES)
def test_figure_files_are_valid_images(quick_run, name):
    png = quick_run / "figures" / f"{name}.png"
    pdf = quick_run / "figures" / f"{name}.pdf"
    im = _image_ok(png)
    pixels = np.asarray(im.convert("RGB").resize((200, 150)))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20, f"{png.name} looks blank"
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 5_000


@pytest.mark.parametrize("name", sorted(MOVIES))
def test_movies(quick_run, name):
    gif = quick_run / "movies" / f"{name}.gif"
    im = _image_ok(gif, min_width=300, min_height=100)
    assert getattr(im, "n_frames", 1) >= 20
    mp4 = quick_run / "movies" / f"{name}.mp4"
    if has_mp4():
        assert mp4.stat().st_size > 5_000 and b"ftyp" in mp4.read_bytes()[:64]


def test_report_references_every_figure_and_movie(quick_run):
    page = (quick_run / "report.html").read_text(encoding="utf-8")
    for name in FIGURES:
        assert f"id='{name}'" in page and f"figures/{name}.pdf" in page
    for name in MOVIES:
        assert f"movies/{name}.gif" in page
    still_2d = [name for name in BEYOND_2D if name != "movie2d"]
    # the paper's figures, the erosion-deposition figure (issue 14), the deposits and channel figures, the two
    # erodible-layer figures and the secondary avalanche (issue 24) and the 2-D stills (issue 12)
    assert page.count("data:image/png;base64,") == len(FIGURES) + 6 + len(still_2d)
    assert "retrogressive" in page and "quick run" in page


def test_report_has_the_beyond_the_paper_section(quick_run):
    page = (quick_run / "report.html").read_text(encoding="utf-8")
    report = json.loads((quick_run / "report.json").read_text(encoding="utf-8"))
    assert "<h2>Beyond the paper</h2>" in page
    assert page.index("Beyond the paper") > page.index("<h2>Movies</h2>")
    assert {"erosion_deposition", "movie_erosion_deposition", "channel"} <= set(report["beyond"])
    _image_ok(quick_run / "figures" / "channel.png")
    assert {"erodible_map", "erodible_deposits"} <= set(report["beyond"])  # issue 24: releases on erodible layers
    assert "secondary_avalanche" in report["beyond"]  # issue 24: the flowing release that sheds a second avalanche
    _image_ok(quick_run / "figures" / "erodible_map.png")
    _image_ok(quick_run / "figures" / "erodible_deposits.png")
    assert (quick_run / "data" / "erodible_regime_map.json").is_file()
    assert "id='erosion_deposition'" in page and "movies/movie_erosion_deposition.gif" in page
    _image_ok(quick_run / "figures" / "erosion_deposition.png")
    gif = _image_ok(quick_run / "movies" / "movie_erosion_deposition.gif", min_width=300, min_height=100)
    assert getattr(gif, "n_frames", 1) >= 20
    assert "beyond the paper: erosion-deposition waves" in report["timings_s"]  # timed, not asserted: a benchmark


def test_report_has_the_2d_figures_beyond_the_paper(quick_run):
    page = (quick_run / "report.html").read_text(encoding="utf-8")
    assert "<h2>Beyond the paper</h2>" in page
    beyond = page.split("<h2>Beyond the paper</h2>", 1)[1]
    for name in BEYOND_2D:
        assert f"id='{name}'" in beyond
    for png in ("plan_view_2d", "centreline_2d", "phase_2d"):
        _image_ok(quick_run / "figures" / f"{png}.png")
        assert f"figures/{png}.pdf" in beyond
    gif = quick_run / "movies" / "movie2d.gif"
    assert "movies/movie2d.gif" in beyond and getattr(_image_ok(gif, min_width=300), "n_frames", 1) >= 5
    report = json.loads((quick_run / "report.json").read_text(encoding="utf-8"))
    assert set(BEYOND_2D) <= set(report["beyond"])
    assert report["phase_diagram_2d_file"].startswith("data/phase2d_")


def test_report_comparison_tables(quick_run):
    report = json.loads((quick_run / "report.json").read_text(encoding="utf-8"))
    table = report["comparison"]
    assert json.loads((quick_run / "comparison.json").read_text(encoding="utf-8")) == table
    keys = {row["key"] for row in table}
    for required in ("h_stop_24", "h_stop_25", "zeta4", "h0_min_26.5", "u_w_exact", "u_w_simulated",
                     "u_s_exact", "u_s_simulated", "u_s_exact_0.95", "u_w_exact_0.59", "lambda"):
        assert required in keys
    # every check of the reconstruction passes; of the paper's numbers, the simulated u_s differs (+4 %)
    failed = [f"{r['quantity']}: {r['reconstruction_value']}, ours {r['ours']} ({r['tolerance_text']})"
              for r in table if r["kind"] == "reconstruction" and not r["passed"]]
    assert not failed, failed
    assert report["reconstruction_checks_passed"] is True
    assert "u_s_simulated" in report["paper_rows_differing"]
    for row in table:
        assert row["tolerance_reason"] and row["source"] and row["verdict"] in ("pass", "differs", "no test")
        if row["verdict"] == "differs":
            assert row["note"], row["key"]
    assert report["mode"] == "quick" and report["paper_only"] is False
    assert report["version"]
    assert report["parameters"]["friction law (table 1)"]["beta_star"] == pytest.approx(0.19)
    assert set(report["figures"]) == set(FIGURES)
    page = (quick_run / "report.html").read_text(encoding="utf-8")
    assert page.index("Numbers the paper prints</h2>") < page.index("Consistency checks of our reconstruction")


def test_paper_only_run(quick_run, tmp_path):
    """--paper-only: the paper's figures and the report, reusing the cached data; no movies, no studies."""
    import shutil

    from retrogressive.cli import main

    out = tmp_path / "paper"
    shutil.copytree(quick_run / "data", out / "data")
    result = CliRunner().invoke(main, ["reproduce", "--out", str(out), "--quick", "--paper-only", "--no-progress"])
    assert result.exit_code == 0, result.output
    assert "Numbers the paper prints" in result.output and "Consistency checks" in result.output
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert report["paper_only"] is True and set(report["figures"]) == set(FIGURES)
    assert report["movies"] == {} and report["beyond"] == {}
    assert not (out / "movies").exists()
    assert set(report["timings_s"]) == {"simulation", *FIGURES, "report"}
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "Beyond the paper" not in page and "<h2>Movies</h2>" not in page
    assert page.count("data:image/png;base64,") == len(FIGURES)
    assert (out / "comparison.json").is_file()


def test_second_call_reuses_the_simulation(quick_run):
    data = sorted((quick_run / "data").glob("*.nc"))
    assert any(p.name.startswith("failure_") for p in data) and any(p.name.startswith("fig13_") for p in data)
    before = {p: p.stat().st_mtime_ns for p in data}
    from retrogressive.cli import main

    result = CliRunner().invoke(main, ["reproduce", "--out", str(quick_run), "--quick", "--json", "--no-progress"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["reconstruction_checks_passed"] and report["comparison"]
    assert {p: p.stat().st_mtime_ns for p in data} == before, "netCDF files were rewritten without --force"
    jsonschema = pytest.importorskip("jsonschema")  # the --json contract (issue 20, tests/test_json_contract.py)
    from importlib import resources

    schema = json.loads((resources.files("retrogressive.contract") / "schemas" / "reproduce.json").read_text())
    assert not list(jsonschema.Draft202012Validator(schema).iter_errors(report))


def test_cli_refuses_a_file_as_output(tmp_path):
    from retrogressive.cli import main

    target = tmp_path / "a-file"
    target.write_text("x")
    result = CliRunner().invoke(main, ["reproduce", "--out", str(target), "--quick"])
    assert result.exit_code == 2
    assert "error:" in result.output


def test_measured_points_overlay(tmp_path):
    from retrogressive.figures import fig06, fig11

    csv11 = tmp_path / "phase.csv"
    csv11.write_text("# angle, thickness, seen\nangle_deg,h0_mm,observed\n26,1.0,1\n26,0.4,0\n28,0.5,1\n")
    paths = fig11.make(tmp_path / "fig", quick=True, points=csv11)
    _image_ok(paths[0])
    csv06 = tmp_path / "curves.csv"
    csv06.write_text("angle_deg,h_mm,curve\n24,0.95,stop\n27,1.5,start\n")
    _image_ok(fig06.make(tmp_path / "fig", quick=True, points=csv06)[0])
    bad = tmp_path / "bad.csv"
    bad.write_text("angle,thickness\n26,1\n")
    with pytest.raises(ConfigError, match="h0_mm"):
        fig11.make(tmp_path / "fig", quick=True, points=bad)
    with pytest.raises(ConfigError, match="no such file"):
        fig11.make(tmp_path / "fig", quick=True, points=tmp_path / "missing.csv")


def test_rounding_tolerance():
    from retrogressive.figures.report import Row, rounding

    assert rounding("0.95") == (0.95, pytest.approx(0.005))
    assert rounding("36.76")[1] == pytest.approx(0.005)
    row = Row(key="k", quantity="q", kind="paper", source="§5.3", unit="mm", reference=0.95, ours=0.9549,
              ours_from="test", rule="rounding", tolerance=0.005, tolerance_reason="printed to 0.95",
              paper_value="0.95 mm")
    assert row.passed and row.verdict == "pass"
    assert Row(**{**row.__dict__, "ours": 0.956}).verdict == "differs"
    assert Row(**{**row.__dict__, "rule": "none", "tolerance": None}).verdict == "no test"
    assert re.search(r"±0\.005", row.tolerance_text)


def test_beyond_figure_scripts_exit_2_on_a_user_error(tmp_path, capsys):
    """The figure scripts' command lines share one ending (figures._common.write_and_list): one line, status 2."""
    from retrogressive.figures.beyond import channel

    with pytest.raises(SystemExit) as exc:
        channel.main(["--runs", str(tmp_path / "missing.json"), "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no source-run measurements") and "Traceback" not in err


FIGURE_SCRIPT_CALLS = {  # a figure script's main, called with the arguments before --out
    "paper figure": lambda argv: __import__("retrogressive.figures._common", fromlist=["main"]).main(
        lambda *a, **k: [], "fig07", argv),
    "beyond.deposits": lambda argv: __import__("retrogressive.figures.beyond.deposits", fromlist=["main"]).main(argv),
    "beyond.channel": lambda argv: __import__("retrogressive.figures.beyond.channel", fromlist=["main"]).main(argv),
    "beyond.plan_view": lambda argv: __import__("retrogressive.figures.beyond._point2d", fromlist=["main"]).main(
        lambda *a, **k: [], "plan_view", ["run.nc", *argv]),
    "beyond.sweep_speed": lambda argv: __import__("retrogressive.figures.beyond._sweep", fromlist=["main"]).main(
        lambda *a, **k: [], "sweep_speed", ["sweep.nc", *argv]),
    "beyond.erosion_deposition": lambda argv: __import__(
        "retrogressive.figures.beyond.erosion_deposition", fromlist=["main"]).main(["map.nc", *argv]),
}


@pytest.mark.parametrize("script", sorted(FIGURE_SCRIPT_CALLS))
def test_figure_scripts_never_create_a_chain_of_missing_folders(tmp_path, capsys, script):
    """--out of a figure script passes the output guard first, as reproduce's does (issue 20: outputs never
    create folders): a missing parent is named, status 2, nothing is made and nothing is computed."""
    target = tmp_path / "missing" / "deeper"
    with pytest.raises(SystemExit) as exc:
        FIGURE_SCRIPT_CALLS[script](["--out", str(target)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"the folder {str(tmp_path / 'missing')!r} does not exist" in err and "Traceback" not in err
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize("script", ["beyond.plan_view", "beyond.sweep_speed"])
def test_figure_scripts_default_out_is_made_in_an_empty_folder(tmp_path, monkeypatch, script):
    """With no --out, the scripts whose files go straight into --out write into retrogressive-output/figures,
    whose root the guard checks and makes (one level) and whose figures folder is made inside it."""
    monkeypatch.chdir(tmp_path)
    FIGURE_SCRIPT_CALLS[script]([])
    assert (tmp_path / "retrogressive-output").is_dir()
