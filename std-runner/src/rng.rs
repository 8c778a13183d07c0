//! The runner's random numbers, all from one mixing function (splitmix64's finaliser):
//! a sequential generator for test and validation scenes ([`Rng`]), the counter-based
//! uniform that places particles ([`counter_uniform`]: the same number for the same
//! (seed, id, k) whatever else happens in the run — determinism rule 10 of
//! `docs/architecture.md`), and the uniform point in a cylinder both the initial fill
//! and recycling draw ([`cylinder_point`]).

use glam::DVec3;

/// splitmix64's output function: 64 well-mixed bits from any 64-bit input.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The top 53 bits of `bits` as a uniform number in [0, 1).
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A uniform number in [0, 1) from a counter: the same for the same (seed, id, k)
/// whatever else happens in the run (splitmix64 of the combined counter).
pub fn counter_uniform(seed: u64, id: u64, k: u64) -> f64 {
    unit(mix64(
        seed.wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(id.wrapping_mul(0xd1b5_4a32_d192_ed03))
            .wrapping_add(k.wrapping_mul(0x8cb9_2ba7_2f3d_8dd7)),
    ))
}

/// A deterministic sequential generator (splitmix64).
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.0)
    }
    /// Uniform in [0, 1).
    pub fn next_unit(&mut self) -> f64 {
        unit(self.next_u64())
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * unit(self.next_u64())
    }
}

/// The centre of a sphere drawn uniformly over the rectangle |x| < half[0], |y| < half[1]
/// (the half-extents its centre may reach) from the counters k, k + 1, k + 2 of (seed,
/// id), at height `z(w)`.
pub fn box_point(seed: u64, id: u64, k: u64, half: [f64; 2], z: impl Fn(f64) -> f64) -> DVec3 {
    let (u, v, w) = (
        counter_uniform(seed, id, k),
        counter_uniform(seed, id, k + 1),
        counter_uniform(seed, id, k + 2),
    );
    DVec3::new(half[0] * (2.0 * u - 1.0), half[1] * (2.0 * v - 1.0), z(w))
}

/// The centre of a sphere of radius `r` drawn uniformly over the cross-section of a
/// cylinder of radius `rc` about the z axis (clear of its wall by 0.1 % of r), from the
/// counters k, k + 1, k + 2 of (seed, id): (u, v, w) give the radius √u, the angle 2πv,
/// and `z(w)` the height.
pub fn cylinder_point(
    seed: u64,
    id: u64,
    k: u64,
    rc: f64,
    r: f64,
    z: impl Fn(f64) -> f64,
) -> DVec3 {
    let (u, v, w) = (
        counter_uniform(seed, id, k),
        counter_uniform(seed, id, k + 1),
        counter_uniform(seed, id, k + 2),
    );
    let rho = (rc - r * 1.001) * u.sqrt();
    let phi = 2.0 * std::f64::consts::PI * v;
    DVec3::new(rho * libm::cos(phi), rho * libm::sin(phi), z(w))
}
