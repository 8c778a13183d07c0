//! The Hertz–Mindlin contact law of the seed paper (§II), one function per equation:
//! [`normal`], [`tangential`], [`damping`] and the [`mixing`] of two materials; this file
//! combines them into the force of one contact.
//!
//! Conventions: n̂ is the unit normal from particle j (or the wall) to particle i;
//! δ > 0 the overlap; v_c the velocity of i relative to j at the contact point; the
//! returned force acts on i (j receives its negative). The paper writes
//! m* = (m_i+m_j)/(m_i m_j); the damping uses its inverse, the reduced mass
//! m_r = m_i m_j/(m_i+m_j), which is what makes e_n the restitution coefficient.

pub mod damping;
pub mod mixing;
pub mod normal;
pub mod tangential;

pub use damping::{damping_beta, damping_coefficient, normal_damping_stiffness};
pub use mixing::{effective_shear, effective_youngs};
pub use normal::{hertz_elastic_energy, hertz_normal_stiffness};
pub use tangential::{coulomb_truncate, mindlin_tangential_stiffness, rotate_spring_to_plane};

use crate::fixed::sqrt;
use crate::material::PairLaw;
use glam::DVec3;

/// Geometry and kinematics of one contact.
#[derive(Clone, Copy, Debug)]
pub struct ContactPoint {
    /// Unit normal from j (or the wall) to i.
    pub normal: DVec3,
    /// Overlap δ_n > 0, m.
    pub overlap: f64,
    /// Velocity of i relative to j at the contact point, m/s.
    pub relative_velocity: DVec3,
    /// Equivalent radius R_e, m.
    pub r_eff: f64,
    /// Reduced mass m_r, kg.
    pub reduced_mass: f64,
}

/// The force on i from one contact, split into its normal and tangential parts, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// (k_n δ − γ_n v_n) n̂.
    pub normal: DVec3,
    /// Mindlin spring and damping, Coulomb-truncated (zero without friction).
    pub tangential: DVec3,
}

/// Force on i from one contact. `spring` is the tangential history ξ (updated in
/// place), `None` when friction is not modelled. `dt` advances ξ by v_t·dt.
#[inline(always)]
pub fn hertz_mindlin_force(
    law: &PairLaw,
    c: &ContactPoint,
    spring: Option<&mut DVec3>,
    dt: f64,
) -> ContactForce {
    let n = c.normal;
    let sqrt_rd = sqrt(c.r_eff * c.overlap);
    let vn = c.relative_velocity.dot(n);
    let kn = hertz_normal_stiffness(law.youngs, sqrt_rd);
    let gn = damping_coefficient(
        law.damping_factor,
        normal_damping_stiffness(law.youngs, sqrt_rd),
        c.reduced_mass,
    );
    let fn_scalar = kn * c.overlap - gn * vn;
    let f_normal = n * fn_scalar;
    let Some(xi) = spring else {
        return ContactForce {
            normal: f_normal,
            tangential: DVec3::ZERO,
        };
    };
    let vt = c.relative_velocity - n * vn;
    // k_t = 8 G √(R_e δ) = k_n · 6G/Y and γ_t = 2√(5/6)(−β)√(S_t m_r) = γ_n · √(4G/Y):
    // the same quantities as `mindlin_tangential_stiffness` and `damping_coefficient`,
    // without a second square root.
    let kt = kn * law.stiffness_ratio;
    let gt = gn * law.damping_ratio;
    let spring_now = rotate_spring_to_plane(*xi, n) + vt * dt;
    let trial = -(spring_now * kt) - vt * gt;
    let (ft, slid) = coulomb_truncate(trial, law.friction, fn_scalar.abs());
    // At the Coulomb limit the spring is reset so that −k_t ξ − γ_t v_t = F_t holds.
    *xi = if slid {
        if kt > 0.0 {
            -(ft + vt * gt) * (1.0 / kt)
        } else {
            DVec3::ZERO
        }
    } else {
        spring_now
    };
    ContactForce {
        normal: f_normal,
        tangential: ft,
    }
}
