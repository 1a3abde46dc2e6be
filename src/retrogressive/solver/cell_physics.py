"""Per-cell physics of the central schemes, written once and inlined into every compiled kernel.

The 1-D kernels (:mod:`.kernels_numba`, :mod:`.kernels_numba_parallel`) and the 2-D kernels
(:mod:`retrogressive.solver2d`) differ only in their loops; the reconstruction, the face flux
(KT and central-upwind), the friction law (3.6)–(3.8), the friction projection that never
reverses motion and the static test are these functions.  Each is ``inline="always"``, so the
loops compile to the same machine code as if written out by hand.  The plain-numpy twins are in
:mod:`.kernels_numpy` (1-D) and :mod:`retrogressive.solver2d.kernels_numpy` (2-D).

The cached machine code of every kernel that inlines these functions is keyed on this file too
(:func:`retrogressive.numba_cache.key_on_kernel_sources`), so a change here recompiles them.
"""

from __future__ import annotations

import math

import numba as nb

from ..numba_cache import key_on_kernel_sources
from .kernels_numpy import CLOSED, COULOMB, KT, LAW, NO_FRICTION, OUTFLOW, P0, PERIODIC, PRIMITIVE, RELEASE

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)

_JIT = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)
SQRT2 = math.sqrt(2.0)


@nb.njit(inline="always", **_JIT)
def limited_slope(qm, q0, qp, theta):
    """Generalised minmod of θ·backward, central, θ·forward differences."""
    fwd = qp - q0
    bwd = q0 - qm
    a = theta * bwd
    b = 0.5 * (fwd + bwd)
    c = theta * fwd
    # branch-free minmod: the least-modulus argument when all share a sign, else 0
    return max(min(min(a, b), c), 0.0) + min(max(max(a, b), c), 0.0)


@nb.njit(inline="always", **_JIT)
def desingularised_velocity(h, m, eps):
    """Desingularised velocity (Kurganov & Petrova 2007) and the matching momentum."""
    if h > eps:
        return m / h, m
    u = SQRT2 * h * m / math.sqrt(h * h * h * h + eps**4)
    return u, h * u


@nb.njit(inline="always", **_JIT)
def intermediate_weight(Fr, h, beta_star, kappa, release):
    """(Fr/β*)^κ of (3.7), its chord below Fr_ε = release/√h for κ < 1; see the numpy twin."""
    ratio = Fr / beta_star
    if kappa == 1.0:
        return ratio
    if kappa > 1.0 or release <= 0.0:
        return ratio**kappa
    fr_eps = min(release / math.sqrt(h), beta_star)
    if Fr < fr_eps:
        return (fr_eps / beta_star) ** kappa * (Fr / fr_eps)
    return ratio**kappa


@nb.njit(inline="always", **_JIT)
def friction_coefficient(h, m, law, mu1, mu2, mu3, L, beta, beta_star, kappa, release, g_cos, eps):
    """μ for one cell: μ(h, Fr) (3.6)–(3.7) when moving, the static maximum μ_start(h) at rest.

    The per-cell choices are selects, not branches (every candidate is computed; a 0/0 of a dry cell is
    never selected), so that loops over cells vectorise; the law code and κ are the same for every cell."""
    if law == NO_FRICTION:
        return 0.0
    if law == COULOMB:
        return mu1
    mu_start = mu3 + (mu2 - mu1) * L / (L + h)  # (3.8)
    Fr = abs(m) / (h * math.sqrt(g_cos * h)) if h > eps else 0.0
    mu_dyn = mu1 + (mu2 - mu1) * (L * Fr) / (L * Fr + h * beta)  # (3.6)
    mu_dyn_star = mu1 + (mu2 - mu1) * (L * beta_star) / (L * beta_star + h * beta)
    weight = intermediate_weight(Fr, h, beta_star, kappa, release)
    mu_int = weight * (mu_dyn_star - mu_start) + mu_start  # (3.7)
    mu = mu_dyn if Fr >= beta_star else mu_int
    return mu_start if m == 0.0 else mu


