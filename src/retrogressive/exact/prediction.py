"""The outcome that the exact theory of §5 predicts for a (ζ, h0) point, in the vocabulary of
:mod:`retrogressive.analysis.outcome`, with the exact wave beside it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import RetrogressiveError
from . import bounds
from .travelling_wave import solve_wave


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
    if not hasattr(law, "h_start"):
        if hasattr(law, "mu_start"):  # a law of one's own (mu and mu_start): the same theory by root finding
            return _predict_by_root_finding(law, zeta, h0, free_edge=free_edge)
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
    try:
        return _against_bounds(h0, lo, hi, free_edge=free_edge, solve=lambda: solve_wave(law, zeta, h0),
                               start_rule="(5.18)", rest_rule=" (3.8)", method="")
    except RetrogressiveError as exc:
        return ExactPrediction(None, str(exc), nan, lo, hi, nan, nan)


def _against_bounds(h0: float, lo: float, hi: float, *, free_edge: bool, solve, start_rule: str, rest_rule: str,
                    method: str) -> ExactPrediction:
    """The outcome of a layer h0 against the bounds h0_min = ``lo``, h_start = ``hi`` (5.18)–(5.19), with the wave
    that ``solve()`` gives between them; ``start_rule``, ``rest_rule`` and ``method`` are the words for how the
    bounds and the wave were found (the closed forms, or root finding on a law's own μ)."""
    nan = math.nan
    if h0 >= hi:
        return ExactPrediction("spontaneous", f"h0 >= h_start = {1e3 * hi:.4g} mm {start_rule}", nan, lo, hi, nan, nan)
    if not free_edge:
        return ExactPrediction("static", f"nothing perturbs the layer, and below h_start it stays at rest{rest_rule}",
                               nan, lo, hi, nan, nan)
    if not h0 >= lo:
        return ExactPrediction("downslope", f"h0 < h0_min = {1e3 * lo:.4g} mm (5.19): no retrogressive wave",
                               nan, lo, hi, nan, nan)
    sol = solve()
    return ExactPrediction("retrogressive", f"h0_min <= h0 < h_start: exact |u_w| = {100 * sol.wave_speed:.4g} cm/s"
                           f"{method}", sol.wave_speed, lo, hi, sol.h_inf if sol.has_far_field else nan,
                           sol.u_inf if sol.has_far_field else nan)


def _predict_by_root_finding(law, zeta: float, h0: float, *, free_edge: bool) -> ExactPrediction:
    """:func:`predict_outcome` for a law of one's own: the bounds (5.18)–(5.19) and the wave (5.14)–(5.17) from its
    own μ by root finding (:mod:`.general_wave`, as ``wave`` and ``bounds`` use for such a law), with the preset's
    vocabulary where no wave exists: ``spontaneous`` where no layer holds, ``static`` where every sampled flow
    is braked.  A law that fails on the thicknesses searched gives no prediction (the run it follows stands)."""
    from .general_wave import existence_bounds_any, solve_wave_any, start_thickness_any

    nan = math.nan
    tan_zeta = math.tan(zeta)
    try:
        h_start = start_thickness_any(law, tan_zeta)
        if not h_start > 0:
            return ExactPrediction("spontaneous", "mu_start(0) <= tan zeta: no layer is static", nan, nan, 0.0, nan, nan)
        try:
            found = existence_bounds_any(law, zeta, h_start=h_start)
        except RetrogressiveError as exc:  # no critical point below h_start at this angle: no retrogressive wave
            reason = " ".join(str(exc).split())
            if h0 >= h_start:
                return ExactPrediction("spontaneous", f"h0 >= h_start = {1e3 * h_start:.4g} mm; {reason}",
                                       nan, nan, h_start, nan, nan)
            if not free_edge or _every_flow_stops(law, tan_zeta):
                why = ("nothing perturbs the layer" if not free_edge else
                       "mu(h, Fr) > tan zeta on h in [10 um, 10 cm], Fr in [0, 5]: every flow stops")
                return ExactPrediction("static", f"{why}; {reason}", nan, nan, h_start, nan, nan)
            return ExactPrediction(None, reason, nan, nan, h_start, nan, nan)
        return _against_bounds(h0, found[0], found[1], free_edge=free_edge,
                               solve=lambda: solve_wave_any(law, zeta, h0, bounds=found),
                               start_rule="(mu_start(h_start) = tan zeta)", rest_rule="",
                               method=" (root finding on the law's own mu)")
    except RetrogressiveError as exc:
        return ExactPrediction(None, " ".join(str(exc).split()), nan, nan, nan, nan, nan)
    except Exception as exc:  # the user's law failed on a thickness it was not made for: no prediction, not an error
        return ExactPrediction(None, f"no exact prediction: the friction law raised {type(exc).__name__}: {exc} "
                               f"while the bounds were searched (h from 1 nm to 100 m)", nan, nan, nan, nan, nan)


def _every_flow_stops(law, tan_zeta: float) -> bool:
    """Whether μ(h, Fr) > tan ζ on a grid of h in [10 µm, 10 cm] and Fr in [0, 5] (the range the material loader
    checks, :data:`~retrogressive.ranges.LAW_SAMPLE_THICKNESS`), as below ζ1 for the preset: there no flow is driven,
    so a perturbed layer comes back to rest."""
    import numpy as np

    from ..ranges import LAW_SAMPLE_FROUDE, LAW_SAMPLE_THICKNESS

    h, fr = np.meshgrid(np.logspace(*np.log10(LAW_SAMPLE_THICKNESS), 41), np.linspace(*LAW_SAMPLE_FROUDE, 51))
    with np.errstate(all="ignore"):
        mu = np.asarray(law.mu(h.ravel(), fr.ravel()), dtype=float)
    return bool(np.all(np.isfinite(mu)) and np.all(mu > tan_zeta))
