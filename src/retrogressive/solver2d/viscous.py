r"""The 2-D depth-averaged viscous term ∇·(ν h^{3/2} D) (Baker, Barker & Gray 2016a), added to the momentum
equations of :class:`~.problem.Problem2D`; the 2-D form of :mod:`retrogressive.solver.viscous`.

The term.  ∂t(hū) + … = … + ∇·(ν h^{3/2} D) with D = ½(∇ū + (∇ū)ᵀ) the in-plane strain rate of the
depth-averaged velocity ū = (u, v) and ν the 1-D coefficient (:func:`~retrogressive.solver.viscous.viscous_coefficient`).  Componentwise

.. math::  F_x = \partial_x(K u_x) + \tfrac12\partial_y\bigl(K(u_y + v_x)\bigr),\qquad
           F_y = \tfrac12\partial_x\bigl(K(u_y + v_x)\bigr) + \partial_y(K v_y),\qquad K = \nu h^{3/2}.

Where this comes from, and what is not verified: the form ∇·(ν h^{3/2} D) is the one stated in issue 14,
attributed to Baker, Barker & Gray (2016a, J. Fluid Mech. 787, 367–395), of which
we have only the abstract (it confirms that the 1-D term is extended to 2-D by frame indifference).
What we checked: it is objective (D is; a rigid rotation carries no stress) and with v = 0 and no y
dependence it is exactly the 1-D term ∂x(ν h^{3/2} ∂x ū) of Gray & Edwards (2014) — a test checks
that the solver reduces to the 1-D viscous solver to 1e-12.  What we could NOT check against the paper:
(i) whether the in-plane tensor is D itself or its deviator D − ½ tr(D) I (the 1-D limit cannot tell:
the deviator would halve the 1-D term); (ii) whether the depth integration of the 3-D μ(I) stress
adds the normal-stress coupling of thin-film models (τ_zz = −τ_xx − τ_yy gives ∂x(K(2u_x + v_y)) in
place of ∂x(K u_x), i.e. factors up to 4 as noted for the 1-D ν); (iii) any factor in front of D.
A shear flow u(y) here feels ½∂y(K u_y), half of what ∂x(K u_x) gives a stretching flow u(x).

Discretisation: variational, so that the operator is symmetric negative semidefinite and dissipates
the discrete kinetic energy.  With U = (u, v) on the cells,

.. math::  \Phi_h = \Delta x\Delta y\Bigl[\sum_{x\ \rm faces} w K_f\Bigl(\frac{\Delta u}{\Delta x}\Bigr)^2
           + \sum_{y\ \rm faces} w K_f\Bigl(\frac{\Delta v}{\Delta y}\Bigr)^2
           + \sum_{\rm corners} 2 w K_c D_{xy,c}^2\Bigr],\qquad
           F = -\frac{1}{2\Delta x\Delta y}\frac{\partial\Phi_h}{\partial U} = -B^{\mathsf T} W (B U + b),

K_f = ν (mean h of the face's two cells)^{3/2} (as in 1-D), K_c = ν (mean of the corner's four cells)^{3/2},
D_xy,c = ½(u_y + v_x) at a corner from its four cells (each derivative the mean of two differences);
K = 0 on any face or corner touching a dry cell (h ≤ ε).  Φ_h = ∫ K D:D dA to second order, and the
first variation of ∫ K D:D is −2 ∫ ∇·(K D)·δU, so F → ∇·(K D) (second order; a test measures it).
Rows of B are the face and corner differences, W their weights w K, b the contribution of prescribed
(inflow) ghost velocities.  The only velocity fields of zero energy are rigid motions.

Boundaries, per side as in 1-D (the ghost cell of a side):
closed — no slip (ghost U = −U, h = h: the face gradient is 2u/Δx over the half cell inside, so the
face or corner weight is w = ½, exactly the 1-D wall 2K/Δx²); outflow — no stress (its faces and
corners carry none); inflow — the ghost carries the inflow state (h, u, v), w = 1 (as in 1-D); periodic
— wrap.  Corners of the domain (two non-periodic sides meeting) carry no corner stress.

Time stepping: operator splitting, as in 1-D.  After each KT step of length Δt, one backward-Euler step
(H − Δt A) U = H U* − Δt Bᵀ W b with h frozen (mass untouched), A = −BᵀWB over the moving cells only
(held cells: U = 0, a no-slip wall; dry cells: no stress).  The system is symmetric positive definite;
it is solved matrix-free (scipy.sparse products with B and Bᵀ) by Jacobi-preconditioned conjugate
gradients (:func:`conjugate_gradient`; relative residual 1e-14, starting from U*), with a sparse direct
solve (:func:`scipy.sparse.linalg.spsolve`) if that does not converge.  The rows of B are assembled by a
compiled loop over the rows that the moving cells touch, straight into CSR arrays (:func:`system_csr_numba`);
its vectorised twin :func:`_family_rows_numpy` gives the entries to scipy's COO → CSR conversion.  No cell
moving: nothing is done at all (a static layer stays bit for bit and costs nothing).

Statics, (3.8) in 2-D: a held cell that shares a face or corner with moving cells is released only when
|driving force + viscous traction| > g h cos ζ μ_start(h), the driving force being the scheme's own
(gravity and the KT flux divergences of :mod:`.kernels_numpy`, on the state after the KT step); friction
then acts on the excess.  No reversal: a moving cell whose new velocity points against U* (U·U* ≤ 0)
stops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ConfigError
from ..friction.custom import compiled_kernel_spec
from ..solver import kernels_numpy as k1
from ..solver.custom_law import friction_from_law
from ..solver.kernels_numpy import CLOSED, EPS, G_COS, G_SIN, INFLOW, OUTFLOW, PERIODIC
from ..solver.problem import VISCOUS_FORMS, SolverOptions
from ..solver.viscous import viscous_coefficient
from . import kernels_numpy as k2
from .kernels_numpy import X_MAX, X_MIN, Y_MAX, Y_MIN
from .problem import Problem2D

VERIFICATION = (
    "2-D viscous term (beyond the paper): verified: the form div(nu h^(3/2) D) is objective and reduces exactly to "
    "the 1-D term for a y-independent flow (tested to 1e-12); NOT verified (we have only the abstract of Baker, "
    "Barker & Gray 2016a): whether the tensor is D or its deviator, any thin-film normal-stress coupling (factors "
    "up to 4), the overall factor of nu, nor that a static cell feels the traction of its moving neighbour; "
    "effect: at 27.5 deg the front climbs about 10 % faster (9.95 against 8.96 cm/s) with a wider footprint, and "
    "near zeta_min a climbing failure can stop (docs/two_dimensional.md), changes that rest on the unverified parts"
)
"""What ``simulate2d --viscous`` states in its ``--help``, its text output and its JSON (``viscous_note``)."""

REAL, MIRROR, DATA, NO_STRESS = 0, 1, 2, 3
"""Kinds of the cells of the grid padded by one ghost layer: a cell, a no-slip mirror, a prescribed
inflow state, or a ghost whose faces carry no stress (outflow, or a corner of the domain)."""
CG_RTOL = 1e-14
"""Relative residual |r|/|rhs| at which the conjugate-gradient solve stops."""
CG_MAX_ITERATIONS = 1000


@dataclass(frozen=True)
class _Rows:
    """One family of rows of B: padded cells (rows, m), their coefficients on u and v, the static weight factor."""

    cells: np.ndarray
    coef_u: np.ndarray
    coef_v: np.ndarray
    factor: np.ndarray
    """w × (1 for faces, 2 for corners): ½ next to a closed side, 1 elsewhere."""
    incidence: np.ndarray
    """(cells, k): the rows in which each cell's (u, v) appears (itself or its mirror), −1 padded."""
    src: np.ndarray
    """(rows, m): the cell each slot reads (itself, or the cell it mirrors)."""
    real: np.ndarray
    """(rows, m): the slot is a cell or a mirror (else a prescribed inflow state)."""
    sign: np.ndarray
    """(rows, m): +1 for a cell, −1 for a no-slip mirror, 0 for an inflow state."""
    data_h: np.ndarray
    """(rows, m): the inflow thickness of the inflow slots (m)."""
    data_uv: np.ndarray
    """(rows,): b, the row's value from the inflow velocities alone (1/s)."""


