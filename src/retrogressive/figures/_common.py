"""Helpers shared by the figure modules: style, saving, units, markers, cached simulations, CSV points.

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never through
``pyplot``, so that drawing them neither needs a display nor changes a user's pyplot state.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402
import matplotlib.style  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from ..errors import ConfigError, RetrogressiveError  # noqa: E402
from ..contract.guard import atomic_path  # noqa: E402
from ..io.netcdf import checksum_matches  # noqa: E402

STYLE = Path(__file__).with_name("paper.mplstyle")

# Colours of the paper's curves.
RED = "#d62728"        # h_stop
GREEN = "#2ca02c"      # h_start / h0_max
ORANGE = "#ff7f0e"     # h*
BLUE_SHADE = "#c6dbef"  # S > 0, existence domain
TRAJECTORY = "#1f5fbf"  # ODE trajectories (fig. 9)
PARTICLE = "#a6e3ff"   # "light blue" particles (figs 7-8)
PARTICLE_EDGE = "#08306b"
GREY = "#8c8c8c"

# Widths in inches of the JFM text block.
FULL_WIDTH = 6.3
HALF_WIDTH = 3.4


# ----------------------------------------------------------------------------- units
def mm(metres):
    """Metres to millimetres."""
    return np.asarray(metres, dtype=float) * 1e3


def cm_s(m_per_s):
    """m/s to cm/s."""
    return np.asarray(m_per_s, dtype=float) * 1e2


def deg(radians):
    """Radians to degrees."""
    return np.degrees(np.asarray(radians, dtype=float))


def rad(degrees):
    """Degrees to radians."""
    return np.radians(np.asarray(degrees, dtype=float))


# ----------------------------------------------------------------------------- resolution
@dataclass(frozen=True)
class Resolution:
    """How finely the figures are computed: ``quick`` for tests and previews, else the paper's."""

    quick: bool
    cells: int
    """Cells of the fig. 7 simulation (paper: 2000 on 0.1 m)."""
    output_interval: float
    """Seconds between stored snapshots (space-time plot, particle paths)."""
    map_points: int
    """Points per axis of the (zeta, h0) wave-speed maps (fig. 13)."""
    movie_frames: int
    movie_dpi: int
    png_dpi: int

    @property
    def label(self) -> str:
        return "quick" if self.quick else "full"


def resolution(quick: bool) -> Resolution:
    if quick:
        return Resolution(quick=True, cells=500, output_interval=0.005, map_points=160, movie_frames=31,
                          movie_dpi=72, png_dpi=150)
    return Resolution(quick=False, cells=2000, output_interval=0.002, map_points=500, movie_frames=121,
                      movie_dpi=110, png_dpi=200)


# ----------------------------------------------------------------------------- drawing and saving
@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """rcParams of ``paper.mplstyle`` while figures are built (artists read them when created)."""
    with matplotlib.style.context(str(STYLE)), np.errstate(invalid="ignore", divide="ignore"):
        yield


def new_figure(width: float, height: float, **kwargs) -> Figure:
    """A pyplot-free figure on the Agg canvas."""
    fig = Figure(figsize=(width, height), **kwargs)
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, out_dir: Path, name: str, *, dpi: int = 200) -> list[Path]:
    """Write ``name.png`` and ``name.pdf`` into ``out_dir`` atomically; return both paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    # fontTools warns about the timestamps of the subset fonts it embeds in the PDF; not ours to fix.
    logging.getLogger("fontTools").setLevel(logging.ERROR)
    for fmt in ("png", "pdf"):
        target = out_dir / f"{name}.{fmt}"
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_metadata(fmt))
        paths.append(target)
    return paths


def _metadata(fmt: str) -> dict[str, str]:
    from .. import __version__

    software = f"retrogressive {__version__} (matplotlib {matplotlib.__version__})"
    if fmt == "pdf":
        return {"Creator": software, "CreationDate": None}  # no date: reproducible files
    return {"Software": software}


def panel_label(ax, text: str, *, x: float = 0.012, y: float = 0.96, **kwargs) -> None:
    """The paper's ``(a)``-style panel label, upper left inside the axes."""
    ax.text(x, y, text, transform=ax.transAxes, ha="left", va="top", fontsize=10, **kwargs)


