"""Fit a whole material to measured points: what ``retrogressive fit DATA.csv`` does.

* ``stop`` and ``start`` points fit ζ1, ζ2, ζ3 and 𝓛 through (3.10)–(3.11)
  (:func:`~retrogressive.fitting.fit_stop_start`); ``stop`` points alone fit ζ1, ζ2 and 𝓛, and ζ3
  is reported as not constrained (taken from the base law);
* ``failure`` points bound β* through h0_min (5.19), as in fig. 11
  (:func:`~retrogressive.fitting.failure_interval`);
* ``wave`` points fit β* and κ through the exact wave speed (5.22), within that bound
  (:func:`~retrogressive.fitting.fit_wave_speeds`).

β is not constrained by any of these (the paper takes it from Pouliquen 1999a): it comes from the
base law.  Uncertainties are the covariance s²(JᵀJ)⁻¹ of each least-squares fit with a Student-t
95 % interval, and optionally a bootstrap over the rows of each kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import t as student_t

from .errors import ArgumentTypeError, ConfigError
from .fitting import (FitReport, failure_interval, failure_threshold, fit_stop_only, fit_stop_start,
                      fit_wave_speeds, model_wave_speeds)
from .fitting_data import MaterialData
from .friction import HystereticFriction, glass_ballotini_2019

DISPLAY = {  # parameter: (label, unit, SI -> display)
    "zeta1": ("zeta1_deg", "deg", math.degrees), "zeta2": ("zeta2_deg", "deg", math.degrees),
    "zeta3": ("zeta3_deg", "deg", math.degrees), "L": ("L_mm", "mm", lambda v: v * 1e3),
    "beta": ("beta", "", float), "beta_star": ("beta_star", "", float), "kappa": ("kappa", "", float),
}


@dataclass(frozen=True)
class Estimate:
    """One fitted parameter in display units (degrees, mm, dimensionless)."""

    name: str
    value: float
    sigma: float
    """One-sigma uncertainty (covariance); NaN when not fitted."""
    ci_low: float
    ci_high: float
    """95 % interval (Student t on the covariance; for β* from failures alone, the consistent interval)."""
    unit: str
    method: str
    """'covariance', 'failure interval', 'not constrained (from base law)' or 'not fitted (from base law)'."""
    bootstrap_sigma: float = math.nan
    bootstrap_low: float = math.nan
    bootstrap_high: float = math.nan

    def to_dict(self) -> dict[str, float | str]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class MaterialFit:
    law: HystereticFriction
    estimates: dict[str, Estimate]
    residuals: list[dict[str, object]]
    notes: list[str]
    failure: dict[str, float] | None
    data: MaterialData = field(repr=False)

    def to_dict(self) -> dict[str, object]:
        return {"material": self.law.name, "estimates": {k: e.to_dict() for k, e in self.estimates.items()},
                "residuals": self.residuals, "notes": self.notes, "failure_interval": self.failure,
                "data": self.data.source, "points": {k: self.data.count(k) for k in ("stop", "start", "wave", "failure")}}


def _rows(data: MaterialData, kind: str) -> str:
    rows = data.select(kind).rows
    return ", ".join(str(r) for r in rows[:6]) + (", ..." if rows.size > 6 else "")


def _too_few(data: MaterialData, kinds: str, n: int, names: list[str]) -> ConfigError:
    rows = ", ".join(_rows(data, k) for k in kinds.split("/") if data.count(k))
    where = f" (rows {rows})" if rows else ""
    return ConfigError(f"{data.source}, column kind: {n} {kinds} point{'s' * (n != 1)}{where} cannot fit "
                       f"{len(names)} parameters ({', '.join(names)}); give at least {len(names)}")


def _estimates_from(report: FitReport, log_params: tuple[str, ...] = ()) -> dict[str, Estimate]:
    dof = report.dof
    quantile = float(student_t.ppf(0.975, dof)) if dof > 0 else math.nan
    out = {}
    for name, value in report.parameters.items():
        label, unit, conv = DISPLAY[name]
        se = report.standard_errors[name]
        if not (math.isfinite(se) and se > 0):  # no spare information: say so, never an interval of zero width
            out[name] = Estimate(name=label, value=conv(value), sigma=math.nan, ci_low=math.nan, ci_high=math.nan,
                                 unit=unit, method="least squares; uncertainty undetermined (too few distinct points, "
                                                   "or residuals of zero)")
            continue
        if name in log_params:  # fitted as ln x: the interval is exp(ln x ± t σ_ln)
            rel = se / value if value else math.nan
            spread = min(quantile * rel, 700.0) if math.isfinite(quantile * rel) else math.nan
            lo, hi = value * math.exp(-spread), value * math.exp(spread)
        else:
            lo, hi = value - quantile * se, value + quantile * se
        out[name] = Estimate(name=label, value=conv(value), sigma=conv(se) if name not in ("zeta1", "zeta2", "zeta3")
                             else math.degrees(se), ci_low=conv(lo), ci_high=conv(hi), unit=unit, method="covariance")
    return out


def _fixed(name: str, value: float, method: str) -> Estimate:
    label, unit, conv = DISPLAY[name]
    return Estimate(name=label, value=conv(value), sigma=math.nan, ci_low=math.nan, ci_high=math.nan, unit=unit,
                    method=method)


_EDGE = 1e-4
"""A fitted angle within this (rad) of 0 or 90 deg sits at the bound of the search: the fit did not find it."""


def _core_fit(data: MaterialData, base: HystereticFriction, name: str):
    """The fit itself (no bootstrap): (law, estimates, notes, failure)."""
    stop, start, wave, fail = (data.select(k) for k in ("stop", "start", "wave", "failure"))
    notes: list[str] = []
    est: dict[str, Estimate] = {}
    law = base.replace(name=name, source=f"fitted to {data.source}")
    shape_fit = None
    if len(start) and not len(stop):
        raise ConfigError(f"{data.source}, column kind: start points (rows {_rows(data, 'start')}) need stop points "
                          f"too: h_start (3.11) shares zeta1, zeta2 and L with h_stop (3.10)")
    if len(stop) and len(start):
        names = ["zeta1", "zeta2", "zeta3", "L"]
        if len(stop) + len(start) < 4:
            raise _too_few(data, "stop/start", len(stop) + len(start), names)
        law, report = fit_stop_start(stop.zeta, stop.h, start.zeta, start.h, law.beta, law.beta_star, law.kappa,
                                     g=law.g, name=name, source=law.source)
        est.update(_estimates_from(report, ("L",)))
        shape_fit = (("zeta1", "zeta2", "zeta3", "L"), report.covariance)
    elif len(stop):
        if len(stop) < 3:
            raise _too_few(data, "stop", len(stop), ["zeta1", "zeta2", "L"])
        law, report = fit_stop_only(stop.zeta, stop.h, zeta3=base.zeta3, beta=law.beta, beta_star=law.beta_star,
                                    kappa=law.kappa, g=law.g, name=name, source=law.source)
        est.update(_estimates_from(report, ("L",)))
        shape_fit = (("zeta1", "zeta2", "L"), report.covariance)
        est["zeta3"] = _fixed("zeta3", law.zeta3, "not constrained (no start points)")
        notes.append(f"zeta3 is not constrained by stop points alone; zeta3 = {math.degrees(law.zeta3):.4g} deg is "
                     f"taken from the base law {base.name} (or the middle of (zeta1, zeta2)); add start points to fit it")
    else:
        for key in ("zeta1", "zeta2", "zeta3", "L"):
            est[key] = _fixed(key, getattr(law, key), f"not fitted (from base law {base.name})")
    if shape_fit is not None:
        for key in shape_fit[0]:
            value = getattr(law, key)
            if key != "L" and not (_EDGE < value < math.pi / 2 - _EDGE):  # a stop point at 45 deg gave zeta1 = 0.000
                notes.append(f"{key} = {math.degrees(value):.4g} deg lies at the edge of its search range (0, 90) deg: "
                             f"the points do not determine it and this fit is not meaningful; look for a point the "
                             f"law cannot reach among the residuals")
    est["beta"] = _fixed("beta", law.beta, f"not fitted (from base law {base.name}; Pouliquen 1999a)")

    failure = None
    bs_range = None
    if len(fail):
        lo, hi, wrong, informative = failure_interval(law, fail.zeta, fail.h, fail.observed)
        failure = {"beta_star_low": lo, "beta_star_high": hi, "misclassified": wrong, "informative_points": informative}
        bs_range = (lo, hi)
        if informative == 0:
            notes.append("no failure point lies at an angle in (zeta1, zeta2) below h_start: they do not constrain beta*")
        if wrong:
            notes.append(f"{wrong} failure point(s) disagree with the fitted existence domain for every beta*")
    if len(wave):
        if len(wave) < 2:
            raise _too_few(data, "wave", len(wave), ["beta_star", "kappa"])
        law, report = fit_wave_speeds(law, wave.zeta, wave.h, wave.speed, beta_star_range=bs_range)
        if shape_fit is not None:
            report = _propagate_shape_uncertainty(law, wave, report, *shape_fit)
        est.update(_estimates_from(report, ("kappa",)))
        # The 95 % interval of beta* is NOT clipped to the failure interval: that interval is computed
        # with the fitted zeta's and L, themselves uncertain (clipping measured 72 % coverage over 40 sets).
        none = wave.rows[model_wave_speeds(law, wave.zeta, wave.h) == 0.0]
        if none.size:
            notes.append(f"the fitted law predicts no wave (speed 0, outside (5.18)-(5.19)) at the wave point(s) of "
                         f"row(s) {', '.join(str(r) for r in none)}")
    elif failure is not None and failure["informative_points"]:
        lo, hi = failure["beta_star_low"], failure["beta_star_high"]
        mid = 0.5 * (lo + min(hi, 0.99))
        law = law.replace(beta_star=mid)
        est["beta_star"] = Estimate(name="beta_star", value=mid, sigma=(min(hi, 0.99) - lo) / math.sqrt(12.0),
                                    ci_low=lo, ci_high=hi, unit="", method="failure interval")
        est["kappa"] = _fixed("kappa", law.kappa, f"not fitted (from base law {base.name}; needs wave points)")
        notes.append(f"beta* from failure points alone: any value in ({lo:.4g}, {hi:.4g}] predicts them equally; "
                     f"the middle is used and sigma is that of a uniform distribution on the interval")
    else:
        est["beta_star"] = _fixed("beta_star", law.beta_star, f"not fitted (from base law {base.name})")
        est["kappa"] = _fixed("kappa", law.kappa, f"not fitted (from base law {base.name})")
    order = ("zeta1", "zeta2", "zeta3", "L", "beta", "beta_star", "kappa")
    return law, {k: est[k] for k in order}, notes, failure


def _propagate_shape_uncertainty(law, wave, report: FitReport, names, shape_cov) -> FitReport:
    """Add to the (β*, ln κ) covariance the part carried over from the fitted ζ's and 𝓛 (linearised).

    With J = ∂r/∂(β*, ln κ) and G = ∂r/∂θ of the wave residuals r (θ = the h_stop/h_start
    parameters in their fitted coordinates: radians and ln 𝓛), the optimum moves by
    A δθ, A = −(JᵀJ)⁻¹JᵀG, so Σ = Σ_wave + A Σ_θ Aᵀ.
    """
    if not np.all(np.isfinite(shape_cov)) or not np.all(np.isfinite(report.covariance)):
        return report
    zeta, h0 = wave.zeta, wave.h
    base_speed = model_wave_speeds(law, zeta, h0)
    step = 1e-6

    def column(changed) -> np.ndarray:
        try:
            return (model_wave_speeds(changed, zeta, h0) - base_speed) / step
        except Exception:  # noqa: BLE001 - a perturbation leaving the law's domain: no propagation
            return np.full(base_speed.shape, np.nan)

    J = np.column_stack([column(law.replace(beta_star=law.beta_star + step)),
                         column(law.replace(kappa=law.kappa * math.exp(step)))])
    G = np.column_stack([column(law.replace(L=law.L * math.exp(step))) if n == "L"
                         else column(law.replace(**{n: getattr(law, n) + step})) for n in names])
    if not (np.all(np.isfinite(J)) and np.all(np.isfinite(G))):
        return report
    A = -np.linalg.pinv(J) @ G
    cov = report.covariance + A @ shape_cov @ A.T
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return FitReport(parameters=report.parameters,
                     standard_errors={"beta_star": float(se[0]), "kappa": report.parameters["kappa"] * float(se[1])},
                     residual_norm=report.residual_norm, n_data=report.n_data, covariance=cov,
                     success=report.success, message=report.message + "; includes the h_stop/h_start uncertainty")


def residual_table(law: HystereticFriction, data: MaterialData) -> list[dict[str, object]]:
    """Each point with its model value and residual (degrees for stop/start, cm/s for waves, agreement for failures)."""
    out: list[dict[str, object]] = []
    t = failure_threshold(law, data.zeta, data.h)
    speeds = np.full(data.zeta.shape, np.nan)
    waves = data.kind == "wave"
    if np.any(waves):
        speeds[waves] = model_wave_speeds(law, data.zeta[waves], data.h[waves])
    for i in range(len(data)):
        kind, z, h = str(data.kind[i]), float(data.zeta[i]), float(data.h[i])
        row: dict[str, object] = {"row": int(data.rows[i]), "kind": kind, "angle_deg": math.degrees(z), "h_mm": h * 1e3}
        if kind in ("stop", "start"):
            model = law.zeta_stop(h) if kind == "stop" else law.zeta_start(h)
            row.update(model_angle_deg=math.degrees(float(model)), residual_deg=math.degrees(z - float(model)))
        elif kind == "wave":
            row.update(speed_cm_s=float(data.speed[i]) * 1e2, model_speed_cm_s=speeds[i] * 1e2,
                       residual_cm_s=(float(data.speed[i]) - speeds[i]) * 1e2)
        else:
            holds = z < law.zeta4 and h < float(law.h_start(z))
            predicted = bool(holds and math.isfinite(t[i]) and law.beta_star <= t[i]) or bool(
                holds and law.zeta2 <= z < law.zeta4)
            row.update(observed=bool(data.observed[i]), predicted=predicted, agrees=predicted == bool(data.observed[i]))
        out.append(row)
    return out


def fit_material(data: MaterialData, *, base: HystereticFriction | None = None, name: str = "fitted",
                 bootstrap: int = 0, seed: int = 0) -> MaterialFit:
    """Fit every parameter the data constrain; ``bootstrap`` > 0 adds a bootstrap over rows within each kind."""
    if not isinstance(data, MaterialData):
        raise ArgumentTypeError(f"fit_material data = {data!r} must be a MaterialData (read a CSV with "
                                f"retrogressive.load_material_data(path)), not {type(data).__name__}")
    base = base if base is not None else glass_ballotini_2019()
    law, est, notes, failure = _core_fit(data, base, name)
    if bootstrap:
        rng = np.random.default_rng(seed)
        groups = [np.flatnonzero(data.kind == k) for k in ("stop", "start", "wave", "failure")]
        samples: dict[str, list[float]] = {k: [] for k, e in est.items() if e.method == "covariance"}
        failed = 0
        for _ in range(int(bootstrap)):
            pick = np.concatenate([rng.choice(g, g.size, replace=True) for g in groups if g.size])
            try:
                _, e2, _, _ = _core_fit(data.subset(pick), base, name)
            except Exception:  # noqa: BLE001 - a degenerate resample (e.g. all one angle) is skipped
                failed += 1
                continue
            for k in samples:
                samples[k].append(e2[k].value)
        for k, values in samples.items():
            if len(values) >= 2:
                arr = np.array(values)
                est[k] = Estimate(**{**est[k].__dict__, "bootstrap_sigma": float(np.std(arr, ddof=1)),
                                     "bootstrap_low": float(np.percentile(arr, 2.5)),
                                     "bootstrap_high": float(np.percentile(arr, 97.5))})
        notes.append(f"bootstrap: {bootstrap - failed} of {bootstrap} resamples fitted (seed {seed})")
    return MaterialFit(law=law, estimates=est, residuals=residual_table(law, data), notes=notes, failure=failure,
                       data=data)
