//! The Hertz–Mindlin contact law of the seed paper (§II), one function per equation.
//!
//! Conventions: n̂ is the unit normal from particle j (or the wall) to particle i;
//! δ > 0 the overlap; v_c the velocity of i relative to j at the contact point; the
//! returned force acts on i (j receives its negative). The paper writes
//! m* = (m_i+m_j)/(m_i m_j); the damping uses its inverse, the reduced mass
//! m_r = m_i m_j/(m_i+m_j), which is what makes e_n the restitution coefficient.

use crate::fixed::sqrt;
use crate::material::PairLaw;
use glam::DVec3;

/// k_n = 4/3 · Y · √(R_e δ_n), N/m (with `sqrt_rd` = √(R_e δ_n)).
#[inline(always)]
pub fn hertz_normal_stiffness(youngs: f64, sqrt_rd: f64) -> f64 {
    (4.0 / 3.0) * youngs * sqrt_rd
}

/// k_t = 8 · G · √(R_e δ_n), N/m.
#[inline(always)]
pub fn mindlin_tangential_stiffness(shear: f64, sqrt_rd: f64) -> f64 {
    8.0 * shear * sqrt_rd
}

/// S_n = 2 Y √(R_e δ_n), N/m.
#[inline(always)]
pub fn normal_damping_stiffness(youngs: f64, sqrt_rd: f64) -> f64 {
    2.0 * youngs * sqrt_rd
}

/// γ = 2√(5/6)·(−β)·√(S m_r), kg/s (≥ 0, opposes the relative velocity).
#[inline(always)]
pub fn damping_coefficient(damping_factor: f64, s: f64, reduced_mass: f64) -> f64 {
    damping_factor * sqrt(s * reduced_mass)
}

/// Elastic energy stored in a Hertz contact, (8/15) Y √R_e δ^{5/2}, J.
#[inline]
pub fn hertz_elastic_energy(youngs: f64, r_eff: f64, delta: f64) -> f64 {
    (8.0 / 15.0) * youngs * sqrt(r_eff) * delta * delta * sqrt(delta)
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
