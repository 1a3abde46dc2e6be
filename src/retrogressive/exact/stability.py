r"""Linear stability of a steady uniform flow of (3.1)–(3.2), with or without the viscous term.

Derivation (our own; χ = 1, G = g cos ζ, c0 = √(G h0))
------------------------------------------------------
In non-conservative form, for h > 0, (3.1)–(3.2) with the depth-averaged viscous term read

.. math::

    h_t + (h u)_x = 0, \qquad
    u_t + u u_x + G h_x = G(\tan\zeta - \mu(h, Fr)) + \frac{1}{h}\,\partial_x(\nu h^{3/2} u_x),
    \qquad Fr = u/\sqrt{G h}.

A steady uniform flow (h0, u0 = Fr0 c0) has μ(h0, Fr0) = tan ζ.  Write a = ∂μ/∂h|_Fr and
b = ∂μ/∂Fr|_h at that state.  The linearised friction is −G[(a − b Fr0/(2 h0)) h' + b u'/c0]
(since Fr' = u'/c0 − Fr0 h'/(2 h0)); the linearised viscous term is ν √h0 u'_xx.  For normal
modes (h', u') ∝ exp(ikx + σt), with s = σ + i k u0 (the growth rate seen moving with the flow;
Re s = Re σ), the continuity equation gives h' = −i k h0 u'/s and the momentum equation then

.. math::

    s^2 + p\,s + q = 0, \qquad p = \frac{G b}{c_0} + \nu\sqrt{h_0}\,k^2, \qquad
    q = c_0^2 k^2 - i k G h_0 A, \qquad A = a - \frac{b\,Fr_0}{2 h_0}.

The growth rate is the largest Re s of the two roots.  With p > 0, a root with Re s = 0 (s = iΩ)
needs Ω = −Im q / p and Re q = Ω², so the flow is unstable at wavenumber k iff
(Im q)² > p² Re q, i.e.  (G h0 A)² > p² c0²  (k cancels in the inviscid case).

*Dynamic regime (3.6).* μ depends on h and Fr only through Fr/h, so a = −(Fr/h) b, A =
−(3/2)(Fr0/h0) b and, inviscid, the criterion is (3/2) Fr0 b > b: **unstable iff Fr0 > 2/3**, at
every wavelength (Forterre & Pouliquen 2003), with the growth rate rising monotonically with k
to its short-wave limit (G b / (2 c0))(3 Fr0/2 − 1); the most unstable wavelength is then 0
(the grid selects it).  :attr:`StabilityAnalysis.critical_froude` evaluates Fr0 · b / |h0 A| from the law's
derivatives, which is 2/3 for any law of the form μ(Fr/h).

*Viscous.* p grows like k², so the criterion becomes (3/2) G Fr0 b > G b + c0 ν √h0 k², i.e.
short waves are damped beyond the cutoff wavenumber

.. math::  k_c^2 = \frac{G b\,(3 Fr_0/2 - 1)}{c_0 \nu \sqrt{h_0}},

and the marginal mode there has Ω = −k c0, a lab-frame phase speed u0 + c0 (the fast
characteristic (3.3)), hence the cutoff frequency f_c = k_c (u0 + c0)/(2π).  Fr_critical is
unchanged (k → 0 is the most weakly damped limit); the growth rate now peaks at a finite
wavelength in (2π/k_c, ∞).

*Intermediate regime (h0 < h*).* With the glass-ballotini law (h* < h_start) no steady uniform
flow thinner than h* exists: μ(h, β*) > tan ζ there and μ_start(h) > tan ζ, so a layer of that
thickness stays static (3.8).  :func:`uniform_flow` then raises :class:`DomainError`.  For a law
with h_start < h0 < h* an intermediate uniform flow exists (μ increasing in Fr for κ = 1) and the
same dispersion relation is used with the derivatives of (3.7); if b < 0 (friction falling with
speed) the flow is unstable even at k = 0, since the two roots then sum to −p > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..errors import ArgumentTypeError, DomainError, NoSteadyFlow
from ..friction import HystereticFriction
from ..solver.viscous import viscous_coefficient  # ν of Gray & Edwards (2014); its docstring says what was checked


@dataclass(frozen=True, kw_only=True)
class UniformFlow:
    """A steady uniform flow: thickness h (m), velocity u (m/s), Froude number and friction regime."""

    h: float
    u: float
    Fr: float
    regime: str
    """'dynamic' (Fr ≥ β*, (3.6)) or 'intermediate' (0 < Fr < β*, (3.7))."""


def uniform_flow(law: HystereticFriction, zeta: float, h: float) -> UniformFlow:
    """The steady uniform flow of thickness h (m) at slope ζ (rad): μ(h, Fr) = tan ζ."""
    if not (math.isfinite(h) and h > 0):
        raise DomainError(f"thickness h = {h!r} m must be a finite number > 0")
    if not isinstance(law, HystereticFriction):
        raise ArgumentTypeError(f"the stability analysis needs the hysteretic law (3.6)-(3.8) (a HystereticFriction, "
                                f"e.g. a preset or a FILE.toml material); {type(law).__name__} "
                                f"{getattr(law, 'name', '')!r} is not one")
    if not math.isfinite(zeta):
        raise DomainError(f"slope angle {zeta!r} rad must be finite")
    if not (law.zeta1 < zeta < law.zeta2):
        # an angle outside the law's range of steady flows is bad input (an error); a thickness without one an answer
        raise DomainError(f"no steady uniform flow at slope angle {math.degrees(zeta):.12g} deg: valid angles are "
                          f"(zeta1, zeta2) = ({math.degrees(law.zeta1):.6g}, {math.degrees(law.zeta2):.6g}) deg")
    G = law.g * math.cos(zeta)
    t = math.tan(zeta)
    h_stop = float(law.h_stop(zeta))
    Fr = law.beta * h / h_stop  # (3.9): the root of (3.6) = tan ζ
    if Fr >= law.beta_star:
        return UniformFlow(h=h, u=Fr * math.sqrt(G * h), Fr=Fr, regime="dynamic")
    start = float(law.mu_start(h))
    dyn_star = float(law.mu_dynamic(h, law.beta_star))
    lo, hi = sorted((start, dyn_star))
    if not (lo < t < hi):
        h_star = float(law.h_star(zeta))
        raise NoSteadyFlow(
            f"no steady uniform flow of thickness h = {h * 1e3:.6g} mm at {math.degrees(zeta):.6g} deg: it is below "
            f"h* = {h_star * 1e3:.6g} mm (the thinnest dynamic flow, Fr = beta*) and the intermediate law (3.7) "
            f"has no root (mu_start = {start:.5g}, mu(h, beta*) = {dyn_star:.5g}, tan zeta = {t:.5g}); "
            f"such a layer is static (3.8) or decelerates to rest")
    Fr = brentq(lambda f: float(law.mu_intermediate(h, f)) - t, 0.0, law.beta_star, xtol=1e-15, rtol=1e-14)
    return UniformFlow(h=h, u=Fr * math.sqrt(G * h), Fr=Fr, regime="intermediate")


def friction_derivatives(law: HystereticFriction, h: float, Fr: float, regime: str) -> tuple[float, float]:
    """(a, b) = (∂μ/∂h at fixed Fr (1/m), ∂μ/∂Fr at fixed h), analytic, of (3.6) or (3.7)."""
    dmu, L, beta, bs = law.mu2 - law.mu1, law.L, law.beta, law.beta_star
    if regime == "dynamic":
        den = (L * Fr + h * beta) ** 2  # μ = μ1 + Δμ L Fr / (L Fr + h β)
        return -dmu * L * Fr * beta / den, dmu * L * h * beta / den
    w = (Fr / bs) ** law.kappa
    start = law.mu3 + dmu * L / (L + h)
    dstart = -dmu * L / (L + h) ** 2
    dyn = law.mu1 + dmu * L * bs / (L * bs + h * beta)
    ddyn = -dmu * L * bs * beta / (L * bs + h * beta) ** 2
    a = w * (ddyn - dstart) + dstart
    b = law.kappa * (Fr / bs) ** (law.kappa - 1.0) / bs * (dyn - start)
    return a, b


@dataclass(frozen=True, kw_only=True)
class StabilityAnalysis:
    """The dispersion relation s² + p s + q = 0 of one steady uniform flow (see module docstring)."""

    flow: UniformFlow
    G: float
    """g cos ζ (m s⁻²)."""
    a: float
    """∂μ/∂h at fixed Fr (1/m)."""
    b: float
    """∂μ/∂Fr at fixed h."""
    nu: float
    """Viscous coefficient ν of ∂x(ν h^{3/2} ∂x ū); 0 when inviscid."""

    @property
    def c0(self) -> float:
        return math.sqrt(self.G * self.flow.h)

    def roots(self, k: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The two roots s (1/s) at wavenumber k (1/m), in the frame moving with the flow."""
        k = np.asarray(k, dtype=float)
        h0, Fr0 = self.flow.h, self.flow.Fr
        A = self.a - self.b * Fr0 / (2.0 * h0)
        p = self.G * self.b / self.c0 + self.nu * math.sqrt(h0) * k * k
        q = self.c0 ** 2 * k * k - 1j * k * self.G * h0 * A
        disc = np.sqrt(p * p - 4.0 * q + 0j)
        return (-p + disc) / 2.0, (-p - disc) / 2.0

    def growth_rate(self, k: float | np.ndarray) -> np.ndarray:
        """Largest Re σ (1/s) at wavenumber k (1/m)."""
        s1, s2 = self.roots(k)
        return np.maximum(s1.real, s2.real)

    def phase_speed(self, k: float) -> float:
        """Lab-frame phase speed (m/s) of the most unstable root at wavenumber k: u0 − Im s / k."""
        s1, s2 = self.roots(k)
        s = s1 if s1.real >= s2.real else s2
        return float(self.flow.u - s.imag / k)

    @property
    def critical_froude(self) -> float:
        """Fr0 · b / |h0 A|: unstable iff Fr0 exceeds it (b > 0).  Exactly 2/3 in the dynamic regime (3.6);
        in the intermediate regime it is this state's own threshold, not that of a family of flows."""
        A = self.a - self.b * self.flow.Fr / (2.0 * self.flow.h)
        return self.flow.Fr * self.b / abs(self.flow.h * A)

    @property
    def unstable(self) -> bool:
        return self.b <= 0.0 or self.flow.Fr > self.critical_froude

    @property
    def cutoff_wavenumber(self) -> float | None:
        """k_c (1/m) above which all modes decay; None when inviscid or stable (no band to cut off)."""
        if self.nu <= 0 or not self.unstable or self.b <= 0:
            return None
        A = self.a - self.b * self.flow.Fr / (2.0 * self.flow.h)
        excess = self.G * self.flow.h * abs(A) - self.G * self.b  # (3/2 Fr − 1) G b for (3.6)
        return math.sqrt(excess / (self.c0 * self.nu * math.sqrt(self.flow.h)))

    @property
    def cutoff_frequency(self) -> float | None:
        """f_c = k_c (u0 + c0) / (2π) (Hz), the lab-frame frequency of the marginal mode."""
        kc = self.cutoff_wavenumber
        return None if kc is None else kc * (self.flow.u + self.c0) / (2.0 * math.pi)

    def most_unstable_wavenumber(self) -> float | None:
        """k (1/m) of the largest growth rate; None if it is approached only as k → ∞ or k → 0."""
        kc = self.cutoff_wavenumber
        if kc is None:
            return None
        res = minimize_scalar(lambda lk: -float(self.growth_rate(math.exp(lk))),
                              bounds=(math.log(kc) - 12.0, math.log(kc)), method="bounded",
                              options={"xatol": 1e-10})
        return math.exp(res.x)

    def short_wave_limit(self) -> float:
        """lim_{k→∞} growth rate (1/s) when inviscid: −p/2 + |G h0 A|/(2 c0)."""
        A = self.a - self.b * self.flow.Fr / (2.0 * self.flow.h)
        return (-self.G * self.b / self.c0 + self.G * self.flow.h * abs(A) / self.c0) / 2.0


