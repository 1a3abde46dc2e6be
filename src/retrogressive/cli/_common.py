"""Pieces shared by every command: unit-aware parameter types, the friction-law options, JSON and
table output, and the error handling that turns user errors into one line and exit status 2.

A new subcommand is a module of this package holding one decorated function::

    @click.command()
    @law_options
    @json_option
    def mycommand(law, material, as_json): ...

registered in :mod:`retrogressive.cli.app`.  Nothing outside :mod:`retrogressive.cli` imports
this package.
"""

from __future__ import annotations

import errno
import functools
import math
import sys
from typing import Any, Callable, Iterable

import click

from ..errors import ConfigError, RetrogressiveError
from ..friction import MATERIALS
from ..contract.clitypes import AngleType, QuantityType, UnitCommand, typed_degrees
from ..contract.jsonout import complete_reasons, json_stream, json_value, rename_keys, to_json

DEFAULT_MATERIAL = "glass_ballotini_2019"
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
"""128 + SIGINT, the shell's status of a command stopped by Ctrl-C."""


LENGTH = QuantityType("thickness")
"""A positive thickness: ``1mm``, ``1 mm``, ``0.1cm``, ``0.001m``, ``950um``; a bare number means mm.  Returns metres."""
DOMAIN_LENGTH = QuantityType("length")
"""A positive domain length (chute length, layer end, width, position, radius) WITH its unit.  Returns metres."""
SIGNED_LENGTH = QuantityType("length", positive=False)
"""A position that may be negative or zero (a cross-slope y), WITH its unit: ``-2mm``, ``'-2 mm'``, ``0mm``.  Returns metres."""
SPEED = QuantityType("speed")
"""A speed with a unit (m/s, cm/s, mm/s); a bare number means cm/s.  Returns m/s, sign kept."""
TIME = QuantityType("time")
"""A positive time: ``0.6``, ``0.6s``, ``600ms``; a bare number means seconds."""
ANGLE = AngleType()
"""A slope angle in degrees in (0, 90); returns radians that remember the degrees typed (``typed_degrees``)."""

json_option = click.option(
    "--json", "as_json", is_flag=True,
    help="Print one JSON object instead of a table: SI values (metres, seconds, m/s) except keys ending in _deg "
         "(degrees); a value that does not exist is null with a <key>_reason; infinity is \"inf\". "
         "`retrogressive schema COMMAND` prints the schema.",
)


MATERIAL_HELP = (f"Friction law: a preset ({', '.join(MATERIALS)}), a FILE.toml with a [material] table "
                 f"(see `retrogressive materials`), or FILE.py:NAME, a law of one's own defined in Python. "
                 f"Security: FILE.py:NAME executes FILE.py as Python code with your rights; use only files you "
                 f"trust (docs/reference/security.md).")
CONFIG_SECURITY = ("Paths inside a config (material.file, layer.file) are read relative to the config's own "
                   "folder; a config can name any file you can read, so run only configs you trust "
                   "(docs/reference/security.md).")


def material_option(default: str | None = DEFAULT_MATERIAL) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """The shared ``--material NAME|FILE.toml|FILE.py:NAME`` option (passes the string as ``material``)."""
    return click.option("--material", default=default, show_default=default is not None,
                        metavar="NAME|FILE.toml|FILE.py:NAME", help=MATERIAL_HELP)


def law_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--material``, ``--kappa`` and ``--beta-star`` and pass the resulting ``law`` and ``material``."""

    @material_option()
    @click.option("--kappa", type=float, default=None, metavar="K",
                  help="Override the interpolation exponent kappa of the intermediate regime (3.7).")
    @click.option("--beta-star", "beta_star", type=float, default=None, metavar="B",
                  help="Override beta*, the Froude number of the intermediate/dynamic transition.")
    @functools.wraps(func)
    def wrapper(*args: Any, material: str, kappa: float | None, beta_star: float | None, **kwargs: Any) -> Any:
        law = build_law(material, kappa=kappa, beta_star=beta_star)
        return func(*args, law=law, material=material_label(law, material), **kwargs)

    return wrapper


def material_label(law: Any, material: str) -> str:
    """What the output calls the material: the preset name, or the law's name and where it came from."""
    if material in MATERIALS:
        return material
    return f"{getattr(law, 'name', '?')} ({material})"


