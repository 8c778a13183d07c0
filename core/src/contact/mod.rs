//! The contact law, one function per equation: the [`normal`] slot (the seed paper's
//! Hertz spring, §II, or Hooke's linear one), [`tangential`] (Mindlin's spring with
//! history: k_t a fixed ratio of k_n), [`damping`] (the restitution form of each normal
//! law) and the [`mixing`] of two materials; this file combines them into the force of
//! one contact, compiled for one normal law ([`NormalLaw`]).
//!
//! Conventions: n̂ is the unit normal from particle j (or the wall) to particle i;
//! δ > 0 the overlap; v_c the velocity of i relative to j at the contact point; the
//! returned force acts on i (j receives its negative). The paper writes
//! m* = (m_i+m_j)/(m_i m_j); the damping uses its inverse, the reduced mass
//! m_r = m_i m_j/(m_i+m_j), which is what makes e_n the restitution coefficient.

pub mod cohesion;
pub mod damping;
pub mod mixing;
pub mod normal;
pub mod rolling;
pub mod spec;
pub mod tangential;

pub use cohesion::{
    concave_peak_and_zero, pair_contact_area, sjkr_attraction, sjkr_hertz_rest_overlap,
    sjkr_hertz_tension, wall_contact_area,
};
pub use damping::{
    damping_beta, damping_coefficient, hertz_damping_factor, hooke_damping_factor,
    normal_damping_stiffness,
};
pub use mixing::{effective_shear, effective_youngs};
pub use normal::{
    hertz_elastic_energy, hertz_normal_stiffness, hooke_contact_time, hooke_elastic_energy, Hertz,
    Hooke, NormalLaw,
};
pub use rolling::{rolling_couple, rolling_spring};
pub use spec::{CohesionModel, ContactLaw, NormalModel, RollingModel, TangentialModel};
pub use tangential::{
    coulomb_truncate, mindlin_damping_ratio, mindlin_tangential_stiffness, rotate_spring_to_plane,
    HertzLinear, HookeMindlin,
};

use crate::lanes::{choose, Real, V3};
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

/// Force on i from one Hertz–Mindlin contact (the seed paper's law):
/// [`contact_force`] with [`Hertz`].
#[inline(always)]
pub fn hertz_mindlin_force(
    law: &PairLaw,
    c: &ContactPoint,
    spring: Option<&mut DVec3>,
    dt: f64,
) -> ContactForce {
    contact_force::<Hertz>(law, c, spring, dt)
}

/// Force on i from one contact under the normal law `N`. `spring` is the tangential
/// history ξ (updated in place), `None` when friction is not modelled. `dt` advances ξ
/// by v_t·dt.
#[inline(always)]
pub fn contact_force<N: NormalLaw>(
    law: &PairLaw,
    c: &ContactPoint,
    spring: Option<&mut DVec3>,
    dt: f64,
) -> ContactForce {
    let p = contact_parts_of::<N>(law, c, spring, dt);
    ContactForce {
        normal: p.normal.into(),
        tangential: p.tangential.into(),
    }
}

/// [`contact_parts`] for one contact (`spring` updated in place, `None` without
/// friction): the law of [`contact_force`] with the scalars a sub-model reads.
#[inline(always)]
pub fn contact_parts_of<N: NormalLaw>(
    law: &PairLaw,
    c: &ContactPoint,
    spring: Option<&mut DVec3>,
    dt: f64,
) -> ContactParts<f64> {
    let mut xi = spring.as_deref().map(|xi| V3::from(*xi));
    let p = contact_parts::<N, f64>(
        &LawLanes::from_array([law; 4]),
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
    p
}

/// The constants of [`PairLaw`] that the force needs, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct LawLanes<T> {
    /// Y*, Pa.
    pub youngs: T,
    /// G*, Pa (read only by [`HookeMindlin`]).
    pub shear: T,
    /// k_n of the linear law, N/m (read only by [`Hooke`]).
    pub stiffness: T,
    /// k_t of the linear tangential spring under Hertz, N/m (read only by [`HertzLinear`]).
    pub tangential_stiffness: T,
    /// μ_r of the rolling couple (read only by [`rolling_couple`]).
    pub rolling_friction: T,
    /// k_c of the cohesion, J/m³ (read only where cohesion is modelled).
    pub cohesion: T,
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
    /// Lane l from `laws[l]` (the lanes past `T::LANES` are not read). Written out, not
    /// through a closure, so that it inlines into AVX code.
    #[inline(always)]
    pub fn from_array(l: [&PairLaw; 4]) -> Self {
        macro_rules! field {
            ($f:ident) => {
                T::from_array([l[0].$f, l[1].$f, l[2].$f, l[3].$f])
            };
        }
        Self {
            youngs: field!(youngs),
            shear: field!(shear),
            stiffness: field!(stiffness),
            tangential_stiffness: field!(tangential_stiffness),
            rolling_friction: field!(rolling_friction),
            cohesion: field!(cohesion),
            damping_factor: field!(damping_factor),
            friction: field!(friction),
            stiffness_ratio: field!(stiffness_ratio),
            damping_ratio: field!(damping_ratio),
        }
    }
}

