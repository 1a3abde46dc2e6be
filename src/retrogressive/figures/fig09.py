"""Figure 9: the net acceleration S(Fr, h) at ζ = 26.5° and the travelling-wave trajectories (5.6)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..exact.travelling_wave import solve_wave
from ..friction import glass_ballotini_2019
from ._common import (
    BLUE_SHADE, GREEN, is_paper_law, paper_like_angle, paper_like_layers, HALF_WIDTH, ORANGE, RED, TRAJECTORY, main, mark, marker_legend_handles, mm, new_figure,
    paper_style, rad, resolution, save,
)

NAME = "fig09"
TITLE = "Figure 9 — the S = 0 contour and wave trajectories in the (Fr, h) plane, ζ = 26.5°"
ANGLE_DEG = 26.5
LAYER_ANGLES_DEG = (22.55, 23.0, 23.5, 24.0, 25.068)
"""The layers h0 = h_stop(angle) of fig. 10, drawn here as trajectories too."""
CAPTION = (
    "Contour S = 0 (thick black line) of the net acceleration S = tan ζ − μ(h, Fr) (3.5) in the (Fr, h) plane "
    "for ζ = 26.5°. In the blue region a layer of constant depth accelerates (S > 0), in the white region it "
    "decelerates (S < 0). Green: h_start, orange: h*, red: h_stop; the vertical dashed line is Fr = β*, where "
    "the friction switches from the intermediate (3.7) to the dynamic (3.6) regime. Blue lines: the exact "
    "travelling waves (5.6) for h0 = h_stop(22.55°), h_stop(23°), h_stop(23.5°), h_stop(24°) and h_stop(25.068°) "
    "(top to bottom), from the static layer (grey circles, Fr = 0, h = h0) through the critical point (white "
    "circles) and the transition to dynamic friction (black circles) to the steady uniform flow far downstream "
    "(crossed circles, (Fr∞, h∞))."
)


def trajectories(law, zeta: float, layers_m) -> list[dict]:
    """For each layer h0 (m): the curve (Fr(h), h) of (5.6) from h∞ to h0 and its four marked points."""
    out = []
    g_cos = law.g * math.cos(zeta)
    for h0 in layers_m:
        sol = solve_wave(law, zeta, float(h0))
        h = np.geomspace(sol.h_inf, sol.h0, 600)
        fr = sol.wave_speed / np.sqrt(g_cos * h) * (sol.h0 / h - 1.0)           # (5.6)
        # Thickness at Fr = beta* on the trajectory (Fr decreases strictly with h)
        h_beta = float(np.interp(law.beta_star, fr[::-1], h[::-1]))
        out.append(dict(solution=sol, h=h, Fr=np.maximum(fr, 0.0), h_beta=h_beta))
    return out


def make(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
         law=None) -> list[Path]:
    """Draw figure 9 into ``out_dir`` (PNG and PDF); it needs no simulation.

    For another ``law`` the angle and the layers sit at the same relative places in (ζ3, ζ2) and
    [h0_min, h_start) as the paper's (:func:`._common.paper_like_angle`, :func:`._common.paper_like_layers`).
    """
    paper = is_paper_law(law)
    law = glass_ballotini_2019() if law is None else law
    zeta = float(rad(ANGLE_DEG)) if paper else paper_like_angle(law, ANGLE_DEG)
    layers = ([float(law.h_stop(rad(a))) for a in LAYER_ANGLES_DEG] if paper
              else paper_like_layers(law, zeta, LAYER_ANGLES_DEG, ANGLE_DEG))
    res = resolution(quick)
    n = 300 if quick else 900
    fr_max, h_max = 0.7, 2.6e-3
    if not paper:
        h_max = 1.35 * float(law.h_start(zeta))
    fr = np.linspace(0.0, fr_max, n)
    h = np.linspace(h_max / n, h_max, n)
    FR, H = np.meshgrid(fr, h)
    S = law.net_acceleration(H, FR, zeta)
    h_start, h_star, h_stop = (float(f(zeta)) for f in (law.h_start, law.h_star, law.h_stop))
    curves = trajectories(law, zeta, layers)
    if not paper:
        fr_max = max(0.3, 1.25 * max(c["solution"].Fr_inf for c in curves))

    with paper_style():
        fig = new_figure(HALF_WIDTH + 0.4, 3.3)
        ax = fig.add_subplot()
        ax.contourf(FR, mm(H), S, levels=[0.0, np.inf], colors=[BLUE_SHADE], zorder=0)
        ax.contour(FR, mm(H), S, levels=[0.0], colors="black", linewidths=2.0, zorder=2)
        for value, colour, label in ((h_start, GREEN, r"$h_{start}$"), (h_star, ORANGE, r"$h_*$"),
                                     (h_stop, RED, r"$h_{stop}$")):
            ax.axhline(mm(value), color=colour, lw=1.2, zorder=1)
            above = colour != RED
            ax.text(fr_max * 0.985, mm(value) + (0.03 if above else -0.03), label, color=colour, ha="right",
                    va="bottom" if above else "top", fontsize=9)
        ax.axvline(law.beta_star, color="black", ls=(0, (4, 3)), lw=0.9, zorder=1)
        ax.text(law.beta_star + 0.008, mm(h_max) * 0.985, r"$Fr=\beta_*$", ha="left", va="top", fontsize=9)
        for c in curves:
            sol = c["solution"]
            ax.plot(c["Fr"], mm(c["h"]), color=TRAJECTORY, lw=1.1, zorder=3)
            mark(ax, 0.0, mm(sol.h0), "failure")
            mark(ax, law.beta_star, mm(c["h_beta"]), "transition")
            mark(ax, sol.Fr_c, mm(sol.h_c), "critical", zorder=6)
            mark(ax, sol.Fr_inf, mm(sol.h_inf), "far_field")
        ax.text(0.04, 0.9 * mm(h_max), r"$S>0$", fontsize=10)
        ax.text(0.7 * fr_max, 0.06 * mm(h_max), r"$S<0$", fontsize=10)
        ax.set_xlim(0.0, fr_max)
        ax.set_ylim(0.0, mm(h_max))
        ax.set_xlabel(r"$Fr$")
        ax.set_ylabel(r"$h$ (mm)")
        if not paper:
            ax.set_title(rf"{law.name}, $\zeta={math.degrees(zeta):.2f}^\circ$", fontsize=9, loc="left")
        fig.legend(handles=marker_legend_handles(5.0), loc="upper center", ncols=2, fontsize=7.5,
                   handletextpad=0.3, columnspacing=1.0, bbox_to_anchor=(0.5, 0.0))
        return save(fig, out_dir, NAME, dpi=res.png_dpi)


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME)
