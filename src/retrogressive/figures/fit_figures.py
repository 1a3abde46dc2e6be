"""The figures of ``retrogressive fit --plot``: one per kind of data, in the style of figs 6, 11 and 12."""

from __future__ import annotations

from pathlib import Path


def draw_fit_figures(result, out_dir: Path, *, quick: bool = False) -> list[Path]:
    """fit_stop_start (fig. 6 style), fit_failure (fig. 11 style), fit_wave (fig. 12 style), for the kinds present."""
    from . import fig06, fig11, fig12

    data, law = result.data, result.law
    files: list[Path] = []
    if data.count("stop") or data.count("start"):
        files += fig06.make(out_dir, quick=quick, law=law, data=data, name="fit_stop_start")
    if data.count("failure"):
        files += fig11.make(out_dir, quick=quick, law=law, data=data, name="fit_failure")
    if data.count("wave"):
        files += fig12.make(out_dir, quick=quick, law=law, data=data, name="fit_wave")
    return files
