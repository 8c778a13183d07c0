//! The normal slot: the spring of a contact along n̂ and the stiffness its damping is
//! built from. Hertz's non-linear spring (the seed paper's) or Hooke's linear one; the
//! pair pass and the wall path are compiled for one of them ([`NormalLaw`]).

use crate::fixed::sqrt;
use crate::lanes::Real;

use super::LawLanes;

/// A normal law: k_n and the stiffness S the damping γ = factor·√(S m_r) is made from, for
/// T::LANES contacts at once (R_e and δ per lane), and the tangential spring compiled
/// with it (its native one, unless the type crosses them: [`super::tangential`]).
pub trait NormalLaw {
    /// Whether this is the linear spring (for the dispatch and reports).
    const LINEAR: bool;
    /// (k_n, S), N/m.
    fn springs<T: Real>(law: &LawLanes<T>, r_eff: T, overlap: T) -> (T, T);
    /// (k_t, γ_t) from k_n and γ_n: the native spring's k_t = k_n · ratio and
    /// γ_t = γ_n · ratio' (Mindlin's under Hertz: 6G/Y and √(4G/Y), the same √(R_e δ) in
    /// both; the linear one under Hooke: k_t/k_n and √(k_t/k_n)).
    #[inline(always)]
    fn tangential<T: Real>(law: &LawLanes<T>, kn: T, gn: T, _r_eff: T, _overlap: T) -> (T, T) {
        (kn * law.stiffness_ratio, gn * law.damping_ratio)
    }
}

/// Hertz: k_n = 4/3 Y √(R_e δ), S = 2 Y √(R_e δ) (the seed paper, §II).
#[derive(Clone, Copy, Debug)]
pub struct Hertz;

impl NormalLaw for Hertz {
    const LINEAR: bool = false;
    #[inline(always)]
    fn springs<T: Real>(law: &LawLanes<T>, r_eff: T, overlap: T) -> (T, T) {
        let sqrt_rd = (r_eff * overlap).sqrt();
        (
            hertz_normal_stiffness(law.youngs, sqrt_rd),
            super::normal_damping_stiffness(law.youngs, sqrt_rd),
        )
    }
}

/// Hooke: one constant k_n for every overlap, and S = k_n, so that the damping factor
/// −2β gives the restitution e_n exactly ([`super::damping::hooke_damping_factor`]).
#[derive(Clone, Copy, Debug)]
pub struct Hooke;

impl NormalLaw for Hooke {
    const LINEAR: bool = true;
    #[inline(always)]
    fn springs<T: Real>(law: &LawLanes<T>, _r_eff: T, _overlap: T) -> (T, T) {
        (law.stiffness, law.stiffness)
    }
}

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

/// Elastic energy stored in a linear contact, ½ k_n δ², J.
#[inline]
pub fn hooke_elastic_energy(stiffness: f64, delta: f64) -> f64 {
    0.5 * stiffness * delta * delta
}

/// Duration of a linear spring–dashpot contact, π / ω_d with ω_d = √(k/m_r − (γ/2m_r)²)
/// and γ = −2β √(k m_r): π √(m_r / k) / √(1 − β²), s (the overlap's return to zero).
pub fn hooke_contact_time(reduced_mass: f64, stiffness: f64, restitution: f64) -> f64 {
    let beta = super::damping_beta(restitution);
    core::f64::consts::PI * sqrt(reduced_mass / stiffness) / sqrt(1.0 - beta * beta)
}
