"""Basal friction laws: the hysteretic law (3.6)–(3.8), simple laws for verification, presets, fitting."""

from .base import FrictionLaw, static_friction
from .hysteretic import HystereticFriction
from .presets import MATERIALS, glass_ballotini_2019, material, pouliquen_forterre_2002
from .simple import CoulombFriction, NoFriction
from .custom import CallableFriction, as_friction_law, describe_law

__all__ = [
    "FrictionLaw", "CallableFriction", "as_friction_law", "describe_law", "HystereticFriction", "CoulombFriction", "NoFriction", "static_friction",
    "glass_ballotini_2019", "pouliquen_forterre_2002", "material", "MATERIALS",
]