def build_law(material: str, *, kappa: float | None = None, beta_star: float | None = None) -> Any:
    """The law named by ``--material`` (preset, material file or Python law) with optional overrides."""
    from ..io.material import resolve_material

    law = resolve_material(material)
    changes: dict[str, float] = {}
    if kappa is not None:
        changes["kappa"] = kappa
    if beta_star is not None:
        changes["beta_star"] = beta_star
    if changes and not callable(getattr(law, "replace", None)):
        from ..errors import ConfigError

        raise ConfigError(f"--kappa and --beta-star need a law with those parameters; {material!r} has none")
    return law.replace(**changes) if changes else law


def law_text(law: Any, material: str) -> str:
    """One line naming the material and its κ and β* where it has them."""
    kappa, beta_star = getattr(law, "kappa", None), getattr(law, "beta_star", None)
    extra = [f"kappa = {kappa:g}"] if isinstance(kappa, (int, float)) else []
    extra += [f"beta* = {beta_star:g}"] if isinstance(beta_star, (int, float)) else []
    if is_own_law(law):
        extra.append(f"{type(law).__name__}: evaluated through its own mu(h, Fr)")
    return f"{material} ({', '.join(extra)})" if extra else material


def note_compiling(law: Any) -> None:
    """Say on stderr that a law of one's own is compiled for the numba backends (and show, as one plain
    line, the warning of a law that cannot be, which then runs on the numpy twin)."""
    import warnings

    from ..solver.compiled_law import CompiledLawWarning
    from ..solver.law_cache import LawCacheWarning

    click.echo(f"note: friction law {getattr(law, 'name', '?')!r} is a law of one's own; it is compiled for the "
               f"numba backends (seconds to a minute the first time; then loaded from the disk cache, see "
               f"docs/howto/law_of_ones_own.md)", err=True)

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, CompiledLawWarning):
            click.echo(f"warning: {message}", err=True)
        elif issubclass(category, LawCacheWarning):
            click.echo(f"note: {message}", err=True)
        else:
            previous(message, category, filename, lineno, file, line)

    previous = warnings.showwarning
    warnings.showwarning = show


def is_own_law(law: Any) -> bool:
    """True for a law the closed forms and compiled kernels do not describe (a subclass override or a callable)."""
    from ..friction.custom import compiled_kernel_spec

    try:
        return compiled_kernel_spec(law) is None
    except Exception:
        return True


def law_summary(law: Any, material: str) -> dict[str, Any]:
    out = {"material": material, "kappa": getattr(law, "kappa", None), "beta_star": getattr(law, "beta_star", None),
           "friction_class": type(law).__name__}
    for key in ("kappa", "beta_star"):  # a law of one's own without them: null, with the reason
        if out[key] is None:
            out[f"{key}_reason"] = f"the friction law {type(law).__name__} has no {key} (not the power-kappa law (3.7))"
    return out


def json_safe(value: Any) -> Any:
    """The JSON rules of :mod:`retrogressive.contract.jsonout` (infinity as "inf", NaN as null, numpy as Python)."""
    return json_value(value)


