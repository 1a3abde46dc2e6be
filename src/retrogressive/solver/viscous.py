r"""The depth-averaged viscous term ∂x(ν h^{3/2} ∂x ū) of Gray & Edwards (2014), added to (3.2).

Treatment: operator splitting.  After each Kurganov–Tadmor step of length Δt (which does not see
the term, so its CFL step is unchanged), one backward-Euler step of

.. math::  \partial_t (h\bar u) = \partial_x(\nu h^{3/2} \partial_x \bar u)

with h frozen (so mass is untouched and balances exactly as without the term).  Discretely, for
the moving cells j,

.. math::  h_j u_j^{new} - \frac{\Delta t}{\Delta x^2}\bigl(K_{j+1/2}(u_{j+1}^{new} - u_j^{new})
           - K_{j-1/2}(u_j^{new} - u_{j-1}^{new})\bigr) = h_j u_j^{*},
           \qquad K_{j+1/2} = \nu \Bigl(\tfrac{h_j + h_{j+1}}{2}\Bigr)^{3/2},

a diagonally dominant tridiagonal system (unconditionally stable: the time step never shrinks),
solved with :func:`scipy.linalg.solve_banded` (numpy backend) or the compiled Thomas solver
:func:`thomas_numba` (numba backends; :func:`thomas_numpy` is its plain twin).

Statics.  A cell at rest (hū = 0 after the step) is never solved for: its row is the identity
and it acts on its moving neighbours as a no-slip wall (ū = 0).  A dry cell (h ≤ ε) carries no
stress: K = 0 on its faces.  The static test (3.8) includes the viscous stress: a held cell
bordering moving cells is released only when the total force — gravity, the discrete pressure
gradient and the viscous traction of its neighbours — exceeds the static friction μ_start g cos ζ h;
friction then acts on the excess.  A layer with no moving cell is not touched at all, so it stays
bit for bit.  The no-reversal rule is re-applied: a cell whose velocity would change sign stops.

Boundaries: closed — no slip at the wall (ghost ū = −ū); outflow — no stress; inflow — the ghost
carries the inflow velocity (and, for a time-periodic inflow, its thickness at the end of the step); periodic — a cyclic system (Sherman–Morrison) when every cell moves,
otherwise the ring is cut at a cell at rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.linalg import solve_banded

from ..errors import ConfigError, DomainError
from ..friction.custom import compiled_kernel_spec
from . import kernels_numpy as kn
from .custom_law import friction_from_law
from .problem import Boundary, Problem, SolverOptions

VERIFICATION = (
    "viscous term (beyond the paper, which neglects it for planar failures): verified: the form "
    "d/dx(nu h^(3/2) du/dx) and the dependence of nu on zeta, L and beta (re-derived from a Bagnold mu(I) flow, "
    "docs/stability.md); NOT verified: the overall factor of nu (the tensor convention of Gray & Edwards 2014 "
    "could make it up to 4x larger), nor that a static cell feels the traction of its moving neighbour; effect: "
    "the fig. 7 wave (27.5 deg, h0 = 1 mm) is about 11 % faster (10.09 against 9.06 cm/s, simulate's default "
    "numerics; 12 % with the paper's), a change that rests on the unverified factor"
)
"""What ``simulate --viscous`` states in its ``--help``, its text output and its JSON (``viscous_note``)."""


def viscous_coefficient(law, zeta: float) -> float:
    r"""ν (m^{3/2} s⁻¹) of ∂x(ν h^{3/2} ∂x ū) for the hysteretic law at slope ζ (rad).

    .. math::  \nu = \frac{2\mathcal{L}}{9\beta}\sqrt{g}\,\frac{\sin\zeta}{\sqrt{\cos\zeta}}
               \frac{\tan\zeta_2 - \tan\zeta}{\tan\zeta - \tan\zeta_1}

    Gray & Edwards (2014, J. Fluid Mech. 755, 503), as quoted in issue 14 (the Russell et al.
    paper does not print it; of Gray & Edwards we have only the abstract, which confirms the
    derivation — the in-plane deviatoric stress integrated through the depth with the steady
    uniform pressure and velocity profiles — a viscosity ∝ h^{3/2} with an angle-dependent
    coefficient, and that coefficient turning negative outside the angles of steady uniform
    flow, as (tan ζ2 − tan ζ)/(tan ζ − tan ζ1) does outside (ζ1, ζ2)).  What we verified: depth-
    integrating the μ(I) viscosity η = μ p/|γ̇| of a Bagnold flow (I uniform,
    γ̇ = (5/2)(ū/h)√(1 − z/h), p = ρ g cos ζ (h − z), μ = tan ζ), weighted by the Bagnold shape
    u(z)/ū = (5/3)(1 − (1 − z/h)^{3/2}) (∂x u = (u/ū) ∂x ū), gives ∫η/ρ (u/ū) dz = (2/9) μ g cos ζ h³/ū,
    and the flow rule (3.9) with h_stop (3.10), ū = β √(g cos ζ) h^{3/2}/h_stop, turns this into
    exactly ν h^{3/2}: the 2/9, √g sin ζ/√cos ζ and (tan ζ2 − tan ζ)/(tan ζ − tan ζ1) all follow.
    What we could not verify: the tensor convention that fixes the overall factor (τ = 2ηD with
    the τ_zz correction of the pressure would multiply it by up to 4).  ν is defined only for
    ζ1 < ζ < ζ2 (infinite at ζ1, zero at ζ2).
    """
    for attr in ("L", "beta", "zeta1", "zeta2", "g"):
        if not hasattr(law, attr):
            raise ConfigError(f"the viscous term needs a hysteretic friction law (zeta1, zeta2, L, beta); "
                              f"{type(law).__name__} has no {attr}")
    lo, hi = law.zeta1, law.zeta2
    if not (math.isfinite(zeta) and lo < zeta < hi):
        raise DomainError(f"viscous coefficient nu is undefined at slope angle {math.degrees(zeta):.12g} deg; "
                          f"valid angles are (zeta1, zeta2) = ({math.degrees(lo):.6g}, {math.degrees(hi):.6g}) deg")
    t = math.tan(zeta)
    mu1, mu2 = math.tan(law.zeta1), math.tan(law.zeta2)
    return (2.0 * law.L / (9.0 * law.beta)) * math.sqrt(law.g) * math.sin(zeta) / math.sqrt(math.cos(zeta)) \
        * (mu2 - t) / (t - mu1)


# ---------------------------------------------------------------------------------- tridiagonal solvers
def thomas_numpy(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Thomas algorithm (plain twin of :func:`thomas_numba`): lower[0] and upper[-1] are unused."""
    n = diag.shape[0]
    cp = np.empty(n)
    dp = np.empty(n)
    cp[0] = upper[0] / diag[0]
    dp[0] = rhs[0] / diag[0]
    for i in range(1, n):
        den = diag[i] - lower[i] * cp[i - 1]
        cp[i] = upper[i] / den
        dp[i] = (rhs[i] - lower[i] * dp[i - 1]) / den
    x = np.empty(n)
    x[n - 1] = dp[n - 1]
    for i in range(n - 2, -1, -1):
        x[i] = dp[i] - cp[i] * x[i + 1]
    return x


