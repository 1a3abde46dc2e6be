"""Write ``src/retrogressive/contract/schemas/<command>.json`` from one dictionary of keys.

Every key of every ``--json`` is described once, in :data:`KEYS` (its type and its meaning with
its unit), so one key means one thing in every schema.  The keys of each command, and which of
them are required, come from running the cases of ``tests/test_json_contract.py`` (every mode of
every command): a key seen in every run of a command is required, one seen in some runs is
optional, and no other key is allowed (``additionalProperties: false``), so a key added or renamed
without its schema fails the contract test.

Run after changing a ``--json``::

    python tools/make_json_schemas.py

A key missing from :data:`KEYS` stops the script with its name; describe it and run again.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "src" / "retrogressive" / "contract" / "schemas"
DRAFT = "https://json-schema.org/draft/2020-12/schema"

NUMBER = {"type": "number"}
QUANTITY = {"anyOf": [{"type": "number"}, {"type": "null"}, {"enum": ["inf", "-inf"]}]}
"""A computed value: a number (SI), null where it does not exist (with <key>_reason), or "inf"/"-inf"."""
INTEGER = {"type": "integer"}
STRING = {"type": "string"}
BOOLEAN = {"type": "boolean"}
TEXT_OR_NULL = {"type": ["string", "null"]}
STRINGS = {"type": "array", "items": {"type": "string"}}

K = dict[str, tuple[dict, str]]
KEYS: K = {
    # --------------------------------------------------------------------- slope, layer, law
    "angle_deg": (NUMBER, "Slope angle zeta in degrees, as given (not a round trip through radians)."),
    "h0": (NUMBER, "Thickness h0 of the static layer in m."),
    "h": (NUMBER, "Thickness h of the flow or of a measured point in m."),
    "material": (STRING, "The friction law: a preset name, or the law's name and where it came from."),
    "kappa": (QUANTITY, "Interpolation exponent kappa of the intermediate regime (3.7), dimensionless; null for a "
                        "law without one."),
    "beta_star": (QUANTITY, "beta*, the Froude number of the intermediate/dynamic transition (3.7), dimensionless; "
                            "null for a law without one."),
    "beta": (NUMBER, "beta of the dynamic friction (3.6), dimensionless."),
    "friction_class": (STRING, "Python class of the friction law."),
    "lambda": (NUMBER, "Velocity-profile parameter lambda of (4.1)-(4.2), dimensionless."),
    "zeta1_deg": (NUMBER, "zeta1 of the friction law (3.6) in degrees."),
    "zeta2_deg": (NUMBER, "zeta2 of the friction law (3.6) in degrees."),
    "zeta3_deg": (NUMBER, "zeta3 of the friction law (3.8) in degrees."),
    "zeta4_deg": (NUMBER, "zeta4 = atan(mu at the dynamic-regime limit) of the friction law in degrees."),
    "L": (NUMBER, "Length scale L of the friction law (3.6) in m."),
    "name": (STRING, "Name: of the material, or of the fitted parameter (its key)."),
    "source": (STRING, "Where the material's parameters come from, in words."),
    "viscous": (BOOLEAN, "True if the depth-averaged viscous term was included."),
    "viscous_note": (STRING, "With --viscous only: what is verified about the viscous term (its form, its 1-D limit) "
                             "and what is not (the overall factor of nu; in 2-D the tensor), and its effect on the "
                             "wave speed."),
    # --------------------------------------------------------------------- the exact wave (section 5)
    "h_c": (QUANTITY, "Thickness at the critical point of the travelling wave (5.10) in m."),
    "Fr_c": (QUANTITY, "Froude number at the critical point, dimensionless."),
    "u_c": (QUANTITY, "Depth-averaged velocity at the critical point in m/s."),
    "u_w": (QUANTITY, "Wave velocity u_w in m/s, negative (the wave moves upslope, x points downslope)."),
    "wave_speed": (QUANTITY, "Upslope speed |u_w| of the failure front in m/s, positive upslope."),
    "wave_speed_stderr": (QUANTITY, "Standard error of wave_speed in m/s."),
    "wave_speed_min": (QUANTITY, "Smallest wave_speed of a retrogressive wave at this angle (5.24) in m/s."),
    "wave_speed_max": (QUANTITY, "Largest wave_speed at this angle (5.25) in m/s; \"inf\" when unbounded."),
    "h_inf": (QUANTITY, "Thickness of the uniform flow far behind (downslope of) the front in m."),
    "h_inf_stderr": (QUANTITY, "Standard error of h_inf in m."),
    "u_inf": (QUANTITY, "Depth-averaged velocity of the uniform flow far behind the front in m/s."),
    "Fr_inf": (QUANTITY, "Froude number of the uniform flow far behind the front, dimensionless."),
    "surface_speed": (QUANTITY, "Surface velocity u_s of the flow behind the front (4.2) in m/s, positive downslope."),
    "surface_speed_stderr": (QUANTITY, "Standard error of surface_speed in m/s."),
    "has_far_field": (BOOLEAN, "True if the wave ends in a uniform flow far downstream (5.16)-(5.17)."),
    "note": (STRING, "A note on the result, in words (empty when there is none)."),
    # --------------------------------------------------------------------- channel (issue 24)
    "viscous_form": ({"anyOf": [{"type": "string", "enum": ["symmetric", "thin-film"]}, {"type": "null"}]},
                     "Form of the 2-D viscous stress: symmetric (nu h^1.5 D) or thin-film (nu h^1.5 (D + tr(D) I)/2); "
                     "docs/explanation/channel.md."),
    # --------------------------------------------------------------------- numerics (the netCDF attributes' keys)
    "scheme_name": ({"type": "string", "enum": ["kt", "central-upwind"]},
                    "Flux scheme: kt (Kurganov-Tadmor 2000, the paper's) or central-upwind (Kurganov-Noelle-Petrova "
                    "2001); docs/howto/choose_scheme.md."),
    "reconstruction": ({"type": "string", "enum": ["primitive", "conservative"]},
                       "Variables the MUSCL reconstruction limits: primitive (h and u) or conservative (h and hu)."),
    "limiter_theta": (QUANTITY, "theta of the generalised minmod limiter, in [1, 2], dimensionless; null (with "
                                "limiter_theta_reason) for the 2-D superbee limiter, which has none."),
    "cfl": (NUMBER, "Courant number of the time step, dimensionless."),
    "backend": ({"type": "string", "enum": ["numba", "numba-parallel", "numpy"]},
                "Kernel backend that ran: the requested one, or numpy where a law of one's own could not be "
                "compiled."),
    "limiter": ({"type": "string", "enum": ["minmod", "superbee"]},
                "2-D slope limiter: minmod (the generalised minmod of limiter_theta) or superbee."),
    "step_rule": ({"type": "string", "enum": ["min", "harmonic"]},
                  "2-D time-step rule: harmonic, dt (a_x/dx + a_y/dy) = 2 cfl, or min, dt = cfl min(dx/a_x, "
                  "dy/a_y); docs/explanation/time_step.md."),
    "flux_given": (NUMBER, "The volume flux given with --flux, in m^3/s."),
    "thickness_given": (NUMBER, "The channel thickness given with --thickness, in m."),
    "thickness": (QUANTITY, "Thickness H of the steady channel, uniform across it, in m."),
    "width": (QUANTITY, "Width W of the steady channel, levee to levee, in m."),
    "centre_speed": (QUANTITY, "Downslope speed on the channel's centreline, in m/s."),
    "flux": (QUANTITY, "Volume flux down the steady channel, H times the integral of u across it, in m^3/s."),
    "froude_centre": (QUANTITY, "Froude number u/sqrt(g H cos zeta) on the channel's centreline, dimensionless."),
    "y": ({"anyOf": [{"type": "array", "items": {"type": "number"}}, {"type": "null"}]},
          "Cross-slope positions of the velocity profile, from -W/2 to W/2, in m."),
    "u_profile": ({"anyOf": [{"type": "array", "items": {"type": "number"}}, {"type": "null"}]},
                  "Downslope speed u(y) of the steady channel at the positions y, in m/s."),
    "other_thicknesses": ({"type": "array", "items": {"type": "number"}},
                          "Other channel thicknesses with the same flux, in m (a flux may have up to three)."),
    "thickness_min": (QUANTITY, "H_min, the thinnest channel thickness with a steady channel (its width is unbounded), "
                                "in m."),
    "viscous_nu": (QUANTITY, "nu of the depth-averaged viscous term nu h^1.5, in m^1.5/s."),
    "waves_exist": (BOOLEAN, "True if a retrogressive wave exists (h0_min <= h0 < h0_max)."),
    # --------------------------------------------------------------------- bounds
    "h0_min": (QUANTITY, "Thinnest static layer that a retrogressive wave can climb (5.19) in m."),
    "h0_max": (QUANTITY, "Upper bound of h0 for a retrogressive wave (5.18), = h_start, in m; \"inf\" below zeta3."),
    "h_start": (QUANTITY, "h_start(zeta), the thickest layer that stays static (3.11), in m; \"inf\" below zeta3."),
    "h_stop": (QUANTITY, "h_stop(zeta), the thickness at which a steady flow stops (3.10), in m."),
    "h_star": (QUANTITY, "h*(zeta), the thinnest dynamic steady flow (Fr = beta*, 3.12), which is the thinnest "
                         "critical point of a wave; for a law of one's own found by root finding on its mu; in m."),
    "angle_min_deg": (NUMBER, "Smallest slope angle of a retrogressive wave on this layer (5.21) in degrees."),
    "angle_max_deg": (NUMBER, "Largest slope angle of a retrogressive wave on this layer (5.20) in degrees."),
    # --------------------------------------------------------------------- simulations
    "cells": (INTEGER, "Number of grid cells (of the whole grid in 2-D)."),
    "cells_x": (INTEGER, "Grid cells downslope."),
    "cells_y": (INTEGER, "Grid cells across the slope."),
    "dx": (NUMBER, "Cell size downslope in m."),
    "dy": (NUMBER, "Cell size across the slope in m."),
    "t_end": (NUMBER, "Simulated time in s."),
    "steps": (INTEGER, "Time steps taken."),
    "outcome": (STRING, "What the run did: static, downslope, retrogressive, unsteady, spontaneous (or failed); "
                        "a source run with no static layer: deposit or flowing; a release run: decays, grows, "
                        "steady, secondary or undetermined."),
    "outcome_reason": (STRING, "Why the run was given its outcome, in words."),
    "predicted_outcome": (TEXT_OR_NULL, "The outcome the exact theory of section 5 predicts."),
    "predicted_reason": (TEXT_OR_NULL, "Why the exact theory predicts it, in words."),
    "predicted_outcome_1d": (TEXT_OR_NULL, "The outcome the 1-D exact theory of section 5 predicts."),
    "predicted_reason_1d": (TEXT_OR_NULL, "Why the 1-D exact theory predicts it, in words."),
    "exact_wave_speed": (QUANTITY, "wave_speed of the exact travelling wave (section 5) in m/s."),
    "exact_wave_speed_1d": (QUANTITY, "wave_speed of the exact planar (1-D) travelling wave in m/s."),
    "exact_h_inf": (QUANTITY, "h_inf of the exact travelling wave in m."),
    "exact_u_inf": (QUANTITY, "u_inf of the exact travelling wave in m/s."),
    "wave_speed_window": ({"anyOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                                     {"type": "null"}]}, "Time window [t0, t1] of the front-speed fit in s."),
    "wave_speed_fit_residual": (QUANTITY, "RMS residual of the straight-line fit of the front track in m."),
    "wave_speed_steadiness": (QUANTITY, "Relative change of the front speed over the fit window, dimensionless."),
    "front_reached_boundary": (BOOLEAN, "True if the front reached the end of the domain."),
    "uniform_region": ({"anyOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                                  {"type": "null"}]}, "Where h_inf was measured: [x_from, x_to] in m."),
    "mass_error": (QUANTITY, "Relative mass-balance error, dimensionless."),
    "wall_time": (QUANTITY, "Wall-clock time in s."),
    "cell_updates_per_second": (QUANTITY, "Cell updates per second of wall time, 1/s."),
    "status": (STRING, "How the run ended: completed, interrupted or blew_up."),
    "output": (STRING, "Path of the file written."),
    "mobilised_area": (QUANTITY, "Area of the plane that moved in m^2."),
    "opening_angle_deg": (QUANTITY, "Half-angle of the mobilised footprint downslope of the perturbation in degrees."),
    # --------------------------------------------------------------------- sources and deposits (issue 24)
    "bed": (STRING, "What lay on the plane at t = 0: layer, hstop, bare or flow (the source's steady flow)."),
    "source_flux": (NUMBER, "Volume flux of the 2-D source through its gate in m^3/s."),
    "source_flux_per_width": (NUMBER, "Flux of the source per unit width in m^2/s (2-D: source_flux over the "
                                      "width of the gate's cells)."),
    "source_thickness": (NUMBER, "Thickness of the flow the source feeds in m."),
    "source_velocity": (NUMBER, "Depth-averaged downslope velocity of the flow the source feeds in m/s."),
    "source_cutoff": (QUANTITY, "Time at which the source was shut in s; \"inf\" if never."),
    "source_volume_per_width": (NUMBER, "Volume per unit width the 1-D source fed in m^2."),
    "source_volume": (NUMBER, "Volume the 2-D source fed in m^3."),
    "source_width": (NUMBER, "Width of the 2-D source's gate across the slope, as given, in m."),
    "source_centre": (NUMBER, "y of the centre of the 2-D source's gate in m."),
    "source_gate": ({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                    "The 2-D gate across the slope: [y_from, y_to] in m."),
    "source_gate_cells_width": (NUMBER, "Width of the cells the 2-D gate feeds (n dy) in m."),
    "deposit_thickness": (QUANTITY, "Mean thickness of the deposit after the cut-off, away from both ends, in m."),
    "deposit_window": ({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                       "Where deposit_thickness was measured: [x_from, x_to] in m."),
    "deposit_spread": (QUANTITY, "(max - min)/mean of the deposit's thickness in its window, dimensionless."),
    "deposition_front_speed": (QUANTITY, "Downslope speed of the deposition front (the most upslope moving cell) "
                                         "after the cut-off in m/s, positive downslope."),
    # --------------------------------------------------------------------- releases on erodible layers (issue 24)
    "release": (STRING, "The finite release placed on the bed at t = 0: cap or box."),
    "release_volume": (NUMBER, "The volume released, as asked for, in m^3."),
    "release_volume_on_grid": (NUMBER, "The released volume on the grid, the sum of its cell averages times dx dy, "
                                       "in m^3 (release_volume to rounding)."),
    "release_volume_per_width": (NUMBER, "The volume per unit width released in 1-D, as asked for, in m^2."),
    "release_volume_per_width_on_grid": (NUMBER, "The 1-D release on the grid, the sum of its cell averages times "
                                                 "dx, in m^2 (release_volume_per_width to rounding)."),
    "moving_volume_per_width_start": (QUANTITY, "1-D: volume per unit width of the moving cells at the start of the "
                                                "late window in m^2."),
    "moving_volume_per_width_end": (QUANTITY, "1-D: volume per unit width of the moving cells at the end of the "
                                              "window in m^2."),
    "moving_volume_per_width_peak": (QUANTITY, "1-D: largest volume per unit width of the moving cells in the window "
                                               "in m^2."),
    "release_x": (NUMBER, "x of the release's centre in m."),
    "release_y": (NUMBER, "y of the release's centre in m."),
    "release_peak_thickness": (NUMBER, "Largest thickness of the release (a cap's centre, a box's thickness) in m."),
    "release_speed": (NUMBER, "Downslope speed of the release's grains at t = 0 in m/s (0: released at rest)."),
    "release_radius": (QUANTITY, "Radius of a cap in m (1-D: the parabola's half-length); null for a box."),
    "release_length": (QUANTITY, "Downslope length of a box in m; null for a cap."),
    "release_width": (QUANTITY, "Cross-slope width of a box in m; null for a cap."),
    "avalanche_window": ({"type": "array", "items": QUANTITY, "minItems": 2, "maxItems": 2},
                         "[t_from, t_to] in s: the samples before the avalanche front nears the outflow end."),
    "moving_volume_start": (QUANTITY, "Volume of the moving cells at the start of the late window in m^3."),
    "moving_volume_end": (QUANTITY, "Volume of the moving cells at the end of the window in m^3."),
    "moving_volume_peak": (QUANTITY, "Largest volume of the moving cells in the window in m^3."),
    "moving_volume_ratio": (QUANTITY, "moving_volume_end / moving_volume_start (1-D: of the volumes per unit "
                                      "width), dimensionless."),
    "avalanche_front_speed": (QUANTITY, "Speed of the avalanche front (most downslope moving cell) over the late "
                                        "window in m/s, positive downslope."),
    "avalanche_width_start": (QUANTITY, "Cross-slope extent of the moving cells at the start of the late window in m."),
    "avalanche_width_end": (QUANTITY, "Cross-slope extent of the moving cells at the end of the window in m."),
    "avalanche_bodies_max": (INTEGER, "Most separate moving regions (each with at least 10 % of the moving volume) "
                                      "at any sample in the window."),
    "avalanche_stopped_at": (QUANTITY, "When the avalanche came to rest in s; null if it did not in its window."),
    "deposit_rise_max": (NUMBER, "Largest rise of the final thickness above the initial layer in m."),
    "deposit_erosion_max": (NUMBER, "Deepest erosion of the final thickness below the initial layer in m."),
    # --------------------------------------------------------------------- sweep
    "store": (STRING, "Folder of the per-point records of the sweep."),
    "points": (INTEGER, "Number of points (runs, or averaged scan points for profiles)."),
    "computed": (INTEGER, "Points run by this call."),
    "reused": (INTEGER, "Points taken from the store."),
    "engine": (STRING, "Where the points ran, in words."),
    "digest": (STRING, "Digest of the sweep's settings (the store is tied to it)."),
    "figures": (STRINGS, "Paths of the figures drawn."),
    "agreement": ({"$ref": "#/$defs/agreement"}, "How the simulated phase diagram agrees with the exact one."),
    "matching": (INTEGER, "Points whose outcome is the exact prediction."),
    "match_fraction": (QUANTITY, "Fraction of points whose outcome is the exact prediction, dimensionless."),
    "points_away_from_boundaries": (INTEGER, "Points not next to a boundary of the exact phase diagram."),
    "match_fraction_away_from_boundaries": (QUANTITY, "match_fraction over the points away from the boundaries."),
    "wave_or_not_match_fraction": (QUANTITY, "Fraction of points where wave / no wave agrees, dimensionless."),
    "worst_speed_error": ({"anyOf": [{"$ref": "#/$defs/worst"}, {"type": "null"}]},
                          "The point of largest |relative wave-speed error|, where both are waves."),
    "worst_speed_error_away_from_boundaries": (QUANTITY, "Largest |relative wave-speed error| away from the "
                                                         "boundaries, dimensionless."),
    "mean_abs_speed_error": (QUANTITY, "Mean |relative wave-speed error| over the points where both are waves."),
    "relative_error": (NUMBER, "(wave_speed - exact_wave_speed) / exact_wave_speed, dimensionless."),
    "paper_lines": ({"$ref": "#/$defs/paper_lines"}, "The agreement on the paper's three classes only."),
    "classes": (STRING, "The classes compared, in words."),
    "confusion": ({"type": "object", "additionalProperties": {"type": "object",
                                                              "additionalProperties": {"type": "integer"}}},
                  "Count of points by predicted outcome, then by simulated outcome."),
    "mismatches": ({"type": "array", "items": {"$ref": "#/$defs/mismatch"}}, "The points whose outcome differs."),
    "on_boundary": (BOOLEAN, "True if the point is next to a boundary of the exact phase diagram."),
    "reason": (STRING, "Why, in words."),
    "outcome_source": (STRING, "Which classifier gave the outcomes: summary or provisional."),
    # --------------------------------------------------------------------- fit
    "estimates": ({"type": "object", "additionalProperties": {"$ref": "#/$defs/estimate"}},
                  "One estimate per parameter, keyed by its name (zeta1_deg in degrees, L in m, others "
                  "dimensionless)."),
    "value": (NUMBER, "The estimate, in the unit of its key (degrees for _deg, else SI)."),
    "sigma": (QUANTITY, "One-sigma standard error of the estimate, same unit."),
    "ci_low": (QUANTITY, "Lower end of the 95 % interval, same unit."),
    "ci_high": (QUANTITY, "Upper end of the 95 % interval, same unit."),
    "unit": (STRING, "Unit of the estimate: deg, m or 1 (dimensionless)."),
    "method": (STRING, "How the estimate was made (covariance, or why it was not fitted)."),
    "bootstrap_sigma": (QUANTITY, "Bootstrap standard error, same unit."),
    "bootstrap_low": (QUANTITY, "Lower end of the bootstrap 95 % interval, same unit."),
    "bootstrap_high": (QUANTITY, "Upper end of the bootstrap 95 % interval, same unit."),
    "residuals": ({"type": "array", "items": {"$ref": "#/$defs/residual"}}, "Each data point with its model value "
                                                                            "and residual."),
    "row": (INTEGER, "Row of the CSV file (the header is row 1)."),
    "kind": (STRING, "Kind of data point: stop, start, wave or failure."),
    "model_angle_deg": (NUMBER, "Angle of the fitted law at this thickness (h_stop or h_start inverted) in degrees."),
    "residual_deg": (NUMBER, "Data minus model angle in degrees."),
    "speed": (NUMBER, "Measured |u_w| of a wave point in m/s."),
    "model_speed": (QUANTITY, "|u_w| of the fitted law at this point in m/s."),
    "residual_speed": (QUANTITY, "Data minus model |u_w| in m/s."),
    "observed": (BOOLEAN, "Whether the failure was observed."),
    "predicted": (BOOLEAN, "Whether the fitted law predicts a failure."),
    "agrees": (BOOLEAN, "True if observed and predicted agree."),
    "notes": (STRINGS, "Notes on the fit, in words."),
    "failure_interval": ({"anyOf": [{"$ref": "#/$defs/failure_interval"}, {"type": "null"}]},
                         "The interval of beta* allowed by the failure points."),
    "beta_star_low": (QUANTITY, "Lower end of the beta* interval allowed by the failure points."),
    "beta_star_high": (QUANTITY, "Upper end of the beta* interval allowed by the failure points."),
    "misclassified": (INTEGER, "Failure points the fitted law gets wrong."),
    "informative_points": (INTEGER, "Failure points that constrain beta*."),
    "data": (STRING, "The data file read."),
    "points_by_kind": ({"type": "object", "properties": {k: {"type": "integer", "description": f"Number of {k} points."}
                                                          for k in ("stop", "start", "wave", "failure")},
                        "required": ["stop", "start", "wave", "failure"], "additionalProperties": False},
                       "Number of data points of each kind."),
    "files": (STRINGS, "Paths of the files written."),
    "material_toml": (STRING, "The fitted material as a [material] TOML table (degrees and mm, as a material file)."),
    # --------------------------------------------------------------------- materials
    "materials": ({"type": "array", "items": {"$ref": "#/$defs/material"}}, "The materials, one object each."),
    # --------------------------------------------------------------------- stability
    "u": (QUANTITY, "Depth-averaged velocity of the steady uniform flow in m/s; null where no such flow exists."),
    "Fr": (QUANTITY, "Froude number of the steady uniform flow, dimensionless; null where no such flow exists."),
    "regime": (TEXT_OR_NULL, "Friction regime of the flow: intermediate or dynamic; null where no such flow exists."),
    "Fr_critical": (QUANTITY, "Froude number above which the uniform flow is unstable, dimensionless."),
    "unstable": ({"type": ["boolean", "null"]}, "True if the uniform flow is linearly unstable; null where no such "
                                                "flow exists."),
    "growth_rate": (QUANTITY, "Growth rate of the mode in 1/s."),
    "phase_speed": (QUANTITY, "Phase speed of the mode in m/s."),
    "wavelength": (QUANTITY, "Wavelength of the mode asked for in m."),
    "most_unstable_wavelength": (QUANTITY, "Wavelength of the fastest-growing mode in m."),
    "cutoff_wavenumber": (QUANTITY, "Wavenumber above which modes decay in 1/m."),
    "cutoff_frequency": (QUANTITY, "Frequency above which modes decay in Hz."),
    # --------------------------------------------------------------------- lambda
    "mean_speed": (NUMBER, "Depth-averaged speed ubar in m/s."),
    "ratio": (NUMBER, "surface_speed / mean_speed, dimensionless."),
    # --------------------------------------------------------------------- spacetime, profiles, synthesize
    "frames": (INTEGER, "Number of frames of the movie."),
    "fps": (NUMBER, "Frame rate in frames per second (1/s)."),
    "pixels": (INTEGER, "Pixels along the line of the space-time image."),
    "scale_px_per_m": (NUMBER, "Image scale in pixels per m."),
    "front_fit_t_start": (QUANTITY, "Start of the front fit in s."),
    "front_fit_t_end": (QUANTITY, "End of the front fit in s."),
    "front_fit_points": (INTEGER, "Frames in the front fit."),
    "front_fit_residual_rms": (QUANTITY, "RMS residual of the front fit in m."),
    "front_x0": (QUANTITY, "Front position at t = 0 of the fit in m."),
    "surface_lag_frames": (INTEGER, "Frame lag of the streak correlation."),
    "surface_windows": (INTEGER, "Streak windows examined."),
    "surface_family_windows": (INTEGER, "Streak windows in the family that gives surface_speed."),
    "wave_speed_source": (STRING, "Where wave_speed came from: given, or auto (aligned scans)."),
    "h0_stderr": (QUANTITY, "Standard error of h0 in m."),
    "thickness_drop": (QUANTITY, "h0 - h_inf in m."),
    "thickness_drop_stderr": (QUANTITY, "Standard error of thickness_drop in m."),
    "transition_length": (QUANTITY, "Distance behind the failure point to within 5 % of the drop in m."),
    "transition_length_stderr": (QUANTITY, "Standard error of transition_length in m, from batch means over "
                                           "consecutive groups of scans."),
    "h_inf_drift": (QUANTITY, "h_inf of the later half of the scans minus that of the earlier half in m: the flow "
                              "behind the wave was not steady if it exceeds about 2 h_inf_drift_stderr."),
    "h_inf_drift_stderr": (QUANTITY, "Standard error of h_inf_drift in m."),
    "noise": (QUANTITY, "Noise of one scan point in m."),
    "scan_count": (INTEGER, "Number of profilometer scans."),
    "bin_width": (NUMBER, "Width of the bins of the moving-frame average in m."),
    "far_field": ({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                  "Where h_inf is measured: [a, b] behind the failure point in m."),
    "failure_shift": (QUANTITY, "Shift of the failure point in the moving frame in m."),
    "exact_h0": (NUMBER, "h0 of the exact wave compared in m."),
    "exact_thickness_drop": (QUANTITY, "thickness_drop of the exact wave in m."),
    "exact_transition_length": (QUANTITY, "transition_length of the exact wave in m."),
    "exact_rms_deviation": (QUANTITY, "RMS of measured minus exact thickness in m."),
    "figure": (STRING, "Path of the figure drawn."),
    "run_wave_speed": (QUANTITY, "wave_speed of the simulation's own summary in m/s."),
    "simulation_reason": (TEXT_OR_NULL, "Why the simulation has no far field, in words (null when it has one)."),
    "simulation": (STRING, "Path of the simulation kept (netCDF)."),
    "movie": (STRING, "Path of the movie written."),
    "frame_width": (INTEGER, "Frame width in pixels."),
    "frame_height": (INTEGER, "Frame height in pixels."),
    "camera_noise": (NUMBER, "Camera noise in grey levels of 255."),
    "exposure": (NUMBER, "Exposure time in s."),
    "scans": (STRING, "Path of the profilometer scans written."),
    "scan_noise": (NUMBER, "Thickness noise of the scans in m."),
    "scan_interval": (NUMBER, "Time between scans in s."),
}

OPTIONAL_EXTRA = {
    "simulate": ["viscous_note"], "simulate2d": ["viscous_note"],
    "profiles": ["figure"], "spacetime": ["figure"], "sweep": ["figures"], "synthesize": ["simulation", "movie",
    "frames", "fps", "scale_px_per_m", "frame_width", "frame_height", "camera_noise", "exposure", "scans",
    "scan_count", "scan_noise", "scan_interval"]
}
"""Keys a command writes only in modes the test cases do not all reach (an option not given)."""

TITLES = {
    "channel": "retrogressive channel --json: the steady channel between static levees",
    "wave": "retrogressive wave --json: the exact travelling wave (section 5)",
    "bounds": "retrogressive bounds --json: existence bounds (5.18)-(5.21)",
    "simulate": "retrogressive simulate --json: summary of a 1-D run",
    "simulate2d": "retrogressive simulate2d --json: summary of a 2-D run",
    "sweep": "retrogressive sweep --json: phase diagram by simulation against the exact one",
    "fit": "retrogressive fit --json: a material fitted to measured points",
    "materials": "retrogressive materials --json: the friction-law presets or one material file",
    "stability": "retrogressive stability --json: linear stability of a steady uniform flow",
    "lambda": "retrogressive lambda --json: lambda of the velocity profile from u_s and ubar (4.2)",
    "spacetime": "retrogressive spacetime --json: front and surface speeds from a movie",
    "profiles": "retrogressive profiles --json: profilometer scans averaged in the moving frame",
    "synthesize": "retrogressive synthesize --json: known answers of a synthetic experiment",
}
CONVENTIONS = ("Values are SI (m, s, m/s, m^2/s, 1/s) unless the key ends in _deg (degrees). A value that does not "
               "exist is null with a <key>_reason string beside it; an infinite value is the string \"inf\" or "
               "\"-inf\". See docs/reference/json.md.")

NESTED = {
    "agreement": ["points", "matching", "match_fraction", "points_away_from_boundaries",
                  "match_fraction_away_from_boundaries", "wave_or_not_match_fraction", "worst_speed_error",
                  "worst_speed_error_away_from_boundaries", "mean_abs_speed_error", "paper_lines", "confusion",
                  "mismatches", "outcome_source"],
    "paper_lines": ["classes", "match_fraction", "points_away_from_boundaries", "match_fraction_away_from_boundaries"],
    "worst": ["relative_error", "angle_deg", "h0", "wave_speed", "exact_wave_speed"],
    "mismatch": ["angle_deg", "h0", "outcome", "predicted_outcome", "on_boundary", "reason"],
    "estimate": ["name", "unit", "value", "sigma", "ci_low", "ci_high", "method", "bootstrap_sigma", "bootstrap_low",
                 "bootstrap_high"],
    "failure_interval": ["beta_star_low", "beta_star_high", "misclassified", "informative_points"],
    "material": ["name", "source", "zeta1_deg", "zeta2_deg", "zeta3_deg", "zeta4_deg", "L", "beta", "beta_star",
                 "kappa"],
}
NESTED_OPTIONAL = {"residual": ["row", "kind", "angle_deg", "h", "model_angle_deg", "residual_deg", "speed",
                                "model_speed", "residual_speed", "observed", "predicted", "agrees"]}
NESTED_REQUIRED = {"residual": ["row", "kind", "angle_deg", "h"], "material": ["name", "zeta1_deg", "zeta2_deg",
                                                                               "zeta3_deg", "L", "beta", "beta_star"]}
USES = {"sweep": ["agreement", "paper_lines", "worst", "mismatch"], "fit": ["estimate", "failure_interval", "residual"],
        "materials": ["material"]}


ROW_FIELDS = ["key", "quantity", "kind", "paper_value", "paper_fragment", "reconstruction_value", "source",
              "reference", "ours", "ours_from", "unit", "rule", "tolerance", "accepted_range", "tolerance_text",
              "tolerance_reason", "difference", "relative_difference", "verdict", "passed", "reconstruction_target",
              "note"]
"""The fields of a row of comparison.json (docs/howto/reproduce.md).  Only their presence is fixed here: a row's
'kind', 'source' and 'unit' are the report's (paper or reconstruction; a section or figure; the paper's unit), not
the keys of the same names in KEYS, so the row is not described key by key."""
REPRODUCE = {
    "$schema": DRAFT, "$id": "https://retrogressive.readthedocs.io/schemas/reproduce.json",
    "title": "retrogressive reproduce --json: report.json, the comparison with the paper and the reconstruction",
    "description": "The report's own record (report.json). 'comparison' holds the rows of comparison.json: the "
                   "numbers the paper prints (kind 'paper') and the consistency checks of our reconstruction of "
                   "Table 1 (kind 'reconstruction'). Each row carries its unit in 'unit' (the unit the paper "
                   "prints). A --material run has no rows. See docs/howto/reproduce.md.",
    "type": "object", "required": ["comparison", "verdicts", "figures", "parameters", "mode", "version"],
    "properties": {
        "comparison": {"type": "array", "items": {"type": "object", "required": ROW_FIELDS},
                       "description": "The rows of comparison.json: the numbers the paper prints (kind 'paper', "
                                      "paper_value as printed) and the checks of our reconstruction of Table 1 "
                                      "(kind 'reconstruction', paper_value null)."},
        "verdicts": {"type": "object", "description": "Number of rows of each verdict (pass, differs, no test), "
                                                      "per kind (paper, reconstruction)."},
        "paper_rows_differing": {**STRINGS, "description": "Keys of the paper rows whose verdict is 'differs'."},
        "reconstruction_checks_passed": {**BOOLEAN, "description": "True if every reconstruction row passes."},
        "paper_only": {**BOOLEAN, "description": "True for reproduce --paper-only."},
    },
    "additionalProperties": True,
}
"""The schema of reproduce --json, written by hand: its rows are the report's, not keys of KEYS."""