# ----------------------------------------------------------------------------- markers
def _crossed_circle() -> MplPath:
    circle = MplPath.unit_circle()
    d = math.sqrt(0.5)
    cross = MplPath([(-d, -d), (d, d), (-d, d), (d, -d)],
                    [MplPath.MOVETO, MplPath.LINETO, MplPath.MOVETO, MplPath.LINETO])
    return MplPath.make_compound_path(circle, cross)


CROSSED_CIRCLE = _crossed_circle()

MARKERS = {
    # The four marked points of figs 9 and 10.
    "failure": dict(marker="o", markerfacecolor="#a0a0a0", markeredgecolor="black"),
    "critical": dict(marker="o", markerfacecolor="white", markeredgecolor="black"),
    "transition": dict(marker="o", markerfacecolor="black", markeredgecolor="black"),
    "far_field": dict(marker=CROSSED_CIRCLE, markerfacecolor="white", markeredgecolor="black"),
}
MARKER_LABELS = {
    "failure": "failure point (static friction)",
    "critical": r"critical point $h=h_c$",
    "transition": r"$Fr=\beta_*$ (dynamic friction)",
    "far_field": r"far field $(h_\infty,\bar u_\infty)$",
}


def mark(ax, x, y, kind: str, *, size: float = 6.0, zorder: float = 5, **kwargs):
    """Plot the marker of one of the four kinds of point of figs 9 and 10."""
    style = dict(MARKERS[kind])
    style.update(kwargs)
    return ax.plot(x, y, linestyle="none", markersize=size, markeredgewidth=0.8, zorder=zorder,
                   clip_on=False, **style)


def marker_legend_handles(size: float = 6.0):
    from matplotlib.lines import Line2D

    return [Line2D([], [], linestyle="none", markersize=size, markeredgewidth=0.8, label=MARKER_LABELS[k],
                   **MARKERS[k]) for k in MARKERS]


# ----------------------------------------------------------------------------- the fig. 7 simulation
def simulation_path(data_dir: Path, res: Resolution) -> Path:
    """Where the fig. 7/8 simulation at this resolution is stored."""
    return Path(data_dir) / f"failure_zeta27.5deg_h1.0mm_{res.cells}cells.nc"


def ensure_simulation(data_dir: Path, *, quick: bool, force: bool = False, progress: bool | None = False) -> Path:
    """The netCDF file of the paper's fig. 7 case, simulated (and written) only if missing or ``force``.

    The case is :class:`retrogressive.cases.FailureCase` with its defaults (ζ = 27.5°, h0 = 1 mm,
    a 0.06 m layer on a 0.1 m chute, 0.6 s) at the resolution's cells and output interval, solved
    with the paper's numerics (:meth:`SolverOptions.paper`; see :func:`paper_case`).
    """
    res = resolution(quick)
    path = simulation_path(data_dir, res)
    if path.exists() and not force and _usable(path, res):
        return path
    if path.exists() and not force and not _intact(path):
        warn_damaged(path)
    from ..cases import run_case
    from ..io.netcdf import write_netcdf

    case = paper_case(res.cells, output_interval=res.output_interval)
    result = run_case(case, progress=progress)
    path.parent.mkdir(parents=True, exist_ok=True)  # the cache folder inside reproduce's checked --out
    write_netcdf(result.dataset, path)
    return path


