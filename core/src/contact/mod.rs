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

use crate::lanes::{Real, V3};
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
    let mut xi = spring.as_deref().map(|xi| V3::from(*xi));
    let (normal, tangential) = hertz_mindlin_lanes(
        &LawLanes::load(&[law]),
        c.normal.into(),
        c.overlap,
        c.relative_velocity.into(),
        c.r_eff,
        c.reduced_mass,
        xi.as_mut(),
        dt,
    );
    if let (Some(spring), Some(xi)) = (spring, xi) {
        *spring = xi.into();
    }
    ContactForce {
        normal: normal.into(),
        tangential: tangential.into(),
    }
}

/// The constants of [`PairLaw`] that the force needs, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct LawLanes<T> {
    /// Y*, Pa.
    pub youngs: T,
    /// γ = damping_factor·√(S m_r).
    pub damping_factor: T,
    /// μ.
    pub friction: T,
    /// k_t/k_n.
    pub stiffness_ratio: T,
    /// γ_t/γ_n.
    pub damping_ratio: T,
}

impl<T: Real> LawLanes<T> {
    /// Lane l from `laws[l]` (`laws.len() == T::LANES`).
    #[inline(always)]
    pub fn load(laws: &[&PairLaw]) -> Self {
        let field = |f: fn(&PairLaw) -> f64| {
            let mut v = [0.0; 4];
            for (v, l) in v.iter_mut().zip(laws) {
                *v = f(l);
            }
            T::load(&v[..laws.len()])
        };
        Self {
            youngs: field(|l| l.youngs),
            damping_factor: field(|l| l.damping_factor),
            friction: field(|l| l.friction),
            stiffness_ratio: field(|l| l.stiffness_ratio),
            damping_ratio: field(|l| l.damping_ratio),
        }
    }
}

