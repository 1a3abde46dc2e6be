"""A first map of where the flow downstream of a retrogressive failure breaks into erosion–deposition waves.

For ζ in --angles and h0 = r · h0_min(ζ) for r in --ratios, a layer filling 0 < x < layer_end of a
chute (closed top, outflow at the bottom) fails from its downslope end (as fig. 7).  At t_end,
over the 55 mm of mobilised flow behind the failure front (first moving cell from the top),
from 5 mm to 60 mm downslope of it, the script reports the fraction of cells at rest with material (deposits
between moving waves), the number of moving patches, and the relative variation (max − min)/mean
of h.  "Waves" = at least two separate moving patches separated by deposits.

    python studies/erosion_deposition_map.py [--angles 25,27.5,30] [--ratios 1.02,1.1,1.3] [--viscous]
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import numpy as np

from retrogressive.cases import FailureCase, run_case
from retrogressive.exact.bounds import h0_min


def classify(x, h, u, eps=1e-9):
    moving = u > 0
    if not moving.any():
        return None
    top = x[np.argmax(moving)]
    region = (x > top + 5e-3) & (x < top + 60e-3) & (h > eps)  # behind the failure front, clear of the flow's own tail
    if region.sum() < 10:
        return None
    m = moving[region]
    patches = int(np.sum(m[1:] & ~m[:-1]) + (1 if m[0] else 0))
    rest = float(np.mean(~m))
    hh = h[region]
    return {"front_m": top, "rest_fraction": rest, "moving_patches": patches,
            "variation": float((hh.max() - hh.min()) / hh.mean())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--angles", default="25,27.5,30")
    ap.add_argument("--ratios", default="1.02,1.1,1.3")
    ap.add_argument("--length-m", type=float, default=0.2)
    ap.add_argument("--dx-mm", type=float, default=0.1)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--viscous", action="store_true")
    args = ap.parse_args()
    base = FailureCase()
    print(f"viscous = {args.viscous}, chute {args.length_m} m (layer to {0.9 * args.length_m:.2f} m), "
          f"dx = {args.dx_mm} mm, t = {args.t_end} s")
    print("| angle (deg) | h0/h0_min | h0 (mm) | failure front (mm) | rest fraction | moving patches | (max-min)/mean h | waves |")
    print("|---|---|---|---|---|---|---|---|")
    for deg in (float(a) for a in args.angles.split(",")):
        zeta = math.radians(deg)
        hmin = float(h0_min(base.friction, zeta))
        for ratio in (float(r) for r in args.ratios.split(",")):
            h0 = ratio * hmin
            case = replace(base, zeta=zeta, h0=h0, length=args.length_m, layer_end=0.9 * args.length_m,
                           cells=int(round(args.length_m / (args.dx_mm * 1e-3))), t_end=args.t_end,
                           output_interval=args.t_end, diagnostic_interval=0.01,
                           options=replace(base.options, viscous=args.viscous))
            res = run_case(case).result
            c = classify(case.grid.centres, res.h, res.u)
            if c is None:
                print(f"| {deg} | {ratio} | {h0 * 1e3:.3f} | - | - | - | - | nothing moving at t_end (arrested) |", flush=True)
                continue
            waves = c["moving_patches"] >= 2 and c["rest_fraction"] > 0.02
            print(f"| {deg} | {ratio} | {h0 * 1e3:.3f} | {c['front_m'] * 1e3:.1f} | {c['rest_fraction']:.3f} | "
                  f"{c['moving_patches']} | {c['variation']:.3f} | {'yes' if waves else 'no'} |", flush=True)


if __name__ == "__main__":
    main()
