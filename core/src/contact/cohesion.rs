//! The cohesion slot: simplified JKR (SJKR), as LIGGGHTS' `cohesion sjkr` defines it — an
//! attraction k_c A along the normal while the surfaces overlap, A the area of the circle
//! in which they intersect and k_c the cohesion energy density (J/m³). Nothing acts once
//! they part (δ ≤ 0), so there is no history.
//!
//! For two spheres at centre distance d = r_i + r_j − δ the circle has
//! πa² = π/4 · δ (2r_i − δ)(2r_j − δ)(2(r_i + r_j) − δ) / d²
//! (LIGGGHTS writes the same product as −π/4 (d − r_i − r_j)(d + r_i − r_j)(d − r_i + r_j)
//! (d + r_i + r_j)/d²); for a sphere on a wall, πa² = π δ (2r − δ) (LIGGGHTS' π(r² − (r − δ)²)).
//! The force on i is −k_c A n̂ (towards j or the wall). As in LIGGGHTS 3.8 by default
//! (`tangential_reduce off`), the Coulomb limit and a rolling couple see the normal law's
//! force only.

use crate::lanes::Real;

/// The area πa² of the circle in which spheres of radii `ri` and `rj` intersect at overlap
/// δ and squared centre distance `d2` (= (r_i + r_j − δ)²), m², for T::LANES contacts.
#[inline(always)]
pub fn pair_contact_area<T: Real>(ri: T, rj: T, overlap: T, d2: T) -> T {
    let two = T::splat(2.0);
    let product =
        overlap * (two * ri - overlap) * (two * rj - overlap) * (two * (ri + rj) - overlap);
    T::splat(core::f64::consts::FRAC_PI_4) * product / d2
}

/// The area πa² = π δ (2r − δ) of the circle in which a sphere of radius `r` meets a wall
/// at overlap δ, m².
#[inline(always)]
pub fn wall_contact_area<T: Real>(r: T, overlap: T) -> T {
    T::splat(core::f64::consts::PI) * overlap * (T::splat(2.0) * r - overlap)
}

/// The magnitude k_c A of the SJKR attraction for cohesion energy density `k_c` (J/m³)
/// and contact area `area`, N (the force on i is this times −n̂).
#[inline(always)]
pub fn sjkr_attraction<T: Real>(energy_density: T, area: T) -> T {
    energy_density * area
}

/// The tension k_c A(δ) − 4/3 Y √R_e δ^{3/2} of a Hertz + SJKR contact at overlap δ
/// (positive: it pulls the surfaces together), N: between spheres of radii `ri` and
/// `rj`, or with `rj` None a sphere of radius `ri` on a wall.
pub fn sjkr_hertz_tension(
    energy_density: f64,
    youngs: f64,
    ri: f64,
    rj: Option<f64>,
    d: f64,
) -> f64 {
    let (area, r_eff) = match rj {
        Some(rj) => {
            let dist = ri + rj - d;
            (
                pair_contact_area(ri, rj, d, dist * dist),
                ri * rj / (ri + rj),
            )
        }
        None => (wall_contact_area(ri, d), ri),
    };
    sjkr_attraction(energy_density, area) - 4.0 / 3.0 * youngs * libm::sqrt(r_eff * d) * d
}

/// The maximum of a function `t` concave on [0, top] and, past it, the zero where `t`
/// falls to 0 again: (δ at the maximum, δ at the zero), by a golden section and a
/// bisection of 200 steps each; the zero is `top` where `t(top)` is still positive. The
/// search of [`sjkr_hertz_rest_overlap`] and of the validation's pull-off force.
pub fn concave_peak_and_zero(t: impl Fn(f64) -> f64, top: f64) -> (f64, f64) {
    let (mut a, mut b) = (0.0, top);
    let g = 0.5 * (libm::sqrt(5.0) - 1.0);
    for _ in 0..200 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if t(x1) < t(x2) {
            a = x1;
        } else {
            b = x2;
        }
    }
    let peak = 0.5 * (a + b);
    if t(top) > 0.0 {
        return (peak, top);
    }
    let (mut lo, mut hi) = (peak, top);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (peak, 0.5 * (lo + hi))
}

/// Where a Hertz + SJKR contact rests when nothing else pushes or pulls it: the overlap
/// past the tension's maximum at which [`sjkr_hertz_tension`] is zero again, m (the
/// smaller radius if the attraction wins up to it; 0 for k_c = 0). The tension is concave
/// in δ up to the smaller radius (the area is, and −δ^{3/2}): [`concave_peak_and_zero`].
pub fn sjkr_hertz_rest_overlap(energy_density: f64, youngs: f64, ri: f64, rj: Option<f64>) -> f64 {
    if energy_density <= 0.0 {
        return 0.0;
    }
    let top = match rj {
        Some(rj) if rj < ri => rj,
        _ => ri,
    };
    concave_peak_and_zero(
        |d| sjkr_hertz_tension(energy_density, youngs, ri, rj, d),
        top,
    )
    .1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pair_area_is_the_intersection_circle_and_tends_to_the_walls() {
        // Equal spheres: the circle's radius² is r δ − δ²/4 (half the centre distance
        // from each centre), so πa² = π (r δ − δ²/4).
        let (r, d) = (2e-3, 1e-5);
        let dist = 2.0 * r - d;
        let a = pair_contact_area(r, r, d, dist * dist);
        let expected = core::f64::consts::PI * (r * d - d * d / 4.0);
        assert!(
            (a - expected).abs() <= 1e-12 * expected,
            "{a} vs {expected}"
        );
        // Unequal: a² = r_i² − x², x the distance from i's centre to the circle's plane.
        let (ri, rj) = (1e-3, 3e-3);
        let dist = ri + rj - d;
        let x = (dist * dist + ri * ri - rj * rj) / (2.0 * dist);
        let expected = core::f64::consts::PI * (ri * ri - x * x);
        let a = pair_contact_area(ri, rj, d, dist * dist);
        assert!((a - expected).abs() <= 1e-9 * expected, "{a} vs {expected}");
        // A sphere against a very large one meets it as it meets a wall.
        let big = 1e3;
        let dist = ri + big - d;
        let a = pair_contact_area(ri, big, d, dist * dist);
        let wall = wall_contact_area(ri, d);
        assert!((a - wall).abs() <= 1e-5 * wall, "{a} vs {wall}");
    }

    #[test]
    fn a_contact_rests_where_attraction_and_hertz_balance() {
        // Small overlaps: A ≈ π c R δ (c = 2 on a wall, 1 for two equal spheres of
        // radius R), so the tension k π c R δ − 4/3 Y √R_e δ^{3/2} is zero at
        // δ₀ ≈ (3 k π c R / (4 Y √R_e))², to first order in δ/R.
        let (k, y, r) = (1e6, 3e9, 2.9e-3);
        for (rj, c, r_eff) in [(None, 2.0, r), (Some(r), 1.0, 0.5 * r)] {
            let d = sjkr_hertz_rest_overlap(k, y, r, rj);
            let x = 3.0 * k * core::f64::consts::PI * c * r / (4.0 * y * libm::sqrt(r_eff));
            let approx = x * x;
            assert!((d / approx - 1.0).abs() < 1e-3, "{rj:?}: {d} vs {approx}");
            assert!(sjkr_hertz_tension(k, y, r, rj, d).abs() < 1e-9);
        }
        assert_eq!(sjkr_hertz_rest_overlap(0.0, y, r, None), 0.0);
    }
}
