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
}
