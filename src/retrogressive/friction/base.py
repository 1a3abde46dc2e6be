"""The narrow interface every basal friction law offers to the solver and the exact solutions.

A friction law is a small frozen strategy object.  The solver and the exact travelling wave need
two things from it:

* ``mu(h, Fr)`` — the friction coefficient of moving material (Fr > 0), vectorised;
* ``mu_start(h)`` — the largest friction that material at rest can supply (Fr = 0); the actual
  static friction (3.8) is the smaller of this and the driving term, see :func:`static_friction`.

The package's own classes also offer ``kernel_spec()`` — an integer code and seven floats — which
lets the compiled kernels run them; a law of any other class, or a subclass that overrides a
friction method, is evaluated through its own ``mu`` and ``mu_start`` (numpy backend) and refused by
the numba backends (:mod:`retrogressive.friction.custom`).  ``describe()`` is optional metadata.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike


@runtime_checkable
class FrictionLaw(Protocol):
    """Protocol of a basal friction law μ(h, Fr) with a static (Fr = 0) maximum."""

    name: str

    def mu(self, h: ArrayLike, Fr: ArrayLike) -> np.ndarray: ...

    def mu_start(self, h: ArrayLike) -> np.ndarray: ...


# Integer codes understood by the compiled kernels (internal; users pass law objects).
KERNEL_NO_FRICTION = 0
KERNEL_COULOMB = 1
KERNEL_HYSTERETIC = 2


def static_friction(mu_start: ArrayLike, driving: ArrayLike) -> np.ndarray:
    """Static friction (3.8): ``min(mu_start, |tan ζ - ∂h/∂x|)``.

    ``driving`` is the net driving term ``tan ζ - ∂h/∂x`` (dimensionless); the static friction
    balances it exactly unless it exceeds the maximum ``mu_start``, when the layer yields.
    """
    return np.minimum(np.asarray(mu_start, dtype=float), np.abs(np.asarray(driving, dtype=float)))


def as_nonnegative_array(x: ArrayLike, name: str) -> np.ndarray:
    """Float array with every entry finite-or-inf and >= 0, else a DomainError naming the value."""
    from ..errors import DomainError

    arr = np.asarray(x, dtype=float)
    bad = np.isnan(arr) | (arr < 0)
    if np.any(bad):
        value = float(arr[bad].flat[0]) if arr.ndim else float(arr)  # 1.0, not np.float64(1.0)
        raise DomainError(f"{name} = {value!r} is invalid; it must be a number >= 0")
    return arr