def prop(key: str) -> dict:
    if key.endswith("_reason") and key not in KEYS:
        return {"type": ["string", "null"], "description": f"Why {key[:-7]} is null, in words."}
    if key not in KEYS:
        raise SystemExit(f"describe the key {key!r} in KEYS of {__file__}")
    kind, text = KEYS[key]
    return {**kind, "description": text}


def obj(keys, required, *, allow_reasons: bool = True) -> dict:
    out = {"type": "object", "properties": {k: prop(k) for k in keys}, "required": sorted(required),
           "additionalProperties": False}
    if allow_reasons:
        out["patternProperties"] = {"_reason$": {"type": ["string", "null"]}}
    return out


def defs_for(command: str) -> dict:
    out = {}
    for name in USES.get(command, []):
        keys = NESTED.get(name) or NESTED_OPTIONAL[name]
        required = NESTED_REQUIRED.get(name, NESTED.get(name, []))
        out[name] = obj(keys, required)
    return out


def build(outputs: dict[str, list[tuple[str, dict]]]) -> dict[str, dict]:
    schemas = {}
    for command, runs in outputs.items():
        seen: list[str] = []
        for _, data in runs:
            seen += [k for k in data if k not in seen]
        seen += [k for k in OPTIONAL_EXTRA.get(command, []) if k not in seen]
        optional = OPTIONAL_EXTRA.get(command, [])
        required = [k for k in seen if all(k in data for _, data in runs) and not k.endswith("_reason")
                    and k not in optional]
        doc = {"$schema": DRAFT, "$id": f"https://retrogressive.readthedocs.io/schemas/{command}.json",
               "title": TITLES[command], "description": CONVENTIONS, **obj(seen, required)}
        defs = defs_for(command)
        if defs:
            doc["$defs"] = defs
        schemas[command] = doc
    schemas["reproduce"] = REPRODUCE
    return schemas


def main() -> None:
    sys.path.insert(0, str(ROOT / "tests"))
    import test_json_contract as contract

    tmp = Path(tempfile.mkdtemp(prefix="retrogressive-schemas-"))
    folder = tmp / "synthetic"
    folder.mkdir()
    synth = contract.run("synthesize", "--cells", "300", "--t-end", "0.25", "--movie", str(folder / "movie"),
                         "--frame-size", "300x40", "--fps", "100", "--scans", str(folder / "scans.csv"),
                         "--scan-interval", "0.01", "--json")
    outputs = contract.cases(tmp, (folder, synth))
    OUT.mkdir(parents=True, exist_ok=True)
    for command, doc in build(outputs).items():
        (OUT / f"{command}.json").write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
        print(f"wrote {OUT / (command + '.json')}")


if __name__ == "__main__":
    main()
