#!/usr/bin/env python3
"""How fast the submerged bubbles of a 2D run slip through the liquid, against
the terminal speed of a lone bubble of their size by the drag law: the mean of
-slip_y / U_T over the bubbles in a height band, after a time, from a run's
bubbles_members.csv (`pyro run --out`).

U_T is Tomiyama's (slightly contaminated) law with the 2D projected area of a
cylinder of unit depth, the law `bubbles-dem` applies in 2D: the buoyancy
pi d^2/4 rho g balances 1/2 rho C_D d U^2, so U_T^2 = pi d g / (2 C_D). A ratio
below 1 is the swarm's extra drag (and any bias of the buoyancy the bubbles
feel); its change between two runs of one scene is the change of the model.

Usage: plume_slip.py MEMBERS_CSV [--band LO HI] [--after T] [--density RHO]
           [--viscosity MU] [--surface-tension SIGMA] [--gravity G]

Defaults: the slag of scenes/paper_bubbles_2d.toml. Standard library only.
Units: SI.
"""

import argparse
import csv
import math
import statistics


def drag_coefficient(reynolds, eotvos):
    """Tomiyama et al. (1998), slightly contaminated."""
    re = max(reynolds, 1e-30)
    viscous = min(24.0 / re * (1.0 + 0.15 * re**0.687), 72.0 / re)
    return max(viscous, 8.0 / 3.0 * eotvos / (eotvos + 4.0))


def terminal_speed(d, rho, mu, sigma, g):
    """U_T of a 2D bubble of diameter d, by fixed-point iteration."""
    u = 0.1
    for _ in range(200):
        cd = drag_coefficient(rho * u * d / mu, rho * g * d * d / sigma)
        u = 0.5 * u + 0.5 * math.sqrt(math.pi * d * g / (2.0 * cd))
    return u


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("members")
    ap.add_argument("--band", nargs=2, type=float, default=[0.0, math.inf], metavar=("LO", "HI"))
    ap.add_argument("--after", type=float, default=0.0, help="s")
    ap.add_argument("--min-age", type=float, default=0.1, help="s: skip newborn bubbles")
    ap.add_argument("--density", type=float, default=2800.0)
    ap.add_argument("--viscosity", type=float, default=0.3)
    ap.add_argument("--surface-tension", type=float, default=0.45)
    ap.add_argument("--gravity", type=float, default=9.81)
    a = ap.parse_args()
    with open(a.members, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    col = {name.split(" [")[0].split(" (")[0]: i for i, name in enumerate(head)}
    for need in ("time", "y", "vy", "slip_y", "diameter", "state", "age"):
        if need not in col:
            raise SystemExit(f"{a.members}: no column '{need}' (is it a 2D bubbles_members.csv?)")
    if "z" in col:
        raise SystemExit(f"{a.members}: a 3D run (the 2D drag law and the height y apply to 2D only)")
    ratio, rise = [], []
    for r in rows[1:]:
        if not r:
            continue
        x = [float(v) for v in r]
        if x[col["time"]] < a.after or x[col["state"]] != 0 or x[col["age"]] < a.min_age:
            continue
        if not a.band[0] <= x[col["y"]] <= a.band[1]:
            continue
        ut = terminal_speed(x[col["diameter"]], a.density, a.viscosity, a.surface_tension, a.gravity)
        ratio.append(-x[col["slip_y"]] / ut)
        rise.append(x[col["vy"]])
    if len(ratio) < 2:
        raise SystemExit("fewer than two bubble samples in the band")
    m, sd = statistics.fmean(ratio), statistics.stdev(ratio)
    print(
        f"{len(ratio)} samples in y {a.band[0]}-{a.band[1]} m after {a.after} s: "
        f"slip / U_T = {m:.4f} (sd {sd:.3f}, s.e. {sd / math.sqrt(len(ratio)):.4f} if independent); "
        f"mean rise {statistics.fmean(rise):.4f} m/s"
    )


if __name__ == "__main__":
    main()
