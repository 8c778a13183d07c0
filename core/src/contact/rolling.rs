//! The rolling slot: resistance to rolling, a pure couple on the two particles of a
//! contact. Constant directional torque (Zhou et al., Physica A 269, 1999; LIGGGHTS
//! `rolling_friction cdt`): M_i = −μ_r F_el R_e ŵ_⊥, where F_el = k_n δ is the elastic
//! normal force, w = ω_i − ω_j (for a wall, ω_i − Ω_wall) the relative angular velocity,
//! ŵ = w/|w| and ŵ_⊥ = ŵ − (ŵ·n̂) n̂ its rolling part (the twist about n̂ is not resisted);
//! j receives −M_i. No history: the couple is a function of the state.
//!
//! Elastic–plastic spring (Ai et al., Powder Technol. 206, 2011, model C without its
//! dashpot; LIGGGHTS `rolling_friction epsd2`): a torque M carried from step to step,
//! M ← M + k_r w_⊥ Δt with k_r = k_t R_e² (k_t the contact's tangential stiffness), then
//! |M| ≤ μ_r |F_n| R_e (F_n the normal law's force, elastic and damping). i receives −M,
//! j +M. M is the contact's rolling history: it starts at zero with the contact, ends with
//! it, and is not turned with the contact plane (as in LIGGGHTS).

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

/// The EPSD2 rolling spring for T::LANES contacts: the torque M after this step from
/// `held` (the contact's M at the last step, zero for a new contact), the relative
/// angular velocity w, k_t, |F_n| and R_e per lane. i receives −M and j +M.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rolling_spring<T: Real>(
    law: &LawLanes<T>,
    n: V3<T>,
    r_eff: T,
    tangential_stiffness: T,
    normal_magnitude: T,
    w: V3<T>,
    held: V3<T>,
    dt: T,
) -> V3<T> {
    let w_roll = w - n.scale(w.dot(n));
    let kr = tangential_stiffness * r_eff * r_eff;
    let trial = held + w_roll.scale(dt * kr);
    let limit = normal_magnitude.abs() * r_eff * law.rolling_friction;
    let m2 = trial.dot(trial);
    choose!(
        T,
        m2.gt(limit * limit),
        trial.scale(limit / m2.sqrt()),
        trial
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::PairLaw;

    /// The torque–rotation loop of one contact turned back and forth through ±θ_a at a
    /// constant rate: elastic at k_r = k_t R_e² from each reversal, plastic at
    /// μ_r |F_n| R_e, and the loop's area 4 M_p (θ_a − M_p/k_r) — the work of an
    /// elastic–perfectly-plastic spring.
    #[test]
    fn the_spring_loads_at_k_r_yields_at_the_limit_and_closes_its_loop() {
        let mut law = PairLaw::new(3e7, 1e6, 0.9, 0.5);
        law.rolling_friction = 0.3;
        let lanes = LawLanes::<f64>::from_array([&law; 4]);
        let n = V3::from(DVec3::Z);
        let (r_eff, kt, f_n) = (2.9e-3, 150.0, 0.02);
        let (kr, mp) = (kt * r_eff * r_eff, 0.3 * f_n * r_eff);
        let theta_y = mp / kr;
        let theta_a = 4.0 * theta_y;
        // 4000 steps a quarter cycle.
        let dt = 1e-5;
        let rate = theta_a / (4000.0 * dt);
        let (mut m, mut theta) = (DVec3::ZERO, 0.0f64);
        let (mut work, mut slope_err, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        let mut from = (0.0, 0.0); // (θ, M) at the last reversal
        let mut sign = 1.0;
        for step in 0..20_000 {
            if step % 8000 == 4000 {
                sign = -sign;
                from = (theta, m.y);
            }
            // Turning about +y (a sphere rolling along +x).
            let w = DVec3::new(0.0, sign * rate, 0.0);
            let before = m.y;
            let next = rolling_spring(&lanes, n, r_eff, kt, -f_n, V3::from(w), V3::from(m), dt);
            m = next.into();
            theta += sign * rate * dt;
            work += 0.5 * (before + m.y) * sign * rate * dt;
            if m.length() > peak {
                peak = m.length();
            }
            // Elastic from the last reversal until the torque reaches the limit.
            if (m.y.abs() - mp).abs() > 1e-12 * mp {
                let expected = from.1 + kr * (theta - from.0);
                let e = (m.y - expected).abs() / mp;
                if e > slope_err {
                    slope_err = e;
                }
            }
            assert_eq!((m.x, m.z), (0.0, 0.0), "the couple stays about +y");
        }
        assert!(slope_err < 1e-9, "elastic branches off k_r by {slope_err}");
        assert!((peak - mp).abs() <= 1e-12 * mp, "peak {peak} vs M_p {mp}");
        // The first loading (a quarter cycle, to θ_a), then one full cycle (steps 4000 to
        // 20 000), which ends where it began: the work is the first loading's and the
        // loop's area.
        let loop_area = 4.0 * mp * (theta_a - theta_y);
        let first_loading = 0.5 * mp * theta_y + mp * (theta_a - theta_y);
        let expected = first_loading + loop_area;
        assert!(
            (work - expected).abs() < 1e-4 * expected,
            "work {work} vs {expected}"
        );
        // Twist about n̂ is not resisted.
        let twist = rolling_spring(
            &lanes,
            n,
            r_eff,
            kt,
            f_n,
            V3::from(DVec3::new(0.0, 0.0, 5.0)),
            V3::from(DVec3::ZERO),
            dt,
        );
        assert_eq!(DVec3::from(twist), DVec3::ZERO);
    }
}
