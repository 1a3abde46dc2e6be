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
:func:`~retrogressive.analysis.diagnostics.measure_wave_speed`, and the constant below.  What the
exact theory predicts for a run is :func:`retrogressive.exact.prediction.predict_outcome`.
"""

from __future__ import annotations

import math
import numpy as np

from .diagnostics import WaveSpeedFit

OUTCOMES = ("static", "downslope", "retrogressive", "unsteady", "spontaneous")
SPONTANEOUS_FACTOR = 1.5
"""A front that crosses the layer faster than this multiple of √(g h0 cos ζ) is no wave."""


MIN_TRACKED = 4
"""Front samples below which a run is too short for its outcome to be more than a first impression."""


def short_run_note(front_times) -> str:
    """A caveat for the outcome's reason when the front was sampled fewer than :data:`MIN_TRACKED` times ('' else):
    after one step of 1e-300 s "an avalanche runs downslope" is a guess, and the reason says so."""
    n = len(front_times)
    if n >= MIN_TRACKED:
        return ""
    return (f" (a first impression only: the run is too short, the front sampled at {n} time(s), fewer "
            f"than {MIN_TRACKED}; run longer)")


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
