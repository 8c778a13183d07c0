"""The constants of silo.lammps from silodem's law (README.md here): prints them, one
`name value` a line, for run.sh to pass to LAMMPS as -var NAME VALUE.

silodem's normal damping is gamma_n = 2 sqrt(5/6) (-beta) sqrt(S_n m_r), S_n = 2 Y* sqrt(R_e d);
LAMMPS' `damping tsuji` is alpha(e') sqrt(m_eff k_nfac) with k_nfac = 4/3 Y* sqrt(R_e d), so
S_n = 3/2 k_nfac and gamma_n = sqrt(5) (-beta) sqrt(m k_nfac): the same form, alpha(e') =
sqrt(5) (-beta(e_n)). alpha is Tsuji's polynomial in the restitution LAMMPS is given, e'; e'
is its root (bisection, alpha decreases on [0.5, 1])."""

import math

E, NU, E_N, MU = 3e7, 0.25, 0.9, 0.5
R = 0.0029  # sphere radius, m (monodisperse)
R_C, R_HOLE = 0.04, 0.02  # cylinder and orifice radii, m
RHO_COMP = 0.03  # radius where the bottom's curvature factor is compensated, m

Y = 1 / (2 * (1 - NU * NU) / E)  # Y*, sphere-sphere and sphere-wall (same material)
G = 1 / (2 * 2 * (2 - NU) * (1 + NU) / E)  # G*
beta = math.log(E_N) / math.sqrt(math.log(E_N) ** 2 + math.pi**2)
alpha_target = math.sqrt(5) * -beta


def tsuji(c):
    return (1.2728 - 4.2783 * c + 11.087 * c**2 - 22.348 * c**3 + 27.467 * c**4
            - 18.022 * c**5 + 4.8218 * c**6)


lo, hi = 0.5, 1.0
for _ in range(200):
    mid = 0.5 * (lo + hi)
    if tsuji(mid) > alpha_target:
        lo = mid
    else:
        hi = mid
e_prime = 0.5 * (lo + hi)


def curvature_factor(rho):
    # LAMMPS' wall/gran takes R_eff = r rwall / (r + rwall) with rwall = -2 rho for the
    # zcylinder primitive (rho = R_c) and for a region cone's lateral surface (rho = the
    # nearest point's distance from the axis); every Hertz quantity goes as sqrt(R_eff)
    # (k_n, Mindlin's k_t; the damping through k_n), so a stiffness coefficient times
    # sqrt(r / R_eff) gives silodem's flat-wall law R_eff = r.
    reff = R * (-2 * rho) / (R - 2 * rho)
    return math.sqrt(R / reff)


f_side, f_bottom = curvature_factor(R_C), curvature_factor(RHO_COMP)
values = {
    "EPRIME": e_prime,  # Tsuji's restitution input that gives silodem's gamma_n
    "XGT": math.sqrt(4 * G / Y),  # gamma_t / gamma_n
    "MU": MU,
    "KN": 4 / 3 * Y,  # k_n / sqrt(R_e d), Pa (pairs; hertz/material gives the same)
    "KT": 8 * G,  # Mindlin k_t / sqrt(R_e d), Pa
    "KNSIDE": 4 / 3 * Y * f_side,
    "KTSIDE": 8 * G * f_side,
    "KNBOT": 4 / 3 * Y * f_bottom,
    "KTBOT": 8 * G * f_bottom,
}
if __name__ == "__main__":
    for k, v in values.items():
        print(k, repr(v))
    import sys
    print(f"# Y* {Y!r} G* {G!r} beta {beta!r} alpha {alpha_target!r} "
          f"alpha(e') {tsuji(e_prime)!r} f_side {f_side!r} f_bottom {f_bottom!r} "
          f"(at the rim {curvature_factor(R_HOLE)!r}, at r = R_c - r "
          f"{curvature_factor(R_C - R)!r})", file=sys.stderr)