NO_WAVE_IN_BOTH = "no point is a retrogressive wave in both the simulation and the exact solution"
JSON_RENAMES: dict[str, dict[str, str]] = {
    "spacetime": {"front_speed": "wave_speed", "front_speed_stderr": "wave_speed_stderr"},
    "synthesize": {"front_speed": "wave_speed", "front_speed_window": "wave_speed_window"},
    "profiles": {"scans": "scan_count"},
    "stability": {"nu": "viscous_nu"},  # the coefficient of the viscous term, as channel and the netCDF attributes name it
}
"""Library keys renamed at the CLI so that one quantity has one key in every --json (docs/reference/json.md)."""
JSON_REASONS: dict[str, dict[str, str]] = {
    "wave": {"h0_min": "the closed-form bounds (5.18)-(5.19) do not apply to a law of one's own",
             "h0_max": "the closed-form bounds (5.18)-(5.19) do not apply to a law of one's own", "h_inf": "note", "u_inf": "note", "Fr_inf": "note", "surface_speed": "note"},
    "simulate": {"predicted_outcome": "predicted", "u_inf": "h_inf", "surface_speed": "h_inf", "uniform_region": "h_inf",
                 "exact_wave_speed": "predicted", "exact_h_inf": "predicted", "exact_u_inf": "predicted",
                 "h0_min": "predicted", "h_start": "predicted"},
    "simulate2d": {"exact_wave_speed_1d": "predicted_reason_1d", "h0_min": "predicted_reason_1d",
                   "h_start": "predicted_reason_1d"},
    "bounds": {"h_stop": "no steady uniform flow at or above zeta2 (3.10)", "h_star": "no steady uniform flow at or "
               "above zeta2 (3.12)"},
    "spacetime": {"wave_speed": "no failure front found in the space-time image",
                  "wave_speed_stderr": "wave_speed", "front_fit_t_start": "wave_speed", "front_fit_t_end": "wave_speed",
                  "front_fit_residual_rms": "wave_speed", "front_x0": "wave_speed",
                  "surface_speed": "no streaks found behind the front (the streak windows keep 2 mm clear of the front and of the flow's snout: a short stretch of flow between them leaves none)",
                  "surface_speed_stderr": "one streak window or none: no spread to estimate an error from"},
    "profiles": {"transition_length": "the averaged profile never comes within 5 % of the thickness drop",
                 "exact_transition_length": "the exact profile does not come within 5 % of the drop on the range computed",
                 "exact_rms_deviation": "no averaged point lies in the range compared with the exact wave"},
    "synthesize": {"wave_speed": "the simulation's front never climbed (no front track to fit)",
                   "wave_speed_window": "wave_speed", "run_wave_speed": "simulation_reason",
                   "surface_speed": "simulation_reason", "h_inf": "simulation_reason", "u_inf": "simulation_reason"},
    "stability": {"growth_rate": "note", "phase_speed": "note", "most_unstable_wavelength": "note", "cutoff_wavenumber": "note",
                  "cutoff_frequency": "note", "viscous_nu": "inviscid: no viscous term (give --viscous)",
                  "wavelength": "not given (--wavelength): growth_rate is that of the most unstable wavelength"},
    "sweep": {"match_fraction_away_from_boundaries": "every point lies next to a boundary of the exact phase diagram",
              "worst_speed_error": NO_WAVE_IN_BOTH, "worst_speed_error_away_from_boundaries": NO_WAVE_IN_BOTH,
              "mean_abs_speed_error": NO_WAVE_IN_BOTH},
}
"""Where the reason of a null comes from, per command (a key holding the text, a key whose reason applies, or a sentence)."""


def si_material(row: dict[str, Any]) -> dict[str, Any]:
    """A material's parameters for --json: angles stay in degrees (``_deg``), ``L_mm`` becomes ``L`` in metres."""
    out = {}
    for key, value in row.items():
        if key == "L_mm":
            out["L"] = value * 1e-3 if isinstance(value, (int, float)) else value
        else:
            out[key] = value
    return out


def json_record(command: str, data: dict[str, Any], *, indent: int | None = 2) -> str:
    """``data`` as the --json of ``command``: keys renamed to the one name, reasons beside nulls, the JSON rules."""
    record = rename_keys(data, JSON_RENAMES.get(command, {}))
    return to_json(complete_reasons(json_value(record), JSON_REASONS.get(command)), indent=indent)


def emit(data: dict[str, Any], as_json: bool, rows: Iterable[tuple[str, str]], title: str,
         command: str | None = None) -> None:
    """Print ``data`` as the JSON of ``command`` (:func:`json_record`), or ``rows`` of (label, value) as a table."""
    if as_json:
        click.echo(json_record(command or "", data), file=json_stream())
        return
    rows = list(rows)
    width = max(len(label) for label, _ in rows)
    click.echo(title)
    for label, text in rows:
        click.echo(f"  {label:<{width}}  {text}")