@dataclass(frozen=True)
class ViscousSystem2D:
    """B, W and b of one state, restricted to the rows that touch a moving cell.

    Columns: u then v of the ``free`` (moving) cells in ``b_free``; u then v of the ``held`` wet cells
    that share a row with a moving cell in ``b_held`` (their velocity is 0; only their traction is needed).
    """

    free: np.ndarray
    """Flat indices of the moving cells (the unknowns)."""
    held: np.ndarray
    """Flat indices of the held cells that share a face or corner with a moving cell."""
    b_free: sp.csr_matrix
    b_held: sp.csr_matrix
    weight: np.ndarray
    """W: w K of each row (m³/s)."""
    data: np.ndarray
    """b: each row's difference from the prescribed ghost velocities (1/s)."""

    def matrix(self) -> sp.csr_matrix:
        """A = −BᵀWB on the moving cells (symmetric, negative semidefinite; m³/s per m², i.e. m/s)."""
        return -(self.b_free.T @ sp.diags(self.weight) @ self.b_free).tocsr()


@dataclass(frozen=True, kw_only=True)
class ViscousOperator2D:
    """The implicit 2-D viscous step of one problem: ν (m^{3/2}/s), grid, dry threshold and sides."""

    nu: float
    dx: float
    """Cell width downslope (m)."""
    dy: float
    """Cell width across the slope (m)."""
    eps: float
    """Dry threshold (m)."""
    shape: tuple[int, int]
    """(cells_y, cells_x)."""
    codes: tuple[int, int, int, int]
    """Boundary codes of [x_min, x_max, y_min, y_max]."""
    inflow: tuple[tuple[float, ...], ...]
    """(h, u, v[, first, end]) of each side (m, m/s; the gate's cells), used where the side is inflow."""
    compiled: bool = True
    """Assemble the rows with :func:`system_csr_numba` and the Jacobi diagonal with :func:`normal_diagonal_numba`
    (else the numpy twin :func:`_family_rows_numpy` with scipy's COO → CSR conversion, and ``np.bincount``)."""
    form: str = "symmetric"
    """'symmetric': ∇·(K D); 'thin-film': ∇·(½K (D + tr(D) I)) (:data:`~retrogressive.solver.problem.VISCOUS_FORMS`)."""
    friction_coefficient: Callable | None = field(default=None, compare=False)
    """μ(h, |hū|, params) for the static test: None = the kernels' built-in laws (the parameter slots);
    a law of one's own has empty slots and brings its own (:func:`.custom_law.friction_from_law`)."""

    @classmethod
    def from_problem(cls, problem: Problem2D, options: SolverOptions) -> "ViscousOperator2D":
        """Raises :class:`~retrogressive.errors.DomainError` where ν is undefined (ζ outside (ζ1, ζ2))."""
        nu = viscous_coefficient(problem.friction, problem.zeta)
        operator = cls(nu=nu, dx=problem.grid.dx, dy=problem.grid.dy, eps=options.dry_thickness,
                   shape=problem.grid.shape, codes=tuple(int(c) for c in problem.boundary_codes),
                   inflow=tuple(tuple(float(x) for x in row) for row in problem.inflow_table),
                   compiled=options.backend != "numpy", form=options.viscous_form,
                   friction_coefficient=None if compiled_kernel_spec(problem.friction) is not None
                   else friction_from_law(problem.friction))
        if operator.compiled:  # compile (or load) now, so that a run's stepping time excludes it
            sysm = operator.system(np.ones(operator.shape), np.ones(operator.shape, dtype=np.bool_))
            B = sysm.b_free
            normal_diagonal_numba(B.indptr, B.indices, B.data, sysm.weight, np.ones(B.shape[1]))
        return operator

    # ------------------------------------------------------------------ static structure of the grid
    def __post_init__(self) -> None:
        if self.form not in VISCOUS_FORMS:
            raise ConfigError(f"viscous form = {self.form!r}; valid forms are {', '.join(map(repr, VISCOUS_FORMS))}")
        ny, nx = self.shape
        kind, src, sign, data = _padded_map(ny, nx, self.codes, np.asarray(self.inflow, dtype=float))
        object.__setattr__(self, "_pad", (kind, src, sign, data))
        object.__setattr__(self, "_rows", _row_families(ny, nx, self.codes, kind, src, sign, data, self.dx, self.dy,
                                                          self.form))
        object.__setattr__(self, "_packed", None)  # the families as system_csr_numba takes them, on first use

    def system(self, h: np.ndarray, free: np.ndarray) -> ViscousSystem2D:
        """B, W, b for thickness ``h`` (frozen) with the cells ``free`` (bool, grid shape) as unknowns."""
        h_flat = h.ravel()
        free_flat = free.ravel()
        held_flat = (~free_flat) & (h_flat > self.eps)
        free_idx = np.flatnonzero(free_flat)
        held_col = np.full(h.size, -1, dtype=np.int64)
        n_free = free_idx.size
        column = np.full(h.size, -1, dtype=np.int64)
        column[free_idx] = np.arange(n_free)
        if self.compiled:
            return self._system_compiled(h_flat, free_flat, held_flat, free_idx, column, held_col)
        return self._system_twin(h_flat, free_flat, held_flat, free_idx, column, held_col)

    def _system_twin(self, h_flat, free_flat, held_flat, free_idx, column, held_col) -> ViscousSystem2D:
        """:meth:`system` by the numpy twin :func:`_family_rows_numpy` and scipy's COO → CSR conversion."""
        n_free = free_idx.size
        parts = []
        offset = 0
        for fam in self._rows:
            part = _family_rows_numpy(fam, free_idx, h_flat, free_flat, held_flat, column, n_free, self.eps, self.nu)
            rows, weight, fr, fc, fv, hr, hcell, hblock, hv = part
            if rows.size == 0:
                continue
            parts.append((weight, fam.data_uv[rows], fr + offset, fc, fv, hr + offset, hcell, hblock, hv))
            offset += rows.size
        if offset == 0:
            return _empty_system(free_idx)
        cat = np.concatenate
        hcell = cat([p[6] for p in parts])
        held_idx = np.unique(hcell)
        held_col[held_idx] = np.arange(held_idx.size)
        n_held = held_idx.size
        b_free = sp.csr_matrix((cat([p[4] for p in parts]), (cat([p[2] for p in parts]), cat([p[3] for p in parts]))),
                               shape=(offset, 2 * n_free))
        b_held = sp.csr_matrix((cat([p[8] for p in parts]), (cat([p[5] for p in parts]),
                                held_col[hcell] + cat([p[7] for p in parts]) * n_held)), shape=(offset, 2 * n_held))
        return ViscousSystem2D(free=free_idx, held=held_idx, b_free=b_free, b_held=b_held,
                               weight=cat([p[0] for p in parts]), data=cat([p[1] for p in parts]))

    def _system_compiled(self, h_flat, free_flat, held_flat, free_idx, column, held_col) -> ViscousSystem2D:
        """:meth:`system` by :func:`system_csr_numba`: the CSR arrays of B built directly, in the order (rows of
        each family in turn, columns sorted, repeated columns summed) of scipy's COO → CSR conversion that the
        numpy twin uses (a test checks the arrays equal)."""
        if 2 * sum(fam.src.size for fam in self._rows) >= 2 ** 31 - 1:  # int32 indices would overflow (scipy: int64)
            return self._system_twin(h_flat, free_flat, held_flat, free_idx, column, held_col)
        packed = self._packed
        if packed is None:
            packed = _pack_families(self._rows)
            object.__setattr__(self, "_packed", packed)
        n_free = free_idx.size
        held_mark = np.zeros(h_flat.size, dtype=np.bool_)
        (weight, data, f_ptr, f_idx, f_val, h_ptr, h_key, h_val) = system_csr_numba(
            *packed, free_idx, h_flat, free_flat, held_flat, column, n_free, self.eps, self.nu, held_mark)
        n_rows = weight.size
        if n_rows == 0:
            return _empty_system(free_idx)
        held_idx = np.flatnonzero(held_mark)  # = np.unique of the held cells met, sorted
        n_held = held_idx.size
        held_col[held_idx] = np.arange(n_held)
        block, cell = np.divmod(h_key, h_flat.size)
        b_free = sp.csr_matrix((f_val, f_idx, f_ptr), shape=(n_rows, 2 * n_free))
        b_held = sp.csr_matrix((h_val, held_col[cell] + block * n_held, h_ptr), shape=(n_rows, 2 * n_held))
        return ViscousSystem2D(free=free_idx, held=held_idx, b_free=b_free, b_held=b_held, weight=weight, data=data)

    # ------------------------------------------------------------------ explicit force (tests, statics)
    def force(self, h: np.ndarray, u: np.ndarray, v: np.ndarray,
              free: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """∇·(ν h^{3/2} D) per cell (m² s⁻², the rate of change of hū), explicit.

        ``free`` (default: every wet cell) are the cells whose (u, v) count; the others are held at 0.
        Free and held cells get their force (a held cell: the traction of its neighbours); others 0.
        """
        free = (h > self.eps) if free is None else free
        sysm = self.system(h, free)
        fx, fy = np.zeros(h.size), np.zeros(h.size)
        if sysm.weight.size == 0:
            return fx.reshape(h.shape), fy.reshape(h.shape)
        U = np.concatenate((u.ravel()[sysm.free], v.ravel()[sysm.free]))
        stress = sysm.weight * (sysm.b_free @ U + sysm.data)
        f_free = -(sysm.b_free.T @ stress)
        f_held = -(sysm.b_held.T @ stress)
        n, m = sysm.free.size, sysm.held.size
        fx[sysm.free], fy[sysm.free] = f_free[:n], f_free[n:]
        fx[sysm.held], fy[sysm.held] = f_held[:m], f_held[m:]
        return fx.reshape(h.shape), fy.reshape(h.shape)

    # ------------------------------------------------------------------ the implicit step
    def solve(self, h: np.ndarray, u_star: np.ndarray, v_star: np.ndarray, moving: np.ndarray, dt: float,
              sysm: ViscousSystem2D | None = None) -> tuple[np.ndarray, np.ndarray, ViscousSystem2D]:
        """Backward-Euler (u, v) after Δt for the moving cells (0 elsewhere), and the system used."""
        sysm = self.system(h, moving) if sysm is None else sysm
        idx = sysm.free
        n = idx.size
        u_new, v_new = np.zeros(h.size), np.zeros(h.size)
        U = self._solve_free(sysm, h.ravel()[idx], u_star.ravel()[idx], v_star.ravel()[idx], dt)
        u_new[idx], v_new[idx] = U[:n], U[n:]
        return u_new.reshape(h.shape), v_new.reshape(h.shape), sysm

    def _solve_free(self, sysm: ViscousSystem2D, hf, uf, vf, dt: float) -> np.ndarray:
        """(u, v) after Δt of the moving cells of ``sysm`` (thickness ``hf``, velocity (``uf``, ``vf``) before)."""
        U_star = np.concatenate((uf, vf))
        if sysm.weight.size == 0:  # moving cells with no stress on any face: unchanged
            return U_star
        return implicit_solve(sysm, np.concatenate((hf, hf)), U_star, dt, compiled=self.compiled)

    def step(self, h: np.ndarray, mx: np.ndarray, my: np.ndarray, dt: float, params: np.ndarray,
             codes: np.ndarray, inflow: np.ndarray) -> bool:
        """One implicit viscous step of length Δt on (hu, hv) in place (h unchanged); False if no cell moves.

        The arithmetic is done on the moving cells only (their velocity mx/h, the new momentum h u), the
        other cells keep their momentum but for the held cells that the static test releases."""
        moving = ((mx != 0.0) | (my != 0.0)) & (h > self.eps)
        if not moving.any():
            return False
        sysm = self.system(h, moving)
        idx = sysm.free
        hf = h.ravel()[idx]
        u_star = mx.ravel()[idx] / hf
        v_star = my.ravel()[idx] / hf
        U = self._solve_free(sysm, hf, u_star, v_star, dt)
        n = idx.size
        u_new, v_new = U[:n], U[n:]
        keep = u_new * u_star + v_new * v_star > 0.0  # no reversal: a cell turning back stops
        u_new = np.where(keep, u_new, 0.0)
        v_new = np.where(keep, v_new, 0.0)
        mx_new, my_new = mx.copy(), my.copy()
        if sysm.held.size:
            self._release_held(h, mx, my, np.concatenate((u_new, v_new)), sysm, dt, params, codes, inflow,
                               mx_new, my_new)
        mx_new.reshape(-1)[idx] = hf * u_new
        my_new.reshape(-1)[idx] = hf * v_new
        mx[:] = mx_new
        my[:] = my_new
        return True

    def _release_held(self, h, mx, my, U, sysm, dt, params, codes, inflow, mx_new, my_new) -> None:
        """2-D static test (3.8) with the viscous traction for the held cells of ``sysm``, ``U`` the new (u, v) of
        its moving cells (writes mx_new, my_new, contiguous copies of mx, my)."""
        idx = sysm.held
        m = idx.size
        traction = -(sysm.b_held.T @ (sysm.weight * (sysm.b_free @ U + sysm.data)))
        drive_x, drive_y = driving_force(h, mx, my, idx, params, codes, inflow)
        total_x, total_y = drive_x + traction[:m], drive_y + traction[m:]
        hj = h.ravel()[idx]
        mu = self.friction_coefficient or k2.friction_coefficient
        resist = params[G_COS] * hj * mu(hj, np.zeros(m), params)  # μ_start(h) at rest
        size = k2.vector_magnitude(total_x, total_y)
        release = size > resist
        if release.any():
            scale = dt * (1.0 - resist[release] / size[release])
            mx_new.reshape(-1)[idx[release]] = scale * total_x[release]
            my_new.reshape(-1)[idx[release]] = scale * total_y[release]


def _family_rows_numpy(fam: _Rows, free_idx, h_flat, free_flat, held_flat, column, n_free, eps, nu):
    """The rows of one family that hold a moving cell and touch no dry one (vectorised twin of
    :func:`system_csr_loops`, one family): (rows, weights, free entries (row, column, value), held entries
    (row, cell, block, value)); columns are u then v of the moving cells, block 0 = u, 1 = v."""
    mark = np.zeros(fam.cells.shape[0] + 1, dtype=np.bool_)
    mark[fam.incidence[free_idx]] = True  # −1 marks the spare last slot
    rows = np.flatnonzero(mark[:-1])  # the rows that hold a moving cell
    src, real = fam.src[rows], fam.real[rows]
    hs = np.where(real, h_flat[src], fam.data_h[rows])
    wet = (hs > eps).all(axis=1)
    rows, src, real, hs = rows[wet], src[wet], real[wet], hs[wet]
    mean = hs.mean(axis=1)
    weight = nu * mean * np.sqrt(mean) * fam.factor[rows]
    row_id = np.repeat(np.arange(rows.size), src.shape[1]).reshape(src.shape)
    f = real & free_flat[src]
    hd = real & held_flat[src]
    sign = fam.sign[rows]
    fr, fc, fv, hr, hcell, hblock, hv = [], [], [], [], [], [], []
    for coef, block in ((fam.coef_u, 0), (fam.coef_v, 1)):
        if not coef.any():
            continue
        value = coef[None, :] * sign
        fr.append(row_id[f]), fc.append(column[src[f]] + block * n_free), fv.append(value[f])
        hr.append(row_id[hd]), hcell.append(src[hd]), hblock.append(np.full(int(hd.sum()), block)), hv.append(value[hd])
    cat = np.concatenate
    return rows, weight, cat(fr), cat(fc), cat(fv), cat(hr), cat(hcell), cat(hblock), cat(hv)


def system_csr_loops(incidence, src, real, sign, data_h, factor, coef_u, coef_v, data_uv, free_idx, h_flat,
                     free_flat, held_flat, column, n_free, eps, nu, held_mark):
    """The rows of B (all families, each a tuple over them) that hold a moving cell and touch no dry one, as CSR
    arrays, in one pass over the rows that the moving cells' ``incidence`` marks (compiled as
    :func:`system_csr_numba`).

    Returns (weights, b, indptr, indices and values of B on the moving cells, indptr, keys and values of B on
    the held cells) and sets ``held_mark`` at each held cell met.  Each row's entries are its columns sorted and
    a repeated column (a cell and its mirror) summed, as scipy's COO → CSR conversion of the numpy twin gives
    them; the sums are exact in any order (the entries of a row and block are ±c for one c).  A held entry's key
    is block × cells + cell (block 0 = u, 1 = v), which sorts as its column will; a row's entries of both kinds are
    sorted in one list, the held ones after the moving ones (offset by 2 × moving cells).  Index arrays are int32, as
    scipy makes them (the caller checks that they fit).  The weight is
    ν mean^{3/2} × factor, the mean summed slot by slot."""
    n_families = len(src)
    n_cells = h_flat.size
    total_rows = 0
    for f in range(n_families):
        total_rows += src[f].shape[0]
    weight = np.empty(total_rows)
    data = np.empty(total_rows)
    f_ptr = np.empty(total_rows + 1, dtype=np.int32)
    h_ptr = np.empty(total_rows + 1, dtype=np.int32)
    n_slots = 0
    for f in range(n_families):
        n_slots = max(n_slots, src[f].shape[1])
    keys = np.empty(n_slots, dtype=np.int64)  # the entries of one row and block, moving cells' and held cells'
    vals = np.empty(n_slots)
    held_base = 2 * n_free  # a held entry's key is held_base + its own key: after every moving cell's column
    # the entries: at most 2 m per marked row; count the marked rows first
    marks = []
    cap = 0
    for f in range(n_families):
        inc = incidence[f]
        mark = np.zeros(src[f].shape[0], dtype=np.bool_)
        for c in free_idx:
            for k in range(inc.shape[1]):
                r = inc[c, k]
                if r >= 0:
                    mark[r] = True
        cap += 2 * src[f].shape[1] * int(mark.sum())
        marks.append(mark)
    f_idx = np.empty(cap, dtype=np.int32)
    f_val = np.empty(cap)
    h_key = np.empty(cap, dtype=np.int64)
    h_val = np.empty(cap)
    n_active = 0
    n_f = 0
    n_h = 0
    f_ptr[0] = 0
    h_ptr[0] = 0
    for f in range(n_families):
        fsrc, freal, fsign, fdata_h, ffactor, fcu, fcv, fdata_uv = (src[f], real[f], sign[f], data_h[f], factor[f],
                                                                    coef_u[f], coef_v[f], data_uv[f])
        mark = marks[f]
        m = fsrc.shape[1]
        for r in range(fsrc.shape[0]):
            if not mark[r]:
                continue
            wet = True
            total = 0.0
            for s in range(m):
                if freal[r, s]:
                    hs = h_flat[fsrc[r, s]]
                else:
                    hs = fdata_h[r, s]
                if not hs > eps:
                    wet = False
                total += hs
            if not wet:
                continue
            mean = total / m
            weight[n_active] = nu * mean * np.sqrt(mean) * ffactor[r]
            data[n_active] = fdata_uv[r]
            for block in range(2):
                n_e = 0
                for s in range(m):
                    coef = fcu[s] if block == 0 else fcv[s]
                    if coef == 0.0 or not freal[r, s]:
                        continue
                    cell = fsrc[r, s]
                    if free_flat[cell]:
                        key = column[cell] + block * n_free
                    elif held_flat[cell]:
                        held_mark[cell] = True
                        key = held_base + block * n_cells + cell
                    else:
                        continue
                    j = n_e
                    while j > 0 and keys[j - 1] > key:  # insertion sort (m <= 4), stable
                        keys[j] = keys[j - 1]
                        vals[j] = vals[j - 1]
                        j -= 1
                    keys[j] = key
                    vals[j] = coef * fsign[r, s]
                    n_e += 1
                i = 0
                while i < n_e:  # each key once, its values summed; the moving cells' keys come first
                    key = keys[i]
                    x = vals[i]
                    i += 1
                    while i < n_e and keys[i] == key:
                        x += vals[i]
                        i += 1
                    if key < held_base:
                        f_idx[n_f] = key
                        f_val[n_f] = x
                        n_f += 1
                    else:
                        h_key[n_h] = key - held_base
                        h_val[n_h] = x
                        n_h += 1
            n_active += 1
            f_ptr[n_active] = n_f
            h_ptr[n_active] = n_h
    return (weight[:n_active], data[:n_active], f_ptr[:n_active + 1], f_idx[:n_f], f_val[:n_f], h_ptr[:n_active + 1],
            h_key[:n_h], h_val[:n_h])


_COMPILED = {}


def _compiled(name, function):
    """``function`` compiled with Numba (``cache=True``, keyed on the kernels' sources), once."""
    if name not in _COMPILED:
        import numba as nb

        from ..numba_cache import key_on_kernel_sources

        key_on_kernel_sources()
        _COMPILED[name] = nb.njit(cache=True, nogil=True)(function)
    return _COMPILED[name]


def system_csr_numba(*args):
    """:func:`system_csr_loops` compiled with Numba (``cache=True``)."""
    return _compiled("system_csr", system_csr_loops)(*args)


def _pack_families(families) -> tuple:
    """The fields of the row families as :func:`system_csr_loops` takes them: one tuple per field."""
    def field(name, dtype):
        return tuple(np.ascontiguousarray(getattr(fam, name), dtype=dtype) for fam in families)

    return (field("incidence", np.int64), field("src", np.int64), field("real", np.bool_), field("sign", np.float64),
            field("data_h", np.float64), field("factor", np.float64), field("coef_u", np.float64),
            field("coef_v", np.float64), field("data_uv", np.float64))


def _empty_system(free_idx) -> ViscousSystem2D:
    """No row holds a moving cell (or every such row touches a dry cell)."""
    return ViscousSystem2D(free=free_idx, held=np.zeros(0, dtype=np.int64), b_free=sp.csr_matrix((0, 2 * free_idx.size)),
                           b_held=sp.csr_matrix((0, 0)), weight=np.zeros(0), data=np.zeros(0))


def implicit_solve(sysm: ViscousSystem2D, mass: np.ndarray, U_star: np.ndarray, dt: float,
                   compiled: bool = False) -> np.ndarray:
    """(H + Δt BᵀWB) U = H U* − Δt BᵀW b by Jacobi-preconditioned CG (:func:`conjugate_gradient`), matrix-free.

    ``compiled``: the Jacobi diagonal by :func:`normal_diagonal_numba`, the sums of ``np.bincount`` in its order
    (a test checks them equal bit for bit) without the COO copy of B."""
    B, BT = sysm.b_free, sysm.b_free.T  # csr and its csc transpose: both multiply without a conversion
    dtw = dt * sysm.weight
    rhs = mass * U_star - BT @ (dtw * sysm.data)
    if compiled:
        diag = normal_diagonal_numba(B.indptr, B.indices, B.data, dtw, mass)
    else:
        coo = B.tocoo()
        diag = mass + np.bincount(coo.col, weights=dtw[coo.row] * coo.data ** 2, minlength=mass.size)

    def apply(x):  # scipy's products: faster than a compiled loop doing the same sums (measured: 0.19 against 0.23 ms)
        return mass * x + BT @ (dtw * (B @ x))

    U, iterations = conjugate_gradient(apply, rhs, U_star, 1.0 / diag, CG_RTOL, CG_MAX_ITERATIONS)
    if iterations < 0:  # not converged (not seen in practice): a sparse direct solve
        M = (sp.diags(mass) + BT @ sp.diags(dtw) @ B).tocsc()
        U = spla.spsolve(M, rhs)
    return U


def normal_diagonal_loops(ptr, idx, val, dtw, mass):
    """diag(H + Δt BᵀWB) = mass + Σ_rows Δt w B², summed over B's entries in CSR order as ``np.bincount`` does
    (compiled as :func:`normal_diagonal_numba`)."""
    acc = np.zeros(mass.size)
    for r in range(ptr.size - 1):
        for k in range(ptr[r], ptr[r + 1]):
            acc[idx[k]] += dtw[r] * (val[k] * val[k])
    out = np.empty(mass.size)
    for i in range(mass.size):
        out[i] = mass[i] + acc[i]
    return out


def normal_diagonal_numba(*args):
    """:func:`normal_diagonal_loops` compiled with Numba (``cache=True``)."""
    return _compiled("normal_diagonal", normal_diagonal_loops)(*args)


def _dot(a, b):
    """a·b without BLAS: numpy's dot uses OpenBLAS threads, whose spinning on a loaded two-core machine made
    each dot of 40 000 numbers take 10 ms in place of 10 µs (measured); einsum's own loop does not."""
    return float(np.einsum("i,i->", a, b))


def conjugate_gradient(apply, rhs, x0, inv_diag, rtol, max_iterations):
    """Preconditioned conjugate gradients for a symmetric positive definite operator ``apply``.

    The textbook algorithm (Saad 2003, Alg. 9.1) with the preconditioner diag(inv_diag); stops when
    |r| ≤ rtol |rhs|.  Returns (x, iterations), iterations = −1 if ``max_iterations`` were not enough.
    ``tests/test_viscous2d.py`` checks it against :func:`scipy.sparse.linalg.spsolve`.  It replaces
    :func:`scipy.sparse.linalg.cg` only for :func:`_dot` (same iteration)."""
    x = np.array(x0, dtype=float, copy=True)
    r = rhs - apply(x)
    stop = (rtol * math.sqrt(_dot(rhs, rhs))) ** 2
    if _dot(r, r) <= stop:
        return x, 0
    z = inv_diag * r
    p = z.copy()
    rz = _dot(r, z)
    for iteration in range(1, max_iterations + 1):
        q = apply(p)
        alpha = rz / _dot(p, q)
        x += alpha * p
        r -= alpha * q
        if _dot(r, r) <= stop:
            return x, iteration
        z = inv_diag * r
        rz_new = _dot(r, z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x, -1


def driving_force(h, mx, my, cells, params, codes, inflow) -> tuple[np.ndarray, np.ndarray]:
    """Gravity and the KT flux divergences (m² s⁻²) of the numpy twin (:func:`.kernels_numpy.euler_stage`)
    at the flat indices ``cells``, each from the 5-cell lines through it (one batched call for both directions)."""
    ny, nx = h.shape
    hp, mxp, myp = (np.zeros((ny + 4, nx + 4)) for _ in range(3))
    hp[2:ny + 2, 2:nx + 2], mxp[2:ny + 2, 2:nx + 2], myp[2:ny + 2, 2:nx + 2] = h, mx, my
    k2.fill_ghosts(hp, mxp, myp, codes, inflow)
    j, i = np.divmod(cells, nx)
    line = np.arange(5)[:, None]
    rows_x, cols_x = (j + 2)[None, :], i[None, :] + line  # (5, n) cells along x
    rows_y, cols_y = j[None, :] + line, (i + 2)[None, :]
    # both directions in one call (the lines side by side: each column's arithmetic is its own, so the fluxes
    # are those of one call per direction bit for bit); x lines carry (mx, my), y lines (my, mx)
    n = cells.size
    lines = np.empty((3, 5, 2 * n))
    lines[0, :, :n], lines[1, :, :n], lines[2, :, :n] = (hp[rows_x, cols_x], mxp[rows_x, cols_x],
                                                         myp[rows_x, cols_x])
    lines[0, :, n:], lines[1, :, n:], lines[2, :, n:] = (hp[rows_y, cols_y], myp[rows_y, cols_y],
                                                         mxp[rows_y, cols_y])
    _, f_normal, f_tangential, _ = k2.sweep_fluxes(lines[0], lines[1], lines[2], params)
    fxm, fym = f_normal[:, :n], f_normal[:, n:]
    fxn, fyn = f_tangential[:, :n], f_tangential[:, n:]
    inv_dx, inv_dy = 1.0 / params[k1.DX], 1.0 / params[k2.DY]
    hj = h.ravel()[cells]
    drive_x = -(fxm[1] - fxm[0]) * inv_dx + params[G_SIN] * hj - (fyn[1] - fyn[0]) * inv_dy
    drive_y = -(fxn[1] - fxn[0]) * inv_dx - (fym[1] - fym[0]) * inv_dy
    return drive_x, drive_y


def _padded_map(ny, nx, codes, inflow):
    """Kind, source cell (flat), sign and (h, u, v) data of each cell of the grid padded by one ghost layer."""
    def axis(n, low, high):
        kinds = np.full(n + 2, REAL)
        index = np.arange(-1, n + 1)
        side = np.full(n + 2, -1)
        for pos, code, near, wrap, s in ((0, codes[low], 0, n - 1, low), (n + 1, codes[high], n - 1, 0, high)):
            side[pos] = s
            if code == PERIODIC:
                index[pos] = wrap
            elif code == CLOSED:
                kinds[pos], index[pos] = MIRROR, near
            elif code == INFLOW:
                kinds[pos], index[pos] = DATA, near
            else:  # OUTFLOW
                kinds[pos], index[pos] = NO_STRESS, near
        return kinds, index, side

    kx, ix, sx = axis(nx, X_MIN, X_MAX)
    ky, iy, sy = axis(ny, Y_MIN, Y_MAX)
    KY, KX = np.meshgrid(ky, kx, indexing="ij")
    IY, IX = np.meshgrid(iy, ix, indexing="ij")
    SY, SX = np.meshgrid(sy, sx, indexing="ij")
    kind = np.where(KX == REAL, KY, np.where(KY == REAL, KX, NO_STRESS))  # two ghost kinds: a domain corner
    src = IY * nx + IX
    sign = np.where(kind == REAL, 1.0, np.where(kind == MIRROR, -1.0, 0.0))
    side = np.where(KX != REAL, SX, SY)
    if inflow.shape[1] >= 5:  # a gate (issue 24): an inflow side's ghosts outside [first, end) are a closed wall
        along = np.where(KX != REAL, IY, IX)  # the cell index along the side of each ghost
        first = inflow[np.maximum(side, 0), 3]
        end = inflow[np.maximum(side, 0), 4]
        walled = (kind == DATA) & ~((along >= first) & (along < end))
        kind = np.where(walled, MIRROR, kind)
    sign = np.where(kind == REAL, 1.0, np.where(kind == MIRROR, -1.0, 0.0))
    data = np.zeros((3,) + kind.shape)
    is_data = kind == DATA
    for k in range(3):
        data[k][is_data] = inflow[side[is_data], k]
    return kind.ravel(), src.ravel(), sign.ravel(), data.reshape(3, -1)


def _incidence(cells, kind, src, n_cells):
    """For each cell, the rows of ``cells`` that hold it or its mirror, as a (n_cells, k) table padded with −1."""
    rows = np.repeat(np.arange(cells.shape[0]), cells.shape[1])
    flat = cells.ravel()
    real = kind[flat] <= MIRROR
    n_rows = max(cells.shape[0], 1)
    key = np.unique(src[flat][real] * n_rows + rows[real])  # (cell, row) pairs in their lexicographic order
    pairs = np.stack((key // n_rows, key % n_rows), axis=1)
    count = np.bincount(pairs[:, 0], minlength=n_cells)
    table = np.full((n_cells, max(int(count.max()) if count.size else 0, 1)), -1, dtype=np.int64)
    start = np.concatenate(([0], np.cumsum(count)[:-1]))
    slot = np.arange(pairs.shape[0]) - start[pairs[:, 0]]
    table[pairs[:, 0], slot] = pairs[:, 1]
    return table


def _row_families(ny, nx, codes, kind, src, sign, data, dx, dy, form="symmetric"):
    """x faces (Δu/Δx), y faces (Δv/Δy) and corners (D_xy) as padded-cell stencils, with their weight factors;
    the thin-film form halves them and adds a fourth family, tr D = u_x + v_y at the corners, with weight ½."""
    width = nx + 2
    P = np.arange((ny + 2) * width).reshape(ny + 2, width)
    x_wrap = codes[X_MIN] == PERIODIC
    y_wrap = codes[Y_MIN] == PERIODIC
    # faces c - 1/2 between padded columns c, c + 1 (real rows); a periodic side has one face, not two
    cx = slice(0, nx if x_wrap else nx + 1)
    cy = slice(0, ny if y_wrap else ny + 1)
    xf = np.stack((P[1:ny + 1, cx].ravel(), P[1:ny + 1, 1:][:, cx].ravel()), axis=1)
    yf = np.stack((P[cy, 1:nx + 1].ravel(), P[1:, 1:nx + 1][cy].ravel()), axis=1)
    # corners between padded rows r, r+1 and columns c, c+1: (a, b, c, d) = lower-left, lower-right, upper-left, upper-right
    a = P[cy, cx]
    b = P[cy, 1:][:, cx]
    c = P[1:, :][cy, cx]
    d = P[1:, 1:][cy, cx]
    co = np.stack((a.ravel(), b.ravel(), c.ravel(), d.ravel()), axis=1)
    ux, vy = 1.0 / dx, 1.0 / dy
    families = []
    # Energy density per form (F = −½ δΦ/δU): symmetric K D:D = K(u_x² + v_y² + 2 D_xy²);
    # thin-film ½K(D:D + (tr D)²) = ½K(u_x² + v_y² + 2 D_xy²) + ½K (u_x + v_y)²
    half = 0.5 if form == "thin-film" else 1.0
    stencils = [
        (xf, (-ux, ux), (0.0, 0.0), half),
        (yf, (0.0, 0.0), (-vy, vy), half),
        # D_xy = ½(u_y + v_x), u_y = (u_c + u_d − u_a − u_b)/(2Δy), v_x = (v_b + v_d − v_a − v_c)/(2Δx)
        (co, (-0.25 * vy, -0.25 * vy, 0.25 * vy, 0.25 * vy), (-0.25 * ux, 0.25 * ux, -0.25 * ux, 0.25 * ux), 2.0 * half)]
    if form == "thin-film":
        # tr D = u_x + v_y at the corner, u_x = (u_b + u_d − u_a − u_c)/(2Δx), v_y = (v_c + v_d − v_a − v_b)/(2Δy)
        stencils.append((co, (-0.5 * ux, 0.5 * ux, -0.5 * ux, 0.5 * ux), (-0.5 * vy, -0.5 * vy, 0.5 * vy, 0.5 * vy), 0.5))
    for cells, cu, cv, scale in stencils:
        kinds = kind[cells]
        factor = np.where(np.any(kinds == NO_STRESS, axis=1), 0.0,
                          np.where(np.any(kinds == MIRROR, axis=1), 0.5, 1.0)) * scale
        keep = factor > 0.0
        cells = cells[keep]
        cu, cv = np.array(cu), np.array(cv)
        is_data = kind[cells] == DATA
        families.append(_Rows(cells=cells, coef_u=cu, coef_v=cv, factor=factor[keep],
                              incidence=_incidence(cells, kind, src, ny * nx), src=src[cells],
                              real=kind[cells] <= MIRROR, sign=sign[cells], data_h=np.where(is_data, data[0][cells], 0.0),
                              data_uv=np.where(is_data, cu * data[1][cells] + cv * data[2][cells], 0.0).sum(axis=1)))
    return tuple(families)


def viscous_advance_2d(kernels, h, mx, my, moved, work, out, t, t_stop, max_steps, params, codes, inflow,
                       operator: ViscousOperator2D):
    """Like ``kernels.advance`` (same arguments and return tuple) with the implicit viscous step after every
    KT step; ``moved`` also records cells that the static test released."""
    steps = 0
    while t < t_stop:
        if steps >= max_steps:
            return t, steps, 1
        t_new, n_steps, code = kernels.advance(h, mx, my, moved, *work, out, t, t_stop, 1, params, codes, inflow)
        steps += int(n_steps)
        if code == 2:
            return t_new, steps, 2
        if operator.step(h, mx, my, t_new - t, params, codes, inflow):
            moved |= (mx != 0.0) | (my != 0.0)
            if not (np.all(np.isfinite(mx)) and np.all(np.isfinite(my))):
                return t_new, steps, 2
        t = t_new
    return t, steps, 0


__all__ = ["ViscousOperator2D", "ViscousSystem2D", "viscous_advance_2d", "driving_force", "implicit_solve", "conjugate_gradient"]
