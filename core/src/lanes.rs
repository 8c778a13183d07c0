//! Lanes: the contact law written once over a number type that is one `f64`, two of them
//! side by side in an SSE2 register ([`F64x2`], x86_64 only), or four in an AVX register
//! (`F64x4`, x86_64 processors with AVX, found at run time by [`avx_available`]).
//!
//! Every lane operation is the IEEE operation of the scalar one (add, subtract,
//! multiply, divide and square root are correctly rounded in SIMD lanes too; nothing
//! is fused), and a branch of the scalar law is a [`choose!`] between two values: both
//! computed and [`Real::select`]ed when the lanes disagree, one of them when they agree
//! (for one `f64`, a plain branch). So a lane gives the bits the scalar code gives for the same
//! inputs, on every platform: the Cortex-M4F, which has no lanes, computes each contact
//! with `f64` and gets the x86_64 hashes (determinism contract, rule 1;
//! `tests/tests/determinism.rs` runs both paths).

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A number the contact law can be written over: `f64`, or several in lanes.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The outcome of a comparison, lane by lane.
    type Mask: Copy;
    /// How many contacts one value holds.
    const LANES: usize;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane l from `a[l]` (the lanes past `LANES` are not read). Built from values, not
    /// from memory, so that lanes gathered with [`per_lane!`] stay in registers.
    fn from_array(a: [f64; 4]) -> Self;
    /// Lane l into element l (the elements past `LANES` are zero).
    fn to_array(self) -> [f64; 4];
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// |x| (clears the sign bit).
    fn abs(self) -> Self;
    /// self > other.
    fn gt(self, other: Self) -> Self::Mask;
    /// self == other.
    fn eq(self, other: Self) -> Self::Mask;
    /// `yes` where the mask holds, else `no`.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Whether the mask holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// Whether the mask holds in some lane.
    fn any(mask: Self::Mask) -> bool;
}

/// `yes` where the mask holds, else `no`, for two `V3<T>` expressions: a side is
/// evaluated only when some lane takes it, and both are [`V3::select`]ed when the lanes
/// disagree (for one `f64`, a plain branch). A macro rather than a function of closures,
/// so that both sides are code of the caller: inside an AVX function a closure would be
/// compiled without AVX, its lane operations left as calls.
macro_rules! choose {
    ($t:ty, $mask:expr, $yes:expr, $no:expr $(,)?) => {{
        let mask = $mask;
        if <$t as $crate::lanes::Real>::all(mask) {
            $yes
        } else if !<$t as $crate::lanes::Real>::any(mask) {
            $no
        } else {
            $crate::lanes::V3::<$t>::select(mask, $yes, $no)
        }
    }};
}
pub(crate) use choose;

/// `[e(0), e(1), e(2), e(3)]` for the lanes of `$t`, `e` written with the lane index
/// `$l` as a constant (the lanes past `LANES` repeat lane 0; `LANES` is a constant, so
/// they are not computed). The expression
/// is written out once per lane rather than looped over, so that every index into the
/// gathered values is a constant and they stay in registers: a loop over a variable
/// lane index stores each value to the stack and reloads the lanes as one vector,
/// which stalls on the store forwarding.
macro_rules! per_lane {
    ($t:ty, $l:ident => $e:expr) => {{
        let lanes = <$t as $crate::lanes::Real>::LANES;
        [
            {
                let $l = 0usize;
                $e
            },
            if lanes > 1 {
                let $l = 1usize;
                $e
            } else {
                let $l = 0usize;
                $e
            },
            if lanes > 2 {
                let $l = 2usize;
                $e
            } else {
                let $l = 0usize;
                $e
            },
            if lanes > 3 {
                let $l = 3usize;
                $e
            } else {
                let $l = 0usize;
                $e
            },
        ]
    }};
}
pub(crate) use per_lane;

impl Real for f64 {
    type Mask = bool;
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        crate::fixed::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
}

/// A vector of three [`Real`]s, with glam's `DVec3` operations in glam's order of
/// operations (so `V3<f64>` gives `DVec3`'s bits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

