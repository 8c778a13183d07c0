//! The hooks a domain decomposition needs: ghosts (copies of particles another domain
//! owns), their per-step updates, retirement in place and the owned states.

use super::particles::RawParticle;
use super::{to_f64_3, World, GHOST, RETIRED};
use crate::plan::Plan;
use crate::walls::Wall;
use alloc::vec::Vec;
use glam::DQuat;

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
        let mut springs = if self.plan.models.tangential {
            self.springs_by_slot()
        } else {
            Vec::new()
        };
        (0..self.len())
            .filter(|&k| self.p.flags[k] == 0)
            .map(|k| {
                let mut r = self.raw_without_springs(k);
                if let Some(s) = springs.get_mut(k) {
                    r.springs = core::mem::take(s);
                }
                r
            })
            .collect()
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
        w.plan.models.wall_velocity = w.walls.iter().any(|x| x.rotation.is_some());
        for r in owned {
            w.push_raw(r.clone());
        }
        for r in ghosts {
            w.push_raw(r.clone());
            let last = w.p.flags.len() - 1;
            w.p.flags[last] = GHOST;
        }
        w.set_steps(steps);
        w.rebuild();
        w
    }

    /// Storage slots of the particles with these ids (`None` for ids not present).
    pub fn slots_of(&self, ids: &[u32]) -> Vec<Option<usize>> {
        let mut by_id: Vec<(u32, usize)> = self.p.id.iter().copied().zip(0..).collect();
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
        self.p.flags[slot] |= RETIRED;
        self.special = true;
    }
}
