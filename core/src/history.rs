//! Contact history ("springs": ξ, and the rolling torque where the rolling model has
//! one), stored beside the candidate lists (docs/architecture.md, determinism rule 4:
//! history is keyed by identity).
//!
//! Each candidate pair and each wall candidate of the neighbour list has one slot: the
//! spring ξ of the contact and whether the contact existed at the last force evaluation.
//! The force loop reads and writes its own slot — no search, no per-particle list, no
//! capacity to overflow — and a slot whose contact has ended is reset to ξ = 0, which is
//! exactly what a contact that starts again begins with.
//!
//! When the list is rebuilt the springs are carried over by identity: the live ones are
//! gathered under the storage slot of their owner (the pair's lower id, or the particle
//! of a wall contact) and looked up again by partner key for each new candidate, in time
//! linear in the number of contacts (the way LAMMPS' `fix neigh/history` does it). When
//! storage changes between builds (removal, insertion, a restored or decomposed world),
//! the springs are first *detached* into a list keyed by owner id, and the next build
//! attaches them again. Identity, not storage, decides which spring a contact gets: the
//! trajectory never depends on when the list was built or how storage is ordered.

use alloc::vec::Vec;
use glam::DVec3;

/// Keys at or above this value name walls: `WALL_KEY + wall index`.
pub const WALL_KEY: u32 = 0xFFFF_0000;

/// One tangential spring ξ, as stored in checkpoints and sent between domains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// Partner: the other particle's id, or `WALL_KEY + wall index`.
    pub key: u32,
    /// The wall's feature (`walls::Shape::near`); 0 for pairs and for walls with one.
    pub feature: u32,
    /// Tangential displacement ξ, m.
    pub xi: DVec3,
    /// The rolling spring's torque M, N·m (zero unless the rolling model has history,
    /// `RollingModel::Epsd2`).
    pub roll: DVec3,
}

/// The springs of the candidate lists, one slot per candidate, and the carry-over
/// between builds. All buffers are kept between builds: no allocation in steady state.
#[derive(Clone, Debug, Default)]
pub struct History {
    /// ξ per candidate pair (zero when the pair is not in contact).
    pub(crate) pair_xi: Vec<DVec3>,
    /// Whether each candidate pair was in contact at the last evaluation.
    pub(crate) pair_on: Vec<bool>,
    /// ξ per wall candidate (zero when not in contact).
    pub(crate) wall_xi: Vec<DVec3>,
    /// Whether each wall candidate was in contact at the last evaluation.
    pub(crate) wall_on: Vec<bool>,
    /// The rolling spring's torque per candidate pair and per wall candidate, where the
    /// rolling model has history (else empty). A slot's value counts only while its
    /// `on` says the contact exists: a new contact starts from zero without a reset.
    pub(crate) pair_roll: Vec<DVec3>,
    pub(crate) wall_roll: Vec<DVec3>,
    /// Springs detached from the lists while storage changes: (owner id, spring).
    pub(crate) loose: Vec<(u32, Spring)>,
    /// Whether the springs live in `loose` (true) or in the list slots (false).
    pub(crate) detached: bool,
    // Carry-over scratch: springs bucketed by the owner's storage slot (CSR).
    start: Vec<u32>,
    bucket: Vec<Spring>,
    fill: Vec<u32>,
}

impl Spring {
    /// The order springs are stored, hashed and checkpointed in: by partner key, then
    /// feature. As one word, the key in the low half: for feature 0 the word is the key,
    /// so a scene without multi-feature walls hashes what it always did.
    #[inline]
    pub fn sort_key(&self) -> u64 {
        self.key as u64 | (self.feature as u64) << 32
    }
}

impl History {
    /// Bucket `springs` (owner slot, spring) by owner slot for [`History::take`], for
    /// `n` slots. Order inside a bucket does not matter (lookups are by key).
    pub(crate) fn bucket(&mut self, n: usize, springs: &[(u32, Spring)]) {
        self.start.clear();
        self.start.resize(n + 1, 0);
        for &(slot, _) in springs {
            self.start[slot as usize + 1] += 1;
        }
        for k in 0..n {
            self.start[k + 1] += self.start[k];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..n]);
        self.bucket.clear();
        self.bucket.resize(
            self.start[n] as usize,
            Spring {
                key: 0,
                feature: 0,
                xi: DVec3::ZERO,
                roll: DVec3::ZERO,
            },
        );
        for &(slot, s) in springs {
            let f = &mut self.fill[slot as usize];
            self.bucket[*f as usize] = s;
            *f += 1;
        }
    }

    /// The bucketed spring of owner `slot` with partner `key` at `feature`, if any.
    #[inline]
    pub(crate) fn take(&self, slot: usize, key: u32, feature: u32) -> Option<&Spring> {
        let (s, e) = (self.start[slot] as usize, self.start[slot + 1] as usize);
        self.bucket[s..e]
            .iter()
            .find(|b| b.key == key && b.feature == feature)
    }

    /// Whether any spring was bucketed (a world without friction has none).
    pub(crate) fn bucket_is_empty(&self) -> bool {
        self.bucket.is_empty()
    }
}
