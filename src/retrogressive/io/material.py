"""Material files: the ``[material]`` TOML table of a friction law (3.6)–(3.8), in degrees and mm.

Example (``glass.toml``)::

    [material]
    name = "my_sand"
    source = "fitted to my_data.csv"
    zeta1_deg = 21.16      # h_stop -> inf            (0, 90) deg
    zeta2_deg = 33.56      # h_stop -> 0              (0, 90) deg, zeta1 < zeta3 < zeta2
    zeta3_deg = 25.20      # h_start -> inf           (0, 90) deg
    L_mm = 0.253           # length scale of the law  (0, 100] mm
    beta = 0.143           # flow rule Fr = beta h / h_stop (3.9)   (0, 1)
    beta_star = 0.19       # intermediate/dynamic transition        [beta, 1)
    kappa = 1.0            # exponent of (3.7), optional (default 1)  (0, 100]

Unknown keys and values outside these ranges are refused with a message naming the key and the
range (:class:`~retrogressive.errors.ConfigError`, exit status 2 on the command line).

:func:`resolve_material` turns what ``--material`` accepts into a law: a preset name, a
``FILE.toml``, or ``FILE.py:NAME`` — a Python file defining a law object of one's own (or a
function returning one), e.g. ``examples/exponential_law.py:LAW``.
"""

from __future__ import annotations

import importlib.util
import math
import os
from pathlib import Path
from typing import Any

from ..contract.reader import parse_toml, read_text
from ..contract.units import from_millimetres
from ..errors import ConfigError, RetrogressiveError
from ..friction import MATERIALS, HystereticFriction, material as preset

REQUIRED = ("zeta1_deg", "zeta2_deg", "zeta3_deg", "L_mm", "beta", "beta_star")
RANGES: dict[str, tuple[float, float, str, str]] = {
    # key: (low, high, bracket, unit)
    "zeta1_deg": (0.0, 90.0, "()", " deg"),
    "zeta2_deg": (0.0, 90.0, "()", " deg"),
    "zeta3_deg": (0.0, 90.0, "()", " deg"),
    "L_mm": (0.0, 100.0, "(]", " mm"),
    "beta": (0.0, 1.0, "()", ""),
    "beta_star": (0.0, 1.0, "()", ""),
    "kappa": (0.0, 100.0, "(]", ""),
}
TEXT_KEYS = ("name", "source")
KEYS = REQUIRED + ("kappa",) + TEXT_KEYS
MAX_MATERIAL_BYTES = 1 << 16


def _check_value(key: str, value: Any, source: str) -> float:
    low, high, bracket, unit = RANGES[key]
    shown = f"{bracket[0]}{low:g}, {high:g}{bracket[1]}{unit}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{source}: material.{key} = {value!r} must be a number in {shown}")
    value = float(value)
    ok = math.isfinite(value) and value > low and (value <= high if bracket[1] == "]" else value < high)
    if not ok:
        raise ConfigError(f"{source}: material.{key} = {value!r} lies outside {shown}")
    return value


def material_from_table(table: dict[str, Any], *, source: str = "material", default_name: str = "material") -> HystereticFriction:
    """Validate a ``[material]`` table (degrees, mm) and build the law (SI inside)."""
    if not isinstance(table, dict):
        raise ConfigError(f"{source}: [material] must be a table")
    from ..contract.units import toml_quantities

    table = toml_quantities({"material": table}, {"material": dict.fromkeys(KEYS)}, source=source)["material"]  # L = "0.25 mm"
    for key in table:
        if key not in KEYS:
            raise ConfigError(f"{source}: unknown key material.{key}; valid keys are {', '.join(KEYS)}")
    missing = [k for k in REQUIRED if k not in table]
    if missing:
        raise ConfigError(f"{source}: material.{missing[0]} is missing; a material needs {', '.join(REQUIRED)} "
                          f"(kappa, name and source are optional)")
    values = {k: _check_value(k, table[k], source) for k in RANGES if k in table}
    for key in TEXT_KEYS:
        if key in table and not isinstance(table[key], str):
            raise ConfigError(f"{source}: material.{key} = {table[key]!r} must be a string")
    z1, z2, z3 = values["zeta1_deg"], values["zeta2_deg"], values["zeta3_deg"]
    if not z1 < z3 < z2:
        raise ConfigError(f"{source}: the law needs zeta1_deg < zeta3_deg < zeta2_deg, got {z1:g}, {z3:g}, {z2:g}")
    if values["beta_star"] < values["beta"]:
        raise ConfigError(f"{source}: material.beta_star = {values['beta_star']:g} lies outside [beta, 1) = "
                          f"[{values['beta']:g}, 1) (h* >= h_stop, eq. 3.12)")
    try:
        return HystereticFriction.from_degrees(
            zeta1=z1, zeta2=z2, zeta3=z3, L=from_millimetres(values["L_mm"]), beta=values["beta"],
            beta_star=values["beta_star"], kappa=values.get("kappa", 1.0),
            name=table.get("name", default_name), source=table.get("source", ""),
        )
    except RetrogressiveError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_material(path: str | os.PathLike) -> HystereticFriction:
    """Read a material file (a TOML file whose only table is ``[material]``)."""
    path = Path(path)
    text = read_text(path, what="material file", max_bytes=MAX_MATERIAL_BYTES, hint="not a material file")
    data = parse_toml(text, source=str(path), what="material file")
    extra = [k for k in data if k != "material"]
    if extra:
        raise ConfigError(f"{path}: unknown section [{extra[0]}]; a material file holds one table, [material]")
    if "material" not in data:
        raise ConfigError(f"{path}: no [material] table")
    return material_from_table(data["material"], source=str(path), default_name=path.stem)


