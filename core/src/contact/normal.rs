//! The normal part of the Hertz law: the non-linear spring and its elastic energy.

use crate::fixed::sqrt;
use crate::lanes::Real;

/// k_n = 4/3 · Y · √(R_e δ_n), N/m (with `sqrt_rd` = √(R_e δ_n)).
#[inline(always)]
pub fn hertz_normal_stiffness<T: Real>(youngs: T, sqrt_rd: T) -> T {
    T::splat(4.0 / 3.0) * youngs * sqrt_rd
}

/// Elastic energy stored in a Hertz contact, (8/15) Y √R_e δ^{5/2}, J.
#[inline]
pub fn hertz_elastic_energy(youngs: f64, r_eff: f64, delta: f64) -> f64 {
    (8.0 / 15.0) * youngs * sqrt(r_eff) * delta * delta * sqrt(delta)
}
