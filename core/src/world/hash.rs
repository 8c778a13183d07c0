//! The state hash: the raw bits of the stored state in id order, independent of storage
//! order and decomposition.

use super::{RawParticle, World};
use crate::hash::StateHasher;
use alloc::vec::Vec;

impl World {
    /// Fingerprint of the state: raw bits of positions, momenta, angular momenta,
    /// orientations and springs, visited in id order (springs sorted by key), so it
    /// does not depend on storage order. Derived values (velocities) are not hashed.
    pub fn state_hash(&self) -> u64 {
        let mut owned = self.states();
        hash_states(self.steps, &mut owned, &self.plan.models)
    }
}

/// The state hash of a set of particle states at step `steps` (see
/// [`World::state_hash`]); sorts `states` by id.
pub fn hash_states(steps: u64, states: &mut [RawParticle], models: &crate::plan::Models) -> u64 {
    states.sort_unstable_by_key(|r| r.id);
    let mut h = StateHasher::new();
    h.word(steps);
    h.word(states.len() as u64);
    let mut springs: Vec<(u64, [u64; 3], [u64; 3])> = Vec::new();
    for r in states.iter() {
        h.word(r.id as u64);
        for c in 0..3 {
            h.word(r.pos[c] as u64);
        }
        for c in 0..3 {
            h.word(r.mom[c] as u64);
        }
        for c in 0..3 {
            h.word(r.ang[c] as u64);
        }
        if models.orientation {
            for x in r.quat.to_array() {
                h.f64(x);
            }
        }
        if models.tangential {
            springs.clear();
            let bits = |v: glam::DVec3| v.to_array().map(f64::to_bits);
            springs.extend(
                r.springs
                    .iter()
                    .map(|s| (s.sort_key(), bits(s.xi), bits(s.roll))),
            );
            springs.sort_unstable_by_key(|s| s.0);
            h.word(springs.len() as u64);
            for (key, xi, roll) in &springs {
                // The key and, in the high half, a wall feature (0 for all but
                // multi-feature walls: the word of earlier builds).
                h.word(*key);
                for x in xi {
                    h.word(*x);
                }
                // The rolling torque only where the rolling model has one.
                if models.rolling_history {
                    for x in roll {
                        h.word(*x);
                    }
                }
            }
        }
    }
    h.finish()
}
