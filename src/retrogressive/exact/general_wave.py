r"""The retrogressive travelling wave for ANY friction law, by root finding (§5.1, (5.5)–(5.17)).

The closed forms of :mod:`.travelling_wave` ((5.10), (5.16)) hold for the power-κ interpolation
(3.7) only.  The derivation before them does not need it:

* the critical point of (5.8) lies where S(h_c, Fr_c) = tan ζ − μ(h_c, Fr_c) = 0 in the
  intermediate (velocity-weakening) regime — the first Froude number, going up from rest, at
  which S turns from negative to non-negative.  It is found by a scan and Brent's method on the
  law's own ``mu``;
* (5.11) ū_c = Fr_c √(g h_c cos ζ), (5.14) u_w = ū_c − √(g h_c cos ζ), (5.15) h0 = h_c/(1 − Fr_c),
  and (5.15) is inverted for h_c by Brent's method, as for the preset;
* far downstream the flow is steady and uniform: S(h∞, Fr∞) = 0 in the dynamic regime (the root
  where S turns negative again above Fr_c), with the mass flux (5.17) h∞(ū∞ − u_w) = h_c(ū_c − u_w).

The existence bounds follow the same way: h0_max = h_start(ζ), the root of μ_start(h) = tan ζ
(5.18); h0_min = h*/(1 − Fr_c(h*)) with h* the thinnest layer that has a critical point (5.19).

A law that has a ``beta_star`` attribute (every HystereticFriction) has its intermediate regime on
(0, β*) and its dynamic regime on [β*, ∞), which bounds each search; for the built-in law the
results agree with the closed forms to about 1e-13 (tests/test_material.py).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..errors import ExistenceError, NoWaveAtAngle

_EPS = 2.220446049250313e-16
_RTOL = 4 * _EPS
_FR_LOW = np.concatenate([np.logspace(-300, -4, 150), np.linspace(1e-4, 1.0, 400)[1:]])
"""Froude numbers scanned for the critical point when the law gives no β* (Fr_c < 1 by (5.15))."""


def _beta_star(law) -> float | None:
    value = getattr(law, "beta_star", None)
    return float(value) if isinstance(value, (int, float)) and 0 < value < 1 else None


def _net(law, tan_zeta: float, h, Fr) -> np.ndarray:
    """S = tan ζ − μ(h, Fr) (3.5), vectorised over Fr."""
    return tan_zeta - np.asarray(law.mu(h, Fr), dtype=float)


def _scalar_net(law, tan_zeta: float, h: float, Fr: float) -> float:
    return float(_net(law, tan_zeta, np.array([h]), np.array([Fr]))[0])


def critical_froude_any(law, tan_zeta: float, h: float) -> float:
    """Fr_c(h): the smallest Fr > 0 with S(h, Fr) = 0 in the intermediate regime; NaN if there is none.

    0 when the layer cannot be held at rest (tan ζ ≥ μ_start(h), h ≥ h_start).
    """
    s_rest = tan_zeta - float(np.asarray(law.mu_start(np.array([h])), dtype=float)[0])
    if s_rest >= 0.0:
        return 0.0
    beta_star = _beta_star(law)
    if beta_star is not None:
        s_edge = _scalar_net(law, tan_zeta, h, beta_star)
        if s_edge < 0.0:
            return math.nan
        if _scalar_net(law, tan_zeta, h, np.nextafter(beta_star, 0.0)) >= 0.0 or s_edge == 0.0:
            # S >= 0 just below beta*: find the first sign change on a scan of (0, beta*).
            grid = _FR_LOW[_FR_LOW < beta_star]
            grid = np.append(grid, beta_star)
        else:
            grid = np.array([beta_star])
    else:
        grid = _FR_LOW
    s = _net(law, tan_zeta, np.full(grid.shape, h), grid)
    up = np.flatnonzero(s >= 0.0)
    if up.size == 0:
        return math.nan
    i = int(up[0])
    hi = float(grid[i])
    lo = float(grid[i - 1]) if i > 0 else 0.0
    if s[i] == 0.0:
        return hi
    f = (lambda fr: _scalar_net(law, tan_zeta, h, fr)) if lo > 0 else (
        lambda fr: _scalar_net(law, tan_zeta, h, fr) if fr > 0 else s_rest)
    return float(brentq(f, lo, hi, xtol=1e-300, rtol=_RTOL))


def dynamic_froude_any(law, tan_zeta: float, h: float, above: float) -> float:
    """Fr of the steady uniform flow of thickness h: the root of S(h, Fr) = 0 above ``above`` where S turns negative.

    The search starts at β* (or, for a law without one, at the critical Froude number of h, above
    which S > 0) and looks for the first Fr where S turns negative again.  NaN if S stays
    non-negative (no steady uniform flow: the flow accelerates, ζ ≥ ζ2 for the preset).
    """
    beta_star = _beta_star(law)
    if beta_star is None:
        fr_c = critical_froude_any(law, tan_zeta, h)
        if not math.isfinite(fr_c):
            return math.nan
        start = max(above, fr_c, 1e-300)
    else:
        start = max(above, beta_star)
    grid = start * np.logspace(0.0, 8.0, 400)
    s = _net(law, tan_zeta, np.full(grid.shape, h), grid)
    positive = np.flatnonzero(s > 0.0)
    if beta_star is not None and s[0] >= 0.0:
        first = 0
    elif positive.size:
        first = int(positive[0])
    else:
        return float(grid[0]) if s[0] == 0.0 else math.nan
    down = np.flatnonzero(s[first:] < 0.0)
    if down.size == 0:
        return math.nan
    i = first + int(down[0])
    if i == 0:
        return float(grid[0])
    return float(brentq(lambda fr: _scalar_net(law, tan_zeta, h, fr), float(grid[i - 1]), float(grid[i]),
                        xtol=1e-300, rtol=_RTOL))


def start_thickness_any(law, tan_zeta: float) -> float:
    """h_start(ζ): the thickness at which μ_start(h) = tan ζ (3.11), +∞ if every layer holds, 0 if none does."""
    mu_start = lambda h: float(np.asarray(law.mu_start(np.array([h])), dtype=float)[0])  # noqa: E731
    if mu_start(0.0) <= tan_zeta:
        return 0.0
    hs = np.logspace(-9, 2, 221)
    vals = np.asarray(law.mu_start(hs), dtype=float) - tan_zeta
    below = np.flatnonzero(vals <= 0.0)
    if below.size == 0:
        return math.inf
    i = int(below[0])
    lo = float(hs[i - 1]) if i > 0 else 0.0
    return float(brentq(lambda h: mu_start(h) - tan_zeta, lo, float(hs[i]), xtol=1e-300, rtol=_RTOL))


def _has_critical_point(law, tan_zeta: float, h: float) -> bool:
    return math.isfinite(critical_froude_any(law, tan_zeta, h))


def min_critical_thickness_any(law, tan_zeta: float, h_start: float) -> float:
    """h*: the thinnest layer with a critical point (S = 0 reached in the intermediate regime); 0 if all have one."""
    beta_star = _beta_star(law)
    top = h_start if math.isfinite(h_start) else 10.0
    if beta_star is not None:
        edge = lambda h: _scalar_net(law, tan_zeta, h, beta_star)  # noqa: E731  S(h, β*), rising with h
        if edge(1e-300) >= 0.0:
            return 0.0
        if edge(top) < 0.0:
            return math.nan
        return float(brentq(edge, 1e-300, top, xtol=1e-300, rtol=_RTOL))
    if _has_critical_point(law, tan_zeta, 1e-12):
        return 0.0
    lo, hi = 1e-12, top
    if not _has_critical_point(law, tan_zeta, hi * (1 - 1e-12)):
        return math.nan
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if _has_critical_point(law, tan_zeta, mid):
            hi = mid
        else:
            lo = mid
        if hi - lo <= _RTOL * hi:
            break
    return hi


def existence_bounds_any(law, zeta: float, *, h_start: float | None = None) -> tuple[float, float, float]:
    """(h0_min, h0_max, h*) at slope ζ (rad) for any law, (5.18)–(5.19) by root finding; ``h_start``: the value of
    :func:`start_thickness_any` where the caller has it already."""
    tan_zeta = math.tan(zeta)
    if h_start is None:
        h_start = start_thickness_any(law, tan_zeta)
    if not h_start > 0:
        limit = math.degrees(math.atan(float(np.asarray(law.mu_start(np.array([0.0])), dtype=float)[0])))
        raise NoWaveAtAngle(f"slope angle {math.degrees(zeta):.6g} deg: no static layer of friction law "
                          f"{getattr(law, 'name', '?')!r} holds there (mu_start(0) <= tan zeta), so no wave can exist; "
                          f"a layer holds only below atan(mu_start(0)) = {limit:.6g} deg")
    h_star = min_critical_thickness_any(law, tan_zeta, h_start)
    if not math.isfinite(h_star):
        raise NoWaveAtAngle(f"slope angle {math.degrees(zeta):.6g} deg: friction law {getattr(law, 'name', '?')!r} "
                          f"has no point S = 0 in its intermediate regime below h_start, so no retrogressive wave exists")
    if h_star == 0.0:
        return 0.0, h_start, 0.0
    fr_edge = _beta_star(law)
    if fr_edge is None:
        fr_edge = critical_froude_any(law, tan_zeta, h_star)
    return h_star / (1.0 - fr_edge), h_start, h_star


def solve_wave_any(law, zeta: float, h0: float, *, bounds: tuple[float, float, float] | None = None):
    """The travelling wave (:class:`~.travelling_wave.WaveSolution`) for any law, by root finding; ``bounds``: the
    value of :func:`existence_bounds_any` where the caller has it already."""
    from .travelling_wave import WaveSolution, _existence_message

    tan_zeta, cos_zeta = math.tan(zeta), math.cos(zeta)
    g = float(getattr(law, "g", 9.81))
    lower, upper, h_star = existence_bounds_any(law, zeta) if bounds is None else bounds
    if not (lower <= h0 < upper):
        raise ExistenceError(_existence_message(h0, zeta, lower, upper), h0_min=lower, h0_max=upper)

    def residual(x: float) -> float:  # (5.15): x − (1 − Fr_c(x h0)), x = h_c/h0
        fr = critical_froude_any(law, tan_zeta, x * h0)
        return x - 1.0 + (fr if math.isfinite(fr) else 1.0)

    x_lo, x_hi = max(h_star / h0, 1e-300), min(1.0, upper / h0)
    if residual(x_lo) >= 0.0:
        x = x_lo
    elif residual(x_hi) <= 0.0:
        x = x_hi
    else:
        x = brentq(residual, x_lo, x_hi, xtol=1e-17, rtol=_RTOL)
    h_c = x * h0
    Fr_c = critical_froude_any(law, tan_zeta, h_c)
    c_c = math.sqrt(g * h_c * cos_zeta)
    u_c = Fr_c * c_c                                   # (5.11)
    u_w = u_c - c_c                                    # (5.14)

    flux = h_c * (u_c - u_w)                           # (5.17) at the critical point
    has_far_field = math.isfinite(dynamic_froude_any(law, tan_zeta, h_c, Fr_c))
    if has_far_field:
        def far(h: float) -> float:
            fr = dynamic_froude_any(law, tan_zeta, h, 0.0)
            return h * (fr * math.sqrt(g * h * cos_zeta) - u_w) - flux

        lo = max(h_star, 1e-300)
        if far(h_c) <= 0.0:
            h_inf = h_c
        elif far(lo) >= 0.0:
            h_inf = lo
        else:
            h_inf = float(brentq(far, lo, h_c, xtol=1e-300, rtol=_RTOL))
        Fr_inf = dynamic_froude_any(law, tan_zeta, h_inf, 0.0)
        u_inf = Fr_inf * math.sqrt(g * h_inf * cos_zeta)
        note = "steady uniform flow far downstream, S = 0 in the dynamic regime with the flux (5.17) (root finding)"
    else:
        h_inf = u_inf = Fr_inf = math.nan
        note = "no steady uniform flow exists: downstream of the failure the flow accelerates and thins (section 5.2)"
    return WaveSolution(
        zeta=zeta, h0=h0, h_c=h_c, Fr_c=Fr_c, u_c=u_c, u_w=u_w, h_inf=h_inf, u_inf=u_inf, Fr_inf=Fr_inf,
        has_far_field=has_far_field, note=note + "; general critical-point solution of the friction law's own mu",
        h0_min=lower, h0_max=upper, law=law,
    )
