//! The hooks a domain decomposition needs: ghosts (copies of particles another domain
//! owns), their per-step updates, retirement in place and the owned states.

use super::particles::{each_array, RawParticle};
use super::{to_f64_3, World, GHOST, RETIRED};
use crate::plan::Plan;
use crate::walls::Wall;
use alloc::vec::Vec;
use glam::DQuat;

/// What a particle and a spring it owns cost a domain per step, in common units: the
/// weights of the load a decomposition balances ([`particle_cost`], [`World::owned_cost`]).
/// A particle pays its update and its candidate tests, a spring the contact law of its
/// pair (about one per contact: the lower id or the particle against a wall keeps it).
pub const COST_WEIGHTS: (u64, u64) = (1, 2);

/// What `p` costs its domain per step ([`COST_WEIGHTS`]). Without friction there are no
/// springs and this is the particle count.
pub fn particle_cost(p: &RawParticle) -> u64 {
    COST_WEIGHTS.0 + COST_WEIGHTS.1 * p.springs.len() as u64
}

/// What a ghost copy needs from its owner each step. No springs: both sides of a
/// boundary pair hold the pair's spring in their own list slot and update it with the
/// same bits; springs travel only when particles migrate (in [`RawParticle`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhostUpdate {
    /// Identity.
    pub id: u32,
    /// Position.
    pub pos: [i64; 3],
    /// Momentum after the first half kick.
    pub mom: [i64; 3],
    /// Angular momentum.
    pub ang: [i64; 3],
    /// Orientation.
    pub quat: DQuat,
}

impl World {
    /// The stored states of the owned (neither ghost nor retired) particles, in storage
    /// order.
    pub fn states(&self) -> Vec<RawParticle> {
        self.states_where(|_| true)
    }

    /// The stored states of the owned particles at the storage slots `pick` accepts, in
    /// storage order, each with its springs sorted by key. One pass over the springs,
    /// whatever the number picked (a domain's boundary layer costs what it holds).
    pub fn states_where(&self, mut pick: impl FnMut(usize) -> bool) -> Vec<RawParticle> {
        let n = self.len();
        let mut index = alloc::vec![u32::MAX; n];
        let mut out = Vec::new();
        for (k, at) in index.iter_mut().enumerate() {
            if self.p.flags[k] == 0 && pick(k) {
                *at = out.len() as u32;
                out.push(self.raw_without_springs(k));
            }
        }
        if self.plan.models.tangential {
            for (k, s) in self.springs_with_slots() {
                if let Some(r) = out.get_mut(index[k] as usize) {
                    r.springs.push(s);
                }
            }
            for r in &mut out {
                r.springs.sort_unstable_by_key(|s| s.key);
            }
        }
        out
    }

    /// Keep, in place, the owned particles at the slots `stays` accepts, with their
    /// springs; drop every other particle, ghost and retired slot (take what leaves with
    /// [`World::states_where`] first). A domain's refresh: what stays keeps its storage
    /// (no copy of the whole domain); the lists are built again by the next
    /// [`World::force_rebuild`] or step, after [`World::add_states`] has added the
    /// arrivals and the new ghosts.
    pub fn retain_owned(&mut self, mut stays: impl FnMut(&World, usize) -> bool) {
        let n = self.len();
        let mut keep = core::mem::take(&mut self.visited);
        keep.clear();
        keep.extend((0..n).map(|k| self.p.flags[k] == 0 && stays(self, k)));
        // The springs go to the loose list by owner id (as before any storage change);
        // only those of owners that stay are kept.
        self.detach_springs();
        let mut staying = core::mem::take(&mut self.scratch_ids);
        staying.clear();
        staying.extend((0..n).filter(|&k| keep[k]).map(|k| (self.p.id[k], 0)));
        staying.sort_unstable();
        self.history
            .loose
            .retain(|(owner, _)| staying.binary_search_by_key(owner, |e| e.0).is_ok());
        self.scratch_ids = staying;
        let p = &mut self.p;
        each_array!(p, v => if !v.is_empty() {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        });
        self.visited = keep;
        self.needs_build = true;
    }

    /// Add `owned` particles and `ghosts` (copies of particles another domain owns) with
    /// their springs; the lists are built again by the next [`World::force_rebuild`] or
    /// step.
    pub fn add_states(
        &mut self,
        owned: impl IntoIterator<Item = RawParticle>,
        ghosts: impl IntoIterator<Item = RawParticle>,
    ) {
        for r in owned {
            self.push_raw(r);
        }
        for r in ghosts {
            self.push_raw(r);
            let last = self.p.flags.len() - 1;
            self.p.flags[last] = GHOST;
        }
    }

