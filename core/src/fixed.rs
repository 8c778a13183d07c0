//! Fixed-point lattices and the few conversions between them and f64.
//!
//! * positions: `i64` on a lattice of 2^-52 m (±2048 m range, 2.2e-16 m resolution);
//! * forces and torques: `i64` in units of 2^-k N and 2^-k' N·m that the [`Plan`] chooses
//!   for each scene ([`Units`]): as fine as the scene's largest momentum allows.
//!
//! Integer sums are associative, so forces summed in any contact order give the same
//! bits (determinism contract, rule 2). Every conversion here is either exact or a
//! correctly rounded IEEE operation, so it gives the same bits on every platform.

/// Bits of fraction in the position lattice.
pub const POS_BITS: i32 = 52;
/// Lattice steps per metre, 2^52.
pub const POS_SCALE: f64 = 4_503_599_627_370_496.0;
/// Metres per lattice step, 2^-52.
pub const POS_UNIT: f64 = 1.0 / POS_SCALE;
/// Largest |coordinate| a scene may use, m (leaves headroom below 2^11 m).
pub const POS_LIMIT_M: f64 = 2000.0;
/// One contact contributes less than 2^58 force (or torque) units, so 32 contributions at
/// that limit still fit an `i64` sum; the sums are checked for overflow all the same.
pub const CONTRIBUTION_BITS: i32 = 58;
/// The largest momentum a scene is sized for (its heaviest particle at
/// [`VELOCITY_HEADROOM`] × its impact velocity) is at most 2^61 momentum units: at least 4× below
/// where an `i64` wraps (a half kick that would wrap stops the run instead).
pub const MOMENTUM_BITS: i32 = 61;
/// How many times the scene's `impact_velocity` its heaviest particle may reach (and
/// 4 × [`VELOCITY_HEADROOM`] × impact_velocity / r_min its spin) within the momentum range.
pub const VELOCITY_HEADROOM: f64 = 64.0;
/// The force unit may be at most 2^-16 of the lightest particle's weight (the Plan refuses
/// a scene whose range would need coarser units).
pub const WEIGHT_RESOLUTION_BITS: i32 = 16;

/// The integer units of force and torque for one scene: 2^-`force_bits` N and
/// 2^-`torque_bits` N·m. A half kick adds a force sum to the momentum as an integer, so
/// the momentum unit is the force unit × Δt/2 (and the same for torque and angular
/// momentum). The [`Plan`](crate::plan::Plan) chooses the finest units whose range still
/// holds the scene's largest momentum ([`Units::for_scene`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Units {
    /// Force units per newton, log2.
    pub force_bits: i32,
    /// Torque units per N·m, log2.
    pub torque_bits: i32,
}

/// floor(log2 x) of a positive normal f64, from its exponent bits (exact everywhere).
fn floor_log2(x: f64) -> i32 {
    ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023
}

impl Units {
    /// The finest units in which `momentum` (kg·m/s) and `angular_momentum` (kg·m²/s)
    /// are at most 2^[`MOMENTUM_BITS`] momentum units at time step `dt`: 2^k ≤
    /// 2^61·(Δt/2)/p, the largest such k. All three must be finite and > 0.
    pub fn for_scene(momentum: f64, angular_momentum: f64, dt: f64) -> Units {
        let bits = |p: f64| {
            let x = pow2(MOMENTUM_BITS) * (0.5 * dt) / p;
            if x.is_normal() {
                floor_log2(x).clamp(-900, 900)
            } else if x > 1.0 {
                900
            } else {
                -900
            }
        };
        Units {
            force_bits: bits(momentum),
            torque_bits: bits(angular_momentum),
        }
    }
    /// Force units per N.
    pub fn force_scale(&self) -> f64 {
        pow2(self.force_bits)
    }
    /// N per force unit.
    pub fn force_unit(&self) -> f64 {
        pow2(-self.force_bits)
    }
    /// Torque units per N·m.
    pub fn torque_scale(&self) -> f64 {
        pow2(self.torque_bits)
    }
    /// N·m per torque unit.
    pub fn torque_unit(&self) -> f64 {
        pow2(-self.torque_bits)
    }
    /// Largest force one contact may contribute, N.
    pub fn force_limit(&self) -> f64 {
        pow2(CONTRIBUTION_BITS - self.force_bits)
    }
    /// Largest torque one contact may contribute, N·m.
    pub fn torque_limit(&self) -> f64 {
        pow2(CONTRIBUTION_BITS - self.torque_bits)
    }
    /// A force in N → force units, truncated towards zero; `None` if non-finite or not
    /// below [`Units::force_limit`].
    #[inline(always)]
    pub fn force(&self, f: f64) -> Option<i64> {
        to_units(f, self.force_scale(), self.force_limit())
    }
    /// A torque in N·m → torque units, truncated towards zero; `None` if non-finite or
    /// not below [`Units::torque_limit`].
    #[inline(always)]
    pub fn torque(&self, t: f64) -> Option<i64> {
        to_units(t, self.torque_scale(), self.torque_limit())
    }
}

/// trunc(x·scale) for a power-of-two scale, if |x| < limit ≤ 2^63/scale: the product is
/// exact and one IEEE truncation gives the integer.
#[inline(always)]
fn to_units(x: f64, scale: f64, limit: f64) -> Option<i64> {
    if x.abs() < limit {
        // SAFETY: |x·scale| < limit·scale ≤ 2^58 and x is finite (NaN fails the test
        // above), where the unchecked conversion is the plain IEEE truncation.
        Some(unsafe { (x * scale).to_int_unchecked() })
    } else {
        None
    }
}

