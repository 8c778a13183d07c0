//! Checkpoints: a versioned little-endian binary image of a world's state with a
//! checksum, and an opaque "extra" section for the caller (the runner stores its own
//! state there, so one file — written atomically by the caller — holds everything).
//!
//! Layout (all little-endian):
//! `magic "SILODEMK" | version u32 | config fingerprint u64 | force bits i32 | torque
//! bits i32 | steps u64 | walls u32 |
//! per wall: plugged u8 (bit 0: a bottom's or a plate with holes' plug; bit 1: a removal
//! time follows), rotation tag u8 (bit 7: a translation follows), 3 × f64,
//! [translation: kind u8, 7 × f64], [removal f64] | flags u8 (bit0 orientation, bit1
//! springs, bit2 float sums, bit3 wall features) | particles u64 | per particle: id u32,
//! material u16, radius f64, pos 3×i64, mom 3×i64, ang 3×i64, force 3×i64, torque 3×i64,
//! [quat 4×f64], [springs: n u32, n × (key u32, [feature u32], ξ 3×f64), sorted by
//! (key, feature)] | extra length u64 | extra bytes | checksum u64`. A scene without
//! multi-feature walls writes no feature, one without a translating wall no translation
//! and one without a removal no removal, so its images are those of earlier builds.
//!
//! Version 3 (this one) came with the `i64` momenta and sums in units the plan chooses per
//! scene ([`crate::fixed::Units`], stored so that a plan with other units is refused).
//! Versions 1 and 2 held `i128` momenta in the fixed units of older builds: their runs
//! continue with the same bits only on such a build (commit d46e1a0 or earlier), so
//! they are refused with that advice rather than converted.
//!
//! Only stored state is written; everything derived (masses, velocities, gravity) is
//! recomputed on restore with the same formulas, so a restored run continues with the
//! same bits. Forces and torques are stored because the next half kick uses them.

use crate::config::Config;
use crate::hash::StateHasher;
use crate::history::Spring;
use crate::material::ContactModel;
use crate::plan::Plan;
use crate::walls::{FrequencySchedule, Translation, WallChange, WallShape};
use crate::world::{RawParticle, World};
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;
use glam::{DQuat, DVec3};

/// The plugged byte's bit that says a removal time follows the wall's motion words.
const REMOVED: u8 = 2;

/// The flags byte: bit 0 orientation, bit 1 springs, bit 2 float sums, bit 3 wall
/// features on springs (each spring then carries its feature after its key).
fn flags(models: &crate::plan::Models, float: bool) -> u8 {
    models.orientation as u8
        | (models.tangential as u8) << 1
        | (float as u8) << 2
        | (models.wall_features as u8) << 3
        | (models.rolling_history as u8) << 4
}

/// Bit of a wall's rotation tag that says a translation record follows.
const TRANSLATES: u8 = 0x80;

/// A translation as a kind byte and seven words (unused words 0).
fn translation_words(m: Translation) -> (u8, [f64; 7]) {
    match m {
        Translation::Linear {
            velocity: [x, y, z],
            start,
            stop,
        } => (1, [x, y, z, start, stop, 0.0, 0.0]),
        Translation::Vibration {
            amplitude,
            frequency,
            direction: [x, y, z],
            start,
            stop,
        } => (2, [amplitude, frequency, x, y, z, start, stop]),
    }
}

/// The inverse of [`translation_words`]; `None` for an unknown kind.
fn translation_of(kind: u8, w: [f64; 7]) -> Option<Translation> {
    match kind {
        1 => Some(Translation::Linear {
            velocity: [w[0], w[1], w[2]],
            start: w[3],
            stop: w[4],
        }),
        2 => Some(Translation::Vibration {
            amplitude: w[0],
            frequency: w[1],
            direction: [w[2], w[3], w[4]],
            start: w[5],
            stop: w[6],
        }),
        _ => None,
    }
}

/// File magic.
pub const MAGIC: &[u8; 8] = b"SILODEMK";
/// Format version written by this build.
pub const VERSION: u32 = 3;