    /// What the owned particles cost a step, in the units of [`COST_WEIGHTS`]: each
    /// particle, and each spring they own (contacts with higher ids and with walls). The
    /// same sum as [`particle_cost`] over [`World::states`], without building them.
    pub fn owned_cost(&self) -> u64 {
        let springs = if !self.plan.models.tangential {
            0
        } else if self.history.detached && self.p.flags.iter().all(|f| *f == 0) {
            // Every detached spring has an owned owner (no ghosts, nothing retired).
            self.history.loose.len()
        } else {
            self.springs_with_slots()
                .iter()
                .filter(|(k, _)| self.p.flags[*k] == 0)
                .count()
        };
        let (particle, spring) = COST_WEIGHTS;
        particle * self.owned_count() as u64 + spring * springs as u64
    }

    /// Number of owned (neither ghost nor retired) particles.
    pub fn owned_count(&self) -> usize {
        self.p.flags.iter().filter(|f| **f == 0).count()
    }

    /// A world holding `owned` particles and `ghosts` (copies of particles another
    /// domain owns), at step `steps`, with the walls' runtime state (plug, rotation) of
    /// `walls`. Nothing is computed: the stored forces are those of the last step.
    pub fn from_states(
        plan: Plan,
        steps: u64,
        walls: &[Wall],
        owned: &[RawParticle],
        ghosts: &[RawParticle],
    ) -> World {
        let mut w = World::empty(plan);
        w.walls = walls.to_vec();
        w.walls_changed();
        w.add_states(owned.iter().cloned(), ghosts.iter().cloned());
        w.set_steps(steps);
        w.rebuild();
        w
    }

    /// Storage slots of the particles with these ids (`None` for ids not present).
    pub fn slots_of(&self, ids: &[u32]) -> Vec<Option<usize>> {
        // A retired slot may hold an id that came back as a new particle: not it.
        let mut by_id: Vec<(u32, usize)> = self
            .p
            .id
            .iter()
            .copied()
            .zip(0..)
            .filter(|&(_, k)| self.p.flags[k] & RETIRED == 0)
            .collect();
        by_id.sort_unstable();
        ids.iter()
            .map(|id| {
                by_id
                    .binary_search_by_key(id, |e| e.0)
                    .ok()
                    .map(|k| by_id[k].1)
            })
            .collect()
    }

    /// The moving part of the state of slot k — what a ghost copy needs each step.
    pub fn ghost_update(&self, k: usize) -> GhostUpdate {
        let p = &self.p;
        GhostUpdate {
            id: p.id[k],
            pos: p.pos[k],
            mom: p.mom[k],
            ang: p.ang[k],
            quat: p.quat.get(k).copied().unwrap_or(DQuat::IDENTITY),
        }
    }

    /// Apply an owner's [`GhostUpdate`] to the ghost at `slot`.
    pub fn apply_ghost_update(&mut self, slot: usize, u: &GhostUpdate) {
        debug_assert!(self.p.flags[slot] & GHOST != 0 && self.p.id[slot] == u.id);
        let sp = self.species[self.p.species[slot] as usize];
        let p = &mut self.p;
        p.pos[slot] = u.pos;
        p.mom[slot] = u.mom;
        p.ang[slot] = u.ang;
        p.vel[slot] = to_f64_3(&u.mom, sp.vel_per_mom);
        p.omega[slot] = to_f64_3(&u.ang, sp.omega_per_ang);
        if let Some(q) = p.quat.get_mut(slot) {
            *q = u.quat;
        }
    }

    /// Whether storage slot k holds a ghost or a retired particle (not owned here).
    pub fn is_ghost(&self, k: usize) -> bool {
        self.p.flags[k] != 0
    }

    /// Retire the particle at `slot`: it stays in storage (slots and the neighbour list
    /// stay valid) but takes no part in anything from now on.
    pub fn retire(&mut self, slot: usize) {
        // Its springs and those held with it go (as in a serial removal): from the lists
        // by its flag (see `live_springs`), from the detached list here.
        if self.history.detached {
            self.forget_springs_of(self.p.id[slot]);
        }
        self.p.flags[slot] |= RETIRED;
        self.special = true;
    }
}