def paper_case(cells: int, **changes):
    """The paper's fig. 7 case at ``cells`` cells with the paper's numerics (KT, minmod, CFL 1/4, §4):
    the figures reproduce the paper, whatever the default of ``simulate`` is."""
    from ..cases import FailureCase
    from ..solver import SolverOptions

    return FailureCase(cells=cells, options=SolverOptions.paper(), **changes)


def _usable(path: Path, res: Resolution) -> bool:
    """A cached file is reused if it opens and holds a completed run of the current case at this resolution."""
    try:
        import xarray as xr

        with xr.open_dataset(path, engine="netcdf4") as ds:
            return (checksum_matches(ds) and int(ds.attrs.get("cells", -1)) == res.cells and ds.attrs.get("status") == "completed"
                    and math.isclose(float(ds["t"].values[1] - ds["t"].values[0]), res.output_interval, rel_tol=1e-6)
                    and same_parameters(ds.attrs, paper_case(res.cells).attributes()))
    except Exception:  # unreadable or foreign file: simulate again
        return False


def _intact(path: Path) -> bool:
    """True if ``path`` opens and its data match the checksum stored in it."""
    try:
        import xarray as xr

        with xr.open_dataset(path, engine="netcdf4") as ds:
            return checksum_matches(ds)
    except Exception:
        return False


def warn_damaged(path: Path) -> None:
    """Say on stderr that a cached file fails its checksum (damaged, or from an older version) and is recomputed."""
    import sys

    from ..io.netcdf import CHECKSUM_ATTRIBUTE

    try:
        import netCDF4

        with netCDF4.Dataset(path, "r") as nc:
            has_sum = CHECKSUM_ATTRIBUTE in nc.ncattrs()
    except Exception:
        has_sum = True
    why = ("its data do not match the stored checksum: damaged outside retrogressive" if has_sum
           else "it carries no checksum: written by an older retrogressive or another program")
    print(f"warning: cached file {path} is not reused ({why}); recomputing it", file=sys.stderr)


def same_parameters(stored: dict, expected: dict) -> bool:
    """True if every numeric parameter in ``expected`` is stored with the same value (and strings match).

    Guards cached files against a changed preset or case (e.g. re-fitted friction constants).
    """
    for key, value in expected.items():
        if key not in stored:
            return False
        have = stored[key]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            try:
                have = float(have)
            except (TypeError, ValueError):
                return False
            if not (math.isclose(have, float(value), rel_tol=1e-12, abs_tol=0.0)
                    or (math.isnan(have) and math.isnan(float(value)))):
                return False
        elif str(have) != str(value):
            return False
    return True


def open_simulation(path: Path):
    from ..io.netcdf import open_simulation as _open

    return _open(path)


@dataclass(frozen=True)
class Chute:
    """Geometry and profile parameter of a simulation file: cell centres and edges (m), h0, lengths (m), λ."""

    x: np.ndarray
    x_edges: np.ndarray
    dx: float
    h0: float
    length: float
    layer_end: float
    lam: float

    @classmethod
    def of(cls, ds) -> "Chute":
        x = ds["x"].values
        dx = float(ds.attrs["dx_m"])
        return cls(x=x, x_edges=np.append(x - 0.5 * dx, x[-1] + 0.5 * dx), dx=dx, h0=float(ds.attrs["h0_m"]),
                   length=float(ds.attrs["length_m"]), layer_end=float(ds.attrs["layer_end_m"]),
                   lam=float(ds.attrs["velocity_profile_lambda"]))


def load_simulation(out_dir: Path, data_dir: Path | None, *, quick: bool, force: bool, progress: bool | None):
    """The fig. 7 simulation (computed once into ``data_dir``, default ``out_dir/data``) and its geometry."""
    data_dir = Path(data_dir) if data_dir is not None else Path(out_dir) / "data"
    ds = open_simulation(ensure_simulation(data_dir, quick=quick, force=force, progress=progress))
    return ds, Chute.of(ds)


