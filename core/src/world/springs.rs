//! The world's side of the contact history (`crate::history`): detaching the springs
//! from the candidate lists before storage changes, carrying them over a rebuild, and
//! reading them per particle (states, checkpoints, the hash).

use super::{World, RETIRED};
use crate::history::{Spring, WALL_KEY};
use alloc::vec::Vec;
use glam::DVec3;

impl World {
    /// The owner slot of candidate pair `q`: the lower id owns the spring.
    #[inline]
    fn pair_owner(&self, q: usize) -> (usize, usize) {
        let [a, b] = self.grid.pairs[q];
        let (a, b) = (a as usize, b as usize);
        if self.p.id[a] < self.p.id[b] {
            (a, b)
        } else {
            (b, a)
        }
    }

    /// The live springs of the list slots with their owner's storage slot (attached
    /// history only): pairs first, then wall candidates. A retired particle has none,
    /// and no spring is kept with it: its id may come back at once (recycling) as a
    /// new particle, which starts without history, as after a serial removal.
    fn live_springs(&self) -> impl Iterator<Item = (usize, Spring)> + '_ {
        let h = &self.history;
        let retired = |k: u32| self.p.flags[k as usize] & RETIRED != 0;
        // The rolling torque of a slot, where the rolling model has one.
        fn roll(rolls: &[DVec3], q: usize) -> DVec3 {
            rolls.get(q).copied().unwrap_or(DVec3::ZERO)
        }
        let pairs = (0..h.pair_on.len())
            .filter(move |&q| {
                let [a, b] = self.grid.pairs[q];
                h.pair_on[q] && !(self.special && (retired(a) || retired(b)))
            })
            .map(|q| {
                let (i, j) = self.pair_owner(q);
                let key = self.p.id[j];
                (
                    i,
                    Spring {
                        key,
                        feature: 0,
                        xi: h.pair_xi[q],
                        roll: roll(&h.pair_roll, q),
                    },
                )
            });
        let walls = self
            .grid
            .walls
            .iter()
            .enumerate()
            .filter(move |(q, [k, _])| h.wall_on[*q] && !(self.special && retired(*k)))
            .map(|(q, &[k, w])| {
                let key = WALL_KEY + w;
                (
                    k as usize,
                    Spring {
                        key,
                        feature: self.grid.wall_features.get(q).copied().unwrap_or(0),
                        xi: h.wall_xi[q],
                        roll: roll(&h.wall_roll, q),
                    },
                )
            });
        pairs.chain(walls)
    }

    /// Forget every detached spring of particle `id` or with it (a particle that left
    /// the world: its id may come back as a new particle, which starts without history).
    pub(crate) fn forget_springs_of(&mut self, id: u32) {
        debug_assert!(self.history.detached);
        self.history
            .loose
            .retain(|(owner, s)| *owner != id && s.key != id);
    }

    /// Move the live springs from the list slots into the loose list (keyed by owner
    /// id), before storage changes. Idempotent.
    pub(crate) fn detach_springs(&mut self) {
        if self.history.detached {
            return;
        }
        let mut loose = core::mem::take(&mut self.history.loose);
        loose.clear();
        loose.extend(self.live_springs().map(|(k, s)| (self.p.id[k], s)));
        let h = &mut self.history;
        h.loose = loose;
        h.pair_xi.clear();
        h.pair_on.clear();
        h.wall_xi.clear();
        h.wall_on.clear();
        h.pair_roll.clear();
        h.wall_roll.clear();
        h.detached = true;
        self.needs_build = true;
    }

    /// Before the storage permutation of a rebuild (`order[k]` = old slot of the
    /// particle that becomes k): bucket the live springs by the owner's *new* slot.
    pub(crate) fn gather_springs(&mut self, order: &[u32]) {
        let n = self.p.id.len();
        let mut items = core::mem::take(&mut self.history.loose);
        if self.history.detached {
            // Keyed by owner id: find each owner's new slot (ids are unique).
            let mut by_id = core::mem::take(&mut self.scratch_ids);
            by_id.clear();
            by_id.extend(
                order
                    .iter()
                    .enumerate()
                    .map(|(new, &old)| (self.p.id[old as usize], new as u32)),
            );
            by_id.sort_unstable();
            items.retain_mut(
                |(owner, _)| match by_id.binary_search_by_key(owner, |e| e.0) {
                    Ok(k) => {
                        *owner = by_id[k].1;
                        true
                    }
                    Err(_) => false,
                },
            );
            self.scratch_ids = by_id;
        } else {
            let mut new_of_old = core::mem::take(&mut self.scratch_slots);
            new_of_old.clear();
            new_of_old.resize(n, 0);
            for (new, &old) in order.iter().enumerate() {
                new_of_old[old as usize] = new as u32;
            }
            items.clear();
            items.extend(self.live_springs().map(|(k, s)| (new_of_old[k], s)));
            self.scratch_slots = new_of_old;
        }
        self.history.bucket(n, &items);
        items.clear();
        self.history.loose = items;
    }

    /// After the new lists are built (storage in its new order): give every candidate
    /// the spring its contact had, by partner identity, or none.
    pub(crate) fn scatter_springs(&mut self) {
        let rolling = self.plan.models.rolling_history;
        let h = &mut self.history;
        let (pairs, walls) = (&self.grid.pairs, &self.grid.walls);
        let features = &self.grid.wall_features;
        h.pair_xi.clear();
        h.pair_on.clear();
        h.wall_xi.clear();
        h.wall_on.clear();
        h.pair_roll.clear();
        h.wall_roll.clear();
        if h.bucket_is_empty() {
            h.pair_xi.resize(pairs.len(), DVec3::ZERO);
            h.pair_on.resize(pairs.len(), false);
            h.wall_xi.resize(walls.len(), DVec3::ZERO);
            h.wall_on.resize(walls.len(), false);
            if rolling {
                h.pair_roll.resize(pairs.len(), DVec3::ZERO);
                h.wall_roll.resize(walls.len(), DVec3::ZERO);
            }
        } else {
            let id = &self.p.id;
            for &[a, b] in pairs {
                let (a, b) = (a as usize, b as usize);
                let (i, j) = if id[a] < id[b] { (a, b) } else { (b, a) };
                let s = h.take(i, id[j], 0).copied();
                h.pair_xi.push(s.map_or(DVec3::ZERO, |s| s.xi));
                h.pair_on.push(s.is_some());
                if rolling {
                    h.pair_roll.push(s.map_or(DVec3::ZERO, |s| s.roll));
                }
            }
            for (q, &[k, w]) in walls.iter().enumerate() {
                let feature = features.get(q).copied().unwrap_or(0);
                let s = h.take(k as usize, WALL_KEY + w, feature).copied();
                h.wall_xi.push(s.map_or(DVec3::ZERO, |s| s.xi));
                h.wall_on.push(s.is_some());
                if rolling {
                    h.wall_roll.push(s.map_or(DVec3::ZERO, |s| s.roll));
                }
            }
        }
        h.detached = false;
    }

    /// Every live spring with its owner's storage slot.
    pub(crate) fn springs_with_slots(&self) -> Vec<(usize, Spring)> {
        let mut out = Vec::new();
        if self.history.detached {
            let slots = self.slots_of(
                &self
                    .history
                    .loose
                    .iter()
                    .map(|(owner, _)| *owner)
                    .collect::<Vec<u32>>(),
            );
            for ((_, s), slot) in self.history.loose.iter().zip(slots) {
                if let Some(k) = slot {
                    out.push((k, *s));
                }
            }
            return out;
        }
        out.extend(self.live_springs());
        out
    }

    /// The springs particle k owns (contacts with higher ids and with walls), sorted by
    /// key. A scan of the lists: for tools and tests.
    pub fn springs(&self, k: usize) -> Vec<Spring> {
        let mut l: Vec<Spring> = self
            .springs_with_slots()
            .into_iter()
            .filter(|(slot, _)| *slot == k)
            .map(|(_, s)| s)
            .collect();
        l.sort_unstable_by_key(Spring::sort_key);
        l
    }

    /// Number of live springs (contacts with history) in the world.
    pub fn spring_count(&self) -> usize {
        if self.history.detached {
            return self.history.loose.len();
        }
        self.history.pair_on.iter().filter(|on| **on).count()
            + self.history.wall_on.iter().filter(|on| **on).count()
    }
}