/// The law over lanes: (normal force, tangential force) on i for T::LANES contacts at
/// once, each lane with the bits [`hertz_mindlin_force`] gives it alone
/// ([`crate::lanes`]). n̂, δ, v_c, R_e and m_r as in [`ContactPoint`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn hertz_mindlin_lanes<T: Real>(
    law: &LawLanes<T>,
    n: V3<T>,
    overlap: T,
    relative_velocity: V3<T>,
    r_eff: T,
    reduced_mass: T,
    spring: Option<&mut V3<T>>,
    dt: T,
) -> (V3<T>, V3<T>) {
    let sqrt_rd = (r_eff * overlap).sqrt();
    let vn = relative_velocity.dot(n);
    let kn = hertz_normal_stiffness(law.youngs, sqrt_rd);
    let gn = damping_coefficient(
        law.damping_factor,
        normal_damping_stiffness(law.youngs, sqrt_rd),
        reduced_mass,
    );
    let fn_scalar = kn * overlap - gn * vn;
    let f_normal = n.scale(fn_scalar);
    let zero = T::splat(0.0);
    let Some(xi) = spring else {
        return (f_normal, V3::new(zero, zero, zero));
    };
    let vt = relative_velocity - n.scale(vn);
    // k_t = 8 G √(R_e δ) = k_n · 6G/Y and γ_t = 2√(5/6)(−β)√(S_t m_r) = γ_n · √(4G/Y):
    // the same quantities as `mindlin_tangential_stiffness` and `damping_coefficient`,
    // without a second square root.
    let kt = kn * law.stiffness_ratio;
    let gt = gn * law.damping_ratio;
    let spring_now = tangential::rotate_in_plane(*xi, n) + vt.scale(dt);
    let trial = -spring_now.scale(kt) - vt.scale(gt);
    let (ft, slid) = tangential::coulomb_limit(trial, law.friction, fn_scalar.abs());
    // At the Coulomb limit the spring is reset so that −k_t ξ − γ_t v_t = F_t holds.
    *xi = V3::choose(
        slid,
        || {
            V3::choose(
                kt.gt(zero),
                || (-(ft + vt.scale(gt))).scale(T::splat(1.0) / kt),
                || V3::new(zero, zero, zero),
            )
        },
        || spring_now,
    );
    (f_normal, ft)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit(v: [f64; 3]) -> DVec3 {
        let d = DVec3::from_array(v);
        if d.length_squared() > 1e-6 {
            d.normalize()
        } else {
            DVec3::Z
        }
    }

    /// A contact and its law from raw numbers: a spring that is zero, along n̂ or
    /// general; friction from almost none (slides) to large (sticks).
    fn case(v: &[f64; 16], kind: u8) -> (PairLaw, ContactPoint, DVec3) {
        let law = PairLaw::new(
            3e6 + v[0].abs() * 3e9,
            1e5 + v[1].abs() * 1e9,
            0.3 + 0.69 * v[2].abs(),
            [1e-3, 0.5, 5.0][(kind / 3 % 3) as usize],
        );
        let normal = unit([v[3], v[4], v[5]]);
        let c = ContactPoint {
            normal,
            overlap: 1e-7 + v[6].abs() * 1e-4,
            relative_velocity: DVec3::new(v[7], v[8], v[9]),
            r_eff: 1e-3 + v[10].abs() * 3e-3,
            reduced_mass: 1e-5 + v[11].abs() * 1e-3,
        };
        let spring = match kind % 3 {
            0 => DVec3::ZERO,
            1 => normal * (v[12] * 1e-5),
            _ => DVec3::new(v[13], v[14], v[15]) * 1e-5,
        };
        (law, c, spring)
    }

    #[cfg(target_arch = "x86_64")]
    proptest! {
        #[test]
        fn two_lanes_give_each_contact_its_scalar_bits(
            a in proptest::array::uniform16(-1.0f64..1.0),
            b in proptest::array::uniform16(-1.0f64..1.0),
            kinds in (0u8..9, 0u8..9),
            dt in 1e-7f64..1e-4,
        ) {
            use crate::lanes::F64x2;
            let (la, ca, sa) = case(&a, kinds.0);
            let (lb, cb, sb) = case(&b, kinds.1);
            let mut scalar = [sa, sb];
            let fa = hertz_mindlin_force(&la, &ca, Some(&mut scalar[0]), dt);
            let fb = hertz_mindlin_force(&lb, &cb, Some(&mut scalar[1]), dt);
            let mut xi = V3::<F64x2>::load(&[sa, sb]);
            let (f_n, f_t) = hertz_mindlin_lanes(
                &LawLanes::<F64x2>::load(&[&la, &lb]),
                V3::load(&[ca.normal, cb.normal]),
                F64x2::load(&[ca.overlap, cb.overlap]),
                V3::load(&[ca.relative_velocity, cb.relative_velocity]),
                F64x2::load(&[ca.r_eff, cb.r_eff]),
                F64x2::load(&[ca.reduced_mass, cb.reduced_mass]),
                Some(&mut xi),
                F64x2::splat(dt),
            );
            let (mut n, mut t, mut s) = ([DVec3::ZERO; 2], [DVec3::ZERO; 2], [DVec3::ZERO; 2]);
            f_n.store(&mut n);
            f_t.store(&mut t);
            xi.store(&mut s);
            let bits = |v: DVec3| v.to_array().map(f64::to_bits);
            for (k, f) in [fa, fb].iter().enumerate() {
                prop_assert_eq!(bits(n[k]), bits(f.normal));
                prop_assert_eq!(bits(t[k]), bits(f.tangential));
                prop_assert_eq!(bits(s[k]), bits(scalar[k]));
            }
        }
    }

    #[test]
    fn the_cases_cover_sliding_sticking_and_every_spring() {
        // The property above is only as good as its cases: both Coulomb branches and
        // the three spring kinds occur.
        let v = [0.5; 16];
        let mut slid = [false; 2];
        for kind in 0..9u8 {
            let (law, c, s) = case(&v, kind);
            let mut xi = s;
            let f = hertz_mindlin_force(&law, &c, Some(&mut xi), 1e-5);
            let limit = law.friction * f.normal.length();
            slid[(f.tangential.length() >= limit * (1.0 - 1e-12)) as usize] = true;
        }
        assert_eq!(slid, [true, true]);
    }
}
