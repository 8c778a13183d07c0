#!/usr/bin/env python3
"""Predicted time per step of `silodem run --mpi` on N ranks, from figures measured on 2.

The model (README.md, "Measured here, and predicted for more ranks"), per step on the
slowest rank:

    T(N) = c2*2/N + alpha*(ceil(log2 N) + m) + m*b_g/beta + R(N)/k

- c2: compute time per step of the slowest rank on 2 ranks, shrinking as 1/N;
- one all-reduce of flags per step (ceil(log2 N) latencies) and the ghost updates to and
  from the m neighbour slabs (m = 1 on 2 ranks, else 2), b_g bytes each;
- a refresh every k steps, R(N): the rank's own refresh work r2, shrinking as 1/N, one
  all-gather of three words per rank (two collectives: the counts, then the data), and
  the migrants and boundary layers, b_l bytes from each of the m neighbour slabs, sent
  point to point in two rounds (`Comm::neighbour_exchange`):
      R(N) = r2*2/N + 2*alpha*ceil(log2 N) + 2*m*alpha + m*b_l/beta;
  before that exchange, every rank all-gathered every rank's layers and migrants (three
  all-gathers, six collectives): the 2 N - 2 layers of all slabs (an end slab has one
  neighbour, the others two) but its own m:
      R(N) = r2*2/N + 6*alpha*ceil(log2 N) + (2*N - 2 - m)*b_l/beta;
- alpha and beta are the network's latency and bandwidth (assumed, not measured here).

The defaults are the figures of results/parallel/mpi-model-inputs.txt; each can be given
on the command line (`--help`). Prints the README's table.
"""

import argparse
import math


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--t1", type=float, default=143.0, help="serial time per step (us)")
    a.add_argument("--c2", type=float, default=69.0,
                   help="slowest rank's compute per step on 2 ranks (us)")
    a.add_argument("--r2", type=float, default=810.0,
                   help="a refresh's time on the slowest of 2 ranks (us)")
    a.add_argument("--bg", type=float, default=8.4e3, help="ghost bytes per neighbour and step")
    a.add_argument("--bl", type=float, default=61e3,
                   help="bytes of one slab's migrants and boundary layer for a neighbour")
    a.add_argument("--k", type=float, default=32.2, help="steps per refresh")
    a.add_argument("--alpha", type=float, default=2.0, help="latency per message (us)")
    a.add_argument("--beta", type=float, default=10e9, help="bandwidth (bytes/s)")
    a.add_argument("--ranks", default="1,2,4,8,16,32,64,128,256")
    o = a.parse_args()
    us = 1e6 / o.beta  # microseconds per byte

    def model(n, gathered):
        """(time per step, kB received per step, time per step without refreshes)"""
        lg = math.ceil(math.log2(n))
        m = 1 if n == 2 else 2
        step = o.c2 * 2 / n + o.alpha * (lg + m) + m * o.bg * us
        if gathered:
            layers = (2 * n - 2 - m) * o.bl
            refresh = o.r2 * 2 / n + 6 * o.alpha * lg + layers * us
        else:
            layers = m * o.bl
            refresh = o.r2 * 2 / n + 2 * o.alpha * lg + 2 * m * o.alpha + layers * us
        return step + refresh / o.k, (m * o.bg + layers / o.k) / 1e3, step

    print("| ranks | predicted time per step (µs) | bytes received per step and rank (kB) "
          "| speedup vs serial | speedup without refreshes "
          "| layers all-gathered (before): speedup, kB received |")
    print("|---|---|---|---|---|---|")
    for n in (int(x) for x in o.ranks.split(",")):
        if n == 1:
            print(f"| 1 | {o.t1:.0f} | 0.0 | 1.00× | 1.00× | 1.00×, 0.0 |")
            continue
        t, kb, step = model(n, False)
        tg, kbg, _ = model(n, True)
        print(f"| {n} | {t:.0f} | {kb:.1f} | {o.t1 / t:.2f}× | {o.t1 / step:.2f}× "
              f"| {o.t1 / tg:.2f}×, {kbg:.1f} |")


if __name__ == "__main__":
    main()
