r"""Synthetic, known-answer experimental data made from a simulation: an overhead movie and profilometer scans.

**Overhead movie.**  The camera looks down on the chute; image columns run downslope (x increases to
the right, ``scale`` pixels per metre, pixel centre c at x = x_origin + (c + ½)/scale).  The free
surface carries a grain texture: Gaussian grains of ``grain_diameter`` at random places, drawn once
at t = 0.  A surface grain starting at X moves with the reconstructed surface velocity (4.1)–(4.2),

.. math:: \frac{\mathrm dx_p}{\mathrm dt} = u_s(x_p, t) = \bar u(x_p, t)\,\frac{\lambda e^\lambda}{e^\lambda - 1},

with ū from the simulation's snapshots, interpolated linearly in x and t, so grains stay exactly
where they are in static regions (ū = 0 exactly there) and start moving when the front passes.
The paths of dense Lagrangian markers (four per pixel) are integrated with Heun's method in
sub-steps of at most a quarter of the median snapshot interval; the image at time t samples the initial
texture at the initial position X(x, t) of the grain now at x (the 1-D flow keeps the markers in
order, so X(x, t) is a monotone interpolation).  Where the layer is thinner than ``h_visible`` the
camera sees the bare, coarser bed texture instead.  Optional: Gaussian camera noise (grey levels)
and motion blur, the mean of ``blur_samples`` images over the exposure time centred on each frame.

**Profilometer scans.**  h(x, t) every ``interval`` seconds on a fixed x grid, interpolated
linearly from the snapshots, plus Gaussian noise of ``noise`` (the paper's 0.13 mm, one grain diameter).
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import xarray as xr

from ..analysis.velocity_profile import DEFAULT_LAMBDA, surface_to_mean_ratio
from ..errors import ConfigError, DomainError
from ..contract.guard import atomic_path

__all__ = ["CameraModel", "Profilometer", "SurfaceFlow", "render_frames", "write_movie", "profilometer_scans",
           "known_answers"]

TEXTURE_OVERSAMPLING = 4
"""Texture samples (and surface markers) per pixel along the chute."""


@dataclass(frozen=True, kw_only=True)
class CameraModel:
    """An overhead camera looking down on the chute (SI; pixels and grey levels where stated)."""

    width: int = 1400
    """Pixels along the chute (downslope to the right)."""
    height: int = 1024
    """Pixels across the chute."""
    scale: float = 14_000.0
    """Pixels per metre (14 px/mm: 1400 px span the 0.1 m chute)."""
    x_origin: float = 0.0
    """Downslope position (m) of the left edge of the image."""
    fps: float = 200.0
    """Frames per second (the paper's camera: 200)."""
    exposure: float = 0.0
    """Exposure time (s) for motion blur, at most 1/fps; 0: instantaneous."""
    blur_samples: int = 5
    """Images averaged over the exposure when ``exposure`` > 0."""
    noise: float = 0.0
    """Standard deviation of the Gaussian camera noise (grey levels of 255)."""
    grain_diameter: float = 0.14e-3
    """Diameter of the surface grains (m); the paper's ballotini are 125–160 μm."""
    bed_grain_diameter: float = 0.875e-3
    """Diameter of the beads glued to the bed (m), seen where the chute is bare."""
    h_visible: float = 1e-5
    """Thinner layers than this (m) show the bed."""
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            if getattr(self, name) < 8:
                raise ConfigError(f"camera {name} = {getattr(self, name)!r} px must be >= 8")
        for name in ("scale", "fps", "grain_diameter", "bed_grain_diameter"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"camera {name} = {value!r} must be a finite number > 0")
        if not (math.isfinite(self.exposure) and 0 <= self.exposure <= 1.0 / self.fps + 1e-12):
            raise ConfigError(f"exposure = {self.exposure!r} s must lie in [0, 1/fps = {1 / self.fps:.6g} s]")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ConfigError(f"camera noise = {self.noise!r} grey levels must be finite and >= 0")
        if self.blur_samples < 1:
            raise ConfigError(f"blur_samples = {self.blur_samples!r} must be >= 1")

    def pixel_x(self) -> np.ndarray:
        """Downslope position (m) of each pixel column's centre."""
        return self.x_origin + (np.arange(self.width) + 0.5) / self.scale


@dataclass(frozen=True, kw_only=True)
class Profilometer:
    """A laser profilometer measuring h(x) across a fixed window (SI)."""

    interval: float = 1e-3
    """Seconds between scans (the paper: 1 ms)."""
    pitch: float = 0.1e-3
    """Spacing of the measured points along x (m)."""
    x_min: float | None = None
    """Window start (m); ``None``: the chute's upslope end."""
    x_max: float | None = None
    """Window end (m); ``None``: the end of the static layer."""
    t_start: float = 0.0
    t_stop: float | None = None
    noise: float = 0.13e-3
    """Standard deviation of the Gaussian thickness noise (m); the paper's 0.13 mm."""
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("interval", "pitch"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"profilometer {name} = {value!r} must be a finite number > 0")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ConfigError(f"profilometer noise = {self.noise!r} m must be finite and >= 0")


class SurfaceFlow:
    """ū, u_s and h of a simulation Dataset (``h``, ``u`` on ``(t, x)``), linear in t and x."""

    def __init__(self, ds: xr.Dataset, *, lam: float = DEFAULT_LAMBDA) -> None:
        for name in ("h", "u"):
            if name not in ds or ds[name].dims != ("t", "x"):
                raise DomainError(f"the simulation Dataset needs {name!r} on dims ('t', 'x')")
        self.t = np.asarray(ds["t"].values, dtype=float)
        self.x = np.asarray(ds["x"].values, dtype=float)
        if self.t.size < 2 or np.any(np.diff(self.t) <= 0):
            raise DomainError("the simulation needs at least two snapshots at increasing times")
        self.h = np.asarray(ds["h"].values, dtype=float)
        self.u = np.asarray(ds["u"].values, dtype=float)
        if not (np.all(np.isfinite(self.h)) and np.all(np.isfinite(self.u))):
            raise DomainError("the simulation's h or u holds non-finite values")
        self.ratio = surface_to_mean_ratio(lam)
        self.lam = lam

    def _weights(self, t: float) -> tuple[int, float]:
        n = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.t.size - 2))
        w = float(np.clip((t - self.t[n]) / (self.t[n + 1] - self.t[n]), 0.0, 1.0))
        return n, w

    def row(self, field: np.ndarray, t: float) -> np.ndarray:
        n, w = self._weights(t)
        return field[n] if w == 0.0 else (1.0 - w) * field[n] + w * field[n + 1]

    def surface_velocity(self, t: float, x: np.ndarray) -> np.ndarray:
        """u_s (4.2) at time t and positions x (m/s); 0 where the simulation is static."""
        return self.ratio * np.interp(x, self.x, self.row(self.u, t))

    def thickness(self, t: float, x: np.ndarray) -> np.ndarray:
        return np.interp(x, self.x, self.row(self.h, t))

    @property
    def max_step(self) -> float:
        """A quarter of the typical snapshot interval (the last one may be tiny: the run's end state)."""
        return 0.25 * float(np.median(np.diff(self.t)))