def fmt_mm(metres: float, digits: int = 4) -> str:
    if not math.isfinite(metres):
        return "inf" if metres > 0 else "n/a"
    return f"{metres * 1e3:.{digits}f} mm"


def fmt_cm_s(speed: float, digits: int = 3) -> str:
    return f"{speed * 1e2:.{digits}f} cm/s" if math.isfinite(speed) else "n/a"


def display_degrees(radians: float) -> float:
    """The degrees the user typed for an angle (see :class:`~retrogressive.contract.clitypes.Degrees`), else
    the angle in degrees rounded to 12 significant digits."""
    return typed_degrees(radians)


def fmt_deg(radians: float, digits: int = 4) -> str:
    return f"{math.degrees(radians):.{digits}f} deg"


def fail(message: str) -> None:
    """Print ``error: message`` as one line on stderr and exit with status 2."""
    click.echo(f"error: {' '.join(str(message).split())}", err=True)
    sys.exit(EXIT_USAGE)


class RetrogressiveGroup(click.Group):
    """A click group whose user errors end in one ``error: ...`` line and exit status 2."""

    def main(  # type: ignore[override]
        self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra,
    ):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.NoArgsIsHelpError as exc:  # bare `retrogressive`: show the help
            exc.show()
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            fail(exc.format_message())
        except RetrogressiveError as exc:
            fail(str(exc))
        except OSError as exc:  # the environment, not the code: a full disk, a vanished folder, permissions
            if exc.errno in (errno.ENOSPC, errno.EDQUOT):
                fail(f"no space left on device writing {exc.filename or 'a file'}; free some space or write elsewhere")
            if exc.filename is None:
                raise
            fail(f"cannot use {str(exc.filename)!r}: {exc.strerror or exc}")
        except click.Abort as exc:
            if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
                click.echo("interrupted", err=True)
                sys.exit(EXIT_INTERRUPTED)
            fail("aborted")
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except Exception:
            from ..contract.guard import interrupt_requested

            if interrupt_requested():  # e.g. "ImportError: numba._devicearray failed to import": a module whose
                click.echo("interrupted", err=True)  # loading the Ctrl-C cut short; the cause is the Ctrl-C
                sys.exit(EXIT_INTERRUPTED)
            raise
        sys.exit(rv if isinstance(rv, int) else 0)




class user_law_errors:
    """Turn an exception raised by a law of one's own (``--material FILE.py:NAME``) into one line.

    Inside the block, any exception that is not the package's (and a ``SystemExit`` called by the
    law's code) becomes a :class:`~retrogressive.errors.ConfigError` naming the law, its file and the
    exception, so the command ends with exit status 2 and no traceback.  Outputs are written
    atomically, so an existing file is never touched; a partial save, if any, has been made by the
    command's own handler before this sees the exception.
    """

    def __init__(self, spec: str | None, law: Any = None):
        self.spec = spec
        self.law = law

    def __enter__(self) -> "user_law_errors":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is None or isinstance(exc, (RetrogressiveError, KeyboardInterrupt, click.ClickException)):
            return False
        if not (self.spec and ".py:" in str(self.spec)) and not (self.law is not None and is_own_law(self.law)):
            return False
        if not isinstance(exc, (Exception, SystemExit)):
            return False
        from ..errors import ConfigError

        file_part, _, name = str(self.spec or "").rpartition(":")
        label = f"{name!r} from {file_part}" if file_part else repr(getattr(self.law, "name", type(self.law).__name__))
        what = "called SystemExit" if isinstance(exc, SystemExit) else f"raised {type(exc).__name__}"
        detail = str(exc).strip().splitlines()[0][:160] if str(exc).strip() else ""
        raise ConfigError(f"the friction law {label} {what}{': ' + detail if detail else ''} "
                          f"(a law of one's own is run as Python; fix the law's code)") from None


