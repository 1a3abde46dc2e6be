"""Thickness fields of one's own for the 2-D solver, read from netCDF.

The file holds a variable ``h`` on dimensions (y, x), or (t, y, x) of which the last time is
taken (so a ``simulate2d`` output restarts as a static layer), with 1-D coordinates ``x`` and ``y``
of cell centres, uniformly spaced, and a ``units`` attribute of m, mm or cm on ``h`` (metres if
absent) and on the coordinates.  The run takes the file's cell counts and spacing, on the
plane [0, length] × [−width/2, width/2] of every 2-D run (x = 0 upslope, y = 0 the centreline).
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import ConfigError
from ..ranges import MAX_THICKNESS

_UNITS = {"m": 1.0, "metre": 1.0, "meter": 1.0, "metres": 1.0, "meters": 1.0, "mm": 1e-3, "cm": 1e-2}
MAX_FIELD_CELLS = 50_000_000


def _scale(attrs, name: str, source: str) -> float:
    unit = str(attrs.get("units", "m")).strip()
    if unit not in _UNITS:
        raise ConfigError(f"{source}: {name} has units {unit!r}; valid units are {', '.join(sorted(_UNITS))}")
    return _UNITS[unit]


def _numbers(values, name: str, source: str) -> np.ndarray:
    """``values`` as floats; text, dates or objects give a one-line ConfigError."""
    values = np.asarray(values)
    if values.dtype.kind not in "iuf":
        raise ConfigError(f"{source}: {name} holds values of type {values.dtype} ({values.dtype.kind!r}); "
                          f"it must hold numbers")
    return values.astype(float)


def read_thickness_field(path: str | os.PathLike):
    """(Grid2D, h on [y, x] in m) from a netCDF file; a one-line ConfigError names what is wrong."""
    import xarray as xr

    from ..solver2d import Grid2D

    from ..contract.reader import check_regular

    source = os.fspath(path)
    check_regular(path, what="thickness field")  # no FIFO, device or folder (they would hang or fill memory)
    try:
        ds = xr.open_dataset(path, engine="netcdf4", decode_times=False, decode_timedelta=False)
    except FileNotFoundError:
        raise ConfigError(f"thickness field {source!r} does not exist") from None
    except (OSError, ValueError, RuntimeError) as exc:
        raise ConfigError(f"thickness field {source!r} is not a readable netCDF file ({exc})") from None
    with ds:
        if "h" not in ds.variables:
            raise ConfigError(f"thickness field {source!r} has no variable 'h'; variables are {', '.join(map(str, ds.variables))}")
        h = ds["h"]
        if h.dims == ("t", "y", "x"):
            h = h.isel(t=-1)
        if h.dims != ("y", "x"):
            raise ConfigError(f"{source}: h has dimensions {h.dims}; expected ('y', 'x') or ('t', 'y', 'x')")
        if h.size > MAX_FIELD_CELLS:
            raise ConfigError(f"{source}: h has {h.size} cells, more than {MAX_FIELD_CELLS}")
        coords = {}
        for name in ("x", "y"):
            if name not in ds.variables:
                raise ConfigError(f"{source}: no coordinate {name!r} (cell centres)")
            c = _numbers(ds[name].values, f"coordinate {name}", source) * _scale(ds[name].attrs, name, source)
            if c.ndim != 1 or c.size < (4 if name == "x" else 1) or not np.all(np.isfinite(c)):
                raise ConfigError(f"{source}: coordinate {name} must be finite cell centres "
                                  f"({'at least 4' if name == 'x' else 'at least 1'})")
            if c.size > 1:
                step = np.diff(c)
                if not (np.all(step > 0) and np.allclose(step, step[0], rtol=1e-6, atol=0)):
                    raise ConfigError(f"{source}: coordinate {name} must be uniformly spaced and increasing")
            coords[name] = c
        values = _numbers(h.values, "h", source) * _scale(h.attrs, "h", source)
    if not np.all(np.isfinite(values)):
        bad = float(values[~np.isfinite(values)][0])
        raise ConfigError(f"{source}: h contains {bad!r}; every thickness must be finite")
    if np.any(values < 0):
        raise ConfigError(f"{source}: h contains a negative thickness {float(values[values < 0][0])!r} m; thickness must be >= 0")
    if values.max() > MAX_THICKNESS or not values.max() > 0:
        raise ConfigError(f"{source}: h ranges up to {values.max()!r} m; it must have a layer, thinner than "
                          f"{MAX_THICKNESS:g} m")
    x, y = coords["x"], coords["y"]
    dx = x[1] - x[0]
    dy = y[1] - y[0] if y.size > 1 else dx
    grid = Grid2D(x_min=float(x[0] - dx / 2), x_max=float(x[-1] + dx / 2), y_min=float(y[0] - dy / 2),
                  y_max=float(y[-1] + dy / 2), cells_x=x.size, cells_y=y.size)
    return grid, values
