//! How contact contributions are summed per particle: the one seam between the force
//! loop and the two accumulation modes (docs/architecture.md, determinism rule 2).
//!
//! * [`FixedSums`] — the default: each contribution is converted to the scene's integer
//!   units ([`Units`]: 2^-k N, 2^-k' N·m) and added as a wrapping `i64` whose wraps are
//!   noted, so the sum and its out-of-range error do not depend on the order contacts
//!   are visited;
//! * [`FloatSums`] — plain f64 sums in visiting order, converted once per particle at the
//!   end: cheaper, but order-dependent (kept to measure what determinism costs).
//!
//! The force loop is generic over [`Accumulate`] and monomorphised for each, so the pair
//! and wall tails are written once and the default mode pays nothing for the seam.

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
    /// Particle ids (an error names the lowest, whatever the storage order).
    pub ids: &'a [u32],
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
    /// A pure couple: torque `m` on i and −m on j (rolling resistance).
    fn couple(&mut self, s: &mut Sums, i: usize, j: usize, m: DVec3) -> bool;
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

/// One wrap of a sum past the `i64` range: particle slot, axis (0–2 force, 3–5 torque)
/// and direction (+1 past the top, −1 past the bottom).
#[derive(Clone, Copy, Debug)]
struct Wrap {
    slot: u32,
    axis: u8,
    dir: i8,
}

/// Deterministic integer sums (the default). The adds wrap, so every sum is the exact
/// sum mod 2^64 in any contact order; each wrap is noted (rare: only a sum beyond
/// 2^63 units wraps), and a particle whose wraps do not cancel has a sum out of range,
/// an error that, like the sums, does not depend on the order contacts were visited
/// (a checked add would fail for +a +a −a and not for +a −a +a).
#[derive(Clone, Debug, Default)]
pub(crate) struct FixedSums {
    wraps: Vec<Wrap>,
}

/// acc ± v (`sign` +1 or −1), wrapping; each component that wraps is noted in `wraps`.
#[inline(always)]
fn add_noting_wraps(
    acc: &mut [i64; 3],
    v: &[i64; 3],
    sign: i8,
    slot: usize,
    torque: bool,
    wraps: &mut Vec<Wrap>,
) {
    let mut wrapped = [false; 3];
    for c in 0..3 {
        let (x, o) = if sign > 0 {
            acc[c].overflowing_add(v[c])
        } else {
            acc[c].overflowing_sub(v[c])
        };
        acc[c] = x;
        wrapped[c] = o;
    }
    if wrapped[0] | wrapped[1] | wrapped[2] {
        note_wraps(wrapped, v, sign, slot, torque, wraps);
    }
}

#[cold]
#[inline(never)]
fn note_wraps(
    wrapped: [bool; 3],
    v: &[i64; 3],
    sign: i8,
    slot: usize,
    torque: bool,
    wraps: &mut Vec<Wrap>,
) {
    for c in 0..3 {
        if wrapped[c] {
            // Adding a positive value (or subtracting a negative one) wraps past the top.
            let up = (v[c] > 0) == (sign > 0);
            wraps.push(Wrap {
                slot: slot as u32,
                axis: c as u8 + if torque { 3 } else { 0 },
                dir: if up { 1 } else { -1 },
            });
        }
    }
}

impl Accumulate for FixedSums {
    #[inline(always)]
    fn begin(&mut self, _n: usize) {
        self.wraps.clear();
    }

