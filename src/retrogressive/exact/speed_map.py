r"""Retrogressive wave speed |u_w| over a grid of slope angles and layer thicknesses (figure 13).

At every grid point the critical thickness is found from (5.15), written x − 1 + Fr_c(x h0) = 0
with x = h_c/h0 on the bracket [h*/h0, min(1, h_start/h0)], and |u_w| = (1 − Fr_c)√(g h_c cos ζ)
(5.22).  Outside the existence bounds [h0_min, h0_max) (5.18)–(5.19), and for angles outside
(ζ1, ζ4), the speed is defined to be 0 (§5.3).

Two interchangeable backends solve the per-point root with the same safeguarded Illinois
(modified regula falsi) iteration:

* ``"numba"`` — a compiled scalar loop (:func:`_wave_speed_grid`, cached on disk);
* ``"numpy"`` — the same iteration vectorised over all grid points at once.

They agree to rounding; :func:`retrogressive.exact.solve_wave` (scipy's Brent) is the reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..errors import DomainError
from ..friction.hysteretic import HystereticFriction
from ..numba_cache import key_on_kernel_sources
from . import bounds
from .travelling_wave import critical_froude, law_parameters, require_decreasing_intermediate

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)

__all__ = ["wave_speed_map", "BACKENDS"]

BACKENDS = ("numba", "numpy")

# Iteration stops when the bracket on x = h_c/h0 is this many ulps wide.
_WIDTH_ULPS = 4.0 * 2.220446049250313e-16
_MAX_ITER = 200

_critical_froude_nb = njit(cache=True)(critical_froude)


# ---------------------------------------------------------------------------- numba backend
@njit(cache=True)
def _critical_root(x_lo, x_hi, h0, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa):
    """x = h_c/h0 solving x − 1 + Fr_c(x h0) = 0 on [x_lo, x_hi], by safeguarded Illinois.

    The residual is ≤ 0 at x_lo and ≥ 0 at x_hi.  An Illinois step replaces the endpoint on the
    side of the new point and halves the residual kept at the other end when that end survives
    twice; a bisection is taken whenever two steps have not halved the bracket.
    """
    a, b = x_lo, x_hi
    fa = a - 1.0 + _critical_froude_nb(a * h0, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa)
    if fa >= 0.0:
        return a
    fb = b - 1.0 + _critical_froude_nb(b * h0, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa)
    if fb <= 0.0:
        return b
    side = 0
    width_1, width_2 = math.inf, math.inf
    for _ in range(_MAX_ITER):
        width = b - a
        if width <= _WIDTH_ULPS * b:
            break
        if width > 0.5 * width_2:
            c = 0.5 * (a + b)
        else:
            c = b - fb * (b - a) / (fb - fa)
            if not (a < c < b):
                c = 0.5 * (a + b)
        width_2, width_1 = width_1, width
        fc = c - 1.0 + _critical_froude_nb(c * h0, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa)
        if fc == 0.0:
            return c
        if fc < 0.0:
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
    return 0.5 * (a + b)


@njit(cache=True)
def _wave_speed_point(zeta, h0, mu1, mu2, mu3, L, beta, beta_star, kappa, g, zeta1, zeta2, zeta3, zeta4):
    """|u_w| (5.22) at one (ζ, h0), or 0 outside (ζ1, ζ4) × [h0_min, h0_max)."""
    if not (zeta1 < zeta < zeta4):
        return 0.0
    tan_zeta = math.tan(zeta)
    spread = mu2 - mu1
    h_start = math.inf if zeta <= zeta3 else max(L * (spread / (tan_zeta - mu3) - 1.0), 0.0)   # (3.11)
    if zeta < zeta2:
        h_star = (beta_star / beta) * (L * (spread / (tan_zeta - mu1) - 1.0))                # (3.10), (3.12)
    else:
        h_star = 0.0
    if not (h_star / (1.0 - beta_star) <= h0 < h_start):                                       # (5.18)-(5.19)
        return 0.0
    x = _critical_root(h_star / h0, min(1.0, h_start / h0), h0, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa)
    h_c = x * h0
    fr_c = _critical_froude_nb(h_c, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa)
    return (1.0 - fr_c) * math.sqrt(g * h_c * math.cos(zeta))


@njit(cache=True)
def _wave_speed_grid(zeta_grid, h0_grid, mu1, mu2, mu3, L, beta, beta_star, kappa, g, zeta1, zeta2, zeta3, zeta4):
    out = np.zeros((h0_grid.size, zeta_grid.size))
    for i in range(h0_grid.size):
        for j in range(zeta_grid.size):
            out[i, j] = _wave_speed_point(zeta_grid[j], h0_grid[i], mu1, mu2, mu3, L, beta, beta_star, kappa,
                                          g, zeta1, zeta2, zeta3, zeta4)
    return out


# ---------------------------------------------------------------------------- numpy backend
def _critical_froude_array(h, tan_zeta, mu1, mu2, mu3, L, beta, beta_star, kappa):
    """Vectorised (5.10); identical arithmetic to :func:`critical_froude`."""
    spread = mu2 - mu1
    mu_start = mu3 + spread / (1.0 + h / L)
    mu_dyn_star = mu1 + spread / (1.0 + h * beta / (L * beta_star))
    ratio = (tan_zeta - mu_start) / (mu_dyn_star - mu_start)
    return beta_star * np.maximum(ratio, 0.0) ** (1.0 / kappa)


def _critical_root_array(x_lo, x_hi, h0, tan_zeta, params):
    """Vectorised twin of :func:`_critical_root`: every point runs the same iteration.

    Points leave the working set as they converge, so each iteration costs only the live ones.
    """
    def residual(x, idx):
        return x - 1.0 + _critical_froude_array(x * h0[idx], tan_zeta[idx], *params)

    everywhere = np.arange(x_lo.size)
    result = np.empty_like(x_lo)
    fa = residual(x_lo, everywhere)
    fb = residual(x_hi, everywhere)
    at_lo, at_hi = fa >= 0.0, (fa < 0.0) & (fb <= 0.0)
    result[at_lo], result[at_hi] = x_lo[at_lo], x_hi[at_hi]

    live = ~(at_lo | at_hi)
    n = int(live.sum())
    state = {"idx": everywhere[live], "a": x_lo[live], "b": x_hi[live], "fa": fa[live], "fb": fb[live],
             "side": np.zeros(n, dtype=np.int8), "width_1": np.full(n, np.inf), "width_2": np.full(n, np.inf)}

    def retire(mask, values):
        """Store ``values`` for the points in ``mask`` and drop them from the working set."""
        result[state["idx"][mask]] = values
        for key in state:
            state[key] = state[key][~mask]

    for _ in range(_MAX_ITER):
        a, b = state["a"], state["b"]
        done = b - a <= _WIDTH_ULPS * b
        if np.any(done):
            retire(done, 0.5 * (a[done] + b[done]))
        if state["idx"].size == 0:
            break
        a, b, fa, fb = state["a"], state["b"], state["fa"], state["fb"]
        width = b - a
        with np.errstate(invalid="ignore", divide="ignore"):
            secant = b - fb * (b - a) / (fb - fa)
        bisect = (width > 0.5 * state["width_2"]) | ~((a < secant) & (secant < b))
        c = np.where(bisect, 0.5 * (a + b), secant)
        state["width_2"], state["width_1"] = state["width_1"], width
        fc = residual(c, state["idx"])
        exact = fc == 0.0
        if np.any(exact):
            retire(exact, c[exact])
            c, fc = c[~exact], fc[~exact]
        a, b, fa, fb, side = state["a"], state["b"], state["fa"], state["fb"], state["side"]
        left = fc < 0.0
        fb = np.where(left & (side == -1), 0.5 * fb, fb)   # Illinois: b kept twice, halve f(b)
        fa = np.where(~left & (side == 1), 0.5 * fa, fa)   # a kept twice, halve f(a)
        state["a"], state["fa"] = np.where(left, c, a), np.where(left, fc, fa)
        state["b"], state["fb"] = np.where(left, b, c), np.where(left, fb, fc)
        state["side"] = np.where(left, -1, 1).astype(np.int8)
    else:
        retire(np.ones(state["idx"].size, dtype=bool), 0.5 * (state["a"] + state["b"]))
    return result


def _wave_speed_grid_numpy(law: HystereticFriction, zeta_grid: np.ndarray, h0_grid: np.ndarray) -> np.ndarray:
    out = np.zeros((h0_grid.size, zeta_grid.size))
    angle_ok = (zeta_grid > law.zeta1) & (zeta_grid < law.zeta4)
    if not np.any(angle_ok):
        return out
    zeta_ok = zeta_grid[angle_ok]
    h_star = bounds.steady_flow_min_thickness(law, zeta_ok)
    lower = bounds.h0_min(law, zeta_ok)
    upper = bounds.h0_max(law, zeta_ok)
    columns = np.flatnonzero(angle_ok)
    H0, J = np.meshgrid(h0_grid, np.arange(zeta_ok.size), indexing="ij")
    exists = (H0 >= lower[J]) & (H0 < upper[J])
    rows, cols = np.nonzero(exists)
    if rows.size == 0:
        return out
    h0 = h0_grid[rows]
    j = J[rows, cols]
    zeta = zeta_ok[j]
    tan_zeta = np.tan(zeta)
    params = law_parameters(law)
    x = _critical_root_array(h_star[j] / h0, np.minimum(1.0, upper[j] / h0), h0, tan_zeta, params)
    h_c = x * h0
    fr_c = _critical_froude_array(h_c, tan_zeta, *params)
    out[rows, columns[cols]] = (1.0 - fr_c) * np.sqrt(law.g * h_c * np.cos(zeta))
    return out


# ---------------------------------------------------------------------------- public API
def _require_map_memory(n_zeta: int, n_h0: int) -> None:
    """A map too large for this machine is a ResourceError naming its size, before any allocation (a
    1e5 x 1e5 map was a bare MemoryError: "Allocation failed")."""
    from ..errors import ResourceError
    from ..resources import available_memory, format_bytes

    needed = 3 * 8.0 * n_zeta * n_h0  # the map and the kernels' work arrays of the same size
    available = available_memory()
    if available is not None and needed > available:
        raise ResourceError(f"a wave-speed map of {n_zeta} angles x {n_h0} thicknesses needs about "
                            f"{format_bytes(needed)} of memory, but only {format_bytes(available)} is available; "
                            f"use fewer points")


def wave_speed_map(
    law: HystereticFriction, zeta_grid: ArrayLike, h0_grid: ArrayLike, *, backend: str = "numba",
) -> np.ndarray:
    """|u_w| (m/s) on the grid ``zeta_grid`` (rad) × ``h0_grid`` (m), for any κ and β*.

    Returns an array of shape ``(len(h0_grid), len(zeta_grid))`` — row i is the layer
    ``h0_grid[i]``, column j the angle ``zeta_grid[j]`` — ready for
    ``contour(zeta_grid, h0_grid, speeds)``.  Points outside the existence bounds (5.18)–(5.19) or
    outside (ζ1, ζ4) are 0, the paper's convention (§5.3).
    """
    if backend not in BACKENDS:
        raise DomainError(f"backend {backend!r} is not one of {', '.join(BACKENDS)}")
    zeta_grid = np.ascontiguousarray(zeta_grid, dtype=float).reshape(-1)
    h0_grid = np.ascontiguousarray(h0_grid, dtype=float).reshape(-1)
    bad_angle = ~np.isfinite(zeta_grid) | (zeta_grid <= 0) | (zeta_grid >= math.pi / 2)
    if np.any(bad_angle):
        value = float(zeta_grid[bad_angle][0])
        raise DomainError(f"slope angle {math.degrees(value) if np.isfinite(value) else value!r} deg in zeta_grid "
                          f"must lie in (0, 90) deg")
    _require_map_memory(zeta_grid.size, h0_grid.size)
    bounds.check_layer_thickness(h0_grid, "h0_grid entry")
    require_decreasing_intermediate(law)
    if backend == "numpy":
        return _wave_speed_grid_numpy(law, zeta_grid, h0_grid)
    return _wave_speed_grid(zeta_grid, h0_grid, *law_parameters(law), law.g,
                            law.zeta1, law.zeta2, law.zeta3, law.zeta4)
