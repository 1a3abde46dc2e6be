"""Figure 5(b) with figure 10: scans averaged in the moving frame ξ = x − u_w t, and the exact profile.

Drawn by ``retrogressive profiles --out``: the averaged thickness (dots, with ±2 standard errors
shaded), the static level h0 and the far field h∞ measured from it (grey lines), the failure point
at ξ = 0, and, given the material, angle and h0, the exact travelling-wave profile of §5 (blue).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._common import HALF_WIDTH, TRAJECTORY, mark, new_figure, paper_style, save_one

NAME = "fig05"


def draw_profile(profile, path: str | Path, *, exact=None, xi_range=(-5e-3, 25e-3), dpi: int = 200) -> Path:
    """Write the averaged profile (a :class:`~retrogressive.experiment.profiles.MovingFrameProfile`) to ``path``.

    ``exact`` is an optional :class:`~retrogressive.exact.WaveProfile` to overlay.
    """
    lo, hi = xi_range
    with paper_style():
        fig = new_figure(HALF_WIDTH + 1.2, 2.8)
        ax = fig.add_subplot(1, 1, 1)
        sel = (profile.xi >= lo) & (profile.xi <= hi)
        xi, h, se = profile.xi[sel] * 1e3, profile.h[sel] * 1e3, profile.h_stderr[sel] * 1e3
        ax.fill_between(xi, h - 2 * se, h + 2 * se, color="0.8", lw=0, label="±2 standard errors")
        ax.plot(xi, h, ".", ms=2.0, color="k",
                label=f"{profile.scans} scans averaged, $|u_w|$ = {profile.speed * 100:.2f} cm/s ({profile.speed_source})")
        for level in (profile.h0, profile.h_inf):
            ax.axhline(level * 1e3, color="0.5", lw=0.6, ls="--", zorder=0)
        if exact is not None:
            xs = np.linspace(lo, hi, 1200)
            hx = exact.thickness(np.minimum(xs, exact.xi_end))
            hx[xs > exact.xi_end] = exact.h_inf  # beyond the integration: the uniform far field (to 1e-4)
            ax.plot(xs * 1e3, hx * 1e3, color=TRAJECTORY, lw=1.2, label="exact travelling wave (§5)")
            mark(ax, 0.0, exact.solution.h0 * 1e3, "failure", size=5.0)
        ax.axvline(0.0, color="0.6", lw=0.5, ls=":", zorder=0)
        ax.set_xlim(lo * 1e3, hi * 1e3)
        ax.set_xlabel(r"$\xi = x - u_w t$ (mm)")
        ax.set_ylabel("$h$ (mm)")
        ax.legend(loc="center right", fontsize=6.5, framealpha=0.85)
        return save_one(fig, path, dpi=dpi)