class _SurfaceMarkers:
    """Surface grains' positions p(X, t), advanced forward in time with Heun's method."""

    def __init__(self, flow: SurfaceFlow, X: np.ndarray) -> None:
        self.flow = flow
        self.X = X
        self.p = X.copy()
        self.t = float(flow.t[0])

    def advance(self, t_to: float) -> None:
        while self.t < t_to - 1e-15:
            dt = min(self.flow.max_step, t_to - self.t)
            k1 = self.flow.surface_velocity(self.t, self.p)
            k2 = self.flow.surface_velocity(self.t + dt, self.p + dt * k1)
            self.p += 0.5 * dt * (k1 + k2)
            self.t += dt
        np.maximum.accumulate(self.p, out=self.p)  # order is kept by the 1-D flow; guard round-off

    def origin(self, x: np.ndarray) -> np.ndarray:
        """Initial position X of the grain now at x."""
        return np.interp(x, self.p, self.X)


def _texture(rng: np.random.Generator, height: int, length: int, sigma_px: float, oversampling: int,
             density: float) -> np.ndarray:
    """Gaussian grains at random places, ``oversampling`` samples per pixel along axis 1; mean 0, std 1."""
    from scipy.ndimage import gaussian_filter

    img = np.zeros((height, length), dtype=np.float32)
    count = int(density * height * length / oversampling)
    rows = rng.integers(0, height, count)
    cols = rng.integers(0, length, count)
    np.add.at(img, (rows, cols), rng.uniform(0.5, 1.0, count).astype(np.float32))
    img = gaussian_filter(img, sigma=(sigma_px, sigma_px * oversampling), mode="wrap")
    img -= img.mean()
    std = float(img.std())
    return img / std if std > 0 else img