_COMPILED_THOMAS = []


def thomas_numba(lower, diag, upper, rhs):
    """The Thomas algorithm compiled with Numba (``cache=True``); same arithmetic as :func:`thomas_numpy`."""
    if not _COMPILED_THOMAS:
        import numba as nb

        from ..numba_cache import key_on_kernel_sources

        key_on_kernel_sources()
        _COMPILED_THOMAS.append(nb.njit(cache=True)(thomas_numpy))
    return _COMPILED_THOMAS[0](lower, diag, upper, rhs)


def implicit_line_loops(h, u_star, moving, nu, eps, r, d0, r0, d1, r1):
    """Assembly and Thomas solve of the non-periodic system of :meth:`ViscousOperator.solve` in loops.

    The compiled path (:func:`implicit_line_numba`); :meth:`ViscousOperator.solve` with the numpy
    backend (vectorised assembly, LAPACK) is its twin, checked by ``tests/test_viscous.py``.
    """
    n = h.shape[0]
    K = np.zeros(n + 1)  # K[j] = face j-1/2; the two end faces carry no stress here
    for j in range(1, n):
        if h[j - 1] > eps and h[j] > eps:
            mean = 0.5 * (h[j - 1] + h[j])
            K[j] = nu * mean * np.sqrt(mean)
    lower = np.zeros(n)
    diag = np.empty(n)
    upper = np.zeros(n)
    rhs = np.empty(n)
    for j in range(n):
        if moving[j]:
            diag[j] = h[j] + r * (K[j] + K[j + 1])
            rhs[j] = h[j] * u_star[j]
            if j > 0 and moving[j - 1]:
                lower[j] = -r * K[j]
            if j < n - 1 and moving[j + 1]:
                upper[j] = -r * K[j + 1]
        else:
            diag[j] = 1.0
            rhs[j] = 0.0
    if moving[0]:
        diag[0] += r * d0
        rhs[0] += r * r0
    if moving[n - 1]:
        diag[n - 1] += r * d1
        rhs[n - 1] += r * r1
    x = thomas_numpy(lower, diag, upper, rhs)
    for j in range(n):
        if not moving[j]:
            x[j] = 0.0
    return x