@nb.njit(inline="always", **_JIT)
def law_constants(params):
    """(law code, μ1, μ2, μ3, 𝓛, β, β*, κ, release) from the parameter vector."""
    return (int(params[LAW]), params[P0], params[P0 + 1], params[P0 + 2], params[P0 + 3], params[P0 + 4],
            params[P0 + 5], params[P0 + 6], params[RELEASE])


@nb.njit(inline="always", **_JIT)
def law_friction(h, m, g_cos, eps, law):
    """μ of one cell from its thickness, its momentum (signed, or the magnitude in 2-D) and the law
    (:func:`law_constants`).  The one place the kernels evaluate a law: a law of one's own replaces this
    function and :func:`law_constants` (:mod:`.compiled_law`); everything around it stays the same."""
    code, mu1, mu2, mu3, L, beta, beta_star, kappa, release = law
    return friction_coefficient(h, m, code, mu1, mu2, mu3, L, beta, beta_star, kappa, release, g_cos, eps)


@nb.njit(inline="always", **_JIT)
def kt_combination(q_l, q_r, f_l, f_r, a):
    """KT (Kurganov & Tadmor 2000, eq. 4.6): ½(f⁻ + f⁺) − ½a(q⁺ − q⁻)."""
    return 0.5 * (f_l + f_r) - 0.5 * a * (q_r - q_l)


@nb.njit(inline="always", **_JIT)
def central_upwind_combination(q_l, q_r, f_l, f_r, a_plus, a_minus, prod, inv):
    """Central-upwind (Kurganov, Noelle & Petrova 2001, eq. 3.7): (a⁺f⁻ − a⁻f⁺ + a⁺a⁻(q⁺ − q⁻))/(a⁺ − a⁻)."""
    return (a_plus * f_l - a_minus * f_r + prod * (q_r - q_l)) * inv


@nb.njit(inline="always", **_JIT)
def face_flux(h_l, m_l, h_r, m_r, g_cos, eps, scheme):
    """Flux at one face from its two reconstructed states: KT (Kurganov & Tadmor 2000, eq. 4.6) or
    central-upwind (Kurganov, Noelle & Petrova 2001); see :func:`.kernels_numpy.numerical_flux`."""
    u_l, m_l = desingularised_velocity(h_l, m_l, eps)
    u_r, m_r = desingularised_velocity(h_r, m_r, eps)
    c_l = math.sqrt(g_cos * h_l)
    c_r = math.sqrt(g_cos * h_r)
    f_l = m_l * u_l + 0.5 * g_cos * h_l * h_l
    f_r = m_r * u_r + 0.5 * g_cos * h_r * h_r
    if scheme == KT:
        a = max(abs(u_l) + c_l, abs(u_r) + c_r)
        return kt_combination(h_l, h_r, m_l, m_r, a), kt_combination(m_l, m_r, f_l, f_r, a), a
    a_plus = max(max(u_l + c_l, u_r + c_r), 0.0)
    a_minus = min(min(u_l - c_l, u_r - c_r), 0.0)
    span = a_plus - a_minus
    if not span > 0.0:
        return 0.0, 0.0, 0.0
    inv = 1.0 / span
    prod = a_plus * a_minus
    return (central_upwind_combination(h_l, h_r, m_l, m_r, a_plus, a_minus, prod, inv),
            central_upwind_combination(m_l, m_r, f_l, f_r, a_plus, a_minus, prod, inv), max(a_plus, -a_minus))


@nb.njit(inline="always", **_JIT)
def face_velocity(h, m, eps, wet):
    """:func:`desingularised_velocity`; with ``wet`` (a constant True at the call: the state is known to be
    thicker than ε) just (m/h, m), without the branch, so that a loop over such faces vectorises."""
    if wet:
        return m / h, m
    return desingularised_velocity(h, m, eps)