def render_frames(ds: xr.Dataset, camera: CameraModel, *, lam: float = DEFAULT_LAMBDA, frames: int | None = None,
                  ) -> Iterator[np.ndarray]:
    """The movie, one uint8 frame (height × width) at a time, at t = n/fps from the first snapshot.

    ``frames`` defaults to every frame within the simulated time.
    """
    flow = SurfaceFlow(ds, lam=lam)
    t0, t_end = float(flow.t[0]), float(flow.t[-1])
    available = int(math.floor((t_end - t0) * camera.fps + 1e-9)) + 1
    frames = available if frames is None else frames
    if not 1 <= frames <= available:
        raise DomainError(f"frames = {frames!r} must lie in [1, {available}] for {t_end - t0:.6g} s at {camera.fps:g} fps")
    rng = np.random.default_rng(camera.seed)
    q = TEXTURE_OVERSAMPLING
    x_px = camera.pixel_x()
    # Texture coordinates cover the chute and the view, with a margin of one pixel.
    x_lo = min(float(flow.x[0]), float(x_px[0])) - 1.0 / camera.scale
    x_hi = max(float(flow.x[-1]), float(x_px[-1])) + 1.0 / camera.scale
    n_tex = int(math.ceil((x_hi - x_lo) * camera.scale * q)) + 2
    pitch = 1.0 / (camera.scale * q)
    sigma = max(0.25 * camera.grain_diameter * camera.scale, 0.5)
    grains = _texture(rng, camera.height, n_tex, sigma, q, density=0.25 / max(sigma, 1.0) ** 2)
    bed_sigma = max(0.25 * camera.bed_grain_diameter * camera.scale, 0.5)
    bed = _texture(rng, camera.height, camera.width * q, bed_sigma, q, density=0.25 / max(bed_sigma, 1.0) ** 2)
    bed = bed[:, q // 2::q][:, :camera.width]  # the bed seen at pixel centres; it never moves
    grain_mean, grain_contrast, bed_mean, bed_contrast = 140.0, 45.0, 60.0, 25.0
    X = x_lo + pitch * np.arange(n_tex)
    markers = _SurfaceMarkers(flow, X)
    samples = camera.blur_samples if camera.exposure > 0 else 1
    offsets = (np.linspace(-0.5, 0.5, samples) * camera.exposure) if samples > 1 else np.zeros(1)
    rows = np.arange(camera.height)[:, None]
    for n in range(frames):
        t_frame = t0 + n / camera.fps
        acc = np.zeros((camera.height, camera.width), dtype=np.float32)
        for dt in offsets:
            t = min(max(t_frame + dt, t0), t_end)
            markers.advance(t)
            s = (markers.origin(x_px) - x_lo) / pitch
            i = np.clip(s.astype(np.int64), 0, n_tex - 2)
            w = (s - i).astype(np.float32)
            surface = grains[rows, i] * (1.0 - w) + grains[rows, i + 1] * w
            covered = flow.thickness(t, x_px) > camera.h_visible
            acc += np.where(covered, grain_mean + grain_contrast * surface, bed_mean + bed_contrast * bed)
        frame = acc / samples
        if camera.noise > 0:
            frame += rng.normal(0.0, camera.noise, frame.shape).astype(np.float32)
        yield np.clip(np.rint(frame), 0, 255).astype(np.uint8)


def write_movie(frames: Iterator[np.ndarray], path: str | os.PathLike, camera: CameraModel) -> int:
    """Write frames to a folder of PNGs (no suffix), a lossless FFV1 ``.mkv``/``.avi`` or an H.264 ``.mp4``.

    Files are written atomically; a folder is filled beside the target and renamed onto it, and an
    existing non-empty folder is refused.  Returns the number of frames written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in ("", ):
        return _write_folder(frames, path)
    formats = {".mkv": ("matroska", "ffv1", "gray"), ".avi": ("avi", "ffv1", "gray"), ".mp4": ("mp4", "libx264", "yuv420p")}
    if suffix not in formats:
        raise ConfigError(f"movie {str(path)!r}: the suffix must be .mkv or .avi (lossless FFV1), .mp4 (H.264), "
                          "or none (a folder of PNG frames)")
    import imageio_ffmpeg

    container, codec, pix_out = formats[suffix]
    from .. import __version__

    extra = ["-f", container] + (["-crf", "12", "-preset", "veryfast"] if codec == "libx264" else ["-level", "3"])
    extra += ["-metadata", f"comment=written by retrogressive {__version__}"]  # the output guard's mark
    count = 0
    with atomic_path(path) as tmp:
        writer = imageio_ffmpeg.write_frames(str(tmp), (camera.width, camera.height), pix_fmt_in="gray",
                                             pix_fmt_out=pix_out, fps=camera.fps, codec=codec, quality=None,
                                             macro_block_size=1, output_params=extra)
        writer.send(None)
        try:
            for frame in frames:
                writer.send(np.ascontiguousarray(frame))
                count += 1
        finally:
            writer.close()
    return count


def _write_folder(frames: Iterator[np.ndarray], path: Path) -> int:
    import imageio.v3 as iio

    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise ConfigError(f"movie folder {str(path)!r} exists and is not empty; give a new folder")
    if not path.parent.is_dir():  # outputs never create folders (contract.guard)
        raise ConfigError(f"movie folder {str(path)!r}: the folder {str(path.parent)!r} does not exist")
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        count = 0
        for n, frame in enumerate(frames):
            iio.imwrite(tmp / f"frame_{n:06d}.png", frame, compress_level=1)
            count += 1
        os.chmod(tmp, 0o777 & ~_umask())
        os.replace(tmp, path)
        return count
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def profilometer_scans(ds: xr.Dataset, profilometer: Profilometer, *, x_end: float | None = None) -> xr.Dataset:
    """Noisy thickness scans h(t, x) (m) from a simulation Dataset; the clean ones are ``h_true``."""
    flow = SurfaceFlow(ds)
    x_min = float(flow.x[0]) if profilometer.x_min is None else profilometer.x_min
    x_max = (float(x_end) if x_end is not None else float(flow.x[-1])) if profilometer.x_max is None else profilometer.x_max
    if not x_max > x_min:
        raise ConfigError(f"profilometer window [{x_min!r}, {x_max!r}] m is empty")
    t_stop = float(flow.t[-1]) if profilometer.t_stop is None else min(profilometer.t_stop, float(flow.t[-1]))
    if not t_stop >= profilometer.t_start >= float(flow.t[0]):
        raise ConfigError(f"scan times [{profilometer.t_start!r}, {t_stop!r}] s lie outside the simulation "
                          f"[{flow.t[0]:.6g}, {flow.t[-1]:.6g}] s")
    times = profilometer.t_start + profilometer.interval * np.arange(
        int(math.floor((t_stop - profilometer.t_start) / profilometer.interval + 1e-9)) + 1)
    x = x_min + profilometer.pitch * np.arange(int(math.floor((x_max - x_min) / profilometer.pitch + 1e-9)) + 1)
    clean = np.stack([flow.thickness(t, x) for t in times])
    rng = np.random.default_rng(profilometer.seed)
    noisy = clean + rng.normal(0.0, profilometer.noise, clean.shape) if profilometer.noise > 0 else clean.copy()
    return xr.Dataset(
        data_vars={
            "h": (("t", "x"), noisy, {"long_name": "measured flow thickness", "units": "m"}),
            "h_true": (("t", "x"), clean, {"long_name": "simulated flow thickness, without noise", "units": "m"}),
        },
        coords={
            # 't', as in the simulation files: a variable called 'time' is read by CF checkers as a calendar time
            "t": ("t", times, {"long_name": "time of the scan since the start of the run", "units": "s"}),
            "x": ("x", x, {"long_name": "downslope distance", "units": "m"}),
        },
        attrs={"title": "synthetic laser-profilometer scans (retrogressive synthesize)", "Conventions": "CF-1.11",
               "noise_m": profilometer.noise, "interval_s": profilometer.interval, "seed": profilometer.seed},
    )


def known_answers(ds: xr.Dataset, *, t_start: float = 0.0, t_stop: float = math.inf) -> dict[str, float]:
    """The simulation's own front speed and downstream state (SI), what the tools must recover.

    ``front_speed`` is the least-squares slope of the simulation's front track (``front_position``,
    the most upslope moving cell) over [t_start, t_stop] ∩ the steady window of the run's own fit.
    """
    t = np.asarray(ds["t_diag"].values, dtype=float)
    xf = np.asarray(ds["front_position"].values, dtype=float)
    lo = max(t_start, float(ds.attrs.get("wave_speed_fit_t_start_s", t_start)))
    hi = min(t_stop, float(ds.attrs.get("wave_speed_fit_t_end_s", t_stop)))
    if t.size:  # without a steady window of the run's own fit: the whole track, as its times say (not "0 to inf")
        lo, hi = max(lo, float(t[0])), min(hi, float(t[-1]))
    sel = np.isfinite(xf) & (t >= lo) & (t <= hi)
    speed = -float(np.polyfit(t[sel], xf[sel], 1)[0]) if sel.sum() >= 4 else math.nan
    return {
        "front_speed": speed, "front_speed_window": [lo, hi],
        "run_wave_speed": float(ds.attrs.get("wave_speed_m_s", math.nan)),
        "surface_speed": float(ds.attrs.get("u_surface_m_s", math.nan)),
        "h0": float(ds.attrs.get("h0_m", math.nan)), "h_inf": float(ds.attrs.get("h_inf_m", math.nan)),
        "u_inf": float(ds.attrs.get("u_inf_m_s", math.nan)),
    }