def analyse(law: HystereticFriction, zeta: float, h: float, *, viscous: bool = False) -> StabilityAnalysis:
    """Linear stability of the steady uniform flow of thickness h (m) at ζ (rad); h in (0, 1] m as everywhere."""
    from ..ranges import MAX_THICKNESS, require_range

    require_range(h, name="h", low=0.0, high=MAX_THICKNESS, unit="m")
    flow = uniform_flow(law, zeta, h)
    a, b = friction_derivatives(law, flow.h, flow.Fr, flow.regime)
    nu = viscous_coefficient(law, zeta) if viscous else 0.0
    return StabilityAnalysis(flow=flow, G=law.g * math.cos(zeta), a=a, b=b, nu=nu)


def stability_summary(law: HystereticFriction, zeta: float, h: float, *, viscous: bool = False,
                      wavelength: float | None = None) -> dict[str, object]:
    """The ``retrogressive stability`` result as a dict of SI values (None where undefined)."""
    if wavelength is not None and not (math.isfinite(wavelength) and wavelength > 0):
        raise DomainError(f"wavelength = {wavelength!r} m must be a finite number > 0")
    an = analyse(law, zeta, h, viscous=viscous)
    k_max = an.most_unstable_wavenumber()
    note = ""
    if wavelength is not None:
        k = 2.0 * math.pi / wavelength
        growth = float(an.growth_rate(k))
        speed = an.phase_speed(k)
    elif k_max is not None:
        growth = float(an.growth_rate(k_max))
        speed = an.phase_speed(k_max)
    elif an.unstable:
        growth = an.short_wave_limit()
        speed = an.flow.u + an.c0
        note = "inviscid: the growth rate rises monotonically to its short-wave limit (reported); the grid selects the wavelength"
    else:
        growth = 0.0
        speed = float("nan")
        note = "stable: every mode decays; the growth rate tends to 0 from below as the wavelength grows"
    return {
        "Fr": an.flow.Fr, "Fr_critical": an.critical_froude, "unstable": bool(an.unstable),
        "growth_rate": growth, "wavelength": wavelength,
        "most_unstable_wavelength": None if k_max is None else 2.0 * math.pi / k_max,
        "cutoff_wavenumber": an.cutoff_wavenumber, "cutoff_frequency": an.cutoff_frequency,
        "phase_speed": speed, "h": an.flow.h, "u": an.flow.u, "regime": an.flow.regime,
        "nu": an.nu if viscous else None, "h_star": float(law.h_star(zeta)), "note": note,
    }