_COMPILED_LINE = []


def implicit_line_numba(h, u_star, moving, nu, eps, r, d0, r0, d1, r1):
    """:func:`implicit_line_loops` compiled with Numba (``cache=True``)."""
    if not _COMPILED_LINE:
        import numba as nb

        thomas = nb.njit(cache=True)(thomas_numpy)
        src_globals = {"np": np, "thomas_numpy": thomas}
        func = type(implicit_line_loops)(implicit_line_loops.__code__, src_globals, "implicit_line_loops")
        _COMPILED_LINE.append(nb.njit(cache=False)(func))
    return _COMPILED_LINE[0](h, u_star, moving, nu, eps, r, d0, r0, d1, r1)


def solve_banded_tridiagonal(lower, diag, upper, rhs):
    """The same system with LAPACK (:func:`scipy.linalg.solve_banded`)."""
    ab = np.zeros((3, diag.shape[0]))
    ab[0, 1:] = upper[:-1]
    ab[1] = diag
    ab[2, :-1] = lower[1:]
    return solve_banded((1, 1), ab, rhs)


def solve_cyclic(lower, diag, upper, rhs, corner_low, corner_up, solver):
    """Cyclic tridiagonal system (A[0, n-1] = corner_low, A[n-1, 0] = corner_up) by Sherman–Morrison."""
    n = diag.shape[0]
    gamma = -diag[0]
    d = diag.copy()
    d[0] -= gamma
    d[n - 1] -= corner_up * corner_low / gamma
    x = solver(lower, d, upper, rhs)
    w = np.zeros(n)
    w[0] = gamma
    w[n - 1] = corner_up
    z = solver(lower, d, upper, w)
    factor = (x[0] + corner_low * x[n - 1] / gamma) / (1.0 + z[0] + corner_low * z[n - 1] / gamma)
    return x - factor * z


# ---------------------------------------------------------------------------------- the operator
def face_coefficients(h: np.ndarray, nu: float, eps: float, periodic: bool) -> np.ndarray:
    """K_{j+1/2} = ν ((h_j + h_{j+1})/2)^{3/2} at the n−1 interior faces (n if periodic, last = wrap); 0 next to dry cells."""
    right = np.roll(h, -1) if periodic else h[1:]
    left = h if periodic else h[:-1]
    mean = 0.5 * (left + right)
    K = nu * mean * np.sqrt(mean)
    return np.where((left > eps) & (right > eps), K, 0.0)


def viscous_force(u: np.ndarray, h: np.ndarray, nu: float, dx: float, eps: float, periodic: bool) -> np.ndarray:
    """∂x(ν h^{3/2} ∂x ū) per cell (m² s⁻²), explicit, zero stress at non-periodic ends (for tests and the static check)."""
    K = face_coefficients(h, nu, eps, periodic)
    if periodic:
        flux = K * (np.roll(u, -1) - u) / dx
        return (flux - np.roll(flux, 1)) / dx
    flux = np.concatenate(([0.0], K * (u[1:] - u[:-1]) / dx, [0.0]))
    return (flux[1:] - flux[:-1]) / dx


