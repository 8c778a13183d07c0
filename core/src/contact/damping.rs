//! Viscous damping (the seed paper, §II): the coefficient that gives the restitution e_n,
//! for each normal law.

use crate::lanes::Real;

/// S_n = 2 Y √(R_e δ_n), N/m.
#[inline(always)]
pub fn normal_damping_stiffness<T: Real>(youngs: T, sqrt_rd: T) -> T {
    T::splat(2.0) * youngs * sqrt_rd
}

/// γ = factor·√(S m_r), kg/s (≥ 0, opposes the relative velocity).
#[inline(always)]
pub fn damping_coefficient<T: Real>(damping_factor: T, s: T, reduced_mass: T) -> T {
    damping_factor * (s * reduced_mass).sqrt()
}

/// β = ln e_n / √(ln² e_n + π²) (≤ 0; 0 for e_n = 1).
pub fn damping_beta(restitution: f64) -> f64 {
    let l = libm::log(restitution);
    l / libm::sqrt(l * l + core::f64::consts::PI * core::f64::consts::PI)
}

/// The factor of the Hertz law, 2√(5/6)·(−β) (the paper's; Tsuji's damping for Hertz).
pub fn hertz_damping_factor(restitution: f64) -> f64 {
    let factor = 2.0 * libm::sqrt(5.0 / 6.0);
    -factor * damping_beta(restitution)
}

/// The factor of the linear law, −2β: with S = k, γ = −2β √(k m_r) is the damping ratio
/// ζ = −β of the oscillator m_r ẍ + γ ẋ + k x = 0, whose rebound is exp(−ζπ/√(1−ζ²)) = e_n.
pub fn hooke_damping_factor(restitution: f64) -> f64 {
    -2.0 * damping_beta(restitution)
}