/// Why a checkpoint could not be restored.
#[derive(Clone, Debug, PartialEq)]
pub enum CheckpointError {
    /// Not a silodem checkpoint.
    BadMagic,
    /// Written by an incompatible version.
    UnsupportedVersion(u32),
    /// Ends early.
    Truncated,
    /// The checksum does not match: the file is corrupted.
    ChecksumMismatch {
        /// Stored value.
        stored: u64,
        /// Computed value.
        computed: u64,
    },
    /// Written for a different scene (physics parameters differ).
    SceneMismatch,
    /// A field holds an impossible value.
    Invalid(String),
}

impl fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckpointError::BadMagic => write!(f, "not a silodem checkpoint (bad magic)"),
            CheckpointError::UnsupportedVersion(v) => write!(
                f,
                "checkpoint format version {v} is not supported (this build reads version {VERSION}){}",
                if *v < VERSION {
                    "; versions 1 and 2 hold i128 momenta in the units of builds up to commit \
                     d46e1a0: resume the run with such a build to keep its bits"
                } else {
                    ""
                }
            ),
            CheckpointError::Truncated => write!(f, "checkpoint is truncated"),
            CheckpointError::ChecksumMismatch { stored, computed } => write!(
                f,
                "checkpoint is corrupted: checksum {stored:016x} stored, {computed:016x} computed"
            ),
            CheckpointError::SceneMismatch => write!(
                f,
                "checkpoint was written for a different scene (physics parameters differ)"
            ),
            CheckpointError::Invalid(what) => write!(f, "checkpoint holds an invalid value: {what}"),
        }
    }
}

/// Checksum of a byte string (the state hasher over little-endian 8-byte words).
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h = StateHasher::new();
    let mut chunks = bytes.chunks_exact(8);
    for c in &mut chunks {
        h.word(u64::from_le_bytes(c.try_into().expect("8 bytes")));
    }
    let mut tail = [0u8; 8];
    let rest = chunks.remainder();
    tail[..rest.len()].copy_from_slice(rest);
    h.word(u64::from_le_bytes(tail));
    h.word(bytes.len() as u64);
    h.finish()
}

/// Fingerprint of everything in a config that fixes the physics (not the runtime wall
/// state — plug and rotation — which the checkpoint stores itself).
pub fn config_fingerprint(c: &Config) -> u64 {
    let mut h = StateHasher::new();
    h.f64(c.dt);
    for x in c.gravity.to_array() {
        h.f64(x);
    }
    for x in c.origin.to_array() {
        h.f64(x);
    }
    h.f64(c.impact_velocity);
    h.f64(c.skin);
    h.word(c.track_orientation as u64);
    h.word(c.materials.len() as u64);
    for m in &c.materials {
        h.f64(m.density);
        h.f64(m.youngs_modulus);
        h.f64(m.poisson_ratio);
    }
    match &c.contact {
        ContactModel::Effective {
            youngs_modulus,
            shear_modulus,
            restitution,
            friction,
        } => {
            h.word(1);
            for x in [youngs_modulus, shear_modulus, restitution, friction] {
                h.f64(*x);
            }
        }
        ContactModel::Mixed {
            restitution,
            friction,
            rolling_friction,
            cohesion,
        } => {
            h.word(2);
            for x in restitution.iter().chain(friction.iter()) {
                h.f64(*x);
            }
            // The slots' tables, only where given (so a mixed scene without them keeps
            // its fingerprint).
            for (tag, table) in [
                (0x726f_6c6c_7461_6200, rolling_friction),
                (0x636f_6874_6162_0000, cohesion),
            ] {
                if !table.is_empty() {
                    h.word(tag);
                    for x in table {
                        h.f64(*x);
                    }
                }
            }
        }
    }
    c.law.fingerprint(&mut h);
    h.word(c.walls.len() as u64);
    for w in &c.walls {
        w.fingerprint(&mut h);
    }
    // A periodic box (absent from the words of a scene without one, so that their
    // fingerprints are what they were before boxes existed).
    for (a, p) in c.periodic.axes().iter().enumerate() {
        if let Some(p) = p {
            h.word(0x7065_7269_6f64_0000 | a as u64);
            h.f64(p.low);
            h.f64(p.length);
        }
    }
    h.finish()
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u16(&mut self, x: u16) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn i64(&mut self, x: i64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        let end = self.at.checked_add(n).ok_or(CheckpointError::Truncated)?;
        let s = self
            .bytes
            .get(self.at..end)
            .ok_or(CheckpointError::Truncated)?;
        self.at = end;
        Ok(s)
    }
    fn arr<const N: usize>(&mut self) -> Result<[u8; N], CheckpointError> {
        Ok(self.take(N)?.try_into().expect("length checked"))
    }
    fn u8(&mut self) -> Result<u8, CheckpointError> {
        Ok(self.arr::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, CheckpointError> {
        Ok(u16::from_le_bytes(self.arr()?))
    }
    fn u32(&mut self) -> Result<u32, CheckpointError> {
        Ok(u32::from_le_bytes(self.arr()?))
    }
    fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.arr()?))
    }
    fn i64(&mut self) -> Result<i64, CheckpointError> {
        Ok(i64::from_le_bytes(self.arr()?))
    }
    fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
}