@dataclass(frozen=True, kw_only=True)
class ViscousOperator:
    """The implicit viscous step of one problem: ν (m^{3/2}/s), grid spacing and boundaries."""

    nu: float
    dx: float
    """Cell width (m)."""
    eps: float
    """Dry threshold (m)."""
    left: Boundary
    right: Boundary
    inflow: tuple[float, float, float, float]
    """(h_left, u_left, h_right, u_right) of inflow boundaries (m, m/s)."""
    compiled: bool = True
    friction_coefficient: object = field(default=None, compare=False)
    """μ(h, hū, params) for the static test of a law of one's own (its kernel slots are empty); None: the
    hysteretic law's slots."""

    @classmethod
    def from_problem(cls, problem: Problem, options: SolverOptions) -> "ViscousOperator":
        left, right = problem.inflow_left, problem.inflow_right
        if options.backend != "numpy":  # compile now, so that a run's stepping time excludes it
            one = np.ones(4)
            core_step_numba(one, one, 1.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0)
            _interface_fluxes()
            thomas_numba(one, one + 2.0, one, one)
        return cls(nu=viscous_coefficient(problem.friction, problem.zeta), dx=problem.grid.dx,
                   eps=options.dry_thickness, left=problem.left, right=problem.right,
                   inflow=(left.h if left else 0.0, left.u if left else 0.0,
                           right.h if right else 0.0, right.u if right else 0.0),
                   compiled=options.backend != "numpy",
                   friction_coefficient=None if compiled_kernel_spec(problem.friction) is not None
                   else friction_from_law(problem.friction))

    def _solver(self):
        return thomas_numba if self.compiled else solve_banded_tridiagonal

    def _end(self, kind: Boundary, h_end: float, h_in: float, u_in: float) -> tuple[float, float]:
        """(diagonal addition, rhs addition) / (Δt/Δx²) of the boundary face for the end cell."""
        if kind is Boundary.CLOSED and h_end > self.eps:
            K = self.nu * h_end ** 1.5
            return 2.0 * K, 0.0  # wall at the face: ū = 0 half a cell away
        if kind is Boundary.INFLOW and h_end > self.eps and h_in > self.eps:
            K = self.nu * (0.5 * (h_end + h_in)) ** 1.5
            return K, K * u_in
        return 0.0, 0.0

    def solve(self, h: np.ndarray, u_star: np.ndarray, moving: np.ndarray, dt: float) -> np.ndarray:
        """Backward-Euler ū after Δt for the moving cells; cells not moving return 0."""
        n = h.shape[0]
        r = dt / (self.dx * self.dx)
        periodic = self.left is Boundary.PERIODIC
        if self.compiled and not periodic:
            d0, r0 = self._end(self.left, h[0], self.inflow[0], self.inflow[1])
            d1, r1 = self._end(self.right, h[-1], self.inflow[2], self.inflow[3])
            return implicit_line_numba(h, u_star, moving, self.nu, self.eps, r, d0, r0, d1, r1)
        K = face_coefficients(h, self.nu, self.eps, periodic)
        Kr = K if periodic else np.concatenate((K, [0.0]))       # face j+1/2 of cell j
        Kl = np.roll(Kr, 1) if periodic else np.concatenate(([0.0], K))  # face j-1/2 of cell j
        nb_right = np.roll(moving, -1) if periodic else np.concatenate((moving[1:], [False]))
        nb_left = np.roll(moving, 1) if periodic else np.concatenate(([False], moving[:-1]))
        diag = h + r * (Kl + Kr)
        rhs = h * u_star
        if not periodic:
            d0, r0 = self._end(self.left, h[0], self.inflow[0], self.inflow[1])
            d1, r1 = self._end(self.right, h[-1], self.inflow[2], self.inflow[3])
            diag[0] += r * d0
            rhs[0] += r * r0
            diag[-1] += r * d1
            rhs[-1] += r * r1
        lower = np.where(moving & nb_left, -r * Kl, 0.0)   # a held neighbour is ū = 0: no-slip
        upper = np.where(moving & nb_right, -r * Kr, 0.0)
        diag = np.where(moving, diag, 1.0)
        rhs = np.where(moving, rhs, 0.0)
        solver = self._solver()
        if periodic and moving.all():
            return solve_cyclic(lower, diag, upper, rhs, lower[0], upper[-1], solver)
        if periodic:  # cut the ring at a cell at rest
            shift = int(np.argmin(moving))
            idx = np.roll(np.arange(n), -shift)
            lo, up = lower[idx].copy(), upper[idx].copy()
            out = np.empty(n)
            out[idx] = solver(lo, diag[idx], up, rhs[idx])
            return np.where(moving, out, 0.0)
        return np.where(moving, solver(lower, diag, upper, rhs), 0.0)

    def step(self, h: np.ndarray, m: np.ndarray, dt: float, params: np.ndarray, codes: np.ndarray,
             inflow: np.ndarray, t: float = 0.0) -> None:
        """Apply one implicit viscous step of length Δt, ending at time ``t`` (s), to hū in place (h is unchanged)."""
        if inflow.shape[0] > 4 and np.any(inflow[4:] != 0.0):  # time-periodic inflow: its h at t
            now = (kn.inflow_thickness(inflow[0], inflow[4], inflow[5], inflow[6], t), self.inflow[1],
                   kn.inflow_thickness(inflow[2], inflow[7], inflow[8], inflow[9], t), self.inflow[3])
            if now != self.inflow:
                return replace(self, inflow=now).step(h, m, dt, params, codes, inflow, t)
        periodic = self.left is Boundary.PERIODIC
        if self.compiled and not periodic:
            r = dt / (self.dx * self.dx)
            d0, r0 = self._end(self.left, h[0], self.inflow[0], self.inflow[1])
            d1, r1 = self._end(self.right, h[-1], self.inflow[2], self.inflow[3])
            m_new, u_new, edge, count = core_step_numba(h, m, self.nu, self.eps, r, d0, r0, d1, r1)
            if count == 0:
                return
        else:
            moving = (m != 0.0) & (h > self.eps)
            if not moving.any():
                return
            u_star = np.where(moving, m / np.where(moving, h, 1.0), 0.0)
            u_new = self.solve(h, u_star, moving, dt)
            # no reversal: a cell whose velocity would change sign stops
            keep = moving & (np.sign(u_new) == np.sign(u_star))
            m_new = np.where(moving, np.where(keep, h * u_new, 0.0), m)
            u_new = np.where(keep, u_new, 0.0)
            held = (~moving) & (h > self.eps)
            nb = (np.roll(moving, 1) | np.roll(moving, -1)) if periodic else \
                np.concatenate(([False], moving[:-1])) | np.concatenate((moving[1:], [False]))
            edge = held & nb
        if edge.any():
            self._release_held(h, m, u_new, np.flatnonzero(edge), dt, params, codes, inflow, m_new, t)
        m[:] = m_new

    def _release_held(self, h, m, u, edges, dt, params, codes, inflow, m_new, t=0.0) -> None:
        """Static test (3.8) with the viscous traction for the held cells ``edges`` (writes m_new).

        ``u`` is the new velocity, 0 in cells not moving.  The driving force is the scheme's own:
        gravity and the KT momentum fluxes (:func:`.kernels_numpy.interface_fluxes`) at the cell's
        two faces, evaluated on the state before the viscous step.
        """
        periodic = self.left is Boundary.PERIODIC
        n = h.shape[0]
        hp = np.zeros(n + 4)
        mp = np.zeros(n + 4)
        hp[2:n + 2] = h
        mp[2:n + 2] = m
        kn.fill_ghosts(hp, mp, codes, inflow, t)
        # one call for all edge cells: their 5-cell windows side by side; window w holds the cell at
        # 5w + 2 and its faces are interfaces 5w and 5w + 1 (the others straddle windows, unused)
        window = edges[:, None] + np.arange(5)
        _, flux_m, _ = _interface_fluxes()(hp[window].ravel(), mp[window].ravel(), params)
        first = 5 * np.arange(edges.size)
        hj = h[edges]
        driving = -(flux_m[first + 1] - flux_m[first]) / self.dx + params[kn.G_SIN] * hj
        right = (edges + 1) % n
        left = edges - 1
        hr, hl = h[right], h[left]
        mean_r, mean_l = 0.5 * (hj + hr), 0.5 * (hj + hl)
        k_right = np.where(hr > self.eps, self.nu * mean_r * np.sqrt(mean_r), 0.0)
        k_left = np.where(hl > self.eps, self.nu * mean_l * np.sqrt(mean_l), 0.0)
        if not periodic:
            k_right = np.where(edges < n - 1, k_right, 0.0)
            k_left = np.where(edges > 0, k_left, 0.0)
        traction = (k_right * u[right] + k_left * u[left]) / (self.dx * self.dx)  # u_j = 0
        mu1, mu2, mu3, L = params[kn.P0:kn.P0 + 4]  # the hysteretic law's slots (the only law with nu)
        resist = params[kn.G_COS] * hj * (mu3 + (mu2 - mu1) * L / (L + hj))  # μ_start(h) g cos ζ h, (3.8)
        if self.friction_coefficient is not None:  # a law of one's own: empty slots, its own μ_start
            resist = params[kn.G_COS] * hj * self.friction_coefficient(hj, np.zeros(hj.size), params)
        total = driving + traction
        release = np.abs(total) > resist
        if release.any():
            m_new[edges[release]] = (dt * (total - resist * np.sign(total)))[release]


