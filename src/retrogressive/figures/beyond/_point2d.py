"""Data of the 2-D figures beyond the paper: the point-initiated run and the (ζ, h0) phase diagram.

The figures only read netCDF files; the functions here produce them (once, into ``data_dir``,
reused unless ``force``) and open them with a clear error for a missing or foreign file:

* :func:`ensure_point_run` — the package's default point-initiated failure
  (:class:`~retrogressive.cases2d.PointFailureCase`: glass ballotini, ζ = 27.5°, h0 = 1 mm, a hole
  of radius 2 mm on a 60 mm × 30 mm plane), at Δx = 0.25 mm (quick: 0.5 mm), snapshots of h, u, v
  every 0.01 s (quick: 0.025 s);
* :func:`ensure_phase_diagram` — :func:`retrogressive.sweep.phase2d.phase_diagram_2d` over
  ζ = 24°…29° × h0 = 0.4…1.4 mm (6 × 6) on a 40 mm × 16 mm plane at Δx = 0.25 mm, the hole at
  x = 34 mm, 0.45 s: long enough for a front that climbs and stalls (about 20 mm in 0.3 s below
  h0_min) to be told from a wave (quick: 3 × 3 on a 30 mm × 12 mm plane at Δx = 0.25 mm, 0.3 s, where the front has room to
  climb at a steady speed; Δx = 0.5 mm would save little and
  turn every wave 'unsteady', its front moving cell by cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import ConfigError, RetrogressiveError
from .._common import DEFAULT_OUT, _intact, out_folders, same_parameters, warn_damaged, write_and_list


@dataclass(frozen=True)
class PhaseGrid2D:
    """The axes and template of a 2-D phase diagram (SI)."""

    angles_deg: tuple[float, ...]
    h0s_m: tuple[float, ...]
    length: float
    width: float
    dx: float
    t_end: float
    hole_x: float
    radius: float = 2e-3

    def case(self):
        from ...cases2d import PointFailureCase
        from ...solver2d import Perturbation2D

        return PointFailureCase(length=self.length, width=self.width, cells_x=int(round(self.length / self.dx)),
                                cells_y=int(round(self.width / self.dx)), t_end=self.t_end,
                                perturbation=Perturbation2D(kind="point", x=self.hole_x, radius=self.radius),
                                output_interval=self.t_end)


def phase_grid(quick: bool) -> PhaseGrid2D:
    if quick:
        return PhaseGrid2D(angles_deg=(25.0, 27.0, 29.0), h0s_m=(0.6e-3, 1.0e-3, 1.4e-3),
                           length=0.03, width=0.012, dx=0.25e-3, t_end=0.3, hole_x=0.025)
    return PhaseGrid2D(angles_deg=(24.0, 25.0, 26.0, 27.0, 28.0, 29.0),
                       h0s_m=(0.4e-3, 0.6e-3, 0.8e-3, 1.0e-3, 1.2e-3, 1.4e-3),
                       length=0.04, width=0.016, dx=0.25e-3, t_end=0.45, hole_x=0.034)


def point_run_case(quick: bool):
    """The default point-initiated case of ``simulate2d`` (quick: at half the resolution)."""
    from ...cases2d import PointFailureCase

    case = PointFailureCase()
    if quick:
        return case.with_changes(cells_x=case.cells_x // 2, cells_y=case.cells_y // 2, output_interval=0.025)
    return case


def point_run_path(data_dir: Path, quick: bool) -> Path:
    c = point_run_case(quick)
    return Path(data_dir) / f"point2d_zeta{math.degrees(c.zeta):g}deg_h{c.h0 * 1e3:g}mm_{c.cells_x}x{c.cells_y}.nc"


def phase_path(data_dir: Path, quick: bool) -> Path:
    g = phase_grid(quick)
    return Path(data_dir) / f"phase2d_{len(g.angles_deg)}x{len(g.h0s_m)}_dx{g.dx * 1e3:g}mm.nc"


def _cached(path: Path, expected: dict, force: bool) -> bool:
    """True if ``path`` holds an intact, completed file of exactly the ``expected`` parameters."""
    if force or not path.exists():
        return False
    try:
        import xarray as xr

        with xr.open_dataset(path, engine="netcdf4") as ds:
            from ...io.netcdf import checksum_matches

            if checksum_matches(ds) and same_parameters(ds.attrs, expected):
                return True
    except Exception:  # unreadable or foreign: recompute
        pass
    if not _intact(path):
        warn_damaged(path)
    return False


def ensure_point_run(data_dir: Path, *, quick: bool, force: bool = False) -> Path:
    """The netCDF file of the point-initiated run for the plan view, space-time plot and movie."""
    from ...cases2d import run_point_case

    case = point_run_case(quick)
    path = point_run_path(data_dir, quick)
    if _cached(path, case.attributes() | {"status": "completed"}, force):
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    run_point_case(case, out=path, progress=False)
    return path


def ensure_phase_diagram(data_dir: Path, *, quick: bool, force: bool = False, workers: int | None = 0) -> Path:
    """The netCDF file of the 2-D phase diagram (``workers``: as for :func:`~retrogressive.sweep.phase2d.phase_diagram_2d`)."""
    from ...io.netcdf import write_netcdf
    from ...sweep.phase2d import PhaseSpec2D, phase_diagram_2d

    g = phase_grid(quick)
    case = g.case()
    path = phase_path(data_dir, quick)
    angles = tuple(math.radians(a) for a in g.angles_deg)
    expected = PhaseSpec2D(angles=angles, h0s=g.h0s_m, case=case).attributes()
    if _cached(path, expected, force):
        with open_dataset(path) as ds:
            if np.allclose(ds["angle"].values, g.angles_deg) and np.allclose(ds["h0"].values, g.h0s_m):
                return path
    ds = phase_diagram_2d(angles, g.h0s_m, case=case, workers=workers, progress=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_netcdf(ds, path)
    return path


def open_dataset(path):
    from ...io.netcdf import open_simulation

    return open_simulation(path)


def load_point_run(path):
    """The Dataset of a ``simulate2d`` / :func:`run_point_case` netCDF file, with a clear error otherwise."""
    ds = _open(path, what="2-D run", hint="write one with `retrogressive simulate2d --out FILE.nc`")
    needed = ("h", "u", "v", "mobilised", "t_diag", "front_position")
    if not all(name in ds for name in needed) or "dx_m" not in ds.attrs or ds["h"].dims != ("t", "y", "x"):
        raise ConfigError(f"{str(path)!r} is not a 2-D run file (it lacks {', '.join(needed)} on (t, y, x))")
    if ds.sizes["t"] < 1:
        raise ConfigError(f"{str(path)!r} holds no snapshots")
    return ds


def load_phase_2d(path):
    """The Dataset of a 2-D phase diagram file, with a clear error otherwise."""
    ds = _open(path, what="2-D phase diagram", hint="write one with retrogressive.figures.beyond.phase2d.compute")
    needed = ("outcome", "predicted_outcome", "wave_speed", "exact_wave_speed", "h0_min", "h_start")
    if not all(name in ds for name in needed) or "zeta1_deg" not in ds.attrs:
        raise ConfigError(f"{str(path)!r} is not a 2-D phase diagram file (it lacks {', '.join(needed)} or the "
                          f"friction law)")
    return ds


def _open(path, *, what: str, hint: str):
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no {what} file {str(path)!r}; {hint}")
    try:
        return open_dataset(path)
    except RetrogressiveError:
        raise
    except Exception as exc:  # not netCDF, truncated, ...
        raise ConfigError(f"{str(path)!r} is not a readable {what} file: {exc}") from None


def law_of(ds):
    """The hysteretic friction law stored in a file's attributes."""
    from ...friction.hysteretic import HystereticFriction

    a = ds.attrs
    return HystereticFriction.from_degrees(
        zeta1=float(a["zeta1_deg"]), zeta2=float(a["zeta2_deg"]), zeta3=float(a["zeta3_deg"]), L=float(a["L_m"]),
        beta=float(a["beta"]), beta_star=float(a["beta_star"]), kappa=float(a["kappa"]), g=float(a["g_m_s2"]),
        name=str(a.get("friction_law", "hysteretic")))


