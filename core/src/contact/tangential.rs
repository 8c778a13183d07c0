//! The tangential part: Mindlin's spring, the spring's history carried in the contact
//! plane, and Coulomb's limit.

use crate::fixed::sqrt;
use glam::DVec3;

/// k_t = 8 · G · √(R_e δ_n), N/m.
#[inline(always)]
pub fn mindlin_tangential_stiffness(shear: f64, sqrt_rd: f64) -> f64 {
    8.0 * shear * sqrt_rd
}

/// Turn the tangential spring ξ into the plane orthogonal to n̂, keeping |ξ|
/// (the contact frame turns as the particles roll).
#[inline(always)]
pub fn rotate_spring_to_plane(xi: DVec3, n: DVec3) -> DVec3 {
    let old2 = xi.dot(xi);
    if old2 == 0.0 {
        return xi;
    }
    let projected = xi - n * xi.dot(n);
    let new2 = projected.dot(projected);
    if new2 == 0.0 {
        return projected;
    }
    projected * sqrt(old2 / new2)
}

/// Coulomb: if |F_t| > μ|F_n|, scale F_t to μ|F_n|. Returns the (possibly) truncated
/// force and whether it slid.
#[inline(always)]
pub fn coulomb_truncate(ft: DVec3, friction: f64, fn_magnitude: f64) -> (DVec3, bool) {
    let limit = friction * fn_magnitude;
    let ft2 = ft.dot(ft);
    if ft2 > limit * limit {
        (ft * (limit / sqrt(ft2)), true)
    } else {
        (ft, false)
    }
}
