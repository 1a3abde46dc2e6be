"""Fig. 11 by simulation: the simulated outcome of every sweep point over the exact existence domain.

The shaded domain h0 ∈ [h0_min(ζ), h_start(ζ)) (5.18)-(5.19), h0_min (solid black), h0_min with
β* = β (dotted, Pouliquen & Forterre 2002), h_start (green) and h_stop (red) are exact; each marker
is one simulated run, drawn by its simulated outcome.  A red ring marks a point whose simulated
class — a steady wave, spontaneous failure, or no wave — differs from the exact prediction; the
five outcomes (static/downslope/unsteady below h0_min) are told apart by the markers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._common import GREEN, HALF_WIDTH, RED, mm, new_figure, paper_style, rad, save, shade_existence_domain
from ...sweep.compare import paper_classes
from ._sweep import angle_limits, h0_limits_mm, inside, load_sweep, main

NAME = "sweep_phase"
TITLE = "Figure 11 by simulation — simulated outcomes over the exact existence domain"

STYLES = {
    "retrogressive": dict(marker="o", markerfacecolor="black", markeredgecolor="black", label="retrogressive"),
    "unsteady": dict(marker="o", markerfacecolor="white", markeredgecolor="black", label="unsteady (climbs, then stops or no steady speed)"),
    "downslope": dict(marker="x", markerfacecolor="none", markeredgecolor="black", label="downslope only"),
    "static": dict(marker="+", markerfacecolor="none", markeredgecolor="0.45", label="static"),
    "spontaneous": dict(marker="^", markerfacecolor="#9ecae1", markeredgecolor="black", label="spontaneous"),
    "failed": dict(marker="X", markerfacecolor=RED, markeredgecolor=RED, label="run failed"),
}


def make(out_dir: Path, *, sweep, **_ignored) -> list[Path]:
    """Draw the figure from the sweep netCDF file ``sweep`` into ``out_dir`` (PNG and PDF)."""
    ds, law, sim, pred = load_sweep(sweep)
    x_lo, x_hi = angle_limits(ds)
    y_lo, y_hi = h0_limits_mm(ds)
    zs = inside(law, np.linspace(x_lo, x_hi, 1200))
    z_stop = zs[zs < np.degrees(law.zeta2)]
    angles, h0 = ds["angle"].values, mm(ds["h0"].values)
    A, H = np.meshgrid(angles, h0, indexing="ij")
    with paper_style():
        fig = new_figure(HALF_WIDTH + 1.9, 3.3)
        ax = fig.add_subplot()
        lower, upper, pf_lower = shade_existence_domain(ax, law, zs, y_hi, label="waves exist (exact)")
        ax.plot(z_stop, mm(law.h_stop(rad(z_stop))), color=RED, lw=1.1, label=r"$h_{stop}$")
        ax.plot(zs, np.where(np.isfinite(upper), upper, np.nan), color=GREEN, lw=1.3, label=r"$h_{start}=h_0^{max}$ (5.18)")
        ax.plot(zs, lower, color="black", lw=1.3, label=r"$h_0^{min}$ (5.19)")
        ax.plot(zs, pf_lower, color="black", ls=(0, (1, 1.6)), lw=1.2, label=r"$h_0^{min}$ with $\beta_*=\beta$")
        for outcome, style in STYLES.items():
            sel = sim == outcome
            if sel.any():
                ax.plot(A[sel], H[sel], linestyle="none", markersize=4.5, markeredgewidth=0.9, zorder=4, **style)
        wrong = paper_classes(sim) != paper_classes(pred)
        if wrong.any():
            ax.plot(A[wrong], H[wrong], linestyle="none", marker="o", markersize=9, markerfacecolor="none",
                    markeredgecolor=RED, markeredgewidth=1.0, zorder=5, label="wave / spontaneous / no wave\n"
                                                                                  "differs from (5.18)-(5.19)")
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        ax.set_xlabel(r"$\zeta$ (deg)")
        ax.set_ylabel(r"$h_0$ (mm)")
        match = float(np.mean(sim == pred))
        match3 = float(np.mean(~wrong))
        dx_mm = float(ds.attrs.get("dx_m", np.nan)) * 1e3
        source = str(ds.attrs.get("outcome_source", ""))
        note = "provisional classifier" if source == "provisional" else "classified by the run summary"
        ax.set_title(f"{sim.size} runs, Δx = {dx_mm:.3g} mm: {match3:.1%} as (5.18)-(5.19) predict,\n"
                     f"{match:.1%} of the five outcomes ({note})", fontsize=7.5, loc="left")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False, borderaxespad=0.0)
        fig.subplots_adjust(left=0.11, right=0.62, bottom=0.14, top=0.88)
        return save(fig, out_dir, NAME, dpi=200)


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME)