@nb.njit(inline="always", **_JIT)
def face_flux_2d(h_l, m_l, n_l, h_r, m_r, n_r, g_cos, eps, scheme, wet):
    """:func:`face_flux` for a 2-D face, plus the flux h ū_n v_t of the tangential momentum n = h v_t,
    carried by the normal flow with the same local speeds (v_t desingularised like ū).

    ``wet`` (constant True at the call) skips the desingularisation: the caller guarantees both states
    are thicker than ε and redoes the others with ``wet=False``.  The zero flux of a face with no wave
    speed is a select, not a branch, for the same reason; the arithmetic is that of :func:`face_flux`."""
    u_l, m_l = face_velocity(h_l, m_l, eps, wet)
    u_r, m_r = face_velocity(h_r, m_r, eps, wet)
    _, n_l = face_velocity(h_l, n_l, eps, wet)
    _, n_r = face_velocity(h_r, n_r, eps, wet)
    c_l = math.sqrt(g_cos * h_l)
    c_r = math.sqrt(g_cos * h_r)
    f_l = m_l * u_l + 0.5 * g_cos * h_l * h_l
    f_r = m_r * u_r + 0.5 * g_cos * h_r * h_r
    g_l = n_l * u_l
    g_r = n_r * u_r
    if scheme == KT:
        a = max(abs(u_l) + c_l, abs(u_r) + c_r)
        # a face dry on both sides has a = 0 and zero fluxes; with ``wet`` its 0/0 is selected away
        waves = a > 0.0
        return ((kt_combination(h_l, h_r, m_l, m_r, a) if waves else 0.0),
                (kt_combination(m_l, m_r, f_l, f_r, a) if waves else 0.0),
                (kt_combination(n_l, n_r, g_l, g_r, a) if waves else 0.0), (a if waves else 0.0))
    a_plus = max(max(u_l + c_l, u_r + c_r), 0.0)
    a_minus = min(min(u_l - c_l, u_r - c_r), 0.0)
    span = a_plus - a_minus
    moving = span > 0.0
    inv = 1.0 / (span if moving else 1.0)
    prod = a_plus * a_minus
    flux_h = central_upwind_combination(h_l, h_r, m_l, m_r, a_plus, a_minus, prod, inv)
    flux_m = central_upwind_combination(m_l, m_r, f_l, f_r, a_plus, a_minus, prod, inv)
    flux_n = central_upwind_combination(n_l, n_r, g_l, g_r, a_plus, a_minus, prod, inv)
    return ((flux_h if moving else 0.0), (flux_m if moving else 0.0), (flux_n if moving else 0.0),
            (max(a_plus, -a_minus) if moving else 0.0))


@nb.njit(inline="always", **_JIT)
def cell_variable(h, m, eps, recon):
    """The variable reconstructed besides h: hū (conservative) or the desingularised ū (primitive)."""
    if recon == PRIMITIVE:
        u, _ = desingularised_velocity(h, m, eps)
        return u
    return m


@nb.njit(inline="always", **_JIT)
def face_momentum(h, q, recon):
    """Face momentum from the reconstructed h and q: q itself, or h ū recomputed (primitive)."""
    if recon == PRIMITIVE:
        return h * q
    return q


@nb.njit(inline="always", **_JIT)
def cell_momentum(h, m, flux_m_left, flux_m_right, dt, inv_dx, g_sin, g_cos, eps, law):
    """New momentum and hold flag of one cell: driving force, friction that never reverses motion,
    and for a cell at rest the static test |driving| <= g h cos ζ μ_start(h) (3.8)."""
    driving = -(flux_m_right - flux_m_left) * inv_dx + g_sin * h
    resist = g_cos * h * law_friction(h, m, g_cos, eps, law)
    trial = m + dt * driving
    if abs(trial) <= dt * resist:
        return 0.0, m == 0.0
    return trial - dt * resist * (1.0 if trial > 0.0 else -1.0), False


@nb.njit(inline="always", **_JIT)
def boundary_mass_flux(flux, code, hold_inside, hold_wrapped):
    if code == CLOSED:
        return 0.0
    if code == OUTFLOW and hold_inside:
        return 0.0
    if code == PERIODIC and hold_inside and hold_wrapped:
        return 0.0
    return flux



# --- Two dimensions: the momentum is a vector (normal and tangential to a face) -----------------