def wave_line(ds) -> tuple[float, float]:
    """(x_f0 (m), |u_w| (m/s)) of the straight front track x = x_f0 − |u_w| t fitted to the simulation."""
    from ..analysis.diagnostics import measure_wave_speed

    x0, speed = float(ds.attrs.get("wave_speed_fit_x0_m", math.nan)), float(ds.attrs.get("wave_speed_m_s", math.nan))
    if not (math.isfinite(x0) and math.isfinite(speed)):  # a file written before the fit was stored
        fit = measure_wave_speed(ds["t_diag"].values, ds["front_position"].values, x_wall=0.0,
                                 wall_margin=max(2e-3, 10 * float(ds.attrs["dx_m"])))
        x0, speed = fit.x0, fit.speed
    if not math.isfinite(speed):
        raise RetrogressiveError("the simulation has no steadily travelling front to fit")
    return x0, speed


# ----------------------------------------------------------------------------- measured points (CSV)
def load_points(path: str | os.PathLike | None, columns: Sequence[str], *, what: str) -> dict[str, np.ndarray] | None:
    """Read an optional CSV of measured points with (at least) the named ``columns``.

    Returns None for ``path`` None.  The file has a header line; '#' lines are comments.
    Raises :class:`~retrogressive.errors.ConfigError` naming the file, line and column on bad input.
    """
    if path is None or str(path) == "":
        return None
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{what}: no such file {str(path)!r}")
    with path.open(newline="") as fh:
        lines = [line for line in fh if line.strip() and not line.lstrip().startswith("#")]
    reader = csv.DictReader(lines)
    missing = [c for c in columns if c not in (reader.fieldnames or [])]
    if missing:
        raise ConfigError(f"{what}: {path} lacks the column(s) {', '.join(missing)}; the header must "
                          f"name {', '.join(columns)}")
    data: dict[str, list] = {c: [] for c in columns}
    for lineno, row in enumerate(reader, start=2):
        for c in columns:
            text = (row.get(c) or "").strip()
            try:
                data[c].append(float(text))
            except ValueError:
                data[c].append(text)
    out = {}
    for c, values in data.items():
        if all(isinstance(v, float) for v in values):
            out[c] = np.asarray(values, dtype=float)
        else:
            out[c] = np.asarray([str(v) for v in values])
    return out


# ----------------------------------------------------------------------------- per-figure command line
def main(make: Callable[..., list[Path]], name: str, argv: Sequence[str] | None = None, *,
         subdir: str = "figures") -> None:
    """``python -m retrogressive.figures.figNN [--out DIR] [--quick] [--force]``: files go to DIR/subdir."""
    parser = argparse.ArgumentParser(prog=f"python -m retrogressive.figures.{name}",
                                     description=f"Draw {name} of Russell et al. (2019) (PNG and PDF).")
    parser.add_argument("--out", default=DEFAULT_OUT, help="output folder (default: %(default)s)")
    parser.add_argument("--quick", action="store_true", help="coarse grids (seconds)")
    parser.add_argument("--force", action="store_true", help="recompute cached simulations")
    args = parser.parse_args(argv)
    out = Path(args.out)
    write_and_list(parser, args.out, lambda: make(out / subdir, data_dir=out / "data", quick=args.quick,
                                                  force=args.force))


DEFAULT_OUT = "retrogressive-output"
"""The figure scripts' default output folder (``reproduce``'s too); by default files go into its ``figures``."""


def out_folders(value: str | None, subdir: str = "figures") -> tuple[str, Path]:
    """For a figure script whose files go straight into ``--out``: (the folder the output guard checks, the folder
    the files go to).  ``--out DIR`` gives (DIR, DIR); no ``--out`` gives the default root and the folder
    ``subdir`` inside it, which is made there, as ``reproduce`` makes its own folders inside its ``--out``."""
    if value is not None:
        return value, Path(value)
    return DEFAULT_OUT, Path(DEFAULT_OUT) / subdir


