//! Fixed-point lattices and the few conversions between them and f64.
//!
//! * positions: `i64` on a lattice of 2^-52 m (±2048 m range, 2.2e-16 m resolution);
//! * forces: `i128` in units of 2^-64 N;
//! * torques: `i128` in units of 2^-80 N·m.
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
/// Force units per newton, 2^64.
pub const FORCE_SCALE: f64 = 18_446_744_073_709_551_616.0;
/// Newtons per force unit, 2^-64.
pub const FORCE_UNIT: f64 = 1.0 / FORCE_SCALE;
/// Torque units per N·m, 2^80.
pub const TORQUE_SCALE: f64 = 1_208_925_819_614_629_174_706_176.0;
/// N·m per torque unit, 2^-80.
pub const TORQUE_UNIT: f64 = 1.0 / TORQUE_SCALE;
/// Largest force one contact may contribute, N (2^39 ≈ 5.5e11 N). With at most 2^24
/// contacts on a particle the i128 sum cannot wrap.
pub const FORCE_LIMIT: f64 = 549_755_813_888.0;
/// Largest torque one contact may contribute, N·m (2^31 ≈ 2.1e9 N·m).
pub const TORQUE_LIMIT: f64 = 2_147_483_648.0;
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
/// IEEE add and subtract: identical on every platform and fast on all of them.
#[inline(always)]
pub fn round_small(x: f64) -> i64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    ((x + MAGIC) - MAGIC) as i64
}

/// Truncate a finite f64 with |x| < 2^126 towards zero into an i128.
///
/// Equal to `x as i128` for those inputs, written with integer operations on the bit
/// pattern because the generic saturating conversion is a slow library call on most
/// targets and this one sits in the contact loop.
#[inline(always)]
pub fn trunc_i128(x: f64) -> i128 {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased < 1023 {
        return 0;
    }
    let mantissa = ((bits & ((1u64 << 52) - 1)) | (1u64 << 52)) as i128;
    let shift = biased - 1075;
    let magnitude = if shift >= 0 {
        mantissa << shift
    } else {
        mantissa >> (-shift)
    };
    if bits >> 63 != 0 {
        -magnitude
    } else {
        magnitude
    }
}

/// trunc(x · 2^(HI + LO)) as i128 for |x| < 2^(63 − HI), branch-free, from two
/// hardware f64 → i64 truncations: hi = trunc(x·2^HI); the remainder x·2^HI − hi is
/// exact (it is the fractional part), has the sign of x, and trunc(remainder·2^LO)
/// supplies the low bits. Equal to `trunc_i128(x * 2^(HI+LO))` (tested).
#[inline(always)]
///
/// # Safety contract
/// Callers must check |x| < 2^(63 − HI) and x finite first (both callers here do).
fn split_trunc_i128<const HI: i32, const LO: i32>(x: f64) -> i128 {
    let hi_scale = pow2(HI);
    let lo_scale = pow2(LO);
    let y = x * hi_scale;
    debug_assert!(y.abs() < 9.2e18);
    // SAFETY: callers guarantee |x| < 2^(63 − HI), so |y| < 2^63 and the remainder times
    // 2^LO is below 2^LO ≤ 2^62: both truncations are in range (no NaN, no overflow),
    // where the unchecked conversion is the plain IEEE truncation.
    let hi: i64 = unsafe { y.to_int_unchecked() };
    let lo: i64 = unsafe { ((y - hi as f64) * lo_scale).to_int_unchecked() };
    ((hi as i128) << LO) + lo as i128
}

/// 2^k as an f64 for |k| < 1023 (exact; evaluated at compile time for constants).
#[inline(always)]
const fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// A force in N → force units (2^-64 N); `None` if non-finite or above [`FORCE_LIMIT`].
#[inline(always)]
pub fn force_to_fixed(f: f64) -> Option<i128> {
    if f.abs() < FORCE_LIMIT {
        Some(split_trunc_i128::<24, 40>(f))
    } else {
        None
    }
}

/// A torque in N·m → torque units (2^-80 N·m); `None` if non-finite or above [`TORQUE_LIMIT`].
#[inline(always)]
pub fn torque_to_fixed(t: f64) -> Option<i128> {
    if t.abs() < TORQUE_LIMIT {
        Some(split_trunc_i128::<32, 48>(t))
    } else {
        None
    }
}

/// i128 → f64 from its two 64-bit halves: (hi as f64)·2^64 + (lo as f64). Two correctly
/// rounded conversions and one add: not always the nearest f64 (within 1 ulp), but the
/// same bits on every platform, and far cheaper than the generic library conversion.
#[inline(always)]
pub fn i128_to_f64(x: i128) -> f64 {
    let hi = (x >> 64) as i64;
    let lo = x as u64;
    hi as f64 * 18_446_744_073_709_551_616.0 + lo as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn trunc_i128_equals_cast(x in -1.0e37f64..1.0e37) {
            prop_assert_eq!(trunc_i128(x), x as i128);
        }

        #[test]
        fn trunc_i128_small(x in -1.0e3f64..1.0e3) {
            prop_assert_eq!(trunc_i128(x), x as i128);
        }

        #[test]
        fn round_small_is_nearest(x in -1.0e15f64..1.0e15) {
            let r = round_small(x);
            prop_assert!((r as f64 - x).abs() <= 0.5);
        }
    }

    proptest! {
        #[test]
        fn split_force_conversion_is_exact_truncation(x in -5.4e11f64..5.4e11) {
            prop_assert_eq!(force_to_fixed(x), Some(trunc_i128(x * FORCE_SCALE)));
        }

        #[test]
        fn split_force_conversion_small(x in -1.0e-9f64..1.0e-9) {
            prop_assert_eq!(force_to_fixed(x), Some(trunc_i128(x * FORCE_SCALE)));
        }

        #[test]
        fn split_torque_conversion_is_exact_truncation(x in -2.1e9f64..2.1e9) {
            prop_assert_eq!(torque_to_fixed(x), Some(trunc_i128(x * TORQUE_SCALE)));
        }

        #[test]
        fn i128_to_f64_within_an_ulp(x in any::<i128>()) {
            let exact = x as f64;
            let fast = i128_to_f64(x);
            prop_assert!((fast - exact).abs() <= exact.abs() * f64::EPSILON);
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
        assert_eq!(force_to_fixed(f64::NAN), None);
        assert_eq!(force_to_fixed(f64::INFINITY), None);
        assert_eq!(force_to_fixed(1.0), Some(1i128 << 64));
        assert_eq!(force_to_fixed(-0.5), Some(-(1i128 << 63)));
    }
}
