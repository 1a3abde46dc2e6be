"""Typed, frozen descriptions of a simulation: grid, boundaries, physics and numerical options."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import numpy as np

from ..errors import ArgumentTypeError, ConfigError
from ..friction.base import FrictionLaw
from ..ranges import MAX_DRY_THICKNESS, MAX_GRAVITY, require_cell_size, require_range, require_speed
from ..units import require_count, require_real


@dataclass(frozen=True, kw_only=True)
class Grid:
    """A uniform 1-D finite-volume grid on [x_min, x_max] (m) with ``cells`` cells."""

    x_min: float
    x_max: float
    cells: int

    def __post_init__(self) -> None:
        require_real(self.x_min, name="Grid x_min", unit="m")
        require_real(self.x_max, name="Grid x_max", unit="m")
        if not (math.isfinite(self.x_min) and math.isfinite(self.x_max) and self.x_max > self.x_min):
            raise ConfigError(f"grid needs finite x_min < x_max, got [{self.x_min!r}, {self.x_max!r}] m")
        object.__setattr__(self, "cells", require_count(self.cells, name="Grid cells", minimum=4))
        require_cell_size((self.x_max - self.x_min) / self.cells, name="Grid dx")

    @classmethod
    def from_spacing(cls, *, length: float, dx: float, x_min: float = 0.0) -> "Grid":
        """A grid on [x_min, x_min + length] with spacing as close to ``dx`` as divides the length."""
        if not (dx > 0 and length > 0):
            raise ConfigError(f"need length > 0 and dx > 0, got length = {length!r} m, dx = {dx!r} m")
        return cls(x_min=x_min, x_max=x_min + length, cells=max(4, round(length / dx)))

    @property
    def length(self) -> float:
        return self.x_max - self.x_min

    @property
    def dx(self) -> float:
        return self.length / self.cells

    @cached_property
    def centres(self) -> np.ndarray:
        """Cell centres (m); computed once per grid (the grid is frozen) and read-only."""
        return _read_only(self.x_min + (np.arange(self.cells) + 0.5) * self.dx)

    @cached_property
    def edges(self) -> np.ndarray:
        """Cell faces (m); computed once per grid and read-only."""
        return _read_only(self.x_min + np.arange(self.cells + 1) * self.dx)


def _read_only(values: np.ndarray) -> np.ndarray:
    """``values`` made read-only: a grid's coordinates are shared by every caller."""
    values.setflags(write=False)
    return values


class Boundary(Enum):
    """Boundary conditions, named (never bare integers)."""

    CLOSED = "closed"
    """A reflecting wall: no mass crosses it (the paper's upslope end x = 0)."""
    OUTFLOW = "outflow"
    """Free outflow: zero-gradient extrapolation of h and hū."""
    INFLOW = "inflow"
    """A prescribed inflow state (h, ū), e.g. a steady flow fed by a hopper."""
    PERIODIC = "periodic"
    """Periodic wrap-around (both ends must be periodic)."""

    @classmethod
    def parse(cls, value: "str | Boundary", *, where: str = "boundary") -> "Boundary":
        if isinstance(value, Boundary):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            valid = ", ".join(b.value for b in cls)
            raise ConfigError(f"{where} = {value!r} is not a boundary; valid values are {valid}") from None


# Integer codes for the compiled kernels (internal).
BOUNDARY_CODES = {Boundary.CLOSED: 0, Boundary.OUTFLOW: 1, Boundary.INFLOW: 2, Boundary.PERIODIC: 3}


MAX_INFLOW_FREQUENCY = 1.0e4
"""Largest inflow perturbation frequency (Hz): far above any granular roll wave (tens of Hz)."""