def write_and_list(parser: argparse.ArgumentParser, out: str, make_call: Callable[[], list[Path]]) -> None:
    """The end of a figure script's command line: ``make_call()`` draws into the folder ``out``; print the paths
    it returns.  ``out`` is checked first by the output guard, as ``reproduce --out`` is: an existing writable
    folder, or one new folder inside an existing one (outputs never create a chain of missing folders).  A user
    error exits with status 2 and one line, an ``out`` that cannot be written too, and Ctrl-C with 130: no
    traceback."""
    from ..contract.guard import check_output_dir

    try:
        check_output_dir(out)
        paths = make_call()
    except RetrogressiveError as exc:
        parser.exit(2, f"error: {exc}\n")
    except OSError as exc:  # an output folder that cannot be made or written
        parser.exit(2, f"error: cannot write into --out {out!r}: {exc.strerror or exc}\n")
    except KeyboardInterrupt:
        parser.exit(130, "interrupted\n")
    for p in paths:
        print(p)


def save_one(fig: Figure, path: str | os.PathLike, *, dpi: int = 200) -> Path:
    """Write ``fig`` to ``path`` atomically, in the format of its suffix (png, pdf or svg)."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ConfigError(f"figure {str(path)!r} must end in .png, .pdf or .svg")
    logging.getLogger("fontTools").setLevel(logging.ERROR)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_metadata(fmt))
    return path

# ---------------------------------------------------------------------------- figures for any law
def is_paper_law(law) -> bool:
    """True for the law the paper's figures were drawn for (None means it)."""
    return law is None or (getattr(law, "name", "") == "glass_ballotini_2019")


def paper_like_angle(law, angle_deg: float) -> float:
    """The angle (rad) at the same relative place in (ζ3, ζ2) of ``law`` as ``angle_deg`` in the preset's."""
    from ..friction import glass_ballotini_2019

    ref = glass_ballotini_2019()
    frac = (math.radians(angle_deg) - ref.zeta3) / (ref.zeta2 - ref.zeta3)
    return law.zeta3 + frac * (law.zeta2 - law.zeta3)


def paper_like_layers(law, zeta: float, layer_angles_deg, ref_angle_deg: float) -> list[float]:
    """Layers h0 (m) at the same relative places in [h0_min, h_start) of ``law`` at ζ as the paper's
    h_stop(angle) layers in the preset's at ``ref_angle_deg``."""
    from ..exact import bounds
    from ..friction import glass_ballotini_2019

    ref = glass_ballotini_2019()
    z_ref = math.radians(ref_angle_deg)
    lo_ref, hi_ref = float(bounds.h0_min(ref, z_ref)), float(bounds.h0_max(ref, z_ref))
    lo, hi = float(bounds.h0_min(law, zeta)), float(bounds.h0_max(law, zeta))
    out = []
    for a in layer_angles_deg:
        frac = (float(ref.h_stop(math.radians(a))) - lo_ref) / (hi_ref - lo_ref)
        out.append(lo + min(max(frac, 1e-6), 1 - 1e-6) * (hi - lo))
    return out


def shade_existence_domain(ax, law, zs, y_hi: float, *, label: str):
    """Shade where retrogressive waves exist, h0_min <= h0 < h_start (5.18)-(5.19), over the angles
    ``zs`` (deg); returns (h0_min, h_start, h0_min for β* = β) in mm at ``zs`` for the curves."""
    from ..exact import bounds

    lower = mm(bounds.h0_min(law, rad(zs)))
    upper = mm(bounds.h0_max(law, rad(zs)))
    pf_lower = mm(bounds.h0_min(law.replace(beta_star=law.beta), rad(zs)))
    top = np.minimum(upper, 10 * y_hi)
    ax.fill_between(zs, lower, top, where=top > lower, color=BLUE_SHADE, lw=0, zorder=0, label=label)
    return lower, upper, pf_lower