fn invalid(what: impl fmt::Display) -> CheckpointError {
    CheckpointError::Invalid(alloc::format!("{what}"))
}

impl World {
    /// Serialise the state, with the caller's `extra` bytes, into a checkpoint image.
    pub fn checkpoint(&self, extra: &[u8]) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(64 + self.len() * 300 + extra.len()));
        w.0.extend_from_slice(MAGIC);
        w.u32(VERSION);
        w.u64(config_fingerprint(&self.plan().config));
        let units = self.plan().units;
        w.u32(units.force_bits as u32);
        w.u32(units.torque_bits as u32);
        w.u64(self.steps());
        w.u32(self.walls().len() as u32);
        for wall in self.walls() {
            w.u8(wall.shape.plugged() as u8 | if wall.removal.is_some() { REMOVED } else { 0 });
            let (tag, a, b, c) = match wall.rotation {
                None => (0, 0.0, 0.0, 0.0),
                Some(FrequencySchedule::Constant(f)) => (1, f, 0.0, 0.0),
                Some(FrequencySchedule::Step { start, frequency }) => (2, start, frequency, 0.0),
                Some(FrequencySchedule::Ramp {
                    start,
                    end,
                    frequency,
                }) => (3, start, end, frequency),
            };
            let moving = wall.translation.map(translation_words);
            w.u8(tag | if moving.is_some() { TRANSLATES } else { 0 });
            w.f64(a);
            w.f64(b);
            w.f64(c);
            if let Some((kind, words)) = moving {
                w.u8(kind);
                for x in words {
                    w.f64(x);
                }
            }
            if let Some(at) = wall.removal {
                w.f64(at);
            }
        }
        let models = self.plan().models;
        w.u8(flags(&models, self.float_mode()));
        w.u64(self.owned_count() as u64);
        for r in self.states() {
            w.u32(r.id);
            w.u16(r.material);
            w.f64(r.radius);
            for x in r.pos {
                w.i64(x);
            }
            for v in [r.mom, r.ang, r.force, r.torque] {
                for x in v {
                    w.i64(x);
                }
            }
            if models.orientation {
                for x in r.quat.to_array() {
                    w.f64(x);
                }
            }
            if models.tangential {
                w.u32(r.springs.len() as u32);
                for s in &r.springs {
                    w.u32(s.key);
                    if models.wall_features {
                        w.u32(s.feature);
                    }
                    w.f64(s.xi.x);
                    w.f64(s.xi.y);
                    w.f64(s.xi.z);
                    if models.rolling_history {
                        w.f64(s.roll.x);
                        w.f64(s.roll.y);
                        w.f64(s.roll.z);
                    }
                }
            }
        }
        w.u64(extra.len() as u64);
        w.0.extend_from_slice(extra);
        let sum = checksum(&w.0);
        w.u64(sum);
        w.0
    }

    /// Rebuild a world from a checkpoint image written for the same scene (`plan`).
    /// Returns the world and the caller's extra bytes. Never panics on bad input.
    pub fn restore(plan: Plan, bytes: &[u8]) -> Result<(World, Vec<u8>), CheckpointError> {
        let fingerprint = config_fingerprint(&plan.config);
        Self::restore_as(plan, fingerprint, bytes)
    }

    /// Rebuild a world for `plan` from the image of a bed that was settled, behind the
    /// plugs, for `bed`: a configuration that differs from `plan`'s at most in what
    /// plugged walls hide ([`crate::WallShape::behind_plug`]: a plugged bottom's orifice,
    /// a plugged plate's holes), which no sphere has felt, so the bed is the one `plan`
    /// would have settled. The world has `plan`'s walls with the image's runtime state
    /// (plugs, motions, removals); every wall where the two differ must still be plugged
    /// in the image. This is how a run branches from a bed settled once for several
    /// orifices (a sweep over D). Never panics on bad input.
    pub fn restore_behind_plugs(
        plan: Plan,
        bed: &Config,
        bytes: &[u8],
    ) -> Result<(World, Vec<u8>), CheckpointError> {
        let blind = |c: &Config| {
            let mut c = c.clone();
            for w in &mut c.walls {
                w.shape = w.shape.behind_plug();
            }
            config_fingerprint(&c)
        };
        if blind(bed) != blind(&plan.config) {
            return Err(CheckpointError::SceneMismatch);
        }
        let differ: Vec<usize> = (0..bed.walls.len())
            .filter(|&w| bed.walls[w] != plan.config.walls[w])
            .collect();
        let (world, extra) = Self::restore_as(plan, config_fingerprint(bed), bytes)?;
        if differ.iter().any(|&w| !world.walls()[w].shape.plugged()) {
            return Err(CheckpointError::SceneMismatch);
        }
        Ok((world, extra))
    }

    /// [`World::restore`] of an image whose configuration fingerprint is `fingerprint`.
    fn restore_as(
        plan: Plan,
        fingerprint: u64,
        bytes: &[u8],
    ) -> Result<(World, Vec<u8>), CheckpointError> {
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(CheckpointError::BadMagic);
        }
        if bytes.len() < 12 {
            return Err(CheckpointError::Truncated);
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if version != VERSION {
            return Err(CheckpointError::UnsupportedVersion(version));
        }
        if bytes.len() < 20 {
            return Err(CheckpointError::Truncated);
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let stored = u64::from_le_bytes(tail.try_into().expect("8 bytes"));
        let computed = checksum(body);
        if stored != computed {
            return Err(CheckpointError::ChecksumMismatch { stored, computed });
        }
        let mut r = Reader {
            bytes: body,
            at: 12,
        };
        if r.u64()? != fingerprint {
            return Err(CheckpointError::SceneMismatch);
        }
        let units = (r.u32()? as i32, r.u32()? as i32);
        if units != (plan.units.force_bits, plan.units.torque_bits) {
            return Err(CheckpointError::SceneMismatch);
        }
        let steps = r.u64()?;
        let n_walls = r.u32()? as usize;
        if n_walls != plan.config.walls.len() {
            return Err(CheckpointError::SceneMismatch);
        }
        let models = plan.models;
        let (r_min, r_max) = plan.radius_range;
        let n_mat = plan.material_count();
        let mut world = World::empty(plan);
        for wi in 0..n_walls {
            let plugged = r.u8()?;
            let tagged = r.u8()?;
            let (a, b, c) = (r.f64()?, r.f64()?, r.f64()?);
            let translation =
                if tagged & TRANSLATES != 0 {
                    let kind = r.u8()?;
                    let mut words = [0.0; 7];
                    for x in words.iter_mut() {
                        *x = r.f64()?;
                    }
                    Some(translation_of(kind, words).ok_or_else(|| {
                        invalid(alloc::format!("wall {wi} translation kind {kind}"))
                    })?)
                } else {
                    None
                };
            let removal = if plugged & REMOVED != 0 {
                Some(r.f64()?)
            } else {
                None
            };
            let plugged = plugged & !REMOVED;
            let tag = tagged & !TRANSLATES;
            let rotation = match tag {
                0 => None,
                1 => Some(FrequencySchedule::Constant(a)),
                2 => Some(FrequencySchedule::Step {
                    start: a,
                    frequency: b,
                }),
                3 => Some(FrequencySchedule::Ramp {
                    start: a,
                    end: b,
                    frequency: c,
                }),
                t => return Err(invalid(alloc::format!("wall {wi} rotation tag {t}"))),
            };
            match &mut world.walls_mut()[wi].shape {
                WallShape::Bottom(bp) => bp.plugged = plugged != 0,
                WallShape::HolePlate(hp) => hp.plugged = plugged != 0,
                _ if plugged != 0 => {
                    return Err(invalid(alloc::format!(
                        "wall {wi} is neither a bottom nor a plate with holes but is plugged"
                    )))
                }
                _ => {}
            }
            for change in [
                WallChange::Rotation(rotation),
                WallChange::Translation(translation),
                WallChange::Removal(removal),
            ] {
                world
                    .change_wall(wi, change)
                    .map_err(|e| invalid(alloc::format!("{e}")))?;
            }
        }
        let flags = r.u8()?;
        let float = world.plan().accumulation == crate::plan::Accumulation::Float;
        if flags != self::flags(&models, float) {
            return Err(CheckpointError::SceneMismatch);
        }
        let n = r.u64()?;
        // Each particle takes at least 134 bytes: refuse absurd counts before allocating.
        if n > (body.len() / 130) as u64 {
            return Err(CheckpointError::Truncated);
        }
        let mut seen: Vec<u32> = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let id = r.u32()?;
            let material = r.u16()?;
            let radius = r.f64()?;
            if material as usize >= n_mat {
                return Err(invalid(alloc::format!("particle {id} material {material}")));
            }
            if !(radius >= r_min && radius <= r_max) {
                return Err(invalid(alloc::format!("particle {id} radius {radius}")));
            }
            let pos = [r.i64()?, r.i64()?, r.i64()?];
            let mut v4 = [[0i64; 3]; 4];
            for v in v4.iter_mut() {
                for x in v.iter_mut() {
                    *x = r.i64()?;
                }
            }
            let quat = if models.orientation {
                let q = [r.f64()?, r.f64()?, r.f64()?, r.f64()?];
                if !q.iter().all(|x| x.is_finite()) {
                    return Err(invalid(alloc::format!("particle {id} orientation")));
                }
                DQuat::from_array(q)
            } else {
                DQuat::IDENTITY
            };
            let mut springs = Vec::new();
            if models.tangential {
                let count = r.u32()? as usize;
                // Each spring takes at least 28 bytes: refuse absurd counts first.
                if count > (body.len() - r.at) / 28 {
                    return Err(CheckpointError::Truncated);
                }
                let mut keys: Vec<u64> = Vec::with_capacity(count);
                for _ in 0..count {
                    let key = r.u32()?;
                    let feature = if models.wall_features { r.u32()? } else { 0 };
                    let xi = DVec3::new(r.f64()?, r.f64()?, r.f64()?);
                    if !xi.is_finite() {
                        return Err(invalid(alloc::format!("particle {id} spring")));
                    }
                    let roll = if models.rolling_history {
                        let m = DVec3::new(r.f64()?, r.f64()?, r.f64()?);
                        if !m.is_finite() {
                            return Err(invalid(alloc::format!("particle {id} rolling torque")));
                        }
                        m
                    } else {
                        DVec3::ZERO
                    };
                    let s = Spring {
                        key,
                        feature,
                        xi,
                        roll,
                    };
                    keys.push(s.sort_key());
                    springs.push(s);
                }
                keys.sort_unstable();
                if keys.windows(2).any(|w| w[0] == w[1]) {
                    return Err(invalid(alloc::format!(
                        "particle {id} has two springs with one key"
                    )));
                }
                springs.sort_unstable_by_key(Spring::sort_key);
            }
            seen.push(id);
            world.push_raw(RawParticle {
                id,
                material,
                radius,
                pos,
                mom: v4[0],
                ang: v4[1],
                force: v4[2],
                torque: v4[3],
                quat,
                springs,
            });
        }
        seen.sort_unstable();
        if seen.windows(2).any(|w| w[0] == w[1]) {
            return Err(invalid("duplicate particle ids"));
        }
        let extra_len = r.u64()?;
        if extra_len > body.len() as u64 {
            return Err(CheckpointError::Truncated);
        }
        let extra = r.take(extra_len as usize)?.to_vec();
        if r.at != body.len() {
            return Err(invalid("trailing bytes"));
        }
        world.set_steps(steps);
        Ok((world, extra))
    }
}