@dataclass(frozen=True, kw_only=True)
class InflowState:
    """Prescribed thickness (m) and depth-averaged velocity (m/s) at an inflow boundary.

    With ``amplitude`` > 0 the thickness is perturbed periodically in time (the velocity is not):
    h_in(t) = h (1 + a sin 2πft + b sin πft), a = ``amplitude``, f = ``frequency``, b = ``subharmonic``,
    so the inflow flux h_in ū is perturbed by the same fraction (roll waves fed from the upslope end,
    issue 14).  The subharmonic f/2 seeds the pairing of neighbouring waves (coarsening), as in the
    forced film-flow experiments of Liu & Gollub (1994); without it a periodically forced train stays
    periodic at f.  a = b = 0, the default, is a constant inflow, bit-identical to one without these fields.
    """

    h: float
    """Mean inflow thickness (m)."""
    u: float
    """Inflow depth-averaged velocity (m/s)."""
    amplitude: float = 0.0
    """Relative amplitude a of the thickness perturbation (dimensionless), in [0, 1)."""
    frequency: float = 0.0
    """Frequency f of the thickness perturbation (Hz), in [0, 1e4]; must be > 0 when amplitude > 0."""
    subharmonic: float = 0.0
    """Relative amplitude b of an added component at f/2 (dimensionless), >= 0 with a + b < 1."""
    cutoff: float = math.inf
    """Time (s) at which the supply is shut (the hopper's gate closes, issue 24): from then on the side is a
    closed wall (:attr:`Boundary.CLOSED`).  ``inf``, the default, never shuts.  The stepper lands a step on
    this time exactly, so every stage before it sees the inflow and every stage after it the wall."""

    def __post_init__(self) -> None:
        require_real(self.h, name="inflow h", unit="m")
        require_real(self.u, name="inflow u", unit="m/s")
        if not (math.isfinite(self.h) and self.h >= 0 and math.isfinite(self.u)):
            raise ConfigError(f"inflow needs finite h >= 0 and finite u, got h = {self.h!r} m, u = {self.u!r} m/s")
        require_range(self.h, name="inflow h", low=0.0, high=1.0, unit="m", low_open=False)
        require_speed(self.u, name="inflow u")
        require_real(self.amplitude, name="inflow amplitude")
        require_real(self.frequency, name="inflow frequency", unit="Hz")
        require_real(self.subharmonic, name="inflow subharmonic")
        for name in ("amplitude", "frequency", "subharmonic"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if not (math.isfinite(self.amplitude) and 0.0 <= self.amplitude < 1.0):
            raise ConfigError(f"inflow amplitude = {self.amplitude!r} must lie in [0, 1) "
                              f"(relative to the inflow thickness h; 1 would empty the inflow)")
        if not (math.isfinite(self.frequency) and 0.0 <= self.frequency <= MAX_INFLOW_FREQUENCY):
            raise ConfigError(f"inflow frequency = {self.frequency!r} Hz must lie in [0, {MAX_INFLOW_FREQUENCY:g}] Hz")
        if not (math.isfinite(self.subharmonic) and 0.0 <= self.subharmonic and self.amplitude + self.subharmonic < 1.0):
            raise ConfigError(f"inflow subharmonic = {self.subharmonic!r} must be >= 0 with amplitude + subharmonic < 1 "
                              f"(amplitude = {self.amplitude!r})")
        require_real(self.cutoff, name="inflow cutoff", unit="s")
        object.__setattr__(self, "cutoff", float(self.cutoff))
        if not (self.cutoff >= 0.0):  # NaN fails too
            raise ConfigError(f"inflow cutoff = {self.cutoff!r} s must be a time >= 0 (inf: never shut)")
        if self.amplitude + self.subharmonic > 0.0 and self.frequency == 0.0:
            raise ConfigError(f"inflow amplitude = {self.amplitude!r} (subharmonic {self.subharmonic!r}) needs a "
                              f"frequency > 0 Hz (at frequency 0 the perturbation sin(2 pi f t) is identically zero)")

    @property
    def perturbed(self) -> bool:
        return self.amplitude > 0.0 or self.subharmonic > 0.0

    def thickness(self, t: float) -> float:
        """h_in(t) (m), the kernels' :func:`.kernels_numpy.inflow_thickness`."""
        from .kernels_numpy import inflow_thickness

        return inflow_thickness(self.h, self.amplitude, self.frequency, self.subharmonic, t)


@dataclass(frozen=True, kw_only=True)
class Problem:
    """The physical problem: (3.1)–(3.2) with χ = 1 on an incline ζ (rad) with a friction law."""

    grid: Grid
    zeta: float
    """Slope angle ζ (rad)."""
    friction: FrictionLaw
    g: float | None = None
    """Gravitational acceleration (m s⁻²); default the friction law's ``g`` (9.81 for a law without one).
    A value that differs from the law's ``g`` is refused: the law's thicknesses were fitted with it."""
    left: Boundary = Boundary.CLOSED
    right: Boundary = Boundary.OUTFLOW
    inflow_left: InflowState | None = None
    inflow_right: InflowState | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.grid, Grid):
            raise ArgumentTypeError(f"Problem grid = {self.grid!r} must be a Grid, not {type(self.grid).__name__}")
        if not isinstance(self.friction, FrictionLaw):
            raise ArgumentTypeError(f"Problem friction = {self.friction!r} must be a friction law (e.g. "
                                    f"HystereticFriction, CoulombFriction, NoFriction), not {type(self.friction).__name__}")
        require_real(self.zeta, name="Problem zeta", unit="rad")
        if not (math.isfinite(self.zeta) and 0.0 <= self.zeta < math.pi / 2):
            raise ConfigError(f"slope angle zeta = {math.degrees(self.zeta)!r} deg must lie in [0, 90) deg "
                              f"(x points downslope; a negative angle is the same slope seen from the other end)")
        law_g = getattr(self.friction, "g", None)
        if self.g is None:
            object.__setattr__(self, "g", float(law_g) if law_g is not None else 9.81)
        else:
            require_real(self.g, name="Problem g", unit="m/s^2")
            if law_g is not None and not math.isclose(float(self.g), float(law_g), rel_tol=1e-12):
                raise ConfigError(f"Problem g = {self.g!r} m/s^2 differs from the friction law's g = {law_g!r} m/s^2; "
                                  f"leave g out to take the law's, or build the law with this g")
            object.__setattr__(self, "g", float(self.g))
        require_range(self.g, name="g", low=0.0, high=MAX_GRAVITY, unit="m/s^2")
        for name in ("inflow_left", "inflow_right"):
            state = getattr(self, name)
            if state is not None and not isinstance(state, InflowState):
                raise ArgumentTypeError(f"Problem {name} = {state!r} must be an InflowState or None")
        object.__setattr__(self, "left", Boundary.parse(self.left, where="left boundary"))
        object.__setattr__(self, "right", Boundary.parse(self.right, where="right boundary"))
        if (self.left is Boundary.PERIODIC) != (self.right is Boundary.PERIODIC):
            raise ConfigError("a periodic boundary must be periodic at both ends")
        for side, kind, state in (("left", self.left, self.inflow_left), ("right", self.right, self.inflow_right)):
            if kind is Boundary.INFLOW and state is None:
                raise ConfigError(f"{side} boundary is 'inflow' but no inflow state (h, u) was given")

    @property
    def g_cos(self) -> float:
        """g cos ζ (m s⁻²), the normal gravity."""
        return self.g * math.cos(self.zeta)

    @property
    def g_sin(self) -> float:
        """g sin ζ (m s⁻²), the downslope gravity."""
        return self.g * math.sin(self.zeta)


