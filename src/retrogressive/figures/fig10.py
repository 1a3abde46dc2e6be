"""Figure 10: exact travelling-wave profiles h(ξ) and ū(ξ) at ζ = 26.5° for five static layers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..exact.profile import wave_profile
from ..friction import glass_ballotini_2019
from ._common import (
    HALF_WIDTH, TRAJECTORY, is_paper_law, paper_like_angle, paper_like_layers, cm_s, main, mark, marker_legend_handles, mm, new_figure, panel_label, paper_style, rad,
    resolution, save,
)
from .fig09 import ANGLE_DEG, LAYER_ANGLES_DEG

NAME = "fig10"
TITLE = "Figure 10 — travelling-wave thickness and velocity profiles, ζ = 26.5°"
XI_RANGE_MM = (-5.0, 40.0)
CAPTION = (
    "Exact retrogressive travelling waves for ζ = 26.5°: (a) the thickness h and (b) the depth-averaged downslope "
    "velocity ū (5.4) against the travelling-wave coordinate ξ = x − u_w t, for static layers h0 = h_stop(22.55°), "
    "h_stop(23°), h_stop(23.5°), h_stop(24°) and h_stop(25.068°) (thicker layers are h_stop at lower angles; "
    "h_stop(25.068°) = h0_min(26.5°)). The profiles are aligned so that the failure point, where static material "
    "is mobilised, lies at ξ = 0 (grey circles); white circles: critical point h = h_c; black circles: transition "
    "to dynamic friction at Fr = β*; crossed circles: the steady uniform flow far downstream (h∞, ū∞), drawn at the "
    "right edge because it is reached only as ξ → ∞. There is no motion for ξ < 0."
)


def make(out_dir: Path, *, data_dir: Path | None = None, quick: bool = False, force: bool = False,
         law=None) -> list[Path]:
    """Draw figure 10 into ``out_dir`` (PNG and PDF); it needs no simulation (``law``: as for fig. 9)."""
    paper = is_paper_law(law)
    law = glass_ballotini_2019() if law is None else law
    zeta = float(rad(ANGLE_DEG)) if paper else paper_like_angle(law, ANGLE_DEG)
    layers = ([float(law.h_stop(rad(a))) for a in LAYER_ANGLES_DEG] if paper
              else paper_like_layers(law, zeta, LAYER_ANGLES_DEG, ANGLE_DEG))
    res = resolution(quick)
    lo, hi = XI_RANGE_MM
    profiles = [wave_profile(law, zeta, h0, static_length=-lo * 1e-3,
                             far_field_rtol=1e-4, n_points=800 if quick else 3000) for h0 in layers]
    with paper_style():
        fig = new_figure(HALF_WIDTH + 0.4, 4.6)
        axes = fig.subplots(2, 1, sharex=True, gridspec_kw=dict(hspace=0.08))
        for p in profiles:
            sol = p.solution
            xi, h, u = mm(p.xi), mm(p.h), cm_s(p.u)
            if xi[-1] < hi:  # beyond the end of the integration the flow is the uniform far field (to 1e-4)
                xi, h, u = np.append(xi, hi), np.append(h, mm(sol.h_inf)), np.append(u, cm_s(sol.u_inf))
            keep = xi <= hi
            for ax, y in ((axes[0], h), (axes[1], u)):
                ax.plot(xi[keep], y[keep], color=TRAJECTORY, lw=1.1)
            xi_beta = p.xi_beta_star if np.isfinite(p.xi_beta_star) else p.xi_end
            points = (("failure", 0.0, sol.h0, 0.0), ("critical", p.xi_critical, sol.h_c, sol.u_c),
                      ("transition", xi_beta, p.h_beta_star, _u_at(sol, p.h_beta_star)),
                      ("far_field", hi * 1e-3, sol.h_inf, sol.u_inf))
            for kind, x_m, h_m, u_ms in points:
                mark(axes[0], mm(x_m), mm(h_m), kind, size=5.0)
                mark(axes[1], mm(x_m), cm_s(u_ms), kind, size=5.0)
        axes[0].set_ylabel(r"$h$ (mm)")
        axes[1].set_ylabel(r"$\bar u$ (cm s$^{-1}$)")
        axes[1].set_xlabel(r"$\xi$ (mm)")
        if paper:
            axes[0].set_ylim(0.0, 2.75)
            axes[1].set_ylim(0.0, 7.5)
        else:
            axes[0].set_ylim(0.0, 1.15 * mm(max(p.solution.h0 for p in profiles)))
            axes[1].set_ylim(0.0, 1.15 * cm_s(max(p.solution.u_inf for p in profiles)))
            axes[0].set_title(rf"{law.name}, $\zeta={float(np.degrees(zeta)):.2f}^\circ$", fontsize=9, loc="left")
        axes[1].set_xlim(lo, hi)
        for ax, label in zip(axes, ("(a)", "(b)")):
            ax.axvline(0.0, color="0.6", lw=0.5, ls=":", zorder=0)
            panel_label(ax, label)
        fig.legend(handles=marker_legend_handles(5.0), loc="upper center", ncols=2, fontsize=7.5,
                   handletextpad=0.3, columnspacing=1.0, bbox_to_anchor=(0.5, 0.0))
        return save(fig, out_dir, NAME, dpi=res.png_dpi)


def _u_at(sol, h: float) -> float:
    """ū(h) = u_w(1 − h0/h) (5.4)."""
    return sol.u_w * (1.0 - sol.h0 / h)


if __name__ == "__main__":  # pragma: no cover
    main(make, NAME)
