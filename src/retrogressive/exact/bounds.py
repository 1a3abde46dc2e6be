r"""Existence bounds of the retrogressive travelling wave, §5.2–§5.3 of Russell et al. (2019).

For a slope angle ζ a wave exists for static layers :math:`h_0 \in [h_0^{min}(\zeta), h_0^{max}(\zeta))`,

* (5.18) :math:`h_0^{max} = h_{start}(\zeta)` — a thicker layer fails spontaneously (+∞ for ζ ≤ ζ3);
* (5.19) :math:`h_0^{min} = h_*/(1-\beta_*) = \beta_*/((1-\beta_*)\beta)\,h_{stop}(\zeta)` — below it
  the far field would be thinner than the thinnest steady uniform flow h*.

For ζ2 < ζ < ζ4 no steady uniform flow exists at all (h_stop and h* vanish at ζ2): the wave still
exists, the flow behind it thins indefinitely (§5.2), and h0_min = 0.  Below ζ1 h_stop is infinite
and no static layer can fail as a wave, so every function here accepts angles in the open range
(ζ1, ζ4) and raises :class:`~retrogressive.errors.DomainError` naming that range otherwise.

Rearranged for a given layer thickness h0 the bounds give the range of angles (5.20)–(5.21), and
at the two boundaries the wave speed takes its extreme values (5.24)–(5.25).

All functions take SI values (angles in radians, thicknesses in metres), are vectorised over
numpy arrays and return a float for scalar input.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DomainError, NoWaveAtAngle
from ..friction.hysteretic import HystereticFriction

__all__ = [
    "h0_max", "h0_min", "angle_max", "angle_min", "max_wave_speed", "min_wave_speed",
    "check_wave_angle", "check_layer_thickness", "steady_flow_min_thickness",
]


def _like_input(value: np.ndarray, template: ArrayLike) -> np.ndarray | float:
    """Return a float for scalar input and an array otherwise."""
    return float(value) if np.ndim(template) == 0 else value


def _first(arr: np.ndarray, mask: np.ndarray) -> float:
    return float(arr[mask].flat[0]) if arr.ndim else float(arr)


def require_wave_law(law: object) -> None:
    """Raise ArgumentTypeError unless ``law`` is a :class:`HystereticFriction`: only it has retrogressive waves."""
    if not isinstance(law, HystereticFriction):
        from ..errors import ArgumentTypeError

        raise ArgumentTypeError(
            f"friction law {type(law).__name__} has no retrogressive travelling wave; only the hysteretic law "
            f"(HystereticFriction, e.g. retrogressive.friction.glass_ballotini_2019()) has one (sections 3 and 5)"
        )


def check_wave_angle(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray:
    """Return ``zeta`` (rad) as a float array if every entry lies in (ζ1, ζ4), else raise DomainError.

    (ζ1, ζ4) is the range of slope angles on which a retrogressive wave can exist (§5.2).
    """
    require_wave_law(law)
    arr = np.asarray(zeta, dtype=float)
    bad = ~np.isfinite(arr) | (arr <= law.zeta1) | (arr >= law.zeta4)
    if np.any(bad):
        value = _first(arr, bad)
        shown = f"{math.degrees(value):.12g} deg" if math.isfinite(value) else repr(value)  # 89.999999, not 90
        error = NoWaveAtAngle if np.all(np.isfinite(arr)) else DomainError
        raise error(
            f"slope angle {shown} lies outside (zeta1, zeta4) = ({math.degrees(law.zeta1):.6g}, "
            f"{math.degrees(law.zeta4):.6g}) deg, the range of angles in which a retrogressive wave can exist"
        )
    return arr


def check_layer_thickness(h0: ArrayLike, name: str = "h0") -> np.ndarray:
    """Return ``h0`` (m) as a float array if every entry is finite and > 0, else raise DomainError."""
    arr = np.asarray(h0, dtype=float)
    bad = ~np.isfinite(arr) | (arr <= 0)
    if np.any(bad):
        value = _first(arr, bad)
        raise DomainError(f"{name} = {value!r} m is not a valid layer thickness; it must be finite and > 0")
    return arr


def steady_flow_min_thickness(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray:
    """h*(ζ) (3.12) for ζ < ζ2, continued by 0 on [ζ2, ζ4) where no steady uniform flow exists."""
    zeta = np.asarray(zeta, dtype=float)
    below = zeta < law.zeta2
    h_stop = law.h_stop(np.clip(zeta, law.zeta1, law.zeta2))
    return np.where(below, (law.beta_star / law.beta) * h_stop, 0.0)


def h0_max(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray | float:
    """Upper bound (5.18) on the static layer thickness, h0_max(ζ) = h_start(ζ) (m); +∞ for ζ ≤ ζ3.

    The bound is exclusive: a layer of thickness h_start fails spontaneously.
    """
    arr = check_wave_angle(law, zeta)
    return _like_input(np.asarray(law.h_start(arr), dtype=float), zeta)


def h0_min(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray | float:
    """Lower bound (5.19) on the static layer thickness (m), inclusive.

    h0_min(ζ) = h*(ζ)/(1 − β*) = β*/((1 − β*)β) h_stop(ζ) for ζ1 < ζ < ζ2.  For ζ2 ≤ ζ < ζ4 there is
    no steady far field to bound the wave from below (§5.2) and h0_min = 0.
    """
    arr = check_wave_angle(law, zeta)
    return _like_input(steady_flow_min_thickness(law, arr) / (1.0 - law.beta_star), zeta)


def angle_max(law: HystereticFriction, h0: ArrayLike) -> np.ndarray | float:
    """Largest slope angle (5.20) at which a layer h0 forms a retrogressive wave, ζ_start(h0) (rad).

    The bound is exclusive: at ζ_start(h0) the layer fails spontaneously.
    """
    arr = check_layer_thickness(h0)
    return _like_input(np.asarray(law.zeta_start(arr), dtype=float), h0)


def angle_min(law: HystereticFriction, h0: ArrayLike) -> np.ndarray | float:
    """Smallest slope angle (5.21) at which a layer h0 forms a retrogressive wave (rad), inclusive:

    ζ_min = ζ_stop((1 − β*)β/β* · h0), the inverse of (5.19).
    """
    arr = check_layer_thickness(h0)
    deposit = (1.0 - law.beta_star) * law.beta / law.beta_star * arr
    return _like_input(np.asarray(law.zeta_stop(deposit), dtype=float), h0)


def max_wave_speed(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray | float:
    """Fastest wave (5.24), |u_w|_max = √(g h_start cos ζ) (m/s), reached as h0 → h0_max; +∞ for ζ ≤ ζ3."""
    arr = check_wave_angle(law, zeta)
    return _like_input(np.sqrt(law.g * np.asarray(law.h_start(arr)) * np.cos(arr)), zeta)


def min_wave_speed(law: HystereticFriction, zeta: ArrayLike) -> np.ndarray | float:
    """Slowest wave (5.25), |u_w|_min = (1 − β*)√(g h* cos ζ) (m/s), at h0 = h0_min (the onset speed).

    It is 0 for ζ ≥ ζ2, where h* = 0.
    """
    arr = check_wave_angle(law, zeta)
    h_star = steady_flow_min_thickness(law, arr)
    return _like_input((1.0 - law.beta_star) * np.sqrt(law.g * h_star * np.cos(arr)), zeta)
