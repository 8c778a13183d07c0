"""The settled bed for both codes, from silodem's dump at the opening (argv[1]):
NAME.csv (silodem's particle list, at rest) and NAME.data (a LAMMPS data file for
LIGGGHTS, `atom_style granular`: id type diameter density x y z, ids from 1); NAME is
argv[2], bed by default; argv[3], "xlo,xhi,ylo,yhi", the box's sides in x and y (m, by
default -0.11,0.11,-0.11,0.11: the hopper's; results/slot-bin/liggghts/ gives its periodic
depth there)."""

import csv
import sys

DENSITY = 2655.0
rows = list(csv.DictReader(open(sys.argv[1])))
name = sys.argv[2] if len(sys.argv) > 2 else "bed"
with open(f"{name}.csv", "w") as f:
    f.write("id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n")
    for r in rows:
        f.write(f"{r['id']},{r['radius']},{r['x']},{r['y']},{r['z']},0,0,0,0,0,0\n")
top = max(float(r["z"]) for r in rows)
with open(f"{name}.data", "w") as f:
    f.write(f"LAMMPS data file: {len(rows)} spheres settled by silodem (hopper comparison)\n\n")
    f.write(f"{len(rows)} atoms\n1 atom types\n\n")
    xlo, xhi, ylo, yhi = (sys.argv[3] if len(sys.argv) > 3 else "-0.11,0.11,-0.11,0.11").split(",")
    f.write(f"{xlo} {xhi} xlo xhi\n{ylo} {yhi} ylo yhi\n")
    f.write(f"-0.05 {max(top + 0.05, 0.1):.6e} zlo zhi\n\nAtoms\n\n")
    for k, r in enumerate(rows):
        f.write(f"{k + 1} 1 {2 * float(r['radius']):.17g} {DENSITY} {r['x']} {r['y']} {r['z']}\n")
print(f"{len(rows)} spheres, bed top {top:.4f} m")