BACKENDS = ("numba", "numba-parallel", "numpy")
SCHEMES = ("kt", "central-upwind")
STEP_RULES = ("min", "harmonic")
"""The 2-D time-step rules of :attr:`SolverOptions.step_rule`."""
DEFAULT_STEP_RULE = "harmonic"
"""The default of :attr:`SolverOptions.step_rule` (2-D only; the 1-D solver ignores it)."""
RECONSTRUCTIONS = ("primitive", "conservative")
LIMITERS = ("minmod", "superbee")
"""The slope limiters of :attr:`SolverOptions.limiter`: 'minmod', the generalised minmod of θ = ``limiter_theta``
(θ = 2: the monotonised-central limiter), and 'superbee' (Roe 1985; 2-D only)."""
VISCOUS_FORMS = ("symmetric", "thin-film")
"""Names of the 2-D depth-averaged viscous stress (:mod:`retrogressive.solver2d.viscous`): 'symmetric',
ν h^{3/2} D, and 'thin-film', ½ ν h^{3/2} (D + tr(D) I).  Both have the same 1-D limit."""
# Integer codes for the compiled kernels (internal; slots in .kernels_numpy).
SCHEME_CODES = {"kt": 0, "central-upwind": 1}
RECONSTRUCTION_CODES = {"conservative": 0, "primitive": 1}


