"""Parameter sweeps over (ζ, h0): the phase diagram of figs 11 and 13 by direct simulation.

A thin layer over :mod:`retrogressive.cases`::

    from retrogressive.sweep import SweepSpec, run_sweep, assemble_store
    spec = SweepSpec(angles=..., h0s=..., case=FailureCase(cells=1000))
    run = run_sweep(spec, "sweep.points", workers=2)      # Dask LocalCluster; resumable
    ds = assemble_store(run.store)                         # xarray Dataset on (angle, h0)

* :mod:`.spec` — :class:`SweepSpec` (frozen; its digest keys the store) and range parsing;
* :mod:`.task` — :func:`run_point`, the pure task of one point;
* :mod:`.record` — the one adapter from ``CaseResult.summary()`` to a point record, exact predictions;
* :mod:`.store` — the resumable per-point store; :mod:`.engine` — Dask (or serial) execution;
* :mod:`.dataset` — assembly into CF netCDF; :mod:`.compare` — agreement with the exact diagram.

Dask is imported only when a sweep runs on it.
"""

from __future__ import annotations

from .dataset import assemble, compare_datasets, outcome_names
from .engine import SweepRun, default_workers, execute, run_sweep
from .record import OUTCOMES
from .spec import SweepSpec, load_sweep_config, parse_angle_range, parse_thickness_range
from .store import PointStore, default_store_path
from .task import run_point

__all__ = [
    "SweepSpec", "SweepRun", "PointStore", "OUTCOMES", "run_sweep", "run_point", "execute", "assemble",
    "assemble_store", "outcome_names", "compare_datasets", "default_store_path", "default_workers",
    "load_sweep_config", "parse_angle_range", "parse_thickness_range",
]


def assemble_store(store: PointStore, **kwargs):
    """The Dataset of a complete store (see :func:`.dataset.assemble`)."""
    return assemble(store.spec, store.records(), **kwargs)
