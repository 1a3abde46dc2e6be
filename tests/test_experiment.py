"""Experiment analysis (issue 15): frame readers, space–time speeds, moving-frame profiles, synthesis, CLI.

The closed-loop tests synthesize a movie and scans from a (coarse) simulation and check that the
tools recover the simulation's own numbers: the front speed from its front track, the surface
speed from its reconstructed u_s over the analysed windows, the profile from its noise-free scans.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from retrogressive.cases import FailureCase, run_case
from retrogressive.cli import main
from retrogressive.errors import DomainError
from retrogressive.exact import wave_profile
from retrogressive.experiment.frames import LineSelection, Roi, open_frames
from retrogressive.experiment.profiles import analyse_profile, check_speed
from retrogressive.experiment.scans import Scans, read_scans, write_scans_csv
from retrogressive.experiment.spacetime import SpaceTimeImage, analyse, build_spacetime, reference_surface_speed
from retrogressive.experiment.synthesize import (
    CameraModel, Profilometer, SurfaceFlow, known_answers, profilometer_scans, render_frames, write_movie,
)
from retrogressive.friction import glass_ballotini_2019
from retrogressive.io.netcdf import write_netcdf


def front_reference(ds, t0, t1):
    t, x = ds["t_diag"].values, ds["front_position"].values
    sel = np.isfinite(x) & (t >= t0) & (t <= t1)
    return -float(np.polyfit(t[sel], x[sel], 1)[0])


def flat(sds, var="h"):
    tt, xx = np.meshgrid(sds["t"].values, sds["x"].values, indexing="ij")
    return Scans(time=tt.ravel(), x=xx.ravel(), h=sds[var].values.ravel())


@pytest.fixture(scope="module")
def simulation():
    """The fig. 4 case (27.5 deg, h0 = 0.95 mm) on 800 cells, snapshots every 2 ms."""
    return run_case(FailureCase(zeta=math.radians(27.5), h0=0.95e-3, cells=800, output_interval=2e-3)).dataset


@pytest.fixture(scope="module")
def small_movie(tmp_path_factory, simulation):
    """A 1400 x 8 px lossless movie and the same frames as PNGs, 100 fps."""
    cam = CameraModel(height=8, fps=100.0, noise=5.0, seed=3)
    root = tmp_path_factory.mktemp("movie")
    frames = list(render_frames(simulation, cam))
    write_movie(iter(frames), root / "m.mkv", cam)
    write_movie(iter(frames), root / "frames", cam)
    return cam, frames, root


# ---------------------------------------------------------------------------- closed loop (small)
def test_spacetime_recovers_the_simulations_front_and_surface_speed(simulation):
    cam = CameraModel(height=8, noise=5.0, seed=1)
    lines = np.array([f[4] for f in render_frames(simulation, cam)], dtype=np.float32)
    res = analyse(SpaceTimeImage(data=lines, fps=cam.fps, scale=cam.scale))
    f_ref = front_reference(simulation, res.front.t_start, res.front.t_end)
    assert res.front.speed == pytest.approx(f_ref, rel=0.01)
    assert res.front.speed_stderr < 0.01 * f_ref
    s_ref = reference_surface_speed(SurfaceFlow(simulation), res.streaks)
    assert res.streaks.speed == pytest.approx(s_ref, rel=0.01)
    # ... and the run's own downstream surface speed (median over the uniform region at one time).
    assert res.streaks.speed == pytest.approx(simulation.attrs["u_surface_m_s"], rel=0.015)
    assert res.front.t_end - res.front.t_start > 0.3


def test_profiles_recover_the_simulations_speed_and_profile_within_the_noise(simulation):
    answers = known_answers(simulation)
    t0, t1 = answers["front_speed_window"]
    sds = profilometer_scans(simulation, Profilometer(interval=2e-3, t_start=t0, t_stop=t1, noise=0.13e-3, seed=4),
                             x_end=0.06)
    prof = analyse_profile(flat(sds))
    assert prof.speed_source == "auto"
    assert prof.speed == pytest.approx(answers["front_speed"], rel=0.01)
    clean = analyse_profile(flat(sds, "h_true"), speed=answers["front_speed"])
    sel = (prof.xi >= -5e-3) & (prof.xi <= 20e-3)
    z = (prof.h[sel] - np.interp(prof.xi[sel], clean.xi, clean.h)) / prof.h_stderr[sel]
    assert np.sqrt(np.mean(z**2)) < 1.3
    assert prof.noise == pytest.approx(0.13e-3, rel=0.05)
    assert abs(prof.thickness_drop - clean.thickness_drop) < 3 * prof.thickness_drop_stderr + 2e-6
    # ξ = 0 sits on the simulation's own front line x_f = x0 − |u_w| t, to a few cells.
    t, x = simulation["t_diag"].values, simulation["front_position"].values
    keep = (t >= t0) & np.isfinite(x)
    assert abs(prof.failure_shift - np.polyfit(t[keep], x[keep], 1)[1]) < 0.5e-3


def test_profile_of_the_exact_wave_is_recovered():
    """Scans made from the exact travelling wave (5.8): speed, levels and failure point come back."""
    law = glass_ballotini_2019()
    zeta, h0 = math.radians(27.5), 0.95e-3
    wave = wave_profile(law, zeta, h0, far_field_rtol=1e-4)
    speed = wave.solution.wave_speed
    rng = np.random.default_rng(0)
    times = np.arange(0.0, 0.3, 2e-3)
    x = np.arange(0.0, 0.06, 0.1e-3)
    tt, xx = np.meshgrid(times, x, indexing="ij")
    xi = xx + speed * tt - 0.04  # failure point at x = 0.04 m − |u_w| t
    h = np.where(xi <= wave.xi_end, wave.thickness(np.minimum(xi, wave.xi_end)), wave.h_inf)
    scans = Scans(time=tt.ravel(), x=xx.ravel(), h=h.ravel() + rng.normal(0, 0.13e-3, h.size))
    prof = analyse_profile(scans)
    assert prof.speed == pytest.approx(speed, rel=0.01)
    assert prof.failure_shift == pytest.approx(0.04, abs=0.4e-3)
    assert prof.h0 == pytest.approx(h0, abs=3 * prof.h0_stderr + 1e-6)
    assert prof.h_inf == pytest.approx(wave.h_inf, abs=3 * prof.h_inf_stderr + 2e-6)


# ---------------------------------------------------------------------------- readers
def test_video_and_folder_readers_give_the_rendered_lines(small_movie):
    cam, frames, root = small_movie
    expect = np.array([f[4] for f in frames], dtype=np.float32)
    for path in (root / "m.mkv", root / "frames"):
        src = open_frames(path)
        assert (src.width, src.height) == (cam.width, cam.height)
        img = build_spacetime(src, LineSelection(index=4), fps=cam.fps, scale=cam.scale)
        np.testing.assert_array_equal(img.data, expect)
    src = open_frames(root / "m.mkv")
    roi = Roi(x0=100, y0=2, x1=900, y1=8)
    img = build_spacetime(src, LineSelection(roi=roi, band=2), fps=cam.fps, scale=cam.scale, start=3, stop=10)
    ref = np.array([f[4:6, 100:900].mean(axis=0) for f in frames[3:10]], dtype=np.float32)
    np.testing.assert_allclose(img.data, ref, rtol=1e-6)
    assert img.t[0] == pytest.approx(3 / cam.fps)
    col = build_spacetime(src, LineSelection(axis="column", index=700), fps=cam.fps, scale=cam.scale, stop=2)
    np.testing.assert_array_equal(col.data, np.array([f[:, 700] for f in frames[:2]], dtype=np.float32))


def test_reader_errors(tmp_path, small_movie):
    cam, _, root = small_movie
    bad = tmp_path / "bad.mp4"
    bad.write_text("not a video")
    with pytest.raises(DomainError, match="cannot read video"):
        open_frames(bad)
    with pytest.raises(DomainError, match="no such file"):
        open_frames(tmp_path / "missing.avi")
    with pytest.raises(DomainError, match="no frame images"):
        open_frames(tmp_path)
    src = open_frames(root / "frames")
    with pytest.raises(DomainError, match="--row 8 lies outside the frame: rows 0..7"):
        LineSelection(index=8).box(src.width, src.height)
    with pytest.raises(DomainError, match="--roi .* lies outside the frame"):
        LineSelection(roi=Roi(x0=0, y0=0, x1=1500, y1=4)).box(src.width, src.height)
    with pytest.raises(DomainError, match="outside the ROI's rows 2..3"):
        LineSelection(index=5, roi=Roi(x0=0, y0=2, x1=100, y1=4)).box(src.width, src.height)


def test_scans_readers_agree_and_need_time_and_units(tmp_path, simulation):
    sds = profilometer_scans(simulation, Profilometer(interval=0.05, noise=0.0), x_end=0.06)
    write_netcdf(sds, tmp_path / "s.nc")
    write_scans_csv(sds, tmp_path / "s.csv")
    a, b = read_scans(tmp_path / "s.nc"), read_scans(tmp_path / "s.csv")
    assert a.count == b.count == sds.sizes["t"]
    np.testing.assert_allclose(a.h, b.h, atol=6e-9)  # CSV keeps 1e-5 mm
    np.testing.assert_allclose(a.x, b.x, atol=1e-9)
    (tmp_path / "no_time.csv").write_text("x [mm],h [mm]\n1,0.9\n2,0.9\n")
    with pytest.raises(DomainError, match="no time column"):
        read_scans(tmp_path / "no_time.csv")
    (tmp_path / "no_unit.csv").write_text("time,x [mm],h [mm]\n0,1,0.9\n0.1,2,0.9\n")
    with pytest.raises(DomainError, match="column 'time' .* has no unit"):
        read_scans(tmp_path / "no_unit.csv")
    xr.Dataset({"h": (("scan", "x"), np.ones((2, 3)), {"units": "m"})},
               coords={"x": ("x", [0.0, 1.0, 2.0], {"units": "m"})}).to_netcdf(tmp_path / "no_time.nc")
    with pytest.raises(DomainError, match="no time column"):
        read_scans(tmp_path / "no_time.nc")


def test_speed_sign_convention():
    assert check_speed(0.085) == 0.085
    with pytest.raises(DomainError, match="must be > 0: it is the upslope front speed"):
        check_speed(-0.085)


def test_synthetic_movie_keeps_static_grains_still(simulation):
    cam = CameraModel(height=8, seed=0)
    frames = list(render_frames(simulation, cam, frames=30))
    # The top of the layer (x < 20 mm) is still static after 0.15 s: the pixels there never change.
    upslope = cam.pixel_x() < 0.02
    assert all(np.array_equal(f[:, upslope], frames[0][:, upslope]) for f in frames)
    downstream = (cam.pixel_x() > 0.05) & (cam.pixel_x() < 0.058)
    assert not np.array_equal(frames[-1][:, downstream], frames[0][:, downstream])


# ---------------------------------------------------------------------------- CLI
class _Result:
    def __init__(self, stdout: str, stderr: str):
        self.stdout, self.stderr = stdout, stderr


def cli(args, expect=0):
    """Run ``retrogressive ARGS`` in-process (the group's own error handling, exit status and streams)."""
    result = CliRunner().invoke(main, list(args), prog_name="retrogressive")
    assert result.exit_code == expect, (result.output, result.exception)
    return _Result(result.stdout, result.stderr)


def test_console_script_reports_errors_in_one_line(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "retrogressive", "spacetime", str(tmp_path / "none.mp4"), "--fps",
                           "200", "--scale", "14"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: cannot read video {str(tmp_path / 'none.mp4')!r}: no such file or folder"


def test_cli_spacetime_and_profiles_json(tmp_path, small_movie, simulation):
    cam, _, root = small_movie
    out = cli(["spacetime", str(root / "frames"), "--fps", "100", "--scale", "14", "--json",
               "--out", str(tmp_path / "st.png")])
    data = json.loads(out.stdout)
    for key in ("wave_speed", "wave_speed_stderr", "surface_speed", "surface_speed_stderr", "frames", "fps"):
        assert key in data
    assert data["frames"] == len(small_movie[1]) and data["fps"] == 100
    assert data["wave_speed"] == pytest.approx(simulation.attrs["wave_speed_m_s"], rel=0.02)
    assert (tmp_path / "st.png").stat().st_size > 10_000
    answers = known_answers(simulation)
    sds = profilometer_scans(simulation, Profilometer(interval=4e-3, t_start=answers["front_speed_window"][0],
                                                      noise=0.05e-3), x_end=0.06)
    write_scans_csv(sds, tmp_path / "s.csv")
    out = cli(["profiles", str(tmp_path / "s.csv"), "--speed", f"{answers['front_speed'] * 100}cm/s", "--angle",
               "27.5", "--h0", "0.95mm", "--json", "--out", str(tmp_path / "p.png")])
    data = json.loads(out.stdout)
    for key in ("thickness_drop", "transition_length", "noise", "h0", "h_inf", "exact_h_inf", "exact_wave_speed"):
        assert data[key] is not None
    assert data["wave_speed_source"] == "given"
    assert data["noise"] == pytest.approx(0.05e-3, rel=0.1)
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_cli_lambda():
    from retrogressive.analysis import surface_to_mean_ratio

    ratio = surface_to_mean_ratio(2.45)
    out = cli(["lambda", "--surface-speed", f"{ratio}m/s", "--mean-speed", "1m/s", "--json"])
    assert json.loads(out.stdout)["lambda"] == pytest.approx(2.45, rel=1e-9)
    out = cli(["lambda", "--surface-speed", "8.5cm/s", "--mean-speed", "0.032m/s"])
    assert "2.42" in out.stdout
    # a plug flow (u_s = ū) is the limit lambda = 0, which `wave --lambda 0` accepts too
    assert json.loads(cli(["lambda", "--surface-speed", "3", "--mean-speed", "3", "--json"]).stdout)["lambda"] == 0.0
    err = cli(["lambda", "--surface-speed", "2.9", "--mean-speed", "3"], expect=2).stderr
    assert err.startswith("error:") and "0.9666" in err and "outside [1, 500]" in err


def test_cli_synthesize_writes_movie_and_scans(tmp_path):
    # 0.3 s: at 0.2 s the flow behind the wave is not yet uniform, so the run has no h_inf / u_s to give
    out = cli(["synthesize", "--cells", "400", "--t-end", "0.3", "--frame-size", "200x16", "--movie",
               str(tmp_path / "m.mkv"), "--scans", str(tmp_path / "s.nc"), "--scan-interval", "0.01", "--json"])
    data = json.loads(out.stdout)
    assert data["frames"] == 61 and data["scan_count"] > 5
    assert data["wave_speed"] > 0 and data["surface_speed"] > 0
    assert open_frames(tmp_path / "m.mkv").width == 200
    assert read_scans(tmp_path / "s.nc").count == data["scan_count"]


@pytest.mark.parametrize("args, message", [
    (["spacetime", "{bad}", "--fps", "200", "--scale", "14"], "cannot read video"),
    (["spacetime", "{movie}", "--fps", "0", "--scale", "14"], "--fps"),
    (["spacetime", "{movie}", "--fps", "-5", "--scale", "14"], "--fps"),
    (["spacetime", "{movie}", "--fps", "nan", "--scale", "14"], "--fps"),
    (["spacetime", "{movie}", "--fps", "200", "--scale", "0"], "--scale"),
    (["spacetime", "{movie}", "--fps", "200", "--scale", "14", "--row", "99"], "--row 99 lies outside the frame"),
    (["spacetime", "{movie}", "--fps", "200", "--scale", "14", "--roi", "0,0,2000,8"], "--roi 0,0,2000,8 lies outside"),
    (["profiles", "{no_time}"], "no time column"),
    (["profiles", "{scans}", "--speed", "-8.5"], "must be > 0: it is the upslope front speed"),
    (["profiles", "{scans}", "--speed", "8.5", "--auto"], "not both"),
])
def test_cli_bad_input_exits_2_with_one_line(tmp_path, small_movie, simulation, args, message):
    _, _, root = small_movie
    (tmp_path / "bad.avi").write_bytes(b"\x00" * 100)
    (tmp_path / "no_time.csv").write_text("x [mm],h [mm]\n1,0.9\n")
    (tmp_path / "s.csv").write_text("time [s],x [mm],h [mm]\n0,1,0.9\n0.1,2,0.9\n")
    names = {"bad": tmp_path / "bad.avi", "movie": root / "m.mkv", "no_time": tmp_path / "no_time.csv",
             "scans": tmp_path / "s.csv"}
    args = [a.format(**names) for a in args]
    err = cli(args, expect=2).stderr
    assert err.startswith("error:") and message in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------------------- slow: full resolution
@pytest.mark.slow
@pytest.mark.parametrize("zeta_deg, h0", [(27.5, 0.95e-3), (27.5, 0.59e-3), (26.5, 1.2e-3)])
def test_closed_loop_full_resolution(zeta_deg, h0, full_resolution):
    cells = 2000 if full_resolution else 1200
    ds = run_case(FailureCase(zeta=math.radians(zeta_deg), h0=h0, cells=cells, output_interval=1e-3)).dataset
    for noise in (0.0, 5.0):
        cam = CameraModel(height=8, noise=noise, seed=1)
        lines = np.array([f[4] for f in render_frames(ds, cam)], dtype=np.float32)
        res = analyse(SpaceTimeImage(data=lines, fps=cam.fps, scale=cam.scale))
        assert res.front.speed == pytest.approx(front_reference(ds, res.front.t_start, res.front.t_end), rel=0.01)
        assert res.streaks.speed == pytest.approx(reference_surface_speed(SurfaceFlow(ds), res.streaks), rel=0.01)
    answers = known_answers(ds)
    t0, t1 = answers["front_speed_window"]
    sds = profilometer_scans(ds, Profilometer(t_start=t0, t_stop=t1, noise=0.13e-3, seed=2), x_end=0.06)
    prof = analyse_profile(flat(sds), speed=answers["front_speed"])
    clean = analyse_profile(flat(sds, "h_true"), speed=answers["front_speed"])
    sel = (prof.xi >= -5e-3) & (prof.xi <= 20e-3)
    z = (prof.h[sel] - np.interp(prof.xi[sel], clean.xi, clean.h)) / prof.h_stderr[sel]
    assert np.sqrt(np.mean(z**2)) < 1.2


def test_renderer_copes_with_a_tiny_last_snapshot_interval(simulation):
    """A run's end state is stored however close to the previous snapshot; the marker steps must not shrink to it."""
    head = simulation[["h", "u"]].isel(t=slice(0, 11))
    tail = head.isel(t=[-1]).assign_coords(t=head["t"].values[-1:] + 1e-9)
    ds = xr.concat([head, tail], dim="t")
    frames = list(render_frames(ds, CameraModel(height=8, fps=200.0)))
    assert len(frames) == 5


def test_benchmark_script_runs(tmp_path):
    """benchmarks/bench_spacetime.py end to end on 30 frames of one format (its figures are not checked)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_spacetime.py"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    proc = subprocess.run([sys.executable, str(script), "--frames", "30", "--formats", "png", "--workdir",
                           str(tmp_path)], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "\npng | " in proc.stdout and "pinned to one core" in proc.stdout


def test_characteristic_batches_see_the_error_that_each_grain_carries():
    """A streak's error travels with its grain (one ξ = x − u t): batches along ξ see it, batches in time do not."""
    from retrogressive.experiment.spacetime import _characteristic_stderr

    rng = np.random.default_rng(7)
    grains, times, sigma, u = 64, 40, 1e-3, 0.08
    xi = np.repeat(np.linspace(0.0, 0.05, grains), times)
    offset = np.repeat(rng.normal(0.0, sigma, grains), times)  # the same for every window of one grain
    speeds = u + offset + rng.normal(0.0, 1e-5, grains * times)
    true_se = sigma / math.sqrt(grains)
    got = _characteristic_stderr(speeds, xi)
    assert 0.5 * true_se < got < 2.0 * true_se
    t = np.tile(np.arange(times), grains)  # batches in time each hold every grain: they see ~nothing of it
    by_time = np.array([speeds[(t >= a) & (t < a + 5)].mean() for a in range(0, times, 5)])
    assert by_time.std(ddof=1) / math.sqrt(by_time.size) < 0.1 * true_se
    assert math.isnan(_characteristic_stderr(speeds[:20], xi[:20]))  # too few windows for 8 batches


def test_detrended_batches_do_not_count_the_flows_steady_structure_as_error():
    """u_s that varies along the wave (a function of the distance behind the front) is no error: the batch
    means of the residuals about the mean at the same distance see only the measurement's own scatter."""
    from retrogressive.experiment.spacetime import _characteristic_stderr, _detrended

    rng = np.random.default_rng(3)
    n, noise, u = 4000, 1e-4, 0.08
    eta = rng.uniform(5e-3, 50e-3, n)  # distance behind the front (m)
    t = rng.uniform(0.15, 0.6, n)
    speeds = u * (1 + 0.01 * np.tanh((eta - 10e-3) / 5e-3)) + rng.normal(0.0, noise, n)
    xi = eta - 0.17 * t  # the characteristics cross the wave's structure
    raw = _characteristic_stderr(speeds, xi)
    got = _characteristic_stderr(_detrended(speeds, eta, 2.3e-3), xi)
    assert 0.4 * noise / math.sqrt(n) < got < 2.0 * noise / math.sqrt(n)
    assert raw > 5 * got  # the structure, counted as error, would widen the interval several times
    # The flow behind the wave also changes slowly in time: each time group's mean is taken out too.
    groups = np.floor((t - 0.15) / 0.04).astype(int)
    drifting = speeds + 2e-4 * (t - 0.15) / 0.45
    assert _characteristic_stderr(_detrended(drifting, eta, 2.3e-3), xi) > 1.5 * got
    both = _characteristic_stderr(_detrended(drifting, eta, 2.3e-3, groups), xi)
    assert 0.4 * noise / math.sqrt(n) < both < 2.0 * noise / math.sqrt(n)
    # ... while an error carried by each grain (one xi) survives the model: it is what the batches must see.
    grain = np.floor((xi - xi.min()) / 2e-3).astype(int)
    offsets = rng.normal(0.0, 10 * noise, grain.max() + 1)[grain]
    carried = _characteristic_stderr(_detrended(speeds + offsets, eta, 2.3e-3, groups), xi)
    assert carried > 3 * both


def test_front_fit_leaves_out_the_start_up_transient():
    """A front that lags behind its steady line at first (the wave still forming) does not bias the fitted
    speed: the first quarter of the tracked stretch is left out (``skip_start``)."""
    from retrogressive.experiment.spacetime import detect_front

    rng = np.random.default_rng(5)
    frames, pixels, v = 160, 1200, 5.0  # px per frame, upslope
    n = np.arange(frames)
    lag = np.where(n < 30, 6.0 * (1 - n / 30), 0.0)  # the start-up: up to 6 px behind, gone after 30 frames
    front = 1100 - v * n + lag
    static = rng.uniform(60, 200, pixels)
    data = np.empty((frames, pixels), dtype=np.float32)
    j = np.arange(pixels)
    for k in range(frames):
        moving = j >= front[k]
        data[k] = np.where(moving, rng.uniform(60, 200, pixels), static)
    image = SpaceTimeImage(data=data, fps=100.0, scale=10_000.0)
    truth = v * image.fps / image.scale
    steady = detect_front(image)
    assert steady.t_start > 0.2 * frames / image.fps
    assert steady.speed == pytest.approx(truth, rel=2e-3)
    whole = detect_front(image, skip_start=0.0)
    assert abs(whole.speed - truth) > 2 * abs(steady.speed - truth)
    with pytest.raises(DomainError, match="skip_start"):
        detect_front(image, skip_start=1.0)


def test_reference_surface_speed_counts_only_the_part_of_a_window_the_flow_covers():
    """Past the snout the camera sees the static bed, not a surface speed of zero: the closed-loop truth
    averages u_s over the covered part of each window."""
    from retrogressive.experiment.spacetime import StreakFamily

    x = np.linspace(0.0, 0.01, 201)
    t = np.array([0.0, 1.0])
    h = np.where(x < 5e-3, 1e-3, 0.0)
    flow = SurfaceFlow(xr.Dataset({"h": (("t", "x"), np.stack([h, h])), "u": (("t", "x"), np.stack([0.05 * (h > 0)] * 2))},
                                  coords={"t": t, "x": x}))
    one = np.array([0.5])
    fam = StreakFamily(speed=math.nan, speed_stderr=math.nan, lag=1, samples=1, windows=1, t_mid=one,
                       x_from=np.array([3e-3]), x_to=np.array([7e-3]), speeds=one, all_speeds=one)
    assert reference_surface_speed(flow, fam, samples=9) == pytest.approx(0.05 * flow.ratio, rel=1e-9)
    bare = StreakFamily(speed=math.nan, speed_stderr=math.nan, lag=1, samples=1, windows=1, t_mid=one,
                        x_from=np.array([6e-3]), x_to=np.array([8e-3]), speeds=one, all_speeds=one)
    assert math.isnan(reference_surface_speed(flow, bare))
