"""k_t of the linear case (README.md here): Mindlin's k_t = 8 G* sqrt(R_e d) of the bed's
contacts at the opening (silodem's contacts_opening.csv, argv[1]), between spheres (R_e =
r/2; xj the centre of j) and with walls (R_e = r; xj the contact point): quartiles, and the value at the median pair overlap, which
run.sh takes as KT (rounded)."""

import csv
import math
import sys

E, NU, R = 3e7, 0.25, 0.0029
G = 1 / (2 * 2 * (2 - NU) * (1 + NU) / E)
pairs, walls = [], []
for c in csv.DictReader(open(sys.argv[1])):
    d = math.dist(*[[float(c[k + s]) for k in "xyz"] for s in "ij"])
    if c["wall"] == "-1":
        pairs.append(2 * R - d)
    else:
        walls.append(2 * (R - d))  # xj: the contact point, r - d/2 from the centre
for name, v, re in [("pairs", pairs, R / 2), ("walls", walls, R)]:
    v.sort()
    q = [v[int(f * (len(v) - 1))] for f in (0.25, 0.5, 0.75)]
    kt = [8 * G * math.sqrt(re * x) for x in q]
    print(f"{name}: {len(v)} contacts, overlap quartiles "
          + ", ".join(f"{x * 1e6:.2f}" for x in q) + " um; Mindlin k_t "
          + ", ".join(f"{k:.4g}" for k in kt) + " N/m")