def _load_python_law(spec: str):
    from ..friction import as_friction_law

    file_part, _, attr = spec.rpartition(":")
    path = Path(file_part)
    if not path.is_file():
        raise ConfigError(f"--material {spec!r}: Python file {file_part!r} does not exist")
    if not attr.isidentifier():
        raise ConfigError(f"--material {spec!r}: {attr!r} is not a Python name (use FILE.py:NAME)")
    import sys

    module_name = f"retrogressive_user_law_{path.stem}"
    module_spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module  # dataclasses look their module up while the file runs
    try:
        module_spec.loader.exec_module(module)  # the user's own code, as trusted as the user
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - any failure of the user's file is reported in one line
        sys.modules.pop(module_name, None)
        what = "called SystemExit" if isinstance(exc, SystemExit) else f"failed: {type(exc).__name__}: {exc}"
        raise ConfigError(f"--material {spec!r}: running {file_part} {what}") from None
    if not hasattr(module, attr):
        raise ConfigError(f"--material {spec!r}: {file_part} defines no {attr!r}")
    obj = getattr(module, attr)
    try:
        if isinstance(obj, type) or (callable(obj) and not callable(getattr(obj, "mu", None))
                                     and getattr(obj, "__code__", None) is not None and obj.__code__.co_argcount == 0):
            obj = obj()  # a class or a factory function of no arguments
        law = as_friction_law(obj)
    except RetrogressiveError:
        raise
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - the user's constructor
        what = "called SystemExit" if isinstance(exc, SystemExit) else f"raised {type(exc).__name__}: {exc}"
        raise ConfigError(f"--material {spec!r}: building the law {attr} of {file_part} {what}") from None
    _refuse_negative_friction(law, spec)
    return law


def _refuse_negative_friction(law, spec: str) -> None:
    """A law of one's own that gives a negative friction coefficient is refused when it is loaded (friction opposes the
    motion: mu >= 0), checked on thicknesses 10 um to 10 cm and Froude numbers 0 to 5.  A law that raises or gives
    NaN there is left to the run, which names the value where it meets it (a fitted law may be undefined beyond its
    data and never be evaluated there)."""
    import numpy as np

    from ..ranges import LAW_SAMPLE_FROUDE, LAW_SAMPLE_THICKNESS

    h = np.repeat(np.geomspace(*LAW_SAMPLE_THICKNESS, 9), 7)
    fr = np.tile(np.array([LAW_SAMPLE_FROUDE[0], 0.05, 0.2, 0.5, 1.0, 2.0, LAW_SAMPLE_FROUDE[1]]), 9)
    try:
        with np.errstate(all="ignore"):
            values = (("mu", np.asarray(law.mu(h, fr), dtype=float) * np.ones_like(h)),
                      ("mu_start", np.asarray(law.mu_start(h), dtype=float) * np.ones_like(h)))
    except (Exception, SystemExit):  # noqa: BLE001 - the run reports a law that raises, with the value
        return
    for what, mu in values:
        negative = np.flatnonzero(np.isfinite(mu) & (mu < 0))
        if negative.size:
            k = int(negative[0])
            where = f"h = {h[k]:.3g} m, Fr = {fr[k]:g}" if what == "mu" else f"h = {h[k]:.3g} m"
            raise ConfigError(f"--material {spec!r}: friction law {getattr(law, 'name', type(law).__name__)!r} gives "
                              f"{what} = {mu[k]:.6g} at {where}; a friction coefficient must be >= 0 (friction opposes "
                              f"the motion)")


def resolve_material(spec: str):
    """A law from a preset name, a ``FILE.toml`` material file or a ``FILE.py:NAME`` Python law."""
    spec = str(spec)
    if spec in MATERIALS:
        return preset(spec)
    if spec.endswith(".toml") or os.path.sep in spec or Path(spec).suffix:
        if ".py:" in spec:
            return _load_python_law(spec)
        if spec.endswith(".py"):
            raise ConfigError(f"--material {spec!r}: name the law object in the file, FILE.py:NAME")
        return load_material(spec)
    if ".py:" in spec:
        return _load_python_law(spec)
    raise ConfigError(f"unknown material {spec!r}; valid materials are {', '.join(MATERIALS)}, a FILE.toml "
                      f"with a [material] table, or FILE.py:NAME (a law of one's own)")


def material_parameters(law: HystereticFriction) -> dict[str, float | str]:
    """The ``[material]`` table of a law (degrees, mm)."""
    return {
        "name": law.name, "source": law.source,
        "zeta1_deg": math.degrees(law.zeta1), "zeta2_deg": math.degrees(law.zeta2),
        "zeta3_deg": math.degrees(law.zeta3), "L_mm": law.L * 1e3,
        "beta": law.beta, "beta_star": law.beta_star, "kappa": law.kappa,
    }


def _toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def material_toml(law: HystereticFriction, *, comments: dict[str, str] | None = None, header: str = "") -> str:
    """The material file text of ``law``; ``comments`` adds a trailing comment per key (e.g. the uncertainty)."""
    from .. import __version__

    comments = comments or {}
    lines = [f"# {line}" for line in header.splitlines()] + [f"# written by retrogressive {__version__}", "[material]"]
    for key, value in material_parameters(law).items():
        text = _toml_string(value) if isinstance(value, str) else repr(float(value))
        lines.append(f"{key} = {text}" + (f"  # {comments[key]}" if key in comments else ""))
    return "\n".join(lines) + "\n"


def write_material(law: HystereticFriction, path: str | os.PathLike, **kwargs: Any) -> Path:
    """Write a material file atomically."""
    from ..contract.guard import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(material_toml(law, **kwargs), encoding="utf-8")
    return path