def simulate_growth_rate(law: HystereticFriction, zeta: float, h: float, wavelength: float, *, viscous: bool = False,
                         cells: int = 200, periods: int = 1, t_end: float | None = None, amplitude: float = 1e-4,
                         backend: str = "numba", limiter_theta: float = 2.0) -> tuple[float, float]:
    """Growth rate (1/s) of a small eigenmode of the uniform flow, measured with the time-dependent solver.

    A periodic domain of ``periods`` wavelengths holds the uniform flow plus the growing eigenvector
    (relative amplitude ``amplitude`` in h); the amplitude of the Fourier mode is fitted by least
    squares to log|ĥ(t)| over the second half of the run.  Returns (measured, predicted).
    """
    from ..solver import Boundary, Grid, Problem, SolverOptions, simulate

    an = analyse(law, zeta, h, viscous=viscous)
    k = 2.0 * math.pi / wavelength
    s1, s2 = an.roots(k)
    s = complex(s1 if s1.real >= s2.real else s2)
    predicted = s.real
    grid = Grid(x_min=0.0, x_max=periods * wavelength, cells=cells)
    x = grid.centres
    phase = np.exp(1j * k * x)
    h_hat = amplitude * h
    u_hat = -s * h_hat / (1j * k * h)  # continuity: s h' = −i k h0 u'
    h_init = h + (h_hat * phase).real
    u_init = an.flow.u + (u_hat * phase).real
    if t_end is None:
        t_end = min(3.0 / max(abs(predicted), 1e-3), 40.0 * wavelength / an.flow.u)
    problem = Problem(grid=grid, zeta=zeta, friction=law, left=Boundary.PERIODIC, right=Boundary.PERIODIC)
    options = SolverOptions(backend=backend, viscous=viscous, limiter_theta=limiter_theta)

    times: list[float] = []
    amps: list[float] = []

    class Recorder:
        interval = t_end / 40.0

        def start(self, sim):
            self(sim)

        def __call__(self, sim):
            times.append(sim.t)
            amps.append(abs(np.sum((sim.h - h) * np.conj(phase))) * 2.0 / cells)

        def finish(self, sim, status):
            pass

    simulate(problem, h_init=h_init, u_init=u_init, t_end=t_end, options=options, callbacks=[Recorder()])
    t = np.array(times)
    logs = np.log(np.array(amps))
    half = t >= t[-1] / 2
    slope = float(np.polyfit(t[half], logs[half], 1)[0])
    return slope, predicted