@dataclass(frozen=True, kw_only=True)
class SolverOptions:
    """Numerical choices of the central scheme (documented in :mod:`retrogressive.solver` and docs/explanation/numerics.md).

    The defaults are the fastest configuration that passes every verification test (see
    docs/explanation/performance.md); :meth:`paper` is the configuration of Russell et al. (2019, §4).
    """

    scheme: str = "central-upwind"
    """'kt' (Kurganov & Tadmor 2000, the paper's) or 'central-upwind' (Kurganov, Noelle & Petrova 2001)."""
    reconstruction: str = "primitive"
    """'primitive' (h and the desingularised ū limited, face momentum h ū; safe at dry fronts for
    every θ in [1, 2]) or 'conservative' (h and hū limited separately, the paper's; θ = 1 only)."""
    cfl: float = 0.5
    """Courant number, in (0, 1/2] (positivity of h needs cfl <= 1/2); the paper uses 1/4 (§4)."""
    limiter_theta: float = 2.0
    """θ of the generalised minmod limiter, in [1, 2]; θ = 1 is classic minmod, 2 the MC limiter."""
    limiter: str = "minmod"
    """2-D only (the 1-D solver refuses any other value): 'minmod' (the default), the generalised minmod of
    ``limiter_theta``; or 'superbee' (Roe 1985), the steepest second-order TVD limiter (its face values stay between
    the neighbouring cell values, as MC's do), with the primitive reconstruction only (it has no θ; ``limiter_theta`` must keep its
    default).  It lowers L1(h) on the radial dam break by 14–17 % at equal N (docs/explanation/performance.md);
    positivity: docs/explanation/time_step.md."""
    dry_thickness: float = 1e-9
    """Thin-layer threshold ε (m): below it the velocity is desingularised and a cell carries no momentum."""
    release_scale: float = 0.35
    """C of the release Froude scale Fr_ε = C √(Δx/h) (κ < 1 only): below Fr_ε the intermediate
    friction (3.7) is replaced by its chord, so that a cell just released from rest does not drop
    to the dynamic friction at once.  Fr_ε → 0 as Δx → 0; 0 switches it off.  See
    docs/explanation/numerics.md for the measured choice."""
    step_rule: str = DEFAULT_STEP_RULE
    """2-D only (the 1-D step is cfl Δx / a whatever this says): 'harmonic' (the default), Δt = cfl × the
    harmonic mean of Δx/a_x and Δy/a_y, i.e. Δt (a_x/Δx + a_y/Δy) = 2 cfl: the unsplit step, up to twice as
    long as 'min' where the flow is mostly along one axis; or 'min', Δt = cfl min(Δx/a_x, Δy/a_y) (the default
    before 0.3).  Positivity for cfl <= 1/4 in both rules: docs/explanation/time_step.md."""
    backend: str = "numba"
    """'numba' (compiled, one core), 'numba-parallel' (compiled, all cores) or 'numpy' (the plain twin)."""
    max_steps: int = 50_000_000
    viscous: bool = False
    """Add the depth-averaged viscous term ∂x(ν h^{3/2} ∂x ū) of Gray & Edwards (2014) to (3.2),
    implicitly after each step (:mod:`.viscous`).  Off by default: the paper's model is inviscid."""
    viscous_form: str = "symmetric"
    """The 2-D form of the viscous stress (:data:`VISCOUS_FORMS`; docs/explanation/channel.md): 'symmetric'
    (∇·(ν h^{3/2} D), the default) or 'thin-film' (∇·(½ ν h^{3/2} (D + tr(D) I))).  In 1-D both are the
    same term, so the 1-D solver ignores it."""

    def __post_init__(self) -> None:
        for name in ("cfl", "limiter_theta", "dry_thickness"):
            require_real(getattr(self, name), name=f"SolverOptions {name}")
        object.__setattr__(self, "max_steps", require_count(self.max_steps, name="SolverOptions max_steps", minimum=1))
        if not (0 < self.cfl <= 0.5):
            raise ConfigError(f"cfl = {self.cfl!r} must lie in (0, 0.5] (positivity of h needs cfl <= 1/2)")
        if not (1.0 <= self.limiter_theta <= 2.0):
            raise ConfigError(f"limiter_theta = {self.limiter_theta!r} must lie in [1, 2] "
                              f"(1 = minmod, 2 = monotonised central)")
        if self.scheme not in SCHEMES:
            raise ConfigError(f"scheme = {self.scheme!r}; valid values are {', '.join(map(repr, SCHEMES))}")
        if self.reconstruction not in RECONSTRUCTIONS:
            raise ConfigError(f"reconstruction = {self.reconstruction!r}; valid values are "
                              f"{', '.join(map(repr, RECONSTRUCTIONS))}")
        if self.reconstruction == "conservative" and self.limiter_theta != 1.0:
            raise ConfigError(f"limiter_theta = {self.limiter_theta!r} needs reconstruction = 'primitive': the "
                              f"conservative reconstruction is safe at a dry front only for limiter_theta = 1 "
                              f"(docs/explanation/numerics.md)")
        if self.limiter not in LIMITERS:
            raise ConfigError(f"limiter = {self.limiter!r}; valid values are {', '.join(map(repr, LIMITERS))}")
        if self.limiter == "superbee" and self.reconstruction != "primitive":
            raise ConfigError(f"limiter = 'superbee' needs reconstruction = 'primitive', not {self.reconstruction!r} "
                              f"(the conservative reconstruction is safe at a dry front only for minmod with "
                              f"limiter_theta = 1)")
        if self.limiter == "superbee" and self.limiter_theta != 2.0:
            raise ConfigError(f"limiter_theta = {self.limiter_theta!r} belongs to limiter = 'minmod'; superbee has no "
                              f"theta (leave limiter_theta at its default 2)")
        if not (math.isfinite(self.release_scale) and 0.0 <= self.release_scale <= 10.0):
            raise ConfigError(f"release_scale = {self.release_scale!r} must lie in [0, 10]")
        if not (self.dry_thickness > 0 and math.isfinite(self.dry_thickness)):
            raise ConfigError(f"dry_thickness = {self.dry_thickness!r} m must be > 0")
        require_range(self.dry_thickness, name="dry_thickness", low=0.0, high=MAX_DRY_THICKNESS, unit="m")
        if not isinstance(self.viscous, bool):
            raise ArgumentTypeError(f"SolverOptions viscous = {self.viscous!r} must be True or False")
        if self.step_rule not in STEP_RULES:
            raise ConfigError(f"step_rule = {self.step_rule!r}; valid values are {', '.join(map(repr, STEP_RULES))}")
        if self.viscous_form not in VISCOUS_FORMS:
            raise ConfigError(f"viscous_form = {self.viscous_form!r}; valid values are "
                              f"{', '.join(map(repr, VISCOUS_FORMS))}")
        if self.backend not in BACKENDS:
            raise ConfigError(f"backend = {self.backend!r}; valid values are {', '.join(map(repr, BACKENDS))}")

    @property
    def description(self) -> str:
        """One line naming the scheme, for output files."""
        flux = ("Kurganov-Tadmor (2000) semi-discrete central scheme" if self.scheme == "kt"
                else "Kurganov-Noelle-Petrova (2001) semi-discrete central-upwind scheme")
        paper = " (the paper's configuration)" if self == SolverOptions.paper(
            dry_thickness=self.dry_thickness, release_scale=self.release_scale, backend=self.backend,
            max_steps=self.max_steps) else ""
        limiter = ("superbee (Roe 1985)" if self.limiter == "superbee" else
                   f"generalised-minmod (theta = {self.limiter_theta:g})")
        return (f"{flux}, MUSCL {limiter} on {self.reconstruction} "
                f"variables, SSP-RK2 (Heun), CFL {self.cfl:g}, well-balanced static friction "
                f"(Russell et al. 2019 sec. 4){paper}")

    @classmethod
    def paper(cls, **changes) -> "SolverOptions":
        """The configuration of Russell et al. (2019, §4): KT, conservative minmod (θ = 1), CFL 1/4."""
        return cls(**({"scheme": "kt", "reconstruction": "conservative", "limiter_theta": 1.0, "cfl": 0.25} | changes))

    @classmethod
    def preset(cls, name: str, **changes) -> "SolverOptions":
        """Options by name: 'paper' (:meth:`paper`) or 'default' (the class defaults)."""
        if name == "paper":
            return cls.paper(**changes)
        if name == "default":
            return cls(**changes)
        raise ConfigError(f"scheme preset = {name!r}; valid presets are 'paper', 'default'")


def numerics_summary(options: SolverOptions, backend_run: str, *, two_d: bool = False) -> dict:
    """The numerical configuration under the keys that a run's netCDF attributes and its JSON summary share: the
    flux scheme, the reconstruction and its limiter's θ (None, with ``limiter_theta_reason``, for a limiter without
    one; the netCDF attributes then omit both), the Courant number, and ``backend_run`` (the netCDF
    attributes give the requested backend, the JSON the one that ran: numpy after a fallback); with ``two_d``
    (the JSON of a 2-D run) also the limiter's kind and the time-step rule."""
    from ..contract.jsonout import missing

    theta = ({"limiter_theta": options.limiter_theta} if options.limiter == "minmod" else
             missing("limiter_theta", f"the {options.limiter} limiter has no theta"))
    out = {"scheme_name": options.scheme, "reconstruction": options.reconstruction,
           **theta, "cfl": options.cfl, "backend": backend_run or options.backend}
    if two_d:
        out |= {"limiter": options.limiter, "step_rule": options.step_rule}
    return out
