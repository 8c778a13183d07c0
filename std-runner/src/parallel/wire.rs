//! The wire format of what ranks send each other when they do not share memory (MPI):
//! particle states, ghost updates and removed particles as flat `u64` words, so one MPI
//! datatype carries everything. Every value keeps its bits: an `f64` travels as its bit
//! pattern and an `i64` as its two's-complement word, so a decoded state is
//! equal to the encoded one and the decomposition stays bit-identical to serial.

use glam::{DQuat, DVec3};
use silodem_core::history::Spring;
use silodem_core::world::{GhostUpdate, RawParticle, Removed};

/// Words of a [`RawParticle`] without its springs.
pub const PARTICLE_WORDS: usize = 22;
/// Words of one spring (and [`ROLL_WORDS`] more each when the particle's springs carry
/// a rolling torque).
pub const SPRING_WORDS: usize = 4;
/// Words of one spring's rolling torque.
pub const ROLL_WORDS: usize = 3;
/// Bit of a particle's spring count that says its springs carry rolling torques: set
/// when some torque is not all zero bits, so a scene without them sends what it did.
const ROLLS: u64 = 1 << 63;
/// Words of a [`GhostUpdate`].
pub const GHOST_WORDS: usize = 14;
/// Words of a [`Removed`].
pub const REMOVED_WORDS: usize = 9;

/// A message that does not decode (a truncated or corrupted buffer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WireError {
    /// What was being decoded.
    pub what: &'static str,
    /// Words left when it ran out.
    pub words_left: usize,
}

impl std::fmt::Display for WireError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "a {} message ended early ({} words left): the ranks run different builds",
            self.what, self.words_left
        )
    }
}

impl std::error::Error for WireError {}

fn put_i64s(out: &mut Vec<u64>, v: &[i64; 3]) {
    for &x in v {
        out.push(x as u64);
    }
}

fn put_f64(out: &mut Vec<u64>, v: f64) {
    out.push(v.to_bits());
}

fn put_quat(out: &mut Vec<u64>, q: DQuat) {
    for v in [q.x, q.y, q.z, q.w] {
        put_f64(out, v);
    }
}

