//! The tangential slot: the spring (Mindlin's or a linear one), its history carried in
//! the contact plane, and Coulomb's limit. Each normal law has its native spring
//! ([`NormalLaw::tangential`]); [`HertzLinear`] and [`HookeMindlin`] cross them.

use super::{Hertz, Hooke, LawLanes, NormalLaw};
use crate::lanes::{choose, Real, V3};
use glam::DVec3;

/// k_t = 8 · G · √(R_e δ_n), N/m.
#[inline(always)]
pub fn mindlin_tangential_stiffness<T: Real>(shear: T, sqrt_rd: T) -> T {
    T::splat(8.0) * shear * sqrt_rd
}

/// γ_t/γ_n of Mindlin's spring, √(4 G/Y) = √(S_t/S_n) with S_t = 8 G √(R_e δ) and
/// S_n = 2 Y √(R_e δ) (the same √(R_e δ) in both, so γ_t needs no second square root).
#[inline]
pub fn mindlin_damping_ratio(shear: f64, youngs: f64) -> f64 {
    libm::sqrt(4.0 * shear / youngs)
}

/// Hertz's normal spring with a linear tangential one: k_t the pair's constant
/// ([`crate::material::PairLaw::tangential_stiffness`]), γ_t = √(4 G*/Y*) · γ_n as
/// Hertz–Mindlin's (LAMMPS' `linear_history` with x_γt = √(4 G*/Y*)).
#[derive(Clone, Copy, Debug)]
pub struct HertzLinear;

impl NormalLaw for HertzLinear {
    const LINEAR: bool = false;
    #[inline(always)]
    fn springs<T: Real>(law: &LawLanes<T>, r_eff: T, overlap: T) -> (T, T) {
        Hertz::springs(law, r_eff, overlap)
    }
    #[inline(always)]
    fn tangential<T: Real>(law: &LawLanes<T>, _kn: T, gn: T, _r_eff: T, _overlap: T) -> (T, T) {
        (law.tangential_stiffness, gn * law.damping_ratio)
    }
}

/// Hooke's normal spring with Mindlin's tangential one: k_t = 8 G* √(R_e δ),
/// γ_t = √(4 G*/Y*) · γ_n (the ratio of Mindlin's damping to Hertz's, kept with Hooke's
/// γ_n).
#[derive(Clone, Copy, Debug)]
pub struct HookeMindlin;

impl NormalLaw for HookeMindlin {
    const LINEAR: bool = true;
    #[inline(always)]
    fn springs<T: Real>(law: &LawLanes<T>, r_eff: T, overlap: T) -> (T, T) {
        Hooke::springs(law, r_eff, overlap)
    }
    #[inline(always)]
    fn tangential<T: Real>(law: &LawLanes<T>, _kn: T, gn: T, r_eff: T, overlap: T) -> (T, T) {
        (
            mindlin_tangential_stiffness(law.shear, (r_eff * overlap).sqrt()),
            gn * law.damping_ratio,
        )
    }
}

/// Turn the tangential spring ξ into the plane orthogonal to n̂, keeping |ξ|
/// (the contact frame turns as the particles roll).
#[inline(always)]
pub fn rotate_spring_to_plane(xi: DVec3, n: DVec3) -> DVec3 {
    rotate_in_plane(V3::from(xi), V3::from(n)).into()
}

/// [`rotate_spring_to_plane`] over lanes: a zero spring stays zero, a spring along n̂
/// becomes its (zero) projection.
#[inline(always)]
pub fn rotate_in_plane<T: Real>(xi: V3<T>, n: V3<T>) -> V3<T> {
    let zero = T::splat(0.0);
    let old2 = xi.dot(xi);
    choose!(T, old2.eq(zero), xi, {
        let projected = xi - n.scale(xi.dot(n));
        let new2 = projected.dot(projected);
        choose!(
            T,
            new2.eq(zero),
            projected,
            projected.scale((old2 / new2).sqrt()),
        )
    })
}

/// Coulomb: if |F_t| > μ|F_n|, scale F_t to μ|F_n|. Returns the (possibly) truncated
/// force and whether it slid.
#[inline(always)]
pub fn coulomb_truncate(ft: DVec3, friction: f64, fn_magnitude: f64) -> (DVec3, bool) {
    let (ft, slid) = coulomb_limit(V3::from(ft), friction, fn_magnitude);
    (ft.into(), slid)
}

/// [`coulomb_truncate`] over lanes; the mask says which lanes slid.
#[inline(always)]
pub fn coulomb_limit<T: Real>(ft: V3<T>, friction: T, fn_magnitude: T) -> (V3<T>, T::Mask) {
    let limit = friction * fn_magnitude;
    let ft2 = ft.dot(ft);
    let slid = ft2.gt(limit * limit);
    (choose!(T, slid, ft.scale(limit / ft2.sqrt()), ft), slid)
}
