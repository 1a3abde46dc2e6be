"""Diagnostics of a simulated retrogressive failure: the steady retrogression speed from the front
track, and the uniform flow h∞, ū∞ left behind the wave.

Both measurements refuse rather than guess: when there is no steady climbing front, or no
uniform region between the retrogressive front and the downslope front, the value is NaN and
``reason`` says why (the CLI prints ``null`` and the reason).  The thresholds are the keyword
arguments below, documented in docs/reference/diagnostics.md.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .velocity_profile import DEFAULT_LAMBDA, surface_velocity

STEADY_TOLERANCE = 0.02
"""Largest relative spread of the four quarter-window speeds for a front to count as steady."""
UNIFORM_TOLERANCE = 0.02
"""Largest relative spread (max − min)/median of h (and of ū) over a region counted as uniform."""


@dataclass(frozen=True)
class WaveSpeedFit:
    """Linear fit x_front = x0 − speed·t over the steady window [t_start, t_end] of the front track."""

    speed: float
    """Retrogression speed (m/s), positive upslope (= −u_w); NaN when there is no steady climb."""
    x0: float
    t_start: float
    t_end: float
    residual_rms: float
    """RMS distance (m) of the front samples from the fitted line."""
    samples: int
    speed_first_half: float
    speed_second_half: float
    front_reached_boundary: bool = False
    """Whether the front came within the margin of the upslope boundary during the run."""
    t_boundary: float = math.nan
    """When it did (s); the fit window ends before it."""
    climb: float = math.nan
    """How far upslope (m) the front travelled before the boundary, or in the whole run."""
    arrested: bool = False
    """Whether the front stopped climbing (for the last quarter or more of the track) short of the boundary."""
    reason: str = ""
    """Why there is no speed; empty when one was measured."""

    @classmethod
    def unavailable(cls, reason: str = "no front track", **known) -> "WaveSpeedFit":
        """A fit with no steadily travelling front (NaN speed) and the reason."""
        nan = math.nan
        return cls(nan, nan, nan, nan, nan, 0, nan, nan, reason=reason, **known)

    @property
    def found(self) -> bool:
        return math.isfinite(self.speed)

    @property
    def steadiness(self) -> float:
        """Relative difference of the speeds fitted on the two halves of the window."""
        if not self.speed:
            return math.nan
        return abs(self.speed_first_half - self.speed_second_half) / abs(self.speed)


def _slope(t: np.ndarray, x: np.ndarray) -> float:
    tm = t - t.mean()
    denom = float(np.dot(tm, tm))
    return float(np.dot(tm, x - x.mean()) / denom) if denom > 0 else math.nan


def measure_wave_speed(
    times, front, *, x_wall: float = 0.0, wall_margin: float = 2e-3, min_climb: float = 2e-3,
    steady_tolerance: float = STEADY_TOLERANCE, earliest_start: float = 0.25, latest_start: float = 0.8,
) -> WaveSpeedFit:
    """The speed of the front over its steady part, before it reaches the upslope boundary.

    The track is cut where the front first comes within ``wall_margin`` (m) of ``x_wall``, or
    where it vanishes (nothing moves any more).  A front that climbed less than ``min_climb``
    (m) did not retrogress.  Otherwise windows that end at the cut, climb at least 3 ``min_climb``
    and start between
    ``earliest_start`` and ``latest_start`` of the climb's duration are tried, longest first;
    the first whose four quarter-window speeds all lie within ``steady_tolerance`` of its fitted
    speed is the steady part.  A stalled, accelerating or reversing front has none; a front that
    has not advanced for the last quarter of its track is ``arrested``.
    """
    t = np.asarray(times, dtype=float)
    x = np.asarray(front, dtype=float)
    valid = np.flatnonzero(np.isfinite(x))
    if valid.size == 0:
        return WaveSpeedFit.unavailable("no failure front formed: nothing moved beyond the initial state")
    if valid.size < 4:  # a front, seen too few times (a run far shorter than its diagnostic interval)
        return WaveSpeedFit.unavailable(f"the front was found at only {valid.size} of {x.size} sample time(s), too "
                                        f"few to measure a speed (4 are needed): run longer or track more often")
    first = valid[0]
    # the climb ends where the front first vanishes again or reaches the upslope boundary
    stop = x.size
    gone = np.flatnonzero(~np.isfinite(x[first:]))
    if gone.size:
        stop = first + gone[0]
    at_wall = np.flatnonzero(np.isfinite(x[first:stop]) & (x[first:stop] <= x_wall + wall_margin))
    reached = at_wall.size > 0
    t_boundary = float(t[first + at_wall[0]]) if reached else math.nan
    if reached:
        stop = first + at_wall[0]
    tc, xc = t[first:stop], x[first:stop]
    known = dict(front_reached_boundary=reached, t_boundary=t_boundary)
    if tc.size < 8:
        return WaveSpeedFit.unavailable("the front reached the upslope boundary before a steady part could be "
                                        "measured", climb=float(x[first] - np.nanmin(x)), **known)
    climb = float(xc[0] - xc.min())
    known["climb"] = climb
    if climb < min_climb:
        return WaveSpeedFit.unavailable(
            f"the failure front did not climb upslope (it moved {climb * 1e3:.3g} mm up, less than "
            f"{min_climb * 1e3:.3g} mm)", **known)
    duration = tc[-1] - tc[0]
    # arrested: no new upslope-most position during the last quarter (or more) of the track
    lowest = np.minimum.accumulate(xc)
    advances = np.flatnonzero(np.diff(lowest) < 0)
    t_last_advance = float(tc[advances[-1] + 1]) if advances.size else float(tc[0])
    if not reached and tc[-1] - t_last_advance >= 0.25 * duration:
        return WaveSpeedFit.unavailable(
            f"the failure front climbed {climb * 1e3:.3g} mm and stopped at x = {lowest[-1] * 1e3:.4g} mm "
            f"(t = {t_last_advance:.3g} s)", arrested=True, **known)
    best = None
    for frac in np.linspace(earliest_start, latest_start, 23):
        s = int(np.searchsorted(tc, tc[0] + frac * duration))
        tw, xw = tc[s:], xc[s:]
        if tw.size < 8 or xw[0] - xw.min() < 3 * min_climb:
            break
        slope = _slope(tw, xw)
        quarters = np.array_split(np.arange(tw.size), 4)
        qs = np.array([_slope(tw[q], xw[q]) for q in quarters])
        spread = float(np.max(np.abs(qs - slope)) / abs(slope)) if slope < 0 else math.inf
        if best is None or spread < best[0]:
            best = (spread, s, slope, qs)
        if spread <= steady_tolerance:
            break
    if best is None or best[0] > steady_tolerance:
        detail = f" (best window: quarter speeds within {100 * best[0]:.0f} %)" if best and math.isfinite(best[0]) else ""
        return WaveSpeedFit.unavailable(
            f"the front climbs {climb * 1e3:.3g} mm but never at a steady speed{detail}", **known)
    spread, s, slope, qs = best
    tw, xw = tc[s:], xc[s:]
    x0 = float(xw.mean() - slope * tw.mean())
    resid = xw - (x0 + slope * tw)
    half = tw.size // 2
    return WaveSpeedFit(
        speed=float(-slope), x0=x0, t_start=float(tw[0]), t_end=float(tw[-1]),
        residual_rms=float(np.sqrt(np.mean(resid**2))), samples=int(tw.size),
        speed_first_half=float(-_slope(tw[:half], xw[:half])), speed_second_half=float(-_slope(tw[half:], xw[half:])),
        **known,
    )


@dataclass(frozen=True)
class DownstreamState:
    """The uniform flow behind the wave: thickness h∞ (m), velocity ū∞ (m/s), surface velocity u_s (m/s)."""

    h_inf: float
    u_inf: float
    u_surface: float
    h_spread: float
    """Relative (max − min)/median of h over the uniform region."""
    x_from: float
    x_to: float
    """The uniform region (m) the values are taken from."""
    reason: str = ""
    """Why there is no value; empty when one was measured."""

    @classmethod
    def unavailable(cls, reason: str = "no downstream flow", x_from: float = math.nan,
                    x_to: float = math.nan) -> "DownstreamState":
        """No measurable uniform downstream flow (NaN state) and the reason."""
        nan = math.nan
        return cls(nan, nan, nan, nan, x_from, x_to, reason)

    @property
    def found(self) -> bool:
        return math.isfinite(self.h_inf)


def _longest_uniform_run(h: np.ndarray, u: np.ndarray, tol: float) -> tuple[int, int]:
    """[i, j) of the longest run where (max − min) of h and of ū are within ``tol`` of their medians.

    Two pointers with monotone deques of the running max and min (O(n)); the median is
    approximated by the mid-range, which for a run this uniform differs from it by < tol/2.
    """
    best = (0, 0)
    queues = [(deque(), deque()) for _ in range(2)]  # (max, min) index queues for h and u
    series = (h, u)
    i = 0
    for j in range(h.size):
        for (qmax, qmin), s in zip(queues, series):
            while qmax and s[qmax[-1]] <= s[j]:
                qmax.pop()
            qmax.append(j)
            while qmin and s[qmin[-1]] >= s[j]:
                qmin.pop()
            qmin.append(j)

        def ok() -> bool:
            for (qmax, qmin), s in zip(queues, series):
                hi, lo = s[qmax[0]], s[qmin[0]]
                mid = 0.5 * (hi + lo)
                if not (mid > 0 and hi - lo <= tol * mid):
                    return False
            return True

        while i <= j and not ok():
            i += 1
            for qmax, qmin in queues:
                if qmax[0] < i:
                    qmax.popleft()
                if qmin and qmin[0] < i:
                    qmin.popleft()
        if j + 1 - i > best[1] - best[0]:
            best = (i, j + 1)
    return best


def downstream_state(
    x, h, u, *, x_front: float, lam: float = DEFAULT_LAMBDA, dry_thickness: float = 1e-9,
    tolerance: float = UNIFORM_TOLERANCE, min_length: float = 2e-3, min_cells: int = 10,
) -> DownstreamState:
    """h∞ and ū∞: medians over the longest uniform region of the flow downslope of the front.

    The flow is the contiguous stretch of moving, wet cells that starts at the failure front
    ``x_front`` and runs to the downslope front (where the flow thins out or leaves the chute).
    In it, the longest run of cells whose h and ū each stay within ``tolerance`` (relative) is the
    uniform region; it must span ``min_length`` (m) and ``min_cells`` cells, or there is none.
    Wherever the perturbation was, this finds the plateau between the retrogressive wave and the
    front of the released flow.
    """
    x, h, u = (np.asarray(a, dtype=float) for a in (x, h, u))
    if not math.isfinite(x_front):
        return DownstreamState.unavailable("no failure front: nothing flows")
    start = int(np.searchsorted(x, x_front))
    flowing = (h > dry_thickness) & (u > 0)
    end = start
    while end < x.size and flowing[end]:
        end += 1
    if end - start < min_cells:
        return DownstreamState.unavailable("no flowing region downslope of the failure front",
                                           float(x[min(start, x.size - 1)]), float(x[min(end, x.size - 1)]))
    i, j = _longest_uniform_run(h[start:end], u[start:end], tolerance)
    i, j = start + i, start + j
    x_from, x_to = float(x[i]), float(x[j - 1])
    if j - i < min_cells or x_to - x_from < min_length:
        return DownstreamState.unavailable(
            f"no uniform region downslope of the front: the longest stretch with h and u within "
            f"{100 * tolerance:g} % spans {1e3 * (x_to - x_from):.3g} mm ({j - i} cells), less than "
            f"{1e3 * min_length:g} mm", x_from, x_to)
    hs, us = h[i:j], u[i:j]
    h_inf, u_inf = float(np.median(hs)), float(np.median(us))
    return DownstreamState(h_inf, u_inf, float(surface_velocity(u_inf, lam)), float(np.ptp(hs) / h_inf),
                           x_from, x_to)
