"""Figure 11: the existence domain of retrogressive waves in the (ζ, h0) plane, (5.18)–(5.19).

Optional measured points: a CSV with the header ``angle_deg,h0_mm,observed`` (``observed`` 1 where a
retrogressive failure was seen, 0 where it was not), given as ``make(..., points=PATH)`` or in the
environment variable ``RETROGRESSIVE_FIG11_POINTS``; observed cases are drawn as black circles and
the others as crosses, as in the paper.  The paper's measurements are not in our copy of the text.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.ticker import MultipleLocator

from ..friction import glass_ballotini_2019
from ._common import (
    GREEN, HALF_WIDTH, RED, deg, load_points, main, mm, new_figure, paper_style, rad, resolution, save,
    shade_existence_domain,
)

NAME = "fig11"
TITLE = "Figure 11 — existence domain of retrogressive waves in the (ζ, h0) plane"
POINTS_ENV = "RETROGRESSIVE_FIG11_POINTS"
CAPTION = (
    "Predicted domain of existence of retrogressive waves, h0 ∈ [h0_min(ζ), h_start(ζ)) (shaded blue). The lower "
    "boundary h0_min = β*/((1 − β*)β) h_stop (5.19) is the solid black curve; the dotted black curve is the same "
    "bound with β* = β, Pouliquen & Forterre's (2002) original transition. Red: h_stop(ζ); green: h_start(ζ) = h0_max "
    "(5.18), infinite for ζ ≤ ζ3. Vertical dashed lines: ζ1, ζ2 and ζ3; the domain closes at ζ4, where h_start = 0. "
    "The paper's experimental phase diagram (black circles where retrogressive failures were observed, crosses where "
    "they were not) is not in our copy of the text; measured points can be overlaid from a CSV "
    "(angle_deg,h0_mm,observed) named by RETROGRESSIVE_FIG11_POINTS."
)


def make(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
         points: str | os.PathLike | None = None, law=None, data=None, name: str = NAME) -> list[Path]:
    """Draw figure 11 into ``out_dir`` (PNG and PDF); it needs no simulation.

    ``law`` (default the glass-ballotini preset) gives the domain; ``data`` (a
    :class:`~retrogressive.fitting_data.MaterialData`) adds its failure points.
    """
    law = glass_ballotini_2019() if law is None else law
    measured = load_points(points if points is not None else os.environ.get(POINTS_ENV),
                           ("angle_deg", "h0_mm", "observed"), what="figure 11 points")
    if data is not None and data.count("failure"):
        sel = data.kind == "failure"
        measured = {"angle_deg": deg(data.zeta[sel]), "h0_mm": mm(data.h[sel]), "observed": data.observed[sel]}
    res = resolution(quick)
    z1, z2, z3, z4 = (float(deg(a)) for a in (law.zeta1, law.zeta2, law.zeta3, law.zeta4))
    x_lo, x_hi, y_hi = 20.0, 38.0, 3.0
    if law.name != "glass_ballotini_2019":
        x_lo, x_hi = float(np.floor(z1 - 1.0)), float(np.ceil(z4 + 1.0))
        y_hi = max(3.0, float(mm(law.h_start(min(law.zeta4, law.zeta3 + 0.2 * (law.zeta2 - law.zeta3))))))
    if measured is not None and len(measured["h0_mm"]):
        y_hi = max(y_hi, 1.15 * float(np.max(measured["h0_mm"])))
    zs = np.linspace(z1 + 1e-4, z4 - 1e-4, 2000)
    with paper_style():
        fig = new_figure(HALF_WIDTH + 0.4, 2.9)
        ax = fig.add_subplot()
        lower, _, pf_lower = shade_existence_domain(ax, law, zs, y_hi, label="waves exist")
        zstop = np.linspace(z1 + 1e-4, z2, 1000)
        ax.plot(zstop, mm(law.h_stop(rad(zstop))), color=RED, label=r"$h_{stop}$")
        zstart = np.linspace(z3 + 1e-4, z4, 1000)
        ax.plot(zstart, mm(law.h_start(rad(zstart))), color=GREEN, label=r"$h_{start}=h_0^{max}$")
        ax.plot(zs, lower, color="black", label=r"$h_0^{min}$")
        ax.plot(zs, pf_lower, color="black", ls=(0, (1, 1.6)), lw=1.2, label=r"$h_0^{min}$ ($\beta_*=\beta$)")
        for value, label in ((z1, r"$\zeta_1$"), (z3, r"$\zeta_3$"), (z2, r"$\zeta_2$")):
            ax.axvline(value, color="black", ls=(0, (4, 3)), lw=0.8, zorder=1)
            ax.text(value + 0.15, y_hi * 0.975, label, ha="left", va="top", fontsize=9)
        ax.text(z4, 0.06, r"$\zeta_4$", ha="center", va="bottom", fontsize=9)
        if measured is not None:
            observed = measured["observed"].astype(float) > 0.5
            ax.plot(measured["angle_deg"][observed], measured["h0_mm"][observed], "o", color="black",
                    markersize=3.5, label="failure observed", zorder=4)
            ax.plot(measured["angle_deg"][~observed], measured["h0_mm"][~observed], "x", color="black",
                    markersize=4, label="not observed", zorder=4)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(0.0, y_hi)
        if law.name != "glass_ballotini_2019":
            ax.set_title(law.name, fontsize=9, loc="left")
        ax.xaxis.set_major_locator(MultipleLocator(2))
        ax.xaxis.set_minor_locator(MultipleLocator(0.5))
        ax.set_xlabel(r"$\zeta$ (deg)")
        ax.set_ylabel(r"$h_0$ (mm)")
        ax.legend(loc="upper right", fontsize=7.5, bbox_to_anchor=(1.0, 0.9), frameon=True, facecolor="white",
                  edgecolor="none", framealpha=1.0)
        return save(fig, out_dir, name, dpi=res.png_dpi)


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME)
