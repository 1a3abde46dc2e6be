"""Option types of the experiment commands (spacetime, profiles, lambda, synthesize): speeds and ranges.

A speed takes a unit (8.5cm/s, 0.085m/s, 85mm/s); a bare number means cm/s, the unit the tables print.
"""

from __future__ import annotations

import math


import click

from ._common import SPEED  # noqa: E402,F401  (the one speed type: bare number = cm/s)


MAX_FPS = 1e7
"""Highest frame rate accepted (frames per second); the fastest cameras film at about a million."""
MAX_PX_PER_MM = 1e5
"""Largest image scale accepted (pixels per mm): 10 nm pixels, far below a grain."""


def bounded(label: str, value: float, high: float, unit: str) -> float:
    """``value`` if finite and in (0, high], else a usage error naming it and the range."""
    if not (math.isfinite(value) and 0 < value <= high):
        raise click.BadParameter(f"{value!r} must lie in (0, {high:g}] {unit}", param_hint=label)
    return value


def positive(label: str, value: float, unit: str) -> float:
    """``value`` if finite and > 0, else a usage error naming it."""
    if not (math.isfinite(value) and value > 0):
        raise click.BadParameter(f"{value!r} must be a finite number > 0 ({unit})", param_hint=label)
    return value


def parse_range(text: str, label: str, *, integer: bool = False) -> tuple[float, float]:
    """``"A:B"`` with A < B (numbers, or integers)."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        a, b = (int(p) if integer else float(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"{text!r} must be two {'integers' if integer else 'numbers'} A:B", param_hint=label) from None
    if not (math.isfinite(a) and math.isfinite(b) and b > a):
        raise click.BadParameter(f"{text!r} must satisfy A < B", param_hint=label)
    return a, b


def parse_length_range(text: str, label: str) -> tuple[float, float]:
    """``"A:B"``, two domain lengths WITH units (``10mm:20mm``, ``1 cm:2 cm``), A < B; in metres."""
    from ..contract.units import parse_quantity
    from ..errors import DomainError

    parts = text.split(":")
    if len(parts) != 2:
        raise click.BadParameter(f"{text!r} must be two lengths A:B with units, e.g. 10mm:20mm", param_hint=label)
    try:
        a, b = (parse_quantity(p, "length", name=f"{label} {text!r}:", positive=False) for p in parts)
    except DomainError as exc:
        raise click.BadParameter(str(exc), param_hint=label) from None
    if not (a >= 0 and b > a):
        raise click.BadParameter(f"{text!r} must satisfy 0 <= A < B", param_hint=label)
    from ..ranges import MAX_LENGTH

    if b > MAX_LENGTH:  # the physical limit of every length at the command line (contract.clitypes.QuantityType)
        raise click.BadParameter(f"{text!r}: B = {b:g} m lies outside the physical range |length| <= {MAX_LENGTH:g} m",
                                 param_hint=label)
    return a, b


def check_writable(path, label: str, *, force: bool = False) -> None:
    """Refuse, before any work, an output that cannot be written or may not be replaced
    (:mod:`retrogressive.contract.guard`: the folder must exist, a foreign file needs ``--force``).
    A ``--movie`` without a suffix is a new folder of PNG frames."""
    from pathlib import Path

    from ..contract.guard import check_output_dir, check_output_file

    if label == "--movie" and not Path(path).suffix:
        check_output_dir(path, what=label, force=False, create=False)
    else:
        check_output_file(path, force=force, what=label)


force_option = click.option("--force", is_flag=True,
                            help="Replace output files even if another program wrote them (by default only files "
                                 "retrogressive wrote are replaced).")
