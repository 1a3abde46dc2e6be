"""Reading a sweep file for the figures: the Dataset, its friction law, outcome names, a command line."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ...errors import ConfigError
from ...friction.hysteretic import HystereticFriction
from ...sweep.dataset import outcome_names
from .._common import DEFAULT_OUT, out_folders, write_and_list


def load_sweep(path) -> tuple:
    """(Dataset, law, simulated names, predicted names) of the sweep netCDF file at ``path``."""
    from ...io.netcdf import open_simulation

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no sweep file {str(path)!r}; write one with `retrogressive sweep --out {path}`")
    try:
        ds = open_simulation(path)
    except Exception as exc:  # not netCDF, truncated, ...
        raise ConfigError(f"{str(path)!r} is not a readable sweep file: {exc}") from None
    needed = ("outcome", "predicted_outcome", "wave_speed")
    if not all(name in ds for name in needed) or "zeta1_deg" not in ds.attrs:
        raise ConfigError(f"{str(path)!r} is not a sweep file (it lacks {', '.join(needed)} or the friction law)")
    a = ds.attrs
    law = HystereticFriction.from_degrees(
        zeta1=float(a["zeta1_deg"]), zeta2=float(a["zeta2_deg"]), zeta3=float(a["zeta3_deg"]), L=float(a["L_m"]),
        beta=float(a["beta"]), beta_star=float(a["beta_star"]), kappa=float(a["kappa"]), g=float(a["g_m_s2"]),
        name=str(a.get("friction_law", "hysteretic")),
    )
    return ds, law, outcome_names(ds["outcome"].values), outcome_names(ds["predicted_outcome"].values)


def angle_limits(ds) -> tuple[float, float]:
    angles = ds["angle"].values
    pad = 0.5 * (angles[-1] - angles[0]) / max(len(angles) - 1, 1) if len(angles) > 1 else 0.5
    return float(angles[0] - pad), float(angles[-1] + pad)


def h0_limits_mm(ds) -> tuple[float, float]:
    h0 = ds["h0"].values * 1e3
    pad = 0.5 * (h0[-1] - h0[0]) / max(len(h0) - 1, 1) if len(h0) > 1 else 0.1 * h0[0]
    return float(max(h0[0] - pad, 0.0)), float(h0[-1] + pad)


def inside(law: HystereticFriction, zs_deg: np.ndarray) -> np.ndarray:
    """The angles (deg) of ``zs_deg`` in (ζ1, ζ4), where the bounds are defined."""
    lo, hi = math.degrees(law.zeta1), math.degrees(law.zeta4)
    return zs_deg[(zs_deg > lo) & (zs_deg < hi)]


def main(make: Callable[..., list[Path]], name: str, argv: Sequence[str] | None = None) -> None:
    """``python -m retrogressive.figures.beyond.NAME SWEEP.nc [--out DIR]``."""
    parser = argparse.ArgumentParser(prog=f"python -m retrogressive.figures.beyond.{name}",
                                     description=f"Draw {name} (PNG and PDF) from a sweep file.")
    parser.add_argument("sweep", help="netCDF file written by `retrogressive sweep`")
    parser.add_argument("--out", default=None, help=f"output folder (default: {DEFAULT_OUT}/figures)")
    args = parser.parse_args(argv)
    checked, out = out_folders(args.out)
    write_and_list(parser, checked, lambda: make(out, sweep=args.sweep))
