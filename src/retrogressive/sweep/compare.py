"""How well a simulated phase diagram matches the exact one.

A point is *on a boundary* when its grid cell straddles a line of the exact diagram: some of its
(up to 8) neighbours on the sweep grid have another predicted outcome.  The agreement is quoted
over all points and over the points away from the boundaries, for the five outcomes (whose
lines include our static/downslope split at h_stop) and for the paper's three classes
(``paper_lines``: a steady wave between h0_min and h_start, spontaneous failure above h_start,
no wave below h0_min), whose only lines are (5.18)-(5.19).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import xarray as xr

from .dataset import outcome_names

__all__ = ["agreement", "boundary_cells", "paper_classes"]


def boundary_cells(predicted: np.ndarray) -> np.ndarray:
    """True where a point's predicted outcome differs from one of its 8 grid neighbours."""
    predicted = np.asarray(predicted)
    near = np.zeros(predicted.shape, dtype=bool)
    n, m = predicted.shape
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == dj == 0:
                continue
            a = predicted[max(di, 0):n + min(di, 0), max(dj, 0):m + min(dj, 0)]
            b = predicted[max(-di, 0):n + min(-di, 0), max(-dj, 0):m + min(-dj, 0)]
            near[max(di, 0):n + min(di, 0), max(dj, 0):m + min(dj, 0)] |= a != b
    return near


def paper_classes(names: np.ndarray) -> np.ndarray:
    """Outcomes on the paper's lines (5.18)-(5.19): a steady wave, spontaneous failure, or no wave."""
    names = np.asarray(names, dtype=object)
    return np.where(np.isin(names, ("retrogressive", "spontaneous", "failed")), names, "no wave")


def agreement(ds: xr.Dataset) -> dict[str, Any]:
    """Match fractions, the confusion table, the worst speed error inside the domain, and the mismatches."""
    sim = outcome_names(ds["outcome"].values)
    pred = outcome_names(ds["predicted_outcome"].values)
    match = sim == pred
    near = boundary_cells(pred)
    away = ~near
    wave_match = (sim == "retrogressive") == (pred == "retrogressive")
    angles, h0s = ds["angle"].values, ds["h0"].values
    both = (sim == "retrogressive") & (pred == "retrogressive")
    speed, exact = ds["wave_speed"].values, ds["exact_wave_speed"].values
    rel = np.where(both, (speed - exact) / np.where(both, exact, 1.0), np.nan)
    worst: dict[str, Any] | None = None
    if np.isfinite(rel).any():
        i, j = np.unravel_index(np.nanargmax(np.abs(rel)), rel.shape)
        worst = {"relative_error": float(rel[i, j]), "angle_deg": float(angles[i]), "h0": float(h0s[j]),
                 "wave_speed": float(speed[i, j]), "exact_wave_speed": float(exact[i, j])}
    inside_away = both & away
    confusion: dict[str, dict[str, int]] = {}
    for p, s in zip(pred.ravel(), sim.ravel()):
        confusion.setdefault(p, {}).setdefault(s, 0)
        confusion[p][s] += 1
    mismatches = [
        {"angle_deg": float(angles[i]), "h0": float(h0s[j]), "outcome": str(sim[i, j]),
         "predicted_outcome": str(pred[i, j]), "on_boundary": bool(near[i, j]),
         "reason": str(ds["reason"].values[i, j])}
        for i, j in np.argwhere(~match)
    ]
    # The paper's own lines only: wave (h0_min <= h0 < h_start), spontaneous (h0 >= h_start), or no wave.
    sim3, pred3 = paper_classes(sim), paper_classes(pred)
    match3 = sim3 == pred3
    away3 = ~boundary_cells(pred3)
    return {
        "points": int(match.size),
        "matching": int(match.sum()),
        "match_fraction": float(match.mean()),
        "points_away_from_boundaries": int(away.sum()),
        "match_fraction_away_from_boundaries": float(match[away].mean()) if away.any() else math.nan,
        "wave_or_not_match_fraction": float(wave_match.mean()),
        "worst_speed_error": worst,
        "worst_speed_error_away_from_boundaries": (float(np.nanmax(np.abs(rel[inside_away])))
                                                   if np.isfinite(rel[inside_away]).any() else None),
        "mean_abs_speed_error": float(np.nanmean(np.abs(rel))) if np.isfinite(rel).any() else None,
        "paper_lines": {
            "classes": "retrogressive / spontaneous / no wave (static, downslope, unsteady)",
            "match_fraction": float(match3.mean()),
            "points_away_from_boundaries": int(away3.sum()),
            "match_fraction_away_from_boundaries": float(match3[away3].mean()) if away3.any() else math.nan,
        },
        "confusion": confusion,
        "mismatches": mismatches,
        "outcome_source": str(ds.attrs.get("outcome_source", "")),
    }
