//! Viscous damping of the Hertz–Mindlin law (the seed paper, §II): the coefficient that
//! gives the restitution e_n.

use crate::lanes::Real;

/// S_n = 2 Y √(R_e δ_n), N/m.
#[inline(always)]
pub fn normal_damping_stiffness<T: Real>(youngs: T, sqrt_rd: T) -> T {
    T::splat(2.0) * youngs * sqrt_rd
}

/// γ = 2√(5/6)·(−β)·√(S m_r), kg/s (≥ 0, opposes the relative velocity).
#[inline(always)]
pub fn damping_coefficient<T: Real>(damping_factor: T, s: T, reduced_mass: T) -> T {
    damping_factor * (s * reduced_mass).sqrt()
}

/// β = ln e_n / √(ln² e_n + π²) (≤ 0; 0 for e_n = 1).
pub fn damping_beta(restitution: f64) -> f64 {
    let l = libm::log(restitution);
    l / libm::sqrt(l * l + core::f64::consts::PI * core::f64::consts::PI)
}
