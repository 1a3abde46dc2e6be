"""Figures beyond the paper: its predictions checked by direct simulation.

* :mod:`.sweep_phase` — fig. 11 by simulation: the simulated outcome of every sweep point over
  the exact existence domain (5.18)-(5.19) and the h0_min line for β* = β;
* :mod:`.sweep_speed` — fig. 13a by simulation: simulated |u_w| contours over the exact ones.

Both read the netCDF file written by ``retrogressive sweep``::

    python -m retrogressive.figures.beyond.sweep_phase sweep.nc --out DIR
"""

from __future__ import annotations

SWEEP_FIGURES = ("sweep_phase", "sweep_speed")

__all__ = ["SWEEP_FIGURES", "make_all"]


def make_all(sweep_path, out_dir) -> list:
    """Draw both sweep figures from the netCDF file ``sweep_path`` into ``out_dir``; returns the paths."""
    from . import sweep_phase, sweep_speed

    return sweep_phase.make(out_dir, sweep=sweep_path) + sweep_speed.make(out_dir, sweep=sweep_path)
