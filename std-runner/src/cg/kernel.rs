//! Coarse-graining kernels φ(r) (one axis of the MercuryCG split: the kernel is
//! independent of the coordinate system and of the fields).
//!
//! Every kernel is spherically symmetric, has a compact support |r| < c and integrates
//! to one over space. All three are parametrised by the same width w (m), the standard
//! deviation per component of the Gaussian; the cut-offs of Lucy and Heaviside are
//! chosen so that their variance per component is w² as well, so kernels of the same
//! width resolve the same scale:
//!
//! | kernel | φ(r) for r < c | cut-off c |
//! |---|---|---|
//! | truncated Gaussian | A exp(−r²/2w²), A from ∫φ = 1 over the ball | 3 w |
//! | Lucy | 105/(16π c³) (1 + 3r/c)(1 − r/c)³ | 2√3 w |
//! | Heaviside | 3/(4π c³) | √5 w |
//!
//! Besides the value, each kernel integrates itself along a straight chord
//! ([`Kernel::chord_integral`], closed forms), which gives the exact line integral
//! ∫₀¹ φ(a + s d) ds of the contact stress ([`segment_integral`]).

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What every coarse-graining kernel provides.
pub trait Kernel {
    /// Cut-off radius c, m: φ(r) = 0 for |r| ≥ c.
    fn cutoff(&self) -> f64;
    /// φ at squared distance `r2` (m²) from the particle, 1/m³ (0 outside the support).
    fn value(&self, r2: f64) -> f64;
    /// ∫ φ(√(t² + b²)) dt over t ∈ [t0, t1], 1/m²: the kernel along a straight line
    /// passing at distance b = √`b2` from the field point, t the arc length from the
    /// foot of the perpendicular. The caller clips [t0, t1] to the chord inside the
    /// support, |t| ≤ √(c² − b²).
    fn chord_integral(&self, b2: f64, t0: f64, t1: f64) -> f64;
}

/// The kernels by name (the scene's `cg.kernel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum KernelKind {
    /// Truncated Gaussian (the seed paper's choice).
    #[default]
    Gaussian,
    /// Lucy's quartic polynomial (smooth to the second derivative at its cut-off).
    Lucy,
    /// Uniform ball.
    Heaviside,
}

impl KernelKind {
    /// The name used in scenes and outputs.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::Gaussian => "gaussian",
            KernelKind::Lucy => "lucy",
            KernelKind::Heaviside => "heaviside",
        }
    }
}

/// Normalisation of a Gaussian of width w truncated at c, 1/m³:
/// A = 1 / [(2π w²)^{3/2} (erf(c/(√2 w)) − √(2/π) (c/w) e^{−c²/2w²})].
pub fn truncated_gaussian_normalisation(width: f64, cutoff: f64) -> f64 {
    let u = cutoff / width;
    let mass =
        libm::erf(u / std::f64::consts::SQRT_2) - (2.0 / PI).sqrt() * u * libm::exp(-0.5 * u * u);
    1.0 / (libm::pow(2.0 * PI * width * width, 1.5) * mass)
}

/// Truncated Gaussian: φ = A exp(−r²/2w²) for r < 3w, normalised over its support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian {
    /// Width w (standard deviation per component), m.
    pub width: f64,
    /// Cut-off c = 3 w, m.
    pub cutoff: f64,
    /// Normalisation A, 1/m³.
    pub norm: f64,
}

impl Gaussian {
    /// Width w, cut-off 3w.
    pub fn new(width: f64) -> Self {
        let cutoff = 3.0 * width;
        Self {
            width,
            cutoff,
            norm: truncated_gaussian_normalisation(width, cutoff),
        }
    }
}

