"""Movies like the paper's supplementary movies 5 and 6, from the fig. 7 simulation.

* ``movie05`` — the evolving retrogressive wave: thickness coloured by the reconstructed velocity
  (4.1), surface particles, and the fitted steady front position (as figure 7, animated);
* ``movie06`` — particles at several relative depths z/h = 0.1 … 0.9 and on the surface, carried
  through the wave by the velocity at their depth, so that the shear of the profile (4.1) shows.

Each is written as an animated GIF (imageio with pillow, always) and as an H.264 MP4 where
``imageio-ffmpeg`` is importable.  Files are written atomically.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from matplotlib.colors import Normalize

from ..analysis.particles import BilinearField, track_particles
from ..contract.guard import atomic_path
from ._common import (
    FULL_WIDTH, PARTICLE, PARTICLE_EDGE, Chute, cm_s, ensure_simulation, main, mm, new_figure, open_simulation,
    paper_style, resolution, wave_line,
)
from .fig07 import CMAP, _velocity_mesh

NAME = "movies"
MOVIES = {
    "movie05": ("Movie 5 — the evolving retrogressive wave with surface particles",
                "Animation of figure 7: the thickness h(x, t) coloured by the reconstructed downslope velocity "
                "u(x, z, t) (4.1), λ = 2.45, with surface particles (light blue) and the fitted steady front "
                "position x_f0 − |u_w| t (dashed). ζ = 27.5°, h(x, 0) = 1.0 mm."),
    "movie06": ("Movie 6 — particles at several depths",
                "Particles released on a grid through the static layer at relative heights z/h = 0.1, 0.3, 0.5, "
                "0.7, 0.9 and on the surface (colour: z/h), each moving with the velocity (4.1) at its relative "
                "height as the wave erodes the layer. Surface particles overtake those beneath them. The flowing "
                "region is shaded by ū."),
}
DEPTHS = (0.1, 0.3, 0.5, 0.7, 0.9, 1.0)


def has_mp4() -> bool:
    """True where imageio-ffmpeg (and so an ffmpeg binary) is available."""
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def make(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
         progress: bool | None = False) -> list[Path]:
    """Write movie05 and movie06 (GIF, and MP4 where possible) into ``out_dir``."""
    res = resolution(quick)
    data_dir = Path(data_dir) if data_dir is not None else Path(out_dir) / "data"
    ds = open_simulation(ensure_simulation(data_dir, quick=quick, force=force, progress=progress))
    times = np.linspace(float(ds["t"].values[0]), float(ds["t"].values[-1]), res.movie_frames)
    fps = 10 if quick else 20
    paths: list[Path] = []
    for name, frames in (("movie05", _movie05_frames(ds, times, res)), ("movie06", _movie06_frames(ds, times, res))):
        paths += write_movie(frames, Path(out_dir) / name, fps=fps)
    return paths


def write_movie(frames: list[np.ndarray], stem: Path, *, fps: int) -> list[Path]:
    """Write RGB ``frames`` as ``stem.gif`` and, with imageio-ffmpeg, ``stem.mp4``; return the paths."""
    import imageio.v3 as iio

    stem.parent.mkdir(parents=True, exist_ok=True)
    gif = stem.with_suffix(".gif")
    from .. import __version__

    mark = f"written by retrogressive {__version__}"  # the output guard's mark (contract.guard.MARKER): a second
    # reproduce into the same folder replaces its own movies and refuses another program's
    with atomic_path(gif) as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", plugin="pillow", duration=int(1000 / fps), loop=0,
                    comment=mark.encode())
    paths = [gif]
    if has_mp4():
        import imageio_ffmpeg

        even = [f[: f.shape[0] // 2 * 2, : f.shape[1] // 2 * 2] for f in frames]  # yuv420p needs even sizes
        mp4 = stem.with_suffix(".mp4")
        with atomic_path(mp4) as tmp:
            writer = imageio_ffmpeg.write_frames(str(tmp), (even[0].shape[1], even[0].shape[0]), fps=fps,
                                                 codec="libx264", pix_fmt_out="yuv420p", macro_block_size=1,
                                                 output_params=["-f", "mp4", "-metadata", f"comment={mark}"],
                                                 ffmpeg_log_level="error")
            writer.send(None)
            for frame in even:
                writer.send(np.ascontiguousarray(frame))
            writer.close()
        paths.append(mp4)
    return paths


def _render(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()


def _movie_axes(res):
    """A movie frame: one wide panel and its colour bar."""
    fig = new_figure(FULL_WIDTH, 2.1, dpi=res.movie_dpi)
    return fig, fig.add_axes([0.08, 0.22, 0.78, 0.68]), fig.add_axes([0.88, 0.22, 0.018, 0.68])


def _movie05_frames(ds, times: np.ndarray, res) -> list[np.ndarray]:
    chute = Chute.of(ds)
    lam, x, x_edges = chute.lam, chute.x, chute.x_edges
    h0, length, layer_end = chute.h0, chute.length, chute.layer_end
    from .fig07 import PARTICLE_SPACING

    paths = track_particles(ds, np.arange(0.5 * PARTICLE_SPACING, layer_end, PARTICLE_SPACING), t_eval=times)
    h_field = BilinearField(ds["t"].values, x, ds["h"].values)
    x_f0, speed = wave_line(ds)
    norm = Normalize(0.0, 10.0)
    frames = []
    with paper_style():
        fig, ax, cax = _movie_axes(res)
        for k, t in enumerate(times):
            snap = ds.sel(t=t, method="nearest")
            ax.clear()
            X, Z, U = _velocity_mesh(x_edges, snap["h"].values, snap["u"].values, lam, 16)
            mesh = ax.pcolormesh(X, mm(Z), cm_s(U), cmap=CMAP, norm=norm, shading="flat")
            ax.plot(x, mm(snap["h"].values), color="black", lw=0.5)
            xp = paths.x[:, k]
            ok = np.isfinite(xp)
            zp = [h_field(float(t), float(v)) for v in xp[ok]]
            ax.plot(xp[ok], mm(zp), "o", markersize=3.0, markerfacecolor=PARTICLE, markeredgecolor=PARTICLE_EDGE,
                    markeredgewidth=0.4, clip_on=False)
            xf = x_f0 - speed * t
            if 0 < xf < layer_end:
                ax.axvline(xf, color="black", ls=(0, (4, 3)), lw=0.8)
            ax.set_xlim(0.0, length)
            ax.set_ylim(0.0, 1.3 * mm(h0))
            ax.set_xlabel(r"$x$ (m)")
            ax.set_ylabel(r"$z$ (mm)")
            ax.set_title(rf"$\zeta=27.5^\circ$, $h_0=1$ mm      $t={float(snap['t']):.3f}$ s", fontsize=9)
            if k == 0:
                bar = fig.colorbar(mesh, cax=cax, extend="max")
                bar.set_label(r"$u$ (cm s$^{-1}$)", fontsize=8)
            frames.append(_render(fig))
    return frames


def _movie06_frames(ds, times: np.ndarray, res) -> list[np.ndarray]:
    chute = Chute.of(ds)
    x, x_edges = chute.x, chute.x_edges
    h0, length, layer_end = chute.h0, chute.length, chute.layer_end
    columns = np.arange(1.5e-3, layer_end, 3e-3)
    X0, S = np.meshgrid(columns, np.array(DEPTHS))
    paths = track_particles(ds, X0.ravel(), relative_height=S.ravel(), t_eval=times)
    z = paths.heights(ds)
    depth_norm = Normalize(0.0, 1.0)
    u_norm = Normalize(0.0, 4.0)
    frames = []
    with paper_style():
        fig, ax, cax = _movie_axes(res)
        for k, t in enumerate(times):
            snap = ds.sel(t=t, method="nearest")
            h, u = snap["h"].values, snap["u"].values
            ax.clear()
            X, Z, _ = _velocity_mesh(x_edges, h, u, 0.0, 1)
            ax.pcolormesh(X, mm(Z), cm_s(u)[None, :], cmap="Greys", norm=u_norm, shading="flat", alpha=0.45)
            ax.plot(x, mm(h), color="black", lw=0.5)
            ok = np.isfinite(paths.x[:, k])
            sc = ax.scatter(paths.x[ok, k], mm(z[ok, k]), c=paths.relative_height[ok], cmap="plasma",
                            norm=depth_norm, s=7, edgecolors="black", linewidths=0.25, zorder=3, clip_on=False)
            ax.set_xlim(0.0, length)
            ax.set_ylim(0.0, 1.3 * mm(h0))
            ax.set_xlabel(r"$x$ (m)")
            ax.set_ylabel(r"$z$ (mm)")
            ax.set_title(rf"particles at depth, $u=\lambda\bar u\,e^{{\lambda z/h}}/(e^\lambda-1)$      "
                         rf"$t={float(snap['t']):.3f}$ s", fontsize=9)
            if k == 0:
                bar = fig.colorbar(sc, cax=cax)
                bar.set_label(r"$z/h$", fontsize=8)
            frames.append(_render(fig))
    return frames


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME, subdir="movies")
