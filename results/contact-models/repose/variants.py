"""How much the two codes' difference depends on angle.py's choices: its fit of the whole
heap and its 8 sectors for silodem and LIGGGHTS, from DIR/CASE/final.csv (DIR argv[1],
default outputs), with the fit window (fractions of the peak's height) and the ring width
changed one at a time. Prints a Markdown table."""

import math
import sys

import angle

DIR = sys.argv[1] if len(sys.argv) > 1 else "outputs"
print("| window (of the peak) | ring width | silodem (deg) | LIGGGHTS (deg) | difference (deg) "
      "| silodem, 8 sectors (deg) | LIGGGHTS, 8 sectors (deg) | difference (deg) |")
print("|---|---|---|---|---|---|---|---|")
for lo, hi, width in [(0.2, 0.8, 1), (0.3, 0.7, 1), (0.1, 0.9, 1), (0.2, 0.8, 0.5), (0.2, 0.8, 2)]:
    angle.LO, angle.HI, angle.D = lo, hi, width * 0.0058
    (a, sa, *_), (m, sm, *_), *_ = angle.measure(f"{DIR}/silodem/final.csv")
    (b, sb, *_), (n, sn, *_), *_ = angle.measure(f"{DIR}/liggghts/final.csv")
    print(f"| {lo}–{hi} | {width} d | {a:.2f} ± {sa:.2f} | {b:.2f} ± {sb:.2f} | {a - b:+.2f} ± "
          f"{math.hypot(sa, sb):.2f} | {m:.2f} ± {sm:.2f} | {n:.2f} ± {sn:.2f} | {m - n:+.2f} ± "
          f"{math.hypot(sm, sn):.2f} |")