def footprints_by_snapshot(ds) -> np.ndarray:
    """(t, y, x) booleans: cells that moved (|u| or |v| > 0) in this snapshot or an earlier one; the last
    snapshot also counts every cell of the run's ``mobilised`` footprint (motion between snapshots)."""
    moving = (ds["u"].values != 0.0) | (ds["v"].values != 0.0)
    footprint = np.logical_or.accumulate(moving, axis=0)
    footprint[-1] |= ds["mobilised"].values.astype(bool)
    return footprint


def front_line(ds) -> tuple[float, float]:
    """(x0 (m), |u_w| (m/s)) of the straight centreline front x = x0 − |u_w| t, refitted from the stored
    track as :func:`retrogressive.cases2d.run_point_case` fits it; (NaN, NaN) where there is none."""
    from ...analysis.diagnostics import measure_wave_speed

    dx = float(ds.attrs["dx_m"])
    climb = max(2e-3, 10 * dx)  # retrogressive.cases2d.min_climb_2d
    x_wall = float(ds["x"].values[0] - 0.5 * dx)
    fit = measure_wave_speed(ds["t_diag"].values, ds["front_position"].values, x_wall=x_wall, wall_margin=climb,
                             min_climb=climb)
    return float(fit.x0), float(fit.speed)


def main(make, name: str, argv=None, *, keyword: str = "run", what: str = "2-D run file",
         subdir: str = "figures") -> None:
    """``python -m retrogressive.figures.beyond.NAME FILE.nc [--out DIR]``: draw from one netCDF file."""
    import argparse

    parser = argparse.ArgumentParser(prog=f"python -m retrogressive.figures.beyond.{name}",
                                     description=f"Draw {name} from a {what}.")
    parser.add_argument("file", help=f"netCDF {what}")
    parser.add_argument("--out", default=None, help=f"output folder (default: {DEFAULT_OUT}/{subdir})")
    args = parser.parse_args(argv)
    checked, out = out_folders(args.out, subdir)
    write_and_list(parser, checked, lambda: make(out, **{keyword: args.file}))


def front_onset(ds) -> float:
    """Time (s) of the first diagnostic sample after t = 0 with a moving cell on the centreline (inf if none)."""
    t, front = ds["t_diag"].values, ds["front_position"].values
    seen = np.flatnonzero(np.isfinite(front) & (t > 0))
    return float(t[seen[0]]) if seen.size else math.inf
