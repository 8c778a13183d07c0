"""Q of both codes on every bed that has run (seed 1: outputs/, seed N: outputs/seedN/),
per law and case, and pooled over the beds: each bed's Q and standard error as
compare.py gives them (six batches of 0.1 s over [0.2, 0.8] s), the beds' mean with the
standard error of a mean of independent runs, sqrt(sum se^2)/n, and the spread between
the beds, which the batches of one run do not see. Prints Markdown. Run from this folder
after run.sh (and SEED=2 run.sh, ...)."""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../hopper/liggghts"))
from compare import peer_series, rate, silodem_series  # noqa: E402


def beds():
    """(seed, outputs folder) of every bed with outputs."""
    out = [(1, "outputs")]
    for name in sorted(os.listdir("outputs")):
        if name.startswith("seed") and name[4:].isdigit():
            out.append((int(name[4:]), os.path.join("outputs", name)))
    return out


def q_of(folder, code, tag):
    if code == "silodem":
        path = os.path.join(folder, f"silodem{tag}", "discharge.csv")
        return rate(silodem_series(path)) if os.path.exists(path) else None
    path = os.path.join(folder, f"lammps{tag}", "out.txt")
    return rate(peer_series(path)) if os.path.exists(path) else None


for law, ltag in [("Mindlin", ""), ("linear k_t = 2.8e3 N/m", "-linear")]:
    for case, ctag in [("bottom at rest", ""), ("bottom turning at 1 Hz", "-turning")]:
        tag = ltag + ctag
        rows = []
        for seed, folder in beds():
            a, b = q_of(folder, "silodem", tag), q_of(folder, "lammps", tag)
            if a and b:
                rows.append((seed, a, b))
        if not rows:
            continue
        print(f"## {law}, 40 mm orifice, {case}\n")
        print("| bed | silodem Q (kg/s) | LAMMPS Q (kg/s) | difference | in combined σ |")
        print("|---|---|---|---|---|")
        for seed, (qa, sa), (qb, sb) in rows:
            s = math.hypot(sa, sb)
            print(f"| seed {seed} | {qa:.4f} ± {sa:.4f} | {qb:.4f} ± {sb:.4f} | {qa - qb:+.4f} | {(qa - qb) / s:+.2f} |")
        n = len(rows)
        if n > 1:
            ma = sum(r[1][0] for r in rows) / n
            mb = sum(r[2][0] for r in rows) / n
            ea = math.sqrt(sum(r[1][1] ** 2 for r in rows)) / n
            eb = math.sqrt(sum(r[2][1] ** 2 for r in rows)) / n
            s = math.hypot(ea, eb)
            print(f"| mean of {n} | {ma:.4f} ± {ea:.4f} | {mb:.4f} ± {eb:.4f} | {ma - mb:+.4f} | {(ma - mb) / s:+.2f} |")
            spread = [max(r[k][0] for r in rows) - min(r[k][0] for r in rows) for k in (1, 2)]
            print(f"\nspread between the beds: silodem {spread[0]:.4f}, LAMMPS {spread[1]:.4f} kg/s "
                  f"(one run's standard errors: {', '.join(f'{r[1][1]:.4f}' for r in rows)}; "
                  f"{', '.join(f'{r[2][1]:.4f}' for r in rows)})")
        print()