/// Largest displacement in one step, lattice steps (2^50 = 0.25 m).
pub const STEP_LIMIT: f64 = 1_125_899_906_842_624.0;

/// Square root, correctly rounded on every platform (IEEE 754 requires it).
///
/// On x86_64 this is the SSE2 `sqrtsd` through its intrinsic, which the compiler knows
/// and encodes to match the surrounding code. The pinned libm's x86 version is an inline
/// `asm!` block in the legacy SSE encoding: opaque to the optimiser, and with
/// `-C target-cpu=native` (AVX code around it) each one pays an SSE/AVX transition,
/// which made the whole step 5× slower (measured). Elsewhere: the pinned libm, whose
/// `sqrt` is correctly rounded in software or hardware. Same bits either way.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_mm_cvtsd_f64, _mm_set_sd, _mm_sqrt_pd};
        // SAFETY: SSE2 is part of the x86_64 baseline; the intrinsic has no side effects.
        unsafe { _mm_cvtsd_f64(_mm_sqrt_pd(_mm_set_sd(x))) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        libm::sqrt(x)
    }
}

/// Metres → lattice steps, rounded to nearest. `None` outside ±[`POS_LIMIT_M`] or non-finite.
pub fn metres_to_lattice(x: f64) -> Option<i64> {
    if !(x.abs() <= POS_LIMIT_M) {
        return None;
    }
    Some(libm::round(x * POS_SCALE) as i64)
}

/// Lattice steps → metres (exact for |steps| < 2^53, correctly rounded above).
#[inline(always)]
pub fn lattice_to_metres(steps: i64) -> f64 {
    steps as f64 * POS_UNIT
}

/// Round a value with |x| < 2^51 to the nearest integer (ties to even), using only an
/// IEEE add: identical on every platform and fast on all of them. x + 1.5·2^52 lies in
/// [2^52, 2^53), where the spacing is 1, so the add rounds x to an integer and the low
/// bits of the sum are that integer's offset from 1.5·2^52 (read as an integer, no
/// float → integer conversion). Outside |x| < 2^51 the result is meaningless.
#[inline(always)]
pub fn round_small(x: f64) -> i64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    ((x + MAGIC).to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64)
}

/// 2^k as an f64 for |k| < 1023 (exact; evaluated at compile time for constants).
#[inline(always)]
const fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn round_small_is_nearest(x in -1.0e15f64..1.0e15) {
            let r = round_small(x);
            prop_assert!((r as f64 - x).abs() <= 0.5);
        }
    }

    proptest! {
        #[test]
        fn a_force_converts_to_its_truncated_multiple_of_the_unit(
            x in -1.0e3f64..1.0e3,
            bits in 20i32..50,
        ) {
            let u = Units { force_bits: bits, torque_bits: bits + 8 };
            let scale = pow2(bits);
            if x.abs() < u.force_limit() {
                prop_assert_eq!(u.force(x), Some((x * scale) as i64));
            } else {
                prop_assert_eq!(u.force(x), None);
            }
            let t = x * 1e-3;
            if t.abs() < u.torque_limit() {
                prop_assert_eq!(u.torque(t), Some((t * scale * 256.0) as i64));
            }
        }

        #[test]
        fn the_scene_momentum_fits_in_the_finest_units_that_hold_it(
            p in 1.0e-12f64..1.0e3,
            l in 1.0e-18f64..1.0,
            dt in 1.0e-9f64..1.0e-3,
        ) {
            let u = Units::for_scene(p, l, dt);
            let in_units = |p: f64, bits: i32| p / (pow2(-bits) * 0.5 * dt);
            let max = pow2(MOMENTUM_BITS);
            prop_assert!(in_units(p, u.force_bits) <= max);
            prop_assert!(in_units(p, u.force_bits + 1) > max);
            prop_assert!(in_units(l, u.torque_bits) <= max);
            prop_assert!(in_units(l, u.torque_bits + 1) > max);
        }
    }

    #[test]
    fn lattice_round_trip() {
        let x = 0.123_456_789;
        let s = metres_to_lattice(x).unwrap();
        assert!((lattice_to_metres(s) - x).abs() <= POS_UNIT);
        assert_eq!(metres_to_lattice(f64::NAN), None);
        assert_eq!(metres_to_lattice(3000.0), None);
    }

    #[test]
    fn force_limits() {
        let u = Units {
            force_bits: 40,
            torque_bits: 50,
        };
        assert_eq!(u.force(f64::NAN), None);
        assert_eq!(u.force(f64::INFINITY), None);
        assert_eq!(u.force(1.0), Some(1i64 << 40));
        assert_eq!(u.force(-0.5), Some(-(1i64 << 39)));
        assert_eq!(u.force_limit(), pow2(18));
        assert_eq!(u.force(pow2(18)), None);
        assert_eq!(
            u.force(pow2(18) * (1.0 - f64::EPSILON)),
            Some((1i64 << 58) - (1 << 6))
        );
        assert_eq!(u.torque(1.0), Some(1i64 << 50));
        assert_eq!(u.torque_limit(), 256.0);
    }
}
