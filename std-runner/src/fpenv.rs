//! The floating-point environment a deterministic run needs.
//!
//! The determinism contract assumes IEEE 754 defaults: round to nearest (ties to even)
//! and gradual underflow. On x86_64 the SSE control register MXCSR can switch on
//! flush-to-zero (FTZ, bit 15: subnormal results become 0) and denormals-are-zero (DAZ,
//! bit 6: subnormal inputs read as 0) — e.g. a shared library built with `-ffast-math`
//! does so when it is loaded — or change the rounding mode (RC, bits 13–14). Any of these
//! changes the bits of a run without any error, so `silodem run` refuses to start with
//! them instead of producing results that silently differ from every other platform.
//!
//! MXCSR is per thread (new threads inherit it from their creator): call
//! [`check_float_environment`] on each thread that steps a world.

/// MXCSR bit 15: flush-to-zero.
pub const MXCSR_FTZ: u32 = 1 << 15;
/// MXCSR bit 6: denormals-are-zero.
pub const MXCSR_DAZ: u32 = 1 << 6;
/// MXCSR bits 13–14: rounding control (0 = round to nearest, ties to even).
pub const MXCSR_ROUNDING: u32 = 0b11 << 13;

/// A floating-point environment that would change the bits of a run: the MXCSR value
/// and what in it differs from the IEEE default.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FloatEnvError {
    /// The register as read.
    pub mxcsr: u32,
    /// One phrase per setting that differs.
    pub problems: Vec<&'static str>,
}

impl std::fmt::Display for FloatEnvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "refusing to run: the floating-point environment is not the IEEE default \
             (MXCSR = {:#06x}): {}. Results would not be bitwise reproducible. Something \
             in this process changed it (typically a shared library linked with -ffast-math \
             or -Ofast, whose crtfastmath.o sets FTZ and DAZ when it is loaded); run without it.",
            self.mxcsr,
            self.problems.join("; ")
        )
    }
}

impl std::error::Error for FloatEnvError {}

/// `Ok` when this thread's floating-point environment is the IEEE default the kernel's
/// bitwise reproducibility assumes; otherwise a message naming what is set and why a
/// run must not start. Always `Ok` on architectures other than x86_64.
pub fn check_float_environment() -> Result<(), FloatEnvError> {
    #[cfg(target_arch = "x86_64")]
    {
        check_mxcsr(read_mxcsr())
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Ok(())
    }
}

/// This thread's MXCSR.
#[cfg(target_arch = "x86_64")]
fn read_mxcsr() -> u32 {
    // `_mm_getcsr` is deprecated in favour of inline assembly, but it is exactly the one
    // `stmxcsr` instruction needed here, and SSE is part of the x86_64 baseline.
    #[allow(deprecated)]
    // SAFETY: reads a register; SSE is always available on x86_64.
    unsafe {
        core::arch::x86_64::_mm_getcsr()
    }
}

/// The verdict for one MXCSR value.
#[cfg(target_arch = "x86_64")]
fn check_mxcsr(mxcsr: u32) -> Result<(), FloatEnvError> {
    let mut problems = Vec::new();
    if mxcsr & MXCSR_FTZ != 0 {
        problems.push("flush-to-zero (FTZ, bit 15) is set: subnormal results become 0");
    }
    if mxcsr & MXCSR_DAZ != 0 {
        problems.push("denormals-are-zero (DAZ, bit 6) is set: subnormal inputs read as 0");
    }
    if mxcsr & MXCSR_ROUNDING != 0 {
        problems.push("the rounding mode (RC, bits 13-14) is not round-to-nearest");
    }
    if problems.is_empty() {
        return Ok(());
    }
    Err(FloatEnvError { mxcsr, problems })
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use std::hint::black_box;

    fn write_mxcsr(value: u32) {
        // Deprecated like `_mm_getcsr` (see `read_mxcsr`); used only by these tests.
        #[allow(deprecated)]
        // SAFETY: writes a valid MXCSR value (exceptions stay masked) on this thread.
        unsafe {
            core::arch::x86_64::_mm_setcsr(value)
        }
    }

    /// Restores this thread's MXCSR when dropped, also if an assertion fails.
    struct Restore(u32);

    impl Drop for Restore {
        fn drop(&mut self) {
            write_mxcsr(self.0);
        }
    }

    /// MXCSR bits 0–5 are sticky exception flags, not settings.
    const CONTROL: u32 = !0x3f;

    /// `check_float_environment()` with the bits `clear` cleared and `set` set in MXCSR,
    /// the register restored before returning.
    fn check_with(set: u32, clear: u32) -> Result<(), String> {
        let saved = read_mxcsr();
        let _restore = Restore(saved);
        write_mxcsr((saved & !clear) | set);
        assert_eq!(
            read_mxcsr() & (set | clear),
            set,
            "MXCSR write did not stick"
        );
        check_float_environment().map_err(|e| e.to_string())
    }

    #[test]
    fn default_environment_is_accepted() {
        assert_eq!(check_float_environment(), Ok(()));
    }

    #[test]
    fn flush_to_zero_is_refused_and_restored() {
        let before = read_mxcsr() & CONTROL;
        // The bit really changes arithmetic: half the smallest normal is subnormal.
        let saved = read_mxcsr();
        {
            let _restore = Restore(saved);
            write_mxcsr(saved | MXCSR_FTZ);
            assert_eq!(black_box(f64::MIN_POSITIVE) * black_box(0.5), 0.0);
        }
        assert!(black_box(f64::MIN_POSITIVE) * black_box(0.5) > 0.0);

        let err = check_with(MXCSR_FTZ, 0).unwrap_err();
        assert!(err.contains("flush-to-zero (FTZ, bit 15)"), "{err}");
        assert!(err.contains("refusing to run"), "{err}");
        assert!(!err.contains("denormals-are-zero"), "{err}");
        assert_eq!(read_mxcsr() & CONTROL, before, "MXCSR not restored");
        assert_eq!(check_float_environment(), Ok(()));
    }

    #[test]
    fn denormals_are_zero_is_refused() {
        let err = check_with(MXCSR_DAZ, 0).unwrap_err();
        assert!(err.contains("denormals-are-zero (DAZ, bit 6)"), "{err}");
        assert!(!err.contains("flush-to-zero"), "{err}");
        let both = check_with(MXCSR_FTZ | MXCSR_DAZ, 0).unwrap_err();
        assert!(
            both.contains("flush-to-zero") && both.contains("denormals-are-zero"),
            "{both}"
        );
        assert_eq!(check_float_environment(), Ok(()));
    }

    #[test]
    fn other_rounding_modes_are_refused() {
        for mode in 1..4u32 {
            let err = check_with(mode << 13, MXCSR_ROUNDING).unwrap_err();
            assert!(err.contains("round-to-nearest"), "{err}");
        }
    }
}
