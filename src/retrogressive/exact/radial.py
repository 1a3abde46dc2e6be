r"""A fine-grid reference for radially symmetric shallow water: the radial dam break.

A radially symmetric 2-D shallow-water flow (flat bed, no friction) with radial velocity u(r, t)
obeys the 1-D system

.. math::

    h_t + (h u)_r = -\frac{h u}{r}, \qquad
    (h u)_t + \left(h u^2 + \tfrac12 g h^2\right)_r = -\frac{h u^2}{r}.

It has no closed-form solution for a dam break, so the reference is a converged numerical one on
a radial grid much finer than any 2-D grid it is compared with.  The scheme solves the same
equations in the equivalent finite-volume form on annuli [r_{i-1/2}, r_{i+1/2}] (area per radian
r_i Δr exactly):

.. math::

    \frac{d}{dt}(r_i Δr\, U_i) = -\left(r_{i+1/2} F_{i+1/2} - r_{i-1/2} F_{i-1/2}\right)
        + \left(0,\ \tfrac12 g h_i^2 Δr\right),

which is conservative for the volume, needs no condition at r = 0 (the face there has zero
length) and keeps a lake at rest exactly (the pressure through the faces balances the source).
Faces: HLL flux (Einfeldt speeds) between states reconstructed linearly in (h, hu) with the
generalised minmod limiter (θ); time: SSP-RK2 (Heun) with Δt = cfl Δr / max(|u| + √(g h)).
Second order where the flow is smooth, which :mod:`tests.test_radial_reference` measures, and it
reduces to the planar Stoker dam break far from the axis, which the same tests check.

:func:`solve_radial` has a numba kernel and a plain-numpy twin (``backend``) that a test checks
against each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..errors import ConfigError
from ..numba_cache import key_on_kernel_sources

key_on_kernel_sources()  # before this module's first cache=True kernel (retrogressive.numba_cache)

__all__ = ["RadialSolution", "RadialDamBreak", "solve_radial", "radial_dam_break", "RADIAL_BACKENDS"]

RADIAL_BACKENDS = ("numba", "numpy")
_CLOSED, _OUTFLOW = 0, 1


@dataclass(frozen=True, kw_only=True)
class RadialDamBreak:
    """A column of depth ``h_inside`` (m) for r <= ``radius`` (m) in still water of depth ``h_outside`` (m), at rest."""

    h_inside: float
    h_outside: float
    radius: float
    g: float = 9.81
    """Gravitational acceleration (m s⁻²)."""

    def __post_init__(self) -> None:
        for name, unit in (("h_inside", "m"), ("h_outside", "m"), ("radius", "m"), ("g", "m/s^2")):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigError(f"RadialDamBreak {name} = {value!r} {unit} must be a finite number > 0")


@dataclass(frozen=True)
class RadialSolution:
    """The radial state at time ``t`` (s): cell centres ``r`` (m), depth ``h`` (m), radial momentum ``hu`` (m² s⁻¹)."""

    r: np.ndarray
    h: np.ndarray
    hu: np.ndarray
    t: float
    steps: int

    @property
    def dr(self) -> float:
        return float(self.r[1] - self.r[0])

    def volume(self) -> float:
        """Volume per radian ∫ h r dr (m³ rad⁻¹)."""
        return float(np.sum(self.h * self.r) * self.dr)

    def depth_at(self, radius: np.ndarray) -> np.ndarray:
        """h (m) at the radii ``radius`` (m), linear between cell centres (constant beyond the end centres)."""
        return np.interp(np.asarray(radius, dtype=float), self.r, self.h)

    def front_radius(self, h_ambient: float, tolerance: float = 1e-6) -> float:
        """The largest radius (m) where h differs from the still ambient depth by more than ``tolerance`` (relative)."""
        disturbed = np.nonzero(np.abs(self.h - h_ambient) > tolerance * h_ambient)[0]
        return float(self.r[disturbed[-1]]) if disturbed.size else float(self.r[0])


# ----------------------------------------------------------------------------- numpy twin
def _minmod3(a, b, c):
    return np.where((a > 0) & (b > 0) & (c > 0), np.minimum(np.minimum(a, b), c),
                    np.where((a < 0) & (b < 0) & (c < 0), np.maximum(np.maximum(a, b), c), 0.0))


def _pad(v, sign, inner, outer):
    """Two ghost cells each side: mirror (closed; ``sign`` -1 negates, for the momentum) or copy (outflow)."""
    lo = sign * v[1::-1] if inner == _CLOSED else np.array([v[0], v[0]])
    hi = sign * v[:-3:-1] if outer == _CLOSED else np.array([v[-1], v[-1]])
    return np.concatenate([lo, v, hi])


def _hll(hl, ql, hr, qr, g):
    ul = np.where(hl > 0, ql / np.where(hl > 0, hl, 1.0), 0.0)
    ur = np.where(hr > 0, qr / np.where(hr > 0, hr, 1.0), 0.0)
    cl = np.sqrt(g * hl)
    cr = np.sqrt(g * hr)
    sl = np.minimum(np.minimum(ul - cl, ur - cr), 0.0)
    sr = np.maximum(np.maximum(ul + cl, ur + cr), 0.0)
    fl_h, fl_q = ql, ql * ul + 0.5 * g * hl * hl
    fr_h, fr_q = qr, qr * ur + 0.5 * g * hr * hr
    width = sr - sl
    safe = np.where(width > 0, width, 1.0)
    fh = np.where(width > 0, (sr * fl_h - sl * fr_h + sl * sr * (hr - hl)) / safe, 0.0)
    fq = np.where(width > 0, (sr * fl_q - sl * fr_q + sl * sr * (qr - ql)) / safe, 0.5 * g * hl * hl)
    return fh, fq, np.maximum(sr, -sl)


def _rhs_numpy(h, q, r_faces, r_centres, dr, g, theta, inner, outer):
    hp = _pad(h, 1.0, inner, outer)
    qp = _pad(q, -1.0, inner, outer)
    sh = _minmod3(theta * (hp[1:-1] - hp[:-2]), 0.5 * (hp[2:] - hp[:-2]), theta * (hp[2:] - hp[1:-1]))
    sq = _minmod3(theta * (qp[1:-1] - qp[:-2]), 0.5 * (qp[2:] - qp[:-2]), theta * (qp[2:] - qp[1:-1]))
    # padded cells 1 .. n+2 have slopes sh[0 .. n+1]; face k (k = 0..n) lies between padded k+1 and k+2
    hl = hp[1:-2] + 0.5 * sh[:-1]
    ql = qp[1:-2] + 0.5 * sq[:-1]
    hr = hp[2:-1] - 0.5 * sh[1:]
    qr = qp[2:-1] - 0.5 * sq[1:]
    fh, fq, speed = _hll(hl, ql, hr, qr, g)
    area_h = r_faces * fh
    area_q = r_faces * fq
    volume = r_centres * dr
    dh = -(area_h[1:] - area_h[:-1]) / volume
    dq = (-(area_q[1:] - area_q[:-1]) + 0.5 * g * h * h * dr) / volume
    return dh, dq, float(np.max(speed))


def _advance_numpy(h, q, r_faces, r_centres, dr, g, theta, cfl, inner, outer, t, t_end, max_steps):
    steps = 0
    while t < t_end and steps < max_steps:
        dh, dq, a = _rhs_numpy(h, q, r_faces, r_centres, dr, g, theta, inner, outer)
        dt = cfl * dr / a if a > 0 else t_end - t
        if dt >= t_end - t:
            dt = t_end - t
        h1 = h + dt * dh
        q1 = q + dt * dq
        dh1, dq1, _ = _rhs_numpy(h1, q1, r_faces, r_centres, dr, g, theta, inner, outer)
        h[:] = 0.5 * (h + (h1 + dt * dh1))
        q[:] = 0.5 * (q + (q1 + dt * dq1))
        t = t_end if dt >= t_end - t else t + dt
        steps += 1
        if not (np.all(np.isfinite(h)) and np.all(h >= 0)):
            return t, steps, 2
    return t, steps, 0


# ----------------------------------------------------------------------------- numba kernel
_JIT = dict(cache=True, nogil=True, error_model="numpy")


@nb.njit(inline="always", **_JIT)
def _minmod3_nb(a, b, c):
    if a > 0 and b > 0 and c > 0:
        return min(min(a, b), c)
    if a < 0 and b < 0 and c < 0:
        return max(max(a, b), c)
    return 0.0


@nb.njit(**_JIT)
def _pad_nb(v, vp, sign, inner, outer):
    n = v.size
    vp[2:n + 2] = v
    if inner == 0:
        vp[1] = sign * v[0]
        vp[0] = sign * v[1]
    else:
        vp[1] = v[0]
        vp[0] = v[0]
    if outer == 0:
        vp[n + 2] = sign * v[n - 1]
        vp[n + 3] = sign * v[n - 2]
    else:
        vp[n + 2] = v[n - 1]
        vp[n + 3] = v[n - 1]


@nb.njit(**_JIT)
def _rhs_nb(h, q, hp, qp, sh, sq, fh, fq, dh, dq, r_faces, r_centres, dr, g, theta, inner, outer):
    n = h.size
    _pad_nb(h, hp, 1.0, inner, outer)
    _pad_nb(q, qp, -1.0, inner, outer)
    for k in range(n + 2):
        c = k + 1
        sh[k] = _minmod3_nb(theta * (hp[c] - hp[c - 1]), 0.5 * (hp[c + 1] - hp[c - 1]), theta * (hp[c + 1] - hp[c]))
        sq[k] = _minmod3_nb(theta * (qp[c] - qp[c - 1]), 0.5 * (qp[c + 1] - qp[c - 1]), theta * (qp[c + 1] - qp[c]))
    amax = 0.0
    for k in range(n + 1):
        hl = hp[k + 1] + 0.5 * sh[k]
        ql = qp[k + 1] + 0.5 * sq[k]
        hr = hp[k + 2] - 0.5 * sh[k + 1]
        qr = qp[k + 2] - 0.5 * sq[k + 1]
        ul = ql / hl if hl > 0 else 0.0
        ur = qr / hr if hr > 0 else 0.0
        cl = math.sqrt(g * hl)
        cr = math.sqrt(g * hr)
        sl = min(min(ul - cl, ur - cr), 0.0)
        sr = max(max(ul + cl, ur + cr), 0.0)
        width = sr - sl
        if width > 0:
            fh[k] = (sr * ql - sl * qr + sl * sr * (hr - hl)) / width
            fq[k] = (sr * (ql * ul + 0.5 * g * hl * hl) - sl * (qr * ur + 0.5 * g * hr * hr)
                     + sl * sr * (qr - ql)) / width
        else:
            fh[k] = 0.0
            fq[k] = 0.5 * g * hl * hl
        fh[k] *= r_faces[k]
        fq[k] *= r_faces[k]
        amax = max(amax, max(sr, -sl))
    for i in range(n):
        volume = r_centres[i] * dr
        dh[i] = -(fh[i + 1] - fh[i]) / volume
        dq[i] = (-(fq[i + 1] - fq[i]) + 0.5 * g * h[i] * h[i] * dr) / volume
    return amax


@nb.njit(**_JIT)
def _advance_numba(h, q, r_faces, r_centres, dr, g, theta, cfl, inner, outer, t, t_end, max_steps):
    n = h.size
    hp = np.empty(n + 4)
    qp = np.empty(n + 4)
    sh = np.empty(n + 2)
    sq = np.empty(n + 2)
    fh = np.empty(n + 1)
    fq = np.empty(n + 1)
    dh = np.empty(n)
    dq = np.empty(n)
    h1 = np.empty(n)
    q1 = np.empty(n)
    steps = 0
    while t < t_end and steps < max_steps:
        a = _rhs_nb(h, q, hp, qp, sh, sq, fh, fq, dh, dq, r_faces, r_centres, dr, g, theta, inner, outer)
        dt = cfl * dr / a if a > 0 else t_end - t
        if dt >= t_end - t:
            dt = t_end - t
        for i in range(n):
            h1[i] = h[i] + dt * dh[i]
            q1[i] = q[i] + dt * dq[i]
        _rhs_nb(h1, q1, hp, qp, sh, sq, fh, fq, dh, dq, r_faces, r_centres, dr, g, theta, inner, outer)
        bad = 0
        for i in range(n):
            h[i] = 0.5 * (h[i] + (h1[i] + dt * dh[i]))
            q[i] = 0.5 * (q[i] + (q1[i] + dt * dq[i]))
            if not (h[i] >= 0.0 and q[i] - q[i] == 0.0):
                bad += 1
        t = t_end if dt >= t_end - t else t + dt
        steps += 1
        if bad > 0:
            return t, steps, 2
    return t, steps, 0



# ----------------------------------------------------------------------------- drivers
def solve_radial(h: np.ndarray, hu: np.ndarray, *, r_min: float = 0.0, r_max: float, t_end: float, g: float,
                 inner: str = "closed", outer: str = "outflow", cfl: float = 0.45, theta: float = 1.5,
                 backend: str = "numba", max_steps: int = 10**8) -> RadialSolution:
    """Advance the radial shallow-water equations from cell averages ``h`` (m), ``hu`` (m² s⁻¹) on
    [r_min, r_max] (m) to ``t_end`` (s).  ``inner``/``outer``: 'closed' (a wall; at r_min = 0 the axis) or
    'outflow' (zero gradient)."""
    h = np.array(h, dtype=float)
    q = np.array(hu, dtype=float)
    n = h.size
    if n < 4 or q.shape != h.shape:
        raise ConfigError(f"radial state needs h and hu of one shape with >= 4 cells, got {h.shape} and {q.shape}")
    if not (math.isfinite(r_min) and math.isfinite(r_max) and 0.0 <= r_min < r_max):
        raise ConfigError(f"radial domain [{r_min!r}, {r_max!r}] m must satisfy 0 <= r_min < r_max")
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ConfigError(f"t_end = {t_end!r} s must be a finite number >= 0")
    if not (0 < cfl <= 0.5):
        raise ConfigError(f"cfl = {cfl!r} must lie in (0, 0.5]")
    if not (1.0 <= theta <= 2.0):
        raise ConfigError(f"theta = {theta!r} must lie in [1, 2]")
    sides = {"closed": _CLOSED, "outflow": _OUTFLOW}
    for name, value in (("inner", inner), ("outer", outer)):
        if value not in sides:
            raise ConfigError(f"{name} = {value!r} is not a radial boundary; valid: closed, outflow")
    if backend not in RADIAL_BACKENDS:
        raise ConfigError(f"backend = {backend!r} is not a radial backend; valid: {', '.join(RADIAL_BACKENDS)}")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(q)) and np.all(h > 0)):
        raise ConfigError("radial initial state must be finite with h > 0 everywhere (the scheme has no dry cells)")
    dr = (r_max - r_min) / n
    r_faces = r_min + np.arange(n + 1) * dr
    r_centres = r_min + (np.arange(n) + 0.5) * dr
    args = (r_faces, r_centres, dr, float(g), float(theta), float(cfl), sides[inner], sides[outer], 0.0,
            float(t_end), int(max_steps))
    advance = _advance_numba if backend == "numba" else _advance_numpy
    t, steps, code = advance(h, q, *args)
    if code == 2:
        raise FloatingPointError(f"the radial solution became negative or non-finite at t = {t:.6g} s")
    if t < t_end:
        raise RuntimeError(f"radial solver used its {max_steps} steps before t_end = {t_end!r} s (t = {t:.6g} s)")
    return RadialSolution(r=r_centres, h=h, hu=q, t=float(t), steps=int(steps))


def radial_dam_break(problem: RadialDamBreak, *, t: float, r_max: float, cells: int, backend: str = "numba",
                     **options) -> RadialSolution:
    """The radial dam break on [0, r_max] (m) at ``cells`` cells, to time ``t`` (s); outflow at r_max.

    The initial cell averages are exact: the annulus containing the dam radius gets the area-weighted mean.
    """
    if not (isinstance(cells, int) and cells >= 4):
        raise ConfigError(f"cells = {cells!r} must be an integer >= 4")
    if not (math.isfinite(r_max) and r_max > problem.radius):
        raise ConfigError(f"r_max = {r_max!r} m must exceed the dam radius {problem.radius!r} m")
    edges = np.arange(cells + 1) * (r_max / cells)
    inside = np.clip(edges, 0.0, problem.radius) ** 2
    fraction = (inside[1:] - inside[:-1]) / (edges[1:] ** 2 - edges[:-1] ** 2)
    h = problem.h_outside + (problem.h_inside - problem.h_outside) * fraction
    return solve_radial(h, np.zeros_like(h), r_min=0.0, r_max=r_max, t_end=t, g=problem.g, inner="closed",
                        outer="outflow", backend=backend, **options)
