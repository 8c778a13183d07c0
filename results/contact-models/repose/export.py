"""The kept outputs of one run, from its particle dumps (silodem's particles_NNNNNN.csv or
LIGGGHTS' `dump custom` files with id radius x y z vx vy vz, either format): OUT/final.csv,
the last dump as id,radius,x,y,z,vx,vy,vz (positions to 0.1 um, velocities to 1 um/s),
OUT/earlier.csv, the same of the dump 1 s before it, and OUT/ke.csv, the mean kinetic energy of translation per sphere and the largest speed at
each dump. Usage: export.py OUT INTERVAL DUMP... (INTERVAL: the simulated time between the
dumps, s; the dumps in the order they were written, the first at t = 0)."""

import math
import os
import sys

DENSITY = 2655.0


def read(path):
    """[(id, radius, x, y, z, vx, vy, vz)] of a dump of either code."""
    with open(path) as f:
        lines = f.read().splitlines()
    if lines[0].startswith("ITEM:"):
        at = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
        cols = lines[at].split()[2:]
        rows = [dict(zip(cols, l.split())) for l in lines[at + 1:] if l.strip()]
    else:
        cols = lines[0].split(",")
        rows = [dict(zip(cols, l.split(","))) for l in lines[1:] if l.strip()]
    keys = ("radius", "x", "y", "z", "vx", "vy", "vz")
    return sorted((int(r["id"]),) + tuple(float(r[k]) for k in keys) for r in rows)


out, interval, dumps = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
os.makedirs(out, exist_ok=True)
with open(f"{out}/ke.csv", "w") as f:
    f.write("time_s,spheres,mean_kinetic_energy_j,max_speed_m_per_s\n")
    for k, path in enumerate(dumps):
        p = read(path)
        speeds = [math.sqrt(vx * vx + vy * vy + vz * vz) for *_, vx, vy, vz in p]
        ke = [0.5 * DENSITY * 4 / 3 * math.pi * r**3 * s * s for (_, r, *_), s in zip(p, speeds)]
        f.write(f"{k * interval:.4f},{len(p)},{sum(ke) / len(p):.4e},{max(speeds):.4e}\n")
for name, path in [("final", dumps[-1]), ("earlier", dumps[-1 - round(1.0 / interval)])]:
    with open(f"{out}/{name}.csv", "w") as f:
        f.write("id,radius,x,y,z,vx,vy,vz\n")
        for i, r, x, y, z, vx, vy, vz in read(path):
            f.write(f"{i},{r:.6g},{x:.7f},{y:.7f},{z:.7f},{vx:.6f},{vy:.6f},{vz:.6f}\n")
