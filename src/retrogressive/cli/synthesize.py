"""``retrogressive synthesize``: known-answer overhead movie and profilometer scans from a simulation."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..friction import HystereticFriction
from ._common import UnitCommand, ANGLE, DOMAIN_LENGTH, LENGTH, TIME, display_degrees, emit, fmt_cm_s, fmt_mm, json_option, law_options, law_summary
from ._experiment import MAX_FPS, MAX_PX_PER_MM, bounded, check_writable, force_option, positive
from ..contract.clitypes import QuantityType


MAX_FRAME_SIDE = 16384
"""Largest frame side (px); a frame of 16384 x 16384 px already takes a few GiB to render."""
BYTES_PER_PIXEL = 48
"""Memory taken per pixel of a frame while rendering: an estimate (a handful of float64 working arrays), used only
to refuse a frame size that cannot fit before any work."""


@click.command("synthesize", cls=UnitCommand)
@click.option("--angle", type=ANGLE, default="27.5", show_default=True, help="Slope angle in degrees.")
@click.option("--h0", type=LENGTH, default="0.95mm", show_default=True, help="Static layer (bare number = mm).")
@click.option("--length", type=DOMAIN_LENGTH, default="100mm", show_default=True,
              help="Chute length WITH a unit, e.g. 100mm or 0.1m (a bare number is refused, as for every domain length).")
@click.option("--layer-end", type=DOMAIN_LENGTH, default="60mm", show_default=True,
              help="End of the static layer WITH a unit, e.g. 60mm.")
@click.option("--cells", type=int, default=2000, show_default=True, help="Grid cells of the simulation.")
@click.option("--t-end", type=TIME, default="0.6", show_default=True, help="Simulated time (bare number = s; or 600ms).")
@click.option("--lambda", "lam", type=float, default=2.45, show_default=True, help="λ of the velocity profile (4.1).")
@law_options
@click.option("--movie", type=click.Path(path_type=Path), default=None,
              help="Overhead movie: a folder of PNGs (no suffix), .mkv/.avi (lossless FFV1) or .mp4 (H.264).")
@click.option("--fps", type=float, default=200.0, show_default=True, help="Frames per second.")
@click.option("--scale", type=float, default=None, metavar="PX_PER_MM",
              help="Pixels per mm [default: the chute fills the frame width].")
@click.option("--frame-size", default="1400x1024", show_default=True, metavar="WxH", help="Frame size in pixels.")
@click.option("--camera-noise", type=float, default=0.0, show_default=True, help="Camera noise (grey levels of 255).")
@click.option("--exposure", type=QuantityType("time", allow_zero=True), default="0", show_default=True,
              help="Exposure for motion blur (bare number = s, or e.g. 2ms; <= 1/fps).")
@click.option("--scans", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Profilometer scans: .nc or .csv.")
@click.option("--scan-interval", type=TIME, default="1ms", show_default=True,
              help="Time between scans (bare number = s, or e.g. 1ms).")
@click.option("--scan-noise", type=QuantityType("thickness", allow_zero=True), default="0.13mm", show_default=True,
              help="Thickness noise (bare number = mm, as for every thickness; 0 for none).")
@click.option("--save-simulation", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also keep the simulation (netCDF).")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True, help="Seed of the texture and noise.")
@force_option
@json_option
def synthesize_command(angle: float, h0: float, length: float, layer_end: float, cells: int, t_end: float, lam: float,
                       law: HystereticFriction, material: str, movie: Path | None, fps: float, scale: float | None,
                       frame_size: str, camera_noise: float, exposure: float, scans: Path | None, scan_interval: float,
                       scan_noise: float, save_simulation: Path | None, seed: int, force: bool, as_json: bool) -> None:
    """Simulate a retrogressive failure and film and scan it: test data with a known answer.

    The movie's grains are fixed in static regions and carried at the reconstructed surface velocity
    (4.1)-(4.2) once the front has passed; the scans are h(x, t) plus Gaussian noise.  The answers the
    analysis tools must recover (the simulation's own front speed and surface speed) are printed.
    """
    from ..cases import FailureCase, run_case
    from ..errors import ConfigError
    from ..experiment.synthesize import CameraModel, Profilometer, known_answers, profilometer_scans, render_frames, \
        write_movie

    if movie is None and scans is None:
        raise click.UsageError("give --movie PATH and/or --scans PATH")
    bounded("--fps", fps, MAX_FPS, "frames per second")
    positive("--t-end", t_end, "seconds")
    bounded("--scan-interval", scan_interval, t_end, "seconds (at most --t-end)")
    if scale is not None:
        bounded("--scale", scale, MAX_PX_PER_MM, "pixels per mm")
    from ..analysis.velocity_profile import surface_to_mean_ratio
    from ..errors import DomainError
    from ..ranges import MAX_THICKNESS

    try:  # the one rule for lambda, as in wave: [0, 500], 0 the plug flow
        surface_to_mean_ratio(lam)
    except DomainError as exc:
        raise click.BadParameter(str(exc), param_hint="--lambda") from None
    if not (math.isfinite(scan_noise) and 0 <= scan_noise <= MAX_THICKNESS):
        raise click.BadParameter(f"{scan_noise!r} m must lie in [0, {MAX_THICKNESS:g}] m", param_hint="--scan-noise")
    for label, value, high in (("--camera-noise", camera_noise, 255.0), ("--exposure", exposure, 1.0 / fps)):
        if not (math.isfinite(value) and 0.0 <= value <= high):
            raise click.BadParameter(f"{value!r} must lie in [0, {high:g}]", param_hint=label)
    try:
        width, height = (int(v) for v in frame_size.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"{frame_size!r} must be WIDTHxHEIGHT in pixels, e.g. 1400x1024",
                                 param_hint="--frame-size") from None
    if not (16 <= width <= MAX_FRAME_SIDE and 16 <= height <= MAX_FRAME_SIDE):
        raise click.BadParameter(f"{frame_size!r}: each side must lie in [16, {MAX_FRAME_SIDE}] pixels",
                                 param_hint="--frame-size")
    if movie is not None:
        from ..resources import require_memory

        require_memory(BYTES_PER_PIXEL * width * height, what=f"rendering {width} x {height} px frames")
    if movie is not None and movie.suffix.lower() not in ("", ".mkv", ".avi", ".mp4"):
        raise ConfigError(f"--movie {str(movie)!r} must be a folder (no suffix), .mkv, .avi or .mp4")
    if scans is not None and scans.suffix.lower() not in (".nc", ".csv"):
        raise ConfigError(f"--scans {str(scans)!r} must end in .nc or .csv")
    for label, target in (("--movie", movie), ("--scans", scans), ("--save-simulation", save_simulation)):
        if target is not None:
            check_writable(target, label, force=force)
    camera = CameraModel(width=width, height=height, scale=(scale * 1e3 if scale else width / length), fps=fps,
                         exposure=exposure, noise=camera_noise, seed=seed) if movie is not None else None
    interval = min([1.0 / fps] * (movie is not None) + [scan_interval] * (scans is not None))
    case = FailureCase(zeta=angle, h0=h0, friction=law, length=length, layer_end=layer_end, cells=cells, t_end=t_end,
                       output_interval=interval, velocity_lambda=lam)
    run = run_case(case)
    ds = run.dataset
    answers = known_answers(ds)
    data: dict = {"angle_deg": display_degrees(angle), **answers, **law_summary(law, material), "lambda": lam}
    run_summary = run.summary()
    data["simulation_reason"] = run_summary.get("h_inf_reason") or run_summary.get("wave_speed_reason") or None
    if save_simulation is not None:
        from ..io.netcdf import write_netcdf

        write_netcdf(ds, save_simulation)
        data["simulation"] = str(save_simulation)
    if movie is not None:
        count = write_movie(render_frames(ds, camera, lam=lam), movie, camera)
        data.update(movie=str(movie), frames=count, fps=fps, scale_px_per_m=camera.scale,
                    frame_width=width, frame_height=height, camera_noise=camera_noise, exposure=exposure)
    if scans is not None:
        t0, t1 = answers["front_speed_window"]
        prof = Profilometer(interval=scan_interval, noise=scan_noise, seed=seed,
                            t_start=t0 if math.isfinite(t0) else 0.0, t_stop=t1 if math.isfinite(t1) else None)
        sds = profilometer_scans(ds, prof, x_end=layer_end)
        sds.attrs.update({k: v for k, v in answers.items() if isinstance(v, float)})
        if scans.suffix.lower() == ".nc":
            from ..io.netcdf import write_netcdf

            write_netcdf(sds, scans)
        else:
            from ..experiment.scans import write_scans_csv

            write_scans_csv(sds, scans)
        data.update(scans=str(scans), scan_count=int(sds.sizes["t"]), scan_noise=scan_noise,
                    scan_interval=scan_interval)
    rows = [
        ("case", f"zeta = {math.degrees(angle):g} deg, h0 = {fmt_mm(h0)}, {cells} cells, {t_end:g} s"),
        ("front speed |u_w|", f"{fmt_cm_s(answers['front_speed'])}  (simulation's front track, "
                              f"t = {answers['front_speed_window'][0]:.3f}-{answers['front_speed_window'][1]:.3f} s)"),
        ("surface speed u_s", f"{fmt_cm_s(answers['surface_speed'])}  (downstream, lambda = {lam:g})"),
        ("far field h_inf", fmt_mm(answers["h_inf"])),
    ]
    if movie is not None:
        rows.append(("movie", f"{movie} ({data['frames']} frames, {width} x {height} px, {camera.scale * 1e-3:.4g} px/mm)"))
    if scans is not None:
        rows.append(("scans", f"{scans} ({data['scan_count']} scans, noise {fmt_mm(scan_noise)})"))
    emit(data, as_json, rows, "Synthetic experiment (known answers from the simulation)", "synthesize")