/// A reader over words that fails (instead of panicking) past the end.
struct Reader<'a> {
    words: &'a [u64],
    what: &'static str,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u64], WireError> {
        if self.words.len() < n {
            return Err(WireError {
                what: self.what,
                words_left: self.words.len(),
            });
        }
        let (head, tail) = self.words.split_at(n);
        self.words = tail;
        Ok(head)
    }
    fn word(&mut self) -> Result<u64, WireError> {
        Ok(self.take(1)?[0])
    }
    fn f64(&mut self) -> Result<f64, WireError> {
        Ok(f64::from_bits(self.word()?))
    }
    fn i64s(&mut self) -> Result<[i64; 3], WireError> {
        let w = self.take(3)?;
        Ok([w[0] as i64, w[1] as i64, w[2] as i64])
    }
    fn dvec3(&mut self) -> Result<DVec3, WireError> {
        Ok(DVec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    fn quat(&mut self) -> Result<DQuat, WireError> {
        let (x, y, z, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
        Ok(DQuat::from_xyzw(x, y, z, w))
    }
}

/// Append `p` (with its springs) to `out`.
pub fn put_particle(out: &mut Vec<u64>, p: &RawParticle) {
    out.push(p.id as u64 | (p.material as u64) << 32);
    put_f64(out, p.radius);
    out.extend(p.pos.iter().map(|&x| x as u64));
    put_i64s(out, &p.mom);
    put_i64s(out, &p.ang);
    put_i64s(out, &p.force);
    put_i64s(out, &p.torque);
    put_quat(out, p.quat);
    let rolls = p
        .springs
        .iter()
        .any(|s| s.roll.to_array().iter().any(|x| x.to_bits() != 0));
    out.push(p.springs.len() as u64 | if rolls { ROLLS } else { 0 });
    for s in &p.springs {
        // The key and, in the high half, the wall feature.
        out.push(s.sort_key());
        for v in [s.xi.x, s.xi.y, s.xi.z] {
            put_f64(out, v);
        }
        if rolls {
            for v in [s.roll.x, s.roll.y, s.roll.z] {
                put_f64(out, v);
            }
        }
    }
}

/// Every particle of `words` (as [`put_particle`] wrote them one after another).
pub fn particles(words: &[u64]) -> Result<Vec<RawParticle>, WireError> {
    let mut r = Reader {
        words,
        what: "particle",
    };
    let mut out = Vec::new();
    while !r.words.is_empty() {
        let head = r.word()?;
        let radius = r.f64()?;
        let pos = r.i64s()?;
        let (mom, ang, force, torque) = (r.i64s()?, r.i64s()?, r.i64s()?, r.i64s()?);
        let quat = r.quat()?;
        let count = r.word()?;
        let (n, rolls) = ((count & !ROLLS) as usize, count & ROLLS != 0);
        let mut springs = Vec::with_capacity(n.min(r.words.len() / SPRING_WORDS));
        for _ in 0..n {
            let word = r.word()?;
            let xi = r.dvec3()?;
            let roll = if rolls { r.dvec3()? } else { DVec3::ZERO };
            springs.push(Spring {
                key: word as u32,
                feature: (word >> 32) as u32,
                xi,
                roll,
            });
        }
        out.push(RawParticle {
            id: head as u32,
            material: (head >> 32) as u16,
            radius,
            pos,
            mom,
            ang,
            force,
            torque,
            quat,
            springs,
        });
    }
    Ok(out)
}

/// Append the ghost update `u` to `out`.
pub fn put_ghost(out: &mut Vec<u64>, u: &GhostUpdate) {
    out.push(u.id as u64);
    out.extend(u.pos.iter().map(|&x| x as u64));
    put_i64s(out, &u.mom);
    put_i64s(out, &u.ang);
    put_quat(out, u.quat);
}

/// Every ghost update of `words`, appended to `out`.
pub fn ghosts(words: &[u64], out: &mut Vec<GhostUpdate>) -> Result<(), WireError> {
    let mut r = Reader {
        words,
        what: "ghost update",
    };
    while !r.words.is_empty() {
        let id = r.word()? as u32;
        let pos = r.i64s()?;
        let (mom, ang) = (r.i64s()?, r.i64s()?);
        out.push(GhostUpdate {
            id,
            pos,
            mom,
            ang,
            quat: r.quat()?,
        });
    }
    Ok(())
}

/// Append the removed particle `x` to `out`.
pub fn put_removed(out: &mut Vec<u64>, x: &Removed) {
    // The id in the low 32 bits, the material above them.
    out.push(x.id as u64 | (x.material as u64) << 32);
    put_f64(out, x.mass);
    put_f64(out, x.radius);
    for v in [x.position, x.velocity] {
        for c in [v.x, v.y, v.z] {
            put_f64(out, c);
        }
    }
}

/// Every removed particle of `words`.
pub fn removed(words: &[u64]) -> Result<Vec<Removed>, WireError> {
    let mut r = Reader {
        words,
        what: "removed particle",
    };
    let mut out = Vec::new();
    while !r.words.is_empty() {
        let head = r.word()?;
        let (id, material) = (head as u32, (head >> 32) as u16);
        let (mass, radius) = (r.f64()?, r.f64()?);
        out.push(Removed {
            id,
            mass,
            radius,
            material,
            position: r.dvec3()?,
            velocity: r.dvec3()?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particle(id: u32, springs: usize) -> RawParticle {
        RawParticle {
            id,
            material: 3,
            radius: 0.0029 + id as f64 * 1e-7,
            pos: [-(1 << 50) - id as i64, 7, i64::MAX - 1],
            mom: [i64::MIN + 5, -1, (1 << 60) + id as i64],
            ang: [i64::MAX, 0, -(1 << 40)],
            force: [-3, 1 << 62, i64::MIN],
            torque: [1, -(1 << 32), 1 << 31],
            quat: DQuat::from_xyzw(0.1, -0.0, 0.3, f64::MIN_POSITIVE),
            springs: (0..springs)
                .map(|k| Spring {
                    key: u32::MAX - k as u32,
                    feature: (k as u32).wrapping_mul(0x9E37_79B9),
                    xi: DVec3::new(1e-300, -0.0, k as f64),
                    roll: DVec3::ZERO,
                })
                .collect(),
        }
    }

    #[test]
    fn rolling_torques_travel_only_with_the_springs_that_carry_them() {
        let mut p = particle(7, 3);
        let plain = {
            let mut w = Vec::new();
            put_particle(&mut w, &p);
            w
        };
        assert_eq!(plain.len(), PARTICLE_WORDS + 3 * SPRING_WORDS);
        // One torque of −0.0 (not zero bits) is enough for all three to travel.
        p.springs[1].roll = DVec3::new(0.0, -0.0, 0.0);
        p.springs[2].roll = DVec3::new(2.5e-7, -1e-300, f64::MAX);
        let mut w = Vec::new();
        put_particle(&mut w, &p);
        assert_eq!(w.len(), PARTICLE_WORDS + 3 * (SPRING_WORDS + ROLL_WORDS));
        let back = particles(&w).unwrap();
        assert_eq!(back[0], p);
        assert_eq!(back[0].springs[1].roll.y.to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn particles_round_trip_bit_for_bit_with_their_springs() {
        let ps = [particle(0, 0), particle(9, 3), particle(u32::MAX, 1)];
        let mut w = Vec::new();
        for p in &ps {
            put_particle(&mut w, p);
        }
        assert_eq!(w.len(), 3 * PARTICLE_WORDS + 4 * SPRING_WORDS);
        let back = particles(&w).unwrap();
        assert_eq!(back, ps);
        // -0.0 == 0.0 for PartialEq: compare the bits too.
        assert_eq!(back[1].quat.y.to_bits(), (-0.0f64).to_bits());
        assert_eq!(back[1].springs[0].xi.y.to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn ghosts_and_removed_round_trip() {
        let p = particle(42, 0);
        let u = GhostUpdate {
            id: p.id,
            pos: p.pos,
            mom: p.mom,
            ang: p.ang,
            quat: p.quat,
        };
        let mut w = Vec::new();
        put_ghost(&mut w, &u);
        put_ghost(&mut w, &u);
        assert_eq!(w.len(), 2 * GHOST_WORDS);
        let mut back = Vec::new();
        ghosts(&w, &mut back).unwrap();
        assert_eq!(back, [u, u]);
        let x = Removed {
            id: 7,
            mass: 1.5e-4,
            radius: 0.0029,
            material: 3,
            position: DVec3::new(0.0, -0.011, 1e-9),
            velocity: DVec3::new(-0.2, 0.0, -1.0),
        };
        let mut w = Vec::new();
        put_removed(&mut w, &x);
        assert_eq!(w.len(), REMOVED_WORDS);
        assert_eq!(removed(&w).unwrap(), [x]);
    }

    #[test]
    fn a_truncated_message_is_an_error_not_a_panic() {
        let mut w = Vec::new();
        put_particle(&mut w, &particle(1, 2));
        for cut in [1, PARTICLE_WORDS - 1, PARTICLE_WORDS + 3] {
            let e = particles(&w[..cut]).unwrap_err();
            assert_eq!(e.what, "particle");
        }
        let mut g = Vec::new();
        assert!(ghosts(&[1, 2, 3], &mut g).is_err());
        assert!(removed(&[1; REMOVED_WORDS + 1]).is_err());
    }
}
