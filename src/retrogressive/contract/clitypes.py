"""The click side of the one unit parser: :class:`QuantityType`, :class:`AngleType` and :class:`UnitCommand`.

``QuantityType(kind)`` converts an option value with :func:`~retrogressive.contract.units.parse_quantity`.
``UnitCommand`` (and ``UnitGroup``) let a value and its unit be two shell words: ``--h0 1 mm`` is read
as ``--h0 "1 mm"``.  A word is joined only when the option takes a quantity (a :class:`QuantityType`, or
a :class:`QuantityText` such as a sweep axis), its value is a bare
number, and the next word is exactly one of that kind's units, so a positional argument (a file
name, a command) is never swallowed; ``--`` ends the joining as it ends option parsing.
"""

from __future__ import annotations

import math
import re
from typing import Any

import click

from ..errors import DomainError
from .units import KINDS, bare_rule, parse_quantity, slope_angle_from_degrees, unit_words

_BARE_NUMBER = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")


def _label(param: click.Parameter | None, default: str) -> str:
    if param is None or not param.name:
        return default
    opts = getattr(param, "opts", None)
    return max(opts, key=len) if opts else "--" + param.name.replace("_", "-")


def _physical_bound(kind: str) -> float | None:
    """The largest magnitude of a ``kind`` accepted on the command line (:mod:`retrogressive.ranges`), or None."""
    from ..ranges import MAX_LENGTH, MAX_SPEED, MAX_THICKNESS

    return {"thickness": MAX_THICKNESS, "length": MAX_LENGTH, "speed": MAX_SPEED}.get(kind)


class QuantityType(click.ParamType):
    """An option value of one kind of quantity (``thickness``, ``length``, ``speed``, ``time``,
    ``area_flux``, ``volume_flux``, ``volume``) with its unit, ``"1mm"`` or ``"1 mm"``.  Returns SI.

    A ``float`` (a default given in SI by the program) passes unchanged; a string is parsed, a bare
    number following the kind's one rule.  ``positive``/``allow_zero`` as in :func:`parse_quantity`.
    """

    def __init__(self, kind: str, *, positive: bool | None = None, allow_zero: bool = False) -> None:
        if kind not in KINDS:
            raise ValueError(f"unknown kind of quantity {kind!r}")
        self.kind, self.positive, self.allow_zero = kind, positive, allow_zero
        self.name = {"thickness": "THICKNESS", "length": "LENGTH+UNIT", "speed": "SPEED", "time": "TIME",
                     "area_flux": "FLUX+UNIT", "volume_flux": "FLUX+UNIT", "volume": "VOLUME+UNIT",
                     "area": "AREA+UNIT"}[kind]

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            return value
        try:
            si = parse_quantity(str(value), self.kind, name=_label(param, self.kind), positive=self.positive,
                                allow_zero=self.allow_zero)
        except DomainError as exc:
            self.fail(str(exc), param, ctx)
        high = _physical_bound(self.kind)
        if high is not None and abs(si) > high:  # issue 23: the same physical limits at every edge
            unit = {"thickness": "m", "length": "m", "speed": "m/s"}[self.kind]
            self.fail(f"{_label(param, self.kind)} {value!r} = {si:g} {unit} lies outside the physical range "
                      f"|{self.kind}| <= {high:g} {unit}", param, ctx)
        return si

    def get_metavar(self, param: click.Parameter, *args: Any, **kwargs: Any) -> str:  # click 8.1 and 8.2 signatures
        return self.name

    def __repr__(self) -> str:
        return f"QuantityType({self.kind!r})"

    @property
    def help_rule(self) -> str:
        return bare_rule(self.kind)


class QuantityText(click.types.StringParamType):
    """An option whose value is text built of quantities of one ``kind`` (a sweep axis ``0.4mm:1.6mm:13``, or
    one thickness): passed on unchanged for the command to parse, but, like a :class:`QuantityType`, it
    takes its unit as a separate shell word (``--h0 1 mm``)."""

    name = "text"

    def __init__(self, kind: str, metavar: str = "TEXT") -> None:
        if kind not in KINDS:
            raise ValueError(f"unknown kind of quantity {kind!r}")
        self.kind, self.name = kind, metavar

    def get_metavar(self, param: click.Parameter, *args: Any, **kwargs: Any) -> str:  # click 8.1 and 8.2 signatures
        return self.name

    def __repr__(self) -> str:
        return f"QuantityText({self.kind!r})"


class Degrees(float):
    """A slope angle in radians that remembers the degrees the user typed (``.degrees``).

    It is a ``float`` (radians) for every computation; the JSON output uses ``.degrees``, so that
    ``--angle 24`` comes back as ``24.0``, not ``24.000000000000004``.
    """

    degrees: float

    def __new__(cls, radians: float, degrees: float) -> "Degrees":
        obj = super().__new__(cls, radians)
        obj.degrees = float(degrees)
        return obj


def typed_degrees(angle: float) -> float:
    """The degrees the user typed for ``angle`` (radians), or the value converted (12 significant digits)."""
    typed = getattr(angle, "degrees", None)
    if isinstance(typed, float):
        return typed
    return float(f"{math.degrees(angle):.12g}")


class AngleType(click.ParamType):
    """A slope angle in degrees, strictly between 0 and 90.  Returns radians (a :class:`Degrees`)."""

    name = "DEGREES"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, Degrees):
            return value
        try:
            radians = slope_angle_from_degrees(value, name=_label(param, "angle"))
        except DomainError as exc:
            self.fail(str(exc), param, ctx)
        return Degrees(radians, float(value))


def join_unit_words(command: click.Command, args: list[str]) -> list[str]:
    """``args`` with each ``--opt NUMBER UNIT`` (a quantity option) joined into ``--opt "NUMBER UNIT"``."""
    kinds: dict[str, str] = {}
    for param in command.params:
        if isinstance(param, click.Option) and isinstance(param.type, (QuantityType, QuantityText)):
            for opt in param.opts + param.secondary_opts:
                kinds[opt] = param.type.kind
    if not kinds:
        return list(args)
    out: list[str] = []
    i = 0
    while i < len(args):
        word = args[i]
        if word == "--":
            out.extend(args[i:])
            break
        name, eq, attached = word.partition("=")
        if name in kinds and eq and _BARE_NUMBER.match(attached) and i + 1 < len(args) \
                and args[i + 1].lower() in unit_words(kinds[name]):
            out.append(f"{word} {args[i + 1]}")
            i += 2
            continue
        if word in kinds and i + 1 < len(args):
            value = args[i + 1]
            if _BARE_NUMBER.match(value) and i + 2 < len(args) and args[i + 2].lower() in unit_words(kinds[word]):
                out.extend([word, f"{value} {args[i + 2]}"])
                i += 3
                continue
            out.extend([word, value])  # the value is consumed as is (even if it looks like an option)
            i += 2
            continue
        out.append(word)
        i += 1
    return out


class UnitCommand(click.Command):
    """A click command whose quantity options accept their unit as a separate word (``--h0 1 mm``).

    With ``--json`` (the parameter ``as_json``) the command runs with stdout sent to stderr, and the JSON document
    is written to the real stdout (:func:`retrogressive.contract.jsonout.json_stream`): a law of one's own that
    prints cannot break the JSON a script reads."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        return super().parse_args(ctx, join_unit_words(self, args))

    def invoke(self, ctx: click.Context) -> Any:
        if ctx.params.get("as_json"):
            from .jsonout import stdout_to_stderr

            with stdout_to_stderr():
                return super().invoke(ctx)
        return super().invoke(ctx)
