//! How contact contributions are summed per particle: the one seam between the force
//! loop and the two accumulation modes (docs/architecture.md, determinism rule 2).
//!
//! * [`FixedSums`] — the default: each contribution is converted to the scene's integer
//!   units ([`Units`]: 2^-k N, 2^-k' N·m) and added as an `i64`, checked for overflow, so the sum does not depend on the
//!   order contacts are visited;
//! * [`FloatSums`] — plain f64 sums in visiting order, converted once per particle at the
//!   end: cheaper, but order-dependent (kept to measure what determinism costs).
//!
//! The force loop is generic over [`Accumulate`] and monomorphised for each, so the pair
//! and wall tails are written once and the default mode pays nothing for the seam.

use super::{add3, sub3};
use crate::fixed::Units;
use alloc::vec::Vec;
use glam::DVec3;

/// The per-particle force and torque sums the next half kick reads (integer units).
pub(crate) struct Sums<'a> {
    /// Force on each particle, force units.
    pub force: &'a mut [[i64; 3]],
    /// Torque on each particle, torque units.
    pub torque: &'a mut [[i64; 3]],
    /// The scene's units.
    pub units: Units,
}

/// The lever of a tangential force: c = n̂ × F_t, and the distances a_i, a_j from the
/// centres to the contact point (τ_i = −a_i c, τ_j = −a_j c).
#[derive(Clone, Copy, Default)]
pub(crate) struct Lever {
    /// n̂ × F_t, N.
    pub c: DVec3,
    /// Distance from i's centre to the contact point, m.
    pub ai: f64,
    /// Distance from j's centre to the contact point, m.
    pub aj: f64,
}

/// A way of summing contributions. Every method returns `false` when a contribution
/// cannot be represented (non-finite or beyond the fixed-point limits); the caller
/// reports which contact it was.
pub(crate) trait Accumulate {
    /// Start an evaluation over `n` particles (the sums are already zero).
    fn begin(&mut self, n: usize);
    /// Pair contact: `f` on i, −`f` on j, and the torques of `lever` (with friction).
    fn pair(&mut self, s: &mut Sums, i: usize, j: usize, f: DVec3, lever: Option<Lever>) -> bool;
    /// Wall contact on particle k: force `f` and torque `torque` (with friction).
    fn wall(&mut self, s: &mut Sums, k: usize, f: DVec3, torque: Option<DVec3>) -> bool;
    /// End the evaluation: `Err(k)` names a particle whose sum cannot be represented.
    fn finish(&mut self, s: &mut Sums) -> Result<(), usize>;
}

/// A vector in the scene's force units (`torque`: false) or torque units (true).
#[inline(always)]
fn fixed3(v: DVec3, units: &Units, torque: bool) -> Option<[i64; 3]> {
    let to = |x: f64| {
        if torque {
            units.torque(x)
        } else {
            units.force(x)
        }
    };
    Some([to(v.x)?, to(v.y)?, to(v.z)?])
}

/// Deterministic integer sums (the default).
pub(crate) struct FixedSums;

impl Accumulate for FixedSums {
    #[inline(always)]
    fn begin(&mut self, _n: usize) {}

    #[inline(always)]
    fn pair(&mut self, s: &mut Sums, i: usize, j: usize, f: DVec3, lever: Option<Lever>) -> bool {
        let Some(fi) = fixed3(f, &s.units, false) else {
            return false;
        };
        let mut ok = add3(&mut s.force[i], &fi);
        ok &= sub3(&mut s.force[j], &fi);
        if let Some(l) = lever {
            let Some(ti) = fixed3(l.c * -l.ai, &s.units, true) else {
                return false;
            };
            // Equal lever arms (equal radii) give the same torque: convert once.
            let tj = if l.aj == l.ai {
                ti
            } else if let Some(tj) = fixed3(l.c * -l.aj, &s.units, true) {
                tj
            } else {
                return false;
            };
            ok &= add3(&mut s.torque[i], &ti);
            ok &= add3(&mut s.torque[j], &tj);
        }
        ok
    }

    #[inline(always)]
    fn wall(&mut self, s: &mut Sums, k: usize, f: DVec3, torque: Option<DVec3>) -> bool {
        let Some(fk) = fixed3(f, &s.units, false) else {
            return false;
        };
        let mut ok = add3(&mut s.force[k], &fk);
        if let Some(t) = torque {
            let Some(tk) = fixed3(t, &s.units, true) else {
                return false;
            };
            ok &= add3(&mut s.torque[k], &tk);
        }
        ok
    }

    #[inline(always)]
    fn finish(&mut self, _s: &mut Sums) -> Result<(), usize> {
        Ok(())
    }
}

/// Order-dependent f64 sums (the fast mode), kept between steps to avoid allocating.
#[derive(Clone, Debug, Default)]
pub(crate) struct FloatSums {
    force: Vec<DVec3>,
    torque: Vec<DVec3>,
}

impl Accumulate for FloatSums {
    fn begin(&mut self, n: usize) {
        self.force.clear();
        self.force.resize(n, DVec3::ZERO);
        self.torque.clear();
        self.torque.resize(n, DVec3::ZERO);
    }

    #[inline(always)]
    fn pair(&mut self, _s: &mut Sums, i: usize, j: usize, f: DVec3, lever: Option<Lever>) -> bool {
        self.force[i] += f;
        self.force[j] -= f;
        if let Some(l) = lever {
            self.torque[i] += l.c * -l.ai;
            self.torque[j] += l.c * -l.aj;
        }
        true
    }

    #[inline(always)]
    fn wall(&mut self, _s: &mut Sums, k: usize, f: DVec3, torque: Option<DVec3>) -> bool {
        self.force[k] += f;
        if let Some(t) = torque {
            self.torque[k] += t;
        }
        true
    }

    fn finish(&mut self, s: &mut Sums) -> Result<(), usize> {
        let mut bad = None;
        for k in 0..self.force.len() {
            match (
                fixed3(self.force[k], &s.units, false),
                fixed3(self.torque[k], &s.units, true),
            ) {
                (Some(f), Some(t)) => {
                    s.force[k] = f;
                    s.torque[k] = t;
                }
                _ => {
                    bad.get_or_insert(k);
                }
            }
        }
        match bad {
            Some(k) => Err(k),
            None => Ok(()),
        }
    }
}
