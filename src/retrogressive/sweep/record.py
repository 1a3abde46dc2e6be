"""One sweep point as a small record: the simulated outcome beside the exact prediction.

:func:`record_from_run` is the single adapter between a finished run and the sweep.  It reads
whatever :meth:`retrogressive.cases.CaseResult.summary` provides, by key; every outcome key
(``outcome``, ``predicted_outcome``, ``reason``, ``exact_*``, ``h0_min``, ``h_start``) is
optional.  Where the summary lacks them:

* the prediction is computed here from the exact solution, :func:`exact_prediction`
  ((5.18)-(5.19) and :func:`~retrogressive.exact.solve_wave`);
* the simulated outcome is classified *provisionally* by :func:`provisional_outcome` from the
  stored snapshots, with the explicit thresholds of :data:`PROVISIONAL`; the record says so in
  ``outcome_source = "provisional"``.

Records hold SI floats, ``None`` for a missing number (never NaN, so they are valid JSON), and
strings for the outcomes.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Mapping

import numpy as np

from ..exact import bounds
from ..friction.hysteretic import HystereticFriction

__all__ = [
    "OUTCOMES", "NUMERIC_FIELDS", "TEXT_FIELDS", "ProvisionalThresholds", "PROVISIONAL",
    "exact_prediction", "provisional_outcome", "record_from_run", "failed_record",
]

OUTCOMES = ("static", "downslope", "retrogressive", "spontaneous", "unsteady", "failed")
"""The outcome vocabulary (issue 13); ``failed``: the run blew up, so no physical outcome."""

NUMERIC_FIELDS = (
    "wave_speed", "exact_wave_speed", "h0_min", "h_start", "h_inf", "u_inf", "exact_h_inf", "exact_u_inf",
    "mass_error", "wall_time", "steps", "wave_speed_steadiness", "front_climb", "moving_fraction_start", "runout",
)
TEXT_FIELDS = ("outcome", "predicted_outcome", "reason", "predicted_reason", "wave_speed_reason", "outcome_source",
               "status")


@dataclass(frozen=True, kw_only=True)
class ProvisionalThresholds:
    """Thresholds of the provisional classifier, used only when the summary has no ``outcome``."""

    u_moving: float = 1e-4
    """A cell moves when |ū| exceeds this (m/s); velocities that decay towards 0 never reach it exactly."""
    spontaneous_fraction: float = 0.5
    """``spontaneous`` when this fraction of the layer moves at the first stored snapshot (t = output interval)."""
    climb_min: float = 5e-3
    """The front must climb at least this far (m) above the layer end to count as climbing."""
    climb_min_cells: int = 20
    """... and at least this many cells."""
    steadiness_max: float = 0.1
    """``retrogressive`` needs the speeds fitted on the two halves of the track within this fraction."""
    runout_min: float = 5e-3
    """``downslope`` when material reaches this far (m) beyond the layer end, or leaves the chute."""


PROVISIONAL = ProvisionalThresholds()


def _finite(value: Any) -> float | None:
    """A finite float, or None (for NaN, inf, None, or a missing value)."""
    if value is None:
        return None
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


# ---------------------------------------------------------------------------- the exact side
def exact_prediction(law: HystereticFriction, zeta: float, h0: float) -> dict[str, Any]:
    """What the exact solution predicts for a layer ``h0`` (m) on a slope ``zeta`` (rad), when the
    run's summary does not say (the same reading as ``retrogressive.analysis.outcome.predict_outcome``):

    * ``spontaneous`` for h0 ≥ h_start(ζ) (5.18) (and for every h0 at ζ ≥ ζ4, where h_start = 0);
    * ``retrogressive`` for h0_min(ζ) ≤ h0 < h_start(ζ) (5.19), with the speed (5.22) and far field;
    * ``downslope`` below h0_min: the released layer end avalanches, but no wave climbs (§5.3);
    * ``static`` for ζ ≤ ζ1, where every flow stops.
    """
    out: dict[str, Any] = {"exact_wave_speed": None, "exact_h_inf": None, "exact_u_inf": None}
    if zeta <= law.zeta1:
        out.update(predicted_outcome="static", h0_min=None, h_start=None,
                   predicted_reason="slope at or below zeta1: every flow stops")
        return out
    if zeta >= law.zeta4:
        out.update(predicted_outcome="spontaneous", h0_min=None, h_start=0.0,
                   predicted_reason="slope at or above zeta4: no static layer can rest (h_start = 0)")
        return out
    lower = float(bounds.h0_min(law, zeta))
    upper = float(bounds.h0_max(law, zeta))
    out.update(h0_min=lower, h_start=upper if math.isfinite(upper) else None)
    if h0 >= upper:
        out.update(predicted_outcome="spontaneous", predicted_reason=f"h0 >= h_start = {upper * 1e3:.4g} mm (5.18)")
    elif h0 >= lower:
        from ..exact import solve_wave

        wave = solve_wave(law, zeta, h0)
        out.update(predicted_outcome="retrogressive",
                   predicted_reason=f"h0_min <= h0 < h_start: exact |u_w| = {wave.wave_speed * 100:.4g} cm/s",
                   exact_wave_speed=wave.wave_speed, exact_h_inf=_finite(wave.h_inf), exact_u_inf=_finite(wave.u_inf))
    else:
        out.update(predicted_outcome="downslope",
                   predicted_reason=f"h0 < h0_min = {lower * 1e3:.4g} mm (5.19): no retrogressive wave")
    return out


# ---------------------------------------------------------------------------- provisional classifier
def provisional_outcome(dataset, summary: Mapping[str, Any], *, thresholds: ProvisionalThresholds = PROVISIONAL,
                        ) -> dict[str, Any]:
    """Classify a completed run from its snapshots (``h``, ``u`` on (t, x)) and front fit.

    Rules, in order (thresholds in :class:`ProvisionalThresholds`):

    1. ``spontaneous``: at least ``spontaneous_fraction`` of the layer moves at the first snapshot;
    2. the front (most upslope cell with |ū| > ``u_moving``) climbs at least ``climb_min`` above the
       layer end: ``retrogressive`` if the fitted speed is > 0 and steady to ``steadiness_max``;
       ``downslope`` if it then stops (nothing in the layer moves at the end: an arrested front,
       as in :mod:`retrogressive.analysis.outcome`), else ``unsteady``;
    3. ``downslope`` if material runs out at least ``runout_min`` beyond the layer end or leaves;
    4. else ``static``.
    """
    t = thresholds
    x = np.asarray(dataset["x"].values)
    h = np.asarray(dataset["h"].values)
    u = np.asarray(dataset["u"].values)
    layer_end = float(dataset.attrs["layer_end_m"])
    dx = float(dataset.attrs["dx_m"])
    dry = float(dataset.attrs.get("dry_thickness_m", 1e-9))
    moving = (np.abs(u) > t.u_moving) & (h > dry)
    in_layer = x < layer_end
    first = min(1, h.shape[0] - 1)
    moving_fraction = float(np.mean(moving[first][in_layer])) if in_layer.any() else 0.0
    upslope = np.where(moving, x[None, :], np.inf).min(axis=1)
    climb = max(0.0, layer_end - float(upslope.min())) if np.isfinite(upslope).any() else 0.0
    wet = np.flatnonzero(h[-1] > dry)
    runout = float(x[wet[-1]] - layer_end) if wet.size else 0.0
    outflow = float(dataset["outflow"].values[-1]) if "outflow" in dataset else 0.0
    speed = _finite(summary.get("wave_speed"))
    steadiness = _finite(summary.get("wave_speed_steadiness"))
    climb_min = max(t.climb_min, t.climb_min_cells * dx)
    measures = {"front_climb": climb, "moving_fraction_start": moving_fraction, "runout": runout}
    if moving_fraction >= t.spontaneous_fraction:
        return {**measures, "outcome": "spontaneous", "wave_speed": None,
                "reason": f"{moving_fraction:.0%} of the layer moves at t = {float(dataset['t'].values[first]):.3g} s: "
                          f"it fails as a whole, no wave"}
    if climb >= climb_min:
        if speed is not None and speed > 0 and steadiness is not None and steadiness <= t.steadiness_max:
            return {**measures, "outcome": "retrogressive", "wave_speed": speed,
                    "reason": f"front climbs {climb * 1e3:.3g} mm at a steady speed (steadiness {steadiness:.2g})"}
        if not moving[-1][in_layer].any():  # arrested: as analysis.outcome, a downslope failure
            return {**measures, "outcome": "downslope", "wave_speed": None,
                    "reason": f"front climbs {climb * 1e3:.3g} mm, then stops: no wave"}
        shown = "undefined" if steadiness is None else f"{steadiness:.2g}"
        return {**measures, "outcome": "unsteady", "wave_speed": None,
                "reason": f"front climbs {climb * 1e3:.3g} mm but not at a steady speed (steadiness {shown} "
                          f"> {t.steadiness_max:g})"}
    if runout >= t.runout_min or outflow > 0:
        return {**measures, "outcome": "downslope", "wave_speed": None,
                "reason": f"front climbs only {climb * 1e3:.3g} mm (< {climb_min * 1e3:.3g} mm); material runs "
                          f"{runout * 1e3:.3g} mm beyond the layer end"}
    return {**measures, "outcome": "static", "wave_speed": None,
            "reason": f"front climbs only {climb * 1e3:.3g} mm and material runs out {runout * 1e3:.3g} mm: "
                      f"nothing beyond the perturbation moves"}


# ---------------------------------------------------------------------------- the adapter
def record_from_run(summary: Mapping[str, Any], dataset, law: HystereticFriction, zeta: float, h0: float,
                    ) -> dict[str, Any]:
    """THE adapter: a finished run's ``summary()`` (and its Dataset, for what the summary lacks) → record.

    Reads the summary's keys where present (``outcome``, ``outcome_reason``, ``predicted_outcome``,
    ``predicted_reason``, ``wave_speed`` (None where there is no wave) and ``wave_speed_reason``,
    ``exact_*``, ``h0_min``, ``h_start``, ``h_inf``, ``u_inf``, ``mass_error``, ...); the optional
    outcome keys fall back to :func:`exact_prediction` and :func:`provisional_outcome`.
    """
    exact = exact_prediction(law, zeta, h0)
    simulated = provisional_outcome(dataset, summary)
    has_outcome = summary.get("outcome") is not None
    has_prediction = summary.get("predicted_outcome") is not None
    record: dict[str, Any] = {
        "outcome_source": "summary" if has_outcome else "provisional",
        "outcome": summary["outcome"] if has_outcome else simulated["outcome"],
        "reason": (_text(summary, "outcome_reason", "reason")) if has_outcome else simulated["reason"],
        "wave_speed_reason": _text(summary, "wave_speed_reason") if has_outcome else (
            "" if simulated["wave_speed"] is not None else simulated["reason"]),
        "predicted_outcome": summary["predicted_outcome"] if has_prediction else exact["predicted_outcome"],
        "predicted_reason": _text(summary, "predicted_reason") if has_prediction else exact["predicted_reason"],
        "wave_speed": _finite(summary.get("wave_speed")) if has_outcome else simulated["wave_speed"],
        "status": str(summary.get("status", "completed")),
    }
    for key in ("exact_wave_speed", "h0_min", "exact_h_inf", "exact_u_inf"):
        record[key] = _finite(summary[key]) if key in summary else exact[key]
    record["h_start"] = _finite(summary["h_start"]) if "h_start" in summary else exact["h_start"]
    for key in ("h_inf", "u_inf", "mass_error", "wall_time", "wave_speed_steadiness"):
        record[key] = _finite(summary.get(key))
    record["steps"] = int(summary["steps"]) if summary.get("steps") is not None else None
    for key in ("front_climb", "moving_fraction_start", "runout"):
        record[key] = simulated[key]
    if record["outcome"] != "retrogressive" and not has_outcome:
        # No wave, so no far field behind one: keep h_inf/u_inf only for a wave (never 1e-271 as a "result").
        record["h_inf"] = record["u_inf"] = None
    return record


def _text(summary: Mapping[str, Any], *keys: str) -> str:
    """The first non-empty text among ``keys`` of the summary, or ''."""
    for key in keys:
        if summary.get(key):
            return " ".join(str(summary[key]).split())
    return ""


def failed_record(status: str, message: str, law: HystereticFriction, zeta: float, h0: float) -> dict[str, Any]:
    """The record of a run that blew up or was rejected: outcome ``failed`` with the error as reason."""
    exact = exact_prediction(law, zeta, h0)
    record = {key: None for key in NUMERIC_FIELDS}
    record.update({key: exact[key] for key in ("exact_wave_speed", "h0_min", "h_start", "exact_h_inf", "exact_u_inf")})
    record.update(outcome="failed", predicted_outcome=exact["predicted_outcome"], reason=" ".join(message.split()),
                  predicted_reason=exact["predicted_reason"], wave_speed_reason="the run failed",
                  outcome_source="error", status=status)
    return record


def thresholds_attributes(thresholds: ProvisionalThresholds = PROVISIONAL) -> dict[str, float | int]:
    """The provisional thresholds as netCDF attributes (``provisional_<name>``)."""
    return {f"provisional_{k}": v for k, v in asdict(thresholds).items()}