@nb.njit(inline="always", **_JIT)
def reconstructed_face_flux(h_a, qn_a, qt_a, sh_a, sn_a, st_a, h_b, qn_b, qt_b, sh_b, sn_b, st_b,
                            g_cos, eps, scheme, recon, wet):
    """Fluxes (mass, normal momentum, tangential momentum) and local speed at the face between cells a
    (behind) and b (ahead), from their values (h, q_n, q_t; see :func:`cell_variable`) and limited slopes;
    ``wet`` as in :func:`face_flux_2d`."""
    h_l = h_a + 0.5 * sh_a
    h_r = h_b - 0.5 * sh_b
    m_l = face_momentum(h_l, qn_a + 0.5 * sn_a, recon)
    m_r = face_momentum(h_r, qn_b - 0.5 * sn_b, recon)
    n_l = face_momentum(h_l, qt_a + 0.5 * st_a, recon)
    n_r = face_momentum(h_r, qt_b - 0.5 * st_b, recon)
    return face_flux_2d(h_l, m_l, n_l, h_r, m_r, n_r, g_cos, eps, scheme, wet)


@nb.njit(inline="always", **_JIT)
def reconstructed_thickness(h_a, sh_a, h_b, sh_b):
    """The two face values of h between cells a (behind) and b (ahead), as :func:`reconstructed_face_flux` has them."""
    return h_a + 0.5 * sh_a, h_b - 0.5 * sh_b


@nb.njit(inline="always", **_JIT)
def vector_magnitude(a, b):
    """√(a² + b²), exactly |a| when b = 0 (and |b| when a = 0), so that a 2-D state without cross-slope
    motion follows the 1-D arithmetic bit for bit (selects, so that loops vectorise)."""
    full = math.sqrt(a * a + b * b)
    return abs(a) if b == 0.0 else (abs(b) if a == 0.0 else full)


@nb.njit(inline="always", **_JIT)
def cell_momentum_2d(h, mx, my, drive_x, drive_y, dt, g_cos, eps, law):
    """New momentum vector and hold flag of one 2-D cell.

    Friction acts against the motion with magnitude g h cos ζ μ(h, Fr), Fr = |u|/√(g h cos ζ), and
    never reverses it: if its impulse exceeds the momentum after the driving force, the cell stops.
    A cell at rest holds while the magnitude of the driving-force vector is at most
    g h cos ζ μ_start(h), the 2-D form of (3.8)."""
    m_abs = vector_magnitude(mx, my)
    resist = g_cos * h * law_friction(h, m_abs, g_cos, eps, law)
    trial_x = mx + dt * drive_x
    trial_y = my + dt * drive_y
    trial = vector_magnitude(trial_x, trial_y)
    cut = dt * resist
    stops = trial <= cut
    safe = 1.0 if stops else trial
    new_x = trial_x - cut * (trial_x / safe)
    new_y = trial_y - cut * (trial_y / safe)
    return (0.0 if stops else new_x), (0.0 if stops else new_y), stops & (m_abs == 0.0)


# --- 1-D wet fast path (vectorised pass A of the 1-D kernel) ------------------------------------

@nb.njit(inline="always", **_JIT)
def wet_cell_variable(h, m, recon):
    """:func:`cell_variable` of a cell thicker than ε, without the branch (so that a loop over cells
    vectorises); only for a grid whose cells are all thicker than ε."""
    return m / h if recon == PRIMITIVE else m


@nb.njit(inline="always", **_JIT)
def wet_face_flux(h_l, m_l, h_r, m_r, g_cos, scheme):
    """:func:`face_flux` of a face whose two states are both thicker than ε, with the same arithmetic
    (bit for bit) but selects in place of branches, so that a loop over faces vectorises; the caller
    redoes faces with a side at or below ε with :func:`face_flux`.  It is the normal part of
    :func:`face_flux_2d` with ``wet`` set (the unused tangential part compiles away)."""
    flux_h, flux_m, _, speed = face_flux_2d(h_l, m_l, 0.0, h_r, m_r, 0.0, g_cos, 0.0, scheme, True)
    return flux_h, flux_m, speed
