#!/usr/bin/env python3
"""The paper's five-way loop, measured: compares a gas run of a 2D pellet scene
with its gas-off control (the same scene without [gas] and [reaction]) and
prints, per pellet, the lift (rise of the centre by the end, against the
control's), the mean spin over the second half of the run with its standard
deviation, and for the bath the rotation of each half of the tank (the two
recirculation cells: opposite signs) and the light pellets' clustering at the
surface (mean nearest-neighbour distance against that of random places).

Usage: five_way.py GAS_OUT CONTROL_OUT [--neutral 1,2,3] [--light 4,5,6]
            [--baths LO:HI,LO:HI] [--surface LO:HI]

GAS_OUT and CONTROL_OUT are `pyro run --out` directories (pellets.csv and the
particles_*.vtu frames). Standard library only. Units: SI.
"""

import argparse
import base64
import csv
import glob
import math
import random
import re
import statistics
import struct
import sys


def read_pellets(path):
    """{pellet: [(t, x, y, omega), ...]} from pellets.csv."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            k = int(float(row["pellet"]))
            out.setdefault(k, []).append(
                (
                    float(row["time [s]"]),
                    float(row["x [m]"]),
                    float(row["y [m]"]),
                    float(row["omega [rad/s]"]),
                )
            )
    return out


def read_vtu(path):
    """The point arrays of a binary VTU frame (base64, UInt64 headers)."""
    text = open(path).read()
    out = {}
    pattern = (
        r'<DataArray type="(\w+)" Name="(\w+)"(?: NumberOfComponents="(\d+)")?'
        r' format="binary">\s*([A-Za-z0-9+/=]+)\s*</DataArray>'
    )
    for typ, name, comps, data in re.findall(pattern, text):
        raw = base64.b64decode(data)
        n = struct.unpack("<Q", raw[:8])[0]
        code = {"Float64": "d", "Float32": "f", "Int32": "i", "UInt8": "B",
                "Int64": "q", "UInt64": "Q"}[typ]
        vals = struct.unpack("<%d%s" % (n // struct.calcsize(code), code), raw[8:8 + n])
        c = int(comps or 1)
        out[name] = [vals[i * c:(i + 1) * c] for i in range(len(vals) // c)] if c > 1 else list(vals)
    return out


def half_rotation(frame, lo, hi):
    """Mean rotation rate of the fluid in the left and right halves of the
    bath lo < x < hi, rad/s: sum (r x v) / sum r^2 about each half's centroid
    (equal particle masses; the sign says which way the cell turns,
    counter-clockwise positive)."""
    pts, vel, kind = frame["Points"], frame["velocity"], frame["kind"]
    split = 0.5 * (lo + hi)
    rates = []
    for left in (True, False):
        idx = [i for i in range(len(kind))
               if kind[i] == 0 and lo < pts[i][0] < hi and (pts[i][0] < split) == left]
        if not idx:
            rates.append(float("nan"))
            continue
        cx = sum(pts[i][0] for i in idx) / len(idx)
        cy = sum(pts[i][1] for i in idx) / len(idx)
        num = sum((pts[i][0] - cx) * vel[i][1] - (pts[i][1] - cy) * vel[i][0] for i in idx)
        den = sum((pts[i][0] - cx) ** 2 + (pts[i][1] - cy) ** 2 for i in idx)
        rates.append(num / den)
    return rates


def nearest_mean(xs):
    if len(xs) < 2:
        return float("nan")
    return statistics.mean(min(abs(a - b) for b in xs if b is not a) for a in xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("gas")
    ap.add_argument("control")
    ap.add_argument("--neutral", default="1,2,3")
    ap.add_argument("--light", default="4,5,6")
    ap.add_argument("--baths", default="0:0.2,0.2175:0.4175",
                    help="x ranges of the baths whose two halves' rotation is measured, m")
    ap.add_argument("--surface", default="0.2275:0.4075",
                    help="x range the light pellets' centres can take at the surface, m")
    args = ap.parse_args()
    neutral = [int(k) for k in args.neutral.split(",") if k]
    light = [int(k) for k in args.light.split(",") if k]
    gas = read_pellets(args.gas + "/pellets.csv")
    ctl = read_pellets(args.control + "/pellets.csv")
    t_end = min(gas[neutral[0]][-1][0], ctl[neutral[0]][-1][0]) if neutral else 0.0

    def at(track, t):
        return min(track, key=lambda r: abs(r[0] - t))

    print("pellet  lift_gas [m]  lift_control [m]  mean_omega_gas [rad/s] (sd)  mean_omega_control (sd)")
    for k in sorted(gas):
        g, c = gas[k], ctl.get(k, [])
        lift_g = at(g, t_end)[2] - g[0][2]
        lift_c = at(c, t_end)[2] - c[0][2] if c else float("nan")
        half = [r[3] for r in g if t_end / 2 <= r[0] <= t_end]
        half_c = [r[3] for r in c if t_end / 2 <= r[0] <= t_end]
        sd = statistics.pstdev(half) if len(half) > 1 else float("nan")
        sd_c = statistics.pstdev(half_c) if len(half_c) > 1 else float("nan")
        print("%6d  %12.4f  %16.4f  %14.3f (%.3f)  %14.3f (%.3f)" % (
            k, lift_g, lift_c, statistics.mean(half), sd,
            statistics.mean(half_c) if half_c else float("nan"), sd_c))
    for label, out in (("gas", args.gas), ("control", args.control)):
        frames = sorted(glob.glob(out + "/particles_*.vtu"))
        late = [read_vtu(f) for f in frames[len(frames) // 2:]]
        for bath in args.baths.split(","):
            lo, hi = (float(v) for v in bath.split(":"))
            if not late:
                break
            rates = [half_rotation(f, lo, hi) for f in late]
            left = statistics.mean(r[0] for r in rates)
            right = statistics.mean(r[1] for r in rates)
            print("%s: bath %.4f-%.4f m, rotation over the second half (%d frames): left half "
                  "%.4f rad/s, right half %.4f rad/s (%s)" % (
                      label, lo, hi, len(late), left, right,
                      "counter-rotating" if left * right < 0 else "one sense"))
    if len(light) >= 2:
        xs = [at(gas[k], t_end)[1] for k in light]
        lo, hi = (float(v) for v in args.surface.split(":"))
        width = hi - lo
        got = nearest_mean(xs)
        rng = random.Random(12345)
        trials = [nearest_mean([lo + width * rng.random() for _ in xs]) for _ in range(20000)]
        mean_r = statistics.mean(trials)
        below = sum(1 for t in trials if t <= got) / len(trials)
        print("light pellets at t = %.2f s: mean nearest-neighbour distance %.4f m; random "
              "places over %.4f m: %.4f m (a fraction %.3f of random placements is as close)" % (
                  t_end, got, width, mean_r, below))


if __name__ == "__main__":
    sys.exit(main())
