r"""Thickness and velocity profile of the retrogressive travelling wave, §5.1 and figure 10.

Along the wave the Froude number is a function of the thickness alone (5.6),

.. math:: Fr(h) = \frac{|u_w|}{\sqrt{g h\cos\zeta}}\left(\frac{h_0}{h} - 1\right),

so the profile solves the autonomous ODE (5.8), dh/dξ = S(h)/(1 − (h_c/h)³), with
S(h) = tan ζ − μ(h, Fr(h)) (3.5).  :func:`wave_profile` starts one tiny step off the critical
point with the L'Hôpital slope (5.9), integrates upslope until h = h0 (the failure point, placed
at ξ = 0) and downslope until the far-field thickness h∞ is reached to a relative tolerance,
restarting at the friction transition Fr = β* where μ has a kink.  The velocity follows from the
constant flux (5.4), ū = u_w(1 − h0/h).  Upslope of the failure point the layer is static.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..errors import DomainError
from ..friction.hysteretic import HystereticFriction
from .travelling_wave import WaveSolution, law_parameters, solve_wave

__all__ = ["WaveProfile", "wave_profile"]

# Relative offset of the first integration point from h_c: small enough that the linear start
# (5.9) is exact to ~1e-12 in ξ, large enough that S(h)/(1 − (h_c/h)³) is free of cancellation.
_CRITICAL_OFFSET = 1e-6
# Far beyond any physical wave length; the integration stops on its events long before.
_SPAN_LIMIT = 1e3


@dataclass(frozen=True, eq=False)
class WaveProfile:
    """A travelling-wave profile on a sorted, strictly increasing ξ grid (m), failure point at ξ = 0.

    For ξ < 0 the layer is static (h = h0, ū = 0).  ``dh_dxi`` is the right-hand side of (5.8)
    evaluated on the profile.  :meth:`thickness` and :meth:`velocity` evaluate the integrator's
    dense output at any ξ ≤ ``xi_end``.
    """

    solution: WaveSolution
    xi: np.ndarray
    """Travelling-wave coordinate ξ = x − u_w t (m), increasing downslope."""
    h: np.ndarray
    """Thickness (m)."""
    u: np.ndarray
    """Depth-averaged velocity (5.4) (m/s)."""
    Fr: np.ndarray
    """Froude number (5.6)."""
    dh_dxi: np.ndarray
    """Thickness gradient (5.8); 0 in the static layer."""
    xi_critical: float
    """ξ of the critical point h = h_c."""
    xi_beta_star: float
    """ξ of the friction transition Fr = β* (NaN if the profile stops before it)."""
    h_beta_star: float
    """Thickness at Fr = β* on the trajectory (5.6)."""
    xi_end: float
    """Last ξ of the profile."""
    _dense: "_DenseThickness" = field(repr=False)

    def thickness(self, xi: ArrayLike) -> np.ndarray:
        """h at any ξ in (−∞, ξ_end], from the integrator's dense output (NaN beyond ξ_end)."""
        return self._dense(xi)

    def velocity(self, xi: ArrayLike) -> np.ndarray:
        """ū (5.4) at any ξ in (−∞, ξ_end]."""
        return self.solution.u_w * (1.0 - self.solution.h0 / self.thickness(xi))

    @property
    def h_inf(self) -> float:
        return self.solution.h_inf

    @property
    def u_inf(self) -> float:
        return self.solution.u_inf

    @property
    def Fr_inf(self) -> float:
        return self.solution.Fr_inf

    @property
    def xi_failure(self) -> float:
        """ξ of the failure point, where static material is mobilised: 0 by construction."""
        return 0.0


@dataclass(frozen=True, eq=False)
class _DenseThickness:
    """h(ξ) from the integrators' dense output, in the frame with the failure point at ξ = 0."""

    pieces: list
    """(OdeSolution, ξ_lo, ξ_hi) for each integrated segment."""
    h0: float
    h_c: float
    xi_c: float
    slope_c: float
    bridge: float
    """Half-width in ξ of the straight segment (5.9) across the critical point."""

    def __call__(self, xi: np.ndarray) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        h = np.full(xi.shape, np.nan)
        h[xi <= 0.0] = self.h0
        for sol, lo, hi in self.pieces:
            inside = (xi >= lo) & (xi <= hi)
            if np.any(inside):
                h[inside] = sol.sol(xi[inside] - self.xi_c)[0]
        near = np.abs(xi - self.xi_c) <= self.bridge
        h[near] = self.h_c + self.slope_c * (xi[near] - self.xi_c)
        h[xi == 0.0] = self.h0
        return np.minimum(h, self.h0)


