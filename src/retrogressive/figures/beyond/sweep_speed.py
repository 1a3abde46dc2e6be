"""Fig. 13a by simulation: contours of the simulated |u_w| over the exact contours (5.22).

Exact contours (black every 2 cm/s, grey in between) come from
:func:`retrogressive.exact.wave_speed_map` on a fine grid with the sweep's friction law; the
simulated ones (blue, dashed, same levels) from the sweep's ``wave_speed``, which is defined only
where the run formed a steady retrogressive wave.  Dots mark the simulated points.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...exact import bounds
from ...exact.speed_map import wave_speed_map
from .._common import GREEN, HALF_WIDTH, cm_s, mm, new_figure, paper_style, rad, save
from ._sweep import angle_limits, h0_limits_mm, inside, load_sweep, main

NAME = "sweep_speed"
TITLE = "Figure 13a by simulation — simulated |u_w| contours over the exact ones"
LEVELS_CM_S = np.arange(1.0, 21.0, 1.0)
SIMULATED = "#1f5fbf"
ANNOTATE_UP_TO = 25
"""Sweeps with at most this many simulated waves get each speed (cm/s) printed beside its point."""


def make(out_dir: Path, *, sweep, exact_points: int = 300, **_ignored) -> list[Path]:
    """Draw the figure from the sweep netCDF file ``sweep`` into ``out_dir`` (PNG and PDF)."""
    ds, law, sim, _pred = load_sweep(sweep)
    x_lo, x_hi = angle_limits(ds)
    y_lo, y_hi = h0_limits_mm(ds)
    zs = np.linspace(x_lo, x_hi, exact_points)
    h0s = np.linspace(max(y_lo, 1e-3), y_hi, exact_points) * 1e-3
    exact = cm_s(wave_speed_map(law, rad(zs), h0s))
    exact = np.where(exact > 0, exact, np.nan)
    simulated = cm_s(ds["wave_speed"].values).T  # (h0, angle)
    simulated = np.where(sim.T == "retrogressive", simulated, np.nan)
    zl = inside(law, np.linspace(x_lo, x_hi, 1200))
    lower, upper = mm(bounds.h0_min(law, rad(zl))), mm(bounds.h0_max(law, rad(zl)))
    with paper_style():
        fig = new_figure(HALF_WIDTH + 1.9, 3.3)
        ax = fig.add_subplot()
        major = LEVELS_CM_S[LEVELS_CM_S % 2 == 0]
        minor = LEVELS_CM_S[LEVELS_CM_S % 2 == 1]
        ax.contour(zs, mm(h0s), exact, levels=minor, colors="0.6", linewidths=0.6)
        cs = ax.contour(zs, mm(h0s), exact, levels=major, colors="black", linewidths=0.8)
        ax.clabel(cs, fmt="%g", fontsize=6.5, inline_spacing=2)
        angles, h0 = ds["angle"].values, mm(ds["h0"].values)
        have = np.isfinite(simulated)
        if np.count_nonzero(have) >= 4 and len(angles) > 1 and len(h0) > 1:
            ss = ax.contour(angles, h0, simulated, levels=LEVELS_CM_S, colors=SIMULATED, linewidths=1.0,
                            linestyles="dashed")
            ax.clabel(ss, fmt="%g", fontsize=6.5, inline_spacing=2, colors=SIMULATED)
        A, H = np.meshgrid(angles, h0)
        ax.plot(A[have], H[have], ".", color=SIMULATED, markersize=2.5, label="simulated points (steady wave)")
        if np.count_nonzero(have) <= ANNOTATE_UP_TO:  # too few points for contours to say much: print the values
            for a, h, v in zip(A[have], H[have], simulated[have]):
                ax.annotate(f"{v:.2f}", (a, h), xytext=(2, 2), textcoords="offset points", fontsize=6,
                            color=SIMULATED)
        ax.plot(zl, lower, color="black", ls=(0, (1, 1.5)), lw=1.3, label=r"$h_0^{min}$ (5.19)")
        ax.plot(zl, np.where(np.isfinite(upper), upper, np.nan), color=GREEN, lw=1.3, label=r"$h_0^{max}=h_{start}$ (5.18)")
        ax.plot([], [], color="black", lw=0.8, label=r"exact $|u_w|$ (cm/s)")
        ax.plot([], [], color=SIMULATED, lw=1.0, ls="dashed", label=r"simulated $|u_w|$ (cm/s)")
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        ax.set_xlabel(r"$\zeta$ (deg)")
        ax.set_ylabel(r"$h_0$ (mm)")
        kappa = float(ds.attrs.get("kappa", np.nan))
        dx_mm = float(ds.attrs.get("dx_m", np.nan)) * 1e3
        ax.set_title(f"κ = {kappa:g}, β* = {law.beta_star:g}, Δx = {dx_mm:.3g} mm", fontsize=8, loc="left")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False, borderaxespad=0.0)
        fig.subplots_adjust(left=0.11, right=0.62, bottom=0.14, top=0.91)
        return save(fig, out_dir, NAME, dpi=200)


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME)