impl Kernel for Gaussian {
    fn cutoff(&self) -> f64 {
        self.cutoff
    }
    #[inline]
    fn value(&self, r2: f64) -> f64 {
        if r2 < self.cutoff * self.cutoff {
            self.norm * libm::exp(-0.5 * r2 / (self.width * self.width))
        } else {
            0.0
        }
    }
    /// A e^{−b²/2w²} w √(π/2) [erf(t1/(√2 w)) − erf(t0/(√2 w))].
    #[inline]
    fn chord_integral(&self, b2: f64, t0: f64, t1: f64) -> f64 {
        let w = self.width;
        let s = 1.0 / (std::f64::consts::SQRT_2 * w);
        self.norm
            * libm::exp(-0.5 * b2 / (w * w))
            * w
            * (0.5 * PI).sqrt()
            * (libm::erf(t1 * s) - libm::erf(t0 * s))
    }
}

/// Lucy's kernel: φ = 105/(16π c³) (1 + 3u)(1 − u)³, u = r/c < 1, with c = 2√3 w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lucy {
    /// Cut-off c, m.
    pub cutoff: f64,
    /// 105/(16π c³), 1/m³.
    pub norm: f64,
}

impl Lucy {
    /// Width w (standard deviation per component), so c = 2√3 w.
    pub fn new(width: f64) -> Self {
        let cutoff = 2.0 * 3f64.sqrt() * width;
        Self {
            cutoff,
            norm: 105.0 / (16.0 * PI * cutoff * cutoff * cutoff),
        }
    }
}

/// ∫ (t² + b²)^{3/2} dt = t (2t² + 5b²) √(t² + b²) / 8 + (3b⁴/8) asinh(t/b).
fn cube_of_distance_antiderivative(b2: f64, t: f64) -> f64 {
    let s = (t * t + b2).sqrt();
    let mut v = t * (2.0 * t * t + 5.0 * b2) * s / 8.0;
    if b2 > 0.0 {
        v += 0.375 * b2 * b2 * libm::asinh(t / b2.sqrt());
    }
    v
}

impl Kernel for Lucy {
    fn cutoff(&self) -> f64 {
        self.cutoff
    }
    #[inline]
    fn value(&self, r2: f64) -> f64 {
        if r2 < self.cutoff * self.cutoff {
            let u = r2.sqrt() / self.cutoff;
            let v = 1.0 - u;
            self.norm * (1.0 + 3.0 * u) * v * v * v
        } else {
            0.0
        }
    }
    /// (1 + 3u)(1 − u)³ = 1 − 6u² + 8u³ − 3u⁴, each power of r = √(t² + b²)
    /// integrated in closed form.
    fn chord_integral(&self, b2: f64, t0: f64, t1: f64) -> f64 {
        let c = self.cutoff;
        let f = |t: f64| {
            let t2 = t * t;
            let r2 = t * (t2 / 3.0 + b2);
            let r4 = t * (t2 * t2 / 5.0 + 2.0 * b2 * t2 / 3.0 + b2 * b2);
            let r3 = cube_of_distance_antiderivative(b2, t);
            t - 6.0 * r2 / (c * c) + 8.0 * r3 / (c * c * c) - 3.0 * r4 / (c * c * c * c)
        };
        self.norm * (f(t1) - f(t0))
    }
}

/// Heaviside kernel: φ = 3/(4π c³) inside the ball of radius c = √5 w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heaviside {
    /// Cut-off c, m.
    pub cutoff: f64,
    /// 3/(4π c³), 1/m³.
    pub norm: f64,
}

impl Heaviside {
    /// Width w (standard deviation per component), so c = √5 w.
    pub fn new(width: f64) -> Self {
        let cutoff = 5f64.sqrt() * width;
        Self {
            cutoff,
            norm: 3.0 / (4.0 * PI * cutoff * cutoff * cutoff),
        }
    }
}

impl Kernel for Heaviside {
    fn cutoff(&self) -> f64 {
        self.cutoff
    }
    #[inline]
    fn value(&self, r2: f64) -> f64 {
        if r2 < self.cutoff * self.cutoff {
            self.norm
        } else {
            0.0
        }
    }
    /// The chord length inside the ball times the constant.
    fn chord_integral(&self, _b2: f64, t0: f64, t1: f64) -> f64 {
        self.norm * (t1 - t0)
    }
}