class _Trajectory:
    """S(h) along the wave's trajectory (5.6), its derivative and the ODE right-hand side (5.8)."""

    def __init__(self, solution: WaveSolution) -> None:
        law = solution.law
        self.h0 = solution.h0
        self.h_c = solution.h_c
        self.tan_zeta = math.tan(solution.zeta)
        self.froude_scale = solution.wave_speed / math.sqrt(law.g * math.cos(solution.zeta))
        (self.mu1, self.mu2, self.mu3, self.L, self.beta, self.beta_star, self.kappa) = law_parameters(law)
        self.slope_c: float | None = None
        self.slope_c = self.critical_slope()

    def froude(self, h: float) -> float:
        """(5.6), clamped at 0 where a step overshoots h0."""
        return max(self.froude_scale * (self.h0 / h - 1.0) / math.sqrt(h), 0.0)

    def dfroude_dh(self, h: float) -> float:
        return -self.froude_scale * (1.5 * self.h0 - 0.5 * h) / h ** 2.5

    def friction(self, h: float, Fr: float) -> tuple[float, float, float]:
        """μ(h, Fr) of (3.6)–(3.7) and its partial derivatives ∂μ/∂h, ∂μ/∂Fr."""
        spread, L, beta = self.mu2 - self.mu1, self.L, self.beta
        if Fr >= self.beta_star:
            denom = L * Fr + beta * h
            mu = self.mu1 + spread * L * Fr / denom
            return mu, -spread * L * Fr * beta / denom ** 2, spread * L * beta * h / denom ** 2
        b = beta / self.beta_star
        start = self.mu3 + spread / (1.0 + h / L)
        dyn = self.mu1 + spread / (1.0 + b * h / L)
        dstart = -spread / (L * (1.0 + h / L) ** 2)
        ddyn = -spread * b / (L * (1.0 + b * h / L) ** 2)
        r = Fr / self.beta_star
        weight = r ** self.kappa
        dweight = self.kappa * r ** (self.kappa - 1.0) / self.beta_star if r > 0 else math.inf
        return weight * (dyn - start) + start, weight * (ddyn - dstart) + dstart, dweight * (dyn - start)

    def net_acceleration(self, h: float) -> float:
        """S(h) = tan ζ − μ(h, Fr(h)) (3.5)."""
        return self.tan_zeta - self.friction(h, self.froude(h))[0]

    def dnet_acceleration_dh(self, h: float) -> float:
        """dS/dh along the trajectory, −(∂μ/∂h + ∂μ/∂Fr · dFr/dh)."""
        _, dmu_dh, dmu_dfr = self.friction(h, self.froude(h))
        return -(dmu_dh + dmu_dfr * self.dfroude_dh(h))

    def slope(self, h: float) -> float:
        """(5.8); the denominator 1 − (h_c/h)³ is written (h − h_c)(h² + h h_c + h_c²)/h³.

        Within the start offset of h_c, where numerator and denominator both vanish, the
        L'Hôpital value (5.9) is returned.
        """
        h_c = self.h_c
        if abs(h - h_c) < 0.5 * _CRITICAL_OFFSET * h_c and self.slope_c is not None:
            return self.slope_c
        return self.net_acceleration(h) * h ** 3 / ((h - h_c) * (h * h + h * h_c + h_c * h_c))

    def critical_slope(self) -> float:
        """(5.9), dh/dξ at h_c = (h_c/3) dS/dh.

        Where Fr_c underflows (κ ≪ 1, h_c = h0 to the last bit) dS/dh is unbounded at h_c and the
        slope just below the critical point, from (5.8) itself, is used instead.
        """
        value = self.h_c / 3.0 * self.dnet_acceleration_dh(self.h_c) if self.froude(self.h_c) > 0 else math.nan
        return value if math.isfinite(value) else self.slope((1.0 - _CRITICAL_OFFSET) * self.h_c)

    def rhs(self, xi: float, y: np.ndarray) -> list[float]:
        # Trial stages of a rejected step may stray outside (0, h0]: clamp so that they stay finite.
        return [self.slope(min(max(float(y[0]), 1e-9 * self.h0), self.h0))]

    def thickness_at_froude(self, target: float) -> float:
        """The h in (0, h0) at which (5.6) equals ``target`` (Fr decreases strictly with h)."""
        def excess(x: float) -> float:  # x = h/h0
            return self.froude_scale * (1.0 / x - 1.0) / math.sqrt(x * self.h0) - target

        return self.h0 * brentq(excess, 1e-9, 1.0, xtol=1e-17, rtol=1e-15)


