"""What a failure run did, in words, and what the exact theory of §5 predicts for it.

The outcome vocabulary (used by ``simulate``, ``sweep`` and, later, the 2-D solver):

* ``static`` — nothing beyond the perturbation moves on: the motion dies out and the front never climbs;
* ``downslope`` — an avalanche runs downslope, but the failure front does not climb;
* ``retrogressive`` — the front climbs upslope at a steady speed;
* ``unsteady`` — the front climbs, but never at a steady speed;
* ``spontaneous`` — the whole layer fails at once (h0 ≥ h_start): the front "arrives" at the
  upslope end faster than any wave could, i.e. faster than ``SPONTANEOUS_FACTOR`` times the
  characteristic speed √(g h0 cos ζ) (3.3), the fastest signal a static layer can carry.

The thresholds are explicit: the climb and steadiness tests of
:func:`~retrogressive.analysis.diagnostics.measure_wave_speed`, and the constant below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RetrogressiveError
from .diagnostics import WaveSpeedFit

OUTCOMES = ("static", "downslope", "retrogressive", "unsteady", "spontaneous")
SPONTANEOUS_FACTOR = 1.5
"""A front that crosses the layer faster than this multiple of √(g h0 cos ζ) is no wave."""


def classify_run(wave: WaveSpeedFit, *, front_times, front_positions, moving_at_end: bool, x_wall: float,
                 h0: float, g_cos: float, min_climb: float) -> tuple[str, str]:
    """The simulated outcome and a one-line reason, from the front track and the fitted wave.

    ``min_climb`` (m) is the climb below which the front is taken not to have climbed at all
    (the same threshold as the wave-speed fit's).
    """
    t = np.asarray(front_times, dtype=float)
    x = np.asarray(front_positions, dtype=float)
    valid = np.flatnonzero(np.isfinite(x))
    if valid.size == 0:
        return "static", "nothing moved"
    characteristic = math.sqrt(g_cos * h0)
    if wave.front_reached_boundary:
        first = valid[0]
        travelled = float(x[first] - (x_wall))
        elapsed = float(wave.t_boundary - t[first])
        crossed_at_once = travelled <= 0 or elapsed <= 0 or travelled / elapsed > SPONTANEOUS_FACTOR * characteristic
        if crossed_at_once:
            if travelled <= 0 or elapsed <= 0:
                return "spontaneous", "the whole layer started to flow at once"
            return "spontaneous", (
                f"the whole layer failed at once: the front crossed it at {travelled / elapsed:.3g} m/s, over "
                f"{SPONTANEOUS_FACTOR:g} x sqrt(g h0 cos zeta) = {SPONTANEOUS_FACTOR * characteristic:.3g} m/s")
    if wave.found:
        return "retrogressive", f"the front climbed at a steady {100 * wave.speed:.4g} cm/s"
    if wave.arrested:
        return "downslope", f"an avalanche ran downslope; {wave.reason}"
    if math.isfinite(wave.climb) and wave.climb >= min_climb:
        return "unsteady", wave.reason
    if moving_at_end:
        return "downslope", "an avalanche runs downslope but the failure front does not climb"
    return "static", "the motion died out without the front climbing"


@dataclass(frozen=True)
class ExactPrediction:
    """The exact theory's view of a (ζ, h0) point (SI); NaN where a quantity does not exist."""

    outcome: str | None
    reason: str
    wave_speed: float
    h0_min: float
    h_start: float
    h_inf: float
    u_inf: float


def predict_outcome(law, zeta: float, h0: float, *, free_edge: bool = True) -> ExactPrediction:
    """The outcome that the bounds (5.18)–(5.19) predict, with the exact wave (5.14)–(5.17) when one exists.

    ``free_edge``: whether the layer has a released end or a ruler cut that starts an avalanche
    (then a layer below h0_min fails downslope; a closed full layer with no perturbation stays static).
    """
    nan = math.nan
    try:
        from ..exact import bounds, solve_wave
    except ImportError:  # pragma: no cover
        return ExactPrediction(None, "the exact solution is not available", nan, nan, nan, nan, nan)
    if not hasattr(law, "h_start"):
        return ExactPrediction(None, f"no exact travelling wave for the {getattr(law, 'name', type(law).__name__)} law",
                               nan, nan, nan, nan, nan)
    if zeta >= law.zeta4:
        return ExactPrediction("spontaneous", f"zeta >= zeta4 = {math.degrees(law.zeta4):.4g} deg: no layer is static",
                               nan, nan, 0.0, nan, nan)
    if zeta <= law.zeta1:
        return ExactPrediction("static", f"zeta <= zeta1 = {math.degrees(law.zeta1):.4g} deg: every flow stops",
                               nan, nan, math.inf, nan, nan)
    try:
        lo = float(bounds.h0_min(law, zeta))
        hi = float(bounds.h0_max(law, zeta))
    except RetrogressiveError as exc:
        return ExactPrediction(None, str(exc), nan, nan, nan, nan, nan)
    if h0 >= hi:
        return ExactPrediction("spontaneous", f"h0 >= h_start = {1e3 * hi:.4g} mm (5.18)", nan, lo, hi, nan, nan)
    if not free_edge:
        return ExactPrediction("static", "nothing perturbs the layer, and below h_start it stays at rest (3.8)",
                               nan, lo, hi, nan, nan)
    if not h0 >= lo:
        outcome = "downslope" if free_edge else "static"
        return ExactPrediction(outcome, f"h0 < h0_min = {1e3 * lo:.4g} mm (5.19): no retrogressive wave",
                               nan, lo, hi, nan, nan)
    try:
        sol = solve_wave(law, zeta, h0)
    except RetrogressiveError as exc:
        return ExactPrediction(None, str(exc), nan, lo, hi, nan, nan)
    return ExactPrediction("retrogressive", f"h0_min <= h0 < h_start: exact |u_w| = {100 * sol.wave_speed:.4g} cm/s",
                           sol.wave_speed, lo, hi, sol.h_inf if sol.has_far_field else nan,
                           sol.u_inf if sol.has_far_field else nan)