_FLUXES = []


def _interface_fluxes():
    """:func:`.kernels_numpy.interface_fluxes` compiled with Numba from the twin's own code (same arithmetic,
    ~30x faster on the few cells of the static check); the plain numpy function if that fails to compile."""
    if not _FLUXES:
        try:
            import numba as nb

            def rebind(func, **names):
                return nb.njit(type(func)(func.__code__, {"np": np, **names}))

            slopes = rebind(kn._slopes, _minmod3=nb.njit(kn._minmod3))
            fluxes = rebind(kn.interface_fluxes, _slopes=slopes, _velocity=nb.njit(kn._velocity),
                            G_COS=kn.G_COS, THETA=kn.THETA, EPS=kn.EPS)
            probe = np.linspace(1e-3, 2e-3, 8)
            params = np.array([9.0, 1.0, 1e-4, 0.25, 1.0, 1e-9, 0.0, 2.0, 0.4, 0.6, 0.45, 2e-4, 0.14, 0.19, 1.0])
            if not all(np.array_equal(a, b) for a, b in zip(fluxes(probe, probe * 0.1, params),
                                                              kn.interface_fluxes(probe, probe * 0.1, params))):
                raise ValueError("compiled fluxes differ from the twin")
            _FLUXES.append(fluxes)
        except Exception:  # the twin changed shape: use it as it is
            _FLUXES.append(kn.interface_fluxes)
    return _FLUXES[0]


