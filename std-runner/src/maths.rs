//! Float helpers with one meaning on every platform (determinism rule 6 of
//! `docs/architecture.md`; `std-runner/clippy.toml` sends the runner here).
//!
//! `f64::min`, `f64::max` and `f64::clamp` leave the sign of a zero result to the
//! platform (`max(-0.0, 0.0)` may be either), and the runner feeds such results into
//! the kernel (insertion heights, bounds) and into its outputs. These are written out
//! as comparisons, so they compile to the same choice everywhere. Transcendental
//! functions are called from the pinned `libm` directly (`libm::cos`, `libm::log`, …).

/// The larger of `a` and `b`; `a` when they compare equal (so `max(-0.0, 0.0)` is
/// `-0.0`), the other one when one is NaN, NaN when both are.
#[inline]
pub fn max(a: f64, b: f64) -> f64 {
    if b > a || a.is_nan() {
        b
    } else {
        a
    }
}

/// The smaller of `a` and `b`; `a` when they compare equal, the other one when one is
/// NaN, NaN when both are.
#[inline]
pub fn min(a: f64, b: f64) -> f64 {
    if b < a || a.is_nan() {
        b
    } else {
        a
    }
}

/// `x` limited to `[lo, hi]` (`lo <= hi`); NaN stays NaN, as with `f64::clamp`.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    debug_assert!(lo <= hi, "clamp: lo {lo} > hi {hi}");
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// A length in metres as millimetres for a caption, rounded to 1 µm (0.0203 m is "20.3",
/// not the "20.299999999999997" of 1e3 × 0.0203).
pub fn millimetres(x: f64) -> String {
    format!("{}", (x * 1e6).round() / 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_and_min_pick_by_comparison_and_skip_nan() {
        assert_eq!(max(1.0, 2.0), 2.0);
        assert_eq!(max(2.0, 1.0), 2.0);
        assert_eq!(min(1.0, 2.0), 1.0);
        assert_eq!(min(2.0, 1.0), 1.0);
        assert_eq!(max(f64::NAN, 3.0), 3.0);
        assert_eq!(max(3.0, f64::NAN), 3.0);
        assert_eq!(min(f64::NAN, -3.0), -3.0);
        assert_eq!(min(-3.0, f64::NAN), -3.0);
        assert!(max(f64::NAN, f64::NAN).is_nan());
        // Equal values: the first argument, so the sign of zero is fixed.
        assert!(max(-0.0, 0.0).is_sign_negative());
        assert!(max(0.0, -0.0).is_sign_positive());
        assert!(min(0.0, -0.0).is_sign_positive());
        assert_eq!(max(f64::NEG_INFINITY, -1e300), -1e300);
    }

    #[test]
    fn clamp_limits_and_keeps_nan() {
        assert_eq!(clamp(-1.0, 0.0, 1.0), 0.0);
        assert_eq!(clamp(2.0, 0.0, 1.0), 1.0);
        assert_eq!(clamp(0.25, 0.0, 1.0), 0.25);
        assert!(clamp(f64::NAN, 0.0, 1.0).is_nan());
    }

    #[test]
    fn millimetres_are_rounded_to_a_micrometre() {
        assert_eq!(super::millimetres(0.0203), "20.3");
        assert_eq!(super::millimetres(0.0174), "17.4");
        assert_eq!(super::millimetres(0.06), "60");
    }
}
