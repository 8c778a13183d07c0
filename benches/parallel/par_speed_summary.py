#!/usr/bin/env python3
"""Summarise rounds of `par_speed` output: per binary, the serial and 2-domain times
(min and median) and the ratios serial / 2 domains (of the minima, median of the rounds,
best round). Input: a file of blocks, each starting with a line `== NAME ...` followed by
par_speed's output for one round (e.g. results/parallel/par-speed-f2824d2.txt)."""
import re
import statistics as st
import sys

rounds = {}
for block in ("\n" + open(sys.argv[1]).read()).split("\n== ")[1:]:
    name = block.split()[0]
    serial = re.search(r"serial: ([0-9.]+) s", block)
    dom = re.search(r"domains = 2: ([0-9.]+) s", block)
    if serial and dom:
        rounds.setdefault(name, []).append((float(serial.group(1)), float(dom.group(1))))
for name, v in rounds.items():
    s = [a for a, _ in v]
    p = [b for _, b in v]
    r = [a / b for a, b in v]
    print(
        f"{name}: {len(v)} rounds; serial min {min(s):.3f} s, median {st.median(s):.3f} s; "
        f"2 domains min {min(p):.3f} s, median {st.median(p):.3f} s; ratio of the minima "
        f"{min(s) / min(p):.2f}x, median ratio {st.median(r):.2f}x, best round {max(r):.2f}x"
    )