    #[inline(always)]
    fn pair(&mut self, s: &mut Sums, i: usize, j: usize, f: DVec3, lever: Option<Lever>) -> bool {
        let Some(fi) = fixed3(f, &s.units, false) else {
            return false;
        };
        let w = &mut self.wraps;
        add_noting_wraps(&mut s.force[i], &fi, 1, i, false, w);
        add_noting_wraps(&mut s.force[j], &fi, -1, j, false, w);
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
            add_noting_wraps(&mut s.torque[i], &ti, 1, i, true, w);
            add_noting_wraps(&mut s.torque[j], &tj, 1, j, true, w);
        }
        true
    }

    #[inline(always)]
    fn couple(&mut self, s: &mut Sums, i: usize, j: usize, m: DVec3) -> bool {
        let Some(t) = fixed3(m, &s.units, true) else {
            return false;
        };
        let w = &mut self.wraps;
        add_noting_wraps(&mut s.torque[i], &t, 1, i, true, w);
        add_noting_wraps(&mut s.torque[j], &t, -1, j, true, w);
        true
    }

    #[inline(always)]
    fn wall(&mut self, s: &mut Sums, k: usize, f: DVec3, torque: Option<DVec3>) -> bool {
        let Some(fk) = fixed3(f, &s.units, false) else {
            return false;
        };
        add_noting_wraps(&mut s.force[k], &fk, 1, k, false, &mut self.wraps);
        if let Some(t) = torque {
            let Some(tk) = fixed3(t, &s.units, true) else {
                return false;
            };
            add_noting_wraps(&mut s.torque[k], &tk, 1, k, true, &mut self.wraps);
        }
        true
    }

    #[inline(always)]
    fn finish(&mut self, s: &mut Sums) -> Result<(), usize> {
        if self.wraps.is_empty() {
            return Ok(());
        }
        // Net wraps per (slot, axis): a sum whose wraps cancel is in range (and exact).
        self.wraps.sort_unstable_by_key(|w| (w.slot, w.axis));
        let mut bad: Option<usize> = None;
        for run in self
            .wraps
            .chunk_by(|a, b| (a.slot, a.axis) == (b.slot, b.axis))
        {
            let net: i64 = run.iter().map(|w| w.dir as i64).sum();
            let k = run[0].slot as usize;
            if net != 0 && bad.is_none_or(|b| s.ids[k] < s.ids[b]) {
                bad = Some(k);
            }
        }
        self.wraps.clear();
        match bad {
            Some(k) => Err(k),
            None => Ok(()),
        }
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
    fn couple(&mut self, _s: &mut Sums, i: usize, j: usize, m: DVec3) -> bool {
        self.torque[i] += m;
        self.torque[j] -= m;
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

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    /// 40 contributions of nearly the per-contact limit on one particle, up and then
    /// down: the running sum passes 2^63 on the way (a checked add would fail), the net
    /// sum is in range, so the result is exact and Ok in any order; the same 40 up alone
    /// are out of range, an error whatever the order.
    #[test]
    fn a_sum_out_of_range_is_an_error_whatever_the_order_of_its_contributions() {
        let units = Units {
            force_bits: 40,
            torque_bits: 50,
        };
        let f = DVec3::new(0.99 * units.force_limit(), 0.0, 0.0);
        let run = |signs: &[f64]| {
            let mut force = [[0i64; 3]; 2];
            let mut torque = [[0i64; 3]; 2];
            let ids = [9u32, 4];
            let mut sums = Sums {
                force: &mut force,
                torque: &mut torque,
                units,
                ids: &ids,
            };
            let mut acc = FixedSums::default();
            acc.begin(2);
            for &sign in signs {
                assert!(acc.wall(&mut sums, 1, f * sign, None));
            }
            (acc.finish(&mut sums), force[1][0])
        };
        let up_down: Vec<f64> = (0..80).map(|k| if k < 40 { 1.0 } else { -1.0 }).collect();
        let alternating: Vec<f64> = (0..80)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert_eq!(run(&up_down), (Ok(()), 0));
        assert_eq!(run(&alternating), (Ok(()), 0));
        let mut tilted = up_down.clone();
        tilted[79] = 1.0;
        let one = units.force(f.x).unwrap();
        assert_eq!(run(&tilted), (Ok(()), 2 * one));
        let up = vec![1.0; 40];
        assert_eq!(run(&up).0, Err(1));
        let down = vec![-1.0; 40];
        assert_eq!(run(&down).0, Err(1));
    }
}
