//! The rolling slot: resistance to rolling, a pure couple on the two particles of a
//! contact. Constant directional torque (Zhou et al., Physica A 269, 1999; LIGGGHTS
//! `rolling_friction cdt`): M_i = −μ_r F_el R_e ŵ_⊥, where F_el = k_n δ is the elastic
//! normal force, w = ω_i − ω_j (for a wall, ω_i − Ω_wall) the relative angular velocity,
//! ŵ = w/|w| and ŵ_⊥ = ŵ − (ŵ·n̂) n̂ its rolling part (the twist about n̂ is not resisted);
//! j receives −M_i. No history: the couple is a function of the state.

use super::{LawLanes, NormalLaw};
use crate::lanes::{choose, Real, V3};
use glam::DVec3;

/// The CDT couple on i for T::LANES contacts (n̂, δ, R_e and w per lane); zero where
/// w = 0.
#[inline(always)]
pub fn rolling_couple<N: NormalLaw, T: Real>(
    law: &LawLanes<T>,
    n: V3<T>,
    overlap: T,
    r_eff: T,
    w: V3<T>,
) -> V3<T> {
    let (kn, _) = N::springs(law, r_eff, overlap);
    let w2 = w.dot(w);
    choose!(
        T,
        w2.gt(T::splat(0.0)),
        {
            let m = w.scale(law.rolling_friction * kn * overlap * r_eff / w2.sqrt());
            -(m - n.scale(m.dot(n)))
        },
        V3::splat(DVec3::ZERO)
    )
}