def check_source_values(source_flux, source_cutoff, *, flux_unit: str, example: str) -> None:
    """--source-flux > 0 (in ``flux_unit``) and --source-cutoff >= 0 (issue 24): one line naming the bad value."""
    if source_flux is not None and not (math.isfinite(source_flux) and source_flux > 0):
        raise ConfigError(f"--source-flux {source_flux:g} {flux_unit} must be a flux > 0 (e.g. {example})")
    if source_cutoff is not None and not (source_cutoff >= 0 and not math.isnan(source_cutoff)):
        raise ConfigError(f"--source-cutoff {source_cutoff!r} s must be a time >= 0 (t = 0 is the start of the run)")


def bed_fields(case, changes: dict, *, bed: str | None, h0_given: bool, source, release=None) -> dict:
    """The case fields of --bed (issue 24) in 1-D and 2-D, checked against --h0 and the source (or release)."""
    from ..sources import Bed

    out: dict = {}
    kind = bed if bed is not None else case.bed
    if bed == "layer" and not h0_given:
        raise ConfigError("--bed layer needs --h0 (the layer's thickness, e.g. --h0 1mm)")
    if bed in ("bare", "hstop", "flow") and h0_given:
        raise ConfigError(f"--bed {bed} takes no --h0 (its thickness is "
                          f"{'h_stop(angle)' if bed == 'hstop' else 'zero: no static layer'}); use --bed layer --h0 H")
    if kind == "bare" and source is None and release is not None:
        pass  # a release onto a bare bed
    elif kind in ("bare", "flow") and source is None:
        raise ConfigError(f"--bed {kind} needs --source-flux" + (" or --release: a bare bed with nothing on it stays "
                                                                  "empty" if kind == "bare" else ""))
    if bed is not None or kind != "layer":
        out["bed"] = kind
        if kind == "hstop":
            out["h0"] = Bed(kind="hstop").thickness(changes.get("friction", case.friction),
                                                    changes.get("zeta", case.zeta))
        elif kind in ("bare", "flow"):
            out["h0"] = 0.0
    return out


def release_case_fields(case, kind: str | None, given: dict, *, dims: int) -> dict:
    """The case fields of the ``--release-*`` options of ``simulate`` (``dims`` 1) and ``simulate2d`` (2)
    (issue 24), checked, one line naming the bad value.  ``given`` holds the options' values by
    :class:`~retrogressive.sources.Release` field (None where not given); a release of the case's config
    is the base that the options change."""
    from ..sources import Release

    box_sizes = ("length",) if dims == 1 else ("length", "width")
    base = case.release
    if kind is None and base is None:
        extra = [f"--release-{k}" for k, v in given.items() if v is not None]
        if extra:
            raise ConfigError(f"{', '.join(extra)} need(s) --release cap or --release box")
        return {}
    kind = kind if kind is not None else base.kind
    chosen = {k: v for k, v in given.items() if v is not None}
    if base is None:
        if given["volume"] is None:
            example = "per unit width, with its unit, e.g. 20mm2" if dims == 1 else "with its unit, e.g. 0.2cm3"
            raise ConfigError(f"--release needs --release-volume ({example})")
        fields = {"kind": kind, "x": 0.015} | chosen
    else:
        fields = {"kind": kind, "volume": base.volume, "x": base.x, "speed": base.speed} | (
            {"y": base.y} if dims == 2 else {})
        if kind == base.kind:
            fields.update(radius=base.radius, **{name: getattr(base, name) for name in box_sizes})
        fields.update(chosen)
    if dims == 1:
        fields["dims"] = 1
    if kind == "cap":
        for name in box_sizes:
            if given[name] is not None:
                raise ConfigError(f"--release cap takes --release-radius, not --release-{name}")
            fields.pop(name, None)
    else:
        if given["radius"] is not None:
            sizes = " and ".join(f"--release-{name}" for name in box_sizes)
            raise ConfigError(f"--release box takes {sizes}, not --release-radius")
        fields.pop("radius", None)
    return {"release": Release(**fields)}