def _integrate(traj: _Trajectory, xi0: float, h_start: float, xi_stop: float, target: float, rtol: float,
               *, kink_at_target: bool = False):
    """solve_ivp of (5.8) from (xi0, h_start) towards ``xi_stop``, terminal when h crosses ``target``.

    With ``kink_at_target`` (the failure point, where the friction becomes static, and Fr = β*,
    where μ has a corner) the right-hand side is not smooth across the target, so the last step,
    which straddles it, is less accurate; the segment is then integrated again to end exactly at
    the event.
    """
    def hit(xi, y):
        return y[0] - target
    hit.terminal = True
    options = dict(method="DOP853", rtol=rtol, atol=1e-15 * traj.h0, dense_output=True)
    sol = solve_ivp(traj.rhs, (xi0, xi_stop), [h_start], events=hit, **options)
    if sol.status < 0:  # pragma: no cover - the right-hand side is smooth on each segment
        raise RuntimeError(f"travelling-wave integration failed: {sol.message}")
    reached = sol.t_events[0].size > 0
    xi_end = float(sol.t_events[0][0]) if reached else float(sol.t[-1])
    if reached and kink_at_target:
        sol = solve_ivp(traj.rhs, (xi0, xi_end), [h_start], **options)
    return sol, xi_end, reached


