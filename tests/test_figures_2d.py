"""The 2-D figures beyond the paper (figures/beyond: plan view, centreline, movie, phase diagram) and the
2-D phase-diagram data function (sweep/phase2d), from small files."""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from PIL import Image

from retrogressive.cases2d import PointFailureCase, run_point_case
from retrogressive.errors import ConfigError
from retrogressive.figures.beyond import _point2d, centreline, movie2d, phase2d, plan_view
from retrogressive.figures.movies import has_mp4
from retrogressive.solver2d import Perturbation2D
from retrogressive.sweep.dataset import outcome_names
from retrogressive.sweep.phase2d import PhaseSpec2D, phase_diagram_2d, run_point_2d

TINY = dict(length=0.02, width=0.01, cells_x=40, cells_y=20, t_end=0.12,
            perturbation=Perturbation2D(kind="point", x=0.015, radius=2e-3), output_interval=0.02)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("run2d") / "tiny.nc"
    run_point_case(PointFailureCase(**TINY), out=path)
    return path


@pytest.fixture(scope="module")
def tiny_phase(tmp_path_factory) -> tuple[Path, xr.Dataset]:
    case = PointFailureCase(**TINY)
    ds = phase_diagram_2d(np.radians([24.0, 27.5]), [0.6e-3, 1.4e-3], case=case, workers=0)
    path = tmp_path_factory.mktemp("phase2d") / "phase.nc"
    from retrogressive.io.netcdf import write_netcdf

    write_netcdf(ds, path)
    return path, ds


def _image(path: Path, min_width=400, min_height=250) -> Image.Image:
    with Image.open(path) as im:
        im.verify()
    im = Image.open(path)
    assert im.width >= min_width and im.height >= min_height
    return im


@pytest.mark.parametrize("module", [plan_view, centreline])
def test_run_figures_render(tiny_run, tmp_path, module):
    png, pdf = module.make(tmp_path, run=tiny_run)
    im = np.asarray(_image(png).convert("L"), dtype=float)
    assert im.std() > 10, "the figure is blank"
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_movie_renders(tiny_run, tmp_path):
    paths = movie2d.make(tmp_path, run=tiny_run, dpi=60)
    gif = tmp_path / "movie2d.gif"
    assert gif in paths
    with Image.open(gif) as im:
        frames = getattr(im, "n_frames", 1)
    with xr.open_dataset(tiny_run) as ds:
        assert frames == ds.sizes["t"]
    if has_mp4():
        mp4 = tmp_path / "movie2d.mp4"
        assert mp4 in paths and mp4.stat().st_size > 1000


def test_footprint_grows_and_ends_with_the_mobilised_cells(tiny_run):
    with xr.open_dataset(tiny_run) as ds:
        fp = _point2d.footprints_by_snapshot(ds)
        assert not fp[0].any() or fp[0].sum() <= fp[-1].sum()
        assert np.all(fp[1:] >= fp[:-1]), "a footprint never shrinks"
        assert np.array_equal(fp[-1] | ds["mobilised"].values.astype(bool), fp[-1])
        assert fp[-1].sum() >= ds["mobilised"].values.sum()


def test_front_line_is_the_run_fit(tmp_path):
    """The front refitted from the stored track is the one the run reported."""
    case = PointFailureCase(length=0.04, width=0.012, cells_x=80, cells_y=24, t_end=0.25,
                            perturbation=Perturbation2D(kind="point", x=0.03, radius=2e-3), output_interval=0.05)
    result = run_point_case(case, out=tmp_path / "r.nc")
    with xr.open_dataset(tmp_path / "r.nc") as ds:
        x0, speed = _point2d.front_line(ds)
    if math.isfinite(result.wave.speed):
        assert speed == result.wave.speed and x0 == result.wave.x0
    else:
        assert not math.isfinite(speed)


def test_figures_refuse_missing_and_foreign_files(tmp_path, tiny_phase):
    with pytest.raises(ConfigError, match="no 2-D run file"):
        plan_view.make(tmp_path, run=tmp_path / "missing.nc")
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    with pytest.raises(ConfigError, match="not a readable 2-D run file"):
        centreline.make(tmp_path, run=junk)
    with pytest.raises(ConfigError, match="is not a 2-D run file"):
        movie2d.make(tmp_path, run=tiny_phase[0])
    with pytest.raises(ConfigError, match="no 2-D phase diagram file"):
        phase2d.make(tmp_path, phase=tmp_path / "missing.nc")


def test_figure_command_line_exits_2_on_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        _point2d.main(plan_view.make, plan_view.NAME, [str(tmp_path / "missing.nc"), "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no 2-D run file") and "Traceback" not in err


def test_phase_diagram_data_on_a_2x2_grid(tiny_phase):
    _, ds = tiny_phase
    assert ds["outcome"].shape == (2, 2)
    sim = outcome_names(ds["outcome"].values)
    pred = outcome_names(ds["predicted_outcome"].values)
    assert all(name != "" for name in sim.ravel())
    # the 1-D prediction, point by point: 24 deg is below h0_min for both layers; 27.5 deg, 1.4 mm is above h_start
    assert list(pred[0]) == ["downslope", "downslope"]
    assert pred[1, 1] == "spontaneous" and pred[1, 0] == "retrogressive"
    assert sim[1, 1] == "spontaneous"
    assert ds["mobilised_fraction"].values[1, 1] == pytest.approx(1.0)  # it did fail everywhere
    assert np.all(np.abs(ds["mass_error"].values) < 1e-12)
    law = _point2d.law_of(ds)
    from retrogressive.exact import bounds

    assert ds["h0_min"].values[1] == pytest.approx(float(bounds.h0_min(law, math.radians(27.5))), rel=1e-12)
    assert ds["zeta_min"].values[0] == pytest.approx(math.degrees(float(bounds.angle_min(law, 0.6e-3))), rel=1e-12)
    for name in ("wave_speed", "exact_wave_speed", "mobilised_area", "h0_min", "zeta_min"):
        assert ds[name].attrs.get("units"), f"{name} has no units"
    assert ds.attrs["cells_x"] == 40 and "zeta1_deg" in ds.attrs


def test_phase_diagram_figure_renders(tiny_phase, tmp_path):
    png, _ = phase2d.make(tmp_path, phase=tiny_phase[0])
    assert np.asarray(_image(png).convert("L"), dtype=float).std() > 10


def test_phase_task_is_picklable_and_deterministic():
    """The task ships to Dask workers: the spec pickles, and one point gives the same record twice."""
    spec = PhaseSpec2D(angles=(math.radians(27.5),), h0s=(1.4e-3,), case=PointFailureCase(**TINY))
    again = pickle.loads(pickle.dumps(spec))
    a, b = run_point_2d(spec, 0, 0), run_point_2d(again, 0, 0)
    a.pop("wall_time"), b.pop("wall_time")
    assert a == b


@pytest.mark.parametrize("bad", [dict(angles=(), h0s=(1e-3,)), dict(angles=(0.5, 0.4), h0s=(1e-3,)),
                                 dict(angles=(0.5,), h0s=(-1e-3,)), dict(angles=(float("nan"),), h0s=(1e-3,))])
def test_phase_spec_refuses_bad_axes(bad):
    with pytest.raises(ConfigError):
        PhaseSpec2D(case=PointFailureCase(**TINY), **bad)


def test_figure_command_line_refuses_an_unwritable_folder(tiny_run, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(SystemExit) as exc:
        _point2d.main(centreline.make, centreline.NAME, [str(tiny_run), "--out", str(blocker / "sub")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.startswith("error: --out") and f"{str(blocker)!r} is not a folder" in err