def core_step_loops(h, m, nu, eps, r, d0, r0, d1, r1):
    """The non-periodic viscous step in loops (compiled as :func:`core_step_numba`).

    Returns (new hū, new ū (0 where not moving), held cells bordering moving ones, moving count);
    cells not moving keep their hū.  Twin: the vectorised path of :meth:`ViscousOperator.step`.
    """
    n = h.shape[0]
    moving = np.zeros(n, dtype=np.bool_)
    u_star = np.zeros(n)
    count = 0
    for j in range(n):
        if m[j] != 0.0 and h[j] > eps:
            moving[j] = True
            u_star[j] = m[j] / h[j]
            count += 1
    m_new = m.copy()
    u_new = np.zeros(n)
    edge = np.zeros(n, dtype=np.bool_)
    if count == 0:
        return m_new, u_new, edge, count
    x = implicit_line_loops(h, u_star, moving, nu, eps, r, d0, r0, d1, r1)
    for j in range(n):
        if moving[j]:
            if (x[j] > 0.0) == (u_star[j] > 0.0) and x[j] != 0.0:
                m_new[j] = h[j] * x[j]
                u_new[j] = x[j]
            else:
                m_new[j] = 0.0  # no reversal: the cell stops
        elif h[j] > eps and ((j > 0 and moving[j - 1]) or (j < n - 1 and moving[j + 1])):
            edge[j] = True
    return m_new, u_new, edge, count


_COMPILED_CORE = []


def core_step_numba(h, m, nu, eps, r, d0, r0, d1, r1):
    """:func:`core_step_loops` compiled with Numba."""
    if not _COMPILED_CORE:
        import numba as nb

        thomas = nb.njit(cache=True)(thomas_numpy)
        line = nb.njit(type(implicit_line_loops)(implicit_line_loops.__code__, {"np": np, "thomas_numpy": thomas}))
        core = type(core_step_loops)(core_step_loops.__code__, {"np": np, "implicit_line_loops": line})
        _COMPILED_CORE.append(nb.njit(core))
    return _COMPILED_CORE[0](h, m, nu, eps, r, d0, r0, d1, r1)


def viscous_advance(kernels, h, m, work, t, t_stop, max_steps, params, codes, inflow, operator: ViscousOperator):
    """Like ``kernels.advance`` but with the implicit viscous step after every KT step (same return tuple)."""
    steps = 0
    out_l = 0.0
    out_r = 0.0
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, out_l, out_r, 1
        t_new, n_steps, dl, dr, code = kernels.advance(h, m, *work, t, t_stop, 1, params, codes, inflow)
        steps += int(n_steps)
        out_l += dl
        out_r += dr
        if code == 2:
            return t_new, steps, out_l, out_r, 2
        operator.step(h, m, t_new - t, params, codes, inflow, t_new)
        t = t_new
        if not np.all(np.isfinite(m)):
            return t, steps, out_l, out_r, 2
    return t, steps, out_l, out_r, 0


__all__ = ["ViscousOperator", "viscous_coefficient", "viscous_advance", "viscous_force", "thomas_numba",
           "thomas_numpy", "solve_banded_tridiagonal", "solve_cyclic", "implicit_line_loops", "implicit_line_numba",
           "core_step_loops", "core_step_numba"]