impl<T: Real> V3<T> {
    /// From components.
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Every lane the same vector.
    #[inline(always)]
    pub fn splat(v: glam::DVec3) -> Self {
        Self::new(T::splat(v.x), T::splat(v.y), T::splat(v.z))
    }
    /// Lane l from `v[l]` (the lanes past `LANES` are not read).
    #[inline(always)]
    pub fn from_array(v: [glam::DVec3; 4]) -> Self {
        Self::new(
            T::from_array([v[0].x, v[1].x, v[2].x, v[3].x]),
            T::from_array([v[0].y, v[1].y, v[2].y, v[3].y]),
            T::from_array([v[0].z, v[1].z, v[2].z, v[3].z]),
        )
    }
    /// Lane l into element l (the elements past `LANES` are zero).
    #[inline(always)]
    pub fn to_array(self) -> [glam::DVec3; 4] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        [
            glam::DVec3::new(x[0], y[0], z[0]),
            glam::DVec3::new(x[1], y[1], z[1]),
            glam::DVec3::new(x[2], y[2], z[2]),
            glam::DVec3::new(x[3], y[3], z[3]),
        ]
    }
    /// (x·x') + (y·y') + (z·z'), left to right.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }
    /// self × o.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - o.y * self.z,
            self.z * o.x - o.z * self.x,
            self.x * o.y - o.x * self.y,
        )
    }
    /// Each component times s.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
    /// `yes` where the mask holds, else `no`, component by component.
    #[inline(always)]
    pub fn select(mask: T::Mask, yes: Self, no: Self) -> Self {
        Self::new(
            T::select(mask, yes.x, no.x),
            T::select(mask, yes.y, no.y),
            T::select(mask, yes.z, no.z),
        )
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl From<glam::DVec3> for V3<f64> {
    #[inline(always)]
    fn from(v: glam::DVec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for glam::DVec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        glam::DVec3::new(v.x, v.y, v.z)
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{avx_available, F64x2};

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::F64x4;

/// The most contacts this processor evaluates at once: 4 with AVX, 2 on other x86_64
/// processors (SSE2), 1 elsewhere. Asked of the processor once per process (CPUID is
/// slow under virtualisation, and every world asks).
pub fn widest() -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use core::sync::atomic::{AtomicUsize, Ordering};
        static WIDEST: AtomicUsize = AtomicUsize::new(0);
        match WIDEST.load(Ordering::Relaxed) {
            0 => {
                let w = if avx_available() { 4 } else { 2 };
                WIDEST.store(w, Ordering::Relaxed);
                w
            }
            w => w,
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        1
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Real;
    use core::arch::x86_64::*;
    use core::ops::{Add, Div, Mul, Neg, Sub};

    /// Two `f64` lanes in an SSE2 register (part of the x86_64 baseline, so no
    /// feature detection is needed).
    #[derive(Clone, Copy, Debug)]
    pub struct F64x2(__m128d);

    // SAFETY (every `unsafe` block below): SSE2 is part of the x86_64 baseline, and
    // these intrinsics only compute on registers; the one store goes to an array of
    // four f64 on the stack.
    macro_rules! binary {
        ($tr:ident, $f:ident, $op:ident) => {
            impl $tr for F64x2 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    Self(unsafe { $op(self.0, o.0) })
                }
            }
        };
    }
    binary!(Add, add, _mm_add_pd);
    binary!(Sub, sub, _mm_sub_pd);
    binary!(Mul, mul, _mm_mul_pd);
    binary!(Div, div, _mm_div_pd);

    impl Neg for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            // Flips the sign bit, as the scalar negation does.
            Self(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }

    impl Real for F64x2 {
        type Mask = __m128d;
        const LANES: usize = 2;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self(unsafe { _mm_set1_pd(x) })
        }
        #[inline(always)]
        fn from_array(a: [f64; 4]) -> Self {
            Self(unsafe { _mm_set_pd(a[1], a[0]) })
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn gt(self, other: Self) -> __m128d {
            unsafe { _mm_cmpgt_pd(self.0, other.0) }
        }
        #[inline(always)]
        fn eq(self, other: Self) -> __m128d {
            unsafe { _mm_cmpeq_pd(self.0, other.0) }
        }
        #[inline(always)]
        fn select(mask: __m128d, yes: Self, no: Self) -> Self {
            Self(unsafe { _mm_or_pd(_mm_and_pd(mask, yes.0), _mm_andnot_pd(mask, no.0)) })
        }
        #[inline(always)]
        fn all(mask: __m128d) -> bool {
            unsafe { _mm_movemask_pd(mask) == 0b11 }
        }
        #[inline(always)]
        fn any(mask: __m128d) -> bool {
            unsafe { _mm_movemask_pd(mask) != 0 }
        }
    }

    /// Whether this processor and its operating system run AVX instructions: CPUID leaf 1
    /// reports AVX and OSXSAVE, and XCR0 says the OS saves the SSE and AVX registers.
    pub fn avx_available() -> bool {
        // SAFETY: CPUID leaf 1 exists on every x86_64 processor (`__cpuid` is a safe
        // function only from Rust 1.94; the workspace supports 1.88).
        #[allow(unused_unsafe)]
        let c = unsafe { __cpuid(1) };
        let (osxsave, avx) = (c.ecx & (1 << 27) != 0, c.ecx & (1 << 28) != 0);
        // SAFETY: XGETBV is available once OSXSAVE is set (checked first).
        osxsave && avx && unsafe { xcr0() } & 0b110 == 0b110
    }

    #[target_feature(enable = "xsave")]
    unsafe fn xcr0() -> u64 {
        _xgetbv(0)
    }

    /// Four `f64` lanes in an AVX register. Crate-private, because its operations are
    /// AVX instructions: it is used only inside a `#[target_feature(enable = "avx")]`
    /// function (so the operations inline into AVX code), which is called only after
    /// [`avx_available`] said yes. Same operations, in the same order, as [`F64x2`].
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x4(__m256d);

    // SAFETY (every `unsafe` block below): reached only where AVX is available (see the
    // type's doc); the one store goes to an array of four f64 on the stack.
    macro_rules! binary4 {
        ($tr:ident, $f:ident, $op:ident) => {
            impl $tr for F64x4 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    Self(unsafe { $op(self.0, o.0) })
                }
            }
        };
    }
    binary4!(Add, add, _mm256_add_pd);
    binary4!(Sub, sub, _mm256_sub_pd);
    binary4!(Mul, mul, _mm256_mul_pd);
    binary4!(Div, div, _mm256_div_pd);

    impl Neg for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Real for F64x4 {
        type Mask = __m256d;
        const LANES: usize = 4;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn from_array(a: [f64; 4]) -> Self {
            Self(unsafe { _mm256_set_pd(a[3], a[2], a[1], a[0]) })
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn gt(self, other: Self) -> __m256d {
            // Ordered and quiet, as the scalar `>`: false where either side is NaN.
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, other.0) }
        }
        #[inline(always)]
        fn eq(self, other: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, other.0) }
        }
        #[inline(always)]
        fn select(mask: __m256d, yes: Self, no: Self) -> Self {
            Self(unsafe { _mm256_or_pd(_mm256_and_pd(mask, yes.0), _mm256_andnot_pd(mask, no.0)) })
        }
        #[inline(always)]
        fn all(mask: __m256d) -> bool {
            unsafe { _mm256_movemask_pd(mask) == 0b1111 }
        }
        #[inline(always)]
        fn any(mask: __m256d) -> bool {
            unsafe { _mm256_movemask_pd(mask) != 0 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v3_of_f64_has_dvec3_bits() {
        let a = glam::DVec3::new(0.1, -2.5e-3, 7.0 / 3.0);
        let b = glam::DVec3::new(-1.0 / 7.0, 3.3, 1e-9);
        let (va, vb) = (V3::<f64>::from(a), V3::<f64>::from(b));
        assert_eq!(va.dot(vb).to_bits(), a.dot(b).to_bits());
        assert_eq!(glam::DVec3::from(va.cross(vb)), a.cross(b));
        assert_eq!(glam::DVec3::from(va.scale(0.3) - vb), a * 0.3 - b);
        assert_eq!(glam::DVec3::from(-(va + vb)), -(a + b));
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lanes_select_compare_and_abs_act_per_lane() {
        let x = F64x2::from_array([-2.0, 3.0, 0.0, 0.0]);
        let y = F64x2::from_array([1.0, 3.0, 0.0, 0.0]);
        let two = |v: F64x2| {
            let a = v.to_array();
            [a[0], a[1]]
        };
        assert_eq!(two(F64x2::select(x.gt(y), x, y)), [1.0, 3.0]);
        assert_eq!(two(F64x2::select(x.eq(y), x, -y)), [-1.0, 3.0]);
        assert_eq!(two(x.abs()), [2.0, 3.0]);
        let z = two(-F64x2::splat(0.0));
        assert!(z[0].is_sign_negative() && z[1].is_sign_negative());
        assert_eq!(
            x.to_array()[2..],
            [0.0, 0.0],
            "the lanes past LANES are zero"
        );
    }
}