impl World {
    /// Bytes of kernel state per particle in this world now: the per-particle arrays
    /// and the candidate lists with their springs, at their current lengths (capacity
    /// slack and scratch buffers not counted).
    pub fn state_bytes_per_particle(&self) -> f64 {
        use core::mem::size_of;
        let n = self.p.id.len().max(1) as f64;
        let p = &self.p;
        let particles = p.id.len() * size_of::<u32>()
            + p.material.len() * size_of::<u16>()
            + p.flags.len()
            + p.species.len() * size_of::<u32>()
            + (p.radius.len() + p.mass.len()) * size_of::<f64>()
            + (p.pos.len() + p.pos_at_build.len()) * size_of::<[i64; 3]>()
            + (p.mom.len() + p.ang.len() + p.force.len() + p.torque.len()) * size_of::<[i64; 3]>()
            + (p.vel.len() + p.omega.len()) * size_of::<DVec3>()
            + p.quat.len() * size_of::<glam::DQuat>();
        let lists = self.grid.pairs.len() * size_of::<[u32; 2]>()
            + self.grid.walls.len() * size_of::<[u32; 2]>()
            + self.grid.wall_features.len() * size_of::<u32>()
            + (self.history.pair_xi.len() + self.history.wall_xi.len()) * size_of::<DVec3>()
            + (self.history.pair_roll.len() + self.history.wall_roll.len()) * size_of::<DVec3>()
            + self.history.pair_on.len()
            + self.history.wall_on.len();
        let species =
            self.species.len() * size_of::<super::particles::Species>() + self.pair_table.bytes();
        (particles + lists + species) as f64 / n
    }
}
