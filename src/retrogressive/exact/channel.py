r"""The steady self-channelised flow of our 2-D viscous equations: a flowing channel between static levees.

The problem (derived in docs/explanation/channel.md).  A state uniform downslope (∂x = 0) with v = 0,
the 2-D viscous term on, between two static levees at y = ±W/2 where u = 0 and ∂u/∂y = 0.

* Cross-slope momentum.  With v = 0 and ∂x = 0 both viscous forms give F_y = 0 (their y-components
  contain only v_y, u_x and ∂x of the shear), and the basal friction has no y-component, so
  ∂y(½ g cos ζ h²) = 0: the channel thickness is one constant H across the channel.
* Downslope momentum.  0 = g H sin ζ − μ(H, Fr) g H cos ζ + c ∂y(K ∂y u), K = ν H^{3/2},
  Fr = u/√(g H cos ζ), with c = ½ for the symmetric form ∇·(K D) (D_xy = ½ u_y) and c = ¼ for the
  thin-film form ½∇·(K (D + tr D I)).  In Fr = s and the flow-depth speed U0 = √(g H cos ζ):

  .. math::  c K U_0\, s'' = g H\cos\zeta\, f(s),\qquad f(s) = \mu(H, s) - \tan\zeta.

* Boundary conditions u = 0 and u_y = 0 at both levees, u_y = 0 on the centreline (symmetry): three
  conditions on a second-order problem on the half-width, so W/2 is an eigenvalue.  The first integral
  (multiply by s') is ½ c K U0 s'² = g H cos ζ Φ(s), Φ(s) = ∫_0^s f, using s = s' = 0 at the levee; at
  the centre s' = 0 again, so the centre Froude number s_c is the first positive root of Φ — an
  equal-area condition between the part of the law where friction exceeds gravity (f > 0: the
  intermediate regime near rest, μ → μ_start(H) > tan ζ) and the part where it falls short (f < 0).
  Then W/2 = √(c K U0/(2 g H cos ζ)) ∫_0^{s_c} ds/√Φ and the volume flux
  Q = 2 H U0 √(c K U0/(2 g H cos ζ)) ∫_0^{s_c} s ds/√Φ.

A channel exists for a thickness H only where μ_start(H) > tan ζ (H < h_start(ζ): the levees hold and the
edge is a minimum of u) and Φ turns negative before the uniform-flow Froude number s_u = β H/h_stop(ζ)
(beyond it f > 0 for ever), i.e. for H_min < H < h_start with Φ(s_u; H_min) = 0; W → ∞ as H → H_min.

Two independent solutions: :func:`solve_channel` (the first integral in closed form for the hysteretic
law (3.6)–(3.7), the root s_c by Brent's method, the integrals by QUADPACK with the algebraic end
weights) and :func:`solve_channel_bvp` (collocation of the ODE itself, :func:`scipy.integrate.solve_bvp`,
with W/2, and for a given flux also H, as unknown parameters).  ``tests/test_channel.py`` checks that they
agree to 1e-6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ConfigError

FORM_SHEAR = {"symmetric": 0.5, "thin-film": 0.25}
"""c of the shear term c ∂y(K ∂y u) that each 2-D form gives a flow u(y)."""


@dataclass(frozen=True)
class ChannelSolution:
    """One steady channel (SI), or none: then every number is NaN and ``reason`` says why."""

    zeta: float
    """Slope angle (rad)."""
    viscous_form: str
    thickness: float
    """H (m), uniform across the channel."""
    width: float
    """W (m), levee to levee."""
    centre_speed: float
    """u on the centreline (m/s)."""
    flux: float
    """Q = H ∫ u dy (m³/s)."""
    froude_centre: float
    """s_c = u_c/√(g H cos ζ)."""
    nu: float
    """ν of the viscous term (m^{3/2}/s)."""
    reason: str = ""
    note: str = ""
    """How it was obtained, where that is not the direct solve (the wide-channel plateau)."""
    other_thicknesses: tuple[float, ...] = ()
    """Other thicknesses (m) with the same flux (a flux may have up to three)."""
    y: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    """Cross-slope positions of the profile (m), −W/2 … W/2."""
    u: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    """Downslope speed at ``y`` (m/s)."""

    @property
    def exists(self) -> bool:
        return not self.reason


class ChannelProblem:
    """The first integral Φ(s) of one thickness H in closed form, for the hysteretic law (3.6)–(3.7)."""

    def __init__(self, law, zeta: float, viscous_form: str = "symmetric"):
        from ..solver.viscous import viscous_coefficient

        if viscous_form not in FORM_SHEAR:
            raise ConfigError(f"viscous form = {viscous_form!r}; valid forms are "
                              f"{', '.join(map(repr, FORM_SHEAR))}")
        for attr in ("mu_start", "mu_dynamic", "beta_star", "kappa", "h_stop", "h_start"):
            if not hasattr(law, attr):
                raise ConfigError(f"the channel problem needs the hysteretic law (3.6)-(3.8); "
                                  f"{type(law).__name__} has no {attr}")
        from ..friction import HystereticFriction

        if not isinstance(law, HystereticFriction) or any(
                getattr(type(law), name) is not getattr(HystereticFriction, name)
                for name in ("mu", "mu_start", "mu_dynamic", "mu_intermediate")):
            raise ConfigError(f"the channel problem integrates the built-in hysteretic law (3.6)-(3.7) in closed form; "
                              f"{getattr(law, 'name', type(law).__name__)!r} ({type(law).__name__}) has a mu of its own")
        self.law, self.zeta, self.viscous_form = law, zeta, viscous_form
        self.nu = viscous_coefficient(law, zeta)  # DomainError outside (zeta1, zeta2)
        self.c = FORM_SHEAR[viscous_form]
        self.t = math.tan(zeta)
        self.g_cos = law.g * math.cos(zeta)
        self.h_start = float(law.h_start(zeta))
        self.h_stop = float(law.h_stop(zeta))
        self.h_star = float(law.h_star(zeta))

    # ------------------------------------------------------------------ the law along one thickness
    def _coefficients(self, H: float):
        law = self.law
        mu_s = float(law.mu_start(H))
        mu_b = float(law.mu_dynamic(H, law.beta_star))
        a = H * law.beta / law.L  # μ_dyn = μ1 + Δμ s/(s + a)
        return mu_s, mu_b, a

    def f(self, H: float, s):
        """f(s) = μ(H, s) − tan ζ (the law's own μ; arrays)."""
        return np.asarray(self.law.mu(H, np.maximum(s, 0.0)), dtype=float) - self.t

    def _phi_scalar(self, H: float):
        """Φ(s) and f(s) of one thickness as plain-float functions (QUADPACK calls them thousands of times)."""
        law = self.law
        mu_s, mu_b, a = self._coefficients(H)
        bs, k, dmu, mu1, t = law.beta_star, law.kappa, law.mu2 - law.mu1, law.mu1, self.t
        c0, c1 = mu_s - t, (mu_b - mu_s) * bs / (k + 1)
        at_bs = c0 * bs + c1
        cd = mu1 - t + dmu
        log = math.log

        def phi(s):
            if s <= bs:
                return c0 * s + c1 * (s / bs) ** (k + 1)
            return at_bs + cd * (s - bs) - dmu * a * log((s + a) / (bs + a))

        def f(s):
            if s <= bs:
                return c0 + (mu_b - mu_s) * (s / bs) ** k
            return mu1 - t + dmu * s / (s + a)

        return phi, f

    def phi(self, H: float, s):
        """Φ(s) = ∫_0^s f, in closed form (intermediate: a power; dynamic: a logarithm)."""
        law = self.law
        mu_s, mu_b, a = self._coefficients(H)
        bs, k, dmu = law.beta_star, law.kappa, law.mu2 - law.mu1
        s = np.asarray(s, dtype=float)
        lo = np.minimum(s, bs)
        inter = (mu_s - self.t) * lo + (mu_b - mu_s) * bs * (lo / bs) ** (k + 1) / (k + 1)
        hi = np.maximum(s, bs)
        dyn = (law.mu1 - self.t + dmu) * (hi - bs) - dmu * a * np.log((hi + a) / (bs + a))
        return inter + np.where(s > bs, dyn, 0.0)

    def uniform_froude(self, H: float) -> float:
        """s_u = β H/h_stop(ζ), the Froude number of the steady uniform flow of thickness H (3.9)."""
        return self.law.beta * H / self.h_stop

    # ------------------------------------------------------------------ existence
    def thickness_range(self) -> tuple[float, float]:
        """(H_min, h_start): the channel thicknesses that have a solution (H_min: Φ(s_u) = 0, W → ∞)."""
        from scipy.optimize import brentq

        hi = self.h_start
        lo = self.h_star  # below h*, f > 0 on the whole intermediate branch: Φ never returns
        top = hi if math.isfinite(hi) else 100.0 * self.h_stop

        def g(H):
            return float(self.phi(H, self.uniform_froude(H)))

        if not g(top * (1 - 1e-12)) < 0:
            return math.nan, math.nan
        return brentq(g, lo * (1 + 1e-12), top * (1 - 1e-12), xtol=1e-18, rtol=1e-15, maxiter=200), hi

    def why_none(self, H: float) -> str:
        """'' if H has a channel, else the reason."""
        if not (H > 0 and math.isfinite(H)):
            return f"thickness {H!r} m must be finite and > 0"
        if math.isfinite(self.h_start) and H >= self.h_start:
            return (f"H = {H * 1e3:.6g} mm >= h_start({math.degrees(self.zeta):.6g} deg) = {self.h_start * 1e3:.6g} mm: "
                    f"the levees would not hold (mu_start(H) <= tan zeta)")
        if H <= self.h_star:
            return (f"H = {H * 1e3:.6g} mm <= h*({math.degrees(self.zeta):.6g} deg) = {self.h_star * 1e3:.6g} mm: "
                    f"friction exceeds gravity at every speed, no flowing core")
        su = self.uniform_froude(H)
        if not float(self.phi(H, su)) < 0:
            lo, _ = self.thickness_range()
            return (f"H = {H * 1e3:.6g} mm <= H_min = {lo * 1e3:.6g} mm: the equal-area condition has no root "
                    f"below the uniform-flow Froude number (the channel would be infinitely wide)")
        return ""

    def centre_froude(self, H: float) -> float:
        """s_c: the first positive root of Φ (Brent), between the maximum of Φ (f = 0) and s_u."""
        from scipy.optimize import brentq

        law = self.law
        mu_s, mu_b, _ = self._coefficients(H)
        # f = 0 on the intermediate branch (f(β*) < 0 because H > h*): (s/β*)^κ = (μ_s − t)/(μ_s − μ_b)
        s0 = law.beta_star * ((mu_s - self.t) / (mu_s - mu_b)) ** (1.0 / law.kappa)
        su = self.uniform_froude(H)
        phi, _ = self._phi_scalar(H)
        return brentq(phi, s0, su, xtol=1e-300, rtol=1e-15, maxiter=500)

    def _scale(self, H: float) -> tuple[float, float]:
        """(U0, L_y) with W/2 = L_y ∫ ds/√Φ: U0 = √(g H cos ζ), L_y = √(c K U0/(2 g H cos ζ))."""
        U0 = math.sqrt(self.g_cos * H)
        K = self.nu * H ** 1.5
        return U0, math.sqrt(self.c * K * U0 / (2.0 * self.g_cos * H))

    def _integrals(self, H: float, sc: float, upper: float | None = None) -> tuple[float, float]:
        """(∫_0^b ds/√Φ, ∫_0^b s ds/√Φ) with b = ``upper`` (default s_c), by QUADPACK with the end weights."""
        from scipy.integrate import quad

        b = sc if upper is None else upper
        bs = self.law.beta_star
        opts = dict(epsabs=0.0, epsrel=1e-13, limit=400)
        phi_s, f_s = self._phi_scalar(H)
        f0, fc = f_s(0.0), f_s(sc)  # Φ/s → f(0) at the levee, Φ/(s_c − s) → −f(s_c) at the centre
        tiny = 1e-9 * sc

        def over_s(s):  # s/Φ(s), its limit near s = 0
            return 1.0 / f0 if s < tiny else s / phi_s(s)

        def over_c(s):  # (s_c − s)/Φ(s), its limit near s = s_c
            return -1.0 / fc if sc - s < tiny else (sc - s) / phi_s(s)

        def both(s):  # s (s_c − s)/Φ(s)
            if s < tiny:
                return (sc - s) / f0
            if sc - s < tiny:
                return -s / fc
            return s * (sc - s) / phi_s(s)

        def pieces(power):
            total = 0.0
            split = bs if 0.0 < bs < b else None
            if upper is not None and upper < sc:  # only the levee end is singular
                if split is None:
                    return quad(lambda s: s ** power * math.sqrt(over_s(s)), 0.0, b, weight="alg",
                                wvar=(-0.5, 0.0), **opts)[0]
                total += quad(lambda s: s ** power * math.sqrt(over_s(s)), 0.0, split, weight="alg",
                              wvar=(-0.5, 0.0), **opts)[0]
                return total + quad(lambda s: s ** power / math.sqrt(phi_s(s)), split, b, **opts)[0]
            if split is None:
                return quad(lambda s: s ** power * math.sqrt(both(s)), 0.0, sc, weight="alg",
                            wvar=(-0.5, -0.5), **opts)[0]
            total += quad(lambda s: s ** power * math.sqrt(over_s(s)), 0.0, split, weight="alg",
                          wvar=(-0.5, 0.0), **opts)[0]
            return total + quad(lambda s: s ** power * math.sqrt(over_c(s)), split, sc,
                                weight="alg", wvar=(0.0, -0.5), **opts)[0]

        import warnings

        from scipy.integrate import IntegrationWarning

        with warnings.catch_warnings():  # QUADPACK's round-off notes at the 1e-13 target; the tests check accuracy
            warnings.simplefilter("ignore", IntegrationWarning)
            return pieces(0), pieces(1)

    def flux(self, H: float) -> float:
        """Q(H) (m³/s) of a thickness with a channel."""
        sc = self.centre_froude(H)
        U0, Ly = self._scale(H)
        return 2.0 * H * U0 * Ly * self._integrals(H, sc)[1]

    # ------------------------------------------------------------------ the solution
    def solve_thickness(self, H: float, profile_points: int = 101) -> ChannelSolution:
        reason = self.why_none(H)
        if reason:
            return self.none(reason)
        sc = self.centre_froude(H)
        U0, Ly = self._scale(H)
        i0, i1 = self._integrals(H, sc)
        half = Ly * i0
        y, u = self._profile(H, sc, U0, Ly, half, profile_points)
        return ChannelSolution(zeta=self.zeta, viscous_form=self.viscous_form, thickness=H, width=2.0 * half,
                               centre_speed=sc * U0, flux=2.0 * H * U0 * Ly * i1, froude_centre=sc, nu=self.nu,
                               y=y, u=u)

    def _profile(self, H, sc, U0, Ly, half, n):
        """u(y) on n points from levee to levee: y(s) = W/2 − L_y ∫_0^s ds/√Φ at Chebyshev-spaced speeds."""
        m = max(n // 2, 2)
        s = sc * 0.5 * (1.0 - np.cos(np.pi * np.arange(m + 1) / m))  # 0 … s_c
        dist = np.array([0.0] + [Ly * self._integrals(H, sc, upper=float(x))[0] for x in s[1:-1]] + [half])
        y_right = half - dist  # from the levee (y = W/2, s = 0) to the centre (y = 0, s = s_c)
        y = np.concatenate((-y_right, y_right[::-1][1:]))
        u = np.concatenate((s, s[::-1][1:])) * U0
        return y, u

    PLATEAU_GAP = 1e-9
    """(H − H_min)/(h_start − H_min) of the widest channel solved directly; wider ones (larger fluxes) are that
    channel with a longer plateau (see :meth:`solve_flux`)."""

    def flux_curve(self, points: int = 61) -> tuple[np.ndarray, np.ndarray]:
        """(H, Q(H)) from H_min (1 + gap) to h_start, clustered at both ends (Q → ∞ at H_min, → 0 at h_start)."""
        lo, hi = self.thickness_range()
        top = hi if math.isfinite(hi) else 100.0 * self.h_stop
        x = np.concatenate((np.geomspace(self.PLATEAU_GAP, 0.5, points // 2),
                            1.0 - np.geomspace(0.5, 1e-6, points - points // 2)[1:]))
        H = lo + x * (top - lo)
        return H, np.array([self.flux(h) for h in H])

    def solve_flux(self, Q: float, profile_points: int = 101) -> ChannelSolution:
        """The channel of volume flux Q (m³/s).

        Q(H) → ∞ as H → H_min (the width grows without bound) and → 0 as H → h_start, so above ζ3 every flux
        has a channel; at or below ζ3 (h_start infinite) Q(H) has a positive minimum and a smaller flux has none
        (null with a reason); Q(H) need not be monotone in between, and a flux may have up to three thicknesses.  The one
        returned is the thinnest (the widest channel, on the branch that reaches H_min); the others are in
        ``other_thicknesses``.  Above the flux of the widest channel solved directly (gap 1e-9, where H equals
        H_min to 1e-9 relative), the channel is that one with its central plateau (u = u_c, to 1e-8) made
        longer, W = W_ref + (Q − Q_ref)/(H u_c): the exact solutions approach that form as H → H_min."""
        from scipy.optimize import brentq

        if not (Q > 0 and math.isfinite(Q)):
            return self.none(f"flux {Q!r} m^3/s must be finite and > 0")
        lo, hi = self.thickness_range()
        if not math.isfinite(lo):
            return self.none(f"no thickness has a channel at {math.degrees(self.zeta):.6g} deg")
        from ..ranges import MAX_THICKNESS

        if lo > MAX_THICKNESS:  # just above zeta1 h_stop diverges (3.5e9 m at zeta1 + 1e-12 deg; quad then failed)
            return self.none(f"the thinnest channel at {math.degrees(self.zeta):.15g} deg is {lo:.3g} m thick, beyond "
                             f"the physical range of thicknesses (<= {MAX_THICKNESS:g} m); h_stop = {self.h_stop:.3g} m "
                             f"diverges as the angle approaches zeta1")
        Hs, qs = self.flux_curve()
        if Q > qs[0]:
            ref = self.solve_thickness(float(Hs[0]), profile_points)
            extra = (Q - ref.flux) / (ref.thickness * ref.centre_speed)
            y = np.concatenate((ref.y[ref.y < 0] - 0.5 * extra, [0.0], ref.y[ref.y > 0] + 0.5 * extra))
            u = np.concatenate((ref.u[ref.y < 0], [ref.centre_speed], ref.u[ref.y > 0]))
            return replace(ref, width=ref.width + extra, flux=Q, y=y, u=u,
                           note=f"wide channel: the directly solved one at H - H_min = {self.PLATEAU_GAP:g} "
                                f"(h_start - H_min) with its plateau lengthened by {extra * 1e3:.6g} mm")
        sign = np.sign(qs - Q)
        cross = np.flatnonzero(sign[:-1] * sign[1:] <= 0)
        roots = []
        for k in cross:
            if sign[k] == 0:
                roots.append(float(Hs[k]))
                continue
            if sign[k + 1] == 0:
                continue
            roots.append(brentq(lambda H: self.flux(H) - Q, Hs[k], Hs[k + 1], xtol=1e-18, rtol=1e-15, maxiter=200))
        if not roots and Q < qs[-1] and math.isfinite(hi):
            # a flux below the curve's last point (H within 1e-6 of h_start): Q(h_start) = 0 closes the bracket
            roots.append(brentq(lambda H: self.flux(H) - Q, Hs[-1], hi, xtol=1e-18, rtol=1e-15, maxiter=200))
        if not roots:  # below zeta3 (h_start infinite) Q(H) has a positive minimum: smaller fluxes have no channel
            low = int(np.argmin(qs))
            return self.none(f"no steady channel carries a flux of {Q:.6g} m^3/s at {math.degrees(self.zeta):.6g} deg: "
                             f"the smallest flux found is about {qs[low]:.3g} m^3/s (thickness "
                             f"{Hs[low] * 1e3:.4g} mm)")
        sol = self.solve_thickness(roots[0], profile_points)
        if sol.reason and roots[0] >= hi * (1.0 - 1e-14):
            return self.none(f"flux {Q:.6g} m^3/s is too small to resolve: its channel's thickness equals h_start = "
                             f"{hi * 1e3:.6g} mm to double precision (Q -> 0 as H -> h_start)")
        return replace(sol, other_thicknesses=tuple(roots[1:]))

    def none(self, reason: str) -> ChannelSolution:
        nan = math.nan
        return ChannelSolution(zeta=self.zeta, viscous_form=self.viscous_form, thickness=nan, width=nan,
                               centre_speed=nan, flux=nan, froude_centre=nan, nu=self.nu, reason=reason)


def solve_channel(law, zeta: float, *, thickness: float | None = None, flux: float | None = None,
                  viscous_form: str = "symmetric", profile_points: int = 101) -> ChannelSolution:
    """The steady channel of a given ``thickness`` H (m) or volume ``flux`` Q (m³/s) at slope ``zeta`` (rad),
    by the first integral (module docstring).  Exactly one of the two; a channel that does not exist comes
    back with NaNs and a reason."""
    if (thickness is None) == (flux is None):
        raise ConfigError("give exactly one of thickness or flux")
    problem = ChannelProblem(law, zeta, viscous_form)
    if thickness is not None:
        return problem.solve_thickness(float(thickness), profile_points)
    return problem.solve_flux(float(flux), profile_points)


def solve_channel_bvp(law, zeta: float, *, thickness: float | None = None, flux: float | None = None,
                      viscous_form: str = "symmetric", guess: ChannelSolution | None = None,
                      tol: float = 1e-8) -> ChannelSolution:
    """The same channel by collocation of the ODE (:func:`scipy.integrate.solve_bvp`), independent of the
    first integral.  On ξ ∈ [0, 1] (y = ξ W/2 from the centre), unknowns s(ξ), s'(ξ) and (for a flux) the
    running flux q(ξ); parameters W/2 and (for a flux) H:

        s'' = (W/2)² g H cos ζ f(s)/(c K U0),   q' = (W/2) H U0 s,
        s'(0) = 0, s(1) = 0, s'(1) = 0, [q(0) = 0, 2 q(1) = Q].

    ``guess`` (a solution, e.g. a rough one) seeds the iteration; without it a parabola-like profile at
    the uniform-flow Froude number is used."""
    from scipy.integrate import solve_bvp

    if (thickness is None) == (flux is None):
        raise ConfigError("give exactly one of thickness or flux")
    p = ChannelProblem(law, zeta, viscous_form)
    g_cos, c, nu = p.g_cos, p.c, p.nu
    xi = np.linspace(0.0, 1.0, 401)
    if guess is None or not guess.exists:  # a rough seed: the first integral at a nearby thickness
        lo, hi = p.thickness_range()
        H0 = float(thickness) if thickness is not None else 0.5 * (lo + hi)
        if not (lo < H0 < hi):
            return p.none(p.why_none(H0) or "no seed")
        guess = p.solve_thickness(H0, profile_points=3)
    # the seed is perturbed (10 % in width and centre speed): what comes back is the collocation's own answer
    H0, half0, sc0 = guess.thickness, 0.55 * guess.width, 0.9 * guess.froude_centre
    shape = (1.0 - xi ** 2) ** 2

    if thickness is not None:
        H = float(thickness)
        U0 = math.sqrt(g_cos * H)
        k = g_cos * H / (c * nu * H ** 1.5 * U0)

        def rhs(x, y, par):
            return np.vstack((y[1], par[0] ** 2 * k * p.f(H, y[0])))

        def bc(ya, yb, par):
            return np.array([ya[1], yb[0], yb[1]])

        y0 = np.vstack((sc0 * shape, sc0 * (-4.0 * xi * (1.0 - xi ** 2))))
        if guess.y.size > 3:  # a profile to start from (wide channels, with a plateau): its shape, 2 % wider
            half0 = 0.51 * guess.width
            right = guess.y >= 0
            yy, ss = guess.y[right] / (0.5 * guess.width), guess.u[right] / U0
            prof = np.interp(xi, yy, ss)
            y0 = np.vstack((prof, np.gradient(prof, xi)))
        res = solve_bvp(rhs, bc, xi, y0, p=[half0], tol=tol, max_nodes=200_000, bc_tol=1e-13)
        if not res.success:
            return p.none(f"solve_bvp did not converge: {res.message}")
        half = float(res.p[0])
        grid = np.linspace(0.0, 1.0, 20001)
        s = res.sol(grid)[0]
        from scipy.integrate import simpson  # the flux of the collocation interpolant

        q = 2.0 * H * U0 * half * simpson(s, x=grid)
        sc = float(res.sol(0.0)[0])
        return ChannelSolution(zeta=zeta, viscous_form=viscous_form, thickness=H, width=2.0 * half,
                               centre_speed=sc * U0, flux=q, froude_centre=sc, nu=nu)

    # a flux: Q_bvp(H) = Q by Brent's method on H, each Q_bvp(H) a collocation solve at fixed H, bracketed
    # around the seed's thickness in x = (H − H_min)/(h_start − H_min) (within a factor 1.3 of it)
    from scipy.optimize import brentq

    Q = float(flux)
    lo, hi = p.thickness_range()
    top = hi if math.isfinite(hi) else 100.0 * p.h_stop
    x0 = (guess.thickness - lo) / (top - lo)
    cache: dict[float, ChannelSolution] = {}

    def q_of(x):
        H = lo + x * (top - lo)
        sol = solve_channel_bvp(law, zeta, thickness=H, viscous_form=viscous_form, tol=tol,
                                guess=p.solve_thickness(H, profile_points=201))
        cache[x] = sol
        return sol.flux - Q

    a, b = x0 / 1.3, min(x0 * 1.3, 0.5 * (1.0 + x0))
    if not q_of(a) * q_of(b) < 0:
        return p.none("no sign change of Q(H) - Q around the seed thickness")
    x = brentq(q_of, a, b, xtol=1e-300, rtol=1e-15, maxiter=200)
    q_of(x)
    return cache[x]


__all__ = ["ChannelProblem", "ChannelSolution", "FORM_SHEAR", "solve_channel", "solve_channel_bvp"]