/// One of the three kernels (what a scene chooses at run time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyKernel {
    /// Truncated Gaussian.
    Gaussian(Gaussian),
    /// Lucy.
    Lucy(Lucy),
    /// Heaviside.
    Heaviside(Heaviside),
}

impl AnyKernel {
    /// The kernel `kind` of width w (m).
    pub fn new(kind: KernelKind, width: f64) -> Self {
        match kind {
            KernelKind::Gaussian => AnyKernel::Gaussian(Gaussian::new(width)),
            KernelKind::Lucy => AnyKernel::Lucy(Lucy::new(width)),
            KernelKind::Heaviside => AnyKernel::Heaviside(Heaviside::new(width)),
        }
    }
    /// Which kernel.
    pub fn kind(&self) -> KernelKind {
        match self {
            AnyKernel::Gaussian(_) => KernelKind::Gaussian,
            AnyKernel::Lucy(_) => KernelKind::Lucy,
            AnyKernel::Heaviside(_) => KernelKind::Heaviside,
        }
    }
}

impl Kernel for AnyKernel {
    fn cutoff(&self) -> f64 {
        match self {
            AnyKernel::Gaussian(k) => k.cutoff(),
            AnyKernel::Lucy(k) => k.cutoff(),
            AnyKernel::Heaviside(k) => k.cutoff(),
        }
    }
    fn value(&self, r2: f64) -> f64 {
        match self {
            AnyKernel::Gaussian(k) => k.value(r2),
            AnyKernel::Lucy(k) => k.value(r2),
            AnyKernel::Heaviside(k) => k.value(r2),
        }
    }
    fn chord_integral(&self, b2: f64, t0: f64, t1: f64) -> f64 {
        match self {
            AnyKernel::Gaussian(k) => k.chord_integral(b2, t0, t1),
            AnyKernel::Lucy(k) => k.chord_integral(b2, t0, t1),
            AnyKernel::Heaviside(k) => k.chord_integral(b2, t0, t1),
        }
    }
}

/// The contact-stress line integral ∫₀¹ φ(a + s d) ds (1/m³), exact: a = r − r_i is the
/// field point relative to the particle centre, d the branch vector (r_ij = r_i − r_j
/// for a pair, r_i − c for a wall contact at c), so the segment runs from r_i to r_j (or
/// to the contact point). With t = s|d| + a·d̂ the distance is √(t² + b²), b the
/// distance from the field point to the line; the part of the segment inside the
/// support is integrated by [`Kernel::chord_integral`].
#[inline]
pub fn segment_integral<K: Kernel>(k: &K, a: DVec3, d: DVec3) -> f64 {
    let c = k.cutoff();
    let l2 = d.length_squared();
    let a2 = a.length_squared();
    if l2 <= 1e-24 * c * c {
        return k.value(a2);
    }
    let l = l2.sqrt();
    let t_a = a.dot(d) / l;
    let b2 = crate::maths::max(a2 - t_a * t_a, 0.0);
    let c2 = c * c;
    if b2 >= c2 {
        return 0.0;
    }
    let h = (c2 - b2).sqrt();
    let t0 = crate::maths::max(t_a, -h);
    let t1 = crate::maths::min(t_a + l, h);
    if t1 <= t0 {
        return 0.0;
    }
    k.chord_integral(b2, t0, t1) / l
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on P_n).
#[derive(Clone, Debug, PartialEq)]
pub struct Quadrature {
    /// Nodes x_k.
    pub nodes: Vec<f64>,
    /// Weights w_k (sum 2).
    pub weights: Vec<f64>,
}

