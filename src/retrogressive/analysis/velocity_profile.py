"""The exponential velocity profile (4.1) and the surface-to-mean ratio (4.2), after Wiederseiner et al. (2011)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DomainError

DEFAULT_LAMBDA = 2.45
"""λ calibrated in §4 from u_s = 8.5 cm/s and ū = 3.2 cm/s."""


MAX_SPEED_RATIO = 500.0
"""Largest λ of (4.1), and largest u_s/ū inverted by :func:`lambda_from_ratio` (λ ≈ u_s/ū there; e^λ overflows near 700)."""


def surface_to_mean_ratio(lam: float = DEFAULT_LAMBDA) -> float:
    """u_s / ū = λ e^λ / (e^λ − 1) (4.2); tends to 1 as λ → 0 (plug flow)."""
    if not (math.isfinite(lam) and 0 <= lam <= MAX_SPEED_RATIO):
        raise DomainError(f"lambda = {lam!r} lies outside [0, {MAX_SPEED_RATIO:g}] (the velocity profile's exponent "
                          f"of (4.1); the paper's is 2.45)")
    if lam < 1e-8:
        return 1.0 + lam / 2.0
    return lam * math.exp(lam) / math.expm1(lam)


def velocity_at_depth(u_mean: ArrayLike, z_over_h: ArrayLike, lam: float = DEFAULT_LAMBDA) -> np.ndarray:
    """u(z) = λ ū e^{λ z/h} / (e^λ − 1) (4.1) at relative height z/h ∈ [0, 1] above the bed."""
    s = np.asarray(z_over_h, dtype=float)
    if np.any((s < 0) | (s > 1)):
        raise DomainError("relative height z/h must lie in [0, 1]")
    if lam < 1e-8:
        return np.asarray(u_mean, dtype=float) * np.ones_like(s)
    return lam * np.asarray(u_mean, dtype=float) * np.exp(lam * s) / math.expm1(lam)


def surface_velocity(u_mean: ArrayLike, lam: float = DEFAULT_LAMBDA) -> np.ndarray:
    """Surface velocity u_s = ū λ e^λ/(e^λ − 1) (4.2)."""
    return np.asarray(u_mean, dtype=float) * surface_to_mean_ratio(lam)


def lambda_from_ratio(ratio: float) -> float:
    """Invert (4.2): λ from a measured u_s/ū ≥ 1 (the paper's 2.7 gives λ ≈ 2.45; a plug flow, u_s = ū, gives
    λ = 0, the limit (4.2) tends to and the λ that :func:`surface_to_mean_ratio` accepts)."""
    if not (math.isfinite(ratio) and ratio >= 1.0):
        raise DomainError(f"u_s/u_mean = {ratio!r} lies outside [1, {MAX_SPEED_RATIO:g}]: the profile (4.1) never has "
                          f"a surface slower than its mean (1 is a plug flow, lambda = 0)")
    if ratio > MAX_SPEED_RATIO:
        raise DomainError(f"u_s/u_mean = {ratio:.6g} lies outside [1, {MAX_SPEED_RATIO:g}]: no granular flow has a "
                          f"surface that much faster than its mean (lambda would exceed {MAX_SPEED_RATIO:g})")
    if ratio <= surface_to_mean_ratio(1e-8):  # an almost plug flow: the inverse of the series 1 + λ/2 used below 1e-8
        return 2.0 * (ratio - 1.0)  # (u_s/ū = 1 + 1e-11 failed with "f(a) and f(b) must have different signs")
    hi = 2.0 * ratio + 2.0  # ratio(λ) < λ + 1, so the root lies below
    from scipy.optimize import brentq  # here, not at import: scipy.optimize costs ~0.5 s of start-up

    return brentq(lambda lam: surface_to_mean_ratio(lam) - ratio, 1e-8, hi, xtol=1e-14, rtol=1e-14)
