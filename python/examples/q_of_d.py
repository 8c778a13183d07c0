"""Q(D) with error bars from a sweep folder: every finished run's flow rate against its
orifice diameter (in particle diameters), one series per bottom frequency, the bars the
runs' 95 % intervals. Runs without a Q (clogged before a flow was measured) are left out.

    python q_of_d.py results/scaled --out q_of_d.png
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import silodem


def particle_diameter(sweep_dir):
    """The base scene's `particles.diameter` (m), or None."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11: plot D in metres
        return None
    path = os.path.join(sweep_dir, "scene.toml")
    if not os.path.isfile(path):
        return None
    with open(path, "rb") as f:
        return tomllib.load(f).get("particles", {}).get("diameter")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sweep", help="a sweep folder (with results.csv)")
    p.add_argument("--out", default="q_of_d.png", help="the PNG to write")
    a = p.parse_args()

    t = silodem.read_sweep(a.sweep, as_frame=False)
    D = t["silo.orifice_diameter"].astype(float)
    d = particle_diameter(a.sweep)
    x, xlabel = (D / d, "D / d") if d else (D, "D (m)")
    Q = t["flow_rate_kg_per_s"]
    ci = np.nan_to_num(t["flow_rate_ci95_kg_per_s"])
    f = t["rotation.frequency"] if "rotation.frequency" in t else np.zeros(len(Q))
    seeds = t["seed"] if "seed" in t else np.zeros(len(Q), dtype=int)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    shown = 0
    for k, freq in enumerate(np.unique(f)):
        sel = (f == freq) & np.isfinite(Q)
        # Seeds side by side, a little apart, so that their bars do not hide each other.
        offset = 0.03 * (seeds[sel] - seeds.min()) if d else 0.0
        ax.errorbar(x[sel] + offset, Q[sel], yerr=ci[sel], fmt="o", ms=4, capsize=3,
                    color=f"C{k}", label=f"f = {freq:g} Hz")
        shown += int(sel.sum())
    ax.set_xlabel(xlabel)
    ax.set_ylabel("Q (kg/s)")
    ax.set_yscale("log")
    ax.set_title(f"{os.path.basename(os.path.normpath(a.sweep))}: Q ± 95 % interval, "
                 f"{shown} of {len(Q)} runs")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"{shown} of {len(Q)} runs with a Q -> {a.out}")


if __name__ == "__main__":
    main()
