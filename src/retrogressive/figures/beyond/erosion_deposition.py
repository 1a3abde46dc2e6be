"""Erosion–deposition waves downstream of a failure (issue 14): the map, one run in space–time, and a movie.

Reads the netCDF map written by :func:`retrogressive.erosion_deposition.erosion_deposition_map`
(``studies/erosion_deposition_map.py --out FILE``); :func:`make` computes a small one into
``data_dir`` when given none (coarse in quick mode).  Panels:

* (a) the (ζ, h0) plane with the exact h0_min (5.19) and h_stop: a filled marker where an
  erosion–deposition wave persists, hollow where not; a circle where the upslope failure is a
  steady retrogressive wave, a triangle where it stops;
* (b) the example run: h/h0 in space–time, with the edge of the moving region;
* (c) the speed of the leading wave front against h0/h0_min, one line per angle.

    python -m retrogressive.figures.beyond.erosion_deposition MAP.nc --out DIR
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.colors import Normalize

from ...errors import ConfigError
from .._common import DEFAULT_OUT, FULL_WIDTH, RED, mm, new_figure, out_folders, paper_style, rad, save, write_and_list

NAME = "erosion_deposition"
MOVIE = "movie_erosion_deposition"
TITLE = "Beyond the paper — erosion–deposition waves downstream of a failure"
CAPTION = (
    "A static layer fills a 1-D chute and is tapped near its top. (a) Where the grains released downslope run as an "
    "erosion–deposition wave (filled: a moving patch that erodes never-moved grains at its front and leaves grains at "
    "rest behind its tail, for five or more snapshots), against the exact lower bound h0_min (5.19) of retrogressive "
    "waves (black) and h_stop (red); circles: the upslope failure is a steady retrogressive wave, triangles: it stops. "
    "(b) One run in space–time, h/h0, with the edge of the moving region (white). (c) The speed of the leading wave "
    "front. docs/explanation/erosion_deposition.md gives the measured map (in every run there, one wave at a time: no train), "
    "the Δx check and the viscous runs.")
MOVIE_TITLE = "Movie — an erosion–deposition wave downstream of a failure"
MOVIE_CAPTION = ("The example run of the erosion–deposition figure: h(x, t) (black), the moving grains (orange) and "
                 "the grains that moved and came to rest again (blue, the deposit); the upslope failure runs to the "
                 "left, the erosion–deposition wave to the right.")
MAP_FILE = "erosion_deposition.nc"


def map_settings(quick: bool) -> dict:
    """The map :func:`make` computes when given none: coarse and inviscid in quick mode."""
    from ...erosion_deposition import ErosionDepositionSetup

    if quick:
        return dict(angles_deg=(26.0, 28.0), ratios=(0.98, 1.1, 2.0), viscous=(False,),
                    setup=ErosionDepositionSetup(length=0.25, dx=2e-4, t_end=1.5), example=(26.0, 1.1, False))
    return dict(angles_deg=(25.0, 26.0, 27.0, 28.0), ratios=(0.98, 1.02, 1.3, 2.0), viscous=(False,),
                setup=ErosionDepositionSetup(), example=(26.0, 1.02, False))


def ensure_map(data_dir: Path, *, quick: bool, force: bool = False) -> Path:
    """``data_dir/erosion_deposition[_quick].nc``, computed only if missing or ``force``."""
    from ...erosion_deposition import erosion_deposition_map
    from ...io.netcdf import write_netcdf

    path = Path(data_dir) / (MAP_FILE.replace(".nc", "_quick.nc") if quick else MAP_FILE)
    settings = map_settings(quick)
    if path.exists() and not force:
        try:
            if _matches(load_map(path), settings):
                return path
        except ConfigError:
            pass  # damaged or foreign: recompute
    path.parent.mkdir(parents=True, exist_ok=True)
    write_netcdf(erosion_deposition_map(**settings), path)
    return path


def _matches(ds, settings: dict) -> bool:
    """A cached map is reused only if it was computed with these settings."""
    setup = settings["setup"]
    a = ds.attrs
    try:
        return (np.allclose(ds["angle"].values, settings["angles_deg"]) and np.allclose(ds["ratio"].values, settings["ratios"])
                and list(ds["viscous"].values.astype(bool)) == list(settings["viscous"])
                and all(math.isclose(float(a[k]), v, rel_tol=1e-9) for k, v in (
                    ("dx_m", setup.dx), ("length_m", setup.length), ("t_end_s", setup.t_end),
                    ("tap_speed_m_s", setup.tap_speed), ("tap_position_m", setup.tap_position))))
    except (KeyError, ValueError):
        return False


def load_map(path):
    """The map Dataset at ``path``; a one-line ConfigError if it is missing or not such a map."""
    from ...io.netcdf import open_simulation

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no erosion-deposition map {str(path)!r}; write one with "
                          f"`python studies/erosion_deposition_map.py --out {path}`")
    try:
        ds = open_simulation(path)
    except Exception as exc:
        raise ConfigError(f"{str(path)!r} is not a readable erosion-deposition map: {exc}") from None
    needed = ("waves", "wave_speed", "retrogressive", "example_h", "example_u", "h0_min")
    if not all(name in ds.variables for name in needed):
        raise ConfigError(f"{str(path)!r} is not an erosion-deposition map (it lacks {', '.join(needed)})")
    return ds


def make(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
         map_path=None, **_ignored) -> list[Path]:
    """Draw the figure (PNG and PDF) from ``map_path`` or a map computed into ``data_dir``."""
    if map_path is None:
        map_path = ensure_map(Path(data_dir) if data_dir is not None else Path(out_dir) / "data", quick=quick,
                              force=force)
    ds = load_map(map_path)
    from ...friction import glass_ballotini_2019
    from ...exact import bounds

    law = glass_ballotini_2019()
    angles = ds["angle"].values
    with paper_style():
        fig = new_figure(FULL_WIDTH, 5.6)
        ax_map = fig.add_axes([0.09, 0.57, 0.36, 0.37])
        ax_speed = fig.add_axes([0.58, 0.57, 0.38, 0.37])
        ax_st = fig.add_axes([0.09, 0.08, 0.80, 0.36])
        cax = fig.add_axes([0.91, 0.08, 0.015, 0.36])
        pad = 0.5 if angles.size < 2 else 0.5 * (angles[-1] - angles[0]) / (angles.size - 1)
        zs = np.linspace(angles[0] - pad, angles[-1] + pad, 300)
        ax_map.plot(zs, mm(bounds.h0_min(law, rad(zs))), color="black", lw=1.1, label=r"$h_0^{min}$ (5.19)")
        ax_map.plot(zs, mm(law.h_stop(rad(zs))), color=RED, lw=1.0, label=r"$h_{stop}$")
        flags = ds["viscous"].values
        A, _ = np.meshgrid(angles, ds["ratio"].values, indexing="ij")
        H = mm(ds["h0"].values)
        colours = {0: "#d95f02", 1: "#7570b3"}
        for iv, visc in enumerate(flags):
            shift = (iv - 0.5 * (flags.size - 1)) * min(0.25, 0.3 * pad)  # side by side when both are drawn
            waves = ds["waves"].values[iv] > 0.5
            retro = ds["retrogressive"].values[iv] > 0.5
            for w in (True, False):
                for r, marker in ((True, "o"), (False, "^")):
                    sel = (waves == w) & (retro == r)
                    if sel.any():
                        ax_map.plot(A[sel] + shift, H[sel], linestyle="none", marker=marker, markersize=4.0,
                                    markerfacecolor=colours[int(visc)] if w else "white",
                                    markeredgecolor=colours[int(visc)], markeredgewidth=0.8)
            ax_map.plot([], [], "s", color=colours[int(visc)],
                        label=("viscous" if visc else "inviscid") + ": wave (filled)")
        ax_map.plot([], [], "o", markerfacecolor="white", markeredgecolor="black", label="retrogressive upslope")
        ax_map.plot([], [], "^", markerfacecolor="white", markeredgecolor="black", label="failure stops upslope")
        ax_map.set_xlim(zs[0], zs[-1])
        ax_map.set_ylim(0.0, 1.6 * float(np.nanmax(H)))
        ax_map.set_xlabel(r"$\zeta$ (deg)")
        ax_map.set_ylabel(r"$h_0$ (mm)")
        ax_map.set_title(f"(a) Δx = {float(ds.attrs['dx_m']) * 1e3:g} mm", fontsize=8, loc="left")
        ax_map.legend(fontsize=5.5, frameon=False, loc="upper right")
        styles = {0: "-", 1: "--"}
        for iv, visc in enumerate(ds["viscous"].values):
            for ia, a in enumerate(angles):
                speed = ds["wave_speed"].values[iv, ia] * 100
                ok = ds["waves"].values[iv, ia] > 0.5
                if ok.any():
                    ax_speed.plot(ds["ratio"].values[ok], speed[ok], marker="o", markersize=3, ls=styles[int(visc)],
                                  color=f"C{ia}", label=f"{a:g}°" + (" viscous" if visc else ""))
        if not ax_speed.lines:
            ax_speed.text(0.5, 0.5, "no erosion–deposition wave", transform=ax_speed.transAxes, ha="center",
                          fontsize=8)
        ax_speed.set_xlabel(r"$h_0/h_0^{min}$")
        ax_speed.set_ylabel(r"front speed (cm s$^{-1}$)")
        ax_speed.set_title("(c) leading wave front", fontsize=8, loc="left")
        if ax_speed.lines:
            ax_speed.legend(fontsize=6, frameon=False, ncol=2)
        t = ds["example_t"].values
        x = ds["x"].values
        h0 = float(ds.attrs["example_h0_m"])
        mesh = ax_st.pcolormesh(x, t, ds["example_h"].values / h0, shading="auto", cmap="viridis",
                                norm=Normalize(0.0, 2.0),
                                rasterized=True)
        moving = (ds["example_u"].values != 0.0).astype(float)
        if 0 < moving.sum() < moving.size:
            ax_st.contour(x, t, moving, levels=[0.5], colors="white", linewidths=0.6)
        ax_st.set_xlabel(r"$x$ (m)")
        ax_st.set_ylabel(r"$t$ (s)")
        speed = float(ds.attrs.get("example_wave_speed_m_s", math.nan))
        ax_st.set_title(f"(b) ζ = {float(ds.attrs['example_angle_deg']):g}°, h0 = {h0 * 1e3:.3f} mm "
                        f"({'viscous' if int(ds.attrs['example_viscous']) else 'inviscid'}): upslope "
                        f"{ds.attrs['example_outcome']}; wave front "
                        + (f"{speed * 100:.2f} cm/s" if math.isfinite(speed) else "none"), fontsize=8, loc="left")
        bar = fig.colorbar(mesh, cax=cax, extend="max")
        bar.set_label(r"$h/h_0$", fontsize=8)
        return save(fig, out_dir, NAME, dpi=200)


def make_movie(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
               map_path=None, **_ignored) -> list[Path]:
    """The example run as ``movie_erosion_deposition.gif`` (and .mp4 where imageio-ffmpeg is installed)."""
    from ..movies import _render, write_movie
    from .._common import resolution

    if map_path is None:
        map_path = ensure_map(Path(data_dir) if data_dir is not None else Path(out_dir) / "data", quick=quick,
                              force=force)
    ds = load_map(map_path)
    res = resolution(quick)
    t_all = ds["example_t"].values
    frames_wanted = 21 if quick else res.movie_frames
    picks = np.unique(np.linspace(0, t_all.size - 1, min(frames_wanted, t_all.size)).round().astype(int))
    x = ds["x"].values
    h_all, u_all = ds["example_h"].values, ds["example_u"].values
    h0 = float(ds.attrs["example_h0_m"])
    eps = float(ds.attrs.get("dry_thickness_m", 1e-9))
    ever = np.zeros(x.size, dtype=bool)
    frames = []
    with paper_style():
        fig = new_figure(FULL_WIDTH, 2.1, dpi=res.movie_dpi)
        ax = fig.add_axes([0.09, 0.22, 0.88, 0.66])
        for k in range(t_all.size):
            moving = (u_all[k] != 0.0) & (h_all[k] > eps)
            if k in picks:
                h = h_all[k] / h0
                deposit = ever & ~moving & (h_all[k] > eps)
                ax.clear()
                ax.fill_between(x, 0, np.where(moving, h, np.nan), color="#d95f02", alpha=0.7, lw=0)
                ax.fill_between(x, 0, np.where(deposit, h, np.nan), color="#1f78b4", alpha=0.5, lw=0)
                ax.plot(x, h, color="black", lw=0.6)
                ax.set_xlim(x[0], x[-1])
                ax.set_ylim(0.0, max(1.6, 1.05 * float(np.nanmax(h_all)) / h0))
                ax.set_xlabel(r"$x$ (m)")
                ax.set_ylabel(r"$h/h_0$")
                ax.set_title(f"ζ = {float(ds.attrs['example_angle_deg']):g}°, h0 = {h0 * 1e3:.3f} mm   "
                             f"t = {t_all[k]:.2f} s   orange: moving, blue: deposit", fontsize=8)
                frames.append(_render(fig))
            ever |= moving
    return write_movie(frames, Path(out_dir) / MOVIE, fps=10 if quick else 15)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog=f"python -m retrogressive.figures.beyond.{NAME}",
                                     description="Draw the erosion-deposition figure and movie from a map file.")
    parser.add_argument("map", help="netCDF file written by studies/erosion_deposition_map.py --out")
    parser.add_argument("--out", default=None, help=f"output folder (default: {DEFAULT_OUT}/figures)")
    parser.add_argument("--no-movie", action="store_true")
    args = parser.parse_args(argv)
    checked, out = out_folders(args.out)

    def draw() -> list[Path]:
        paths = make(out, map_path=args.map)
        if not args.no_movie:
            paths += make_movie(out, map_path=args.map)
        return paths

    write_and_list(parser, checked, draw)


if __name__ == "__main__":  # pragma: no cover
    main()