impl Quadrature {
    /// The n-point Gauss–Legendre rule.
    pub fn gauss_legendre(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n.div_ceil(2) {
            let mut x = libm::cos(PI * (i as f64 + 0.75) / (n as f64 + 0.5));
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                // p1 = P_n(x), p0 = P_{n−1}(x).
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        Self { nodes, weights }
    }
}

/// Points of the azimuthal rule for the particle terms of the axisymmetric fields.
pub const RING_POINTS: usize = 16;
/// Points of the azimuthal rule for the contact terms of the axisymmetric fields.
pub const RING_CONTACT_POINTS: usize = 24;

/// Azimuthal moments of a kernel: W_n = (1/2π) ∫ φ(|x(R, θ, z) − x_i|) cos(n(θ − θ_i)) dθ
/// for n = 0, 1, 2 (1/m³), for a field ring of radius R (m) and a particle at distance
/// ρ from the axis and height difference Δz = z − z_i. The distance² is
/// R² + ρ² − 2Rρ cos Δ + Δz², nonzero only for cos Δ > κ = (R² + ρ² + Δz² − c²)/(2Rρ):
/// the rule (`quad`, Gauss–Legendre) integrates exactly that arc, where φ is smooth.
#[inline]
pub fn ring_moments<K: Kernel>(k: &K, quad: &Quadrature, ring: f64, rho: f64, dz: f64) -> [f64; 3] {
    let c = k.cutoff();
    let base = ring * ring + rho * rho + dz * dz;
    let prod = 2.0 * ring * rho;
    if prod <= 1e-12 * c * c {
        // On the axis (either point): φ does not depend on the angle.
        return [k.value(base), 0.0, 0.0];
    }
    let kappa = (base - c * c) / prod;
    if kappa >= 1.0 {
        return [0.0; 3];
    }
    let arc = if kappa <= -1.0 { PI } else { libm::acos(kappa) };
    let half = 0.5 * arc;
    let mut w = [0.0; 3];
    for (x, wt) in quad.nodes.iter().zip(&quad.weights) {
        let delta = half * (x + 1.0);
        let cos = libm::cos(delta);
        let v = k.value(crate::maths::max(base - prod * cos, 0.0)) * wt;
        w[0] += v;
        w[1] += v * cos;
        w[2] += v * (2.0 * cos * cos - 1.0);
    }
    let scale = half / PI;
    [w[0] * scale, w[1] * scale, w[2] * scale]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernels() -> [AnyKernel; 3] {
        let w = 0.0029;
        [
            AnyKernel::new(KernelKind::Gaussian, w),
            AnyKernel::new(KernelKind::Lucy, w),
            AnyKernel::new(KernelKind::Heaviside, w),
        ]
    }

    /// ∫ f over [a, b] with composite Gauss–Legendre (many panels).
    fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
        let q = Quadrature::gauss_legendre(8);
        let h = (b - a) / panels as f64;
        let mut s = 0.0;
        for p in 0..panels {
            let lo = a + p as f64 * h;
            for (x, w) in q.nodes.iter().zip(&q.weights) {
                s += w * 0.5 * h * f(lo + 0.5 * h * (x + 1.0));
            }
        }
        s
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let q = Quadrature::gauss_legendre(16);
        assert!((q.weights.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        // ∫ x^30 over [−1, 1] = 2/31 (degree 2n − 1 = 31 is exact).
        let s: f64 = q
            .nodes
            .iter()
            .zip(&q.weights)
            .map(|(x, w)| w * libm::pow(*x, 30.0))
            .sum();
        assert!((s - 2.0 / 31.0).abs() < 1e-14, "{s}");
    }

    #[test]
    fn kernels_integrate_to_one_and_share_the_variance() {
        for k in kernels() {
            let c = k.cutoff();
            // Radial integrals on the support (the integrand is smooth inside it).
            let mass = integrate(|r| 4.0 * PI * r * r * k.value(r * r), 0.0, c, 64);
            assert!((mass - 1.0).abs() < 1e-12, "{:?}: {mass}", k.kind());
            let var = integrate(|r| 4.0 * PI * r * r * r * r * k.value(r * r), 0.0, c, 64) / 3.0;
            let w2 = 0.0029 * 0.0029;
            // The truncated Gaussian is narrower than w (its tails are cut): 0.918 w².
            let tol = if k.kind() == KernelKind::Gaussian {
                0.1
            } else {
                1e-10
            };
            assert!((var / w2 - 1.0).abs() < tol, "{:?}: {}", k.kind(), var / w2);
            assert_eq!(k.value(c * c * 1.0001), 0.0);
        }
    }

    #[test]
    fn segment_integral_matches_quadrature_along_the_segment() {
        let mut rng = crate::rng::Rng(5);
        for k in kernels() {
            let c = k.cutoff();
            for _ in 0..300 {
                let a = DVec3::new(rng.uniform(-c, c), rng.uniform(-c, c), rng.uniform(-c, c));
                let d = DVec3::new(
                    rng.uniform(-0.7 * c, 0.7 * c),
                    rng.uniform(-0.7 * c, 0.7 * c),
                    rng.uniform(-0.7 * c, 0.7 * c),
                );
                let exact = segment_integral(&k, a, d);
                // The truncation makes φ(a + s d) jump: integrate only the inside part,
                // found by bisection of |a + s d| = c.
                let inside = |s: f64| (a + d * s).length() < c;
                let edges = {
                    let mut e = vec![0.0];
                    let n = 2000;
                    for i in 0..n {
                        let (s0, s1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                        if inside(s0) != inside(s1) {
                            let (mut lo, mut hi) = (s0, s1);
                            for _ in 0..60 {
                                let m = 0.5 * (lo + hi);
                                if inside(m) == inside(lo) {
                                    lo = m;
                                } else {
                                    hi = m;
                                }
                            }
                            e.push(0.5 * (lo + hi));
                        }
                    }
                    e.push(1.0);
                    e
                };
                let mut num = 0.0;
                for w in edges.windows(2) {
                    num += integrate(|s| k.value((a + d * s).length_squared()), w[0], w[1], 8);
                }
                let scale = k.value(0.0);
                assert!(
                    (exact - num).abs() < 1e-9 * scale,
                    "{:?}: exact {exact} vs numerical {num} (a = {a}, d = {d})",
                    k.kind()
                );
            }
        }
    }

    #[test]
    fn a_zero_length_segment_is_the_kernel_value() {
        for k in kernels() {
            let a = DVec3::new(0.001, 0.002, -0.0005);
            let v = segment_integral(&k, a, DVec3::ZERO);
            assert_eq!(v, k.value(a.length_squared()));
            let tiny = segment_integral(&k, a, DVec3::new(1e-9, 0.0, 0.0));
            assert!((tiny - v).abs() < 1e-5 * k.value(0.0), "{:?}", k.kind());
        }
    }

    #[test]
    fn ring_moments_match_a_brute_force_azimuthal_average() {
        let quad = Quadrature::gauss_legendre(RING_POINTS);
        for k in kernels() {
            let c = k.cutoff();
            for &(ring, rho, dz) in &[
                (0.01, 0.011, 0.001),
                (0.002, 0.003, 0.004),
                (0.0, 0.005, 0.002),
                (0.03, 0.028, 0.0),
                (0.004, 0.0, 0.001),
                (0.001, 0.0015, 0.0),
            ] {
                let w = ring_moments(&k, &quad, ring, rho, dz);
                let n = 200_000;
                let mut b = [0.0; 3];
                for i in 0..n {
                    let d = -PI + 2.0 * PI * (i as f64 + 0.5) / n as f64;
                    let r2 = ring * ring + rho * rho - 2.0 * ring * rho * libm::cos(d) + dz * dz;
                    let v = k.value(r2) / n as f64;
                    b[0] += v;
                    b[1] += v * libm::cos(d);
                    b[2] += v * libm::cos(2.0 * d);
                }
                for m in 0..3 {
                    // The brute-force sum has the truncation jump: O(1/n) error.
                    assert!(
                        (w[m] - b[m]).abs() < 2e-5 * k.value(0.0),
                        "{:?} W{m}({ring}, {rho}, {dz}) = {} vs {}",
                        k.kind(),
                        w[m],
                        b[m]
                    );
                }
                if (ring - rho).abs() > c {
                    assert_eq!(w, [0.0; 3]);
                }
            }
        }
    }
}