def wave_profile(
    source: WaveSolution | HystereticFriction,
    zeta: float | None = None,
    h0: float | None = None,
    *,
    static_length: float | None = None,
    xi_max: float | None = None,
    far_field_rtol: float = 1e-6,
    n_points: int = 2000,
    rtol: float = 1e-10,
) -> WaveProfile:
    """The thickness profile of a retrogressive wave, by integrating (5.8) from the critical point.

    Parameters
    ----------
    source
        A :class:`WaveSolution`, or a friction law together with ``zeta`` (rad) and ``h0`` (m).
    static_length
        Length (m) of the static segment ξ < 0 to include (h = h0, ū = 0); default a quarter of
        the flowing part.
    xi_max
        Largest ξ (m) to integrate to.  With a far field the default is to stop where
        |h − h∞| ≤ ``far_field_rtol`` · h∞; without one (ζ ≥ ζ2, the flow thins indefinitely) the
        default is 20 times the distance from the failure point to the critical point.
    n_points
        Number of uniformly spaced points over the flowing part; the integrator's own steps (which
        cluster where the profile bends) and the marked points are added to them.
    rtol
        Relative tolerance of the DOP853 integration.
    """
    if isinstance(source, WaveSolution):
        if zeta is not None or h0 is not None:
            raise TypeError("pass either a WaveSolution or (law, zeta, h0), not both")
        solution = source
    else:
        if zeta is None or h0 is None:
            raise TypeError("wave_profile(law, zeta, h0) needs both zeta and h0")
        solution = solve_wave(source, zeta, h0)
    for name, value in (("static_length", static_length), ("xi_max", xi_max)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise DomainError(f"{name} = {value!r} m must be a finite length > 0")
    if not (isinstance(far_field_rtol, numbers.Real) and 0 < far_field_rtol < 1):
        raise DomainError(f"far_field_rtol = {far_field_rtol!r} must lie in (0, 1)")
    if isinstance(n_points, bool) or not isinstance(n_points, numbers.Integral) or n_points < 2:
        raise DomainError(f"n_points = {n_points!r} must be an integer >= 2")
    if not (isinstance(rtol, numbers.Real) and 1e-14 <= rtol <= 1e-3):
        raise DomainError(f"rtol = {rtol!r} must lie in [1e-14, 1e-3] (the relative tolerance of the integration)")

    traj = _Trajectory(solution)
    h0v, h_c = solution.h0, solution.h_c
    slope_c = traj.slope_c
    offset = _CRITICAL_OFFSET * h_c
    pieces = []  # (OdeSolution, xi_from, xi_to) in the raw frame with the critical point at ξ = 0

    # Upslope: from h_c to the failure point h = h0.
    if h0v - h_c > 2 * offset:
        xi_first = offset / slope_c  # slope_c < 0, so this is upslope (negative ξ)
        sol, xi_fail, reached = _integrate(traj, xi_first, h_c + offset, -_SPAN_LIMIT, h0v, rtol, kink_at_target=True)
        if not reached:  # pragma: no cover - S(h0) < 0 for h0 < h_start, so h0 is reached
            raise RuntimeError("the travelling-wave profile did not reach the static layer")
        pieces.append((sol, xi_fail, xi_first))
    else:  # h_c = h0 to rounding (Fr_c = 0): the critical point is the failure point
        xi_fail = 0.0

    # Downslope: h_c → h(Fr = β*) (kink of μ, restart there) → far field, or on to xi_max.
    h_beta = traj.thickness_at_froude(solution.law.beta_star)
    h_final = solution.h_inf * (1.0 + far_field_rtol) if solution.has_far_field else 0.0
    if xi_max is None and not solution.has_far_field:
        xi_max = 20.0 * (-xi_fail if xi_fail < 0 else h_c / -slope_c)
    xi_limit = xi_fail + xi_max if xi_max is not None else _SPAN_LIMIT
    targets = ([(h_beta, True)] if h_beta > h_final else []) + [(h_final, False)]
    xi_beta = math.nan
    xi_last = 0.0
    h_now, xi_now = h_c - offset, -offset / slope_c
    for target, is_transition in targets:
        if not (target < h_now - offset) or xi_now >= xi_limit:
            continue
        sol, xi_to, reached = _integrate(traj, xi_now, h_now, xi_limit, target, rtol, kink_at_target=is_transition)
        pieces.append((sol, xi_now, xi_to))
        xi_last = xi_to
        if not reached:
            break
        if is_transition:
            xi_beta = xi_to
        h_now, xi_now = target, xi_to

    # Grid over the flowing part, in the frame with the failure point at ξ = 0.
    shift = -xi_fail
    xi_end = xi_last + shift
    dense = _DenseThickness(
        pieces=[(sol, min(a, b) + shift, max(a, b) + shift) for sol, a, b in pieces],
        h0=h0v, h_c=h_c, xi_c=shift, slope_c=slope_c, bridge=offset / abs(slope_c),
    )
    flowing_length = max(xi_end, 0.0)
    static = static_length if static_length is not None else 0.25 * flowing_length
    xi_flow = [np.linspace(0.0, flowing_length, n_points), [shift, xi_beta + shift]]
    for sol, lo, hi in dense.pieces:
        xi_flow.append(sol.t - xi_fail)
        xi_flow.append([lo, hi])
    xi_flow = np.concatenate([np.asarray(v, dtype=float) for v in xi_flow])
    xi_flow = np.unique(xi_flow[np.isfinite(xi_flow) & (xi_flow >= 0.0) & (xi_flow <= xi_end)])
    h_flow = dense(xi_flow)

    # Static points at the flowing part's mean spacing, between 2 and n_points of them.
    n_static = min(n_points, max(2, round(n_points * static / max(flowing_length, 1e-300)))) if static > 0 else 0
    xi_static = np.linspace(-static, 0.0, n_static, endpoint=False) if n_static else np.empty(0)
    xi = np.concatenate([xi_static, xi_flow])
    h = np.concatenate([np.full(xi_static.shape, h0v), h_flow])

    u = solution.u_w * (1.0 - h0v / h)                                   # (5.4)
    Fr = np.abs(u) / np.sqrt(solution.law.g * h * math.cos(solution.zeta))   # (3.4)
    dh_dxi = np.array([traj.slope(v) for v in h_flow])
    dh_dxi[xi_flow == 0.0] = traj.slope(h0v) if h0v - h_c > offset else slope_c  # flowing side of ξ = 0
    dh_dxi = np.concatenate([np.zeros(xi_static.shape), dh_dxi])
    return WaveProfile(
        solution=solution, xi=xi, h=h, u=u, Fr=Fr, dh_dxi=dh_dxi,
        xi_critical=shift, xi_beta_star=xi_beta + shift, h_beta_star=h_beta, xi_end=xi_end, _dense=dense,
    )
