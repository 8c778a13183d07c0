"""Q of both codes from their M(t) on the same window, with the same estimate: the
discharged mass against time since the opening, over [0.2, 0.8] s, cut into 6 batches of
0.1 s; Q is the mean of the batches' rates and its 95 % interval 2.571 standard errors (t
distribution, 5 degrees of freedom). Prints a Markdown table and whether the two agree
within two combined standard deviations. Reads DIR/silodemCASE/discharge.csv and
DIR/liggghtsCASE/out.txt (DIR: argv[1], default work, the committed copies are in
outputs; CASE: argv[2], empty at rest, -turning for the hopper turning at 1 Hz, 60 for
the 60° hopper at rest, 60-turning for it turning at 1 Hz)."""

import csv
import math
import sys

MASS = 2655.0 * math.pi / 6 * 0.0058**3
T0, T1, BATCHES = 0.2, 0.8, 6


def rate(series):
    """(Q, standard error) from (t, M) pairs."""
    def m_at(t):
        for (ta, ma), (tb, mb) in zip(series, series[1:]):
            if ta <= t <= tb:
                return ma + (mb - ma) * (t - ta) / (tb - ta) if tb > ta else ma
        raise ValueError(f"no sample around t = {t}")
    h = (T1 - T0) / BATCHES
    q = [(m_at(T0 + (k + 1) * h) - m_at(T0 + k * h)) / h for k in range(BATCHES)]
    mean = sum(q) / len(q)
    sd = math.sqrt(sum((x - mean) ** 2 for x in q) / (len(q) - 1))
    return mean, sd / math.sqrt(len(q))


def silodem_series(path):
    """(t since the opening, M) from silodem's discharge.csv."""
    return [(float(r["time_since_opening_s"]), float(r["discharged_mass_kg"]))
            for r in csv.DictReader(open(path))]


def peer_series(path):
    """(t, M) from the peer's out.txt (time, spheres out)."""
    out = []
    for line in open(path):
        w = line.split()
        if len(w) == 2 and not line.startswith("#"):
            out.append((float(w[0]), float(w[1]) * MASS))
    return out


if __name__ == "__main__":
    DIR = sys.argv[1] if len(sys.argv) > 1 else "work"
    CASE = sys.argv[2] if len(sys.argv) > 2 else ""  # "", "-turning", "60" or "60-turning"
    ours = silodem_series(f"{DIR}/silodem{CASE}/discharge.csv")
    theirs = peer_series(f"{DIR}/liggghts{CASE}/out.txt")
    (qa, sa), (qb, sb) = rate(ours), rate(theirs)
    sigma = math.sqrt(sa * sa + sb * sb)
    print("| code | Q (kg/s) | standard error | 95 % interval |")
    print("|---|---|---|---|")
    for name, q, s in [("silodem", qa, sa), ("LIGGGHTS 3.8", qb, sb)]:
        print(f"| {name} | {q:.4f} | {s:.4f} | ± {2.571 * s:.4f} |")
    print(f"\ndifference {qa - qb:+.4f} kg/s = {(qa - qb) / sigma:+.2f} combined sigma: "
          + ("within 2 sigma" if abs(qa - qb) <= 2 * sigma else "NOT within 2 sigma"))