/// What [`contact_parts`] gives: the two forces and the scalars a sub-model built on
/// them reads (the rolling spring's stiffness and limit, [`rolling::rolling_spring`]).
#[derive(Clone, Copy, Debug)]
pub struct ContactParts<T> {
    /// (k_n δ − γ_n v_n) n̂ on i.
    pub normal: V3<T>,
    /// The Coulomb-limited tangential force on i (zero without a spring).
    pub tangential: V3<T>,
    /// k_n δ − γ_n v_n, N (what multiplies n̂).
    pub normal_magnitude: T,
    /// k_t, N/m (k_n · the law's ratio, also without a spring).
    pub tangential_stiffness: T,
}

/// The law over lanes: the forces on i for T::LANES contacts at once, each lane with the
/// bits [`contact_force`] gives it alone ([`crate::lanes`]), with the normal force's
/// scalar and k_t beside them. n̂, δ, v_c, R_e and m_r as in [`ContactPoint`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn contact_parts<N: NormalLaw, T: Real>(
    law: &LawLanes<T>,
    n: V3<T>,
    overlap: T,
    relative_velocity: V3<T>,
    r_eff: T,
    reduced_mass: T,
    spring: Option<&mut V3<T>>,
    dt: T,
) -> ContactParts<T> {
    let (kn, s) = N::springs(law, r_eff, overlap);
    let vn = relative_velocity.dot(n);
    let gn = damping_coefficient(law.damping_factor, s, reduced_mass);
    let fn_scalar = kn * overlap - gn * vn;
    let f_normal = n.scale(fn_scalar);
    let zero = T::splat(0.0);
    let Some(xi) = spring else {
        return ContactParts {
            normal: f_normal,
            tangential: V3::new(zero, zero, zero),
            normal_magnitude: fn_scalar,
            tangential_stiffness: N::tangential(law, kn, gn, r_eff, overlap).0,
        };
    };
    let vt = relative_velocity - n.scale(vn);
    // Hertz: k_t = 8 G √(R_e δ) = k_n · 6G/Y and γ_t = 2√(5/6)(−β)√(S_t m_r) = γ_n · √(4G/Y):
    // the same quantities as `mindlin_tangential_stiffness` and `damping_coefficient`,
    // without a second square root. Hooke: k_t = k_n · ratio, γ_t = γ_n · √ratio. The
    // crossed laws: `tangential`.
    let (kt, gt) = N::tangential(law, kn, gn, r_eff, overlap);
    let spring_now = tangential::rotate_in_plane(*xi, n) + vt.scale(dt);
    let trial = -spring_now.scale(kt) - vt.scale(gt);
    let (ft, slid) = tangential::coulomb_limit(trial, law.friction, fn_scalar.abs());
    // At the Coulomb limit the spring is reset so that −k_t ξ − γ_t v_t = F_t holds.
    *xi = choose!(
        T,
        slid,
        choose!(
            T,
            kt.gt(zero),
            (-(ft + vt.scale(gt))).scale(T::splat(1.0) / kt),
            V3::new(zero, zero, zero),
        ),
        spring_now,
    );
    ContactParts {
        normal: f_normal,
        tangential: ft,
        normal_magnitude: fn_scalar,
        tangential_stiffness: kt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;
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
    /// general; friction from almost none (slides) to large (sticks); the Hertz law or,
    /// with `linear`, Hooke's with k_n from 1e2 to 1e7 N/m.
    fn case(v: &[f64; 16], kind: u8, linear: bool) -> (PairLaw, ContactPoint, DVec3) {
        let (e, mu) = (
            0.3 + 0.69 * v[2].abs(),
            [1e-3, 0.5, 5.0][(kind / 3 % 3) as usize],
        );
        let law = if linear {
            PairLaw::hooke(
                libm::pow(10.0, 2.0 + 5.0 * v[0].abs()),
                0.1 + v[1].abs(),
                e,
                mu,
            )
        } else {
            PairLaw::new(3e6 + v[0].abs() * 3e9, 1e5 + v[1].abs() * 1e9, e, mu)
        };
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

    /// Each contact's (normal, tangential, new spring) through the lane law, `T::LANES`
    /// contacts at once.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn through_lanes<N: NormalLaw, T: Real>(
        cases: &[(PairLaw, ContactPoint, DVec3)],
        dt: f64,
    ) -> Vec<[DVec3; 3]> {
        let n = cases.len();
        // Lane l is case l; a short group repeats its last case in the spare lanes.
        let at = |l: usize| &cases[l.min(n - 1)];
        let field =
            |f: fn(&ContactPoint) -> f64| T::from_array(core::array::from_fn(|l| f(&at(l).1)));
        let vec = |f: fn(&(PairLaw, ContactPoint, DVec3)) -> DVec3| {
            V3::<T>::from_array(core::array::from_fn(|l| f(at(l))))
        };
        let mut xi = vec(|c| c.2);
        let p = contact_parts::<N, T>(
            &LawLanes::<T>::from_array(core::array::from_fn(|l| &at(l).0)),
            vec(|c| c.1.normal),
            field(|c| c.overlap),
            vec(|c| c.1.relative_velocity),
            field(|c| c.r_eff),
            field(|c| c.reduced_mass),
            Some(&mut xi),
            T::splat(dt),
        );
        let (a, b, s) = (p.normal.to_array(), p.tangential.to_array(), xi.to_array());
        (0..n).map(|k| [a[k], b[k], s[k]]).collect()
    }

    /// [`through_lanes`] in four AVX lanes, compiled for AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn through_avx<N: NormalLaw>(
        cases: &[(PairLaw, ContactPoint, DVec3)],
        dt: f64,
    ) -> Vec<[DVec3; 3]> {
        through_lanes::<N, crate::lanes::F64x4>(cases, dt)
    }

    /// Each contact through the scalar law and through two and four lanes: the same bits.
    #[cfg(target_arch = "x86_64")]
    fn lanes_match_scalar<N: NormalLaw>(
        cases: &[(PairLaw, ContactPoint, DVec3)],
        dt: f64,
    ) -> Result<(), TestCaseError> {
        let scalar: Vec<[DVec3; 3]> = cases
            .iter()
            .map(|(law, c, s)| {
                let mut xi = *s;
                let f = contact_force::<N>(law, c, Some(&mut xi), dt);
                [f.normal, f.tangential, xi]
            })
            .collect();
        let bits = |v: &[DVec3; 3]| v.map(|v| v.to_array().map(f64::to_bits));
        let two: Vec<_> = cases
            .chunks(2)
            .flat_map(|c| through_lanes::<N, crate::lanes::F64x2>(c, dt))
            .collect();
        for k in 0..cases.len() {
            prop_assert_eq!(bits(&two[k]), bits(&scalar[k]), "two lanes, contact {}", k);
        }
        if crate::lanes::avx_available() {
            // SAFETY: the processor has AVX (checked just above).
            let four = unsafe { through_avx::<N>(cases, dt) };
            for k in 0..cases.len() {
                prop_assert_eq!(
                    bits(&four[k]),
                    bits(&scalar[k]),
                    "four lanes, contact {}",
                    k
                );
            }
        }
        Ok(())
    }

    #[cfg(target_arch = "x86_64")]
    proptest! {
        #[test]
        fn lanes_give_each_contact_its_scalar_bits(
            v in proptest::array::uniform4(proptest::array::uniform16(-1.0f64..1.0)),
            kinds in proptest::array::uniform4(0u8..9),
            dt in 1e-7f64..1e-4,
        ) {
            let hertz: Vec<_> = (0..4).map(|k| case(&v[k], kinds[k], false)).collect();
            lanes_match_scalar::<Hertz>(&hertz, dt)?;
            let hooke: Vec<_> = (0..4).map(|k| case(&v[k], kinds[k], true)).collect();
            lanes_match_scalar::<Hooke>(&hooke, dt)?;
        }
    }

    #[test]
    fn the_cases_cover_sliding_sticking_and_every_spring() {
        // The property above is only as good as its cases: both Coulomb branches and
        // the three spring kinds occur.
        let v = [0.5; 16];
        let mut slid = [false; 2];
        for linear in [false, true] {
            for kind in 0..9u8 {
                let (law, c, s) = case(&v, kind, linear);
                let mut xi = s;
                let f = if linear {
                    contact_force::<Hooke>(&law, &c, Some(&mut xi), 1e-5)
                } else {
                    hertz_mindlin_force(&law, &c, Some(&mut xi), 1e-5)
                };
                let limit = law.friction * f.normal.length();
                slid[(f.tangential.length() >= limit * (1.0 - 1e-12)) as usize] = true;
            }
            assert_eq!(slid, [true, true], "linear: {linear}");
            slid = [false; 2];
        }
    }
}
