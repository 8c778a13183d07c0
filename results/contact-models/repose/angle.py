"""The angle of repose of each run's final heap, by one method for every code: from
DIR/CASE/final.csv (export.py's; DIR argv[1], default outputs; the cases argv[2:], default
silodem liggghts silodem-control).

The heap stands on the floor z = 0 about the cylinder's axis x = y = 0. Its surface is the
highest sphere top (z + r) in each ring of width one diameter d about the axis; its foot
R_h is the outer edge of the last ring, from the axis outwards, whose surface is at least
1.5 d high (beyond it the floor carries one layer or less). A straight line fitted by least
squares to the surface of the rings outside the peak (the ring of the highest surface) whose
surface lies between 0.2 and 0.8 of the peak's (the window leaves out the heap's flat top
and its foot) gives the angle, atan of minus its slope, and its standard error from the
fit's residuals. The same fit in each of 8 sectors of 45 degrees (each with its own peak) gives the heap's scatter
about the axis: the sectors' mean and the standard error of that mean. The angle of
DIR/CASE/earlier.csv (the heap 1 s before the end) shows that it no longer changes. Prints
a Markdown table and whether the first two cases are within 1.5 degrees (variants.py
repeats the first two with other windows and ring widths)."""

import csv
import math
import sys

D = 0.0058
SECTORS = 8
LO, HI, FOOT = 0.2, 0.8, 1.5


def fit(points):
    """(slope, its standard error) of the least-squares line through (x, y) points."""
    n = len(points)
    mx = sum(x for x, _ in points) / n
    my = sum(y for _, y in points) / n
    sxx = sum((x - mx) ** 2 for x, _ in points)
    s = sum((x - mx) * (y - my) for x, y in points) / sxx
    res = sum((y - my - s * (x - mx)) ** 2 for x, y in points)
    return s, math.sqrt(res / (n - 2) / sxx)


def surface(spheres):
    """{ring index: highest top} of (rho, top) pairs, rings of width D from the axis."""
    top = {}
    for rho, t in spheres:
        k = int(rho / D)
        top[k] = max(top.get(k, 0.0), t)
    return top


def angle(spheres):
    """(angle (deg), standard error (deg), R_h (m), peak (m), rings fitted)."""
    top = surface(spheres)
    k = 0
    while top.get(k, 0.0) >= FOOT * D:
        k += 1
    foot = k * D
    peak = max(top.values())
    at = max(top, key=top.get)
    points = [((j + 0.5) * D, h) for j, h in top.items() if j > at and LO * peak <= h <= HI * peak]
    s, se = fit(points)
    return math.degrees(math.atan(-s)), math.degrees(se / (1 + s * s)), foot, peak, len(points)


def measure(path):
    rows = list(csv.DictReader(open(path)))
    spheres, speeds = [], []
    for r in rows:
        x, y, z, rad = (float(r[k]) for k in ("x", "y", "z", "radius"))
        spheres.append((math.atan2(y, x), math.hypot(x, y), z + rad))
        speeds.append(math.sqrt(sum(float(r[k]) ** 2 for k in ("vx", "vy", "vz"))))
    whole = angle([(rho, t) for _, rho, t in spheres])
    per = []
    for s in range(SECTORS):
        lo, hi = -math.pi + 2 * math.pi * s / SECTORS, -math.pi + 2 * math.pi * (s + 1) / SECTORS
        per.append(angle([(rho, t) for phi, rho, t in spheres if lo <= phi < hi])[0])
    mean = sum(per) / SECTORS
    sd = math.sqrt(sum((a - mean) ** 2 for a in per) / (SECTORS - 1))
    far = max(rho for _, rho, _ in spheres)
    return whole, (mean, sd / math.sqrt(SECTORS), min(per), max(per)), len(rows), far, max(speeds)


def earlier(path):
    """The whole heap's angle (deg) in the dump 1 s before the end."""
    rows = list(csv.DictReader(open(path)))
    return angle([(math.hypot(float(r["x"]), float(r["y"])), float(r["z"]) + float(r["radius"]))
                  for r in rows])[0]


if __name__ == "__main__":
    DIR = sys.argv[1] if len(sys.argv) > 1 else "outputs"
    CASES = sys.argv[2:] or ["silodem", "liggghts", "silodem-control"]
    print("| case | spheres | farthest from the axis (m) | largest speed (m/s) | peak (m) | R_h (m) "
          "| rings fitted | angle (deg) | fit standard error (deg) | 8 sectors: mean ± standard error (min, max) (deg) "
          "| angle 1 s earlier (deg) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    found = {}
    for case in CASES:
        (a, se, foot, peak, n), (m, mse, lo, hi), count, far, vmax = measure(f"{DIR}/{case}/final.csv")
        found[case] = (a, se, m, mse)
        print(f"| {case} | {count} | {far:.3f} | {vmax:.2e} | {peak:.4f} | {foot:.4f} | {n} | {a:.2f} | {se:.2f} "
              f"| {m:.2f} ± {mse:.2f} ({lo:.2f}, {hi:.2f}) | {earlier(f'{DIR}/{case}/earlier.csv'):.2f} |")
    if len(CASES) >= 2:
        (a, se, m, mse), (b, sb, mb, msb) = found[CASES[0]], found[CASES[1]]
        print(f"\n{CASES[0]} − {CASES[1]}: {a - b:+.2f} deg (fit standard errors combined "
              f"{math.hypot(se, sb):.2f} deg); sectors' means {m - mb:+.2f} deg (combined "
              f"{math.hypot(mse, msb):.2f} deg): "
              + ("within 1.5 deg" if abs(a - b) <= 1.5 else "NOT within 1.5 deg"))
